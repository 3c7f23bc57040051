<!-- Vessel type "otter": the Maritime Robotics Otter USV (L = 2.0 m, B = 1.08 m), reduced to
     surge, sway and yaw from the 6-DOF model of Fossen's PythonVehicleSimulator vehicles/otter.py
     (hull 55 kg with CG at (0.2, 0, -0.2) m, payload 25 kg at (0, 0, -0.35) m, radii of gyration
     0.4 B, 0.25 L, 0.25 L; added mass X_udot = -0.1 m, Y_vdot = -1.5 m, N_rdot = -1.7 I_z).

     The reduction: the u, v, r rows and columns of M = H^T M_RB,CG H + M_A, with the combined CG
     x_g = 0.1375 m: m11 = 80 + 5.5 = 85.5 kg, m22 = 80 + 82.5 = 162.5 kg,
     m23 = 80 x_g = 11.0 kg m, m33 = I_z + 80 x_g^2 + 1.7 I_z = 41.445 kg m^2 with
     I_z = 14.790 kg m^2 (PVS's yaw autopilot quotes 41.4). Damping: d11 = 24.4 g / U_max =
     77.554 kg/s (U_max = 6 knots); sway d22 = m22 / T_sway = 162.5 kg/s (T_sway = 1 s, as MSS
     otter.m since 2024; PVS has Y_v = 0 and cross-flow drag instead, which is not in Flotilla's
     hull form and is left out); yaw d33 = m33 / T_yaw = 41.445 kg m^2/s with the nonlinear yaw
     damping N_r (1 + 10|r|) r of both, d33_r = 414.45. Roll, pitch, heave, the hydrostatics, the
     trim moment and the cross-flow drag are dropped; the Munk moment, which PVS cancels in yaw, is
     kept (Flotilla's Coriolis term is complete); with it, straight-ahead motion is stable up to
     about 1.15 m/s (d22 (d33 + m23 u) > m11 (m22 - m11) u^2).
     Hand point: l = 1.0 m, at the bow (our choice): the internal-stability remark holds for
     |v0| < d22 l / m11 = 1.90 m/s.

     Propellers (otter.py): two, at y = +-0.395 m, thrust k n|n| with k = 0.02216/2 forward and
     0.01289/2 in reverse, n in [-101.74, 103.93] rad/s (about 120 N forward, 67 N in reverse
     each), shaft time constant 0.1 s; propeller 1 is the left one and Flotilla's z is up, so
     T = 0.395 (T_2 - T_1) (PVS's NED frame has the opposite sign of yaw).

     Wind and waves: our estimates as for the other types (0.3 m above water, Fossen's mid-range
     coefficients; K_X = K_Y = 9.81 x 80). -->
<mujoco model="otter">
  <default>
    <default class="otter">
      <geom type="box" size="1.0 0.54 0.15" mass="80" rgba="0.95 0.55 0.15 1"/>
      <site type="sphere" size="0.06" rgba="1 1 1 1"/>
    </default>
  </default>
  <custom>
    <numeric name="flotilla/hull/otter/m11" data="85.5"/>
    <numeric name="flotilla/hull/otter/m22" data="162.5"/>
    <numeric name="flotilla/hull/otter/m33" data="41.445078125"/>
    <numeric name="flotilla/hull/otter/m23" data="11.0"/>
    <numeric name="flotilla/hull/otter/d11" data="77.55443234836703"/>
    <numeric name="flotilla/hull/otter/d22" data="162.5"/>
    <numeric name="flotilla/hull/otter/d33" data="41.445078125"/>
    <numeric name="flotilla/hull/otter/d23" data="0"/>
    <numeric name="flotilla/hull/otter/l" data="1.0"/>
    <numeric name="flotilla/hull/otter/d33_r" data="414.45078125"/>
    <numeric name="flotilla/hull/otter/A_Fw" data="0.324"/>
    <numeric name="flotilla/hull/otter/A_Lw" data="0.6"/>
    <numeric name="flotilla/hull/otter/L_oa" data="2.0"/>
    <numeric name="flotilla/hull/otter/c_x" data="0.7"/>
    <numeric name="flotilla/hull/otter/c_y" data="0.8"/>
    <numeric name="flotilla/hull/otter/c_n" data="0.1"/>
    <numeric name="flotilla/hull/otter/K_X" data="784.8"/>
    <numeric name="flotilla/hull/otter/K_Y" data="784.8"/>
    <numeric name="flotilla/hull/otter/K_N" data="157"/>
    <numeric name="flotilla/actuators/otter/prop_arm" data="0.395"/>
    <numeric name="flotilla/actuators/otter/prop_k_forward" data="0.01108"/>
    <numeric name="flotilla/actuators/otter/prop_k_reverse" data="0.006445"/>
    <numeric name="flotilla/actuators/otter/prop_n_max" data="103.93086427398005"/>
    <numeric name="flotilla/actuators/otter/prop_n_min" data="-101.73666550381692"/>
    <numeric name="flotilla/actuators/otter/prop_tau" data="0.1"/>
  </custom>
</mujoco>
