<!--
  The object: a blue plastic marker the robot can push (paper §3.3.1, Figure 1). A cylinder 0.12 m across
  and 0.30 m tall, 0.2 kg (it fits the 0.2 m gripper): large enough that its blob is >= 500 px (Table 4's F_min) out to 1.5 m in a
  320x240 image. Colour rgb (40, 122, 230)/255 has hue 214 deg (Table 4's F_hue).
-->
<mujoco model="marker">
  <worldbody>
    <body name="marker" pos="0.8 0 0.15">
      <freejoint name="marker_root"/>
      <geom name="marker" type="cylinder" size="0.06 0.15" mass="0.2" group="2"
            rgba="0.157 0.478 0.902 1" friction="0.5 0.01 0.001"/>
    </body>
  </worldbody>
</mujoco>
