<!-- A heterogeneous fleet: three paper USVs and three monohull ships (Do, Jiang and Pan 2004), angles given per triangle. The monohulls carry smaller disturbances. 60 s: the slowest mode of L_ff (0.137) is slow. -->
<mujoco model="heterogeneous_six">
  <include file="../models/common.xml"/>
  <include file="../models/monohull_ship.xml"/>
  <include file="../models/paper_usv.xml"/>
  <worldbody>
    <light pos="0 0 40" dir="0 0 -1" directional="true"/>
    <geom name="sea" type="plane" size="300 300 0.1" rgba="0.75 0.85 0.92 1" contype="0" conaffinity="0"/>
    <body name="usv_a" pos="-1.3281566173 -0.4427188724 0" euler="0 0 18.434948822922" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="usv_a"/>
    </body>
    <body name="usv_b" pos="-1.3281566173 7.5572811276 0" euler="0 0 18.434948822922" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="usv_b"/>
    </body>
    <body name="ship_c" pos="-5.1345162096 -3.7426874171 0" euler="0 0 41.902155523855" childclass="monohull_ship">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="ship_c"/>
    </body>
    <body name="ship_d" pos="-10.4976799472 5.8251812319 0" euler="0 0 -0.635332541505" childclass="monohull_ship">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="ship_d"/>
    </body>
    <body name="usv_e" pos="-6.0467401932 9.9786111020 0" euler="0 0 16.055289388078" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="usv_e"/>
    </body>
    <body name="ship_f" pos="-13.9020361811 4.8661731804 0" euler="0 0 40.046135697961" childclass="monohull_ship">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="ship_f"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="usv_a/F" site="usv_a" class="vessel_surge_force"/>
    <motor name="usv_a/T" site="usv_a" class="vessel_yaw_moment"/>
    <motor name="usv_b/F" site="usv_b" class="vessel_surge_force"/>
    <motor name="usv_b/T" site="usv_b" class="vessel_yaw_moment"/>
    <motor name="ship_c/F" site="ship_c" class="vessel_surge_force"/>
    <motor name="ship_c/T" site="ship_c" class="vessel_yaw_moment"/>
    <motor name="ship_d/F" site="ship_d" class="vessel_surge_force"/>
    <motor name="ship_d/T" site="ship_d" class="vessel_yaw_moment"/>
    <motor name="usv_e/F" site="usv_e" class="vessel_surge_force"/>
    <motor name="usv_e/T" site="usv_e" class="vessel_yaw_moment"/>
    <motor name="ship_f/F" site="ship_f" class="vessel_surge_force"/>
    <motor name="ship_f/T" site="ship_f" class="vessel_yaw_moment"/>
  </actuator>
  <custom>
    <text name="flotilla/leaders" data="usv_a usv_b"/>
    <text name="flotilla/leader_motion" data="prescribed"/>
    <numeric name="flotilla/v0" data="0.3 0.1"/>
    <text name="flotilla/law" data="velocity"/>
    <numeric name="flotilla/velocity_gains" data="3 1.5 0.15 2"/>
    <numeric name="flotilla/no_velocity_gains" data="0.5 5 5 5"/>
    <numeric name="flotilla/leader_gains" data="3 1.5 0.15 2"/>
    <numeric name="flotilla/duration" data="60"/>
    <!-- triangles: vertices i j k, clockwise in the shape -->
    <tuple name="flotilla/triangle/1">
      <element objtype="body" objname="usv_a" prm="54.462322208"/>
      <element objtype="body" objname="ship_d" prm="58.7362683056"/>
      <element objtype="body" objname="usv_b" prm="66.8014094864"/>
    </tuple>
    <tuple name="flotilla/triangle/2">
      <element objtype="body" objname="usv_a" prm="62.1027289691"/>
      <element objtype="body" objname="ship_c" prm="70.5599651718"/>
      <element objtype="body" objname="ship_d" prm="47.3373058591"/>
    </tuple>
    <tuple name="flotilla/triangle/3">
      <element objtype="body" objname="usv_b" prm="49.7636416907"/>
      <element objtype="body" objname="ship_d" prm="57.3390872783"/>
      <element objtype="body" objname="usv_e" prm="72.8972710309"/>
    </tuple>
    <tuple name="flotilla/triangle/4">
      <element objtype="body" objname="ship_c" prm="33.4762782961"/>
      <element objtype="body" objname="ship_f" prm="60.708637829"/>
      <element objtype="body" objname="ship_d" prm="85.8150838749"/>
    </tuple>
    <tuple name="flotilla/triangle/5">
      <element objtype="body" objname="ship_d" prm="110.772254682"/>
      <element objtype="body" objname="ship_f" prm="38.088772881"/>
      <element objtype="body" objname="usv_e" prm="31.138972437"/>
    </tuple>
    <numeric name="ship_c/w_u" data="20  10 1.5 0"/>
    <numeric name="ship_c/w_r" data="10  5 3 0.5"/>
    <numeric name="ship_d/w_u" data="20  10 1.5 0"/>
    <numeric name="ship_d/w_r" data="10  5 3 0.5"/>
    <numeric name="usv_e/w_u" data="50  30 2 0  30 10 0"/>
    <numeric name="usv_e/w_r" data="100  60 2 0  40 10 0"/>
    <numeric name="ship_f/w_u" data="20  10 1.5 0"/>
    <numeric name="ship_f/w_r" data="10  5 3 0.5"/>
  </custom>
</mujoco>
