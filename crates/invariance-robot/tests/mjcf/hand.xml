<!-- Included by tree.xml: a hand with two fingers on a wrist (class wrist). -->
<mujoco>
  <body name="left_hand" pos="0.3 0 0" childclass="wrist">
    <joint name="left_wrist" axis="0 1 0"/>
    <geom type="box" size="0.04 0.05 0.02" pos="0.04 0 0"/>
    <body name="finger_a" pos="0.08 0.03 0" childclass="finger">
      <joint name="finger_a_slide" axis="0 1 0"/>
      <geom type="box" size="0.02 0.005 0.01" pos="0.02 0 0"/>
    </body>
    <body name="finger_b" pos="0.08 -0.03 0">
      <joint name="finger_b_slide" class="finger" axis="0 -1 0"/>
      <geom type="box" size="0.02 0.005 0.01" pos="0.02 0 0"/>
      <site name="finger_b_tip" pos="0.04 0 0"/>
    </body>
  </body>
</mujoco>
