<!--
  The second object of the two-object scene: a red drum, an upright cylinder 0.30 m across and 0.20 m
  tall, 1.5 kg. It is wider than the gripper's 0.20 m opening: pressed against the paddles' tips it
  reaches r - sqrt(r^2 - 0.10^2) = 0.038 m into the gap, short of the break-beam 0.10 m behind the tips,
  so it never breaks the beam (a square box would, with a corner); the tips push it along. Colour rgb
  (217, 38, 31)/255 has hue 2 deg, 148 deg from the marker's 214 deg; nothing else the webcam sees is
  saturated.
-->
<mujoco model="drum">
  <worldbody>
    <body name="drum" pos="3 3 0.1">
      <freejoint name="drum_root"/>
      <geom name="drum" type="cylinder" size="0.15 0.1" mass="1.5" group="2"
            rgba="0.851 0.149 0.122 1" friction="0.5 0.01 0.001"/>
    </body>
  </worldbody>
</mujoco>
