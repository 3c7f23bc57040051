<!-- Vessel type "cybership2": CyberShip II, the 1:70 model of a supply ship of NTNU's Marine
     Cybernetics Laboratory, as identified in R. Skjetne, O. N. Smogeli, T. I. Fossen, "Modeling,
     identification, and adaptive maneuvering of CyberShip II: a complete design with experiments",
     Proc. IFAC CAMS 2004, pp. 203-208 (the set reproduced in several public codes; MSS's
     initCS2.m is a different, linear station-keeping model and is not this one).

     Published: m = 23.800 kg, I_z = 1.760 kg m^2, x_g = 0.046 m, L = 1.255 m, B = 0.29 m;
     X_udot = -2.0, Y_vdot = -10.0, Y_rdot = 0, N_vdot = 0, N_rdot = -1.0;
     X_u = -0.72253, Y_v = -0.88965, Y_r = -7.250, N_v = 0.03130, N_r = -1.900;
     X_|u|u = -1.32742, X_uuu = -5.86643; Y_|v|v = -36.47287, Y_|r|v = -0.805, Y_|v|r = -0.845,
     Y_|r|r = -3.450; N_|v|v = 3.95645, N_|r|v = 0.130, N_|v|r = 0.080, N_|r|r = -0.750.

     As Flotilla's hull parameters (total inertia; damping with D's sign, so minus the published
     coefficients; see vessel/include/flotilla/vessel_parameters.h):
     m11 = m - X_udot = 25.8 kg, m22 = m - Y_vdot = 33.8 kg, m33 = I_z - N_rdot = 2.76 kg m^2,
     m23 = m x_g - Y_rdot = 1.0948 kg m (= m x_g - N_vdot: M is symmetric);
     d11 = 0.72253, d22 = 0.88965, d23 = -Y_r = 7.25, d32 = -N_v = -0.0313, d33 = 1.9;
     d11_u = 1.32742, d11_uu = 5.86643, d22_v = 36.47287, d22_r = 0.805, d23_v = 0.845,
     d23_r = 3.45, d32_v = -3.95645, d32_r = -0.130, d33_v = -0.080, d33_r = 0.750.
     D_L is not symmetric (d23 = 7.25, d32 = -0.0313) and not positive definite: the published
     linear cross term Y_r is large; the quadratic terms dissipate at speed.

     Hand point: not in the source; l = 12 m is our choice. The paper's internal-stability remark
     (with D_L) needs l > max(d23/d22, m23/m22) = max(8.149, 0.032) m and then
     |v0|inf < (d22 l - d23)/m11 = 0.133 m/s at l = 12 m: Y_r's large sway force from yaw puts the
     hand point far ahead. (The quadratic sway damping d22_v |v| v bounds v on its own for any
     l > m23/m22; the remark does not count it.)

     Shape: an ellipsoid of the hull's length and beam, 23.8 kg (inertia about z 1.98 kg m^2):
     MuJoCo's rigid-body share, replaced in the mass matrix by the total M above.

     Wind and waves (not in the source; our estimates): 0.2 m above water over the hull's length and
     beam, A_Fw = 0.058 m^2, A_Lw = 0.251 m^2, L_oa = 1.255 m, c_x = 0.7, c_y = 0.8, c_n = 0.1
     (Fossen 2021, §10.1, mid-range); K_X = K_Y = ρ g ∇ = 9.81 x 23.8 = 233.5 N per unit slope,
     K_N = 0.1 L_oa K_Y = 29.3 N m. -->
<mujoco model="cybership2">
  <default>
    <default class="cybership2">
      <geom type="ellipsoid" size="0.6275 0.145 0.1" mass="23.8" rgba="0.35 0.55 0.8 1"/>
      <site type="sphere" size="0.04" rgba="1 1 1 1"/>
    </default>
  </default>
  <custom>
    <numeric name="flotilla/hull/cybership2/m11" data="25.8"/>
    <numeric name="flotilla/hull/cybership2/m22" data="33.8"/>
    <numeric name="flotilla/hull/cybership2/m33" data="2.76"/>
    <numeric name="flotilla/hull/cybership2/m23" data="1.0948"/>
    <numeric name="flotilla/hull/cybership2/d11" data="0.72253"/>
    <numeric name="flotilla/hull/cybership2/d22" data="0.88965"/>
    <numeric name="flotilla/hull/cybership2/d33" data="1.9"/>
    <numeric name="flotilla/hull/cybership2/d23" data="7.25"/>
    <numeric name="flotilla/hull/cybership2/l" data="12"/>
    <numeric name="flotilla/hull/cybership2/d32" data="-0.0313"/>
    <numeric name="flotilla/hull/cybership2/d11_u" data="1.32742"/>
    <numeric name="flotilla/hull/cybership2/d11_uu" data="5.86643"/>
    <numeric name="flotilla/hull/cybership2/d22_v" data="36.47287"/>
    <numeric name="flotilla/hull/cybership2/d22_r" data="0.805"/>
    <numeric name="flotilla/hull/cybership2/d23_v" data="0.845"/>
    <numeric name="flotilla/hull/cybership2/d23_r" data="3.45"/>
    <numeric name="flotilla/hull/cybership2/d32_v" data="-3.95645"/>
    <numeric name="flotilla/hull/cybership2/d32_r" data="-0.130"/>
    <numeric name="flotilla/hull/cybership2/d33_v" data="-0.080"/>
    <numeric name="flotilla/hull/cybership2/d33_r" data="0.750"/>
    <numeric name="flotilla/hull/cybership2/A_Fw" data="0.058"/>
    <numeric name="flotilla/hull/cybership2/A_Lw" data="0.251"/>
    <numeric name="flotilla/hull/cybership2/L_oa" data="1.255"/>
    <numeric name="flotilla/hull/cybership2/c_x" data="0.7"/>
    <numeric name="flotilla/hull/cybership2/c_y" data="0.8"/>
    <numeric name="flotilla/hull/cybership2/c_n" data="0.1"/>
    <numeric name="flotilla/hull/cybership2/K_X" data="233.5"/>
    <numeric name="flotilla/hull/cybership2/K_Y" data="233.5"/>
    <numeric name="flotilla/hull/cybership2/K_N" data="29.3"/>
  </custom>
</mujoco>
