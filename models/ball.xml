<!--
  A FIFA size-5 ball: radius 0.11 m, 0.43 kg (MuJoCo gives a sphere the solid-ball inertia).
  condim 3, no rolling friction: MuJoCo's rolling friction makes a ball hop (PHYSICS-NOTES), so the
  Coulomb-like rolling resistance is a force that pursuit_mj.ball applies each physics step.
-->
<mujoco model="ball">
  <asset>
    <texture name="ball" type="cube" builtin="checker" rgb1="0.95 0.95 0.95" rgb2="0.1 0.1 0.1"
             width="64" height="64"/>
    <material name="ball" texture="ball"/>
  </asset>
  <worldbody>
    <body name="ball" pos="5.3645 2.5 0.11">
      <freejoint name="ball_root"/>
      <geom name="ball" type="sphere" size="0.11" mass="0.43" condim="3" friction="0.6 0.005 0.0001"
            material="ball"/>
      <site name="ball_centre" size="0.01" rgba="1 0 0 0"/>
    </body>
  </worldbody>
</mujoco>
