<!-- TMaze: continuous point-mass T-maze of transfer-tasks.md (thesis 4.3.3, after Khetarpal et al.
     2020) for MuJoCo 2.2.2. Ball: sphere r 0.03 on slide joints x, y (damping 1, ref chosen so
     that qpos = world (x, y); qpos0 = start (0, -0.1)); two motors ctrlrange +-1; no gravity;
     timestep 0.01, Euler. Walls: capsules r 0.02 in the ball's plane (z = 0.03). The floor and
     the goal markers (sites: half-width 0.1 boxes = reach regions) do not collide.
     Contacts are frictionless (condim 1: the ball slides along walls; the spec leaves this open). -->
<mujoco model="tmaze">
  <compiler angle="radian" inertiafromgeom="true"/>
  <option gravity="0 0 0" integrator="Euler" timestep="0.01"/>
  <default>
    <joint limited="false"/>
    <geom contype="1" conaffinity="1" condim="1"/>
    <motor ctrllimited="true" ctrlrange="-1 1" gear="1"/>
  </default>
  <worldbody>
    <light diffuse="1 1 1" dir="0 0 -1" directional="true" pos="0 0 2"/>
    <geom conaffinity="0" contype="0" name="floor" pos="0 0 0" rgba="0.8 0.9 0.8 1" size="1 1 0.1" type="plane"/>
    <!-- walls (capsules of radius 0.02) -->
    <geom fromto="-0.1 -0.2 0.03 0.1 -0.2 0.03" name="wall_bottom" rgba="0.4 0.4 0.4 1" size="0.02" type="capsule"/>
    <geom fromto="0.1 -0.2 0.03 0.1 0.2 0.03" name="wall_stem_right" rgba="0.4 0.4 0.4 1" size="0.02" type="capsule"/>
    <geom fromto="-0.1 -0.2 0.03 -0.1 0.2 0.03" name="wall_stem_left" rgba="0.4 0.4 0.4 1" size="0.02" type="capsule"/>
    <geom fromto="0.1 0.2 0.03 0.4 0.2 0.03" name="wall_bar_floor_right" rgba="0.4 0.4 0.4 1" size="0.02" type="capsule"/>
    <geom fromto="-0.4 0.2 0.03 -0.1 0.2 0.03" name="wall_bar_floor_left" rgba="0.4 0.4 0.4 1" size="0.02" type="capsule"/>
    <geom fromto="0.4 0.2 0.03 0.4 0.45 0.03" name="wall_bar_end_right" rgba="0.4 0.4 0.4 1" size="0.02" type="capsule"/>
    <geom fromto="-0.4 0.2 0.03 -0.4 0.45 0.03" name="wall_bar_end_left" rgba="0.4 0.4 0.4 1" size="0.02" type="capsule"/>
    <geom fromto="-0.4 0.45 0.03 0.4 0.45 0.03" name="wall_top" rgba="0.4 0.4 0.4 1" size="0.02" type="capsule"/>
    <!-- goal markers (sites never collide) -->
    <site name="goal_right" pos="0.3 0.3 0.03" rgba="0.2 0.8 0.2 0.4" size="0.1 0.1 0.005" type="box"/>
    <site name="goal_left" pos="-0.3 0.3 0.03" rgba="0.8 0.2 0.2 0.4" size="0.1 0.1 0.005" type="box"/>
    <body name="ball" pos="0 -0.1 0.03">
      <joint axis="1 0 0" damping="1" name="ball_x" pos="0 0 0" ref="0" type="slide"/>
      <joint axis="0 1 0" damping="1" name="ball_y" pos="0 0 0" ref="-0.1" type="slide"/>
      <geom name="ball" rgba="0.2 0.2 0.9 1" size="0.03" type="sphere"/>
    </body>
  </worldbody>
  <actuator>
    <motor joint="ball_x" name="ball_x"/>
    <motor joint="ball_y" name="ball_y"/>
  </actuator>
</mujoco>
