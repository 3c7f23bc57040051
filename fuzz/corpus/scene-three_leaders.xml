<!-- Three leaders (their start fixes the formation's scale and rotation redundantly, and is consistent with the shape) and three followers, nominal-shape form. -->
<mujoco model="three_leaders">
  <include file="../models/common.xml"/>
  <include file="../models/paper_usv.xml"/>
  <worldbody>
    <light pos="0 0 40" dir="0 0 -1" directional="true"/>
    <geom name="sea" type="plane" size="300 300 0.1" rgba="0.75 0.85 0.92 1" contype="0" conaffinity="0"/>
    <body name="lead1" pos="-1.3461335267 0.3846095791 0" euler="0 0 -15.945395900923" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="lead1"/>
    </body>
    <body name="lead2" pos="-1.3461335267 10.3846095791 0" euler="0 0 -15.945395900923" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="lead2"/>
    </body>
    <body name="lead3" pos="2.6538664733 5.3846095791 0" euler="0 0 -15.945395900923" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom rgba="0.85 0.2 0.2 1"/><site name="lead3"/>
    </body>
    <body name="f1" pos="-5.8982917038 2.1905248702 0" euler="0 0 -36.908225733572" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="f1"/>
    </body>
    <body name="f2" pos="-5.7589972795 6.0135732348 0" euler="0 0 -7.631792813227" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="f2"/>
    </body>
    <body name="f3" pos="-9.1178227319 4.9420666544 0" euler="0 0 -54.891956576533" childclass="paper_usv">
      <joint class="vessel_x"/><joint class="vessel_y"/><joint class="vessel_yaw"/>
      <geom/><site name="f3"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="lead1/F" site="lead1" class="vessel_surge_force"/>
    <motor name="lead1/T" site="lead1" class="vessel_yaw_moment"/>
    <motor name="lead2/F" site="lead2" class="vessel_surge_force"/>
    <motor name="lead2/T" site="lead2" class="vessel_yaw_moment"/>
    <motor name="lead3/F" site="lead3" class="vessel_surge_force"/>
    <motor name="lead3/T" site="lead3" class="vessel_yaw_moment"/>
    <motor name="f1/F" site="f1" class="vessel_surge_force"/>
    <motor name="f1/T" site="f1" class="vessel_yaw_moment"/>
    <motor name="f2/F" site="f2" class="vessel_surge_force"/>
    <motor name="f2/T" site="f2" class="vessel_yaw_moment"/>
    <motor name="f3/F" site="f3" class="vessel_surge_force"/>
    <motor name="f3/T" site="f3" class="vessel_yaw_moment"/>
  </actuator>
  <custom>
    <text name="flotilla/leaders" data="lead1 lead2 lead3"/>
    <text name="flotilla/leader_motion" data="prescribed"/>
    <numeric name="flotilla/v0" data="0.35 -0.1"/>
    <text name="flotilla/law" data="velocity"/>
    <numeric name="flotilla/velocity_gains" data="3 1.5 0.15 2"/>
    <numeric name="flotilla/no_velocity_gains" data="0.5 5 5 5"/>
    <numeric name="flotilla/leader_gains" data="3 1.5 0.15 2"/>
    <numeric name="flotilla/duration" data="40"/>
    <!-- nominal shape: hand-point coordinates of one configuration; angles are measured on it -->
    <numeric name="flotilla/shape/lead1" data="0 0"/>
    <numeric name="flotilla/shape/lead2" data="0 10"/>
    <numeric name="flotilla/shape/lead3" data="4 5"/>
    <numeric name="flotilla/shape/f1" data="-5 2"/>
    <numeric name="flotilla/shape/f2" data="-5 8"/>
    <numeric name="flotilla/shape/f3" data="-10 5"/>
    <!-- triangles: vertices i j k, clockwise in the shape -->
    <tuple name="flotilla/triangle/1">
      <element objtype="body" objname="lead1"/>
      <element objtype="body" objname="lead2"/>
      <element objtype="body" objname="lead3"/>
    </tuple>
    <tuple name="flotilla/triangle/2">
      <element objtype="body" objname="lead1"/>
      <element objtype="body" objname="f1"/>
      <element objtype="body" objname="lead2"/>
    </tuple>
    <tuple name="flotilla/triangle/3">
      <element objtype="body" objname="lead2"/>
      <element objtype="body" objname="f1"/>
      <element objtype="body" objname="f2"/>
    </tuple>
    <tuple name="flotilla/triangle/4">
      <element objtype="body" objname="f1"/>
      <element objtype="body" objname="f3"/>
      <element objtype="body" objname="f2"/>
    </tuple>
    <numeric name="f1/w_u" data="50  30 2 0  30 10 0"/>
    <numeric name="f1/w_r" data="100  60 2 0  40 10 0"/>
    <numeric name="f2/w_u" data="50  30 2 0  30 10 0"/>
    <numeric name="f2/w_r" data="100  60 2 0  40 10 0"/>
    <numeric name="f3/w_u" data="50  30 2 0  30 10 0"/>
    <numeric name="f3/w_r" data="100  60 2 0  40 10 0"/>
  </custom>
</mujoco>
