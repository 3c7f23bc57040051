// Closed-loop simulation of a scene, on MuJoCo (plugin + actuator callbacks) or on the analytic
// model, with the same FleetController objects. Plant, controller and the sampling for logs are
// separate parts; the controller's internal state is integrated with the plant's integrator.
#ifndef FLOTILLA_SIMULATION_H_
#define FLOTILLA_SIMULATION_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flotilla/controllers.h"
#include "flotilla/scene.h"

namespace flotilla {

// What a run uses: the scene's settings, with the command line's overrides.
struct RunSettings {
  std::string law = "velocity";  // a registered law (flotilla/law_registry.h)
  double duration = 40;
  double timestep = 1e-3;
  double sample_period = 0.01;
  bool sample_period_given = false;  // from the scene or the command line, not the default
  double boundary_layer = 0;
  std::optional<double> gamma;  // overrides the law's γ (e.g. 0 to switch rejection off)
  std::vector<std::pair<std::string, double>> gains;  // override the law's gains by name (after gamma)
  bool disturbances = true;
  uint64_t seed = 1;  // of the environment's random parts (the scene's flotilla/seed, --seed)
  std::optional<double> settling_time;                 // for the settled RMS error; default duration / 2
  std::vector<double> settle_thresholds = {0.1, 0.01};  // m: the settle times summary.json reports
  bool euler = false;  // MuJoCo's semi-implicit Euler instead of RK4
  int threads = 1;     // for the vessel-per-model engine
  // the safety filter (a registered one; empty: none) and the distance it keeps between
  // footprints (m); its range and rate are the scene's (Scene::safety)
  std::string safety;
  double safety_distance = 0;
  // kVesselModels: vessels in small compiled models of their own (8 per model), one mjData per
  // model; the faster at every fleet size measured. kSingleModel: the scene's one MuJoCo model.
  // Both step with the same RK4 (MakeVesselModelsSimulation, MakeSingleModelSimulation)
  enum class Engine { kVesselModels, kSingleModel };
  Engine engine = Engine::kVesselModels;

  static RunSettings FromScene(const Scene& scene);
};

// Checks a run's time step, duration and sample period against flotilla::limits: at least one
// step, a step count that fits, a sample period of at least one step. Throws std::invalid_argument
// that names the setting and its value.
void ValidateRunSettings(const RunSettings& settings);
long StepCount(const RunSettings& settings);    // duration / dt, rounded (validated settings)
long SampleEvery(const RunSettings& settings);  // steps between samples, at most StepCount

// A simulation's state left the physical range (non-finite, or faster than flotilla::limits):
// the message names the time and the vessel. Other failures are other exceptions.
class DivergenceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One agent at one instant, as logged.
struct AgentSample {
  AgentMotion motion;
  Vec2 desired = Vec2::Zero();  // h*(t): leaders' reference, followers' -L_ff^{-1} L_fl h^L(t)
  double error = 0;             // |h - h*|
  ControlInput input;
  std::optional<double> gamma;  // a follower's switching gain in force (adaptive laws: its state γ_i)
  bool F_saturated = false, T_saturated = false;  // the command was beyond the actuators' limits
  SafetyReport safety;  // what the safety filter did to its command (when one is on)
};

// Everything a simulation's future depends on, in the spirit of Drake's Context: the step count
// (t = steps dt), the plant's continuous state as its engine integrates it, the controllers'
// internal state z, and their discrete state (held inputs, link buffers, update count). A value:
// copied, compared, saved (checkpoint.h). Everything else an engine holds is built from the scene
// and the settings, or is scratch.
struct SimulationState {
  std::string engine;  // "vessels", "single" or "analytic": the layout of `plant`
  long steps = 0;
  // MuJoCo engines: each model's qpos, then its qvel, in model order; analytic: [x y ψ u v r] per vessel
  std::vector<double> plant;
  std::vector<double> z;
  ControllerDiscreteState discrete;
  bool operator==(const SimulationState& o) const {
    return engine == o.engine && steps == o.steps && plant == o.plant && z == o.z && discrete == o.discrete;
  }
};

class Simulation {
 public:
  virtual ~Simulation() = default;
  virtual double time() const = 0;
  // advances one timestep; throws DivergenceError on divergence, naming time and vessel
  virtual void Step() = 0;
  virtual void Sample(std::vector<AgentSample>* samples) const = 0;
  virtual const FleetController& controller() const = 0;
  virtual const ControllerDiscreteState& discrete_state() const = 0;
  // the whole state, and setting it: a simulation set to another's state (of the same scene,
  // settings and engine) goes on exactly as that one would. SetState throws
  // std::invalid_argument for a state of another engine or size.
  virtual SimulationState GetState() const = 0;
  virtual void SetState(const SimulationState& state) = 0;
  // every agent's applied input at the start of the last step (its first stage): what per-step
  // metrics (peaks, control effort) sum, without a sample's cost
  virtual const std::vector<ControlInput>& step_inputs() const = 0;
  // every agent at the committed state (what Sample reads): the footprints' poses of a step
  virtual const std::vector<AgentMotion>& motion() const = 0;
};

// The two MuJoCo engines. Both step every vessel and controller with one RK4 (or MuJoCo's
// semi-implicit Euler) over mj_forward, so that the controllers see every vessel at every stage;
// the hydrodynamics act through mjcb_passive, the controllers through mjcb_control on the
// vessels' motors. Several simulations may run at once, also in threads.
//
// The scene's own model (a private copy), all vessels in one mjData.
std::unique_ptr<Simulation> MakeSingleModelSimulation(const Scene& scene, const RunSettings& settings);

// The vessels in small compiled models of their own (8 per model, one mjData each; the vessels
// do not touch: no contacts), written from the vessels' data. The same physics to round-off,
// linear in the fleet size (no dense fleet-wide actuator matrix), and parallel over
// settings.threads with results bit-identical for any thread count.
std::unique_ptr<Simulation> MakeVesselModelsSimulation(const Scene& scene, const RunSettings& settings);

// The MuJoCo engine the settings ask for (RunSettings::engine).
std::unique_ptr<Simulation> MakeSimulation(const Scene& scene, const RunSettings& settings);

// The analytic model of every vessel and the same controllers, integrated with one RK4.
std::unique_ptr<Simulation> MakeAnalyticSimulation(const Scene& scene, const RunSettings& settings);

// What acts on the vessels in a run of the MuJoCo engines: the environment's effects and the
// hull's force terms, by name (as summary.json records them).
std::vector<std::string> EnvironmentEffects(const Scene& scene, const RunSettings& settings);
std::vector<std::string> ForceTermNames();

// The settings of the fleet controller for a scene and run.
FleetController::Settings ControllerSettings(const Scene& scene, const RunSettings& settings);

}  // namespace flotilla

#endif  // FLOTILLA_SIMULATION_H_
