// Wind loads, Fossen (2021, §10.1), the simple coefficient model: from the relative wind
// u_rw = u - u_w, v_rw = v - v_w (body frame, the vessel's velocity over ground minus the wind's),
// V_rw = |(u_rw, v_rw)|, angle of attack γ_rw = -atan2(v_rw, u_rw),
//   τ_wind = ½ ρ_a V_rw² [-c_x cos γ_rw A_Fw,  c_y sin γ_rw A_Lw,  c_n sin 2γ_rw A_Lw L_oa],
// with each vessel type's areas, length and coefficients (HullParameters). The wind is a uniform
// flow of the air: a mean speed and direction, with gusts as a Gauss-Markov variation of its
// speed (current.h), seeded on its own stream.
#ifndef FLOTILLA_WIND_H_
#define FLOTILLA_WIND_H_

#include <memory>
#include <vector>

#include "flotilla/current.h"
#include "flotilla/environment.h"

namespace flotilla {

inline constexpr double kAirDensity = 1.21;  // kg/m^3, at sea level

class WindEffect final : public EnvironmentEffect {
 public:
  WindEffect(std::shared_ptr<const Flow> wind, std::vector<HullParameters> hulls)
      : wind_(std::move(wind)), hulls_(std::move(hulls)) {}
  const char* name() const override { return "wind"; }
  void Add(int vessel, double t, const VesselState& state, double force[3]) const override;

 private:
  std::shared_ptr<const Flow> wind_;
  std::vector<HullParameters> hulls_;
};

}  // namespace flotilla

#endif  // FLOTILLA_WIND_H_
