// The one integrator of every engine and of the analytic model: classic fourth-order Runge-Kutta
// (and MuJoCo's semi-implicit Euler) as stage times and one combination, written elementwise, so
// that an engine that evaluates its stages in pieces (threads, models) and one that takes whole
// vectors compute the same numbers. Header-only, no dependencies beyond Eigen.
#ifndef FLOTILLA_INTEGRATOR_H_
#define FLOTILLA_INTEGRATOR_H_

#include <functional>

namespace flotilla {

struct Rk4 {
  static constexpr int kStages = 4;
  static constexpr double kStageTime[kStages] = {0, 0.5, 0.5, 1};  // c_s: stage s at t + c_s h
  // stage s's state x0 + c_s h k_{s-1} (x0 itself for the first)
  static double Stage(double x0, int s, double h, double k_previous) { return s == 0 ? x0 : x0 + kStageTime[s] * h * k_previous; }
  // the step x0 + h/6 (k1 + 2 k2 + 2 k3 + k4)
  static double Combine(double x0, double h, double k1, double k2, double k3, double k4) {
    return x0 + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }

  // one step of x' = f(t, x) on whole vectors (Eigen), the same arithmetic per element
  template <typename Vector>
  static Vector Step(const std::function<Vector(double, const Vector&)>& f, double t, const Vector& x, double h) {
    Vector k[kStages];
    Vector stage = x;
    for (int s = 0; s < kStages; ++s) {
      if (s > 0) {
        for (decltype(x.size()) i = 0; i < x.size(); ++i) stage[i] = Stage(x[i], s, h, k[s - 1][i]);
      }
      k[s] = f(t + kStageTime[s] * h, stage);
    }
    Vector next = x;
    for (decltype(x.size()) i = 0; i < x.size(); ++i) next[i] = Combine(x[i], h, k[0][i], k[1][i], k[2][i], k[3][i]);
    return next;
  }
};

// MuJoCo's semi-implicit Euler on a second-order system: the velocity first, the position with it
struct SemiImplicitEuler {
  static constexpr int kStages = 1;
  static double Velocity(double v0, double h, double a) { return v0 + h * a; }
  static double Position(double q0, double h, double v1) { return q0 + h * v1; }
  static double State(double z0, double h, double z_dot) { return z0 + h * z_dot; }  // first-order parts
};

}  // namespace flotilla

#endif  // FLOTILLA_INTEGRATOR_H_
