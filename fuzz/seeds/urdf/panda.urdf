<?xml version="1.0"?>
<!--
  Franka Emika Panda: 7 revolute joints, the hand and the two fingers fixed, the tool
  centre point panda_tcp 0.1034 m along the hand's z axis from the flange (the default
  tool: the last link on the last body). Written by robots/panda/make_panda.py.

  Kinematics (joint origins, axes, position, velocity and effort limits): unchanged from
  panda-placeholder-inertia.urdf beside this file, itself from the xacro model
  panda_arm_hand.urdf.xacro.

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
  that model.

  The hand (0.81 kg) and the fingers (0.1 kg each) keep the masses and centres of mass of
  panda-placeholder-inertia.urdf; no rotational inertia of them is published with the
  figures above, so each is a point mass here (a zero tensor).

  Joint armature (0.1 kg m^2 each in the figures) has no URDF element: panda.xml carries
  it; this file has the damping as <dynamics damping>.

  Units: m, rad, kg, kg m^2, N m, rad/s.
-->
<robot name="panda">
  <link name="panda_link0">
    <inertial>
      <origin xyz="-0.041018 -0.00014 0.049974" rpy="0 0 0"/>
      <mass value="0.629769"/>
      <inertia ixx="0.00315" ixy="8.2904e-7" ixz="0.00015" iyy="0.00388" iyz="8.2299e-6" izz="0.004285"/>
    </inertial>
  </link>
  <link name="panda_link1">
    <inertial>
      <origin xyz="0.003875 0.002081 -0.04762" rpy="0 0 0"/>
      <mass value="4.970684"/>
      <inertia ixx="0.70337" ixy="-0.00013900" ixz="0.0067720" iyy="0.70661" iyz="0.019169" izz="0.0091170"/>
    </inertial>
  </link>
  <joint name="panda_joint1" type="revolute">
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="2.1750" effort="87"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <link name="panda_link2">
    <inertial>
      <origin xyz="-0.003141 -0.02872 0.003495" rpy="0 0 0"/>
      <mass value="0.646926"/>
      <inertia ixx="0.0079620" ixy="-3.925e-3" ixz="1.0254e-2" iyy="2.8110e-2" iyz="7.04e-4" izz="2.5995e-2"/>
    </inertial>
  </link>
  <joint name="panda_joint2" type="revolute">
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8326" upper="1.8326" velocity="2.1750" effort="87"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <link name="panda_link3">
    <inertial>
      <origin xyz="2.7518e-2 3.9252e-2 -6.6502e-2" rpy="0 0 0"/>
      <mass value="3.228604"/>
      <inertia ixx="3.7242e-2" ixy="-4.761e-3" ixz="-1.1396e-2" iyy="3.6155e-2" iyz="-1.2805e-2" izz="1.083e-2"/>
    </inertial>
  </link>
  <joint name="panda_joint3" type="revolute">
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="2.1750" effort="87"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <link name="panda_link4">
    <inertial>
      <origin xyz="-5.317e-2 1.04419e-1 2.7454e-2" rpy="0 0 0"/>
      <mass value="3.587895"/>
      <inertia ixx="2.5853e-2" ixy="7.796e-3" ixz="-1.332e-3" iyy="1.9552e-2" iyz="8.641e-3" izz="2.8323e-2"/>
    </inertial>
  </link>
  <joint name="panda_joint4" type="revolute">
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="0.0" velocity="2.1750" effort="87"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <link name="panda_link5">
    <inertial>
      <origin xyz="-1.1953e-2 4.1065e-2 -3.8437e-2" rpy="0 0 0"/>
      <mass value="1.225946"/>
      <inertia ixx="3.5549e-2" ixy="-2.117e-3" ixz="-4.037e-3" iyy="2.9474e-2" iyz="2.29e-4" izz="8.627e-3"/>
    </inertial>
  </link>
  <joint name="panda_joint5" type="revolute">
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="2.6100" effort="12"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <link name="panda_link6">
    <inertial>
      <origin xyz="6.0149e-2 -1.4117e-2 -1.0517e-2" rpy="0 0 0"/>
      <mass value="1.666555"/>
      <inertia ixx="1.964e-3" ixy="1.09e-4" ixz="-1.158e-3" iyy="4.354e-3" iyz="3.41e-4" izz="5.433e-3"/>
    </inertial>
  </link>
  <joint name="panda_joint6" type="revolute">
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0873" upper="3.8223" velocity="2.6100" effort="12"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <link name="panda_link7">
    <inertial>
      <origin xyz="1.0517e-2 -4.252e-3 6.1597e-2" rpy="0 0 0"/>
      <mass value="0.735522"/>
      <inertia ixx="1.2516e-2" ixy="-4.28e-4" ixz="-1.196e-3" iyy="1.0027e-2" iyz="-7.41e-4" izz="4.815e-3"/>
    </inertial>
  </link>
  <joint name="panda_joint7" type="revolute">
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="2.6100" effort="12"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <!-- The flange: a massless frame on link 7. -->
  <link name="panda_link8"/>
  <joint name="panda_joint8" type="fixed">
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
  </joint>
  <link name="panda_hand">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="0.81"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="panda_hand_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
    <parent link="panda_link8"/>
    <child link="panda_hand"/>
  </joint>
  <link name="panda_leftfinger">
    <inertial>
      <origin xyz="0 0.01 0.02" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="panda_finger_joint1" type="fixed">
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <parent link="panda_hand"/>
    <child link="panda_leftfinger"/>
  </joint>
  <link name="panda_rightfinger">
    <inertial>
      <origin xyz="0 -0.01 0.02" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="panda_finger_joint2" type="fixed">
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <parent link="panda_hand"/>
    <child link="panda_rightfinger"/>
  </joint>
  <!-- The tool centre point, 0.1034 m along the hand's z axis from the flange; the
       last link of the file, so the default tool. -->
  <link name="panda_tcp"/>
  <joint name="panda_tcp_joint" type="fixed">
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
    <parent link="panda_hand"/>
    <child link="panda_tcp"/>
  </joint>
</robot>
