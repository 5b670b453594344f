<!-- The two-object study: the open floor with the blue marker (fits the gripper, slides) and the red drum
     (too wide for the gripper, pushed by the paddles' tips). -->
<mujoco model="pioneer_two_objects">
  <include file="pioneer.xml"/>
  <include file="marker.xml"/>
  <include file="drum.xml"/>
  <option timestep="0.005" integrator="implicitfast"/>
  <visual><headlight ambient="0.5 0.5 0.5" diffuse="0.4 0.4 0.4"/></visual>
  <worldbody>
    <light name="sun" pos="0 0 4" dir="0.3 0.2 -1" directional="true" diffuse="0.6 0.6 0.6"/>
    <geom name="floor" type="plane" size="20 20 0.1" rgba="0.55 0.53 0.5 1" group="3"/>
  </worldbody>
</mujoco>
