// The leaders' similarity motions: the paper's constant velocity to the bit, derivatives against
// finite differences, angles kept, the waypoint spline's continuity, bad parameters refused.
#include "flotilla/leader_motion.h"

#include <gtest/gtest.h>

#include <cmath>

namespace flotilla {
namespace {

const Vec2 kLeaders[3] = {Vec2(5, 5), Vec2(5, 10), Vec2(9, 7)};

double Angle(const Vec2& at, const Vec2& a, const Vec2& b) {
  const Vec2 u = a - at, v = b - at;
  return std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v));
}

TEST(LeaderTrajectory, ConstantVelocityIsThePapersToTheBit) {
  const Vec2 v0(0.4, 0.1);
  const LeaderTrajectory motion = LeaderTrajectory::Constant(v0);
  EXPECT_TRUE(motion.is_translation());
  for (double t : {0.0, 0.001, 1.7, 39.999, 40.0}) {
    const LeaderPoint p = motion.At(kLeaders[0], t);
    const Vec2 paper = kLeaders[0] + v0 * t;
    EXPECT_EQ(p.h.x(), paper.x());
    EXPECT_EQ(p.h.y(), paper.y());
    EXPECT_EQ(p.dh, v0);
  }
}

// h's derivatives against central differences of the next lower one
void ExpectConsistentDerivatives(const LeaderTrajectory& motion, double t_end) {
  const double e = 1e-5;
  for (double t = 0.3; t < t_end; t += t_end / 37) {
    for (const Vec2& h0 : kLeaders) {
      const LeaderPoint p = motion.At(h0, t), before = motion.At(h0, t - e), after = motion.At(h0, t + e);
      EXPECT_LT((p.dh - (after.h - before.h) / (2 * e)).norm(), 1e-6 * (1 + p.dh.norm())) << t;
      EXPECT_LT((p.ddh - (after.dh - before.dh) / (2 * e)).norm(), 1e-6 * (1 + p.ddh.norm())) << t;
      EXPECT_LT((p.dddh - (after.ddh - before.ddh) / (2 * e)).norm(), 1e-5 * (1 + p.dddh.norm())) << t;
    }
  }
}

void ExpectAnglesKept(const LeaderTrajectory& motion, double t_end) {
  const double a0 = Angle(kLeaders[0], kLeaders[1], kLeaders[2]), b0 = Angle(kLeaders[1], kLeaders[2], kLeaders[0]);
  for (double t = 0; t <= t_end; t += t_end / 50) {
    const Vec2 h0 = motion.At(kLeaders[0], t).h, h1 = motion.At(kLeaders[1], t).h, h2 = motion.At(kLeaders[2], t).h;
    EXPECT_NEAR(Angle(h0, h1, h2), a0, 1e-12) << t;
    EXPECT_NEAR(Angle(h1, h2, h0), b0, 1e-12) << t;
  }
}

TEST(LeaderTrajectory, ArcFollowingItsCourseWhileBreathing) {
  auto path = std::make_shared<ArcPath>(0.5, 0.05, 0.3);
  const LeaderTrajectory motion(Vec2(6, 7), path, std::make_shared<CourseProfile>(path),
                            std::make_shared<SineProfile>(1.0, 0.3, 0.4, 0.0));
  EXPECT_FALSE(motion.is_translation());
  EXPECT_LT((motion.At(kLeaders[1], 0).h - kLeaders[1]).norm(), 1e-15);  // starts where the scene says
  ExpectConsistentDerivatives(motion, 60);
  ExpectAnglesKept(motion, 200);
  // the course of an arc turns at its rate, also past ±π
  CourseProfile course(path);
  EXPECT_NEAR(course.At(100).x, 5.0, 1e-12);
  EXPECT_NEAR(course.At(100).dx, 0.05, 1e-15);
  EXPECT_NEAR(course.At(100).ddx, 0, 1e-15);
  EXPECT_NEAR(course.At(100).dddx, 0, 1e-15);
}

TEST(LeaderTrajectory, WaypointsWithARotationAndAScaleRamp) {
  auto path = std::make_shared<WaypointPath>(std::vector<Vec2>{{6, 7}, {20, 7}, {30, 15}, {30, 30}, {10, 40}}, 0.5);
  const LeaderTrajectory motion(Vec2(6, 7), path, std::make_shared<RateProfile>(0.0, 0.02),
                            std::make_shared<RampProfile>(1.0, 0.5, 10, 30));
  ExpectConsistentDerivatives(motion, path->end_time() + 20);
  ExpectAnglesKept(motion, path->end_time() + 20);
}

TEST(WaypointPath, PassesItsPointsAndIsC2) {
  const std::vector<Vec2> points{{0, 0}, {10, 0}, {15, 8}, {5, 12}};
  const WaypointPath path(points, 0.8);
  double t = 0;
  for (size_t k = 1; k < points.size(); ++k) {
    t += (points[k] - points[k - 1]).norm() / 0.8;
    EXPECT_LT((path.At(t).d - (points[k] - points[0])).norm(), 1e-9) << k;
    const double e = 1e-7;
    const PathState before = path.At(t - e), after = path.At(t + e);
    EXPECT_LT((before.v - after.v).norm(), 1e-5) << k;
    EXPECT_LT((before.a - after.a).norm(), 1e-5) << k;  // continuous acceleration
  }
  EXPECT_NEAR(path.end_time(), t, 1e-12);
  // afterwards straight on
  EXPECT_EQ(path.At(t + 5).a, Vec2::Zero());
  EXPECT_LT((path.At(t + 5).v - path.At(t - 1e-9).v).norm(), 1e-6);
  // the course follows the velocity continuously
  const double e = 1e-6;
  for (double s = 0.1; s < t; s += 0.37) {
    EXPECT_LT(std::fabs(path.Course(s + e) - path.Course(s)), 1e-4) << s;
  }
}

// The course is unwrapped exactly (where a velocity component changes sign), however long the
// path: once a table every 0.01 s over the whole path, it took 4 GB for a long path and never
// ended for one whose times no longer advanced by 0.01 s.
TEST(WaypointPath, TheCourseOfALongPathIsCheapAndExact) {
  const WaypointPath straight({{0, 0}, {1e9, 1e9}}, 1e-3);  // 1.4e12 s of travel
  for (double t : {0.0, 1.0, 1e6, 1e12, 2e12}) EXPECT_DOUBLE_EQ(straight.Course(t), M_PI / 4) << t;
  // a spiral that turns four times: the course against a dense unwrapping of the velocity
  std::vector<Vec2> points;
  for (int k = 0; k <= 64; ++k) {
    const double a = k * M_PI / 8, r = 10 + 2 * k;
    points.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  const WaypointPath spiral(points, 0.7);
  double unwrapped = spiral.Course(0);
  for (double t = 0; t < spiral.end_time() + 10; t += 0.002) {
    const Vec2 v = spiral.At(t).v;
    unwrapped += std::remainder(std::atan2(v.y(), v.x()) - unwrapped, 2 * M_PI);
    ASSERT_NEAR(spiral.Course(t), unwrapped, 1e-9) << t;
  }
  EXPECT_GT(unwrapped - spiral.Course(0), 7 * M_PI);  // it did turn four times
}

TEST(LeaderTrajectory, APrescribedBodyLeadsWithItsHandPoint) {
  auto path = std::make_shared<ArcPath>(0.5, 0.05, 0.3);
  const LeaderTrajectory motion(Vec2(6, 7), path, std::make_shared<RateProfile>(0.0, 0.01),
                            std::make_shared<SineProfile>(1.0, 0.3, 0.4, 0.0));
  const double l = 1.4, e = 1e-5;
  for (double t = 0.5; t < 60; t += 3.1) {
    const PrescribedBody b = PrescribedBodyOf(motion.At(kLeaders[0], t), l);
    const PrescribedBody before = PrescribedBodyOf(motion.At(kLeaders[0], t - e), l),
                         after = PrescribedBodyOf(motion.At(kLeaders[0], t + e), l);
    // the hand point of that pose is h
    EXPECT_LT((Vec2(b.x + l * std::cos(b.psi), b.y + l * std::sin(b.psi)) - motion.At(kLeaders[0], t).h).norm(), 1e-12);
    EXPECT_NEAR(b.dx, (after.x - before.x) / (2 * e), 1e-7);
    EXPECT_NEAR(b.dpsi, (after.psi - before.psi) / (2 * e), 1e-7);
    EXPECT_NEAR(b.ddx, (after.dx - before.dx) / (2 * e), 1e-6);
    EXPECT_NEAR(b.ddy, (after.dy - before.dy) / (2 * e), 1e-6);
    EXPECT_NEAR(b.ddpsi, (after.dpsi - before.dpsi) / (2 * e), 1e-6);
    // and it moves along its heading at the hand point: no sideways slip of h
    const Vec2 lead = motion.At(kLeaders[0], t).dh;
    EXPECT_NEAR(-std::sin(b.psi) * lead.x() + std::cos(b.psi) * lead.y(), 0, 1e-12);
  }
  EXPECT_THROW(PrescribedBodyOf(LeaderPoint{}, l), std::runtime_error);
}

TEST(LeaderTrajectory, RefusesWhatCannotBeFollowed) {
  EXPECT_THROW(WaypointPath({{1, 1}}, 1.0), std::invalid_argument);
  EXPECT_THROW(WaypointPath({{1, 1}, {2, 2}, {2, 2}}, 1.0), std::invalid_argument);  // a zero-length segment
  EXPECT_THROW(WaypointPath({{1, 1}, {2, 2}}, 0.0), std::invalid_argument);
  EXPECT_THROW(ArcPath(-1, 0.1, 0), std::invalid_argument);
  EXPECT_THROW(RampProfile(1, 0.5, 10, 10), std::invalid_argument);
  EXPECT_THROW(LeaderTrajectory(Vec2::Zero(), std::make_shared<ConstantVelocityPath>(Vec2(1, 0)),
                            std::make_shared<ConstantProfile>(0.0), std::make_shared<ConstantProfile>(0.0)),
               std::invalid_argument);
}

}  // namespace
}  // namespace flotilla
