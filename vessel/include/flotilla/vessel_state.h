// A vessel's state as every layer passes it, and the rotation between its body frame and the
// world. The analytic model writes its rotations again from the equations (analytic/), so that
// comparing the two catches a mistake in either.
#ifndef FLOTILLA_VESSEL_STATE_H_
#define FLOTILLA_VESSEL_STATE_H_

#include <Eigen/Core>
#include <cmath>
#include <cstring>

namespace flotilla {

// world pose [x, y, ψ] (m, m, rad) and body-frame velocity [u, v, r] (m/s, m/s, rad/s)
struct VesselState {
  double x = 0, y = 0, psi = 0, u = 0, v = 0, r = 0;
};

// R(ψ) = [cos ψ, -sin ψ; sin ψ, cos ψ]: body to world
struct Heading {
  double c = 1, s = 0;
  Heading() = default;
  explicit Heading(double psi) : c(std::cos(psi)), s(std::sin(psi)) {}
  Heading(double cos_psi, double sin_psi) : c(cos_psi), s(sin_psi) {}
  Eigen::Vector2d ToWorld(double bx, double by) const { return {c * bx - s * by, s * bx + c * by}; }
  Eigen::Vector2d ToBody(double wx, double wy) const { return {c * wx + s * wy, c * wy - s * wx}; }
  Eigen::Vector2d ToWorld(const Eigen::Vector2d& b) const { return ToWorld(b.x(), b.y()); }
  Eigen::Vector2d ToBody(const Eigen::Vector2d& w) const { return ToBody(w.x(), w.y()); }
};

// A heading kept with the angle it is of, so that a later stage of the same forward pass (the
// hydrodynamics after the engine's observation) reuses it: only at that angle, bit for bit.
struct KnownHeading {
  bool known = false;
  double psi = 0;
  Heading heading;
  void Set(double angle, const Heading& h) {
    known = true;
    psi = angle;
    heading = h;
  }
  Heading At(double angle) const {
    return known && std::memcmp(&angle, &psi, sizeof(double)) == 0 ? heading : Heading(angle);
  }
};

}  // namespace flotilla

#endif  // FLOTILLA_VESSEL_STATE_H_
