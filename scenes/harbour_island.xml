<!-- A harbour entrance with an island in it: the paper's four USVs, leaders as vessels heading
     east at 0.5 m/s between two breakwaters, and an island (a cylinder, 1.5 m in radius) on the
     course of usv2 and of usv3 behind it. Every vessel runs the safety filter (cbf: 0.3 m between
     footprints), so each goes round the island and takes its place again. Without it
     (flotilla run ... safety none), both hulls run through the island. -->
<mujoco model="harbour_island">
  <include file="../models/common.xml"/>
  <include file="../models/paper_usv.xml"/>

  <worldbody>
    <light pos="0 0 30" dir="0 0 -1" directional="true"/>
    <geom name="sea" type="plane" size="200 200 0.1" rgba="0.75 0.85 0.92 1" contype="0" conaffinity="0"/>
    <geom name="breakwater_north" type="box" size="1 3 0.5" pos="22 17 0" rgba="0.55 0.5 0.45 1" contype="0" conaffinity="0"/>
    <geom name="breakwater_south" type="box" size="1 3 0.5" pos="22 -2 0" rgba="0.55 0.5 0.45 1" contype="0" conaffinity="0"/>
    <geom name="island" type="cylinder" size="1.5 0.5" pos="30 11.6 0" rgba="0.45 0.6 0.35 1" contype="0" conaffinity="0"/>
    <body name="usv1" pos="3.6 5 0" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="usv1"/>
    </body>
    <body name="usv2" pos="3.6 10 0" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="usv2"/>
    </body>
    <body name="usv3" pos="-2 10.6 0" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="usv3"/>
    </body>
    <body name="usv4" pos="-2 4.4 0" childclass="paper_usv">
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
    <text name="flotilla/leader_motion" data="vessel"/>
    <numeric name="flotilla/v0" data="0.5 0"/>
    <text name="flotilla/law" data="velocity"/>
    <numeric name="flotilla/velocity_gains" data="3 1.5 0.15 2"/>
    <numeric name="flotilla/no_velocity_gains" data="0.5 5 5 5"/>
    <numeric name="flotilla/leader_gains" data="3 1.5 0.15 2"/>
    <numeric name="flotilla/duration" data="140"/>
    <text name="flotilla/obstacles" data="breakwater_north breakwater_south island"/>
    <text name="flotilla/safety" data="cbf"/>
    <numeric name="flotilla/safety_distance" data="0.3"/>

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
  </custom>
</mujoco>
