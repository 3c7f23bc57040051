<!-- Vessel type "paper_usv": the underactuated surface vessel of the simulation section of
     N.-M. Le-Phan, Y. Fan, T.-M. Nguyen, L. Xie, "Angle-Based Formation Tracking of Underactuated
     Planar Agents" (shared/paper): m11=220 kg, m22=295 kg, m33=745 kg m^2, m23=3 kg m,
     d11=75 kg/s, d22=105 kg/s, d33=50 kg m^2/s, d23=-25 kg m/s, hand-point offset l=1.4 m.

     The hull, by name: one custom numeric "flotilla/hull/paper_usv/<parameter>" each, for every
     geom of class paper_usv. m11 m22 m33 m23 are the total inertia, i.e. rigid body plus added
     mass. The geom's mass (here 180 kg, box inertia about z 98.55 kg m^2) is the rigid-body
     share MuJoCo integrates; the plugin supplies exactly the rest.

     Wind and waves (not in the paper; our estimates, for the sea-state studies): the box's 2.4 m x
     0.9 m with 0.3 m above water, A_Fw = 0.27 m^2, A_Lw = 0.72 m^2, L_oa = 2.4 m, and mid-range
     coefficients of Fossen (2021, §10.1), c_x = 0.7, c_y = 0.8, c_n = 0.1; wave gains of the
     Froude-Krylov estimate K_X = K_Y = ρ g ∇ = 9.81 m/s^2 x 180 kg (displaced mass = rigid mass)
     = 1766 N per unit slope, K_N = 0.1 L_oa K_Y = 424 N m (see environment/include/flotilla/waves.h). -->
<mujoco model="paper_usv">
  <default>
    <default class="paper_usv">
      <geom type="box" size="1.2 0.45 0.2" mass="180" rgba="0.25 0.45 0.85 1"/>
      <site type="sphere" size="0.08" rgba="1 1 1 1"/>
    </default>
  </default>
  <custom>
    <numeric name="flotilla/hull/paper_usv/m11" data="220"/>
    <numeric name="flotilla/hull/paper_usv/m22" data="295"/>
    <numeric name="flotilla/hull/paper_usv/m33" data="745"/>
    <numeric name="flotilla/hull/paper_usv/m23" data="3"/>
    <numeric name="flotilla/hull/paper_usv/d11" data="75"/>
    <numeric name="flotilla/hull/paper_usv/d22" data="105"/>
    <numeric name="flotilla/hull/paper_usv/d33" data="50"/>
    <numeric name="flotilla/hull/paper_usv/d23" data="-25"/>
    <numeric name="flotilla/hull/paper_usv/l" data="1.4"/>
    <numeric name="flotilla/hull/paper_usv/A_Fw" data="0.27"/>
    <numeric name="flotilla/hull/paper_usv/A_Lw" data="0.72"/>
    <numeric name="flotilla/hull/paper_usv/L_oa" data="2.4"/>
    <numeric name="flotilla/hull/paper_usv/c_x" data="0.7"/>
    <numeric name="flotilla/hull/paper_usv/c_y" data="0.8"/>
    <numeric name="flotilla/hull/paper_usv/c_n" data="0.1"/>
    <numeric name="flotilla/hull/paper_usv/K_X" data="1766"/>
    <numeric name="flotilla/hull/paper_usv/K_Y" data="1766"/>
    <numeric name="flotilla/hull/paper_usv/K_N" data="424"/>
  </custom>
</mujoco>
