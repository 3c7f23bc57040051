// The control-barrier-function filter (README, "The safety filter"). The hand point's body-frame
// acceleration is x = drift(ν) + [b_u F, (b_v + b_r l) T]: any x is one input, so the filter works
// on x. Each vessel is a disk about its safety point q (SafetyPoint, at body x = c), whose body
// acceleration is A x + k with A = diag(1, σ), affine in x too. For a neighbour j,
// B = |q_i - q_j|^2 - D^2 with D = the safety distance plus both footprints' reach about their
// safety points (so B >= 0 keeps the footprints apart, not just the points); for an obstacle,
// B = d - reach - distance. Each asks B'' + 2 α B' + α^2 B >= 0 (a double pole at -α), linear in
// x; a neighbour that also filters takes half. The QP min |x - x_law|^2 over these and the
// actuator limits is solved exactly; when it has no solution, the barrier conditions are relaxed
// by the least common slack.
#include <algorithm>
#include <array>
#include <cmath>

#include "flotilla/safety_filter.h"
#include "flotilla/small_qp.h"

namespace flotilla {

namespace {

// the sense stage hands at most this many neighbours and obstacles (safety_filter.h)
constexpr int kMaxConstraints = FleetController::kMaxSafetyNeighbours + FleetController::kMaxSafetyObstacles;
// the relaxed problem's weight on |x - x_law|^2 against the slack's square
constexpr double kRelaxedWeight = 1e-4;

class BarrierFilter final : public SafetyFilter {
 public:
  explicit BarrierFilter(const SafetyContext& c)
      : model_(c.hull), hull_(c.hull), offset_(c.offset), reach_(c.reach), p_(c.parameters),
        has_limits_(c.limits && c.limits->any()) {
    if (has_limits_) limits_ = *c.limits;
    const double b_lat = hull_.b_v() + hull_.b_r() * hull_.l;
    sigma_ = (hull_.b_v() + hull_.b_r() * offset_) / b_lat;
  }

  SafetyOutcome Filter(const SafetyObservation& obs, const ControlInput& command) const override {
    SafetyOutcome out;
    out.input = command;
    const OwnState& s = obs.own;
    const Heading R(s.cos_psi, s.sin_psi);
    const double b_u = hull_.b_u(), b_lat = hull_.b_v() + hull_.b_r() * hull_.l;
    const Vec2 drift = model_.Drift(s);
    const Eigen::Vector3d g = model_.NuDrift(s);
    const double c = offset_, l = hull_.l;
    // the safety point's velocity and its body acceleration A x + free (A = diag(1, σ))
    const Vec2 v = R.ToWorld(s.u, s.v + s.r * c);
    const Vec2 free(s.r * s.r * (l - c), (1 - sigma_) * (g[1] + s.r * s.u) + (c - sigma_ * l) * g[2]);
    const Vec2 x_law(drift.x() + b_u * command.F, drift.y() + b_lat * command.T);
    const double alpha = p_.rate;

    // the barrier conditions on the point's world acceleration, n . a >= bound, as c . x >= b with
    // c = A R^T n and b = bound - n . R free, then scaled so that c is unit
    std::array<QpConstraint, kMaxConstraints + 8> q;
    int barriers = 0;
    auto add = [&](const Vec2& world_normal, double bound) {
      if (barriers >= kMaxConstraints) return;
      const Vec2 body = R.ToBody(world_normal);
      const Vec2 cx(body.x(), sigma_ * body.y());
      const double b = bound - body.dot(free), norm = cx.norm();
      if (norm > 0) {
        q[barriers].c << cx.x() / norm, cx.y() / norm, 0;
        q[barriers].b = b / norm;
      } else {
        // no input moves the point along this normal: the condition holds or it does not
        q[barriers].c.setZero();
        q[barriers].b = b > 0 ? b : 0;
      }
      ++barriers;
    };
    for (const SafetyNeighbour& n : obs.neighbours) {
      const Vec2 dp = -n.relative_position, dv = -n.relative_velocity;
      const double D = p_.distance + reach_ + n.reach;
      const double B = dp.squaredNorm() - D * D, dB = 2 * dp.dot(dv);
      const double need = -(2 * dv.squaredNorm() + 2 * alpha * dB + alpha * alpha * B) * (n.reacts ? 0.5 : 1.0);
      const double norm = dp.norm();
      // coincident points: no direction helps; a zero normal makes the condition 0 >= need
      if (norm > 0) add(dp / norm, need / (2 * norm));
      else add(Vec2::Zero(), need);
    }
    for (const SafetyObstacle& o : obs.obstacles) {
      // the distance to a convex set is convex: dropping its curvature term only adds margin
      const double B = o.distance - reach_ - p_.distance;
      add(o.normal, -2 * alpha * o.normal.dot(v) - alpha * alpha * B);
    }
    auto worst_violation = [&](const Vec2& x) {
      double worst = 0;
      for (int k = 0; k < barriers; ++k) worst = std::max(worst, q[k].b - q[k].c.head<2>().dot(x));
      return worst;
    };

    // the actuator limits, as constraints on x (b_v + b_r l > 0: HandPointModel refuses a hull without it)
    int total = barriers;
    auto limit = [&](double cx, double cy, double bound) {
      const double norm = std::hypot(cx, cy);
      q[total].c << cx / norm, cy / norm, 0;
      q[total].b = bound / norm;
      ++total;
    };
    if (has_limits_ && limits_.propellers()) {
      // each propeller's thrust (F -+ T / arm) / 2 within what its shaft speeds give
      auto thrust = [&](double k, double n) { return k * n * std::fabs(n); };
      const double lo = limits_.prop_n_min < 0 ? thrust(limits_.prop_k_reverse, limits_.prop_n_min)
                                               : thrust(limits_.prop_k_forward, limits_.prop_n_min);
      const double hi = thrust(limits_.prop_k_forward, limits_.prop_n_max);
      for (double sign : {-1.0, 1.0}) {
        const double cx = 1 / (2 * b_u), cy = sign / (2 * limits_.prop_arm * b_lat);
        const double offset = cx * drift.x() + cy * drift.y();
        limit(cx, cy, lo + offset);
        limit(-cx, -cy, -(hi + offset));
      }
    } else if (has_limits_) {
      if (std::isfinite(limits_.F_min)) limit(1, 0, drift.x() + b_u * limits_.F_min);
      if (std::isfinite(limits_.F_max)) limit(-1, 0, -(drift.x() + b_u * limits_.F_max));
      if (std::isfinite(limits_.T_min)) limit(0, 1, drift.y() + b_lat * limits_.T_min);
      if (std::isfinite(limits_.T_max)) limit(0, -1, -(drift.y() + b_lat * limits_.T_max));
    }

    // the law's command is safe, and within the limits (so the actuators apply it as it is): untouched;
    // with nothing in range, untouched too
    bool within = true;
    for (int j = barriers; j < total; ++j) within = within && q[j].c.head<2>().dot(x_law) >= q[j].b;
    if (barriers == 0 || (worst_violation(x_law) <= 0 && within)) return out;
    out.active = true;

    Vec2 x = x_law;
    bool solved = false;
    const QpResult exact = ClosestFeasiblePoint(2, Eigen::Vector3d(x_law.x(), x_law.y(), 0), q.data(), total);
    if (exact.status == QpResult::Status::kSolved) {
      x = exact.x.head<2>();
      solved = true;
    } else {
      // relaxed: y = (w x, δ), min |y - (w x_law, 0)|^2 with c . x + δ >= b on the barriers, δ >= 0
      const double w = std::sqrt(kRelaxedWeight);
      for (int k = 0; k < total; ++k) {
        q[k].c.head<2>() /= w;
        q[k].c[2] = k < barriers ? 1 : 0;
      }
      q[total].c << 0, 0, 1;
      q[total].b = 0;
      const QpResult relaxed = ClosestFeasiblePoint(3, Eigen::Vector3d(w * x_law.x(), w * x_law.y(), 0), q.data(), total + 1);
      for (int k = 0; k < total; ++k) q[k].c.head<2>() *= w;
      if (relaxed.status != QpResult::Status::kInfeasible) x = relaxed.x.head<2>() / w;
    }
    out.slack = solved ? 0.0 : worst_violation(x);
    out.input = ControlInput{(x.x() - drift.x()) / b_u, (x.y() - drift.y()) / b_lat};
    return out;
  }

 private:
  HandPointModel model_;
  HullParameters hull_;
  double offset_, reach_, sigma_ = 1;
  SafetyParameters p_;
  bool has_limits_;
  ActuatorLimits limits_;
};

}  // namespace

SafetyFilterDefinition BarrierFilterDefinition() {
  return {"cbf",
          "control barrier functions on the hand point: the least change to the law's acceleration that keeps "
          "every footprint the safety distance from the others and the obstacles",
          [](const SafetyContext& c) { return std::make_unique<BarrierFilter>(c); }};
}

}  // namespace flotilla
