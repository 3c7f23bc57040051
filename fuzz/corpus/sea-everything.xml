<!-- Four CyberShip II (models/cybership2.xml: Skjetne, Smogeli and Fossen 2004, with its full
     nonlinear damping) in the paper's formation: usv1 and usv2 leaders, triangles 214 and 243 as in
     paper_four_usv.xml, hand points where that scene has them. The hand point is 12 m ahead of
     the 1.255 m hull (the internal-stability remark needs l > 8.15 m with this D_L), so the bodies
     sit 12 m behind; v0 = (0.1, 0.025) m/s, within the remark's 0.133 m/s. Followers start 2.5-4 m
     from their desired hand points, turned away. The paper's gains, unchanged; both laws converge
     (README, "Seas and hulls"). 60 s. -->
<mujoco model="cybership2_four">
  <include file="../models/common.xml"/>
  <include file="../models/cybership2.xml"/>

  <worldbody>
    <light pos="0 0 30" dir="0 0 -1" directional="true"/>
    <geom name="sea" type="plane" size="200 200 0.1" rgba="0.75 0.85 0.92 1" contype="0" conaffinity="0"/>
    <body name="usv1" pos="-6.6417100017 2.0895724996 0" euler="0 0 14.0362434679" childclass="cybership2">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="usv1"/>
    </body>
    <body name="usv2" pos="-6.6417100017 7.0895724996 0" euler="0 0 14.0362434679" childclass="cybership2">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="usv2"/>
    </body>
    <body name="usv3" pos="-12.3923048454 18.0000000000 0" euler="0 0 -30" childclass="cybership2">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="usv3"/>
    </body>
    <body name="usv4" pos="-10.6925333174 -5.7134513162 0" euler="0 0 40" childclass="cybership2">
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
    <numeric name="flotilla/v0" data="0.1 0.025"/>
    <numeric name="flotilla/current" data="0.05 104"/>
    <numeric name="flotilla/current_variation" data="0.1 0.02 0 0.2 0.5"/>
    <numeric name="flotilla/wind" data="3 104"/>
    <numeric name="flotilla/wind_gusts" data="0.2 1 0 8 0.5"/>
    <numeric name="flotilla/waves" data="0.05 1.5 3.3 104"/>
    <numeric name="flotilla/wave_harmonics" data="20"/>
    <numeric name="flotilla/seed" data="3"/>
    <numeric name="flotilla/actuators/F_min" data="-2"/>
    <numeric name="flotilla/actuators/F_max" data="300"/>
    <numeric name="flotilla/actuators/tau" data="0.1"/>
    <numeric name="usv3/actuators/T_rate" data="50"/>
    <numeric name="flotilla/control_rate" data="20"/>
    <numeric name="flotilla/sensor_noise" data="0.01 0.01 0 0 0"/>
    <numeric name="flotilla/links" data="0.05 0 0.05 0"/>
    <numeric name="flotilla/link/usv3/usv4" data="0 0 0 0"/>
    <numeric name="flotilla/settle_thresholds" data="0.5 0.05"/>
    <numeric name="flotilla/hull_error" data="0.2"/>
    <text name="usv3/nominal_hull" data="cybership2"/>
    <text name="flotilla/law" data="velocity-adaptive"/>
    <numeric name="flotilla/velocity_adaptive_gains" data="3 1.5 0.15 1 0.005 0 0"/>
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

    <!-- small disturbances for a 25.8 kg model ship: w_u = 0.5 + 0.3 sin 2t N, w_r = 0.05 + 0.03 sin 2t N m -->
    <numeric name="usv3/w_u" data="0.5  0.3 2 0"/>
    <numeric name="usv3/w_r" data="0.05  0.03 2 0"/>
    <numeric name="usv4/w_u" data="0.5  0.3 2 0"/>
    <numeric name="usv4/w_r" data="0.05  0.03 2 0"/>
  </custom>
</mujoco>
