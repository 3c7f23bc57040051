#include "flotilla/wind.h"

#include <cmath>

namespace flotilla {

void WindEffect::Add(int vessel, double t, const VesselState& state, double force[3]) const {
  const HullParameters& p = hulls_[static_cast<size_t>(vessel)];
  if (p.A_Fw == 0 && p.A_Lw == 0) return;  // no windage
  const FlowVelocity w = wind_->At(t);
  const Eigen::Vector2d air = Heading(state.psi).ToBody(w.vx, w.vy);
  const double ur = state.u - air.x(), vr = state.v - air.y();
  const double v2 = ur * ur + vr * vr;
  if (v2 == 0) return;  // still air relative to the hull: no load, and no angle of attack
  // cos and sin of γ_rw = -atan2(vr, ur) without the angle itself
  const double speed = std::sqrt(v2), cos_g = ur / speed, sin_g = -vr / speed;
  const double q = 0.5 * kAirDensity * v2;
  force[0] += -q * p.c_x * cos_g * p.A_Fw;
  force[1] += q * p.c_y * sin_g * p.A_Lw;
  force[2] += q * p.c_n * 2 * sin_g * cos_g * p.A_Lw * p.L_oa;
}

}  // namespace flotilla
