#include "flotilla/footprint.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace flotilla {

Footprint Footprint::Rectangle(double half_length, double half_width) {
  Footprint f;
  f.core = Core::kRectangle;
  f.a = half_length;
  f.b = half_width;
  return f;
}

Footprint Footprint::Ellipse(double semi_x, double semi_y) {
  Footprint f;
  f.core = Core::kEllipse;
  f.a = semi_x;
  f.b = semi_y;
  return f;
}

Footprint Footprint::Circle(double radius) {
  Footprint f;
  f.radius = radius;
  return f;
}

Footprint Footprint::Stadium(double half_length, double radius) {
  Footprint f;
  f.core = Core::kSegment;
  f.a = half_length;
  f.radius = radius;
  return f;
}

Footprint Footprint::ConvexHull(const std::vector<Eigen::Vector2d>& points) {
  // Andrew's monotone chain: lower then upper hull, counter-clockwise, collinear points dropped
  std::vector<Eigen::Vector2d> p = points;
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
    return u.x() < v.x() || (u.x() == v.x() && u.y() < v.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) throw std::invalid_argument("its outline has no area (fewer than three distinct points)");
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
    return (u.x() - o.x()) * (v.y() - o.y()) - (u.y() - o.y()) * (v.x() - o.x());
  };
  std::vector<Eigen::Vector2d> hull(2 * p.size() + 1);
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  hull.resize(k > 1 ? k - 1 : k);  // the last point is the first
  double area = 0;
  for (size_t i = 0; i < hull.size(); ++i) area += cross(Eigen::Vector2d::Zero(), hull[i], hull[(i + 1) % hull.size()]);
  if (hull.size() < 3 || !(area > 0)) throw std::invalid_argument("its outline has no area (its points lie on one line)");
  Eigen::Vector2d lo = hull[0], hi = hull[0];
  for (const Eigen::Vector2d& q : hull) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  Footprint f;
  f.core = Core::kPolygon;
  f.offset = 0.5 * (lo + hi);
  for (Eigen::Vector2d& q : hull) q -= f.offset;
  f.polygon = std::make_shared<const std::vector<Eigen::Vector2d>>(std::move(hull));
  return f;
}

double Footprint::Extent() const {
  double core_radius = 0;
  switch (core) {
    case Core::kPoint: break;
    case Core::kSegment: core_radius = a; break;
    case Core::kRectangle: core_radius = std::hypot(a, b); break;
    case Core::kEllipse: core_radius = std::max(a, b); break;
    case Core::kPolygon:
      for (const Eigen::Vector2d& q : *polygon) core_radius = std::max(core_radius, q.norm());
      break;
  }
  return core_radius + radius;
}

std::vector<Eigen::Vector2d> Outline(const PlacedFootprint& p, int segments) {
  const Footprint& f = *p.footprint;
  std::vector<Eigen::Vector2d> local;
  auto arc = [&](const Eigen::Vector2d& centre, double from, double to) {
    const int pieces = std::max(1, static_cast<int>(std::ceil(segments * (to - from) / (2 * M_PI))));
    for (int i = 0; i <= pieces; ++i) {
      const double t = from + (to - from) * i / pieces;
      local.push_back(centre + f.radius * Eigen::Vector2d(std::cos(t), std::sin(t)));
    }
  };
  switch (f.core) {
    case Footprint::Core::kPoint: arc(Eigen::Vector2d::Zero(), 0, 2 * M_PI * (1 - 1.0 / segments)); break;
    case Footprint::Core::kSegment:
      arc(Eigen::Vector2d(f.a, 0), -M_PI / 2, M_PI / 2);
      arc(Eigen::Vector2d(-f.a, 0), M_PI / 2, 3 * M_PI / 2);
      break;
    case Footprint::Core::kRectangle:
      if (f.radius > 0) {
        // rounded corners: a quarter arc about each
        arc(Eigen::Vector2d(f.a, -f.b), -M_PI / 2, 0);
        arc(Eigen::Vector2d(f.a, f.b), 0, M_PI / 2);
        arc(Eigen::Vector2d(-f.a, f.b), M_PI / 2, M_PI);
        arc(Eigen::Vector2d(-f.a, -f.b), M_PI, 3 * M_PI / 2);
      } else {
        local = {{f.a, -f.b}, {f.a, f.b}, {-f.a, f.b}, {-f.a, -f.b}};
      }
      break;
    case Footprint::Core::kEllipse:
      for (int i = 0; i < segments; ++i) {
        const double t = 2 * M_PI * i / segments;
        const Eigen::Vector2d n(std::cos(t), std::sin(t));
        // the ellipse's point, pushed out by the radius along its normal
        const Eigen::Vector2d e(f.a * n.x(), f.b * n.y());
        const Eigen::Vector2d normal = Eigen::Vector2d(n.x() / std::max(f.a, 1e-300), n.y() / std::max(f.b, 1e-300)).normalized();
        local.push_back(e + f.radius * normal);
      }
      break;
    case Footprint::Core::kPolygon:
      local = *f.polygon;
      break;
  }
  std::vector<Eigen::Vector2d> world;
  world.reserve(local.size());
  for (const Eigen::Vector2d& q : local) world.push_back(p.centre + p.axes.ToWorld(q));
  return world;
}

double FootprintReach(const Footprint& f, const Eigen::Vector2d& point) {
  // the point in the shape's own axes
  const Eigen::Vector2d q = Heading(f.yaw).ToBody(point - f.offset);
  double core = 0;
  switch (f.core) {
    case Footprint::Core::kPoint: core = q.norm(); break;
    case Footprint::Core::kSegment: core = std::max((q - Eigen::Vector2d(f.a, 0)).norm(), (q + Eigen::Vector2d(f.a, 0)).norm()); break;
    case Footprint::Core::kRectangle:
      for (double sx : {-1.0, 1.0}) {
        for (double sy : {-1.0, 1.0}) core = std::max(core, (q - Eigen::Vector2d(sx * f.a, sy * f.b)).norm());
      }
      break;
    case Footprint::Core::kEllipse: {
      // the farthest point of the boundary: a fine scan, then golden sections about the best
      auto dist = [&](double t) { return std::hypot(f.a * std::cos(t) - q.x(), f.b * std::sin(t) - q.y()); };
      constexpr int kScan = 4096;
      int best = 0;
      for (int i = 1; i < kScan; ++i) {
        if (dist(2 * M_PI * i / kScan) > dist(2 * M_PI * best / kScan)) best = i;
      }
      double lo = 2 * M_PI * (best - 1) / kScan, hi = 2 * M_PI * (best + 1) / kScan;
      const double g = (std::sqrt(5.0) - 1) / 2;
      for (int i = 0; i < 80 && hi - lo > 1e-15; ++i) {
        const double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
        if (dist(m1) < dist(m2)) lo = m1; else hi = m2;
      }
      core = std::max(dist(0.5 * (lo + hi)), dist(2 * M_PI * best / kScan)) + 1e-12;
      break;
    }
    case Footprint::Core::kPolygon:
      for (const Eigen::Vector2d& v : *f.polygon) core = std::max(core, (q - v).norm());
      break;
  }
  return core + f.radius;
}

PlacedFootprint::PlacedFootprint(const Footprint& f, double x, double y, const Heading& h)
    : footprint(&f), centre(Eigen::Vector2d(x, y) + h.ToWorld(f.offset)), axes(h) {
  if (f.yaw != 0) {
    const Heading yaw(f.yaw);
    axes = Heading(h.c * yaw.c - h.s * yaw.s, h.s * yaw.c + h.c * yaw.s);
  }
}

PlacedFootprint::PlacedFootprint(const Footprint& f, double x, double y, double psi) : PlacedFootprint(f, x, y, Heading(psi)) {}

Eigen::Vector2d PlacedFootprint::CoreSupport(const Eigen::Vector2d& direction) const {
  const Footprint& f = *footprint;
  const Eigen::Vector2d d = axes.ToBody(direction);
  Eigen::Vector2d local = Eigen::Vector2d::Zero();
  switch (f.core) {
    case Footprint::Core::kPoint: break;
    case Footprint::Core::kSegment: local.x() = d.x() < 0 ? -f.a : f.a; break;
    case Footprint::Core::kRectangle: local = Eigen::Vector2d(d.x() < 0 ? -f.a : f.a, d.y() < 0 ? -f.b : f.b); break;
    case Footprint::Core::kEllipse: {
      const double ax = f.a * f.a * d.x(), by = f.b * f.b * d.y();
      const double n = std::sqrt(ax * d.x() + by * d.y());
      if (n > 0) local = Eigen::Vector2d(ax / n, by / n);
      break;
    }
    case Footprint::Core::kPolygon: {
      // the farthest vertex (the first of equals: the same vertex for the same direction)
      double best = -INFINITY;
      for (const Eigen::Vector2d& v : *f.polygon) {
        const double x = v.dot(d);
        if (x > best) best = x, local = v;
      }
      break;
    }
  }
  return centre + axes.ToWorld(local);
}

}  // namespace flotilla
