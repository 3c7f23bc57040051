<!-- Four Otter USVs (models/otter.xml) in the paper's formation (as paper_four_usv.xml), each
     with its twin propellers: the laws' (F, T) is allocated to them and saturated there
     (about 240 N forward, 133 N reverse, 74 N m of yaw moment at most; shafts of 0.1 s). Hand
     points where the paper has them, 1 m ahead of the hulls; v0 = (0.4, 0.1) m/s; the paper's
     disturbances scaled to the Otter's mass; the paper's gains. 60 s. -->
<mujoco model="otter_four">
  <include file="../models/common.xml"/>
  <include file="../models/otter.xml"/>

  <worldbody>
    <light pos="0 0 30" dir="0 0 -1" directional="true"/>
    <geom name="sea" type="plane" size="200 200 0.1" rgba="0.75 0.85 0.92 1" contype="0" conaffinity="0"/>
    <body name="usv1" pos="4.0298574999 4.7574643750 0" euler="0 0 14.0362434679" childclass="otter">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="usv1"/>
    </body>
    <body name="usv2" pos="4.0298574999 9.7574643750 0" euler="0 0 14.0362434679" childclass="otter">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="usv2"/>
    </body>
    <body name="usv3" pos="-2.8660254038 12.5000000000 0" euler="0 0 -30" childclass="otter">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="usv3"/>
    </body>
    <body name="usv4" pos="-2.2660444431 1.3572123903 0" euler="0 0 40" childclass="otter">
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
    <text name="flotilla/leader_motion" data="prescribed"/>
    <numeric name="flotilla/v0" data="0.4 0.1"/>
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

    <!-- the paper's disturbances scaled to an 85 kg boat: w_u = 20 + 12 sin 2t + 12 sin 10t N,
         w_r = 10 + 6 sin 2t + 4 sin 10t N m -->
    <numeric name="usv3/w_u" data="20  12 2 0  12 10 0"/>
    <numeric name="usv3/w_r" data="10  6 2 0  4 10 0"/>
    <numeric name="usv4/w_u" data="20  12 2 0  12 10 0"/>
    <numeric name="usv4/w_r" data="10  6 2 0  4 10 0"/>
  </custom>
</mujoco>
