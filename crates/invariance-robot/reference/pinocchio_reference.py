#!/usr/bin/env python3
"""Independent reference figures for invariance-robot, computed with Pinocchio.

Loads the test fixture robots/panda/panda-placeholder-inertia.urdf (the Panda with
placeholder inertias) with Pinocchio (the Python package `pin`)
and writes panda_pinocchio.json next to this script: for five fixed states
(q, q', q'', tau) the poses of a few link frames, the tool point's Jacobian and J' q',
M(q), the gravity torques g(q), the bias c(q, q') + g(q), the RNEA torques
M q'' + c + g and the forward dynamics M^-1 (tau - c - g).
The Rust test crates/invariance-robot/tests/pinocchio.rs compares against it.

Conventions: poses are the frame's rotation matrix (row-major) and origin in the world
(= root link) frame; the Jacobian and J' q' are Pinocchio's LOCAL_WORLD_ALIGNED ones of
the tool frame: [linear; angular] of the frame origin, in world axes.

Regenerate (from the repository root):

    python3 -m venv /tmp/pinvenv && /tmp/pinvenv/bin/pip install pin numpy
    /tmp/pinvenv/bin/python crates/invariance-robot/reference/pinocchio_reference.py
"""

import json
import os

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
URDF = os.path.join(HERE, "..", "..", "..", "robots", "panda", "panda-placeholder-inertia.urdf")
OUT = os.path.join(HERE, "panda_pinocchio.json")
TOOL = "panda_grasptarget"
FRAMES = ["panda_link1", "panda_link4", "panda_link7", "panda_link8", "panda_hand",
          "panda_leftfinger", TOOL]


def states(n):
    """Five fixed states: zero, two hand-picked, two from a seeded generator."""
    rng = np.random.default_rng(20261214)
    out = [
        (np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)),
        (np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]),
         np.array([0.3, -0.2, 0.5, 0.1, -0.4, 0.6, -0.7]),
         np.array([1.0, -0.5, 0.2, 0.8, -1.2, 0.4, 2.0]),
         np.array([5.0, -3.0, 2.0, 1.0, 0.5, -0.2, 0.1])),
        (np.array([1.2, 0.9, -1.5, -1.0, 2.1, 3.0, -2.4]),
         np.array([-1.5, 1.1, 2.0, -1.7, 2.5, -2.2, 2.6]),
         np.array([-3.0, 2.0, 4.0, -1.0, 5.0, -6.0, 3.0]),
         np.array([-20.0, 15.0, 8.0, -4.0, 2.0, -1.0, 0.5])),
    ]
    for _ in range(2):
        out.append((rng.uniform(-2.5, 2.5, n), rng.uniform(-2.0, 2.0, n),
                    rng.uniform(-5.0, 5.0, n), rng.uniform(-10.0, 10.0, n)))
    return out


def main():
    model = pin.buildModelFromUrdf(URDF)
    data = model.createData()
    n = model.nq
    tool = model.getFrameId(TOOL)
    records = []
    for q, v, a, tau in states(n):
        pin.forwardKinematics(model, data, q, v, np.zeros(n))
        pin.updateFramePlacements(model, data)
        poses = {}
        for name in FRAMES:
            placement = data.oMf[model.getFrameId(name)]
            poses[name] = {"rotation": placement.rotation.reshape(-1).tolist(),
                           "translation": placement.translation.tolist()}
        jdot_qdot = pin.getFrameClassicalAcceleration(
            model, data, tool, pin.LOCAL_WORLD_ALIGNED)
        jacobian = pin.computeFrameJacobian(model, data, q, tool, pin.LOCAL_WORLD_ALIGNED)
        mass = pin.crba(model, data, q)
        mass = np.triu(mass) + np.triu(mass, 1).T  # crba fills the upper triangle
        gravity = pin.computeGeneralizedGravity(model, data, q)
        bias = pin.nonLinearEffects(model, data, q, v)
        rnea = pin.rnea(model, data, q, v, a)
        aba = pin.aba(model, data, q, v, tau)
        records.append({
            "q": q.tolist(), "qd": v.tolist(), "qdd": a.tolist(), "tau": tau.tolist(),
            "frame_poses": poses,
            "tool_jacobian": jacobian.tolist(),
            "tool_jdot_qdot": np.concatenate([jdot_qdot.linear, jdot_qdot.angular]).tolist(),
            "mass_matrix": mass.tolist(),
            "gravity_torques": np.asarray(gravity).tolist(),
            "bias": np.asarray(bias).tolist(),
            "rnea_tau": np.asarray(rnea).tolist(),
            "aba_qdd": np.asarray(aba).tolist(),
        })
    doc = {
        "generator": "crates/invariance-robot/reference/pinocchio_reference.py",
        "pinocchio_version": pin.__version__,
        "urdf": "robots/panda/panda-placeholder-inertia.urdf",
        "gravity": model.gravity.linear.tolist(),
        "tool_frame": TOOL,
        "joint_names": [model.names[i] for i in range(1, model.njoints)],
        "states": records,
    }
    with open(OUT, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print(f"wrote {OUT} ({len(records)} states, Pinocchio {pin.__version__})")


if __name__ == "__main__":
    main()
