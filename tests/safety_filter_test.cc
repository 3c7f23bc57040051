// The safety filter's parts: the small QP against brute force over active sets, and the barrier
// filter's output against the analytic vessel (written apart from the filter's model terms).
#include "flotilla/safety_filter.h"

#include <gtest/gtest.h>

#include <random>

#include "flotilla/analytic_vessel.h"
#include "flotilla/small_qp.h"

namespace flotilla {
namespace {

const HullParameters kPaperHull = HullParameters::FromArray(std::array<double, 9>{220, 295, 745, 3, 75, 105, 50, -25, 1.4}.data());

// Brute force: the minimiser is x0, or x0 projected onto the intersection of some set of at most
// d linearly independent constraints' planes; the feasible candidate nearest x0, or none.
std::optional<Eigen::Vector3d> BruteForce(int d, const Eigen::Vector3d& x0, const std::vector<QpConstraint>& q) {
  const int m = static_cast<int>(q.size());
  std::optional<Eigen::Vector3d> best;
  auto feasible = [&](const Eigen::VectorXd& x) {
    for (const QpConstraint& k : q) {
      const Eigen::VectorXd c = k.c.head(d);
      if (c.dot(x) < k.b - 1e-12 * (1 + std::fabs(k.b) + x.norm())) return false;
    }
    return true;
  };
  auto consider = [&](const std::vector<int>& set) {
    Eigen::MatrixXd N(d, set.size());
    Eigen::VectorXd b(set.size());
    for (size_t j = 0; j < set.size(); ++j) N.col(j) = q[set[j]].c.head(d), b[j] = q[set[j]].b;
    Eigen::VectorXd x = x0.head(d);
    if (!set.empty()) {
      const Eigen::MatrixXd G = N.transpose() * N;
      Eigen::FullPivLU<Eigen::MatrixXd> lu(G);
      if (lu.rank() < static_cast<int>(set.size())) return;
      x += N * lu.solve(b - N.transpose() * x);
    }
    if (!feasible(x)) return;
    Eigen::Vector3d full = Eigen::Vector3d::Zero();
    for (int i = 0; i < d; ++i) full[i] = x[i];
    if (!best || (full - x0).norm() < (*best - x0).norm()) best = full;
  };
  consider({});
  for (int i = 0; i < m; ++i) {
    consider({i});
    for (int j = i + 1; j < m && d >= 2; ++j) {
      consider({i, j});
      for (int k = j + 1; k < m && d >= 3; ++k) consider({i, j, k});
    }
  }
  return best;
}

TEST(SmallQp, MatchesBruteForceOverRandomProblems) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int solved = 0, infeasible = 0;
  for (int trial = 0; trial < 6000; ++trial) {
    const int d = 1 + trial % 3;
    const int m = 1 + static_cast<int>(rng() % 9);
    std::vector<QpConstraint> q(m);
    for (QpConstraint& k : q) {
      k.c = Eigen::Vector3d(u(rng), u(rng), u(rng));
      if (trial % 7 == 0) k.c = q[0].c * (u(rng) > 0 ? 1 : -1);  // parallel and opposite faces
      k.b = u(rng);
    }
    const Eigen::Vector3d x0(2 * u(rng), 2 * u(rng), 2 * u(rng));
    const QpResult r = ClosestFeasiblePoint(d, x0, q.data(), m);
    const auto expected = BruteForce(d, x0, q);
    ASSERT_NE(r.status, QpResult::Status::kIterationLimit) << "trial " << trial;
    if (expected) {
      ASSERT_EQ(r.status, QpResult::Status::kSolved) << "trial " << trial;
      // feasible, no farther from x0 than brute force's answer, and the same point: relative to its
      // size, since nearly parallel faces put some minimisers 100 m out (where the brute force's
      // LU solve is the less accurate of the two)
      auto worst = [&](const Eigen::Vector3d& x) {
        double w = 0;
        for (const QpConstraint& k : q) w = std::min(w, k.c.head(d).dot(x.head(d)) - k.b);
        return w;
      };
      const double size = 1 + expected->norm();
      EXPECT_GE(worst(r.x), -1e-12 * size) << "trial " << trial;
      EXPECT_LE((r.x - x0).head(d).norm(), (*expected - x0).head(d).norm() + 1e-10 * size) << "trial " << trial;
      EXPECT_LT((r.x - *expected).head(d).norm(), 1e-10 * size) << "trial " << trial;
      ++solved;
    } else {
      EXPECT_EQ(r.status, QpResult::Status::kInfeasible) << "trial " << trial;
      ++infeasible;
    }
  }
  EXPECT_GT(solved, 3000);
  EXPECT_GT(infeasible, 200);
}

TEST(SmallQp, AFeasibleStartIsItsOwnAnswerAndAZeroNormalThatAsksNothingIsMet) {
  const QpConstraint q[2] = {{Eigen::Vector3d(1, 0, 0), -1}, {Eigen::Vector3d::Zero(), 0}};
  const QpResult r = ClosestFeasiblePoint(2, Eigen::Vector3d(0.25, -3, 0), q, 2);
  ASSERT_EQ(r.status, QpResult::Status::kSolved);
  EXPECT_EQ(r.x.head<2>(), Eigen::Vector2d(0.25, -3));
  const QpConstraint impossible{Eigen::Vector3d::Zero(), 1};
  EXPECT_EQ(ClosestFeasiblePoint(2, Eigen::Vector3d::Zero(), &impossible, 1).status, QpResult::Status::kInfeasible);
}

// the world acceleration of the body point (c, 0) under (F, T), from the analytic vessel's state
// derivative: velocity R [u, v + r c], acceleration R [u' - r (v + r c), v' + c r' + r u]
Vec2 PointAcceleration(const VesselVector& s, const ControlInput& in, double c = kPaperHull.l) {
  const AnalyticVessel vessel(kPaperHull, Disturbance{});
  const VesselVector ds = vessel.Derivative(0.0, s, in.F, in.T);
  const double psi = s[2], u = s[3], v = s[4], r = s[5];
  const Eigen::Vector2d body(ds[3] - r * (v + r * c), ds[4] + c * ds[5] + r * u);
  Eigen::Matrix2d R;
  R << std::cos(psi), -std::sin(psi), std::sin(psi), std::cos(psi);
  return R * body;
}

Vec2 PointVelocity(const VesselVector& s, double c = kPaperHull.l) {
  const double psi = s[2];
  return Vec2(std::cos(psi) * s[3] - std::sin(psi) * (s[4] + s[5] * c), std::sin(psi) * s[3] + std::cos(psi) * (s[4] + s[5] * c));
}

std::unique_ptr<SafetyFilter> MakeFilter(double reach, SafetyParameters p, const ActuatorLimits* limits = nullptr) {
  const SafetyFilterDefinition* def = FindSafetyFilter("cbf");
  EXPECT_NE(def, nullptr);
  return def->make(SafetyContext{kPaperHull, limits, SafetyPoint(kPaperHull, p.point), reach, p});
}

// B'' + 2 a B' + a^2 B of a pair, for my point's acceleration `a` and the other's zero
double PairCondition(const Vec2& dp, const Vec2& dv, const Vec2& a, double D, double alpha) {
  const double B = dp.squaredNorm() - D * D, dB = 2 * dp.dot(dv), ddB = 2 * dv.squaredNorm() + 2 * dp.dot(a);
  return ddB + 2 * alpha * dB + alpha * alpha * B;
}

TEST(BarrierFilter, SafetyPointsRunFromWhereTCannotPushSidewaysToTheHandPoint) {
  EXPECT_EQ(SafetyPoint(kPaperHull, 1), kPaperHull.l);
  EXPECT_NEAR(SafetyPoint(kPaperHull, 0.5), 0.5 * (3.0 / 295 + 1.4), 1e-15);  // halfway from m23 / m22 to l
  // at c0 the analytic vessel's point does not accelerate sideways under T
  VesselVector rest = VesselVector::Zero();
  const Vec2 a = PointAcceleration(rest, ControlInput{0, 1000}, 3.0 / 295);
  EXPECT_NEAR(a.y(), 0, 1e-12);
  EXPECT_GT(PointAcceleration(rest, ControlInput{0, 1000}, SafetyPoint(kPaperHull, 0.5)).y(), 0);
}

// for safety points from the hand point towards the hull's centre, against a vessel that keeps its course
TEST(BarrierFilter, KeepsTheBarrierConditionOnTheAnalyticVesselAgainstAVesselThatKeepsItsCourse) {
  for (const double point : {1.0, 0.5, 0.2}) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1, 1);
    const SafetyParameters p{0.5, 20, 0.8, point};
    const double c = SafetyPoint(kPaperHull, point);
    const double reach = 2.0, other_reach = 1.0;
    const auto filter = MakeFilter(reach, p);
    int changed = 0;
    for (int trial = 0; trial < 500; ++trial) {
      VesselVector s;
      s << 0, 0, M_PI * u(rng), 1.5 * u(rng), 0.3 * u(rng), 0.4 * u(rng);
      SafetyObservation obs;
      obs.own = OwnState(s[2], s[3], s[4], s[5]);
      SafetyNeighbour n;
      n.relative_position = Vec2(6 * u(rng), 6 * u(rng));
      n.relative_velocity = Vec2(u(rng), u(rng)) - PointVelocity(s, c);
      n.reach = other_reach;
      n.reacts = false;
      obs.neighbours.push_back(n);
      const ControlInput law{2000 * u(rng), 2000 * u(rng)};
      const SafetyOutcome out = filter->Filter(obs, law);
      const double D = p.distance + reach + other_reach;
      const Vec2 dp = -n.relative_position, dv = -n.relative_velocity;
      if (!out.active) {
        EXPECT_EQ(out.input.F, law.F);
        EXPECT_EQ(out.input.T, law.T);
        EXPECT_GE(PairCondition(dp, dv, PointAcceleration(s, law, c), D, p.rate), -1e-9);
        continue;
      }
      ++changed;
      ASSERT_EQ(out.slack, 0) << "one constraint and no limits is always feasible";
      // the least change: the condition holds with equality
      EXPECT_NEAR(PairCondition(dp, dv, PointAcceleration(s, out.input, c), D, p.rate), 0, 1e-7 * (1 + dp.squaredNorm()))
          << "point " << point;
      EXPECT_LT(PairCondition(dp, dv, PointAcceleration(s, law, c), D, p.rate), 0);
    }
    EXPECT_GT(changed, 50);
  }
}

TEST(BarrierFilter, TwoVesselsThatBothFilterEachTakeHalf) {
  const SafetyParameters p{0, 20, 1, 1};
  const auto filter = MakeFilter(1, p);
  VesselVector s;
  s << 0, 0, 0, 1, 0, 0;
  SafetyObservation obs;
  obs.own = OwnState(0, 1, 0, 0);
  obs.neighbours.push_back({Vec2(3, 0), Vec2(-2, 0), 1, true});  // head-on, closing at 2 m/s
  const SafetyOutcome out = filter->Filter(obs, ControlInput{0, 0});
  ASSERT_TRUE(out.active);
  const Vec2 dp(-3, 0), dv(2, 0);
  // mine alone meets half of what the pair needs: 2 dp . a_i = -(2|dv|^2 + 2 B' + B) / 2
  const double K = 2 * dv.squaredNorm() + 2 * 2 * dp.dot(dv) + (dp.squaredNorm() - 4);
  EXPECT_NEAR(2 * dp.dot(PointAcceleration(s, out.input)), -K / 2, 1e-8);
}

TEST(BarrierFilter, RespectsTheActuatorLimitsAndReportsTheSlackWhenSqueezed) {
  ActuatorLimits limits;
  limits.F_min = -300, limits.F_max = 300, limits.T_min = -400, limits.T_max = 400;
  const SafetyParameters p{0.2, 20, 1, 0.5};
  const auto filter = MakeFilter(1, p, &limits);
  SafetyObservation obs;
  obs.own = OwnState(0.3, 0.5, 0.1, 0.05);
  // a neighbour ahead closing fast: the limits allow only part of the braking it needs
  obs.neighbours.push_back({Vec2(2.6, 0.4), Vec2(-3, 0), 1, false});
  const SafetyOutcome out = filter->Filter(obs, ControlInput{250, 0});
  ASSERT_TRUE(out.active);
  EXPECT_GT(out.slack, 0);
  EXPECT_GE(out.input.F, limits.F_min - 1e-9);
  EXPECT_LE(out.input.F, limits.F_max + 1e-9);
  EXPECT_GE(out.input.T, limits.T_min - 1e-9);
  EXPECT_LE(out.input.T, limits.T_max + 1e-9);
  // squeezed between two that both come in: no input helps, and the answer stays finite
  SafetyObservation squeezed;
  squeezed.own = OwnState(0, 0, 0, 0);
  squeezed.neighbours.push_back({Vec2(1.5, 0), Vec2(-1, 0), 1, false});
  squeezed.neighbours.push_back({Vec2(-1.5, 0), Vec2(1, 0), 1, false});
  const SafetyOutcome s = MakeFilter(1, p)->Filter(squeezed, ControlInput{10, 0});
  EXPECT_TRUE(s.active);
  EXPECT_GT(s.slack, 0);
  EXPECT_TRUE(std::isfinite(s.input.F) && std::isfinite(s.input.T));
}

// an obstacle ahead of random states and safety points: the filtered input meets the condition
// n . a + 2 α n . v + α^2 B = 0 on the analytic vessel's point, and it brakes or turns away
TEST(BarrierFilter, KeepsOffAnObstacle) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  int changed = 0;
  for (const double point : {1.0, 0.5}) {
    const SafetyParameters p{0.3, 20, 1.5, point};
    const double c = SafetyPoint(kPaperHull, point);
    const auto filter = MakeFilter(1.5, p);
    for (int trial = 0; trial < 300; ++trial) {
      VesselVector s;
      s << 0, 0, M_PI * u(rng), 1.2 + 0.5 * u(rng), 0.2 * u(rng), 0.3 * u(rng);
      SafetyObservation obs;
      obs.own = OwnState(s[2], s[3], s[4], s[5]);
      const double angle = M_PI * u(rng);
      const Vec2 n(std::cos(angle), std::sin(angle));  // from the obstacle towards the point
      const double d = 2 + u(rng);
      obs.obstacles.push_back({d, n});
      const ControlInput law{800 * u(rng), 800 * u(rng)};
      const SafetyOutcome out = filter->Filter(obs, law);
      const double B = d - 1.5 - 0.3;
      auto condition = [&](const ControlInput& in) {
        return n.dot(PointAcceleration(s, in, c)) + 2 * p.rate * n.dot(PointVelocity(s, c)) + p.rate * p.rate * B;
      };
      if (!out.active) {
        EXPECT_GE(condition(law), -1e-9);
        continue;
      }
      ++changed;
      EXPECT_LT(condition(law), 0);
      EXPECT_NEAR(condition(out.input), 0, 1e-8) << "point " << point << " trial " << trial;
    }
  }
  EXPECT_GT(changed, 100);
}

// with someone in range, a command that meets every barrier but not the limits is brought within
// them (the actuators would clip it, maybe into a barrier); with nobody in range it is left alone
TEST(BarrierFilter, ACommandBeyondTheLimitsIsBroughtWithinThemOnlyWithSomeoneInRange) {
  ActuatorLimits limits;
  limits.F_min = -300, limits.F_max = 300, limits.T_min = -400, limits.T_max = 400;
  const auto filter = MakeFilter(1, SafetyParameters{0.2, 20, 2, 0.5}, &limits);
  SafetyObservation obs;
  obs.own = OwnState(0.3, 0.5, 0.1, 0.05);
  const ControlInput law{900, -50};
  const SafetyOutcome alone = filter->Filter(obs, law);
  EXPECT_FALSE(alone.active);
  EXPECT_EQ(alone.input.F, 900);
  obs.neighbours.push_back({Vec2(15, 10), Vec2(0, 0), 1, true});  // far and still: its barrier holds
  const SafetyOutcome near = filter->Filter(obs, law);
  EXPECT_TRUE(near.active);
  EXPECT_EQ(near.slack, 0);
  EXPECT_NEAR(near.input.F, 300, 1e-9);  // the least change: F clipped, T as it was
  EXPECT_NEAR(near.input.T, -50, 1e-9);
}

TEST(SafetyFilterRegistry, NamesItsFiltersAndRefusesATakenName) {
  EXPECT_EQ(SafetyFilterNames().front(), "cbf");
  EXPECT_EQ(FindSafetyFilter("nope"), nullptr);
  EXPECT_THROW(RegisterSafetyFilter(BarrierFilterDefinition()), std::invalid_argument);
  EXPECT_THROW(RegisterSafetyFilter({"none", "", BarrierFilterDefinition().make}), std::invalid_argument);
}

}  // namespace
}  // namespace flotilla
