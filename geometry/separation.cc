// GJK for the distance between the two cores, EPA for the depth of their overlap, both on the
// Minkowski difference D = A - B in the plane; the radii are then subtracted, so that circles and
// stadiums are as exact as the polygons. On polygons both end at vertices (finitely). An ellipse's
// curved boundary can stall them near a long flat face, so there the signed distance is polished
// as what it is for any two convex shapes: the largest of -h_D(u) over unit directions u, h_D the
// support function (a separating direction's gap, or an overlap's least depth), each value a
// lower bound that the search raises.
#include <algorithm>
#include <cmath>
#include <vector>

#include "flotilla/footprint.h"

namespace flotilla {
namespace {

using V = Eigen::Vector2d;

struct Vertex {
  V w, a, b;  // w = a - b
};

double Cross(const V& p, const V& q) { return p.x() * q.y() - p.y() * q.x(); }

class Difference {
 public:
  Difference(const PlacedFootprint& a, const PlacedFootprint& b) : a_(a), b_(b) {}
  Vertex Support(const V& d) const {
    Vertex v;
    v.a = a_.CoreSupport(d);
    v.b = b_.CoreSupport(-d);
    v.w = v.a - v.b;
    return v;
  }

 private:
  const PlacedFootprint& a_;
  const PlacedFootprint& b_;
};

// the simplex reduced to the vertices its closest point to the origin needs, with that point's
// weights; true when the origin is inside (or on) a triangle
bool Reduce(std::vector<Vertex>* s, std::vector<double>* weights) {
  auto segment = [](const Vertex& p, const Vertex& q, double* t) {
    const V e = q.w - p.w;
    const double ee = e.dot(e);
    *t = ee > 0 ? std::clamp(-p.w.dot(e) / ee, 0.0, 1.0) : 0.0;
    return (p.w + *t * e).squaredNorm();
  };
  if (s->size() == 1) {
    *weights = {1.0};
    return false;
  }
  if (s->size() == 2) {
    double t;
    segment((*s)[0], (*s)[1], &t);
    if (t <= 0) {
      s->erase(s->begin() + 1);
      *weights = {1.0};
    } else if (t >= 1) {
      s->erase(s->begin());
      *weights = {1.0};
    } else {
      *weights = {1 - t, t};
    }
    return false;
  }
  const V &p = (*s)[0].w, &q = (*s)[1].w, &r = (*s)[2].w;
  const double area = Cross(q - p, r - p);
  if (area != 0) {
    const double u = Cross(q, r) / area, v = Cross(r, p) / area, w = Cross(p, q) / area;  // barycentrics of the origin
    if (u >= 0 && v >= 0 && w >= 0) {
      *weights = {u, v, w};
      return true;
    }
  }
  // outside (or a flat triangle): the closest of its edges
  int best = 0;
  double best_d = 0, best_t = 0;
  for (int e = 0; e < 3; ++e) {
    double t;
    const double d = segment((*s)[e], (*s)[(e + 1) % 3], &t);
    if (e == 0 || d < best_d) {
      best = e;
      best_d = d;
      best_t = t;
    }
  }
  std::vector<Vertex> kept = {(*s)[best], (*s)[(best + 1) % 3]};
  *s = kept;
  double t = best_t;
  if (t <= 0) {
    s->pop_back();
    *weights = {1.0};
  } else if (t >= 1) {
    s->erase(s->begin());
    *weights = {1.0};
  } else {
    *weights = {1 - t, t};
  }
  return false;
}

// the overlap's depth and direction from a polygon in A - B around the origin (EPA)
Separation Expand(const Difference& D, std::vector<Vertex> poly, double tolerance) {
  if (Cross(poly[1].w - poly[0].w, poly[2].w - poly[0].w) < 0) std::swap(poly[1], poly[2]);  // counter-clockwise
  Separation out;
  for (int iteration = 0;; ++iteration) {
    size_t edge = 0;
    double depth = 0;
    V normal = V::UnitX();
    bool found = false;
    for (size_t i = 0; i < poly.size(); ++i) {
      const V& p = poly[i].w;
      const V e = poly[(i + 1) % poly.size()].w - p;
      const double length = e.norm();
      if (length == 0) continue;
      const V n(e.y() / length, -e.x() / length);  // outward, counter-clockwise
      const double d = n.dot(p);
      if (!found || d < depth) {
        found = true;
        edge = i;
        depth = d;
        normal = n;
      }
    }
    const Vertex w = D.Support(normal);
    out.iterations = iteration + 1;
    const bool known = std::any_of(poly.begin(), poly.end(), [&](const Vertex& v) { return v.w == w.w; });
    if (known || normal.dot(w.w) - depth <= tolerance || iteration >= 200) {
      const Vertex &p = poly[edge], &q = poly[(edge + 1) % poly.size()];
      const V e = q.w - p.w;
      const double ee = e.dot(e);
      const double t = ee > 0 ? std::clamp(-p.w.dot(e) / ee, 0.0, 1.0) : 0.0;
      out.distance = -std::max(depth, 0.0);
      out.normal = normal;
      out.on_a = p.a + t * (q.a - p.a);
      out.on_b = p.b + t * (q.b - p.b);
      return out;
    }
    poly.insert(poly.begin() + static_cast<long>(edge) + 1, w);
  }
}

// the cores' signed gap along u (from a towards b): min over b of u·b less max over a of u·a
double Gap(const Difference& D, const V& u) { return -u.dot(D.Support(u).w); }

// the direction near `normal` whose gap is largest (golden section over its angle)
void Polish(const Difference& D, bool a_curved, Separation* out) {
  const double phi = std::atan2(out->normal.y(), out->normal.x());
  auto gap = [&](double angle) { return Gap(D, V(std::cos(angle), std::sin(angle))); };
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double lo = phi - 0.05, hi = phi + 0.05;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo), f1 = gap(x1), f2 = gap(x2);
  for (int i = 0; i < 90; ++i) {
    if (f1 > f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = gap(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = gap(x2);
    }
  }
  const double best = f1 > f2 ? x1 : x2;
  const V u(std::cos(best), std::sin(best));
  // GJK's distance and EPA's depth bound the signed distance from above, each gap from below:
  // the largest gap found is the value (exactly, at the best direction)
  const double polished = Gap(D, u);
  if (!std::isfinite(polished)) return;
  // the witnesses: the ellipse's support point is unique; a flat side's is only a corner of it
  const Vertex w = D.Support(u);
  out->distance = polished;
  out->normal = u;
  if (a_curved) {
    out->on_a = w.a;
    out->on_b = w.a + polished * u;
  } else {
    out->on_b = w.b;
    out->on_a = w.b - polished * u;
  }
}

}  // namespace

Separation SignedSeparation(const PlacedFootprint& a, const PlacedFootprint& b, double tolerance) {
  const Difference D(a, b);
  V v = a.centre - b.centre;
  if (v.squaredNorm() == 0) v = V::UnitX();
  std::vector<Vertex> simplex = {D.Support(-v)};
  std::vector<double> weights = {1.0};
  v = simplex[0].w;
  Separation out;
  bool overlap = false;
  for (int iteration = 0; iteration < 200; ++iteration) {
    out.iterations = iteration + 1;
    if (v.squaredNorm() == 0) {
      overlap = true;  // the origin is a vertex or on an edge: touching, or more
      break;
    }
    const Vertex w = D.Support(-v);
    const double vv = v.dot(v);
    if (vv - v.dot(w.w) <= tolerance * std::sqrt(vv)) break;  // no support point nearer: |v| is the distance
    if (std::any_of(simplex.begin(), simplex.end(), [&](const Vertex& s) { return s.w == w.w; })) break;
    const std::vector<Vertex> previous = simplex;
    const std::vector<double> previous_weights = weights;
    simplex.push_back(w);
    if (Reduce(&simplex, &weights)) {
      overlap = true;
      break;
    }
    V next = V::Zero();
    for (size_t i = 0; i < simplex.size(); ++i) next += weights[i] * simplex[i].w;
    if (next.squaredNorm() >= vv) {  // rounding: no progress, v stays the closest
      simplex = previous;
      weights = previous_weights;
      break;
    }
    v = next;
  }
  // a closest point at the origin but for rounding: the origin is on the simplex, so they touch
  // or overlap (a point core deep inside a polygon ends GJK that way), and EPA measures how deep
  const double scale = a.footprint->Extent() + b.footprint->Extent() + (a.centre - b.centre).norm();
  if (!overlap && v.norm() <= 1e-12 * scale) overlap = true;
  const double ra = a.footprint->radius, rb = b.footprint->radius;
  const bool a_curved = a.footprint->core == Footprint::Core::kEllipse;
  const bool curved = a_curved || b.footprint->core == Footprint::Core::kEllipse;
  if (!overlap) {
    V on_a = V::Zero(), on_b = V::Zero();
    for (size_t i = 0; i < simplex.size(); ++i) {
      on_a += weights[i] * simplex[i].a;
      on_b += weights[i] * simplex[i].b;
    }
    const double d = v.norm();
    out.normal = -v / d;
    out.distance = d;
    out.on_a = on_a;
    out.on_b = on_b;
    if (curved) Polish(D, a_curved, &out);
    out.distance -= ra + rb;
    out.on_a += ra * out.normal;
    out.on_b -= rb * out.normal;
    return out;
  }
  // a triangle around the origin to expand; a flat difference (or a touching vertex) overlaps by 0
  while (simplex.size() < 3) {
    V dir;
    if (simplex.size() == 1) {
      dir = V::UnitX();
    } else {
      const V e = simplex[1].w - simplex[0].w;
      dir = V(-e.y(), e.x());
    }
    Vertex w = D.Support(dir);
    if (std::any_of(simplex.begin(), simplex.end(), [&](const Vertex& s) { return s.w == w.w; })) w = D.Support(-dir);
    if (std::any_of(simplex.begin(), simplex.end(), [&](const Vertex& s) { return s.w == w.w; }) ||
        (simplex.size() == 2 && Cross(simplex[1].w - simplex[0].w, w.w - simplex[0].w) == 0)) {
      out.distance = -ra - rb;
      out.normal = simplex.size() == 2 ? dir.normalized() : V::UnitX();
      out.on_a = simplex[0].a + ra * out.normal;
      out.on_b = simplex[0].b - rb * out.normal;
      return out;
    }
    simplex.push_back(w);
  }
  const int gjk = out.iterations;
  out = Expand(D, simplex, tolerance);
  out.iterations += gjk;
  if (curved) Polish(D, a_curved, &out);
  out.distance -= ra + rb;
  out.on_a += ra * out.normal;
  out.on_b -= rb * out.normal;
  return out;
}

}  // namespace flotilla
