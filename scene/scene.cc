#include "flotilla/scene.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "flotilla/limits.h"
#include "mjcf_facts.h"

namespace flotilla {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::string Join(const std::vector<double>& values) {
  std::ostringstream out;
  for (size_t i = 0; i < values.size(); ++i) out << (i ? " " : "") << values[i];
  return out.str();
}

// reads the <custom> section with messages that name the file and the element
class CustomReader {
 public:
  CustomReader(const std::string& path, const mjModel* m) : path_(path), m_(m) {}

  [[noreturn]] void Fail(const std::string& element, const std::string& what) const {
    throw SceneError(path_ + ": " + element + ": " + what);
  }

  bool HasNumeric(const std::string& name) const { return mj_name2id(m_, mjOBJ_NUMERIC, name.c_str()) >= 0; }

  // numeric `name` with exactly `count` finite values; nullopt when absent
  std::optional<std::vector<double>> Numeric(const std::string& name, int count,
                                             const std::string& meaning) const {
    const int id = mj_name2id(m_, mjOBJ_NUMERIC, name.c_str());
    if (id < 0) return std::nullopt;
    const int size = m_->numeric_size[id];
    std::vector<double> values(m_->numeric_data + m_->numeric_adr[id],
                               m_->numeric_data + m_->numeric_adr[id] + size);
    const std::string element = "custom numeric '" + name + "'";
    if (size != count) {
      Fail(element, "data=\"" + Join(values) + "\" has " + std::to_string(size) + " numbers, needs " +
                        std::to_string(count) + " (" + meaning + ")");
    }
    for (double v : values) {
      if (!std::isfinite(v)) Fail(element, "data=\"" + Join(values) + "\" holds a value that is not a finite number");
      if (std::fabs(v) > limits::kMaxMagnitude) {
        Fail(element, "data=\"" + Join(values) + "\" holds " + Join({v}) + ", out of range (|value| <= " +
                          Join({limits::kMaxMagnitude}) + ")");
      }
    }
    return values;
  }

  std::vector<double> RequiredNumeric(const std::string& name, int count, const std::string& meaning) const {
    auto values = Numeric(name, count, meaning);
    if (!values) Fail("custom numeric '" + name + "'", "missing (" + meaning + ")");
    return *values;
  }

  std::optional<std::string> Text(const std::string& name) const {
    const int id = mj_name2id(m_, mjOBJ_TEXT, name.c_str());
    if (id < 0) return std::nullopt;
    return std::string(m_->text_data + m_->text_adr[id]);
  }

 private:
  std::string path_;
  const mjModel* m_;
};

// why a named body is not a vessel, for messages that would otherwise say "no such vessel"
std::string NotAVessel(const mjModel* m, const std::string& name) {
  const int b = mj_name2id(m, mjOBJ_BODY, name.c_str());
  if (b < 0) return "'" + name + "' is not a vessel of this scene (no body has that name)";
  std::ostringstream out;
  out << "body '" << name << "' is not a vessel: a vessel's joints are slide (axis 1 0 0), slide (0 1 0) and hinge "
      << "(0 0 1), in this order; it has";
  if (m->body_jntnum[b] == 0) out << " none";
  static const char* kTypes[4] = {"free", "ball", "slide", "hinge"};
  for (int j = m->body_jntadr[b]; j < m->body_jntadr[b] + m->body_jntnum[b]; ++j) {
    const mjtNum* axis = m->jnt_axis + 3 * j;
    out << (j > m->body_jntadr[b] ? ", " : " ") << kTypes[m->jnt_type[j]] << " (" << axis[0] << " " << axis[1] << " "
        << axis[2] << ")";
  }
  return out.str();
}

std::string Num(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

std::vector<std::string> Words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

}  // namespace

const char* ToString(Role role) { return role == Role::kLeader ? "leader" : "follower"; }
const char* ToString(LeaderMotion motion) {
  return motion == LeaderMotion::kPrescribed ? "prescribed" : "vessel";
}
const char* ToString(ControlLaw law) { return law == ControlLaw::kVelocity ? "velocity" : "no-velocity"; }
std::optional<ControlLaw> ParseControlLaw(const std::string& text) {
  if (text == "velocity") return ControlLaw::kVelocity;
  if (text == "no-velocity") return ControlLaw::kNoVelocity;
  return std::nullopt;
}

std::string NameProblem(const std::string& name) {
  if (name.empty()) return "is empty";
  if (name.size() > static_cast<size_t>(limits::kMaxNameLength)) {
    return "is " + std::to_string(name.size()) + " characters long; at most " + std::to_string(limits::kMaxNameLength) +
           " are allowed";
  }
  for (unsigned char c : name) {
    if (!std::isalnum(c) || c > 127) {
      if (c == '_' || c == '-' || c == '.') continue;
      char hex[8];
      std::snprintf(hex, sizeof(hex), "0x%02x", c);
      return std::string("holds the character ") + (c >= 32 && c < 127 ? "'" + std::string(1, static_cast<char>(c)) + "'" : hex) +
             "; names use letters, digits, '_', '-' and '.' only";
    }
  }
  return {};
}

Vec2 HandPoint(const VesselKinematics& k, double l) {
  return Vec2(k.x + l * std::cos(k.psi), k.y + l * std::sin(k.psi));
}

int Scene::AgentIndex(const std::string& name) const {
  for (size_t a = 0; a < agents_.size(); ++a) {
    if (agents_[a].name == name) return static_cast<int>(a);
  }
  return -1;
}

Eigen::VectorXd Scene::InitialHandPoints() const {
  Eigen::VectorXd h(2 * agents_.size());
  for (size_t a = 0; a < agents_.size(); ++a) h.segment<2>(2 * a) = HandPoint(agents_[a].initial, vessels_[a].hull.l);
  return h;
}

Eigen::VectorXd Scene::DesiredAtStart() const { return formation_->DesiredConfiguration(InitialHandPoints()); }

Scene Scene::Load(const std::string& path) {
  Scene scene;
  scene.path_ = path;

  // the file itself: MuJoCo's parser and compiler
  struct stat st;
  if (stat(path.c_str(), &st) != 0) {
    throw SceneError(path + ": " + (errno == ENOENT ? std::string("no such scene file") : "cannot read the scene file: " + std::string(std::strerror(errno))));
  }
  if (S_ISDIR(st.st_mode)) throw SceneError(path + ": is a directory, not a scene file");
  if (!S_ISREG(st.st_mode)) throw SceneError(path + ": is not a regular file (a device, FIFO or socket); a scene is an MJCF file");
  if (access(path.c_str(), R_OK) != 0) throw SceneError(path + ": cannot read the scene file: " + std::string(std::strerror(errno)));
  char message[1024] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, message, sizeof(message));
  if (!m) throw SceneError(path + ": not a loadable MJCF model: " + message);
  scene.model_.reset(m);
  CustomReader custom(path, m);
  // what MuJoCo compiles silently: a NaN becomes 0, missing user values zeros
  const internal::MjcfFacts facts = internal::ReadMjcfFacts(path);
  if (!facts.non_finite.empty()) custom.Fail(facts.non_finite, "holds a value that is not a finite number");

  // vessels and their hydrodynamic parameters (the plugin's own checks)
  try {
    HydrodynamicsOptions options;
    options.geom_user_counts = &facts.geom_user_counts;
    scene.vessels_ = FindVessels(m, options);
  } catch (const std::runtime_error& e) {
    throw SceneError(path + ": " + e.what());
  }
  if (scene.vessels_.size() < 3) {
    custom.Fail("worldbody", "has " + std::to_string(scene.vessels_.size()) +
                                 " vessels; a formation needs at least 3 (2 leaders and a follower)");
  }
  std::map<std::string, int> index;
  for (size_t a = 0; a < scene.vessels_.size(); ++a) {
    const std::string& name = scene.vessels_[a].name;
    const std::string problem = NameProblem(name);
    if (!problem.empty()) {
      // the name itself may be what cannot be printed
      custom.Fail("body " + std::to_string(scene.vessels_[a].body), "vessel name " + problem);
    }
    index[name] = static_cast<int>(a);
  }

  // roles
  const auto leader_text = custom.Text("flotilla/leaders");
  if (!leader_text) custom.Fail("custom text 'flotilla/leaders'", "missing (names of the leader vessels)");
  std::vector<int> leaders;
  for (const std::string& name : Words(*leader_text)) {
    auto it = index.find(name);
    if (it == index.end()) custom.Fail("custom text 'flotilla/leaders'", NotAVessel(m, name));
    if (std::find(leaders.begin(), leaders.end(), it->second) != leaders.end()) {
      custom.Fail("custom text 'flotilla/leaders'", "names '" + name + "' twice");
    }
    leaders.push_back(it->second);
  }
  if (leaders.size() < 2) {
    custom.Fail("custom text 'flotilla/leaders'", "data=\"" + *leader_text + "\" names " +
                                                      std::to_string(leaders.size()) + " leader(s); at least 2 are needed");
  }
  if (leaders.size() == scene.vessels_.size()) {
    custom.Fail("custom text 'flotilla/leaders'", "names every vessel a leader; a formation needs at least one follower");
  }

  // settings of the run
  const auto v0 = custom.RequiredNumeric("flotilla/v0", 2, "the leaders' common velocity vx vy in m/s");
  scene.v0_ = Vec2(v0[0], v0[1]);
  if (scene.v0_.cwiseAbs().maxCoeff() >= limits::kMaxSpeed) {
    custom.Fail("custom numeric 'flotilla/v0'", "data=\"" + Join(v0) + "\" is too fast (|vx|, |vy| < " + Num(limits::kMaxSpeed) + " m/s)");
  }
  if (auto motion = custom.Text("flotilla/leader_motion")) {
    if (*motion == "prescribed") scene.leader_motion_ = LeaderMotion::kPrescribed;
    else if (*motion == "vessel") scene.leader_motion_ = LeaderMotion::kVessel;
    else custom.Fail("custom text 'flotilla/leader_motion'", "'" + *motion + "' is neither 'prescribed' nor 'vessel'");
  }
  if (auto law = custom.Text("flotilla/law")) {
    auto parsed = ParseControlLaw(*law);
    if (!parsed) custom.Fail("custom text 'flotilla/law'", "'" + *law + "' is neither 'velocity' nor 'no-velocity'");
    scene.law_ = *parsed;
  }
  auto positive = [&](const std::string& name, const std::vector<double>& values, const char* const* names) {
    for (size_t i = 0; i < values.size(); ++i) {
      if (values[i] < 0 || (values[i] == 0 && std::string(names[i]) != "gamma")) {
        custom.Fail("custom numeric '" + name + "'", std::string(names[i]) + " = " + std::to_string(values[i]) +
                                                         " must be > 0" + (std::string(names[i]) == "gamma" ? " or 0" : ""));
      }
    }
  };
  static const char* kVelocityNames[4] = {"k", "k_P", "k_I", "gamma"};
  static const char* kNoVelocityNames[4] = {"k1", "k2", "k3", "gamma"};
  if (auto g = custom.Numeric("flotilla/velocity_gains", 4, "k k_P k_I gamma")) {
    positive("flotilla/velocity_gains", *g, kVelocityNames);
    scene.velocity_gains_ = VelocityLawGains{(*g)[0], (*g)[1], (*g)[2], (*g)[3]};
  }
  if (auto g = custom.Numeric("flotilla/no_velocity_gains", 4, "k1 k2 k3 gamma")) {
    positive("flotilla/no_velocity_gains", *g, kNoVelocityNames);
    scene.no_velocity_gains_ = NoVelocityLawGains{(*g)[0], (*g)[1], (*g)[2], (*g)[3]};
  }
  if (scene.law_ == ControlLaw::kVelocity && !scene.velocity_gains_) {
    custom.Fail("custom numeric 'flotilla/velocity_gains'", "missing (k k_P k_I gamma), needed by law 'velocity'");
  }
  if (scene.law_ == ControlLaw::kNoVelocity && !scene.no_velocity_gains_) {
    custom.Fail("custom numeric 'flotilla/no_velocity_gains'", "missing (k1 k2 k3 gamma), needed by law 'no-velocity'");
  }
  if (auto g = custom.Numeric("flotilla/leader_gains", 4, "k k_P k_I gamma of the leaders' tracking controller")) {
    positive("flotilla/leader_gains", *g, kVelocityNames);
    scene.leader_gains_ = VelocityLawGains{(*g)[0], (*g)[1], (*g)[2], (*g)[3]};
  } else if (scene.leader_motion_ == LeaderMotion::kVessel) {
    custom.Fail("custom numeric 'flotilla/leader_gains'", "missing (k k_P k_I gamma), needed when leaders move as vessels");
  }
  if (auto eps = custom.Numeric("flotilla/boundary_layer", 1, "width of sat(x/eps); 0 for sgn")) {
    if ((*eps)[0] < 0) custom.Fail("custom numeric 'flotilla/boundary_layer'", "eps = " + std::to_string((*eps)[0]) + " must be >= 0");
    scene.boundary_layer_ = (*eps)[0];
  }
  if (auto T = custom.Numeric("flotilla/duration", 1, "seconds")) {
    if ((*T)[0] <= 0) custom.Fail("custom numeric 'flotilla/duration'", Num((*T)[0]) + " s must be > 0");
    scene.duration_ = (*T)[0];
  }
  const double dt = m->opt.timestep;
  if (!std::isfinite(dt) || dt < limits::kMinTimestep || dt > limits::kMaxTimestep) {
    custom.Fail("option timestep", Num(dt) + " s is outside [" + Num(limits::kMinTimestep) + ", " +
                                       Num(limits::kMaxTimestep) + "] s");
  }
  const double steps = std::round(scene.duration_ / dt);
  if (steps < 1) {
    custom.Fail("custom numeric 'flotilla/duration'", Num(scene.duration_) + " s is shorter than one time step (" + Num(dt) + " s)");
  }
  if (steps > limits::kMaxSteps) {
    custom.Fail("custom numeric 'flotilla/duration'", Num(scene.duration_) + " s at timestep " + Num(dt) + " s is " +
                                                          Num(steps) + " steps; at most " + Num(limits::kMaxSteps) + " are allowed");
  }
  if (auto s = custom.Numeric("flotilla/sample_period", 1, "seconds between CSV rows")) {
    if ((*s)[0] < dt * (1 - 1e-9)) {
      custom.Fail("custom numeric 'flotilla/sample_period'", Num((*s)[0]) + " s must be at least one time step (" + Num(dt) + " s)");
    }
    scene.sample_period_ = (*s)[0];
  }

  // agents: pose from the body, velocity and controller states from custom numerics
  const std::set<int> leader_set(leaders.begin(), leaders.end());
  mjData* d = mj_makeData(m);
  for (size_t a = 0; a < scene.vessels_.size(); ++a) {
    const VesselBinding& v = scene.vessels_[a];
    Agent agent;
    agent.name = v.name;
    agent.role = leader_set.count(static_cast<int>(a)) ? Role::kLeader : Role::kFollower;
    agent.initial = GetVesselKinematics(m, d, v);
    const auto velocity = custom.Numeric(v.name + "/initial_velocity", 3, "u v r in the body frame");
    const bool prescribed = agent.role == Role::kLeader && scene.leader_motion_ == LeaderMotion::kPrescribed;
    if (velocity && (std::fabs((*velocity)[0]) >= limits::kMaxSpeed || std::fabs((*velocity)[1]) >= limits::kMaxSpeed ||
                     std::fabs((*velocity)[2]) >= limits::kMaxYawRate)) {
      custom.Fail("custom numeric '" + v.name + "/initial_velocity'",
                  "data=\"" + Join(*velocity) + "\" is too fast (|u|, |v| < " + Num(limits::kMaxSpeed) + " m/s, |r| < " +
                      Num(limits::kMaxYawRate) + " rad/s)");
    }
    if (velocity && !prescribed) {
      agent.initial.u = (*velocity)[0];
      agent.initial.v = (*velocity)[1];
      agent.initial.r = (*velocity)[2];
    } else if (agent.role == Role::kLeader) {
      // leaders start on their reference (Assumption 2): hand point moving at v0, no turn
      const double c = std::cos(agent.initial.psi), s = std::sin(agent.initial.psi);
      agent.initial.u = c * scene.v0_.x() + s * scene.v0_.y();
      agent.initial.v = -s * scene.v0_.x() + c * scene.v0_.y();
      agent.initial.r = 0;
    }
    const std::string meaning = "x y";
    if (auto x = custom.Numeric(v.name + "/theta0", 2, meaning)) agent.theta0 = Vec2((*x)[0], (*x)[1]);
    if (auto x = custom.Numeric(v.name + "/upsilon0", 2, meaning)) agent.upsilon0 = Vec2((*x)[0], (*x)[1]);
    if (auto x = custom.Numeric(v.name + "/eta0", 2, meaning)) agent.eta0 = Vec2((*x)[0], (*x)[1]);
    scene.agents_.push_back(agent);
  }
  mj_deleteData(d);

  // triangles: tuples named flotilla/triangle..., three bodies each, angle in degrees as prm
  const int n = static_cast<int>(scene.vessels_.size());
  std::vector<Triangle> triangles;
  std::map<std::array<int, 3>, std::string> triangle_names;  // sorted vertices: one triangle each
  for (int t = 0; t < m->ntuple; ++t) {
    const char* raw_name = mj_id2name(m, mjOBJ_TUPLE, t);
    const std::string name = raw_name ? raw_name : "";
    if (name.rfind("flotilla/triangle", 0) != 0) continue;
    const std::string element = "custom tuple '" + name + "'";
    if (m->tuple_size[t] != 3) custom.Fail(element, "has " + std::to_string(m->tuple_size[t]) + " elements; a triangle has 3");
    int vertex[3];
    double prm[3];
    for (int e = 0; e < 3; ++e) {
      const int adr = m->tuple_adr[t] + e;
      const char* objname = mj_id2name(m, m->tuple_objtype[adr], m->tuple_objid[adr]);
      const std::string obj = objname ? objname : "?";
      if (m->tuple_objtype[adr] != mjOBJ_BODY) {
        custom.Fail(element, "element '" + obj + "' is not a body (objtype must be \"body\")");
      }
      if (!index.count(obj)) custom.Fail(element, NotAVessel(m, obj));
      vertex[e] = index[obj];
      prm[e] = m->tuple_objprm[adr];
    }
    Triangle tri;
    if (prm[0] == 0 && prm[1] == 0 && prm[2] == 0) {
      // nominal-shape form: angles measured on the given hand-point coordinates
      Eigen::VectorXd shape = Eigen::VectorXd::Zero(2 * n);
      for (int e = 0; e < 3; ++e) {
        const std::string key = scene.vessels_[vertex[e]].name;
        const auto xy = custom.Numeric("flotilla/shape/" + key, 2, "nominal hand point x y");
        if (!xy) custom.Fail(element, "gives no angles, and vessel '" + key + "' has no custom numeric 'flotilla/shape/" + key + "'");
        shape.segment<2>(2 * vertex[e]) = Vec2((*xy)[0], (*xy)[1]);
      }
      tri = TriangleFromShape(vertex[0], vertex[1], vertex[2], shape);
    } else {
      tri.i = vertex[0];
      tri.j = vertex[1];
      tri.k = vertex[2];
      tri.angle_i = prm[0] * kDeg;
      tri.angle_j = prm[1] * kDeg;
      tri.angle_k = prm[2] * kDeg;
    }
    tri.name = name;
    if (vertex[0] == vertex[1] || vertex[1] == vertex[2] || vertex[0] == vertex[2]) {
      custom.Fail(element, "names a vessel twice");
    }
    const std::string problem = TriangleProblem(tri);
    if (!problem.empty()) {
      std::ostringstream angles;
      angles << " (angles " << tri.angle_i / kDeg << ", " << tri.angle_j / kDeg << ", " << tri.angle_k / kDeg << " deg)";
      custom.Fail(element, problem + angles.str());
    }
    std::array<int, 3> key = {vertex[0], vertex[1], vertex[2]};
    std::sort(key.begin(), key.end());
    auto [seen, fresh] = triangle_names.emplace(key, name);
    if (!fresh) {
      custom.Fail(element, "repeats triangle '" + seen->second + "' (the same three vessels); each triangle is listed once");
    }
    triangles.push_back(tri);
  }
  if (triangles.empty()) custom.Fail("custom", "no tuple named 'flotilla/triangle...': the formation has no triangles");

  // every follower must be constrained
  std::vector<int> in_triangles(n, 0);
  for (const Triangle& tri : triangles) { in_triangles[tri.i]++; in_triangles[tri.j]++; in_triangles[tri.k]++; }
  for (int a = 0; a < n; ++a) {
    if (!leader_set.count(a) && in_triangles[a] == 0) {
      custom.Fail("body '" + scene.vessels_[a].name + "'", "is a follower in no triangle");
    }
  }

  scene.formation_ = std::make_unique<Formation>(n, leaders, triangles);
  scene.rigidity_ = scene.formation_->Rigidity();
  const RigidityReport& report = scene.rigidity_;
  if (!report.rigid || !report.lff_positive_definite) {
    std::ostringstream what;
    what << "the formation is not angle rigid: rank of R_A is " << report.rank << ", needs 2n - 4 = "
         << report.expected_rank;
    if (report.rigid) what << ", and L_ff is not positive definite (the leaders do not pin the followers)";
    custom.Fail("custom tuples 'flotilla/triangle...'", what.str());
  }

  // the angles must be able to hold together with the leaders' start (e.g. three leaders)
  const Eigen::VectorXd desired = scene.DesiredAtStart();
  const double scale = 1.0 + desired.cwiseAbs().maxCoeff();
  const double residual = (scene.formation_->RigidityMatrix() * desired).norm();
  if (residual > 1e-6 * scale) {
    std::ostringstream what;
    what << "the triangles' angles cannot all hold with the leaders where they start (residual |R_A h*| = "
         << residual << " m): a triangle's orientation or angles disagree with the others or with the leaders";
    custom.Fail("custom tuples 'flotilla/triangle...'", what.str());
  }
  return scene;
}

}  // namespace flotilla
