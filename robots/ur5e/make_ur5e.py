#!/usr/bin/env python3
"""Writes ur5e.urdf beside this script: the Universal Robots UR5e, 6 revolute
joints, from its published Denavit-Hartenberg table and inertial figures.

* Kinematics: Universal Robots, "DH parameters for calculations of kinematics and
  dynamics" (support article): d1 = 0.1625, a2 = -0.425, a3 = -0.3922, d4 = 0.1333,
  d5 = 0.0997, d6 = 0.0996 m; alpha1 = alpha4 = pi/2, alpha5 = -pi/2.
* Masses and centres of mass (in the DH frames): the same article, as restated in
  config/ur5e/physical_parameters.yaml of Universal Robots' ROS 2 description
  (Universal_Robots_ROS2_Description, BSD-3-Clause), whose comments give each
  centre of mass in the article's frames.
* Inertia tensors about the centres of mass, in the DH frames' axes: that file
  (its inertial rotations are the DH frames' alpha rotations).
* Limits: config/ur5e/joint_limits.yaml of the same description (from the UR5e
  user manual): +-2 pi (the elbow +-pi), 180 deg/s, 150 N m (joints 1-3) and 28 N m
  (4-6).

Link frames: link i is the frame of joint i, DH frame i-1 turned by q_i about its z
axis, so that joint i is a URDF joint about z with the origin of the DH
transform of joint i-1, Tz(d) Tx(a) Rx(alpha); the inertial origin of link i is
that transform applied to the published centre of mass, with rpy (alpha_i, 0, 0).
tool0 is DH frame 6, the tool flange (the default tool). The base is a massless
frame (its mass does not enter the dynamics of a fixed base).
tests/ur5e.rs checks the file against the DH product and the centres of mass;
python/tests/test_robot_corpus.py against Pinocchio.

    python3 robots/ur5e/make_ur5e.py
"""

import math
from pathlib import Path

HERE = Path(__file__).resolve().parent

# (joint, d, a, alpha, lower, upper, effort)
DH = [
    ("shoulder_pan_joint", 0.1625, 0.0, math.pi / 2, -2 * math.pi, 2 * math.pi, 150.0),
    ("shoulder_lift_joint", 0.0, -0.425, 0.0, -2 * math.pi, 2 * math.pi, 150.0),
    ("elbow_joint", 0.0, -0.3922, 0.0, -math.pi, math.pi, 150.0),
    ("wrist_1_joint", 0.1333, 0.0, math.pi / 2, -2 * math.pi, 2 * math.pi, 28.0),
    ("wrist_2_joint", 0.0997, 0.0, -math.pi / 2, -2 * math.pi, 2 * math.pi, 28.0),
    ("wrist_3_joint", 0.0996, 0.0, 0.0, -2 * math.pi, 2 * math.pi, 28.0),
]
VELOCITY = math.pi
LINKS = ["shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link"]
MASS = [3.761, 8.058, 2.846, 1.37, 1.3, 0.365]
# Centres of mass in DH frames 1..6.
COM = [
    (0.0, -0.02561, 0.00193),
    (0.2125, 0.0, 0.11336),
    (0.15, 0.0, 0.0265),
    (0.0, -0.0018, 0.01634),
    (0.0, 0.0018, 0.01634),
    (0.0, 0.0, -0.001159),
]
# ixx ixy ixz iyy iyz izz about the centre of mass, DH frame axes.
TENSOR = [
    (0.00700210, 0.00000073, -0.00001053, 0.00648091, 0.00049994, 0.00657286),
    (0.01505885, -0.00005400, 0.00000563, 0.33388086, -0.00000181, 0.33247207),
    (0.00399632, -0.00001365, 0.00137272, 0.07879254, -0.00000660, 0.07848510),
    (0.00165491, -0.00000282, -0.00000438, 0.00135962, 0.00010157, 0.00126279),
    (0.00135617, -0.00000274, 0.00000444, 0.00127827, -0.00005048, 0.00096614),
    (0.00018694, 0.00000006, -0.00000017, 0.00018908, -0.00000092, 0.00025756),
]


def after_joint(d, a, alpha, p):
    """Tz(d) Tx(a) Rx(alpha) applied to the point p."""
    x, y, z = p
    c, s = math.cos(alpha), math.sin(alpha)
    return (x + a, c * y - s * z, s * y + c * z + d)


def number(v):
    """Exact for the table's numbers and angles, 15 digits for computed positions (the
    sums of two table entries)."""
    if abs(v) < 1e-15:
        return "0"
    short = format(v, ".15g")
    return short if float(short) == v or abs(float(short) - v) < 1e-15 * abs(v) else repr(v)


def xyz(p):
    return " ".join(number(v) for v in p)


def urdf():
    out = [
        '<?xml version="1.0"?>\n<!--\n'
        "  Universal Robots UR5e: 6 revolute joints, tool flange tool0 (the default tool).\n"
        "  Written by robots/ur5e/make_ur5e.py, whose docstring gives the sources: the DH table,\n"
        "  masses and centres of mass of Universal Robots' article \"DH parameters for\n"
        "  calculations of kinematics and dynamics\"; the inertia tensors and limits of\n"
        "  config/ur5e/physical_parameters.yaml and joint_limits.yaml of Universal Robots' ROS 2\n"
        "  description (Universal_Robots_ROS2_Description, BSD-3-Clause licence). Link i is the\n"
        "  frame of joint i (DH frame i-1 turned by q_i); inertial origins are the published\n"
        "  centres of mass carried into these frames. Units: m, rad, kg, kg m^2, N m, rad/s.\n"
        "-->\n",
        '<robot name="ur5e">\n  <link name="base_link"/>\n',
    ]
    parent = "base_link"
    origin = (0.0, 0.0, 0.0, 0.0)  # d, a, alpha of the previous DH row
    for i, (joint, d, a, alpha, lower, upper, effort) in enumerate(DH):
        com = after_joint(d, a, alpha, COM[i])
        ixx, ixy, ixz, iyy, iyz, izz = TENSOR[i]
        out.append(
            f'  <link name="{LINKS[i]}">\n    <inertial>\n'
            f'      <origin xyz="{xyz(com)}" rpy="{number(alpha)} 0 0"/>\n'
            f'      <mass value="{MASS[i]}"/>\n'
            f'      <inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/>\n'
            "    </inertial>\n  </link>\n"
        )
        pd, pa, palpha = origin[:3]
        out.append(
            f'  <joint name="{joint}" type="revolute">\n'
            f'    <origin xyz="{number(pa)} 0 {number(pd)}" rpy="{number(palpha)} 0 0"/>\n'
            f'    <parent link="{parent}"/>\n    <child link="{LINKS[i]}"/>\n    <axis xyz="0 0 1"/>\n'
            f'    <limit lower="{number(lower)}" upper="{number(upper)}" velocity="{number(VELOCITY)}" effort="{effort}"/>\n'
            "  </joint>\n"
        )
        parent = LINKS[i]
        origin = (d, a, alpha, 0.0)
    d, a, alpha = origin[:3]
    out.append(
        '  <!-- The tool flange: DH frame 6. -->\n  <link name="tool0"/>\n'
        '  <joint name="tool0_joint" type="fixed">\n'
        f'    <origin xyz="{number(a)} 0 {number(d)}" rpy="{number(alpha)} 0 0"/>\n'
        f'    <parent link="{parent}"/>\n    <child link="tool0"/>\n  </joint>\n</robot>\n'
    )
    return "".join(out)


if __name__ == "__main__":
    (HERE / "ur5e.urdf").write_text(urdf())
