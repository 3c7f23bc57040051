// The actuate stage: between what a vessel's controller commands and what its hull gets.
// Saturation of F and T (forward and reverse limits may differ), and first-order thrusters
// F_a' = clamp((sat(F_c) - F_a) / tau, -rate, rate) whose state the plant's integrator carries
// with the rest of the step's state (FleetController appends it to z), so RK4 stays consistent.
// No limits: the command itself, untouched, bit for bit.
#ifndef FLOTILLA_ACTUATORS_H_
#define FLOTILLA_ACTUATORS_H_

#include <limits>
#include <string>

namespace flotilla {

struct ControlInput;

struct ActuatorLimits {
  static constexpr double kNone = std::numeric_limits<double>::infinity();
  double F_min = -kNone, F_max = kNone;  // N
  double T_min = -kNone, T_max = kNone;  // N m
  double F_rate = kNone, T_rate = kNone;  // N/s, N m/s (with tau > 0 only)
  double tau = 0;                         // s: the thrusters' time constant; 0: instantaneous
  // Twin propellers (the Otter's), when prop_arm > 0: at y = +-prop_arm, thrust k n|n| with
  // k = prop_k_forward for n > 0 and prop_k_reverse below, n within [prop_n_min, prop_n_max]
  // (rad/s), shaft dynamics n' = (n_c - n) / prop_tau. The command (F, T) is allocated to them
  // (F = T_1 + T_2, T = prop_arm (T_2 - T_1), propeller 1 on the left, z up) and saturated
  // there, so the hull gets what they give. F and T limits do not apply then.
  double prop_arm = 0, prop_k_forward = 0, prop_k_reverse = 0, prop_n_max = 0, prop_n_min = 0, prop_tau = 0;

  bool any() const;
  bool dynamic() const { return tau > 0 || (propellers() && prop_tau > 0); }
  bool propellers() const { return prop_arm > 0; }
  // "" when consistent, else what is wrong ("F_max = -1 must be >= F_min = 0 ...")
  std::string Problem() const;
  // The names of the scene's keys, in this struct's order.
  static constexpr int kCount = 13;
  static constexpr const char* kNames[kCount] = {"F_min",        "F_max",      "T_min",      "T_max",
                                                 "F_rate",       "T_rate",     "tau",        "prop_arm",
                                                 "prop_k_forward", "prop_k_reverse", "prop_n_max", "prop_n_min",
                                                 "prop_tau"};
  double* Field(int index);
};

// What came of a command: the applied input and whether each axis was at its limit.
struct Actuation {
  double F = 0, T = 0;
  bool F_saturated = false, T_saturated = false;
};

class Actuator {
 public:
  explicit Actuator(const ActuatorLimits& limits) : limits_(limits) {}
  int state_size() const { return limits_.dynamic() ? 2 : 0; }  // the applied [F, T], or the shafts' [n_1, n_2]
  // the propellers' commanded shaft speeds for (F, T), each within its limits; true when clipped
  bool Allocate(double F, double T, double n[2]) const;
  // their thrust at shaft speeds n, as [F, T]
  void Thrust(const double n[2], double* F, double* T) const;
  // applied input for `command`; with thrusters, from `state` (their output), writing its derivative
  Actuation Apply(double F, double T, const double* state, double* state_derivative) const;
  const ActuatorLimits& limits() const { return limits_; }

 private:
  ActuatorLimits limits_;
};

}  // namespace flotilla

#endif  // FLOTILLA_ACTUATORS_H_
