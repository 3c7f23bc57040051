// A scene: one MJCF file that MuJoCo's own tools load, holding the vessels (bodies of the types in
// models/) and, in <custom>, the formation and the run's settings. The format is documented in
// the README ("Scene files"). Loading validates everything once and fails with a SceneError
// that names the file, the element and the value.
#ifndef FLOTILLA_SCENE_H_
#define FLOTILLA_SCENE_H_

#include <mujoco/mujoco.h>

#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "flotilla/controllers.h"
#include "flotilla/current.h"
#include "flotilla/footprint.h"
#include "flotilla/waves.h"
#include "flotilla/formation.h"
#include "flotilla/hydrodynamics.h"

namespace flotilla {

class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Role { kLeader, kFollower };

const char* ToString(Role role);
const char* ToString(LeaderMotion motion);

struct Agent {
  std::string name;
  Role role = Role::kFollower;
  VesselState initial{};     // pose and body-frame velocity at t = 0
  Vec2 theta0 = Vec2::Zero();     // law 1 integral state ϑ(0)
  Vec2 upsilon0 = Vec2::Zero();   // law 2 auxiliary states Υ(0), η(0)
  Vec2 eta0 = Vec2::Zero();
};

// A scene setting given in place of the file's (what a study varies): a custom numeric's
// numbers, or a custom text's text, under the element's name.
struct CustomValue {
  bool text = false;
  std::vector<double> numbers;
  std::string data;
};
using CustomValues = std::map<std::string, CustomValue>;

struct ModelDelete {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};

// What loading a scene may do beyond reading files. A scene's flotilla/law_library is native
// code: it is loaded only when the user allows it here (a library the process has loaded already,
// by --law-library or load_law_library, is used either way).
struct LoadOptions {
  bool allow_scene_libraries = false;
};

class Scene {
 public:
  static Scene Load(const std::string& path);
  // the file with these custom elements in place of its own (or added), validated as if the file
  // said so; messages name the file and the element. Elements that an included file defines
  // cannot be given (MuJoCo refuses the repeated name).
  static Scene Load(const std::string& path, const CustomValues& overrides);
  static Scene Load(const std::string& path, const CustomValues& overrides, const LoadOptions& options);
  // MJCF text as if it were the file `path`, which need not exist: includes, assets and law
  // libraries resolve from path's directory and messages name path. MuJoCo compiles it from its
  // virtual file system, as MuJoCo's own tests load a model from a string.
  static Scene LoadFromString(const std::string& xml, const std::string& path, const CustomValues& overrides = {},
                              const LoadOptions& options = {});

  const std::string& path() const { return path_; }
  // FNV-1a of the bytes loaded (the file's as read, or LoadFromString's text; before any values
  // given for it), 16 hex digits: which version of a scene a run or a checkpoint came from
  const std::string& fnv1a64() const { return fnv1a64_; }
  // The whole fleet as one MuJoCo model (the single-model engine and videos use it). A scene of
  // more than kSplitAbove vessels is loaded in parts (see split.h) and compiles this on first
  // use, or throws SceneError when its mjData would not fit (MuJoCo 2.2.2's dense actuator
  // matrix). Thread-safe.
  mjModel* model() const;
  // vessel a's body and its motors "<name>/F" and "<name>/T" in model()
  int model_body(size_t a) const;
  int motor_F(size_t a) const;
  int motor_T(size_t a) const;
  // the compiled models that hold the vessels (one, model() itself, unless the scene is split),
  // and the one that holds vessel a: vessels()[a]'s ids index it
  std::vector<const mjModel*> parts() const;
  const mjModel* part_model(size_t a) const { return parts_[static_cast<size_t>(vessel_part_[a])].get(); }
  bool split() const { return parts_.size() > 1; }
  const mjOption& option() const { return parts_.front()->opt; }
  static constexpr int kSplitAbove = 512;   // top-level bodies; fewer: one model as before
  static constexpr int kBodiesPerPart = 64;  // MuJoCo's quadratic costs stay small in each
  // agents in body order; agent a is vessels()[a] and vertex a of formation()
  const std::vector<VesselBinding>& vessels() const { return vessels_; }
  // body name -> its hull, for the vessels whose type gives it by name (custom numerics
  // "flotilla/hull/<type>/..."): what HydrodynamicsOptions::named_hulls needs on a copy of model()
  const std::map<std::string, NamedHull>& named_hulls() const { return named_hulls_; }
  const std::vector<Agent>& agents() const { return agents_; }
  // vessel a's hull as the plane cuts it (HullFootprint of its hull geom), in its body's frame
  const Footprint& footprint(size_t a) const { return footprints_[a]; }
  const std::vector<Footprint>& footprints() const { return footprints_; }
  // the geoms flotilla/obstacles names, as the plane cuts them, in the world's frame
  struct Obstacle {
    std::string name;
    Footprint footprint;
  };
  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  // the hull vessel a's controller assumes: vessels()[a].hull unless <vessel>/nominal_hull,
  // <vessel>/hull_error or (for followers) flotilla/hull_error say otherwise (model mismatch)
  const std::vector<HullParameters>& nominal_hulls() const { return nominal_hulls_; }
  // each vessel's actuators (flotilla/actuators/<p>, flotilla/actuators/<type>/<p>,
  // <vessel>/actuators/<p>, the nearer first); none unless a scene gives any
  const std::vector<ActuatorLimits>& actuators() const { return actuators_; }
  // digital followers and their sensors (flotilla/control_rate, flotilla/sensor_noise, flotilla/sensor_bias)
  const Sensing& sensing() const { return sensing_; }
  bool has_actuators() const { return has_actuators_; }
  const Formation& formation() const { return *formation_; }
  // the rank test and L_ff's spectrum, as computed once at load; a large fleet's smallest
  // eigenvalue of L_ff is estimated on first use (Formation::Rigidity). Thread-safe.
  const RigidityReport& rigidity() const;
  int AgentIndex(const std::string& name) const;  // -1 when absent

  Vec2 v0() const { return v0_; }  // zero unless the leaders' path is the constant velocity
  // how the leaders' references move (flotilla/leader_path ...), about their centroid at t = 0
  const std::shared_ptr<const LeaderTrajectory>& trajectory() const { return trajectory_; }
  // leaders that move on their own (flotilla/leader_group/<name>: their names, .../<name>/v0: vx
  // vy), each group at its own constant velocity, so that formations cross; the other leaders
  // follow trajectory(). A part of the formation (Formation::PartOf) has leaders of one group.
  struct LeaderGroup {
    std::string name;
    Vec2 v0 = Vec2::Zero();
    std::vector<int> leaders;
  };
  const std::vector<LeaderGroup>& leader_groups() const { return leader_groups_; }
  // per agent: the trajectory a leader's reference follows (its group's, else trajectory()),
  // null for a follower
  const std::vector<std::shared_ptr<const LeaderTrajectory>>& leader_trajectories() const { return leader_trajectories_; }
  LeaderMotion leader_motion() const { return leader_motion_; }
  // the scene's law (flotilla/law, a registered law's name) and the gains it gives for each law
  const std::string& law() const { return law_; }
  const LawGains* gains(const std::string& law) const {
    auto it = gains_.find(law);
    return it == gains_.end() ? nullptr : &it->second;
  }
  VelocityLaw::Gains leader_gains() const { return leader_gains_; }
  double boundary_layer() const { return boundary_layer_; }  // 0: the paper's sgn
  // the sea: the current (flotilla/current, flotilla/current_variation), none when absent
  const std::optional<FlowSpec>& current() const { return current_; }
  // the wind (flotilla/wind, flotilla/wind_gusts): the air's flow, none when absent
  const std::optional<FlowSpec>& wind() const { return wind_; }
  // the waves (flotilla/waves, flotilla/wave_harmonics): none when absent
  const std::optional<WaveSpec>& waves() const { return waves_; }
  uint64_t seed() const { return seed_; }  // of every random part of the environment (flotilla/seed)
  double duration() const { return duration_; }
  // metrics: when the settled RMS error starts (default half the run) and the settle thresholds (m)
  const std::optional<double>& settling_time() const { return settling_time_; }
  const std::vector<double>& settle_thresholds() const { return settle_thresholds_; }
  double timestep() const { return option().timestep; }
  double sample_period() const { return sample_period_.value_or(0.01); }
  bool sample_period_given() const { return sample_period_.has_value(); }
  // how often hull contacts are looked for (flotilla/collision_check: every step, the default, or
  // every sample), and the near-miss band (flotilla/near_miss, m; 0: none)
  enum class CollisionCheck { kStep, kSample };
  CollisionCheck collision_check() const { return collision_check_; }
  // what a contact does (flotilla/on_collision): recorded (the default), or it ends the run as
  // collided, naming the pair and the time
  enum class OnCollision { kRecord, kStop };
  OnCollision on_collision() const { return on_collision_; }
  double near_miss() const { return near_miss_; }
  // the safety filter between each law and its actuators (flotilla/safety, a registered filter;
  // empty: none) and its parameters: flotilla/safety_distance (m between footprints),
  // flotilla/safety_range (m between safety points; default the largest margin plus 5 m),
  // flotilla/safety_rate (1/s) and flotilla/safety_point (in (0, 1]: where on the hull it is
  // sensed, SafetyPoint)
  struct Safety {
    std::string filter;
    double distance = 0, range = 0, rate = 2, point = 0.5;
  };
  const Safety& safety() const { return safety_; }

  // hand points h = p + l [cos ψ, sin ψ] at t = 0 (2n), and the desired configuration then
  Eigen::VectorXd InitialHandPoints() const;
  Eigen::VectorXd DesiredAtStart() const;

 private:
  struct Loader;  // Load's stages (scene.cc)
  Scene() = default;
  static Scene FromText(const std::string& path, const std::string& text, bool on_disk, const CustomValues& overrides,
                        const LoadOptions& options);
  std::string path_, fnv1a64_;
  struct WholeModel;
  std::vector<std::unique_ptr<mjModel, ModelDelete>> parts_;
  std::vector<int> vessel_part_;         // vessel -> its part
  std::shared_ptr<WholeModel> whole_;    // model(): parts_[0], or compiled on first use
  std::vector<VesselBinding> vessels_;
  std::map<std::string, NamedHull> named_hulls_;
  std::vector<Agent> agents_;
  std::vector<Footprint> footprints_;
  std::vector<Obstacle> obstacles_;
  std::vector<HullParameters> nominal_hulls_;
  std::vector<ActuatorLimits> actuators_;
  Sensing sensing_;
  bool has_actuators_ = false;
  std::unique_ptr<Formation> formation_;
  RigidityReport rigidity_;  // without the estimate
  struct Spectrum;
  std::shared_ptr<Spectrum> spectrum_;  // rigidity() with it
  Vec2 v0_ = Vec2::Zero();
  std::shared_ptr<const LeaderTrajectory> trajectory_;
  std::vector<LeaderGroup> leader_groups_;
  std::vector<std::shared_ptr<const LeaderTrajectory>> leader_trajectories_;
  LeaderMotion leader_motion_ = LeaderMotion::kPrescribed;
  std::string law_ = "velocity";
  std::map<std::string, LawGains> gains_;  // by law
  VelocityLaw::Gains leader_gains_{};
  double boundary_layer_ = 0;
  std::optional<FlowSpec> current_, wind_;
  std::optional<WaveSpec> waves_;
  uint64_t seed_ = 1;
  double duration_ = 40;
  std::optional<double> settling_time_;
  std::vector<double> settle_thresholds_ = {0.1, 0.01};
  std::optional<double> sample_period_;
  CollisionCheck collision_check_ = CollisionCheck::kStep;
  OnCollision on_collision_ = OnCollision::kRecord;
  double near_miss_ = 0;
  Safety safety_;
};

// Vessel names: 1 to limits::kMaxNameLength characters, letters, digits, '_', '-' and '.'; they
// become CSV fields, JSON strings and parts of MJCF names. Returns what is wrong, or "".
std::string NameProblem(const std::string& name);

// The hulls a model file gives by name (custom numerics "flotilla/hull/<type>/<parameter>" for
// the bodies whose hull geom is of class <type>), for HydrodynamicsOptions::named_hulls when m,
// compiled from path, is used without Scene::Load. Throws SceneError naming the file, the
// element and the value.
std::map<std::string, NamedHull> ReadNamedHulls(const std::string& path, const mjModel* m);

// The edits that turn a into b (Levenshtein), for "did you mean" in messages.
size_t EditDistance(const std::string& a, const std::string& b);

// The footprint of geom `geom` of m in its body's frame: a box or an ellipsoid with one axis
// vertical is a rectangle or an ellipse, a vertical cylinder or capsule and a sphere a circle, a
// lying cylinder a rectangle and a lying capsule a stadium. Throws std::invalid_argument with
// the reason for any other geom (tilted, a plane, a height field, a mesh).
Footprint HullFootprint(const mjModel* m, int geom);
// An obstacle geom's footprint in the world's frame: HullFootprint's shapes, and a convex mesh
// (any pose) as its outline's convex hull; throws std::invalid_argument naming what it refuses
// (a mesh that is not convex among them).
Footprint ObstacleFootprint(const mjModel* m, int geom);

// Hand point of a vessel pose.
Vec2 HandPoint(const VesselState& k, double l);

}  // namespace flotilla

#endif  // FLOTILLA_SCENE_H_
