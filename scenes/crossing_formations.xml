<!-- Two formations crossing: the paper's square of four USVs heading east at 0.5 m/s, and the
     same square turned a quarter heading north (leader group "north"), on courses that cross
     8 s after each other's middle. Leaders are vessels; every vessel runs the safety filter
     (cbf, 0.3 m between footprints). Without it (flotilla run ... safety none) hulls meet. -->
<mujoco model="crossing_formations">
  <include file="../models/common.xml"/>
  <include file="../models/paper_usv.xml"/>

  <worldbody>
    <light pos="0 0 30" dir="0 0 -1" directional="true"/>
    <geom name="sea" type="plane" size="200 200 0.1" rgba="0.75 0.85 0.92 1" contype="0" conaffinity="0"/>
    <body name="a1" pos="3.6 5 0" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="a1"/>
    </body>
    <body name="a2" pos="3.6 10 0" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="a2"/>
    </body>
    <body name="a3" pos="-3.4 10.6 0" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="a3"/>
    </body>
    <body name="a4" pos="-3.4 4.4 0" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="a4"/>
    </body>
    <body name="b1" pos="25 -15.4 0" euler="0 0 90" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="b1"/>
    </body>
    <body name="b2" pos="20 -15.4 0" euler="0 0 90" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="b2"/>
    </body>
    <body name="b3" pos="20.6 -22.4 0" euler="0 0 90" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.2 0.6 0.3 1"/><site name="b3"/>
    </body>
    <body name="b4" pos="24.4 -22.4 0" euler="0 0 90" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.2 0.6 0.3 1"/><site name="b4"/>
    </body>
  </worldbody>

  <actuator>
    <motor name="a1/F" site="a1" class="vessel_surge_force"/>
    <motor name="a1/T" site="a1" class="vessel_yaw_moment"/>
    <motor name="a2/F" site="a2" class="vessel_surge_force"/>
    <motor name="a2/T" site="a2" class="vessel_yaw_moment"/>
    <motor name="a3/F" site="a3" class="vessel_surge_force"/>
    <motor name="a3/T" site="a3" class="vessel_yaw_moment"/>
    <motor name="a4/F" site="a4" class="vessel_surge_force"/>
    <motor name="a4/T" site="a4" class="vessel_yaw_moment"/>
    <motor name="b1/F" site="b1" class="vessel_surge_force"/>
    <motor name="b1/T" site="b1" class="vessel_yaw_moment"/>
    <motor name="b2/F" site="b2" class="vessel_surge_force"/>
    <motor name="b2/T" site="b2" class="vessel_yaw_moment"/>
    <motor name="b3/F" site="b3" class="vessel_surge_force"/>
    <motor name="b3/T" site="b3" class="vessel_yaw_moment"/>
    <motor name="b4/F" site="b4" class="vessel_surge_force"/>
    <motor name="b4/T" site="b4" class="vessel_yaw_moment"/>
  </actuator>

  <custom>
    <text name="flotilla/leaders" data="a1 a2 b1 b2"/>
    <text name="flotilla/leader_group/north" data="b1 b2"/>
    <numeric name="flotilla/leader_group/north/v0" data="0 0.5"/>
    <text name="flotilla/leader_motion" data="vessel"/>
    <numeric name="flotilla/v0" data="0.5 0"/>
    <text name="flotilla/law" data="velocity"/>
    <numeric name="flotilla/velocity_gains" data="3 1.5 0.15 2"/>
    <numeric name="flotilla/no_velocity_gains" data="0.5 5 5 5"/>
    <numeric name="flotilla/leader_gains" data="3 1.5 0.15 2"/>
    <numeric name="flotilla/duration" data="160"/>
    <text name="flotilla/safety" data="cbf"/>
    <numeric name="flotilla/safety_distance" data="0.3"/>

    <tuple name="flotilla/triangle/a214">
      <element objtype="body" objname="a2" prm="45"/>
      <element objtype="body" objname="a1" prm="90"/>
      <element objtype="body" objname="a4" prm="45"/>
    </tuple>
    <tuple name="flotilla/triangle/a243">
      <element objtype="body" objname="a2" prm="45"/>
      <element objtype="body" objname="a4" prm="45"/>
      <element objtype="body" objname="a3" prm="90"/>
    </tuple>
    <tuple name="flotilla/triangle/b214">
      <element objtype="body" objname="b2" prm="45"/>
      <element objtype="body" objname="b1" prm="90"/>
      <element objtype="body" objname="b4" prm="45"/>
    </tuple>
    <tuple name="flotilla/triangle/b243">
      <element objtype="body" objname="b2" prm="45"/>
      <element objtype="body" objname="b4" prm="45"/>
      <element objtype="body" objname="b3" prm="90"/>
    </tuple>
  </custom>
</mujoco>
