// The controllers' model terms against the analytic vessel (errata 2, 3, 5), and sgn/sat.
#include "flotilla/controllers.h"

#include <gtest/gtest.h>

#include <random>

#include "flotilla/analytic_vessel.h"
#include "flotilla/integrator.h"

namespace flotilla {
namespace {

const HullParameters kPaperHull = HullParameters::FromArray(std::array<double, 9>{220, 295, 745, 3, 75, 105, 50, -25, 1.4}.data());

// R^T h'' of the analytic vessel, straight from its state derivative
Vec2 BodyHandAcceleration(const AnalyticVessel& vessel, const VesselVector& s, double F, double T, double l) {
  const VesselVector ds = vessel.Derivative(0.0, s, F, T);
  const double psi = s[2], u = s[3], v = s[4], r = s[5];
  const double du = ds[3], dv = ds[4], dr = ds[5];
  // h' = R [u, v + r l]  =>  h'' = R' [u, v + r l] + R [du, dv + dr l],  R' = r R S
  const Eigen::Vector2d w(u, v + r * l);
  const Eigen::Vector2d rotated_w(-r * w.y(), r * w.x());
  Eigen::Matrix2d R;
  R << std::cos(psi), -std::sin(psi), std::sin(psi), std::cos(psi);
  const Eigen::Vector2d hdd = R * rotated_w + R * Eigen::Vector2d(du, dv + dr * l);
  return R.transpose() * hdd;
}

// CyberShip II (models/cybership2.xml): a non-symmetric D_L and nonlinear damping
HullParameters CyberShip2() {
  HullParameters p = HullParameters::FromArray(std::array<double, 9>{25.8, 33.8, 2.76, 1.0948, 0.72253, 0.88965, 1.9, 7.25, 12}.data());
  p.d32 = -0.0313;
  p.d11_u = 1.32742, p.d11_uu = 5.86643, p.d22_v = 36.47287, p.d22_r = 0.805, p.d23_v = 0.845, p.d23_r = 3.45;
  p.d32_v = -3.95645, p.d32_r = -0.130, p.d33_v = -0.080, p.d33_r = 0.750;
  return p;
}

TEST(HandPointModel, MatchesTheVesselsTrueHandPointAcceleration) {
  // errata 2 (the -r v and +r u terms), 3 (b_v + b_r l) and 5 (b's from M^-1); and the model's
  // nonlinear damping against the analytic vessel's
  for (const HullParameters& hull : {kPaperHull, CyberShip2()}) {
    const AnalyticVessel vessel(hull, Disturbance{});
    const HandPointModel model(hull);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> x(-2, 2);
    for (int trial = 0; trial < 100; ++trial) {
      VesselVector s;
      s << x(rng), x(rng), x(rng), x(rng), x(rng), x(rng);
      const double F = 300 * x(rng), T = 500 * x(rng);
      const OwnState own{s[2], s[3], s[4], s[5]};
      const Vec2 expected = BodyHandAcceleration(vessel, s, F, T, hull.l);
      const Vec2 modelled = model.Drift(own) + Vec2(hull.b_u() * F, (hull.b_v() + hull.b_r() * hull.l) * T);
      EXPECT_LT((expected - modelled).norm(), 1e-10 * (1 + expected.norm())) << hull.m11;
      // and InputFor inverts it
      const ControlInput in = model.InputFor(own, expected);
      EXPECT_NEAR(in.F, F, 1e-8 * (1 + std::fabs(F)));
      EXPECT_NEAR(in.T, T, 1e-8 * (1 + std::fabs(T)));
    }
  }
}

TEST(HandPointModel, PaperPrintedAccelerationIsWrongWhenTurning) {
  // the printed [u' - r^2 l, v' + l r'] drops -r v and +r u: visible as soon as r != 0
  const AnalyticVessel vessel(kPaperHull, Disturbance{});
  VesselVector s;
  s << 0, 0, 0.3, 1.0, 0.4, 0.5;
  const VesselVector ds = vessel.Derivative(0, s, 100, 50);
  const Vec2 printed(ds[3] - s[5] * s[5] * 1.4, ds[4] + 1.4 * ds[5]);
  const Vec2 truth = BodyHandAcceleration(vessel, s, 100, 50, 1.4);
  EXPECT_NEAR((truth - printed).x(), -s[5] * s[4], 1e-12);
  EXPECT_NEAR((truth - printed).y(), s[5] * s[3], 1e-12);
}

TEST(InputCoefficients, FromTheInverseInertia) {
  const double det = 295.0 * 745 - 9;
  EXPECT_DOUBLE_EQ(kPaperHull.b_u(), 1.0 / 220);
  EXPECT_DOUBLE_EQ(kPaperHull.b_v(), -3.0 / det);
  EXPECT_DOUBLE_EQ(kPaperHull.b_r(), 295.0 / det);
}

TEST(SwitchingFunction, SgnAndBoundaryLayer) {
  const SwitchingFunction sgn{0};
  EXPECT_EQ(sgn(Vec2(-3, 0.001)), Vec2(-1, 1));
  EXPECT_EQ(sgn(Vec2(0, 0)), Vec2(0, 0));
  const SwitchingFunction sat{0.1};
  EXPECT_EQ(sat(Vec2(0.05, -7)), Vec2(0.5, -1));
}

TEST(VelocityLaw, SlidingVariableDecaysAtRateK) {
  // one follower of a 3-agent triangle, alone with its controller and exact model: with the
  // disturbance off, V = |s|^2/2 obeys V' = -2k V - 2 gamma |s|_1, so |s| falls at least as e^{-k t}
  Triangle t{0, 1, 2, M_PI / 3, M_PI / 3, M_PI / 3, "t"};
  const Formation f(3, {0, 1}, {t});
  const VelocityLaw law(f, 2, kPaperHull, {3, 1.5, 0.15, 0.0}, SwitchingFunction{});
  const AnalyticVessel vessel(kPaperHull, Disturbance{});
  const Vec2 h0(0, 0), h1(0, 4);
  VesselVector s;
  s << -5, 1, 0.4, 0.2, 0.1, 0.05;
  Eigen::Matrix<double, 8, 1> x;
  x << s, 0, 0;
  auto sliding = [&](const Eigen::Matrix<double, 8, 1>& state) {
    const AgentMotion me = MotionOf(state[0], state[1], state[2], state[3], state[4], state[5], 1.4);
    FollowerObservation obs{{state[2], state[3], state[4], state[5]}, {h0 - me.hand_point, h1 - me.hand_point},
                            {-me.hand_velocity, -me.hand_velocity}};
    double theta_dot[2];
    law.Compute(obs, state.data() + 6, theta_dot);
    const Vec2 grad = f.Gradient(2, [&](int b) { return obs.relative_position[b]; });
    return (me.hand_velocity + 1.5 * grad + 0.15 * Vec2(state[6], state[7])).norm();
  };
  std::function<Eigen::Matrix<double, 8, 1>(double, const Eigen::Matrix<double, 8, 1>&)> rhs =
      [&](double tau, const Eigen::Matrix<double, 8, 1>& state) {
        const AgentMotion me = MotionOf(state[0], state[1], state[2], state[3], state[4], state[5], 1.4);
        FollowerObservation obs{{state[2], state[3], state[4], state[5]}, {h0 - me.hand_point, h1 - me.hand_point},
                                {-me.hand_velocity, -me.hand_velocity}};
        Eigen::Matrix<double, 8, 1> d;
        const ControlInput in = law.Compute(obs, state.data() + 6, d.data() + 6);
        d.head<6>() = vessel.Derivative(tau, state.head<6>(), in.F, in.T);
        return d;
      };
  const double s0 = sliding(x);
  for (int k = 0; k < 1000; ++k) x = Rk4::Step(rhs, k * 1e-3, x, 1e-3);
  EXPECT_NEAR(sliding(x) / s0, std::exp(-3.0), 1e-6);
}

}  // namespace
}  // namespace flotilla
