<!--
  The second object of the two-object scene: a red box, 0.30 m square and 0.20 m tall, 1.5 kg. It is
  wider than the gripper's 0.20 m opening however it turns (its narrowest width is 0.30 m), so it never
  breaks the beam: the paddles' tips push it along its face instead. Colour rgb (217, 38, 31)/255 has
  hue 2 deg, 148 deg from the marker's 214 deg; nothing else the webcam sees is saturated.
-->
<mujoco model="box">
  <worldbody>
    <body name="box" pos="3 3 0.1">
      <freejoint name="box_root"/>
      <geom name="box" type="box" size="0.15 0.15 0.1" mass="1.5" group="2"
            rgba="0.851 0.149 0.122 1" friction="0.5 0.01 0.001"/>
    </body>
  </worldbody>
</mujoco>
