#include "flotilla/simulation.h"

#include "fleet_simulation.h"

#include <array>
#include <cmath>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "flotilla/analytic_vessel.h"
#include "flotilla/limits.h"
#include "flotilla/hydrodynamics.h"
#include "flotilla/model_registry.h"

namespace flotilla {

RunSettings RunSettings::FromScene(const Scene& scene) {
  RunSettings s;
  s.law = scene.law();
  s.duration = scene.duration();
  s.timestep = scene.timestep();
  s.sample_period = scene.sample_period();
  s.sample_period_given = scene.sample_period_given();
  if (!s.sample_period_given) s.sample_period = std::max(s.sample_period, s.timestep);  // the default follows dt
  s.boundary_layer = scene.boundary_layer();
  s.euler = scene.model()->opt.integrator == mjINT_EULER;
  return s;
}

namespace {
std::string Num(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}
}  // namespace

void ValidateRunSettings(const RunSettings& s) {
  if (!std::isfinite(s.timestep) || s.timestep < limits::kMinTimestep || s.timestep > limits::kMaxTimestep) {
    throw std::invalid_argument("time step dt = " + Num(s.timestep) + " s is outside [" + Num(limits::kMinTimestep) +
                                ", " + Num(limits::kMaxTimestep) + "] s");
  }
  if (!std::isfinite(s.duration) || s.duration <= 0) {
    throw std::invalid_argument("duration " + Num(s.duration) + " s must be a finite number > 0");
  }
  const double steps = std::round(s.duration / s.timestep);
  if (steps < 1) {
    throw std::invalid_argument("duration " + Num(s.duration) + " s is shorter than one step of dt = " + Num(s.timestep) +
                                " s: the run would have no step");
  }
  if (std::fabs(s.duration / s.timestep - steps) > 1e-6 * std::max(1.0, steps)) {
    throw std::invalid_argument("duration " + Num(s.duration) + " s is not a whole number of time steps of dt = " +
                                Num(s.timestep) + " s (" + Num(s.duration / s.timestep) + " steps)");
  }
  if (steps > limits::kMaxSteps) {
    throw std::invalid_argument("duration " + Num(s.duration) + " s at dt = " + Num(s.timestep) + " s is " + Num(steps) +
                                " steps; at most " + Num(limits::kMaxSteps) + " are allowed");
  }
  if (!std::isfinite(s.sample_period) || s.sample_period <= 0) {
    throw std::invalid_argument("sample period " + Num(s.sample_period) + " s must be a finite number > 0");
  }
  if (s.sample_period < s.timestep * (1 - 1e-9)) {
    throw std::invalid_argument("sample period " + Num(s.sample_period) + " s is shorter than the time step dt = " +
                                Num(s.timestep) + " s");
  }
  if (s.threads < 1) throw std::invalid_argument("threads = " + std::to_string(s.threads) + " must be at least 1");
}

long StepCount(const RunSettings& s) { return static_cast<long>(std::round(s.duration / s.timestep)); }

long SampleEvery(const RunSettings& s) {
  const double every = std::round(s.sample_period / s.timestep);
  const long steps = StepCount(s);
  return every >= static_cast<double>(steps) ? steps : std::max(1L, static_cast<long>(every));
}

FleetController::Settings ControllerSettings(const Scene& scene, const RunSettings& run) {
  FleetController::Settings s;
  s.velocity_law = run.law == ControlLaw::kVelocity;
  if (s.velocity_law && !scene.velocity_gains()) {
    throw SceneError(scene.path() + ": custom numeric 'flotilla/velocity_gains': missing (k k_P k_I gamma), needed by law 'velocity'");
  }
  if (!s.velocity_law && !scene.no_velocity_gains()) {
    throw SceneError(scene.path() + ": custom numeric 'flotilla/no_velocity_gains': missing (k1 k2 k3 gamma), needed by law 'no-velocity'");
  }
  if (scene.velocity_gains()) {
    const VelocityLawGains& g = *scene.velocity_gains();
    s.velocity_gains = {g.k, g.k_P, g.k_I, run.gamma.value_or(g.gamma)};
  }
  if (scene.no_velocity_gains()) {
    const NoVelocityLawGains& g = *scene.no_velocity_gains();
    s.no_velocity_gains = {g.k1, g.k2, g.k3, run.gamma.value_or(g.gamma)};
  }
  const VelocityLawGains& lg = scene.leader_gains();
  s.leader_gains = {lg.k, lg.k_P, lg.k_I, lg.gamma};
  s.leaders = scene.leader_motion() == LeaderMotion::kPrescribed ? FleetController::LeaderMode::kPrescribed
                                                                 : FleetController::LeaderMode::kVessel;
  s.boundary_layer = run.boundary_layer;
  s.v0 = scene.v0();
  return s;
}

namespace internal {
namespace {
// control callbacks are process-wide: dispatch by model (each simulation owns its models)
ModelRegistry<ControlTarget>& GetControlRegistry() {
  static ModelRegistry<ControlTarget> registry;
  return registry;
}
std::once_flag g_control_once;
mjfGeneric g_previous_control = nullptr;

void ControlCallback(const mjModel* m, mjData* d) {
  if (ControlTarget* target = GetControlRegistry().Find(m)) target->Control(m, d);
  else if (g_previous_control) g_previous_control(m, d);
}

}  // namespace

void RegisterControl(const mjModel* m, ControlTarget* target) {
  std::call_once(g_control_once, [] {
    g_previous_control = mjcb_control;
    mjcb_control = ControlCallback;
  });
  GetControlRegistry().Add(m, target);
}

void UnregisterControl(const mjModel* m) { GetControlRegistry().Remove(m); }

void CheckCallbacks() {
  if (mjcb_control != ControlCallback) {
    throw std::runtime_error("MuJoCo's control callback (mjcb_control) was replaced after the simulation was built: "
                             "the controllers would no longer act");
  }
  if (!HydrodynamicsCallbackInstalled()) {
    throw std::runtime_error("MuJoCo's passive callback (mjcb_passive) was replaced after the simulation was built: "
                             "the hydrodynamics would no longer act");
  }
}

}  // namespace internal

namespace {
using internal::ControlTarget;
using internal::FleetSimulation;

//---------------------------------------------------------------------------------------------
// MuJoCo back end, one model

class MujocoSimulation final : public FleetSimulation, public ControlTarget {
 public:
  MujocoSimulation(const Scene& scene, const RunSettings& settings)
      : FleetSimulation(scene, settings), model_(mj_copyModel(nullptr, scene.model())) {
    model_->opt.timestep = settings.timestep;
    model_->opt.integrator = settings.euler ? mjINT_EULER : mjINT_RK4;
    HydrodynamicsOptions options;
    options.disturbances = settings.disturbances;
    options.named_hulls = &scene.named_hulls();  // the copy keeps no class names
    if (scene.leader_motion() == LeaderMotion::kPrescribed) {
      for (int a : scene.formation().leaders()) options.kinematic_bodies.insert(scene.agents()[a].name);
    }
    hydro_ = std::make_unique<Hydrodynamics>(model_.get(), options);
    BindMotors();
    data_ = mj_makeData(model_.get());
    for (size_t a = 0; a < scene.agents().size(); ++a) {
      SetVesselKinematics(model_.get(), data_, hydro_->vessels()[a], scene.agents()[a].initial);
    }
    stage_count_ = settings.euler ? 1 : 4;
    for (auto& k : k_) k = Eigen::VectorXd::Zero(controller_.state_size());
    z_stage_ = z_;
    warnings_at_start_ = InstabilityWarnings();
    internal::RegisterControl(model_.get(), this);
  }

  ~MujocoSimulation() override {
    internal::UnregisterControl(model_.get());
    mj_deleteData(data_);
    hydro_.reset();
  }

  double time() const override { return data_->time; }

  void Step() override {
    const double h = model_->opt.timestep;
    internal::CheckCallbacks();
    stage_ = 0;
    mj_step(model_.get(), data_);
    const int stages = stage_;
    stage_ = -1;
    if (InstabilityWarnings() != warnings_at_start_) {
      throw DivergenceError("diverged at t = " + Num(data_->time) + " s: MuJoCo reported a non-finite or huge value" +
                            Culprit(stage_inputs_, 0, static_cast<int>(stage_inputs_.size())) +
                            " (MuJoCo resets the state then)");
    }
    if (stages != stage_count_) {
      throw std::logic_error("control callback ran " + std::to_string(stages) + " times in one step, expected " +
                             std::to_string(stage_count_));
    }
    // combine the stage derivatives exactly as MuJoCo combines the plant's
    if (stage_count_ == 4) {
      z_ += h / 6 * (k_[0] + 2 * k_[1] + 2 * k_[2] + k_[3]);
    } else {
      z_ += h * k_[0];
    }
    UpdateMotion(&motion_);
    CheckFinite(motion_, data_->time);
  }

  // MuJoCo's control stage: the controllers act on the motors
  void Control(const mjModel*, mjData* d) override {
    const double h = model_->opt.timestep;
    const double* z = z_.data();
    if (stage_ > 0) {
      // RK4 stage states: z0 + h a_i k_{i-1}, a = (1/2, 1/2, 1)
      const double a = stage_ == 3 ? h : h / 2;
      z_stage_ = z_ + a * k_[stage_ - 1];
      z = z_stage_.data();
    }
    UpdateMotion(&stage_motion_);
    double* z_dot = stage_ >= 0 && stage_ < 4 ? k_[stage_].data() : z_dot_scratch_.data();
    controller_.Evaluate(d->time, stage_motion_, z, &stage_inputs_, z_dot);
    for (size_t a = 0; a < stage_inputs_.size(); ++a) {
      d->ctrl[motor_F_[a]] = stage_inputs_[a].F;
      d->ctrl[motor_T_[a]] = stage_inputs_[a].T;
    }
    if (stage_ >= 0) ++stage_;
  }

 protected:
  void UpdateMotion(std::vector<AgentMotion>* motion) const override {
    motion->resize(hydro_->vessels().size());
    for (size_t a = 0; a < motion->size(); ++a) {
      const VesselBinding& v = hydro_->vessels()[a];
      const VesselKinematics k = GetVesselKinematics(model_.get(), data_, v);
      (*motion)[a] = MotionOf(k.x, k.y, k.psi, k.u, k.v, k.r, v.hull.l);
    }
  }

 private:
  // MuJoCo's own divergence warnings; it resets the data when it raises them
  int InstabilityWarnings() const {
    return data_->warning[mjWARN_BADQPOS].number + data_->warning[mjWARN_BADQVEL].number +
           data_->warning[mjWARN_BADQACC].number + data_->warning[mjWARN_BADCTRL].number;
  }

  // the motors the scene loader found and checked
  void BindMotors() {
    for (size_t a = 0; a < hydro_->vessels().size(); ++a) {
      motor_F_.push_back(scene_.motor_F(a));
      motor_T_.push_back(scene_.motor_T(a));
    }
    stage_inputs_.resize(hydro_->vessels().size());
  }

  struct ModelDeleter {
    void operator()(mjModel* m) const { mj_deleteModel(m); }
  };
  std::unique_ptr<mjModel, ModelDeleter> model_;
  std::unique_ptr<Hydrodynamics> hydro_;
  mjData* data_ = nullptr;
  std::vector<int> motor_F_, motor_T_;
  int stage_ = -1;  // RK4 stage being evaluated inside Step(), -1 outside
  int stage_count_ = 4;
  std::array<Eigen::VectorXd, 4> k_;
  Eigen::VectorXd z_stage_;
  std::vector<AgentMotion> stage_motion_;
  std::vector<ControlInput> stage_inputs_;
  int warnings_at_start_ = 0;
};

//---------------------------------------------------------------------------------------------
// analytic back end

class AnalyticSimulation final : public FleetSimulation {
 public:
  AnalyticSimulation(const Scene& scene, const RunSettings& settings) : FleetSimulation(scene, settings) {
    const size_t n = scene.agents().size();
    for (size_t a = 0; a < n; ++a) {
      const Disturbance w = settings.disturbances ? scene.vessels()[a].disturbance : Disturbance{};
      vessels_.emplace_back(scene.vessels()[a].hull, w);
      const Role role = scene.agents()[a].role;
      kinematic_.push_back(role == Role::kLeader && scene.leader_motion() == LeaderMotion::kPrescribed);
    }
    x_.resize(static_cast<Eigen::Index>(6 * n) + controller_.state_size());
    for (size_t a = 0; a < n; ++a) {
      const VesselKinematics& k = scene.agents()[a].initial;
      x_.segment<6>(6 * a) << k.x, k.y, k.psi, k.u, k.v, k.r;
    }
    x_.tail(controller_.state_size()) = z_;
    stage_inputs_.resize(n);
    stage_motion_.resize(n);
  }

  double time() const override { return t_; }

  void Step() override {
    const double h = settings_.timestep;
    std::function<Eigen::VectorXd(double, const Eigen::VectorXd&)> f =
        [this](double t, const Eigen::VectorXd& x) { return Derivative(t, x); };
    x_ = Rk4Step(f, t_, x_, h);
    ++steps_;
    t_ = static_cast<double>(steps_) * h;
    z_ = x_.tail(controller_.state_size());
    UpdateMotion(&motion_);
    CheckFinite(motion_, t_);
  }

 protected:
  void UpdateMotion(std::vector<AgentMotion>* motion) const override { MotionFrom(x_, motion); }

 private:
  void MotionFrom(const Eigen::VectorXd& x, std::vector<AgentMotion>* motion) const {
    motion->resize(vessels_.size());
    for (size_t a = 0; a < vessels_.size(); ++a) {
      const auto s = x.segment<6>(6 * a);
      (*motion)[a] = MotionOf(s[0], s[1], s[2], s[3], s[4], s[5], hulls_[a].l);
    }
  }

  Eigen::VectorXd Derivative(double t, const Eigen::VectorXd& x) const {
    const size_t n = vessels_.size();
    Eigen::VectorXd dx(x.size());
    MotionFrom(x, &stage_motion_);
    const Eigen::VectorXd z = x.tail(controller_.state_size());
    Eigen::VectorXd z_dot(controller_.state_size());
    controller_.Evaluate(t, stage_motion_, z.data(), &stage_inputs_, z_dot.data());
    for (size_t a = 0; a < n; ++a) {
      const VesselState s = x.segment<6>(6 * a);
      if (kinematic_[a]) {
        // prescribed leader: constant body velocity, no forces
        dx.segment<6>(6 * a) << std::cos(s[2]) * s[3] - std::sin(s[2]) * s[4], std::sin(s[2]) * s[3] + std::cos(s[2]) * s[4],
            s[5], 0, 0, 0;
      } else {
        dx.segment<6>(6 * a) = vessels_[a].Derivative(t, s, stage_inputs_[a].F, stage_inputs_[a].T);
      }
    }
    dx.tail(controller_.state_size()) = z_dot;
    return dx;
  }

  std::vector<AnalyticVessel> vessels_;
  std::vector<bool> kinematic_;
  Eigen::VectorXd x_;
  double t_ = 0;
  long steps_ = 0;
  mutable std::vector<AgentMotion> stage_motion_;
  mutable std::vector<ControlInput> stage_inputs_;
};

}  // namespace

std::unique_ptr<Simulation> MakeMujocoSimulation(const Scene& scene, const RunSettings& settings) {
  return std::make_unique<MujocoSimulation>(scene, settings);
}

std::unique_ptr<Simulation> MakeSimulation(const Scene& scene, const RunSettings& settings) {
  return settings.engine == RunSettings::Engine::kSingleModel ? MakeMujocoSimulation(scene, settings)
                                                             : MakeShardedSimulation(scene, settings);
}

std::unique_ptr<Simulation> MakeAnalyticSimulation(const Scene& scene, const RunSettings& settings) {
  return std::make_unique<AnalyticSimulation>(scene, settings);
}

}  // namespace flotilla
