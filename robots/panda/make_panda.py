#!/usr/bin/env python3
"""Writes panda.urdf and panda.xml (MJCF) beside this script from one table.

Kinematics and limits: panda-placeholder-inertia.urdf (joint origins, axes,
position, velocity and effort limits, unchanged). Inertial figures of links 0-7
(mass, centre of mass, inertia about the centre of mass), joint armature 0.1 kg m^2
and damping 1 N m s/rad: the MuJoCo Menagerie model
franka_emika_panda/panda_nohand.xml (Apache License 2.0). Its body frames are the
URDF link frames (the same placements, joint axes along z: compared in HEADER
below), so the figures are used without transformation; tests/panda_files.rs checks
the two written files against each other and python/tests/test_robot_mjcf.py and
test_robot_corpus.py against MuJoCo and Pinocchio.

    python3 robots/panda/make_panda.py
"""

from pathlib import Path

HERE = Path(__file__).resolve().parent
HALF_PI = "1.5707963267948966"

LICENCE = """\
  The inertial figures of panda_link0 .. panda_link7 (mass, centre of mass, inertia about
  the centre of mass), the joint armature and the joint damping are those of the MuJoCo
  Menagerie model franka_emika_panda/panda_nohand.xml, which is licensed under the Apache
  License, Version 2.0 (the "License"); you may not use this file except in compliance
  with the License. You may obtain a copy of the License at

      http://www.apache.org/licenses/LICENSE-2.0

  Unless required by applicable law or agreed to in writing, software distributed under
  the License is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY
  KIND, either express or implied. See the License for the specific language governing
  permissions and limitations under the License.

  Changes: the figures were copied into this file's link frames, which coincide with that
  model's body frames (the body placements pos/quat there equal the joint origins
  xyz/rpy here; the joint axes are z in both); the hand and fingers below are not part of
  that model."""

HEADER = """\
  Franka Emika Panda: 7 revolute joints, the hand and the two fingers fixed, the tool
  centre point panda_tcp 0.1034 m along the hand's z axis from the flange (the default
  tool: the last link on the last body). Written by robots/panda/make_panda.py.

  Kinematics (joint origins, axes, position, velocity and effort limits): unchanged from
  panda-placeholder-inertia.urdf beside this file, itself from the xacro model
  panda_arm_hand.urdf.xacro.

{licence}

  The hand (0.81 kg) and the fingers (0.1 kg each) keep the masses and centres of mass of
  panda-placeholder-inertia.urdf; no rotational inertia of them is published with the
  figures above, so each is a point mass here (a zero tensor).
{extra}
  Units: m, rad, kg, kg m^2, N m, rad/s."""

# (link, mass, centre of mass, fullinertia ixx iyy izz ixy ixz iyz)
LINKS = [
    ("panda_link0", "0.629769", "-0.041018 -0.00014 0.049974", "0.00315 0.00388 0.004285 8.2904e-7 0.00015 8.2299e-6"),
    ("panda_link1", "4.970684", "0.003875 0.002081 -0.04762", "0.70337 0.70661 0.0091170 -0.00013900 0.0067720 0.019169"),
    ("panda_link2", "0.646926", "-0.003141 -0.02872 0.003495", "0.0079620 2.8110e-2 2.5995e-2 -3.925e-3 1.0254e-2 7.04e-4"),
    ("panda_link3", "3.228604", "2.7518e-2 3.9252e-2 -6.6502e-2", "3.7242e-2 3.6155e-2 1.083e-2 -4.761e-3 -1.1396e-2 -1.2805e-2"),
    ("panda_link4", "3.587895", "-5.317e-2 1.04419e-1 2.7454e-2", "2.5853e-2 1.9552e-2 2.8323e-2 7.796e-3 -1.332e-3 8.641e-3"),
    ("panda_link5", "1.225946", "-1.1953e-2 4.1065e-2 -3.8437e-2", "3.5549e-2 2.9474e-2 8.627e-3 -2.117e-3 -4.037e-3 2.29e-4"),
    ("panda_link6", "1.666555", "6.0149e-2 -1.4117e-2 -1.0517e-2", "1.964e-3 4.354e-3 5.433e-3 1.09e-4 -1.158e-3 3.41e-4"),
    ("panda_link7", "0.735522", "1.0517e-2 -4.252e-3 6.1597e-2", "1.2516e-2 1.0027e-2 4.815e-3 -4.28e-4 -1.196e-3 -7.41e-4"),
]
# (joint, origin xyz, rotation about x of the origin: 0, +1 or -1 quarter turns,
#  lower, upper, velocity, effort)
JOINTS = [
    ("panda_joint1", "0 0 0.333", 0, "-2.9671", "2.9671", "2.1750", "87"),
    ("panda_joint2", "0 0 0", -1, "-1.8326", "1.8326", "2.1750", "87"),
    ("panda_joint3", "0 -0.316 0", 1, "-2.9671", "2.9671", "2.1750", "87"),
    ("panda_joint4", "0.0825 0 0", 1, "-3.1416", "0.0", "2.1750", "87"),
    ("panda_joint5", "-0.0825 0.384 0", -1, "-2.9671", "2.9671", "2.6100", "12"),
    ("panda_joint6", "0 0 0", 1, "-0.0873", "3.8223", "2.6100", "12"),
    ("panda_joint7", "0.088 0 0", 1, "-2.9671", "2.9671", "2.6100", "12"),
]
ARMATURE = "0.1"
DAMPING = "1"
FLANGE = "0.107"  # along panda_link7's z
HAND_YAW = "-0.7853981633974483"  # the hand about the flange's z
HAND_QUAT = "0.9238795325112867 0 0 -0.3826834323650898"
HAND = ("panda_hand", "0.81", "0 0 0.04")
FINGERS = [("panda_leftfinger", "0.1", "0 0.01 0.02"), ("panda_rightfinger", "0.1", "0 -0.01 0.02")]
FINGER_OFFSET = "0 0 0.0584"
TCP = "0.1034"


def urdf_inertia(full):
    ixx, iyy, izz, ixy, ixz, iyz = full.split()
    return f'ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"'


def point_mass(name, mass, com):
    return (
        f'  <link name="{name}">\n    <inertial>\n      <origin xyz="{com}" rpy="0 0 0"/>\n'
        f'      <mass value="{mass}"/>\n'
        '      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>\n    </inertial>\n  </link>\n'
    )


def urdf():
    extra = (
        "\n  Joint armature (0.1 kg m^2 each in the figures) has no URDF element: panda.xml carries\n"
        "  it; this file has the damping as <dynamics damping>.\n"
    )
    out = ['<?xml version="1.0"?>\n<!--\n' + HEADER.format(licence=LICENCE, extra=extra) + "\n-->\n"]
    out.append('<robot name="panda">\n')
    for i, (link, mass, com, full) in enumerate(LINKS):
        out.append(
            f'  <link name="{link}">\n    <inertial>\n      <origin xyz="{com}" rpy="0 0 0"/>\n'
            f'      <mass value="{mass}"/>\n      <inertia {urdf_inertia(full)}/>\n    </inertial>\n  </link>\n'
        )
        if i == 0:
            continue
        name, xyz, turn, lower, upper, velocity, effort = JOINTS[i - 1]
        roll = {0: "0", 1: HALF_PI, -1: "-" + HALF_PI}[turn]
        out.append(
            f'  <joint name="{name}" type="revolute">\n    <origin xyz="{xyz}" rpy="{roll} 0 0"/>\n'
            f'    <parent link="{LINKS[i - 1][0]}"/>\n    <child link="{link}"/>\n    <axis xyz="0 0 1"/>\n'
            f'    <limit lower="{lower}" upper="{upper}" velocity="{velocity}" effort="{effort}"/>\n'
            f'    <dynamics damping="{DAMPING}" friction="0"/>\n  </joint>\n'
        )
    out.append('  <!-- The flange: a massless frame on link 7. -->\n  <link name="panda_link8"/>\n')
    out.append(
        f'  <joint name="panda_joint8" type="fixed">\n    <origin xyz="0 0 {FLANGE}" rpy="0 0 0"/>\n'
        '    <parent link="panda_link7"/>\n    <child link="panda_link8"/>\n  </joint>\n'
    )
    out.append(point_mass(*HAND))
    out.append(
        f'  <joint name="panda_hand_joint" type="fixed">\n    <origin xyz="0 0 0" rpy="0 0 {HAND_YAW}"/>\n'
        '    <parent link="panda_link8"/>\n    <child link="panda_hand"/>\n  </joint>\n'
    )
    for k, (name, mass, com) in enumerate(FINGERS):
        out.append(point_mass(name, mass, com))
        out.append(
            f'  <joint name="panda_finger_joint{k + 1}" type="fixed">\n    <origin xyz="{FINGER_OFFSET}" rpy="0 0 0"/>\n'
            f'    <parent link="panda_hand"/>\n    <child link="{name}"/>\n  </joint>\n'
        )
    out.append(
        "  <!-- The tool centre point, 0.1034 m along the hand's z axis from the flange; the\n"
        "       last link of the file, so the default tool. -->\n  <link name=\"panda_tcp\"/>\n"
        f'  <joint name="panda_tcp_joint" type="fixed">\n    <origin xyz="0 0 {TCP}" rpy="0 0 0"/>\n'
        '    <parent link="panda_hand"/>\n    <child link="panda_tcp"/>\n  </joint>\n'
    )
    out.append("</robot>\n")
    return "".join(out)


def mjcf():
    extra = (
        "\n  MJCF body names are the URDF link names; the flange (panda_link8) and the tool centre\n"
        "  point (panda_tcp, the default tool: the last site on the last body) are sites. Every\n"
        "  joint has armature 0.1 and damping 1 (panda.urdf has the damping only) and its\n"
        "  effort limit as actuatorfrcrange.\n"
    )
    out = ["<!--\n" + HEADER.format(licence=LICENCE, extra=extra) + "\n-->\n"]
    out.append('<mujoco model="panda">\n  <compiler angle="radian" autolimits="true"/>\n')
    out.append(f'  <default>\n    <joint axis="0 0 1" armature="{ARMATURE}" damping="{DAMPING}"/>\n  </default>\n')
    out.append("  <worldbody>\n")
    indent = "    "
    for i, (link, mass, com, full) in enumerate(LINKS):
        if i == 0:
            out.append(f'{indent}<body name="{link}">\n')
        else:
            name, xyz, turn, lower, upper, _velocity, effort = JOINTS[i - 1]
            quat = {0: "", 1: ' quat="1 1 0 0"', -1: ' quat="1 -1 0 0"'}[turn]
            out.append(f'{indent}<body name="{link}" pos="{xyz}"{quat}>\n')
            out.append(
                f'{indent}  <joint name="{name}" range="{lower} {upper}" actuatorfrcrange="-{effort} {effort}"/>\n'
            )
        out.append(f'{indent}  <inertial pos="{com}" mass="{mass}" fullinertia="{full}"/>\n')
        indent += "  "
    out.append(f'{indent}<site name="panda_link8" pos="0 0 {FLANGE}"/>\n')
    hand, mass, com = HAND
    out.append(f'{indent}<body name="{hand}" pos="0 0 {FLANGE}" quat="{HAND_QUAT}">\n')
    out.append(f'{indent}  <inertial pos="{com}" mass="{mass}" diaginertia="0 0 0"/>\n')
    for name, mass, com in FINGERS:
        out.append(f'{indent}  <body name="{name}" pos="{FINGER_OFFSET}">\n')
        out.append(f'{indent}    <inertial pos="{com}" mass="{mass}" diaginertia="0 0 0"/>\n')
        out.append(f"{indent}  </body>\n")
    out.append(f'{indent}  <site name="panda_tcp" pos="0 0 {TCP}"/>\n')
    out.append(f"{indent}</body>\n")
    for _ in LINKS:
        indent = indent[:-2]
        out.append(f"{indent}</body>\n")
    out.append("  </worldbody>\n</mujoco>\n")
    return "".join(out)


if __name__ == "__main__":
    (HERE / "panda.urdf").write_text(urdf())
    (HERE / "panda.xml").write_text(mjcf())
