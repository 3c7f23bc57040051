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

  bool any() const;
  bool dynamic() const { return tau > 0; }
  // "" when consistent, else what is wrong ("F_max = -1 must be >= F_min = 0 ...")
  std::string Problem() const;
  // The order of the numbers in a scene: F_min F_max T_min T_max F_rate T_rate tau.
  static constexpr const char* kNames[7] = {"F_min", "F_max", "T_min", "T_max", "F_rate", "T_rate", "tau"};
};

// What came of a command: the applied input and whether each axis was at its limit.
struct Actuation {
  double F = 0, T = 0;
  bool F_saturated = false, T_saturated = false;
};

class Actuator {
 public:
  explicit Actuator(const ActuatorLimits& limits) : limits_(limits) {}
  int state_size() const { return limits_.dynamic() ? 2 : 0; }  // the applied [F, T]
  // applied input for `command`; with thrusters, from `state` (their output), writing its derivative
  Actuation Apply(double F, double T, const double* state, double* state_derivative) const;
  const ActuatorLimits& limits() const { return limits_; }

 private:
  ActuatorLimits limits_;
};

}  // namespace flotilla

#endif  // FLOTILLA_ACTUATORS_H_
