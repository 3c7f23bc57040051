// Internals shared by the simulation back ends: the controller system with its continuous and
// discrete state, the periodic update and the sampling (FleetSimulation), and the installation
// of MuJoCo's control callback (which finds each engine's group from its data: data_context.h).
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
  if (scene.current()) environment.SetCurrent(std::make_shared<const Flow>(*scene.current(), settings.seed, settings.duration));
  if (scene.wind()) {
    auto wind = std::make_shared<const Flow>(*scene.wind(), settings.seed, settings.duration, "wind");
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
        workspace_(controller_.MakeWorkspace(settings.threads)),
        motion_(scene.agents().size()) {
    ValidateRunSettings(settings);
    std::vector<FollowerStart> start;
    for (const Agent& a : scene.agents()) start.push_back({a.theta0, a.upsilon0, a.eta0});
    z_ = controller_.InitialState(start);
  }

  const FleetController& controller() const override { return controller_; }
  const std::vector<ControlInput>& step_inputs() const override { return step_inputs_; }
  const std::vector<AgentMotion>& motion() const override { return motion_; }
  const ControllerDiscreteState& discrete_state() const override { return discrete_; }

  // a function of the state alone: changes nothing
  void Sample(std::vector<AgentSample>* samples) const override {
    CheckUsable();  // a failed step leaves a stage state behind, not a state of the run
    const size_t n = scene_.agents().size();
    std::vector<AgentMotion> motion(n);
    std::vector<ControlInput> inputs(n);
    SaturationFlags saturated(n, {false, false});
    SafetyReports safety(n);
    Eigen::VectorXd z_dot(controller_.state_size());
    FleetController::Workspace workspace = controller_.MakeWorkspace();
    UpdateMotion(&motion);
    controller_.Evaluate(time(), motion, z_.data(), discrete_, &workspace, &inputs, z_dot.data(), &saturated, &safety);
    const Formation& f = scene_.formation();
    Eigen::VectorXd leader_points(2 * f.leaders().size());
    for (size_t l = 0; l < f.leaders().size(); ++l) leader_points.segment<2>(2 * l) = motion[f.leaders()[l]].hand_point;
    const Eigen::VectorXd followers = f.DesiredFollowers(leader_points);
    samples->resize(n);
    for (size_t l = 0; l < f.leaders().size(); ++l) {
      (*samples)[f.leaders()[l]].desired = controller_.LeaderReference(f.leaders()[l], time());
    }
    for (size_t k = 0; k < f.followers().size(); ++k) (*samples)[f.followers()[k]].desired = followers.segment<2>(2 * k);
    for (size_t a = 0; a < n; ++a) {
      AgentSample& s = (*samples)[a];
      s.motion = motion[a];
      s.input = inputs[a];
      s.error = (s.motion.hand_point - s.desired).norm();
      s.gamma = controller_.SwitchingGain(static_cast<int>(a), z_.data());
      std::tie(s.F_saturated, s.T_saturated) = saturated[a];
      s.safety = safety[a];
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

  // The discrete update: digital followers' laws run at each control instant k * period, on the
  // committed state. Called when the state is committed (motion_ holds it): at t = 0 (the engine's
  // constructor) and at the end of every step, after the divergence check.
  void PeriodicUpdate() {
    if (!controller_.digital()) return;
    if (discrete_.updates > controller_.InstantAt(time())) return;
    controller_.Update(time(), motion_, z_.data(), &discrete_);
  }

  // a step that threw may have left MuJoCo's data mid-step: no step after it
  void CheckUsable() const {
    if (failed_) throw std::logic_error("this simulation failed in an earlier step and cannot go on");
  }

  // the engine-independent part of SetState: z, the discrete state, the step count
  void SetCommonState(const SimulationState& state, const char* engine, size_t plant_size) {
    if (state.engine != engine) {
      throw std::invalid_argument(std::string("a state of the '") + state.engine + "' engine cannot be set on the '" + engine + "' engine");
    }
    if (state.plant.size() != plant_size || state.z.size() != static_cast<size_t>(z_.size()) || state.steps < 0) {
      throw std::invalid_argument("the state does not fit this simulation (" + std::to_string(state.plant.size()) + " plant and " +
                                  std::to_string(state.z.size()) + " controller values for " + std::to_string(plant_size) + " and " +
                                  std::to_string(z_.size()) + ")");
    }
    if (const std::string problem = controller_.DiscreteStateProblem(state.discrete); !problem.empty()) {
      throw std::invalid_argument("the state's discrete part does not fit this simulation's controllers: " + problem);
    }
    z_ = Eigen::Map<const Eigen::VectorXd>(state.z.data(), static_cast<Eigen::Index>(state.z.size()));
    discrete_ = state.discrete;
    failed_ = false;
  }
  void GetCommonState(SimulationState* state, const char* engine, long steps) const {
    state->engine = engine;
    state->steps = steps;
    state->z.assign(z_.data(), z_.data() + z_.size());
    state->discrete = discrete_;
  }

  const Scene& scene_;
  RunSettings settings_;
  bool failed_ = false;
  std::vector<HullParameters> hulls_;
  Environment environment_;  // for the MuJoCo engines; the analytic model has its own equations and takes only the current
  FleetController controller_;
  FleetController::Workspace workspace_;  // the engine's stages' (one thread per agent range)
  Eigen::VectorXd z_;                     // controller state at the current time
  ControllerDiscreteState discrete_;      // the digital controllers', changed only by PeriodicUpdate
  std::vector<AgentMotion> motion_;       // at the committed state
  std::vector<ControlInput> step_inputs_ = std::vector<ControlInput>(scene_.agents().size());
};


// makes mjcb_control ours (once per process, chaining to what was there): it applies the control
// stage an engine's data names in its DataContext (data_context.h)
void InstallControlCallback();

// throws std::runtime_error when mjcb_control or mjcb_passive is no longer ours: a run would
// complete with the wrong physics and say nothing
void CheckCallbacks();

// one forward pass of a vessels-only model (see mujoco_simulation.cc)
void VesselForward(const mjModel* m, mjData* d, bool bias_free, bool chain_transmission);

// Whether the MuJoCo is 2.2.2 and every actuator a slide or hinge joint motor or a site motor
// without a reference site; then ChainTransmission writes what mj_transmission would, bit for bit
// at a finite state (after mj_kinematics and mj_comPos), without two 3 x nv Jacobians and a
// whole-row product per site.
bool HasChainTransmission(const mjModel* m);
void ChainTransmission(const mjModel* m, mjData* d);

}  // namespace flotilla::internal

#endif  // FLOTILLA_SIM_FLEET_SIMULATION_H_
