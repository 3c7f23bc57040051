#include "flotilla/analytic_vessel.h"

#include <cmath>

namespace flotilla {

AnalyticVessel::AnalyticVessel(const HullParameters& p, const Disturbance& disturbance)
    : w_(disturbance) {
  M_ << p.m11, 0, 0,
        0, p.m22, p.m23,
        0, p.m23, p.m33;
  D_ << p.d11, 0, 0,
        0, p.d22, p.d23,
        0, p.d23, p.d33;
  M_ldlt_.compute(M_);
}

VesselState AnalyticVessel::Derivative(double t, const VesselState& s, double F, double T) const {
  const double psi = s[2], u = s[3], v = s[4], r = s[5];
  const Eigen::Vector3d nu(u, v, r);

  // Coriolis-centripetal vector as printed in the paper's eq. (vessel)
  const double m11 = M_(0, 0), m22 = M_(1, 1), m23 = M_(1, 2);
  const Eigen::Vector3d c(-m22 * v * r - m23 * r * r,
                          m11 * u * r,
                          (m22 - m11) * u * v + m23 * u * r);
  const Eigen::Vector3d tau(F + w_.u(t), w_.v(t), T + w_.r(t));

  VesselState ds;
  ds[0] = std::cos(psi) * u - std::sin(psi) * v;
  ds[1] = std::sin(psi) * u + std::cos(psi) * v;
  ds[2] = r;
  ds.tail<3>() = M_ldlt_.solve(tau - c - D_ * nu);
  return ds;
}

double AnalyticVessel::KineticEnergy(const VesselState& s) const {
  const Eigen::Vector3d nu = s.tail<3>();
  return 0.5 * nu.dot(M_ * nu);
}

}  // namespace flotilla
