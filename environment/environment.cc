#include "flotilla/environment.h"

namespace flotilla {

void Environment::Add(std::unique_ptr<EnvironmentEffect> effect) { effects_.push_back(std::move(effect)); }

void Environment::Force(int vessel, double t, const VesselState& state, double force[3]) const {
  force[0] = force[1] = force[2] = 0;
  for (const auto& effect : effects_) effect->Add(vessel, t, state, force);
}

std::vector<std::string> Environment::names() const {
  std::vector<std::string> names;
  for (const auto& effect : effects_) names.push_back(effect->name());
  if (current_) names.push_back("current");
  return names;
}

void DisturbanceEffect::Add(int vessel, double t, const VesselState&, double force[3]) const {
  // a fleet's disturbances mostly share frequencies: one sine per frequency and time per thread
  thread_local SineCache sines;
  const Disturbance& w = disturbances_[static_cast<size_t>(vessel)];
  force[0] += w.u(t, sines);
  force[1] += w.v(t, sines);
  force[2] += w.r(t, sines);
}

}  // namespace flotilla
