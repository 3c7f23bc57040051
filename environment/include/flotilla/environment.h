// The vessels' environment: what acts on a hull from outside (the scene's disturbances w(t), the
// wind, the waves) and the water's own motion (a current), apart from the hull's own terms. A part of its own, in
// the spirit of Drake's systems: the plant asks it for a force, it knows nothing of MuJoCo.
// A new effect is one EnvironmentEffect class in a file of its own, added where the scene's
// environment is built (MakeEnvironment in the simulation layer).
#ifndef FLOTILLA_ENVIRONMENT_H_
#define FLOTILLA_ENVIRONMENT_H_

#include <memory>
#include <string>
#include <vector>

#include "flotilla/current.h"
#include "flotilla/vessel_parameters.h"
#include "flotilla/vessel_state.h"

namespace flotilla {

class Waves;

class EnvironmentEffect {
 public:
  virtual ~EnvironmentEffect() = default;
  virtual const char* name() const = 0;
  // adds this effect's body-frame force [X, Y, N] (N, N, N m) on vessel `vessel` at time t;
  // called concurrently from several threads, so it keeps no mutable state but per-thread caches
  virtual void Add(int vessel, double t, const VesselState& state, double force[3]) const = 0;
};

// The effects on a fleet, vessels numbered as the scene's agents.
class Environment {
 public:
  void Add(std::unique_ptr<EnvironmentEffect> effect);
  // the sum of the effects, in the order added; zero without any
  void Force(int vessel, double t, const VesselState& state, double force[3]) const;
  std::vector<std::string> names() const;  // the effects', then "current" when there is one
  bool empty() const { return effects_.empty() && !current_; }

  // The water's own motion: the hull's terms act on the velocity relative to it. Null: still water.
  void SetCurrent(std::shared_ptr<const Flow> current) { current_ = std::move(current); }
  const Flow* current() const { return current_.get(); }
  // the air's motion, for what else models the wind (the analytic model); the force is an effect
  void SetWind(std::shared_ptr<const Flow> wind) { wind_ = std::move(wind); }
  const Flow* wind() const { return wind_.get(); }
  // the sea's surface, likewise (its force is an effect too)
  void SetWaves(std::shared_ptr<const Waves> waves) { waves_ = std::move(waves); }
  const Waves* waves() const { return waves_.get(); }

 private:
  std::vector<std::unique_ptr<EnvironmentEffect>> effects_;
  std::shared_ptr<const Flow> current_, wind_;
  std::shared_ptr<const Waves> waves_;
};

// The scene's disturbances w(t) = [w_u, w_v, w_r](t) per vessel, acting in the body frame.
class DisturbanceEffect final : public EnvironmentEffect {
 public:
  explicit DisturbanceEffect(std::vector<Disturbance> per_vessel) : disturbances_(std::move(per_vessel)) {}
  const char* name() const override { return "disturbance"; }
  void Add(int vessel, double t, const VesselState& state, double force[3]) const override;

 private:
  std::vector<Disturbance> disturbances_;
};

}  // namespace flotilla

#endif  // FLOTILLA_ENVIRONMENT_H_
