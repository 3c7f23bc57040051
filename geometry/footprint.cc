#include "flotilla/footprint.h"

#include <cmath>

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

double Footprint::Extent() const {
  double core_radius = 0;
  switch (core) {
    case Core::kPoint: break;
    case Core::kSegment: core_radius = a; break;
    case Core::kRectangle: core_radius = std::hypot(a, b); break;
    case Core::kEllipse: core_radius = std::max(a, b); break;
  }
  return core_radius + radius;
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
  }
  return centre + axes.ToWorld(local);
}

}  // namespace flotilla
