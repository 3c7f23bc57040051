<!-- Vessel type "monohull_ship": the monohull ship used in the simulations of
     K. D. Do, Z. P. Jiang, J. Pan, "Robust adaptive path following of underactuated ships",
     Automatica 40(6), 929-944, 2004: m11=200 kg, m22=250 kg, m33=80 kg m^2, d11=70 kg/s,
     d22=100 kg/s, d33=50 kg m^2/s, diagonal inertia and damping (m23 = d23 = 0).
     That source has no hand point; l = 1.0 m is our choice (it meets the paper's internal
     stability remark, l > max(d23/d22, m23/m22), with margin).

     The hull, by name: one custom numeric "flotilla/hull/monohull_ship/<parameter>" each. The
     geom's mass (150 kg, box inertia about z 31.25 kg m^2) is the rigid-body share.

     Wind and waves (not in that source; our estimates): 1.5 m x 0.5 m with 0.2 m above water,
     A_Fw = 0.1 m^2, A_Lw = 0.3 m^2, L_oa = 1.5 m, c_x = 0.7, c_y = 0.8, c_n = 0.1 (Fossen 2021,
     §10.1, mid-range); K_X = K_Y = ρ g ∇ = 9.81 x 150 = 1472 N per unit slope, K_N = 0.1 L_oa K_Y. -->
<mujoco model="monohull_ship">
  <default>
    <default class="monohull_ship">
      <geom type="box" size="0.75 0.25 0.15" mass="150" rgba="0.3 0.6 0.75 1"/>
      <site type="sphere" size="0.06" rgba="1 1 1 1"/>
    </default>
  </default>
  <custom>
    <numeric name="flotilla/hull/monohull_ship/m11" data="200"/>
    <numeric name="flotilla/hull/monohull_ship/m22" data="250"/>
    <numeric name="flotilla/hull/monohull_ship/m33" data="80"/>
    <numeric name="flotilla/hull/monohull_ship/m23" data="0"/>
    <numeric name="flotilla/hull/monohull_ship/d11" data="70"/>
    <numeric name="flotilla/hull/monohull_ship/d22" data="100"/>
    <numeric name="flotilla/hull/monohull_ship/d33" data="50"/>
    <numeric name="flotilla/hull/monohull_ship/d23" data="0"/>
    <numeric name="flotilla/hull/monohull_ship/l" data="1.0"/>
    <numeric name="flotilla/hull/monohull_ship/A_Fw" data="0.1"/>
    <numeric name="flotilla/hull/monohull_ship/A_Lw" data="0.3"/>
    <numeric name="flotilla/hull/monohull_ship/L_oa" data="1.5"/>
    <numeric name="flotilla/hull/monohull_ship/c_x" data="0.7"/>
    <numeric name="flotilla/hull/monohull_ship/c_y" data="0.8"/>
    <numeric name="flotilla/hull/monohull_ship/c_n" data="0.1"/>
    <numeric name="flotilla/hull/monohull_ship/K_X" data="1472"/>
    <numeric name="flotilla/hull/monohull_ship/K_Y" data="1472"/>
    <numeric name="flotilla/hull/monohull_ship/K_N" data="221"/>
  </custom>
</mujoco>
