<!-- The paper's four USVs (scenes/paper_four_usv.xml), the leaders moving at the paper's v0
     while the formation rotates about the leaders' centroid at 0.01 rad/s and shrinks to half its
     size and back (scale 0.75 + 0.25 sin(2π t / 60 + π/2): 1 at t = 0, 0.5 at 30 s, 1 at 60 s),
     passing through a narrow channel (drawn; the vessels do not touch it). -->
<mujoco model="paper_rotate_scale">
  <include file="../models/common.xml"/>
  <include file="../models/paper_usv.xml"/>

  <worldbody>
    <light pos="0 0 30" dir="0 0 -1" directional="true"/>
    <geom name="sea" type="plane" size="200 200 0.1" rgba="0.75 0.85 0.92 1" contype="0" conaffinity="0"/>
    <!-- the channel, for the eye only (no contacts): 4.9 m wide, where the formation is at half
         size, between the envelope of the vessels' hulls over a run with law 2 and a 0.1-0.3 m margin -->
    <geom name="channel_south" type="box" pos="15.4253 7.3610 0.15" size="2.25 0.15 0.15" euler="0 0 14.036243" rgba="0.45 0.42 0.38 1" contype="0" conaffinity="0"/>
    <geom name="channel_north" type="box" pos="14.1641 12.4057 0.15" size="2.25 0.15 0.15" euler="0 0 14.036243" rgba="0.45 0.42 0.38 1" contype="0" conaffinity="0"/>
    <body name="usv1" pos="3.6418004998 4.6604501249 0" euler="0 0 14.036243467926479" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="usv1"/>
    </body>
    <body name="usv2" pos="3.6418004998 9.6604501249 0" euler="0 0 14.036243467926479" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="usv2"/>
    </body>
    <body name="usv3" pos="-3 12 0" euler="0 0 -30" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="usv3"/>
    </body>
    <body name="usv4" pos="-3.5 2 0" euler="0 0 40" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="usv4"/>
    </body>
  </worldbody>

  <actuator>
    <motor name="usv1/F" site="usv1" class="vessel_surge_force"/>
    <motor name="usv1/T" site="usv1" class="vessel_yaw_moment"/>
    <motor name="usv2/F" site="usv2" class="vessel_surge_force"/>
    <motor name="usv2/T" site="usv2" class="vessel_yaw_moment"/>
    <motor name="usv3/F" site="usv3" class="vessel_surge_force"/>
    <motor name="usv3/T" site="usv3" class="vessel_yaw_moment"/>
    <motor name="usv4/F" site="usv4" class="vessel_surge_force"/>
    <motor name="usv4/T" site="usv4" class="vessel_yaw_moment"/>
  </actuator>

  <custom>
    <text name="flotilla/leaders" data="usv1 usv2"/>
    <!-- the channel the formation shrinks to pass: its walls are obstacles, contacts with them are counted -->
    <text name="flotilla/obstacles" data="channel_south channel_north"/>
    <text name="flotilla/leader_motion" data="prescribed"/>
    <numeric name="flotilla/v0" data="0.4 0.1"/>
    <numeric name="flotilla/rotation_rate" data="0.01"/>
    <numeric name="flotilla/scale_sine" data="0.75 0.25 0.10471975511965977 1.5707963267948966"/>
    <text name="flotilla/law" data="velocity"/>
    <!-- law 1: k k_P k_I gamma; law 2: k1 k2 k3 gamma (the paper's values) -->
    <numeric name="flotilla/velocity_gains" data="3 1.5 0.15 2"/>
    <numeric name="flotilla/no_velocity_gains" data="0.5 5 5 5"/>
    <!-- leaders' own tracking controller, used when leader_motion is "vessel" -->
    <numeric name="flotilla/leader_gains" data="3 1.5 0.15 2"/>
    <numeric name="flotilla/boundary_layer" data="0"/>
    <numeric name="flotilla/duration" data="60"/>

    <!-- Δ214 and Δ243: vertices i j k (clockwise) with the interior angle at each, in degrees -->
    <tuple name="flotilla/triangle/214">
      <element objtype="body" objname="usv2" prm="45"/>
      <element objtype="body" objname="usv1" prm="90"/>
      <element objtype="body" objname="usv4" prm="45"/>
    </tuple>
    <tuple name="flotilla/triangle/243">
      <element objtype="body" objname="usv2" prm="45"/>
      <element objtype="body" objname="usv4" prm="45"/>
      <element objtype="body" objname="usv3" prm="90"/>
    </tuple>

    <!-- w_u = 50 + 30 sin 2t + 30 sin 10t N, w_v = 0, w_r = 100 + 60 sin 2t + 40 sin 10t N m:
         constant, then amplitude, frequency (rad/s), phase per sinusoid -->
    <numeric name="usv3/w_u" data="50  30 2 0  30 10 0"/>
    <numeric name="usv3/w_r" data="100  60 2 0  40 10 0"/>
    <numeric name="usv4/w_u" data="50  30 2 0  30 10 0"/>
    <numeric name="usv4/w_r" data="100  60 2 0  40 10 0"/>
  </custom>
</mujoco>
