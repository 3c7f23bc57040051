// Footprints and their signed separation: closed forms (rectangles, circles, stadiums, ellipses;
// apart, touching, overlapping, nested), and an independent library at 20,000 random poses: FCL's
// distances where the shapes are apart, its box-box contacts where rectangles overlap.
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <fcl/fcl.h>
#include <gtest/gtest.h>

#include "flotilla/fleet_footprints.h"
#include "flotilla/footprint.h"
#include "test_support.h"

namespace flotilla {
namespace {

Separation Between(const Footprint& a, double ax, double ay, double apsi, const Footprint& b, double bx, double by, double bpsi) {
  return SignedSeparation(PlacedFootprint(a, ax, ay, apsi), PlacedFootprint(b, bx, by, bpsi));
}

// every outline point lies on the boundary: at signed distance 0 from the footprint, as a point
TEST(Outline, EveryPointIsOnTheBoundaryAndARectangleIsItsCorners) {
  const Footprint point = Footprint::Circle(0);
  const Footprint shapes[] = {Footprint::Rectangle(1.2, 0.45), Footprint::Ellipse(0.6275, 0.145), Footprint::Circle(0.5),
                              Footprint::Stadium(1, 0.3)};
  for (const Footprint& f : shapes) {
    const PlacedFootprint placed(f, 3, -2, 0.7);
    const std::vector<Eigen::Vector2d> outline = Outline(placed, 64);
    ASSERT_GE(outline.size(), 4u);
    double area = 0;
    for (size_t i = 0; i < outline.size(); ++i) {
      const Eigen::Vector2d& q = outline[i];
      EXPECT_NEAR(SignedSeparation(PlacedFootprint(point, q.x(), q.y(), 0.0), placed).distance, 0, 1e-9);
      const Eigen::Vector2d& r = outline[(i + 1) % outline.size()];
      area += q.x() * r.y() - q.y() * r.x();
    }
    EXPECT_GT(area, 0) << "counter-clockwise";
  }
  const std::vector<Eigen::Vector2d> box = Outline(PlacedFootprint(shapes[0], 0, 0, 0.0));
  ASSERT_EQ(box.size(), 4u);
  EXPECT_EQ(box[0], Eigen::Vector2d(1.2, -0.45));
  EXPECT_EQ(box[2], Eigen::Vector2d(-1.2, 0.45));
}

// a point core inside a rectangle, as deep as its nearest side (GJK ends with the origin on its
// simplex, where rounding once made it "apart by 1e-17")
TEST(Separation, APointCoreInsideARectangleIsAsDeepAsItsNearestSide) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  const Footprint box = Footprint::Rectangle(1.2, 0.45), point = Footprint::Circle(0), disk = Footprint::Circle(0.3);
  for (int trial = 0; trial < 2000; ++trial) {
    const double psi = M_PI * u(rng), px = 1.2 * u(rng), py = 0.45 * u(rng);
    const PlacedFootprint placed(box, 2 * u(rng), 2 * u(rng), psi);
    const Eigen::Vector2d q = placed.centre + placed.axes.ToWorld(Eigen::Vector2d(px, py));
    const double depth = std::min(1.2 - std::fabs(px), 0.45 - std::fabs(py));
    EXPECT_NEAR(SignedSeparation(PlacedFootprint(point, q.x(), q.y(), 0.0), placed).distance, -depth, 1e-9) << trial;
    EXPECT_NEAR(SignedSeparation(placed, PlacedFootprint(disk, q.x(), q.y(), 0.0)).distance, -depth - 0.3, 1e-9) << trial;
  }
}

TEST(Separation, RectanglesApartTouchingOverlappingNested) {
  const Footprint big = Footprint::Rectangle(2, 1), small = Footprint::Rectangle(1, 0.5), unit = Footprint::Rectangle(1, 1);
  EXPECT_NEAR(Between(big, 0, 0, 0, small, 5, 0.2, 0).distance, 2, 1e-12);
  EXPECT_NEAR(Between(unit, 0, 0, 0, unit, 3, 4, 0).distance, std::sqrt(5.0), 1e-12);  // corner to corner
  EXPECT_NEAR(Between(unit, 0, 0, 0, unit, 4, 0, M_PI / 4).distance, 3 - std::sqrt(2.0), 1e-12);  // a corner to a face
  EXPECT_NEAR(Between(unit, 0, 0, 0, unit, 2, 0.5, 0).distance, 0, 1e-12);  // touching faces
  const Separation overlap = Between(big, 0, 0, 0, small, 2.5, 0, 0);
  EXPECT_NEAR(overlap.distance, -0.5, 1e-12);
  EXPECT_NEAR(overlap.normal.x(), 1, 1e-12);
  EXPECT_NEAR((overlap.on_b - overlap.on_a - overlap.distance * overlap.normal).norm(), 0, 1e-12);
  const Separation nested = Between(big, 0, 0, 0, Footprint::Rectangle(0.5, 0.2), 0.3, 0.1, 0);  // the shortest way out is up
  EXPECT_NEAR(nested.distance, -1.1, 1e-12);
  EXPECT_NEAR(nested.normal.y(), 1, 1e-12);
  // the same pair seen from the other side, and both turned and moved together
  EXPECT_NEAR(Between(small, 2.5, 0, 0, big, 0, 0, 0).distance, -0.5, 1e-12);
  const double c = std::cos(0.7), s = std::sin(0.7);
  EXPECT_NEAR(Between(big, 10, -3, 0.7, small, 10 + 2.5 * c, -3 + 2.5 * s, 0.7).distance, -0.5, 1e-12);
}

TEST(Separation, CirclesAndStadiumsAsTheirRadiiSay) {
  EXPECT_NEAR(Between(Footprint::Circle(1), 0, 0, 0, Footprint::Circle(2), 3, 4, 0).distance, 2, 1e-12);
  EXPECT_NEAR(Between(Footprint::Circle(1), 0, 0, 0, Footprint::Circle(2), 0, 2, 0).distance, -1, 1e-12);
  EXPECT_NEAR(Between(Footprint::Circle(1), 0, 0, 0, Footprint::Circle(2), 0, 0, 0).distance, -3, 1e-12);  // concentric
  const Footprint stadium = Footprint::Stadium(2, 0.5);
  EXPECT_NEAR(Between(stadium, 0, 0, 0, Footprint::Circle(1), 0, 3, 0).distance, 1.5, 1e-12);
  EXPECT_NEAR(Between(stadium, 0, 0, 0, Footprint::Circle(1), 4, 0, 0).distance, 0.5, 1e-12);
  EXPECT_NEAR(Between(stadium, 0, 0, M_PI / 2, Footprint::Circle(1), 0, 4, 0).distance, 0.5, 1e-12);
  EXPECT_NEAR(Between(stadium, 0, 0, 0, Footprint::Rectangle(1, 1), 0, 1.2, 0).distance, -0.3, 1e-12);
}

TEST(Separation, EllipsesAgainstTheirSupportFunction) {
  const Footprint e = Footprint::Ellipse(3, 1);
  EXPECT_NEAR(Between(e, 0, 0, 0, Footprint::Rectangle(1, 1), 5, 0, 0).distance, 1, 1e-10);
  EXPECT_NEAR(Between(e, 0, 0, 0, Footprint::Rectangle(1, 1), 0, 3, 0).distance, 1, 1e-10);
  EXPECT_NEAR(Between(e, 0, 0, 0, Footprint::Rectangle(1, 1), 3.5, 0, 0).distance, -0.5, 1e-10);
  // a turned ellipse below the long face of a wide rectangle: y0 - 1 - sqrt(a² sin² + b² cos²)
  for (double theta = 0; theta < M_PI; theta += 0.1) {
    const double h = std::sqrt(9 * std::sin(theta) * std::sin(theta) + std::cos(theta) * std::cos(theta));
    for (double y0 : {5.0, 3.2, 2.0, 1.5}) {
      const Separation s = Between(e, 0, 0, theta, Footprint::Rectangle(1000, 1), 0.3, y0, 0);
      EXPECT_NEAR(s.distance, y0 - 1 - h, 1e-9) << theta << " " << y0;
      // the witnesses: on the ellipse's top and on the rectangle's face, one distance apart
      EXPECT_NEAR((s.on_b - s.on_a - s.distance * s.normal).norm(), 0, 1e-9) << theta << " " << y0;
      EXPECT_NEAR(s.on_b.y(), y0 - 1, 1e-9) << theta << " " << y0;
      EXPECT_LT(std::fabs(s.on_b.x()), 10) << theta << " " << y0;
    }
  }
}

// the distance from p to the ellipse x²/a² + y²/b² = 1 (p outside, first quadrant), by bisection
// on the closest point's parameter t of (a² x / (t + a²), b² y / (t + b²)) (Eberly)
double PointToEllipse(double a, double b, double x, double y) {
  x = std::fabs(x);
  y = std::fabs(y);
  auto f = [&](double t) { return std::pow(a * x / (t + a * a), 2) + std::pow(b * y / (t + b * b), 2) - 1; };
  double lo = -std::min(a, b) * std::min(a, b), hi = std::hypot(a * x, b * y);
  for (int i = 0; i < 400; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 0 ? lo : hi) = mid;
  }
  const double t = 0.5 * (lo + hi);
  return std::hypot(x - a * a * x / (t + a * a), y - b * b * y / (t + b * b));
}

TEST(Separation, AnEllipseAndACircleAsThePointToEllipseDistance) {
  std::mt19937_64 random(3);
  std::uniform_real_distribution<double> u(-12, 12);
  int checked = 0;
  for (int n = 0; n < 2000; ++n) {
    const double x = u(random), y = u(random);
    if (x * x / 16 + y * y / 2.25 <= 1.05) continue;  // outside only
    const double r = 0.25;
    const double expected = PointToEllipse(4, 1.5, x, y) - r;
    const double got = Between(Footprint::Ellipse(4, 1.5), 0, 0, 0, Footprint::Circle(r), x, y, 0).distance;
    ASSERT_NEAR(got, expected, 1e-9) << x << ", " << y;
    ++checked;
  }
  EXPECT_GT(checked, 1000);
}

// FCL's distance (GJK, libccd) between the same shapes as tall prisms, or an ellipsoid as tall as
// they are (its widest section is the ellipse), or a capsule lying along x: the planar distance
double FclDistance(const std::shared_ptr<fcl::CollisionGeometryd>& a, const double* pa, bool lying_a,
                   const std::shared_ptr<fcl::CollisionGeometryd>& b, const double* pb) {
  auto place = [](const double* p, bool lying) {
    fcl::Transform3d t = fcl::Transform3d::Identity();
    t.translation() = fcl::Vector3d(p[0], p[1], 0);
    t.linear() = fcl::AngleAxisd(p[2], fcl::Vector3d::UnitZ()).toRotationMatrix();
    if (lying) t.linear() = t.linear() * fcl::AngleAxisd(M_PI / 2, fcl::Vector3d::UnitY()).toRotationMatrix();
    return t;
  };
  fcl::CollisionObjectd oa(a, place(pa, lying_a)), ob(b, place(pb, false));
  fcl::DistanceRequestd request;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  request.distance_tolerance = 1e-12;
  fcl::DistanceResultd result;
  fcl::distance(&oa, &ob, request, result);
  return result.min_distance;
}

TEST(Separation, ApartAsFclHasItAtRandomPoses) {
  struct Pair {
    const char* name;
    Footprint ours;
    std::shared_ptr<fcl::CollisionGeometryd> theirs;
    bool lying;
  };
  const Footprint rectangle = Footprint::Rectangle(1.1, 0.9);
  const auto box = std::make_shared<fcl::Boxd>(2.2, 1.8, 200);
  const std::vector<Pair> pairs = {
      {"rectangle", Footprint::Rectangle(2.5, 0.6), std::make_shared<fcl::Boxd>(5, 1.2, 200), false},
      {"ellipse", Footprint::Ellipse(2.5, 0.8), std::make_shared<fcl::Ellipsoidd>(2.5, 0.8, 1000), false},
      {"circle", Footprint::Circle(0.7), std::make_shared<fcl::Cylinderd>(0.7, 200), false},
      {"stadium", Footprint::Stadium(1.5, 0.4), std::make_shared<fcl::Capsuled>(0.4, 3.0), true},
  };
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> position(-6, 6), angle(-M_PI, M_PI);
  for (const Pair& pair : pairs) {
    double worst = 0;
    int apart = 0;
    for (int n = 0; n < 2500; ++n) {
      const double pa[3] = {position(random), position(random), angle(random)};
      const double pb[3] = {position(random), position(random), angle(random)};
      const double ours = Between(pair.ours, pa[0], pa[1], pa[2], rectangle, pb[0], pb[1], pb[2]).distance;
      if (ours <= 1e-6) continue;  // FCL's distance is 0 or -1 for an overlap: MuJoCo's test below
      const double theirs = FclDistance(pair.theirs, pa, pair.lying, box, pb);
      ASSERT_NEAR(ours, theirs, 1e-9) << pair.name << ", pose pair " << n;
      worst = std::max(worst, std::fabs(ours - theirs));
      ++apart;
    }
    EXPECT_GT(apart, 2000) << pair.name;
    RecordProperty(std::string(pair.name) + "_largest_difference_m", testing::Sci(worst));
  }
}

// FCL's box-box contacts (ODE's boxBox2) give an overlap's depth. (MuJoCo 2.2.2's mjc_BoxBox
// cannot: it reports half the depth of a face contact, `points[n][2] *= 0.5` before `dist`.)
TEST(Separation, OverlapsAsFclsBoxBoxHasThemAtRandomPoses) {
  const double ha = 2.5, wa = 0.6, hb = 1.1, wb = 0.9;
  const auto box_a = std::make_shared<fcl::Boxd>(2 * ha, 2 * wa, 200), box_b = std::make_shared<fcl::Boxd>(2 * hb, 2 * wb, 200);
  std::mt19937_64 random(5);
  std::uniform_real_distribution<double> position(-2.5, 2.5), angle(-M_PI, M_PI);
  const Footprint a = Footprint::Rectangle(ha, wa), b = Footprint::Rectangle(hb, wb);
  double worst = 0;
  int overlapping = 0;
  for (int n = 0; n < 10000; ++n) {
    const double pa[3] = {position(random), position(random), angle(random)};
    const double pb[3] = {position(random), position(random), angle(random)};
    const double ours = Between(a, pa[0], pa[1], pa[2], b, pb[0], pb[1], pb[2]).distance;
    if (ours >= -1e-6) continue;
    auto place = [](const double* p) {
      fcl::Transform3d t = fcl::Transform3d::Identity();
      t.translation() = fcl::Vector3d(p[0], p[1], 0);
      t.linear() = fcl::AngleAxisd(p[2], fcl::Vector3d::UnitZ()).toRotationMatrix();
      return t;
    };
    fcl::CollisionObjectd oa(box_a, place(pa)), ob(box_b, place(pb));
    fcl::CollisionRequestd request(100, true);
    fcl::CollisionResultd result;
    fcl::collide(&oa, &ob, request, result);
    ASSERT_GT(result.numContacts(), 0u) << "pose pair " << n;
    double depth = 0;
    for (size_t i = 0; i < result.numContacts(); ++i) depth = std::max(depth, result.getContact(i).penetration_depth);
    ASSERT_NEAR(ours, -depth, 1e-9) << "pose pair " << n;
    worst = std::max(worst, std::fabs(ours + depth));
    ++overlapping;
  }
  EXPECT_GT(overlapping, 2000);
  RecordProperty("largest_difference_m", testing::Sci(worst));
}

// a convex hull (mesh obstacles' footprint) of a rectangle's corners and points inside and on its
// sides is that rectangle: the same outline, reach and separations from every shape
TEST(Separation, AConvexHullIsTheRectangleItOutlines) {
  const std::vector<Eigen::Vector2d> points = {{3, 1}, {-1, 1}, {1, 0}, {-1, -2}, {3, -2}, {3, 0}, {1, -2}, {0.5, -1}};
  const Footprint hull = Footprint::ConvexHull(points), rectangle = Footprint::Rectangle(2, 1.5);
  ASSERT_EQ(hull.core, Footprint::Core::kPolygon);
  EXPECT_EQ(hull.offset, Eigen::Vector2d(1, -0.5));
  const std::vector<Eigen::Vector2d> outline = Outline(PlacedFootprint(hull, 0, 0, 0.0));
  ASSERT_EQ(outline.size(), 4u);  // collinear and inner points dropped, counter-clockwise from the lowest left
  EXPECT_EQ(outline[0], Eigen::Vector2d(-1, -2));
  EXPECT_EQ(outline[1], Eigen::Vector2d(3, -2));
  EXPECT_EQ(outline[2], Eigen::Vector2d(3, 1));
  EXPECT_EQ(outline[3], Eigen::Vector2d(-1, 1));
  EXPECT_DOUBLE_EQ(FootprintReach(hull, Eigen::Vector2d(0, 0)), std::hypot(3, 2));
  EXPECT_DOUBLE_EQ(hull.Extent(), rectangle.Extent());
  std::mt19937_64 random(17);
  std::uniform_real_distribution<double> position(-5, 5), angle(-M_PI, M_PI);
  const Footprint others[] = {Footprint::Rectangle(1.2, 0.45), Footprint::Ellipse(1.5, 0.6), Footprint::Circle(0.7),
                              Footprint::Stadium(1.0, 0.4)};
  double worst = 0;
  for (int n = 0; n < 4000; ++n) {
    const Footprint& other = others[n % 4];
    const double x = position(random), y = position(random), psi = angle(random), ox = position(random), oy = position(random),
                 opsi = angle(random);
    // the rectangle centred where the hull's bounding box is
    const Heading h(psi);
    const Eigen::Vector2d c = Eigen::Vector2d(x, y) + h.ToWorld(hull.offset);
    const double ours = Between(hull, x, y, psi, other, ox, oy, opsi).distance;
    const double as_rectangle = Between(rectangle, c.x(), c.y(), psi, other, ox, oy, opsi).distance;
    ASSERT_NEAR(ours, as_rectangle, 1e-9) << "pose pair " << n;
    worst = std::max(worst, std::fabs(ours - as_rectangle));
  }
  RecordProperty("largest_difference_m", testing::Sci(worst));
  EXPECT_THROW(Footprint::ConvexHull({{0, 0}, {1, 1}, {2, 2}}), std::invalid_argument);  // no area
  EXPECT_THROW(Footprint::ConvexHull({{0, 0}, {1, 1}}), std::invalid_argument);
}

// a hexagon and a circle apart: the circle's centre's distance to the nearest side, less its radius
TEST(Separation, AHexagonAndACircleAsThePointToPolygonDistance) {
  std::vector<Eigen::Vector2d> corners;
  for (int k = 0; k < 6; ++k) corners.emplace_back(2 * std::cos(k * M_PI / 3 + 0.2), 2 * std::sin(k * M_PI / 3 + 0.2));
  const Footprint hexagon = Footprint::ConvexHull(corners), circle = Footprint::Circle(0.5);
  std::mt19937_64 random(23);
  std::uniform_real_distribution<double> position(-6, 6);
  int apart = 0;
  for (int n = 0; n < 2000; ++n) {
    const Eigen::Vector2d q(position(random), position(random));
    double inside = INFINITY, nearest = INFINITY;
    for (size_t i = 0; i < corners.size(); ++i) {
      const Eigen::Vector2d a = corners[i], b = corners[(i + 1) % corners.size()];
      const double t = std::clamp((q - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      nearest = std::min(nearest, (q - (a + t * (b - a))).norm());
      inside = std::min(inside, ((b - a).x() * (q - a).y() - (b - a).y() * (q - a).x()) / (b - a).norm());
    }
    const double expected = inside > 0 ? -inside - 0.5 : nearest - 0.5;  // inside: the nearest side's depth
    ASSERT_NEAR(Between(hexagon, 0, 0, 0, circle, q.x(), q.y(), 0).distance, expected, 1e-9) << "point " << n;
    apart += expected > 0;
  }
  EXPECT_GT(apart, 1000);
}

// the grid finds exactly the pairs closer than the band that all pairs give, and the sweep the
// closest pair, over random fleets of mixed hulls, clustered and sparse
TEST(FleetFootprints, FindWhatEveryPairGives) {
  std::mt19937_64 random(21);
  const std::vector<Footprint> kinds = {Footprint::Rectangle(1.2, 0.45), Footprint::Ellipse(0.63, 0.15), Footprint::Circle(0.4),
                                        Footprint::Stadium(2.5, 0.7)};
  for (const double spread : {6.0, 40.0, 400.0}) {
    std::uniform_real_distribution<double> position(-spread, spread), angle(-M_PI, M_PI);
    std::vector<Footprint> footprints;
    for (int i = 0; i < 300; ++i) footprints.push_back(kinds[static_cast<size_t>(i) % kinds.size()]);
    footprints[7].offset = Eigen::Vector2d(0.8, -0.3);
    footprints[7].yaw = 0.4;
    FleetFootprints fleet(footprints);
    for (size_t i = 0; i < fleet.size(); ++i) fleet.Place(i, position(random), position(random), angle(random));
    for (const double band : {0.0, 0.5, 3.0}) {
      std::vector<NearPair> every;
      NearPair closest;
      closest.separation = INFINITY;
      for (size_t i = 0; i < fleet.size(); ++i) {
        for (size_t j = i + 1; j < fleet.size(); ++j) {
          const double s = SignedSeparation(fleet.placed(i), fleet.placed(j)).distance;
          if (s < band) every.push_back({static_cast<int>(i), static_cast<int>(j), s});
          if (s < closest.separation) closest = {static_cast<int>(i), static_cast<int>(j), s};
        }
      }
      std::vector<NearPair> near;
      fleet.Near(band, &near);
      ASSERT_EQ(near.size(), every.size()) << spread << " " << band;
      for (size_t k = 0; k < near.size(); ++k) {
        EXPECT_EQ(near[k].a, every[k].a);
        EXPECT_EQ(near[k].b, every[k].b);
        EXPECT_EQ(near[k].separation, every[k].separation);
      }
      if (spread == 6.0) {
        EXPECT_GT(near.size(), 100u);  // a crowd: the test has pairs to find
      }
      const NearPair found = fleet.Closest();
      EXPECT_EQ(found.a, closest.a) << spread;
      EXPECT_EQ(found.b, closest.b) << spread;
      EXPECT_EQ(found.separation, closest.separation) << spread;
    }
    // the fleet moving on, query after query (the cells kept in order between them), and shuffled
    std::normal_distribution<double> step(0, spread / 20);
    for (int move = 0; move < 6; ++move) {
      for (size_t i = 0; i < fleet.size(); ++i) {
        const PlacedFootprint& p = fleet.placed(i);
        const double x = move == 5 ? position(random) : p.centre.x() + step(random);
        const double y = move == 5 ? position(random) : p.centre.y() + step(random);
        fleet.Place(i, x, y, Heading(angle(random)));
      }
      std::vector<NearPair> near, every;
      fleet.Near(0.5, &near);
      for (size_t i = 0; i < fleet.size(); ++i) {
        for (size_t j = i + 1; j < fleet.size(); ++j) {
          const double s = SignedSeparation(fleet.placed(i), fleet.placed(j)).distance;
          if (s < 0.5) every.push_back({static_cast<int>(i), static_cast<int>(j), s});
        }
      }
      ASSERT_EQ(near.size(), every.size()) << spread << " move " << move;
      for (size_t k = 0; k < near.size(); ++k) EXPECT_TRUE(near[k].a == every[k].a && near[k].b == every[k].b) << k;
    }
  }
}

}  // namespace
}  // namespace flotilla
