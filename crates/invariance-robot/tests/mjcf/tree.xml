<!-- A test fixture of invariance-robot: an MJCF tree that uses what the reader
     reads (degrees with a z-y-x Euler sequence, nested default classes with
     childclass, every orientation attribute, joint anchors, two joints in one
     body, ref, armature and damping, full and diagonal inertials, inertias from
     every primitive geom, sites, an include). Compared with MuJoCo in
     python/tests/test_robot_mjcf.py and loaded in tests/mjcf.rs. -->
<mujoco model="tree">
  <compiler angle="degree" eulerseq="zyx" autolimits="true"/>
  <option gravity="0.3 -0.2 -9.7"/>
  <default>
    <joint armature="0.02" damping="0.5"/>
    <geom density="700"/>
    <default class="wrist">
      <joint armature="0.005" damping="0.1" range="-90 90"/>
      <geom density="1200"/>
      <default class="finger">
        <joint type="slide" range="0 0.04" armature="0.001" damping="2"/>
      </default>
    </default>
  </default>
  <worldbody>
    <geom type="plane" size="1 1 0.1"/>
    <site name="origin_marker" pos="0.1 0 0"/>
    <body name="torso" pos="0 0 0.3" euler="10 20 30">
      <joint name="torso_yaw" axis="0 0 1" range="-170 170"/>
      <inertial pos="0.01 0.02 0.1" mass="4" fullinertia="0.09 0.08 0.05 0.004 -0.003 0.002"/>
      <body name="left_upper" pos="0 0.2 0.3" axisangle="1 0 0 -30">
        <joint name="left_shoulder" pos="0.02 0 0" axis="0 1 0" range="-120 120" ref="15"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.04"/>
        <body name="left_fore" pos="0.3 0 0" xyaxes="0 1 0 -1 0 0.2">
          <joint name="left_elbow_a" axis="0 0 1" pos="0 0 0.01"/>
          <joint name="left_elbow_b" axis="1 0 0" pos="0.05 0 0"/>
          <geom type="cylinder" size="0.03 0.12" pos="0.12 0 0" zaxis="1 0 0"/>
          <geom type="sphere" size="0.04" pos="0.25 0 0" mass="0.3"/>
          <include file="hand.xml"/>
        </body>
      </body>
      <body name="right_upper" pos="0 -0.2 0.3" quat="0.7 -0.7 0 0.1">
        <joint name="right_shoulder" axis="0 1 0" range="-120 120" armature="0.03"/>
        <inertial pos="0.15 0 0" quat="0.9 0.1 0.3 -0.2" mass="1.2" diaginertia="0.002 0.011 0.012"/>
        <geom type="box" size="0.15 0.03 0.03" pos="0.15 0 0"/>
        <body name="right_fore" pos="0.3 0 0" childclass="wrist">
          <joint name="right_wrist" axis="0 0 1"/>
          <geom type="ellipsoid" size="0.08 0.03 0.02" pos="0.08 0 0" euler="0 0 15"/>
          <site name="right_tool" pos="0.16 0 0" euler="0 90 0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="torso_yaw" gear="50" ctrlrange="-1 1"/>
    <general joint="left_shoulder" forcerange="-30 40"/>
  </actuator>
</mujoco>
