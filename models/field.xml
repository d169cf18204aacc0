<!--
  The 10 m x 5 m field, x in [0, 10], y in [0, 5], heading 0 toward E's goal at x = 10 whose mouth
  spans y in [1.5, 3.5]. No walls (MSL has none): the floor reaches 2 m beyond the lines so that a
  ball can roll out. Lines are visual only; posts, crossbar and net collide.
-->
<mujoco model="field">
  <default>
    <default class="line">
      <geom type="box" contype="0" conaffinity="0" group="1" material="line" mass="0"/>
    </default>
    <default class="goal">
      <geom type="cylinder" material="post" group="0"/>
    </default>
    <default class="net">
      <geom type="box" material="net" group="0" friction="0.9 0.005 0.0001"/>
    </default>
  </default>

  <asset>
    <!-- A checker of two squares a side, repeated: 64 px draws the same squares as 512 px did,
         and each compiled model (one per game) holds 12 KB of it instead of 786 KB. -->
    <texture name="grass" type="2d" builtin="checker" rgb1="0.16 0.45 0.18" rgb2="0.14 0.42 0.16"
             width="64" height="64"/>
    <material name="grass" texture="grass" texrepeat="14 9"/>
    <material name="line" rgba="0.95 0.95 0.95 1"/>
    <material name="post" rgba="0.97 0.97 0.97 1"/>
    <material name="net" rgba="0.9 0.9 0.9 0.35"/>
  </asset>

  <worldbody>
    <geom name="floor" type="plane" size="7 4.5 0.1" pos="5 2.5 0" material="grass"
          friction="1.0 0.005 0.0001"/>
    <!-- Field lines, 5 cm wide, centred on the boundary. -->
    <geom name="line_near" class="line" size="5.025 0.025 0.001" pos="5 0 0.001"/>
    <geom name="line_far" class="line" size="5.025 0.025 0.001" pos="5 5 0.001"/>
    <geom name="line_own_goal" class="line" size="0.025 2.5 0.001" pos="0 2.5 0.001"/>
    <geom name="line_goal" class="line" size="0.025 2.5 0.001" pos="10 2.5 0.001"/>
    <geom name="line_halfway" class="line" size="0.025 2.5 0.001" pos="5 2.5 0.001"/>
    <geom name="centre_spot" class="line" type="cylinder" size="0.08 0.001" pos="5 2.5 0.001"/>
    <!-- E's goal: posts just outside the mouth, crossbar at 1 m, net 0.6 m deep behind the line. -->
    <geom name="post_right" class="goal" size="0.05 0.5" pos="10.05 1.45 0.5"/>
    <geom name="post_left" class="goal" size="0.05 0.5" pos="10.05 3.55 0.5"/>
    <geom name="crossbar" class="goal" size="0.05 1.05" pos="10.05 2.5 1.0" euler="1.5708 0 0"/>
    <geom name="net_back" class="net" size="0.01 1.05 0.5" pos="10.65 2.5 0.5"/>
    <geom name="net_right" class="net" size="0.3 0.01 0.5" pos="10.35 1.45 0.5"/>
    <geom name="net_left" class="net" size="0.3 0.01 0.5" pos="10.35 3.55 0.5"/>
    <geom name="net_top" class="net" size="0.3 1.05 0.01" pos="10.35 2.5 1.0"/>
  </worldbody>
</mujoco>
