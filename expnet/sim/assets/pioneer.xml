<!--
  Pioneer 3-DX with gripper, webcam and Hokuyo URG-04LX: the robot alone, included by the scenes.

  Numbers and their sources (public data sheets of the MobileRobots Pioneer 3-DX and its gripper):
    body 455 mm long, 381 mm wide, 237 mm tall, 9 kg          -> chassis box + wheel masses (~9.4 kg)
    drive wheels 195 mm diameter (r = 0.0975; we use 0.095, worn tyres), track 0.316 m
    rear caster: frictionless sphere (condim 1, priority 1: a contact takes the condim and friction of
      its higher-priority geom, else the larger of the two, which would be the floor's 1.0), centre
      of mass behind the axle so it rests on it
    2-DOF gripper at the front: paddles 0.2 m apart (inner faces at y = +-0.10), break-beam between them
  Our choices (no source found; calibrated, see docs/simulation.md):
    webcam (Logitech Pro 9000, 320x240) on a mast 0.55 m above the floor, 0.15 m ahead of the axle,
    pitched 42 deg down, fovy 50 deg: diagonal 75.7 deg, the Pro 9000's published ~75 deg. The bottom
    row sees the marker between the paddles (0.13 m up), the top row the floor 1.95 m ahead, and the
    whole-height blob of the marker is >= 500 px out to 1.5 m.
    laser 0.30 m above the floor at the front of the body.

  Geom groups (used by the sensors' ray masks): 0 robot, 1 walls, 2 the object.
  Body frame: origin on the wheel axle, x forward, y left, z up; the free joint's z is the axle height.
-->
<mujoco model="pioneer3dx">
  <default>
    <default class="pioneer">
      <geom group="0" contype="1" conaffinity="1" friction="0.8 0.01 0.001"/>
      <default class="wheel">
        <geom type="cylinder" size="0.095 0.024" zaxis="0 1 0" condim="3" friction="1.2 0.005 0.0001" rgba="0.1 0.1 0.1 1" mass="0.2"/>
        <joint type="hinge" axis="0 1 0" damping="0.02" armature="0.01"/>
      </default>
      <default class="paddle">
        <geom type="box" rgba="0.15 0.15 0.15 1" mass="0.05" friction="0.4 0.01 0.001"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="pioneer" pos="0 0 0.095" childclass="pioneer">
      <freejoint name="pioneer_root"/>
      <geom name="chassis" type="box" size="0.2275 0.13 0.06" pos="-0.02 0 0.08" rgba="0.75 0.1 0.1 1" mass="8.4"/>
      <geom name="caster" type="sphere" size="0.045" pos="-0.19 0 -0.05" condim="1" priority="1" friction="0 0 0" rgba="0.2 0.2 0.2 1" mass="0.1"/>
      <!-- gripper: a back plate and two paddles, 0.015..0.095 m above the floor -->
      <geom name="gripper_back" class="paddle" size="0.006 0.11 0.04" pos="0.236 0 -0.04"/>
      <geom name="paddle_left" class="paddle" size="0.09 0.0075 0.04" pos="0.33 0.1075 -0.04"/>
      <geom name="paddle_right" class="paddle" size="0.09 0.0075 0.04" pos="0.33 -0.1075 -0.04"/>
      <site name="beam_left" pos="0.32 0.099 -0.05" size="0.005" group="5"/>
      <site name="beam_right" pos="0.32 -0.099 -0.05" size="0.005" group="5"/>
      <!-- camera: looks along -z of its frame; xyaxes: image right = -y, image up = (sin 42, 0, cos 42) -->
      <camera name="webcam" pos="0.15 0 0.455" xyaxes="0 -1 0 0.6691 0 0.7431" fovy="50"/>
      <site name="laser" pos="0.18 0 0.205" size="0.02" group="5"/>
      <body name="left_wheel" pos="0 0.158 0">
        <joint name="left_wheel" class="wheel"/>
        <geom class="wheel"/>
      </body>
      <body name="right_wheel" pos="0 -0.158 0">
        <joint name="right_wheel" class="wheel"/>
        <geom class="wheel"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- wheel speed servos, like the P3-DX firmware's PID (docs/simulation.md): the activation
      integrates the speed set-point (rad/s) into an angle the wheel's hinge is held to, so the wheel
      turns at the set-point under load. Torque limited to what the motors give at the wheel.
      I = 0.052 kg m² is what a wheel drives when it rolls the robot: its own 0.0009, the armature's
      0.01 and half the robot's 9.05 kg at its rim, 0.041. kv = I / 0.01 s = 5 N m s/rad: a time
      constant of two 5 ms physics steps, the shortest the integrator follows; kp = kv² / 4I = 120
      N m/rad: critically damped. -->
    <intvelocity name="left_wheel" joint="left_wheel" kp="120" kv="5" forcerange="-15 15" ctrlrange="-12 12" actrange="-1e9 1e9"/>
    <intvelocity name="right_wheel" joint="right_wheel" kp="120" kv="5" forcerange="-15 15" ctrlrange="-12 12" actrange="-1e9 1e9"/>
  </actuator>
</mujoco>
