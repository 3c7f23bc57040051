// Parameters of the 3-DOF surge-sway-yaw vessel model M nu_dot + C(nu) nu + D nu = tau + w(t).
// Plain data shared by the MuJoCo plugin, the analytic model and the controllers; no dynamics here.
#ifndef FLOTILLA_VESSEL_PARAMETERS_H_
#define FLOTILLA_VESSEL_PARAMETERS_H_

#include <array>
#include <string>
#include <vector>

namespace flotilla {

// Hull of one vessel type. M = [[m11,0,0],[0,m22,m23],[0,m23,m33]] is the total inertia (rigid body
// plus added mass), D = [[d11,0,0],[0,d22,d23],[0,d23,d33]] the linear damping, l the hand-point
// offset along the body x axis. Units: kg, kg m, kg m^2, kg/s, kg m/s, kg m^2/s, m.
struct HullParameters {
  double m11 = 0, m22 = 0, m33 = 0, m23 = 0;
  double d11 = 0, d22 = 0, d33 = 0, d23 = 0;
  double l = 0;

  // Order of the values in MJCF geom user data (see models/README.md).
  static constexpr std::array<const char*, 9> kNames = {"m11", "m22", "m33", "m23", "d11",
                                                        "d22", "d33", "d23", "l"};
  static HullParameters FromArray(const double* values);  // kNames order

  // Empty when physical; otherwise "parameter: reason" for the first problem found
  // (missing or non-finite value, M not symmetric positive definite, negative damping, l <= 0).
  std::string Problem() const;

  // The paper's input-affine form (errata 5): u_dot = g_u + b_u F + ..., with det = m22 m33 - m23^2.
  double b_u() const { return 1.0 / m11; }
  double b_v() const { return -m23 / (m22 * m33 - m23 * m23); }
  double b_r() const { return m22 / (m22 * m33 - m23 * m23); }
};

// One axis of w(t): constant + sum_k amplitude_k sin(frequency_k t + phase_k), frequency in rad/s.
struct AxisDisturbance {
  struct Sinusoid {
    double amplitude = 0, frequency = 0, phase = 0;
  };
  double constant = 0;
  std::vector<Sinusoid> sinusoids;

  double operator()(double t) const;
  // the same value, reusing sines already computed at this t (fleets share frequencies)
  template <typename SineCache>
  double operator()(double t, SineCache& sines) const {
    double w = constant;
    for (const Sinusoid& s : sinusoids) w += s.amplitude * sines(s.frequency, s.phase, t);
    return w;
  }
  double Bound() const;  // sup |w(t)|, attained or approached
  // MJCF form: "c  A1 w1 phi1  A2 w2 phi2 ..." (1 + 3k numbers); empty string when valid.
  static std::string Parse(const double* values, int count, AxisDisturbance* out);
};

// sin(frequency t + phase) remembered for one t: a handful of distinct sinusoids serve a fleet.
class SineCache {
 public:
  double operator()(double frequency, double phase, double t);

 private:
  struct Entry {
    double frequency, phase, value;
  };
  Entry entries_[16];
  int count_ = 0;
  double t_ = 0;
};

// Disturbance on surge force, sway force and yaw moment (N, N, N m).
struct Disturbance {
  AxisDisturbance u, v, r;
};

}  // namespace flotilla

#endif  // FLOTILLA_VESSEL_PARAMETERS_H_
