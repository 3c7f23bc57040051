#include "flotilla/actuators.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace flotilla {

bool ActuatorLimits::any() const {
  return F_min != -kNone || F_max != kNone || T_min != -kNone || T_max != kNone || F_rate != kNone || T_rate != kNone ||
         tau != 0;
}

std::string ActuatorLimits::Problem() const {
  std::ostringstream out;
  const double values[7] = {F_min, F_max, T_min, T_max, F_rate, T_rate, tau};
  for (int i = 0; i < 7; ++i) {
    if (std::isnan(values[i])) {
      out << kNames[i] << " is not a number";
      return out.str();
    }
  }
  if (!(F_min <= 0 && 0 <= F_max)) out << "F_min = " << F_min << " and F_max = " << F_max << " must hold 0 (F_min <= 0 <= F_max)";
  else if (!(T_min <= 0 && 0 <= T_max)) out << "T_min = " << T_min << " and T_max = " << T_max << " must hold 0 (T_min <= 0 <= T_max)";
  else if (!(F_rate > 0) || !(T_rate > 0)) out << "rate limits F_rate = " << F_rate << ", T_rate = " << T_rate << " must be > 0";
  else if (!(tau >= 0) || std::isinf(tau)) out << "tau = " << tau << " s must be >= 0 and finite";
  else if (tau == 0 && (F_rate != kNone || T_rate != kNone)) out << "a rate limit needs thruster dynamics: tau > 0";
  return out.str();
}

Actuation Actuator::Apply(double F, double T, const double* state, double* state_derivative) const {
  const ActuatorLimits& l = limits_;
  Actuation a;
  const double F_target = std::clamp(F, l.F_min, l.F_max), T_target = std::clamp(T, l.T_min, l.T_max);
  a.F_saturated = F_target != F;
  a.T_saturated = T_target != T;
  if (!l.dynamic()) {
    a.F = F_target;
    a.T = T_target;
    return a;
  }
  // the thrusters' output is the state; kept within the limits against an RK4 stage's round-off
  a.F = std::clamp(state[0], l.F_min, l.F_max);
  a.T = std::clamp(state[1], l.T_min, l.T_max);
  state_derivative[0] = std::clamp((F_target - state[0]) / l.tau, -l.F_rate, l.F_rate);
  state_derivative[1] = std::clamp((T_target - state[1]) / l.tau, -l.T_rate, l.T_rate);
  return a;
}

}  // namespace flotilla
