<!-- scenes/lattice_twelve.xml's 12-vessel lattice, its leaders' centroid following waypoints
     (a natural cubic spline in time at about 0.5 m/s, continuous acceleration), the shape turning
     with the course. -->
<mujoco model="lattice_waypoints">
  <include file="../models/common.xml"/>
  <include file="../models/paper_usv.xml"/>
  <worldbody>
    <light pos="0 0 40" dir="0 0 -1" directional="true"/>
    <geom name="sea" type="plane" size="300 300 0.1" rgba="0.75 0.85 0.92 1" contype="0" conaffinity="0"/>
    <body name="v01" pos="-0.6117551047 0.8817503548 0" euler="0 0 -2.034345704916" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="v01"/>
    </body>
    <body name="v02" pos="-3.6749678415 6.0437688238 0" euler="0 0 -28.591971765971" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="v02"/>
    </body>
    <body name="v03" pos="0.2208372919 13.3873562744 0" euler="0 0 -18.076148841733" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="v03"/>
    </body>
    <body name="v04" pos="-1.0950257996 18.6089430376 0" euler="0 0 8.116563098219" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="v04"/>
    </body>
    <body name="v05" pos="-7.4000000000 0.0000000000 0" euler="0 0 0.000000000000" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="v05"/>
    </body>
    <body name="v06" pos="-7.5315154513 4.9766897868 0" euler="0 0 -28.375776423192" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="v06"/>
    </body>
    <body name="v07" pos="-9.3869172503 12.8423379462 0" euler="0 0 32.477838522346" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="v07"/>
    </body>
    <body name="v08" pos="-7.4000000000 18.0000000000 0" euler="0 0 0.000000000000" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="v08"/>
    </body>
    <body name="v09" pos="-12.2254982021 -0.0314994688 0" euler="0 0 -34.031229309130" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="v09"/>
    </body>
    <body name="v10" pos="-11.6755849964 3.7789277850 0" euler="0 0 -7.630857349708" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="v10"/>
    </body>
    <body name="v11" pos="-11.0697181431 12.8503809224 0" euler="0 0 -35.137224304882" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="v11"/>
    </body>
    <body name="v12" pos="-10.7421578020 20.9903489347 0" euler="0 0 -32.721760875313" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="v12"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="v01/F" site="v01" class="vessel_surge_force"/>
    <motor name="v01/T" site="v01" class="vessel_yaw_moment"/>
    <motor name="v02/F" site="v02" class="vessel_surge_force"/>
    <motor name="v02/T" site="v02" class="vessel_yaw_moment"/>
    <motor name="v03/F" site="v03" class="vessel_surge_force"/>
    <motor name="v03/T" site="v03" class="vessel_yaw_moment"/>
    <motor name="v04/F" site="v04" class="vessel_surge_force"/>
    <motor name="v04/T" site="v04" class="vessel_yaw_moment"/>
    <motor name="v05/F" site="v05" class="vessel_surge_force"/>
    <motor name="v05/T" site="v05" class="vessel_yaw_moment"/>
    <motor name="v06/F" site="v06" class="vessel_surge_force"/>
    <motor name="v06/T" site="v06" class="vessel_yaw_moment"/>
    <motor name="v07/F" site="v07" class="vessel_surge_force"/>
    <motor name="v07/T" site="v07" class="vessel_yaw_moment"/>
    <motor name="v08/F" site="v08" class="vessel_surge_force"/>
    <motor name="v08/T" site="v08" class="vessel_yaw_moment"/>
    <motor name="v09/F" site="v09" class="vessel_surge_force"/>
    <motor name="v09/T" site="v09" class="vessel_yaw_moment"/>
    <motor name="v10/F" site="v10" class="vessel_surge_force"/>
    <motor name="v10/T" site="v10" class="vessel_yaw_moment"/>
    <motor name="v11/F" site="v11" class="vessel_surge_force"/>
    <motor name="v11/T" site="v11" class="vessel_yaw_moment"/>
    <motor name="v12/F" site="v12" class="vessel_surge_force"/>
    <motor name="v12/T" site="v12" class="vessel_yaw_moment"/>
  </actuator>
  <custom>
    <text name="flotilla/leaders" data="v05 v08"/>
    <text name="flotilla/leader_motion" data="prescribed"/>
    <text name="flotilla/leader_path" data="waypoints"/>
    <!-- speed, then the points the leaders' centroid passes: left, right, left -->
    <numeric name="flotilla/waypoints" data="0.5 15 3 30 12 45 6"/>
    <text name="flotilla/rotation" data="course"/>
    <text name="flotilla/law" data="velocity"/>
    <numeric name="flotilla/velocity_gains" data="3 1.5 0.15 2"/>
    <numeric name="flotilla/no_velocity_gains" data="0.5 5 5 5"/>
    <numeric name="flotilla/leader_gains" data="3 1.5 0.15 2"/>
    <numeric name="flotilla/duration" data="120"/>
    <!-- nominal shape: hand-point coordinates of one configuration; angles are measured on it -->
    <numeric name="flotilla/shape/v01" data="-0 0"/>
    <numeric name="flotilla/shape/v02" data="-0 6"/>
    <numeric name="flotilla/shape/v03" data="-0 12"/>
    <numeric name="flotilla/shape/v04" data="-0 18"/>
    <numeric name="flotilla/shape/v05" data="-6 0"/>
    <numeric name="flotilla/shape/v06" data="-6 6"/>
    <numeric name="flotilla/shape/v07" data="-6 12"/>
    <numeric name="flotilla/shape/v08" data="-6 18"/>
    <numeric name="flotilla/shape/v09" data="-12 0"/>
    <numeric name="flotilla/shape/v10" data="-12 6"/>
    <numeric name="flotilla/shape/v11" data="-12 12"/>
    <numeric name="flotilla/shape/v12" data="-12 18"/>
    <!-- triangles: vertices i j k, clockwise in the shape -->
    <tuple name="flotilla/triangle/1">
      <element objtype="body" objname="v01"/>
      <element objtype="body" objname="v05"/>
      <element objtype="body" objname="v02"/>
    </tuple>
    <tuple name="flotilla/triangle/2">
      <element objtype="body" objname="v02"/>
      <element objtype="body" objname="v05"/>
      <element objtype="body" objname="v06"/>
    </tuple>
    <tuple name="flotilla/triangle/3">
      <element objtype="body" objname="v02"/>
      <element objtype="body" objname="v06"/>
      <element objtype="body" objname="v03"/>
    </tuple>
    <tuple name="flotilla/triangle/4">
      <element objtype="body" objname="v03"/>
      <element objtype="body" objname="v06"/>
      <element objtype="body" objname="v07"/>
    </tuple>
    <tuple name="flotilla/triangle/5">
      <element objtype="body" objname="v03"/>
      <element objtype="body" objname="v07"/>
      <element objtype="body" objname="v04"/>
    </tuple>
    <tuple name="flotilla/triangle/6">
      <element objtype="body" objname="v04"/>
      <element objtype="body" objname="v07"/>
      <element objtype="body" objname="v08"/>
    </tuple>
    <tuple name="flotilla/triangle/7">
      <element objtype="body" objname="v05"/>
      <element objtype="body" objname="v09"/>
      <element objtype="body" objname="v06"/>
    </tuple>
    <tuple name="flotilla/triangle/8">
      <element objtype="body" objname="v06"/>
      <element objtype="body" objname="v09"/>
      <element objtype="body" objname="v10"/>
    </tuple>
    <tuple name="flotilla/triangle/9">
      <element objtype="body" objname="v06"/>
      <element objtype="body" objname="v10"/>
      <element objtype="body" objname="v07"/>
    </tuple>
    <tuple name="flotilla/triangle/10">
      <element objtype="body" objname="v07"/>
      <element objtype="body" objname="v10"/>
      <element objtype="body" objname="v11"/>
    </tuple>
    <tuple name="flotilla/triangle/11">
      <element objtype="body" objname="v07"/>
      <element objtype="body" objname="v11"/>
      <element objtype="body" objname="v08"/>
    </tuple>
    <tuple name="flotilla/triangle/12">
      <element objtype="body" objname="v08"/>
      <element objtype="body" objname="v11"/>
      <element objtype="body" objname="v12"/>
    </tuple>
    <numeric name="v01/w_u" data="50  30 2 0  30 10 0"/>
    <numeric name="v01/w_r" data="100  60 2 0  40 10 0"/>
    <numeric name="v02/w_u" data="50  30 2 0  30 10 0"/>
    <numeric name="v02/w_r" data="100  60 2 0  40 10 0"/>
    <numeric name="v03/w_u" data="50  30 2 0  30 10 0"/>
    <numeric name="v03/w_r" data="100  60 2 0  40 10 0"/>
    <numeric name="v04/w_u" data="50  30 2 0  30 10 0"/>
    <numeric name="v04/w_r" data="100  60 2 0  40 10 0"/>
    <numeric name="v06/w_u" data="50  30 2 0  30 10 0"/>
    <numeric name="v06/w_r" data="100  60 2 0  40 10 0"/>
    <numeric name="v07/w_u" data="50  30 2 0  30 10 0"/>
    <numeric name="v07/w_r" data="100  60 2 0  40 10 0"/>
    <numeric name="v09/w_u" data="50  30 2 0  30 10 0"/>
    <numeric name="v09/w_r" data="100  60 2 0  40 10 0"/>
    <numeric name="v10/w_u" data="50  30 2 0  30 10 0"/>
    <numeric name="v10/w_r" data="100  60 2 0  40 10 0"/>
    <numeric name="v11/w_u" data="50  30 2 0  30 10 0"/>
    <numeric name="v11/w_r" data="100  60 2 0  40 10 0"/>
    <numeric name="v12/w_u" data="50  30 2 0  30 10 0"/>
    <numeric name="v12/w_r" data="100  60 2 0  40 10 0"/>
  </custom>
</mujoco>
