// A hull's footprint: its MuJoCo geom as the plane sees it (a box is a rectangle, an ellipsoid an
// ellipse, a vertical cylinder a circle, a horizontal capsule a stadium), placed at a pose, and
// the signed separation of two footprints: their distance when apart, minus the depth of their
// overlap (the shortest translation that parts them) when they overlap. Eigen only.
#ifndef FLOTILLA_FOOTPRINT_H_
#define FLOTILLA_FOOTPRINT_H_

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "flotilla/vessel_state.h"

namespace flotilla {

// A convex shape in the plane as a core and a radius: every point within `radius` of the core.
// Rectangles, ellipses and polygons have radius 0; a circle is a point core, a stadium a segment core.
struct Footprint {
  enum class Core { kPoint, kSegment, kRectangle, kEllipse, kPolygon };
  Core core = Core::kPoint;
  // kSegment: half-length along x; kRectangle: half-extents along x and y; kEllipse: semi-axes
  double a = 0, b = 0;
  // kPolygon: its vertices about the centre, convex and counter-clockwise (shared: copies are cheap)
  std::shared_ptr<const std::vector<Eigen::Vector2d>> polygon;
  double radius = 0;
  // the shape's centre and axis in its body's frame (a geom's pos and yaw)
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  double yaw = 0;

  static Footprint Rectangle(double half_length, double half_width);
  static Footprint Ellipse(double semi_x, double semi_y);
  static Footprint Circle(double radius);
  static Footprint Stadium(double half_length, double radius);  // a segment along x, rounded
  // the convex hull of `points` (in the body's frame), centred on its bounding box; throws
  // std::invalid_argument when the hull has no area (fewer than three points off one line)
  static Footprint ConvexHull(const std::vector<Eigen::Vector2d>& points);

  // the largest distance of any point from the shape's centre (offset): for broad phases
  double Extent() const;
};

// The largest distance from `point` (in the footprint's body frame) to any point of the
// footprint: the disk of this radius about the point holds it. Exact for every core but the
// ellipse, which is found to 1e-12 m and rounded up.
double FootprintReach(const Footprint& footprint, const Eigen::Vector2d& point);

// a footprint where its body is: the body's pose [x, y, ψ] composed with the footprint's offset
struct PlacedFootprint {
  PlacedFootprint(const Footprint& footprint, double x, double y, double psi);
  PlacedFootprint(const Footprint& footprint, double x, double y, const Heading& heading);  // cos and sin of ψ known
  const Footprint* footprint;
  Eigen::Vector2d centre;
  Heading axes;  // of the shape: the body's heading and the footprint's yaw
  // the core's farthest point along `direction` (any length, not zero), in the world
  Eigen::Vector2d CoreSupport(const Eigen::Vector2d& direction) const;
};

// The boundary of a placed footprint as a closed polygon, counter-clockwise (the first point not
// repeated): a rectangle's four corners, and curved parts in `segments` pieces per full turn.
std::vector<Eigen::Vector2d> Outline(const PlacedFootprint& placed, int segments = 48);

struct Separation {
  double distance = 0;  // > 0 apart, 0 touching, < 0 overlapping by -distance
  // a point of each shape, on_b - on_a = distance * normal: apart, the closest pair; overlapping,
  // the deepest (moving b by -distance along the normal makes them touch)
  Eigen::Vector2d on_a = Eigen::Vector2d::Zero(), on_b = Eigen::Vector2d::Zero();
  Eigen::Vector2d normal = Eigen::Vector2d::UnitX();  // from a towards b
  int iterations = 0;  // GJK's and EPA's
};

// Exact for rectangles, circles and stadiums (the iteration ends at the shapes' vertices), and
// to `tolerance` (m) for ellipses.
Separation SignedSeparation(const PlacedFootprint& a, const PlacedFootprint& b, double tolerance = 1e-12);

}  // namespace flotilla

#endif  // FLOTILLA_FOOTPRINT_H_
