// Internals shared by the simulation back ends: the controller system with its state and the
// sampling (FleetSimulation), and the dispatch of MuJoCo's control callback by model.
#ifndef FLOTILLA_SIM_FLEET_SIMULATION_H_
#define FLOTILLA_SIM_FLEET_SIMULATION_H_

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "flotilla/hydrodynamics.h"
#include "flotilla/limits.h"
#include "flotilla/simulation.h"
#include "flotilla/waves.h"
#include "flotilla/wind.h"

namespace flotilla::internal {

inline std::vector<HullParameters> Hulls(const Scene& scene) {
  std::vector<HullParameters> hulls;
  for (const VesselBinding& v : scene.vessels()) hulls.push_back(v.hull);
  return hulls;
}

inline std::vector<Vec2> LeaderStarts(const Scene& scene) {
  std::vector<Vec2> starts;
  for (size_t a = 0; a < scene.agents().size(); ++a) starts.push_back(HandPoint(scene.agents()[a].initial, scene.vessels()[a].hull.l));
  return starts;
}

// the environment a run's vessels are in: the scene's disturbances unless switched off; a new
// effect is added here
inline Environment MakeEnvironment(const Scene& scene, const RunSettings& settings) {
  Environment environment;
  if (settings.disturbances) {
    std::vector<Disturbance> disturbances;
    for (const VesselBinding& v : scene.vessels()) disturbances.push_back(v.disturbance);
    environment.Add(std::make_unique<DisturbanceEffect>(std::move(disturbances)));
  }
  if (scene.current()) environment.SetCurrent(std::make_shared<const Current>(*scene.current(), settings.seed, settings.duration));
  if (scene.wind()) {
    auto wind = std::make_shared<const Current>(*scene.wind(), settings.seed, settings.duration, "wind");
    environment.SetWind(wind);
    environment.Add(std::make_unique<WindEffect>(wind, Hulls(scene)));
  }
  if (scene.waves()) {
    auto waves = std::make_shared<const Waves>(*scene.waves(), settings.seed);
    environment.SetWaves(waves);
    environment.Add(std::make_unique<WaveEffect>(waves, Hulls(scene)));
  }
  return environment;
}

// what both back ends share: the controller system, its state and the sampling
class FleetSimulation : public Simulation {
 public:
  FleetSimulation(const Scene& scene, const RunSettings& settings)
      : scene_(scene),
        settings_(settings),
        hulls_(Hulls(scene)),
        environment_(MakeEnvironment(scene, settings)),
        controller_(scene.formation(), scene.nominal_hulls(), LeaderStarts(scene), ControllerSettings(scene, settings)),
        motion_(scene.agents().size()),
        inputs_(scene.agents().size()),
        z_dot_scratch_(controller_.state_size()) {
    ValidateRunSettings(settings);
    std::vector<FollowerStart> start;
    for (const Agent& a : scene.agents()) start.push_back({a.theta0, a.upsilon0, a.eta0});
    z_ = controller_.InitialState(start);
    const Formation& f = scene.formation();
    leader_points_.resize(2 * f.leaders().size());
  }

  const FleetController& controller() const override { return controller_; }
  const std::vector<ControlInput>& step_inputs() const override { return step_inputs_; }

  void Sample(std::vector<AgentSample>* samples) const override {
    CheckUsable();  // a failed step leaves a stage state behind, not a state of the run
    SyncDigital();
    UpdateMotion(&motion_);
    controller_.Evaluate(time(), motion_, z_.data(), &inputs_, z_dot_scratch_.data());
    const Formation& f = scene_.formation();
    for (size_t l = 0; l < f.leaders().size(); ++l) leader_points_.segment<2>(2 * l) = motion_[f.leaders()[l]].hand_point;
    const Eigen::VectorXd followers = f.DesiredFollowers(leader_points_);
    samples->resize(motion_.size());
    for (size_t l = 0; l < f.leaders().size(); ++l) {
      (*samples)[f.leaders()[l]].desired = controller_.LeaderReference(f.leaders()[l], time());
    }
    for (size_t k = 0; k < f.followers().size(); ++k) (*samples)[f.followers()[k]].desired = followers.segment<2>(2 * k);
    for (size_t a = 0; a < motion_.size(); ++a) {
      AgentSample& s = (*samples)[a];
      s.motion = motion_[a];
      s.input = inputs_[a];
      s.error = (s.motion.hand_point - s.desired).norm();
      s.gamma = controller_.SwitchingGain(static_cast<int>(a), z_.data());
      std::tie(s.F_saturated, s.T_saturated) = controller_.Saturated(static_cast<int>(a));
    }
  }

 protected:
  virtual void UpdateMotion(std::vector<AgentMotion>* motion) const = 0;

  // divergence: a non-finite state or a speed beyond flotilla::limits, reported with the time and
  // the vessel; absolute positions only need to stay finite and within MuJoCo's range
  void CheckFinite(const std::vector<AgentMotion>& motion, double t) const {
    for (size_t a = 0; a < motion.size(); ++a) {
      const AgentMotion& m = motion[a];
      const double values[6] = {m.x, m.y, m.psi, m.u, m.v, m.r};
      bool bad = false;
      for (double v : values) bad = bad || !std::isfinite(v);
      bad = bad || std::fabs(m.x) > 10 * limits::kMaxPosition || std::fabs(m.y) > 10 * limits::kMaxPosition ||
            std::fabs(m.u) > limits::kMaxSpeed || std::fabs(m.v) > limits::kMaxSpeed || std::fabs(m.r) > limits::kMaxYawRate;
      if (bad) {
        std::ostringstream out;
        out << "diverged at t = " << t << " s: vessel '" << scene_.agents()[a].name << "' reached x = " << m.x
            << ", y = " << m.y << ", psi = " << m.psi << ", u = " << m.u << ", v = " << m.v << ", r = " << m.r
            << " (limits: |u|, |v| <= " << limits::kMaxSpeed << " m/s, |r| <= " << limits::kMaxYawRate << " rad/s)";
        throw DivergenceError(out.str());
      }
    }
  }

  // after MuJoCo refused a state: the first of agents [begin, end) whose input is not finite or
  // beyond MuJoCo's range, as ": vessel 'x' asked for F = .., T = ..", or the agents' names
  std::string Culprit(const std::vector<ControlInput>& inputs, int begin, int end) const {
    std::ostringstream out;
    for (int a = begin; a < end; ++a) {
      const ControlInput& in = inputs[a];
      if (!std::isfinite(in.F) || !std::isfinite(in.T) || std::fabs(in.F) > 1e10 || std::fabs(in.T) > 1e10) {
        out << ": vessel '" << scene_.agents()[a].name << "' was given F = " << in.F << " N, T = " << in.T << " N m";
        return out.str();
      }
    }
    out << " on one of the vessels";
    for (int a = begin; a < end; ++a) out << (a > begin ? ", '" : " '") << scene_.agents()[a].name << "'";
    return out.str();
  }

  // digital followers: their laws run at each control instant k * period, on the committed state
  // (from Step before its first stage, or from Sample, whichever comes first at that instant)
  void SyncDigital() const {
    if (!controller_.digital()) return;
    const double period = controller_.settings().sensing.period;
    const long due = static_cast<long>(std::floor(time() / period + 1e-9));  // the last instant at or before now
    if (controller_.updates() > due) return;
    UpdateMotion(&motion_);
    controller_.Update(time(), motion_, z_.data());
  }

  // a step that threw may have left MuJoCo's data mid-step: no step after it
  void CheckUsable() const {
    if (failed_) throw std::logic_error("this simulation failed in an earlier step and cannot go on");
  }

  const Scene& scene_;
  RunSettings settings_;
  bool failed_ = false;
  std::vector<HullParameters> hulls_;
  Environment environment_;  // for the MuJoCo engines; the analytic model has its own equations and takes only the current
  FleetController controller_;
  Eigen::VectorXd z_;  // controller state at the current time
  mutable std::vector<AgentMotion> motion_;
  mutable std::vector<ControlInput> inputs_;
  mutable Eigen::VectorXd z_dot_scratch_;
  mutable Eigen::VectorXd leader_points_;
  mutable std::vector<ControlInput> step_inputs_ = std::vector<ControlInput>(scene_.agents().size());
};


// the control stage of a model's mjData, as MuJoCo's mjcb_control calls it
class ControlTarget {
 public:
  virtual ~ControlTarget() = default;
  virtual void Control(const mjModel* m, mjData* d) = 0;
};

// routes mjcb_control for model m to target until UnregisterControl(m)
void RegisterControl(const mjModel* m, ControlTarget* target);
void UnregisterControl(const mjModel* m);
long ControlsAppliedOnThisThread();  // how many times mjcb_control applied ours on this thread

// throws std::runtime_error when mjcb_control or mjcb_passive is no longer ours: a run would
// complete with the wrong physics and say nothing
void CheckCallbacks();

// one forward pass of a vessels-only model (see mujoco_simulation.cc)
void VesselForward(const mjModel* m, mjData* d, bool bias_free);

}  // namespace flotilla::internal

#endif  // FLOTILLA_SIM_FLEET_SIMULATION_H_
