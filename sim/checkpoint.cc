#include "flotilla/checkpoint.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "flotilla/hash.h"
#include "flotilla/settings.h"

namespace flotilla {
namespace {

constexpr char kMagic[] = "FLOTILLA CHECKPOINT\n";  // 20 bytes, then the format number
constexpr uint32_t kFormat = 6;                     // raised with every change of the layout below
static_assert(sizeof(double) == 8 && std::numeric_limits<double>::is_iec559, "doubles are IEEE 754 binary64");

std::string Shortest(double x) {
  char text[32];
  return std::string(text, std::to_chars(text, text + sizeof(text), x).ptr);
}

class Writer {
 public:
  void U64(uint64_t x) {
    for (int i = 0; i < 8; ++i) out_ += static_cast<char>((x >> (8 * i)) & 0xff);
  }
  void I64(int64_t x) { U64(static_cast<uint64_t>(x)); }
  void F64(double x) {
    uint64_t bits;
    std::memcpy(&bits, &x, 8);
    U64(bits);
  }
  void Bool(bool x) { out_ += x ? '\1' : '\0'; }
  void Str(const std::string& s) {
    U64(s.size());
    out_ += s;
  }
  void Doubles(const std::vector<double>& v) {
    U64(v.size());
    for (double x : v) F64(x);
  }
  void OptF64(const std::optional<double>& x) {
    Bool(x.has_value());
    F64(x.value_or(0));
  }
  void Vec(const Vec2& v) {
    F64(v.x());
    F64(v.y());
  }
  void Approach(const ClosestApproach& c) {
    F64(c.distance);
    F64(c.time);
    I64(c.a);
    I64(c.b);
  }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(std::string_view in, const std::string& path) : in_(in), path_(path) {}
  [[noreturn]] void Fail(const std::string& why) const {
    throw CheckpointError(path_ + ": not a usable checkpoint: " + why + " (at byte " + std::to_string(at_) + ")");
  }
  uint64_t U64() {
    Need(8);
    uint64_t x = 0;
    for (int i = 0; i < 8; ++i) x |= static_cast<uint64_t>(static_cast<unsigned char>(in_[at_ + i])) << (8 * i);
    at_ += 8;
    return x;
  }
  int64_t I64() { return static_cast<int64_t>(U64()); }
  double F64() {
    const uint64_t bits = U64();
    double x;
    std::memcpy(&x, &bits, 8);
    return x;
  }
  bool Bool() {
    Need(1);
    const char c = in_[at_++];
    if (c != 0 && c != 1) Fail("a flag is neither 0 nor 1");
    return c == 1;
  }
  // a count of items of at least `item_bytes` each: never more than the bytes left could hold
  size_t Count(size_t item_bytes) {
    const uint64_t n = U64();
    if (item_bytes > 0 && n > (in_.size() - at_) / item_bytes) Fail("a length of " + std::to_string(n) + " is beyond the file's end");
    return static_cast<size_t>(n);
  }
  std::string Str() {
    const size_t n = Count(1);
    std::string s(in_.substr(at_, n));
    at_ += n;
    return s;
  }
  std::vector<double> Doubles() {
    std::vector<double> v(Count(8));
    for (double& x : v) x = F64();
    return v;
  }
  std::optional<double> OptF64() {
    const bool has = Bool();
    const uint64_t bits = U64();
    if (!has && bits != 0) Fail("an absent value with a payload");  // one encoding per value
    double x;
    std::memcpy(&x, &bits, 8);
    return has ? std::optional<double>(x) : std::nullopt;
  }
  Vec2 Vec() {
    const double x = F64();
    return Vec2(x, F64());
  }
  size_t at() const { return at_; }

 private:
  void Need(size_t n) const {
    if (in_.size() - at_ < n) Fail("the file ends early (it was cut off?)");
  }
  std::string_view in_;
  const std::string& path_;
  size_t at_ = 0;
};

// each setting of the schema by name, with its value's kind and the value
void WriteSettings(Writer& w, const SettingValues& settings) {
  using Kind = SettingValue::Kind;
  w.U64(settings.size());
  for (const auto& [name, v] : settings) {
    w.Str(name);
    w.U64(static_cast<uint64_t>(v.kind));
    switch (v.kind) {
      case Kind::kNumber: w.F64(v.number); break;
      case Kind::kInteger: w.I64(v.integer); break;
      case Kind::kBool: w.Bool(v.truth); break;
      case Kind::kText: w.Str(v.text); break;
      case Kind::kGains:
        w.U64(v.gains.size());
        for (const auto& [gain, x] : v.gains) {
          w.Str(gain);
          w.F64(x);
        }
        break;
      case Kind::kNone:
      case Kind::kOther: break;
    }
  }
}

// the schema's settings, each once and in its order (a checkpoint of this version has them all)
SettingValues ReadSettings(Reader& r) {
  using Kind = SettingValue::Kind;
  const auto& schema = RunSettingSchema();
  SettingValues settings;
  const size_t n = r.Count(9);
  if (n != schema.size()) r.Fail(std::to_string(n) + " settings, not this Flotilla's " + std::to_string(schema.size()));
  for (size_t i = 0; i < n; ++i) {
    std::string name = r.Str();
    if (name != schema[i].name) r.Fail("setting " + std::to_string(i) + " is '" + name.substr(0, 40) + "', not '" + schema[i].name + "'");
    SettingValue v;
    const uint64_t kind = r.U64();
    if (kind > static_cast<uint64_t>(Kind::kGains)) r.Fail("setting '" + name + "' has an unknown kind of value");
    v.kind = static_cast<Kind>(kind);
    switch (v.kind) {
      case Kind::kNumber:
        v.number = r.F64();
        v.given = Shortest(v.number);
        break;
      case Kind::kInteger:
        v.integer = r.I64();
        v.number = static_cast<double>(v.integer);
        v.given = std::to_string(v.integer);
        break;
      case Kind::kBool:
        v.truth = r.Bool();
        v.given = v.truth ? "True" : "False";
        break;
      case Kind::kText:
        v.text = r.Str();
        v.given = "'" + v.text.substr(0, 80) + "'";
        break;
      case Kind::kGains:
        for (size_t k = 0, gains = r.Count(16); k < gains; ++k) {
          std::string gain = r.Str();
          v.gains.emplace_back(std::move(gain), r.F64());
        }
        break;
      case Kind::kNone:
        v.given = "None";
        break;
      case Kind::kOther: break;
    }
    settings.emplace_back(std::move(name), std::move(v));
  }
  return settings;
}

void WriteObservation(Writer& w, const FollowerObservation& o) {
  for (double x : {o.own.psi, o.own.u, o.own.v, o.own.r, o.own.cos_psi, o.own.sin_psi}) w.F64(x);
  w.U64(o.relative_position.size());
  for (const Vec2& p : o.relative_position) w.Vec(p);
  w.U64(o.relative_velocity.size());
  for (const Vec2& v : o.relative_velocity) w.Vec(v);
}

FollowerObservation ReadObservation(Reader& r) {
  FollowerObservation o;
  double own[6];
  for (double& x : own) x = r.F64();
  o.own = OwnState(own[0], own[1], own[2], own[3], own[4], own[5]);
  o.relative_position.resize(r.Count(16));
  for (Vec2& p : o.relative_position) p = r.Vec();
  o.relative_velocity.resize(r.Count(16));
  for (Vec2& v : o.relative_velocity) v = r.Vec();
  return o;
}

void WriteMessages(Writer& w, const std::vector<std::vector<LinkMessage>>& m) {
  w.U64(m.size());
  for (const auto& row : m) {
    w.U64(row.size());
    for (const LinkMessage& x : row) {
      w.Vec(x.h);
      w.Vec(x.v);
    }
  }
}

std::vector<std::vector<LinkMessage>> ReadMessages(Reader& r) {
  std::vector<std::vector<LinkMessage>> m(r.Count(8));
  for (auto& row : m) {
    row.resize(r.Count(32));
    for (LinkMessage& x : row) {
      x.h = r.Vec();
      x.v = r.Vec();
    }
  }
  return m;
}

void WriteSimulation(Writer& w, const SimulationState& s) {
  w.Str(s.engine);
  w.I64(s.steps);
  w.Doubles(s.plant);
  w.Doubles(s.z);
  const ControllerDiscreteState& d = s.discrete;
  w.I64(d.updates);
  w.U64(d.held_input.size());
  for (const ControlInput& in : d.held_input) {
    w.F64(in.F);
    w.F64(in.T);
  }
  w.Doubles(d.held_state_dot);
  w.U64(d.measured.size());
  for (const FollowerObservation& o : d.measured) WriteObservation(w, o);
  WriteMessages(w, d.history);
  WriteMessages(w, d.held_message);
  w.I64(d.messages_lost);
  w.I64(d.messages_delivered);
  w.U64(d.held_safety.size());
  for (const SafetyReport& h : d.held_safety) {
    w.Bool(h.active);
    w.F64(h.slack);
  }
  WriteMessages(w, d.safety_history);
}

SimulationState ReadSimulation(Reader& r) {
  SimulationState s;
  s.engine = r.Str();
  s.steps = r.I64();
  s.plant = r.Doubles();
  s.z = r.Doubles();
  ControllerDiscreteState& d = s.discrete;
  d.updates = r.I64();
  d.held_input.resize(r.Count(16));
  for (ControlInput& in : d.held_input) {
    in.F = r.F64();
    in.T = r.F64();
  }
  d.held_state_dot = r.Doubles();
  d.measured.resize(r.Count(64));
  for (FollowerObservation& o : d.measured) o = ReadObservation(r);
  d.history = ReadMessages(r);
  d.held_message = ReadMessages(r);
  d.messages_lost = r.I64();
  d.messages_delivered = r.I64();
  d.held_safety.resize(r.Count(9));
  for (SafetyReport& h : d.held_safety) {
    h.active = r.Bool();
    h.slack = r.F64();
  }
  d.safety_history = ReadMessages(r);
  return s;
}

void WriteRunner(Writer& w, const RunnerState& s) {
  w.I64(s.step);
  const RunResult& r = s.result;
  w.I64(r.samples);
  w.F64(r.shape_error_final);
  w.F64(r.shape_error_late_max);
  w.F64(r.settling_time);
  w.Doubles(r.settle_thresholds);
  w.Approach(r.closest);
  w.U64(r.agents.size());
  for (const AgentSummary& a : r.agents) {
    w.Str(a.name);
    w.U64(a.role == Role::kLeader ? 1 : 0);
    for (double x : {a.final_error, a.max_error, a.peak_F, a.peak_T, a.peak_sway, a.saturated_F, a.saturated_T, a.filtered, a.max_slack, a.iae, a.ise,
                     a.effort_F, a.effort_T, a.effort_F2, a.effort_T2, a.step_peak_F, a.step_peak_T}) {
      w.F64(x);
    }
    w.OptF64(a.gamma_final);
    w.OptF64(a.gamma_max);
  }
  w.F64(s.late_from);
  for (const auto* v : {&s.last_above_01, &s.last_above_001, &s.previous_error, &s.settled_squares}) w.Doubles(*v);
  w.U64(s.last_above_threshold.size());
  for (const auto& v : s.last_above_threshold) w.Doubles(v);
  w.F64(s.previous_t);
  w.F64(s.next_progress);
  w.F64(s.next_checkpoint);
  w.I64(s.settled_samples);
  const SafetyResult& safety = r.safety;
  w.U64(safety.collisions.size());
  for (const CollisionEvent& e : safety.collisions) {
    w.I64(e.a);
    w.I64(e.b);
    for (double x : {e.start, e.end, e.deepest, e.deepest_time}) w.F64(x);
  }
  w.I64(safety.collision_count);
  w.F64(safety.time_in_collision);
  w.F64(safety.time_below_safety);
  w.Approach(safety.closest);
  w.I64(safety.near_misses);
  w.Approach(safety.obstacle_clearance);
  w.I64(safety.obstacles);
  w.U64(safety.encounters.size());
  for (const Encounter& e : safety.encounters) {
    w.I64(e.a);
    w.I64(e.b);
    for (double x : {e.start, e.end, e.cpa, e.tcpa}) w.F64(x);
    w.Bool(e.touched);
  }
  w.U64(s.open_collisions.size());
  for (int e : s.open_collisions) w.I64(e);
  w.U64(s.near.size());
  for (const NearEncounter& e : s.near) {
    w.I64(e.a);
    w.I64(e.b);
    w.Bool(e.touched);
    for (double x : {e.start, e.cpa, e.tcpa}) w.F64(x);
  }
}

RunnerState ReadRunner(Reader& r) {
  RunnerState s;
  s.step = r.I64();
  RunResult& result = s.result;
  result.samples = r.I64();
  result.shape_error_final = r.F64();
  result.shape_error_late_max = r.F64();
  result.settling_time = r.F64();
  result.settle_thresholds = r.Doubles();
  result.closest.distance = r.F64();
  result.closest.time = r.F64();
  const int64_t closest_a = r.I64(), closest_b = r.I64();
  result.agents.resize(r.Count(8 + 8 + 17 * 8 + 18));
  for (AgentSummary& a : result.agents) {
    a.name = r.Str();
    const uint64_t role = r.U64();
    if (role > 1) r.Fail("an unknown role");
    a.role = role == 1 ? Role::kLeader : Role::kFollower;
    for (double* x : {&a.final_error, &a.max_error, &a.peak_F, &a.peak_T, &a.peak_sway, &a.saturated_F, &a.saturated_T, &a.filtered, &a.max_slack, &a.iae,
                      &a.ise, &a.effort_F, &a.effort_T, &a.effort_F2, &a.effort_T2, &a.step_peak_F, &a.step_peak_T}) {
      *x = r.F64();
    }
    a.gamma_final = r.OptF64();
    a.gamma_max = r.OptF64();
    if (a.gamma_final.has_value() != a.gamma_max.has_value()) r.Fail("a final switching gain without its largest, or the reverse");
  }
  const int64_t agents = static_cast<int64_t>(result.agents.size());
  const bool none = closest_a == -1 && closest_b == -1;
  if (!none && !(closest_a >= 0 && closest_a < closest_b && closest_b < agents)) r.Fail("the closest pair names no two agents");
  result.closest.a = static_cast<int>(closest_a);
  result.closest.b = static_cast<int>(closest_b);
  s.late_from = r.F64();
  for (auto* v : {&s.last_above_01, &s.last_above_001, &s.previous_error, &s.settled_squares}) *v = r.Doubles();
  s.last_above_threshold.resize(r.Count(8));
  for (auto& v : s.last_above_threshold) v = r.Doubles();
  s.previous_t = r.F64();
  s.next_progress = r.F64();
  s.next_checkpoint = r.F64();
  s.settled_samples = r.I64();
  const int64_t agents_count = static_cast<int64_t>(result.agents.size());
  auto pair = [&](int64_t a, int64_t b, const char* what) {
    if (!(a >= 0 && a < b && b < agents_count)) r.Fail(std::string(what) + " names no two agents");
  };
  SafetyResult& safety = s.result.safety;
  safety.collisions.resize(r.Count(48));
  std::vector<std::pair<int64_t, int64_t>> collision_pairs;  // checked once the obstacles are known
  for (CollisionEvent& e : safety.collisions) {
    const int64_t a = r.I64(), b = r.I64();
    collision_pairs.emplace_back(a, b);
    e.a = static_cast<int>(a);
    e.b = static_cast<int>(b);
    for (double* x : {&e.start, &e.end, &e.deepest, &e.deepest_time}) *x = r.F64();
  }
  safety.collision_count = r.I64();
  safety.time_in_collision = r.F64();
  safety.time_below_safety = r.F64();
  safety.closest.distance = r.F64();
  safety.closest.time = r.F64();
  const int64_t sa = r.I64(), sb = r.I64();
  if (!(sa == -1 && sb == -1)) pair(sa, sb, "the closest pair of footprints");
  safety.closest.a = static_cast<int>(sa);
  safety.closest.b = static_cast<int>(sb);
  safety.near_misses = r.I64();
  safety.obstacle_clearance.distance = r.F64();
  safety.obstacle_clearance.time = r.F64();
  const int64_t oa = r.I64(), ob = r.I64();
  safety.obstacles = r.I64();
  if (!(safety.obstacles >= 0 && safety.obstacles <= (int64_t{1} << 30))) r.Fail("a count of obstacles of " + std::to_string(safety.obstacles));
  auto vessel_and_obstacle = [&](int64_t a, int64_t b, const char* what) {
    if (!(a >= 0 && a < agents_count && ((a < b && b < agents_count) || (b >= agents_count && b - agents_count < safety.obstacles)))) {
      r.Fail(std::string(what) + " names no two agents or an agent and an obstacle");
    }
  };
  for (const auto& [a, b] : collision_pairs) vessel_and_obstacle(a, b, "a collision");
  safety.encounters.resize(r.Count(8 + 8 + 32 + 1));
  for (Encounter& e : safety.encounters) {
    const int64_t a = r.I64(), b = r.I64();
    vessel_and_obstacle(a, b, "an encounter");
    e.a = static_cast<int>(a);
    e.b = static_cast<int>(b);
    for (double* x : {&e.start, &e.end, &e.cpa, &e.tcpa}) *x = r.F64();
    e.touched = r.Bool();
    if (!(e.start <= e.tcpa && e.tcpa <= e.end) || !std::isfinite(e.cpa)) r.Fail("an encounter whose closest approach is not in it");
  }
  if (!(oa == -1 && ob == -1)) {
    vessel_and_obstacle(oa, ob, "the closest obstacle");
    if (ob < agents_count) r.Fail("the closest obstacle is a vessel");
  }
  safety.obstacle_clearance.a = static_cast<int>(oa);
  safety.obstacle_clearance.b = static_cast<int>(ob);
  s.open_collisions.resize(r.Count(8));
  for (int& e : s.open_collisions) {
    const int64_t k = r.I64();
    if (!(k >= 0 && k < static_cast<int64_t>(safety.collisions.size()))) r.Fail("an open collision that is not one of the run's");
    e = static_cast<int>(k);
  }
  // the contacts open now: in pair order, each still open (no end), and every open one listed
  std::vector<bool> listed(safety.collisions.size(), false);
  for (size_t i = 0; i < s.open_collisions.size(); ++i) {
    const CollisionEvent& e = safety.collisions[static_cast<size_t>(s.open_collisions[i])];
    if (!std::isnan(e.end)) r.Fail("an open collision that has ended");
    if (i > 0) {
      const CollisionEvent& before = safety.collisions[static_cast<size_t>(s.open_collisions[i - 1])];
      if (!(std::make_pair(before.a, before.b) < std::make_pair(e.a, e.b))) r.Fail("open collisions out of pair order");
    }
    listed[static_cast<size_t>(s.open_collisions[i])] = true;
  }
  for (size_t i = 0; i < safety.collisions.size(); ++i) {
    if (std::isnan(safety.collisions[i].end) && !listed[i]) r.Fail("a collision without an end that is not open");
  }
  s.near.resize(r.Count(17 + 24));
  for (NearEncounter& e : s.near) {
    const int64_t a = r.I64(), b = r.I64();
    vessel_and_obstacle(a, b, "a near encounter");
    e.a = static_cast<int>(a);
    e.b = static_cast<int>(b);
    e.touched = r.Bool();
    e.start = r.F64();
    e.cpa = r.F64();
    e.tcpa = r.F64();
    if (!(e.start <= e.tcpa) || !std::isfinite(e.cpa)) r.Fail("a near encounter whose closest approach is not in it");
  }
  for (size_t i = 1; i < s.near.size(); ++i) {
    if (!(std::make_pair(s.near[i - 1].a, s.near[i - 1].b) < std::make_pair(s.near[i].a, s.near[i].b))) r.Fail("near encounters out of pair order");
  }
  return s;
}

}  // namespace

double CheckpointTimestep(const Checkpoint& c) {
  for (const auto& [name, v] : c.settings) {
    if (name == "dt" && v.kind == SettingValue::Kind::kNumber) return v.number;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

std::string SerializeCheckpoint(const Checkpoint& c) {
  Writer w;
  w.bytes().append(kMagic, sizeof(kMagic) - 1);
  w.U64(kFormat);
  w.Str(FLOTILLA_VERSION);
  w.Str(c.scene_path);
  w.Str(c.scene_fnv1a64);
  w.Str(c.working_directory);
  w.Bool(c.allow_scene_libraries);
  WriteSettings(w, c.settings);
  w.F64(c.checkpoint_every);
  WriteSimulation(w, c.simulation);
  WriteRunner(w, c.runner);
  w.U64(c.csv_bytes);
  w.U64(c.csv_fnv1a64);
  w.U64(Fnv1a64(w.bytes()));
  return std::move(w.bytes());
}

Checkpoint ParseCheckpoint(std::string_view bytes, const std::string& path) {
  const size_t magic = sizeof(kMagic) - 1;
  if (bytes.size() < magic + 16 || bytes.substr(0, magic) != std::string_view(kMagic, magic)) {
    throw CheckpointError(path + ": not a Flotilla checkpoint (it does not start with \"FLOTILLA CHECKPOINT\")");
  }
  Reader r(bytes.substr(magic), path);
  const uint64_t format = r.U64();
  if (format != kFormat) {
    throw CheckpointError(path + ": a checkpoint of format " + std::to_string(format) + "; this Flotilla reads format " +
                          std::to_string(kFormat) + " only");
  }
  Checkpoint c;
  c.flotilla_version = r.Str();
  if (c.flotilla_version != FLOTILLA_VERSION) {
    throw CheckpointError(path + ": written by Flotilla " + c.flotilla_version + ", not by this one (" + FLOTILLA_VERSION +
                          "): a run resumes only on the version that started it");
  }
  {
    uint64_t stored = 0;
    for (int i = 0; i < 8; ++i) stored |= static_cast<uint64_t>(static_cast<unsigned char>(bytes[bytes.size() - 8 + i])) << (8 * i);
    if (stored != Fnv1a64(bytes.substr(0, bytes.size() - 8))) throw CheckpointError(path + ": damaged: its checksum does not match");
  }
  c.scene_path = r.Str();
  c.scene_fnv1a64 = r.Str();
  c.working_directory = r.Str();
  c.allow_scene_libraries = r.Bool();
  c.settings = ReadSettings(r);
  c.checkpoint_every = r.F64();
  if (!(c.checkpoint_every >= CheckpointTimestep(c)) || !std::isfinite(c.checkpoint_every)) {
    r.Fail("a checkpoint interval that is not a number of at least one time step");
  }
  c.simulation = ReadSimulation(r);
  c.runner = ReadRunner(r);
  c.csv_bytes = r.U64();
  c.csv_fnv1a64 = r.U64();
  r.U64();  // the checksum
  if (magic + r.at() != bytes.size()) r.Fail("bytes after the checksum");
  return c;
}

Checkpoint ReadCheckpointFile(const std::string& path) {
  const int fd = open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    if (errno == ENOENT) {
      throw CheckpointError(path + ": no checkpoint to resume from (a run writes one with --checkpoint-every S)");
    }
    throw CheckpointError(path + ": cannot open it: " + std::strerror(errno));
  }
  struct stat st;
  std::string bytes;
  std::string problem;
  if (fstat(fd, &st) != 0) {
    problem = std::strerror(errno);
  } else if (!S_ISREG(st.st_mode)) {
    problem = "not a regular file";
  } else if (st.st_size > (1ll << 36)) {
    problem = "larger than 64 GiB";
  } else {
    bytes.resize(static_cast<size_t>(st.st_size));
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = read(fd, bytes.data() + done, bytes.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        problem = n < 0 ? std::strerror(errno) : "it got shorter while read";
        break;
      }
      done += static_cast<size_t>(n);
    }
  }
  close(fd);
  if (!problem.empty()) throw CheckpointError(path + ": cannot read it: " + problem);
  return ParseCheckpoint(bytes, path);
}


void CheckCheckpointFits(const Checkpoint& c, const Scene& scene, const std::string& path) {
  const std::string& now = scene.fnv1a64();
  if (now != c.scene_fnv1a64) {
    throw CheckpointError(path + ": the checkpoint's scene was '" + c.scene_path + "' of FNV-1a " + c.scene_fnv1a64 + "; '" +
                          scene.path() + "' (FNV-1a " + now + ") is not that file as it was: it has changed since the run started, or is another scene");
  }
  const size_t n = scene.agents().size();
  if (c.runner.result.agents.size() != n) {
    throw CheckpointError(path + ": the checkpoint has " + std::to_string(c.runner.result.agents.size()) +
                          " agents, the scene " + std::to_string(n));
  }
  for (size_t a = 0; a < n; ++a) {
    if (c.runner.result.agents[a].name != scene.agents()[a].name) {
      throw CheckpointError(path + ": agent " + std::to_string(a) + " is '" + c.runner.result.agents[a].name +
                            "' in the checkpoint, '" + scene.agents()[a].name + "' in the scene");
    }
  }
  if (c.simulation.steps != c.runner.step) throw CheckpointError(path + ": the simulation's and the runner's step counts differ");
}

}  // namespace flotilla
