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

  MJCF body names are the URDF link names; the flange (panda_link8) and the tool centre
  point (panda_tcp, the default tool: the last site on the last body) are sites. Every
  joint has armature 0.1 and damping 1 (panda.urdf has the damping only) and its
  effort limit as actuatorfrcrange.

  Units: m, rad, kg, kg m^2, N m, rad/s.
-->
<mujoco model="panda">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <joint axis="0 0 1" armature="0.1" damping="1"/>
  </default>
  <worldbody>
    <body name="panda_link0">
      <inertial pos="-0.041018 -0.00014 0.049974" mass="0.629769" fullinertia="0.00315 0.00388 0.004285 8.2904e-7 0.00015 8.2299e-6"/>
      <body name="panda_link1" pos="0 0 0.333">
        <joint name="panda_joint1" range="-2.9671 2.9671" actuatorfrcrange="-87 87"/>
        <inertial pos="0.003875 0.002081 -0.04762" mass="4.970684" fullinertia="0.70337 0.70661 0.0091170 -0.00013900 0.0067720 0.019169"/>
        <body name="panda_link2" pos="0 0 0" quat="1 -1 0 0">
          <joint name="panda_joint2" range="-1.8326 1.8326" actuatorfrcrange="-87 87"/>
          <inertial pos="-0.003141 -0.02872 0.003495" mass="0.646926" fullinertia="0.0079620 2.8110e-2 2.5995e-2 -3.925e-3 1.0254e-2 7.04e-4"/>
          <body name="panda_link3" pos="0 -0.316 0" quat="1 1 0 0">
            <joint name="panda_joint3" range="-2.9671 2.9671" actuatorfrcrange="-87 87"/>
            <inertial pos="2.7518e-2 3.9252e-2 -6.6502e-2" mass="3.228604" fullinertia="3.7242e-2 3.6155e-2 1.083e-2 -4.761e-3 -1.1396e-2 -1.2805e-2"/>
            <body name="panda_link4" pos="0.0825 0 0" quat="1 1 0 0">
              <joint name="panda_joint4" range="-3.1416 0.0" actuatorfrcrange="-87 87"/>
              <inertial pos="-5.317e-2 1.04419e-1 2.7454e-2" mass="3.587895" fullinertia="2.5853e-2 1.9552e-2 2.8323e-2 7.796e-3 -1.332e-3 8.641e-3"/>
              <body name="panda_link5" pos="-0.0825 0.384 0" quat="1 -1 0 0">
                <joint name="panda_joint5" range="-2.9671 2.9671" actuatorfrcrange="-12 12"/>
                <inertial pos="-1.1953e-2 4.1065e-2 -3.8437e-2" mass="1.225946" fullinertia="3.5549e-2 2.9474e-2 8.627e-3 -2.117e-3 -4.037e-3 2.29e-4"/>
                <body name="panda_link6" pos="0 0 0" quat="1 1 0 0">
                  <joint name="panda_joint6" range="-0.0873 3.8223" actuatorfrcrange="-12 12"/>
                  <inertial pos="6.0149e-2 -1.4117e-2 -1.0517e-2" mass="1.666555" fullinertia="1.964e-3 4.354e-3 5.433e-3 1.09e-4 -1.158e-3 3.41e-4"/>
                  <body name="panda_link7" pos="0.088 0 0" quat="1 1 0 0">
                    <joint name="panda_joint7" range="-2.9671 2.9671" actuatorfrcrange="-12 12"/>
                    <inertial pos="1.0517e-2 -4.252e-3 6.1597e-2" mass="0.735522" fullinertia="1.2516e-2 1.0027e-2 4.815e-3 -4.28e-4 -1.196e-3 -7.41e-4"/>
                    <site name="panda_link8" pos="0 0 0.107"/>
                    <body name="panda_hand" pos="0 0 0.107" quat="0.9238795325112867 0 0 -0.3826834323650898">
                      <inertial pos="0 0 0.04" mass="0.81" diaginertia="0 0 0"/>
                      <body name="panda_leftfinger" pos="0 0 0.0584">
                        <inertial pos="0 0.01 0.02" mass="0.1" diaginertia="0 0 0"/>
                      </body>
                      <body name="panda_rightfinger" pos="0 0 0.0584">
                        <inertial pos="0 -0.01 0.02" mass="0.1" diaginertia="0 0 0"/>
                      </body>
                      <site name="panda_tcp" pos="0 0 0.1034"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
