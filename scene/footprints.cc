// A hull geom's footprint: the shape the plane cuts through it, for the geoms whose cut is one
// of Footprint's shapes (one of the geom's axes vertical).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "flotilla/scene.h"

namespace flotilla {
namespace {

std::string Num(double x) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", x);
  return text;
}

}  // namespace

Footprint HullFootprint(const mjModel* m, int geom) {
  if (geom < 0 || geom >= m->ngeom) throw std::invalid_argument("it has no hull geom");
  const mjtNum* size = m->geom_size + 3 * geom;
  mjtNum r[9];  // the geom's axes in the body's frame, as columns
  mju_quat2Mat(r, m->geom_quat + 4 * geom);
  // which of the geom's own axes is vertical (a turn about the body's z only, or a quarter turn
  // that lays an axis flat)
  int vertical = -1;
  for (int k = 0; k < 3; ++k) {
    if (std::fabs(r[6 + k]) > 1 - 1e-9) vertical = k;
  }
  const int type = m->geom_type[geom];
  if (vertical < 0 && type != mjGEOM_SPHERE) {
    throw std::invalid_argument("its geom is tilted out of the plane (none of its axes is vertical): its footprint is not one of "
                                "the shapes Flotilla separates");
  }
  const int along = vertical == 0 ? 1 : 0;  // a horizontal axis of the geom, the footprint's x
  const int across = 3 - vertical - along;
  Footprint f;
  double yaw = std::atan2(r[3 + along], r[along]);
  switch (type) {
    case mjGEOM_BOX:
      f = Footprint::Rectangle(size[along], size[across]);
      break;
    case mjGEOM_ELLIPSOID:
      f = Footprint::Ellipse(size[along], size[across]);
      break;
    case mjGEOM_SPHERE:
      f = Footprint::Circle(size[0]);
      yaw = 0;
      break;
    case mjGEOM_CYLINDER:
    case mjGEOM_CAPSULE: {
      if (vertical == 2) {
        f = Footprint::Circle(size[0]);
        yaw = 0;
        break;
      }
      // lying: its axis (z) is the footprint's x; a cylinder's cut is a rectangle, a capsule's a stadium
      yaw = std::atan2(r[5], r[2]);
      f = type == mjGEOM_CYLINDER ? Footprint::Rectangle(size[1], size[0]) : Footprint::Stadium(size[1], size[0]);
      break;
    }
    default: {
      const std::string what = type == mjGEOM_PLANE ? "a plane" : type == mjGEOM_HFIELD ? "a height field" : type == mjGEOM_MESH ? "a mesh" : "a geom of type " + std::to_string(type);
      throw std::invalid_argument("its geom is " + what + ", which has no footprint here: give the hull a box, ellipsoid, "
                                  "cylinder, capsule or sphere geom");
    }
  }
  if (!(f.a >= 0 && f.b >= 0 && f.radius >= 0)) throw std::invalid_argument("its size " + Num(size[0]) + " is not a size");
  f.offset = Eigen::Vector2d(m->geom_pos[3 * geom], m->geom_pos[3 * geom + 1]);
  f.yaw = yaw;
  return f;
}

// A mesh obstacle: MuJoCo collides a mesh as its convex hull, and so does Flotilla, so a mesh
// that is not convex is refused rather than silently filled in.
Footprint ObstacleFootprint(const mjModel* m, int geom) {
  if (geom < 0 || geom >= m->ngeom || m->geom_type[geom] != mjGEOM_MESH) return HullFootprint(m, geom);
  const int mesh = m->geom_dataid[geom];
  if (mesh < 0 || mesh >= m->nmesh) throw std::invalid_argument("its mesh is missing");
  mjtNum r[9];
  mju_quat2Mat(r, m->geom_quat + 4 * geom);
  const mjtNum* pos = m->geom_pos + 3 * geom;
  // the vertices where the geom puts them (MuJoCo moved the mesh to its centre of mass and axes)
  const int first = m->mesh_vertadr[mesh], count = m->mesh_vertnum[mesh];
  std::vector<Eigen::Vector3d> v(static_cast<size_t>(count));
  double size = 0;
  for (int i = 0; i < count; ++i) {
    const float* q = m->mesh_vert + 3 * (first + i);
    Eigen::Vector3d w;
    for (int row = 0; row < 3; ++row) w[row] = pos[row] + r[3 * row] * q[0] + r[3 * row + 1] * q[1] + r[3 * row + 2] * q[2];
    v[static_cast<size_t>(i)] = w;
    size = std::max(size, Eigen::Vector3d(q[0], q[1], q[2]).norm());
  }
  // convex: every face's plane has all the vertices on one side, whichever way the face is wound;
  // MuJoCo keeps vertices as floats and moves them to the mesh's centre and axes, so a plane is
  // known to some 1e-7 of the size: the tolerance is a hundred times that
  const double tolerance = 1e-5 * std::max(size, 1e-3);
  const int face0 = m->mesh_faceadr[mesh], faces = m->mesh_facenum[mesh];
  for (int f = 0; f < faces; ++f) {
    const int* k = m->mesh_face + 3 * (face0 + f);
    const Eigen::Vector3d& a = v[static_cast<size_t>(k[0])];
    const Eigen::Vector3d n = (v[static_cast<size_t>(k[1])] - a).cross(v[static_cast<size_t>(k[2])] - a);
    if (!(n.norm() > 1e-12 * size * size)) continue;  // a degenerate face bounds nothing
    const Eigen::Vector3d unit = n.normalized();
    int below = -1, above = -1;
    double low = 0, high = 0;
    for (int i = 0; i < count; ++i) {
      const double side = unit.dot(v[static_cast<size_t>(i)] - a);
      if (side < low) low = side, below = i;
      if (side > high) high = side, above = i;
    }
    if (low < -tolerance && high > tolerance) {
      const int i = -low < high ? below : above;  // the nearer side's farthest vertex: what makes a dent
      throw std::invalid_argument("its mesh is not convex (vertices lie on both sides of the plane of face " + std::to_string(f) +
                                  ", vertex " + std::to_string(i) + " " + Num(std::min(-low, high)) +
                                  " m from it); a mesh obstacle is taken as its convex hull, as MuJoCo collides it: give a "
                                  "non-convex coastline as several convex geoms");
    }
  }
  std::vector<Eigen::Vector2d> plane;
  for (const Eigen::Vector3d& w : v) plane.emplace_back(w.x(), w.y());
  return Footprint::ConvexHull(plane);
}

}  // namespace flotilla
