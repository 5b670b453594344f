<!-- Study 3: a 2.5 m x 2.5 m arena walled by large obstacles, the marker at its centre (paper §3.3.3). -->
<mujoco model="pioneer_arena">
  <include file="pioneer.xml"/>
  <include file="marker.xml"/>
  <option timestep="0.005" integrator="implicitfast"/>
  <visual><headlight ambient="0.5 0.5 0.5" diffuse="0.4 0.4 0.4"/></visual>
  <default>
    <default class="wall">
      <geom type="box" group="1" rgba="0.85 0.82 0.7 1"/>
    </default>
  </default>
  <worldbody>
    <light name="sun" pos="0 0 4" dir="0.3 0.2 -1" directional="true" diffuse="0.6 0.6 0.6"/>
    <geom name="floor" type="plane" size="20 20 0.1" rgba="0.55 0.53 0.5 1" group="3"/>
    <geom name="wall_north" class="wall" size="1.35 0.1 0.3" pos="0 1.35 0.3"/>
    <geom name="wall_south" class="wall" size="1.35 0.1 0.3" pos="0 -1.35 0.3"/>
    <geom name="wall_east" class="wall" size="0.1 1.25 0.3" pos="1.35 0 0.3"/>
    <geom name="wall_west" class="wall" size="0.1 1.25 0.3" pos="-1.35 0 0.3"/>
  </worldbody>
</mujoco>
