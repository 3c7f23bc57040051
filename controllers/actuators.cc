#include "flotilla/actuators.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace flotilla {

bool ActuatorLimits::any() const {
  return F_min != -kNone || F_max != kNone || T_min != -kNone || T_max != kNone || F_rate != kNone || T_rate != kNone ||
         tau != 0 || propellers();
}

double* ActuatorLimits::Field(int index) {
  double* fields[kCount] = {&F_min, &F_max, &T_min, &T_max, &F_rate, &T_rate, &tau, &prop_arm, &prop_k_forward,
                            &prop_k_reverse, &prop_n_max, &prop_n_min, &prop_tau};
  return fields[index];
}

std::string ActuatorLimits::Problem() const {
  std::ostringstream out;
  const double values[kCount] = {F_min, F_max, T_min, T_max, F_rate, T_rate, tau, prop_arm, prop_k_forward, prop_k_reverse,
                                 prop_n_max, prop_n_min, prop_tau};
  for (int i = 0; i < kCount; ++i) {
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
  else if (prop_arm < 0) out << "prop_arm = " << prop_arm << " m must be > 0 (0: no propellers)";
  else if (propellers() && !(prop_k_forward > 0 && prop_k_reverse > 0)) out << "propellers need prop_k_forward and prop_k_reverse > 0";
  else if (propellers() && !(prop_n_min < 0 && 0 < prop_n_max)) out << "propellers need prop_n_min < 0 < prop_n_max";
  else if (propellers() && !(prop_tau >= 0)) out << "prop_tau = " << prop_tau << " s must be >= 0";
  else if (propellers() && (tau != 0 || F_min != -kNone || F_max != kNone || T_min != -kNone || T_max != kNone || F_rate != kNone ||
                            T_rate != kNone)) {
    out << "propellers give their own limits and dynamics: no F/T limits, rates or tau with them";
  }
  return out.str();
}

bool Actuator::Allocate(double F, double T, double n[2]) const {
  const ActuatorLimits& l = limits_;
  const double thrust[2] = {F / 2 - T / (2 * l.prop_arm), F / 2 + T / (2 * l.prop_arm)};
  bool clipped = false;
  for (int i = 0; i < 2; ++i) {
    // thrust k n|n|: n = sign(thrust) sqrt(|thrust| / k), k by direction
    const double k = thrust[i] >= 0 ? l.prop_k_forward : l.prop_k_reverse;
    const double wanted = std::copysign(std::sqrt(std::fabs(thrust[i]) / k), thrust[i]);
    n[i] = std::clamp(wanted, l.prop_n_min, l.prop_n_max);
    clipped = clipped || n[i] != wanted;
  }
  return clipped;
}

void Actuator::Thrust(const double n[2], double* F, double* T) const {
  const ActuatorLimits& l = limits_;
  double thrust[2];
  for (int i = 0; i < 2; ++i) {
    const double speed = std::clamp(n[i], l.prop_n_min, l.prop_n_max);
    thrust[i] = (speed > 0 ? l.prop_k_forward : l.prop_k_reverse) * speed * std::fabs(speed);
  }
  *F = thrust[0] + thrust[1];
  *T = l.prop_arm * (thrust[1] - thrust[0]);
}

Actuation Actuator::Apply(double F, double T, const double* state, double* state_derivative) const {
  const ActuatorLimits& l = limits_;
  Actuation a;
  if (l.propellers()) {
    double n[2];
    const bool clipped = Allocate(F, T, n);
    a.F_saturated = a.T_saturated = clipped;
    if (l.prop_tau > 0) {
      for (int i = 0; i < 2; ++i) state_derivative[i] = (n[i] - state[i]) / l.prop_tau;
      Thrust(state, &a.F, &a.T);
    } else {
      Thrust(n, &a.F, &a.T);
    }
    return a;
  }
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
