<!--
  A RoboCup middle-size-league differential-drive robot: 0.52 m square footprint, 0.7 m tall,
  about 30 kg with its centre of mass near axle height, two driven sphere wheels (radius 0.07 m,
  track 0.38 m) with velocity actuators, two frictionless casters, and a front dribbler site where
  a held ball sits. The robot alone: no floor, no free joint. scene.xml attaches it (twice) below
  a body that carries the free joint and the team marker, with a name prefix per robot.
  Geometry that Python needs (wheel radius, track) is read from the compiled model, never copied.
-->
<mujoco model="msl_robot">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="msl_robot">
      <geom material="shell"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" mass="0"/>
      </default>
      <default class="collision">
        <geom group="3"/>
        <default class="wheel">
          <geom type="sphere" size="0.07" mass="1.0" friction="1.2 0.005 0.0001" material="tyre"/>
        </default>
        <default class="caster">
          <!-- condim 1 and priority 1: the casters slide without friction whatever they touch.
               They sit 1 mm above the floor (like sprung casters) so that the driven wheels carry
               the robot's weight and their traction; the robot tips onto one only when it pitches. -->
          <geom type="sphere" size="0.03" mass="0.2" condim="1" priority="1" friction="0 0 0"/>
        </default>
      </default>
      <default class="drive">
        <!-- armature: the motor and gearbox's reflected inertia (kg m^2). Without it a wheel's
             tangential contact is a soft spring on a 1 kg wheel, and the heavy chassis yaws
             past the commanded turn rate (25 % on a step) while the tyres creep. -->
        <joint type="hinge" axis="0 1 0" damping="0.01" armature="0.1"/>
        <!-- Wheel angular velocity in rad/s; the force range (N m) keeps a step command from
             flipping the robot and gives 0 to 1.5 m/s in about 0.4 s. -->
        <velocity kv="20" ctrlrange="-30 30" forcerange="-10 10"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="shell" rgba="0.15 0.15 0.17 1"/>
    <material name="tyre" rgba="0.05 0.05 0.05 1"/>
    <material name="frame" rgba="0.55 0.57 0.6 1"/>
  </asset>

  <worldbody>
    <body name="chassis" childclass="msl_robot">
      <!-- Light shell that collides; the ballast below carries most of the mass, low. -->
      <geom name="shell" class="collision" type="box" size="0.25 0.25 0.31" pos="0 0 0.35" mass="6"/>
      <geom name="ballast" class="visual" type="box" size="0.2 0.15 0.03" pos="0 0 0.07" mass="21.6"
            material="frame"/>
      <geom name="shell_visual" class="visual" type="box" size="0.25 0.25 0.31" pos="0 0 0.35"/>
      <geom name="mast_visual" class="visual" type="cylinder" size="0.04 0.04" pos="0 0 0.7"
            material="frame"/>
      <geom name="caster_front" class="caster" pos="0.18 0 0.031"/>
      <geom name="caster_rear" class="caster" pos="-0.18 0 0.031"/>
      <site name="imu" pos="0 0 0.07" size="0.01" group="4"/>
      <!-- Where a held ball's centre sits: 4.5 mm ahead of the front face, ball radius 0.11 m up. -->
      <site name="dribbler" pos="0.3645 0 0.11" size="0.02" group="4" rgba="1 1 0 0.3"/>
      <body name="left_wheel" pos="0 0.19 0.07">
        <joint name="left_wheel" class="drive"/>
        <geom name="left_wheel" class="wheel"/>
      </body>
      <body name="right_wheel" pos="0 -0.19 0.07">
        <joint name="right_wheel" class="drive"/>
        <geom name="right_wheel" class="wheel"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <velocity name="left_wheel" class="drive" joint="left_wheel"/>
    <velocity name="right_wheel" class="drive" joint="right_wheel"/>
  </actuator>

  <sensor>
    <velocimeter name="velocimeter" site="imu"/>
    <gyro name="gyro" site="imu"/>
    <framepos name="position" objtype="body" objname="chassis"/>
    <framequat name="orientation" objtype="body" objname="chassis"/>
  </sensor>
</mujoco>
