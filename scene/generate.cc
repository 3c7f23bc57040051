#include "flotilla/generate.h"

#include "flotilla/paper.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "flotilla/formation.h"

namespace flotilla {
namespace {

std::vector<Vec2> ShapePoints(const GenerateOptions& o, std::mt19937_64& rng) {
  std::vector<Vec2> points;
  const int n = o.vessels;
  const double s = o.spacing;
  if (o.shape == "lattice") {
    // a triangular lattice, about square
    const int columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
    for (int k = 0; k < n; ++k) {
      const int row = k / columns, column = k % columns;
      points.emplace_back(-s * row * std::sqrt(3.0) / 2, s * (column + 0.5 * (row % 2)));
    }
  } else if (o.shape == "ring") {
    // concentric rings, each about s between neighbours
    int placed = 0;
    for (int ring = 1; placed < n; ++ring) {
      const double radius = s * ring;
      const int count = std::min(n - placed, static_cast<int>(std::floor(2 * M_PI * radius / s)));
      for (int k = 0; k < count; ++k) {
        const double a = 2 * M_PI * k / count + 0.3 * ring;
        points.emplace_back(radius * std::cos(a), radius * std::sin(a));
      }
      placed += count;
    }
  } else if (o.shape == "random") {
    // a jittered lattice: random, but never two points closer than s/2
    std::uniform_real_distribution<double> jitter(-0.25 * s, 0.25 * s);
    const int columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
    for (int k = 0; k < n; ++k) points.emplace_back(-s * (k / columns) + jitter(rng), s * (k % columns) + jitter(rng));
  } else {
    throw std::invalid_argument("--shape '" + o.shape + "' is not lattice, ring or random");
  }
  return points;
}

// smallest interior angle of a triangle, radians
double SmallestAngle(const Vec2& a, const Vec2& b, const Vec2& c) {
  auto angle = [](const Vec2& p, const Vec2& q, const Vec2& r) {
    const Vec2 u = (q - p).normalized(), v = (r - p).normalized();
    return std::acos(std::clamp(u.dot(v), -1.0, 1.0));
  };
  return std::min({angle(a, b, c), angle(b, c, a), angle(c, a, b)});
}


// Bowyer-Watson: insert points one by one into a super-triangle, re-triangulating the cavity of
// triangles whose circumcircle holds the new point. O(n^2), fine up to some 20,000 vessels (ring
// and random shapes; the lattice has its own).
template <typename Tri>
std::vector<Tri> DelaunayImpl(const std::vector<Vec2>& input) {
  std::vector<Vec2> p = input;
  const int n = static_cast<int>(p.size());
  Vec2 lo = p[0], hi = p[0];
  for (const Vec2& q : p) { lo = lo.cwiseMin(q); hi = hi.cwiseMax(q); }
  const double span = std::max(hi.x() - lo.x(), hi.y() - lo.y()) + 1;
  const Vec2 mid = (lo + hi) / 2;
  p.push_back(mid + Vec2(-20 * span, -10 * span));
  p.push_back(mid + Vec2(20 * span, -10 * span));
  p.push_back(mid + Vec2(0, 20 * span));
  std::vector<Tri> tris = {{n, n + 1, n + 2}};
  auto in_circle = [&](const Tri& t, const Vec2& d) {
    Vec2 a = p[t.a] - d, b = p[t.b] - d, c = p[t.c] - d;
    const double orient = (p[t.b] - p[t.a]).x() * (p[t.c] - p[t.a]).y() - (p[t.b] - p[t.a]).y() * (p[t.c] - p[t.a]).x();
    const double det = (a.squaredNorm()) * (b.x() * c.y() - c.x() * b.y()) - (b.squaredNorm()) * (a.x() * c.y() - c.x() * a.y()) +
                       (c.squaredNorm()) * (a.x() * b.y() - b.x() * a.y());
    return orient > 0 ? det > 0 : det < 0;
  };
  for (int v = 0; v < n; ++v) {
    std::vector<std::pair<int, int>> edges;
    std::vector<Tri> kept;
    for (const Tri& t : tris) {
      if (in_circle(t, p[v])) {
        edges.push_back({t.a, t.b});
        edges.push_back({t.b, t.c});
        edges.push_back({t.c, t.a});
      } else {
        kept.push_back(t);
      }
    }
    // the cavity's boundary: edges that belong to one removed triangle only
    for (size_t e = 0; e < edges.size(); ++e) {
      bool shared = false;
      for (size_t f = 0; f < edges.size() && !shared; ++f) {
        shared = f != e && ((edges[e].first == edges[f].second && edges[e].second == edges[f].first) ||
                            (edges[e].first == edges[f].first && edges[e].second == edges[f].second));
      }
      if (!shared) kept.push_back({edges[e].first, edges[e].second, v});
    }
    tris.swap(kept);
  }
  std::vector<Tri> result;
  for (const Tri& t : tris) {
    if (t.a < n && t.b < n && t.c < n) result.push_back(t);
  }
  return result;
}

std::string Gains(const VelocityLaw::Gains& g) {
  std::ostringstream out;
  out << g.k << " " << g.k_P << " " << g.k_I << " " << g.gamma;
  return out.str();
}

}  // namespace

std::string GenerateScene(const GenerateOptions& options) {
  GenerateOptions o = options;
  if (o.leaders == 0) o.leaders = std::max(2, o.vessels / 10);
  if (o.vessels < 3) throw std::invalid_argument("--vessels must be at least 3");
  if (o.leaders < 2 || o.leaders >= o.vessels) throw std::invalid_argument("--leaders must be at least 2 and fewer than --vessels");
  std::mt19937_64 rng(o.seed);
  std::vector<Vec2> points = ShapePoints(o, rng);
  const int n = o.vessels;

  // leaders spread over the shape (farthest-point sampling from the centre), then the rest
  Vec2 centre = Vec2::Zero();
  for (const Vec2& p : points) centre += p / n;
  std::vector<int> order;
  std::vector<double> distance(n, 1e300);
  int next = 0;
  for (int k = 1; k < n; ++k) {
    if ((points[k] - centre).norm() < (points[next] - centre).norm()) next = k;
  }
  for (int chosen = 0; chosen < o.leaders; ++chosen) {
    order.push_back(next);
    for (int k = 0; k < n; ++k) distance[k] = std::min(distance[k], (points[k] - points[next]).norm());
    next = static_cast<int>(std::max_element(distance.begin(), distance.end()) - distance.begin());
  }
  std::vector<bool> chosen(n, false);
  for (int k : order) chosen[k] = true;
  for (int k = 0; k < n; ++k) {
    if (!chosen[k]) order.push_back(k);
  }
  std::vector<Vec2> shape;
  for (int k : order) shape.push_back(points[k]);

  // Delaunay triangulation (Bowyer-Watson): every triangle of the shape, not just a spanning set,
  // so L_ff is well conditioned and the formation converges in reasonable time
  struct Tri { int a, b, c; };
  std::vector<Tri> triangles;
  if (o.shape == "lattice") {
    // the lattice's own triangles, in O(n): what Delaunay gives (checked for 3 ... 130, 200,
    // 401, 1000, 3000 vessels) but without its round-off, which at 99 vessels gave other
    // triangles and at 100,000 lost a vertex
    std::vector<int> slot(n);  // point -> its place in shape
    for (int k = 0; k < n; ++k) slot[order[k]] = k;
    const int columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
    auto at = [&](int row, int column) { return column < columns && row * columns + column < n ? slot[row * columns + column] : -1; };
    auto add = [&](int a, int b, int c) {
      if (a >= 0 && b >= 0 && c >= 0) triangles.push_back({a, b, c});
    };
    for (int row = 0; (row + 1) * columns < n; ++row) {
      for (int c = 0; c < columns; ++c) {
        if (row % 2 == 0) {  // the next row sits half a spacing further along
          add(at(row, c), at(row, c + 1), at(row + 1, c));
          add(at(row, c + 1), at(row + 1, c), at(row + 1, c + 1));
        } else {
          add(at(row, c), at(row + 1, c), at(row + 1, c + 1));
          add(at(row, c), at(row, c + 1), at(row + 1, c + 1));
        }
      }
      // the notches of the zig-zag sides, as Delaunay fills them
      if (row % 2 == 1) add(at(row - 1, 0), at(row, 0), at(row + 1, 0));
      if (row % 2 == 0 && row > 0) add(at(row - 1, columns - 1), at(row, columns - 1), at(row + 1, columns - 1));
    }
    // and the end of a partial last row
    const int last = (n - 1) / columns, m = n - last * columns;
    if (last > 0 && m < columns) {
      if (last % 2 == 0) add(at(last - 1, m - 1), at(last - 1, m), at(last, m - 1));
      else add(at(last - 1, m), at(last - 1, m + 1), at(last, m - 1));
    }
  } else {
    triangles = DelaunayImpl<Tri>(shape);
  }
  for (Tri& t : triangles) {
    // the paper's convention: (i, j, k) clockwise
    const Vec2 ab = shape[t.b] - shape[t.a], ac = shape[t.c] - shape[t.a];
    if (ab.x() * ac.y() - ab.y() * ac.x() > 0) std::swap(t.b, t.c);
  }
  // drop slivers on the hull, which the angle constraints would make stiff and ill-conditioned
  triangles.erase(std::remove_if(triangles.begin(), triangles.end(),
                                 [&](const Tri& t) { return SmallestAngle(shape[t.a], shape[t.b], shape[t.c]) < 0.35; }),
                  triangles.end());

  // leaders: the first vertices; followers start at rest up to s/4 off their place, turned
  const double l = o.vessel_type == "monohull_ship" ? 1.0 : 1.4;
  const Vec2 v0(0.4, 0.1);
  const double heading = std::atan2(v0.y(), v0.x());
  std::uniform_real_distribution<double> offset(-0.25 * o.spacing, 0.25 * o.spacing), turn(-0.5, 0.5);
  auto name = [&](int k) {
    std::ostringstream s;
    s << "v" << k + 1;
    return s.str();
  };
  const VelocityLaw::Gains& g1 = paper::kVelocityGains;
  const NoVelocityLaw::Gains& g2 = paper::kNoVelocityGains;
  std::ostringstream x;
  x.precision(12);
  x << "<!-- Generated by `flotilla generate --vessels " << n << " --shape " << o.shape << " --leaders " << o.leaders
    << " --seed " << o.seed << "`: an angle-rigid triangulation grown from the centre, leaders v1..v" << o.leaders
    << " in the middle, followers at rest near their places. -->\n";
  x << "<mujoco model=\"generated_" << o.shape << "_" << n << "\">\n"
    << "  <include file=\"" << o.models_dir << "/common.xml\"/>\n"
    << "  <include file=\"" << o.models_dir << "/" << o.vessel_type << ".xml\"/>\n"
    << "  <size nstack=\"" << 20000 + 400 * n << "\"/>\n"
    << "  <worldbody>\n"
    << "    <light pos=\"0 0 60\" dir=\"0 0 -1\" directional=\"true\"/>\n"
    << "    <geom name=\"sea\" type=\"plane\" size=\"2000 2000 0.1\" rgba=\"0.75 0.85 0.92 1\" contype=\"0\" conaffinity=\"0\"/>\n";
  for (int k = 0; k < n; ++k) {
    const bool leader = k < o.leaders;
    const double psi = leader ? heading : heading + turn(rng);
    const Vec2 h = leader ? shape[k] : shape[k] + Vec2(offset(rng), offset(rng));
    x << "    <body name=\"" << name(k) << "\" pos=\"" << h.x() - l * std::cos(psi) << " " << h.y() - l * std::sin(psi)
      << " 0\" euler=\"0 0 " << psi * 180 / M_PI << "\" childclass=\"" << o.vessel_type << "\">"
      << "<joint class=\"vessel_x\"/><joint class=\"vessel_y\"/><joint class=\"vessel_yaw\"/>"
      << (leader ? "<geom rgba=\"0.85 0.2 0.2 1\"/>" : "<geom/>") << "<site name=\"" << name(k) << "\"/></body>\n";
  }
  x << "  </worldbody>\n  <actuator>\n";
  for (int k = 0; k < n; ++k) {
    x << "    <motor name=\"" << name(k) << "/F\" site=\"" << name(k) << "\" class=\"vessel_surge_force\"/>"
      << "<motor name=\"" << name(k) << "/T\" site=\"" << name(k) << "\" class=\"vessel_yaw_moment\"/>\n";
  }
  x << "  </actuator>\n  <custom>\n    <text name=\"flotilla/leaders\" data=\"";
  for (int k = 0; k < o.leaders; ++k) x << (k ? " " : "") << name(k);
  x << "\"/>\n"
    << "    <text name=\"flotilla/leader_motion\" data=\"prescribed\"/>\n"
    << "    <numeric name=\"flotilla/v0\" data=\"" << v0.x() << " " << v0.y() << "\"/>\n"
    << "    <text name=\"flotilla/law\" data=\"velocity\"/>\n"
    << "    <numeric name=\"flotilla/velocity_gains\" data=\"" << Gains(g1) << "\"/>\n"
    << "    <numeric name=\"flotilla/no_velocity_gains\" data=\"" << g2.k1 << " " << g2.k2 << " " << g2.k3 << " " << g2.gamma << "\"/>\n"
    << "    <numeric name=\"flotilla/leader_gains\" data=\"" << Gains(g1) << "\"/>\n"
    << "    <numeric name=\"flotilla/duration\" data=\"40\"/>\n"
    << "    <numeric name=\"flotilla/sample_period\" data=\"0.1\"/>\n";
  for (int k = 0; k < n; ++k) {
    x << "    <numeric name=\"flotilla/shape/" << name(k) << "\" data=\"" << shape[k].x() << " " << shape[k].y() << "\"/>\n";
  }
  for (size_t t = 0; t < triangles.size(); ++t) {
    x << "    <tuple name=\"flotilla/triangle/" << t + 1 << "\"><element objtype=\"body\" objname=\"" << name(triangles[t].a)
      << "\"/><element objtype=\"body\" objname=\"" << name(triangles[t].b) << "\"/><element objtype=\"body\" objname=\""
      << name(triangles[t].c) << "\"/></tuple>\n";
  }
  // controller states start at their equilibrium (errata 4: ϑ -> -v0/k_I; law 2: Υ, η -> v0),
  // so the transient is the followers' placement alone
  for (int k = o.leaders; k < n; ++k) {
    x << "    <numeric name=\"" << name(k) << "/theta0\" data=\"" << -v0.x() / g1.k_I << " " << -v0.y() / g1.k_I << "\"/>"
      << "<numeric name=\"" << name(k) << "/upsilon0\" data=\"" << v0.x() << " " << v0.y() << "\"/>"
      << "<numeric name=\"" << name(k) << "/eta0\" data=\"" << v0.x() << " " << v0.y() << "\"/>\n";
  }
  for (int k = o.leaders; k < n; ++k) {
    x << "    <numeric name=\"" << name(k) << "/w_u\" data=\"50  30 2 0  30 10 0\"/><numeric name=\"" << name(k)
      << "/w_r\" data=\"100  60 2 0  40 10 0\"/>\n";
  }
  x << "  </custom>\n</mujoco>\n";
  return x.str();
}

}  // namespace flotilla
