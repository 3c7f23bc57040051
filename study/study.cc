#include "flotilla/run_session.h"
#include "flotilla/study.h"
#include "flotilla/output_file.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "flotilla/current.h"
#include "flotilla/hash.h"
#include "flotilla/render_api.h"
#include "flotilla/replay.h"
#include "flotilla/summary.h"
#include "flotilla/settings.h"
#include "flotilla/law_registry.h"

namespace flotilla {
namespace {

using nlohmann::json;

// the shortest text that reads back as x
std::string Num(double x) {
  char text[32];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(text, sizeof(text), "%.*g", digits, x);
    if (std::strtod(text, nullptr) == x) break;
  }
  return text;
}

std::string Fnv(const std::string& bytes, uint64_t h = Fnv1a::kOffset) { return Fnv1a(h).Add(bytes).hex(); }

std::string ReadFile(const std::string& path, const std::string& what) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) throw StudyError(path + ": cannot read the " + what + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw StudyError(path + ": the " + what + " is not a regular file");
  if (st.st_size > (off_t{16} << 20)) throw StudyError(path + ": the " + what + " is larger than 16 MiB");
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw StudyError(path + ": cannot read the " + what);
  return text.str();
}

// the run settings a study may vary (settings.h), by name; the gains go as gain/<name>
const std::set<std::string>& StudySettings() {
  static const std::set<std::string> names = [] {
    std::set<std::string> n;
    for (const SettingSpec& s : RunSettingSchema()) {
      if (s.study && s.type != SettingSpec::Type::kGains) n.insert(s.name);
    }
    return n;
  }();
  return names;
}

// "law, gamma, gain/<name>, ...": what a study's parameters may be, in the schema's order
std::string StudyParameterList() {
  std::string list;
  for (const SettingSpec& s : RunSettingSchema()) {
    if (!s.study) continue;
    list += (list.empty() ? "" : ", ") + (s.type == SettingSpec::Type::kGains ? std::string("gain/<name>") : s.name);
  }
  return list;
}

bool IsSceneKey(const std::string& name) { return name.find('/') != std::string::npos && name.rfind("gain/", 0) != 0; }

// the run settings in the order they apply: the law before the gains that are its
std::vector<std::pair<std::string, ParameterValue>> LawFirst(std::vector<std::pair<std::string, ParameterValue>> values) {
  std::stable_partition(values.begin(), values.end(), [](const auto& v) { return v.first == "law"; });
  return values;
}

// a CSV field that stays on its line: the journal and results.csv are read line by line
std::string Field(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return CsvField(text);
}

// a parameter value from JSON, typed by what the parameter addresses
ParameterValue ValueOf(const std::string& name, const json& j, const std::string& where) {
  ParameterValue v;
  auto fail = [&](const std::string& what) { throw StudyError(where + " (" + name + "): " + what + ", got " + j.dump()); };
  const SettingSpec* spec = StudySettings().count(name) ? FindRunSetting(name) : nullptr;
  if (spec && spec->type == SettingSpec::Type::kText) {
    if (!j.is_string()) fail("a " + (name == "law" ? std::string("law's name") : name) + " is a string");
    v.kind = ParameterValue::Kind::kText;
    v.text = j.get<std::string>();
    if (name == "law" && !FindLaw(v.text)) fail("'" + v.text + "' is not a registered law");
  } else if (spec && spec->type == SettingSpec::Type::kBool) {
    if (!j.is_boolean()) fail(name + " is true or false");
    v.kind = ParameterValue::Kind::kBool;
    v.truth = j.get<bool>();
  } else if (spec && spec->type == SettingSpec::Type::kInteger) {
    if (!j.is_number_unsigned() && !(j.is_number_integer() && j.get<long long>() >= 0)) fail("a " + name + " is an integer >= 0");
    v.kind = ParameterValue::Kind::kInteger;
    v.integer = j.get<uint64_t>();
  } else if (spec || name.rfind("gain/", 0) == 0) {
    if (!j.is_number()) fail("a number is needed");
    v.numbers = {j.get<double>()};
  } else if (IsSceneKey(name)) {
    if (j.is_string()) {
      v.kind = ParameterValue::Kind::kText;
      v.text = j.get<std::string>();
    } else if (j.is_number()) {
      v.numbers = {j.get<double>()};
    } else if (j.is_array() && !j.empty() && std::all_of(j.begin(), j.end(), [](const json& x) { return x.is_number(); })) {
      v.kind = ParameterValue::Kind::kNumbers;
      for (const json& x : j) v.numbers.push_back(x.get<double>());
    } else {
      fail("a scene key takes a number, an array of numbers or a string");
    }
  } else {
    std::string suggestion;
    for (const std::string& known : StudySettings()) {
      if (EditDistance(name, known) <= 2) suggestion = " (did you mean '" + known + "'?)";
    }
    throw StudyError(where + ": unknown parameter '" + name + "'" + suggestion + "; parameters are " + StudyParameterList() +
                     ", or a scene key: flotilla/... or <vessel>/...");
  }
  for (double x : v.numbers) {
    if (!std::isfinite(x)) fail("values are finite numbers");
  }
  return v;
}

std::string ValueText(const ParameterValue& v) {
  switch (v.kind) {
    case ParameterValue::Kind::kInteger: return std::to_string(v.integer);
    case ParameterValue::Kind::kText: return v.text;
    case ParameterValue::Kind::kBool: return v.truth ? "true" : "false";
    default: {
      std::string out;
      for (size_t i = 0; i < v.numbers.size(); ++i) out += (i ? " " : "") + Num(v.numbers[i]);
      return out;
    }
  }
}

// the scene keys and run settings a run's values give
void Apply(const std::string& name, const ParameterValue& v, CustomValues* scene_values,
           std::vector<std::pair<std::string, ParameterValue>>* run_values) {
  if (IsSceneKey(name)) {
    CustomValue c;
    c.text = v.kind == ParameterValue::Kind::kText;
    c.data = v.text;
    c.numbers = v.numbers;
    (*scene_values)[name] = c;
  } else {
    run_values->emplace_back(name, v);
  }
}

// a run setting's value, set through the schema (settings.h), which checks it; gains add up
void SetRunValue(const Scene& scene, RunSettings* s, const std::string& name, const ParameterValue& v) {
  if (name.rfind("gain/", 0) == 0) {
    s->gains.emplace_back(name.substr(5), v.numbers[0]);
    return;
  }
  SettingValue value;
  switch (v.kind) {
    case ParameterValue::Kind::kText: value = SettingValue::Text(v.text, "'" + v.text + "'"); break;
    case ParameterValue::Kind::kBool: value = SettingValue::Bool(v.truth, v.truth ? "true" : "false"); break;
    case ParameterValue::Kind::kInteger:
      value = SettingValue::Integer(static_cast<long long>(v.integer), std::to_string(v.integer));
      value.out_of_range = v.integer > static_cast<uint64_t>(std::numeric_limits<long long>::max());
      break;
    default: value = SettingValue::Number(v.numbers[0], Num(v.numbers[0]));
  }
  SetRunSetting(scene, s, name, value);
}

// a run's settings: the scene's, with the study's duration, the run's seed and its values set
// through the schema, checked as a run checks them
RunSettings RunSettingsOf(const Scene& scene, const std::optional<double>& duration, const std::optional<uint64_t>& seed,
                          const std::vector<std::pair<std::string, ParameterValue>>& run_values) {
  RunSettings settings = RunSettings::FromScene(scene);
  if (duration) settings.duration = *duration;
  if (seed) settings.seed = *seed;
  for (const auto& [name, value] : LawFirst(run_values)) SetRunValue(scene, &settings, name, value);
  CheckRunSettings(scene, settings);
  return settings;
}

double Uniform(uint64_t* state) {
  *state += 0x9e3779b97f4a7c15ull;
  return (static_cast<double>(SplitMix64(*state) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

}  // namespace

const std::vector<std::string>& StudyMetricNames() {
  static const std::vector<std::string> names = {
      "converged", "final_error_max", "final_error_mean", "max_error_max", "rms_settled_max", "settle_time_0.1_max",
      "settle_time_0.01_max", "iae", "ise", "effort_F", "effort_T", "effort_F2", "effort_T2", "peak_F_max", "peak_T_max",
      "step_peak_F_max", "step_peak_T_max", "shape_error_final", "shape_error_late_max", "closest_approach",
      "gamma_final_max", "saturated_F_max", "saturated_T_max", "collisions", "time_in_collision", "deepest_penetration",
      "closest_footprints", "near_misses", "obstacle_clearance", "time_below_safety_distance"};
  return names;
}

std::vector<double> StudyMetrics(const RunResult& r, double converged_below) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double final_max = 0, final_sum = 0, max_error = 0, rms = 0, iae = 0, ise = 0, eF = 0, eT = 0, eF2 = 0, eT2 = 0;
  double peak_F = 0, peak_T = 0, step_F = 0, step_T = 0, gamma = nan, sat_F = 0, sat_T = 0, settle01 = 0, settle001 = 0;
  int followers = 0;
  for (const AgentSummary& a : r.agents) {
    if (a.role != Role::kFollower) continue;
    ++followers;
    final_max = std::max(final_max, a.final_error);
    final_sum += a.final_error;
    max_error = std::max(max_error, a.max_error);
    rms = std::max(rms, a.rms_settled);
    iae += a.iae, ise += a.ise, eF += a.effort_F, eT += a.effort_T, eF2 += a.effort_F2, eT2 += a.effort_T2;
    peak_F = std::max(peak_F, a.peak_F), peak_T = std::max(peak_T, a.peak_T);
    step_F = std::max(step_F, a.step_peak_F), step_T = std::max(step_T, a.step_peak_T);
    if (a.gamma_final) gamma = std::isnan(gamma) ? *a.gamma_final : std::max(gamma, *a.gamma_final);
    sat_F = std::max(sat_F, a.saturated_F), sat_T = std::max(sat_T, a.saturated_T);
    settle01 = a.settle_time_01 ? std::max(settle01, *a.settle_time_01) : nan;
    settle001 = a.settle_time_001 ? std::max(settle001, *a.settle_time_001) : nan;
  }
  double deepest = 0;
  for (const CollisionEvent& e : r.safety.collisions) deepest = std::max(deepest, e.deepest);
  const bool completed = r.status == RunResult::Status::kCompleted;
  return {completed && final_max < converged_below ? 1.0 : 0.0,
          final_max,
          followers ? final_sum / followers : 0.0,
          max_error,
          rms,
          settle01,
          settle001,
          iae,
          ise,
          eF,
          eT,
          eF2,
          eT2,
          peak_F,
          peak_T,
          step_F,
          step_T,
          r.shape_error_final,
          r.shape_error_late_max,
          r.closest.a >= 0 ? r.closest.distance : nan,
          gamma,
          sat_F,
          sat_T,
          static_cast<double>(r.safety.collision_count),
          r.safety.time_in_collision,
          deepest,
          r.safety.closest.a >= 0 ? r.safety.closest.distance : nan,
          static_cast<double>(r.safety.near_misses),
          r.safety.obstacle_clearance.a >= 0 ? r.safety.obstacle_clearance.distance : nan,
          r.safety.time_below_safety};
}

Study Study::Load(const std::string& path, const LoadOptions& options) {
  Study study;
  study.path_ = path;
  study.load_options_ = options;
  study.text_ = ReadFile(path, "study file");
  json j;
  try {
    j = json::parse(study.text_);
  } catch (const json::exception& e) {
    throw StudyError(path + ": not JSON: " + e.what());
  }
  if (!j.is_object()) throw StudyError(path + ": a study is a JSON object");
  static const std::set<std::string> kKeys = {"scene", "seed", "duration", "settings", "grid", "samples", "random",
                                              "vary_seed", "converged_below", "metrics", "save", "comment"};
  for (const auto& [key, value] : j.items()) {
    if (!kKeys.count(key)) {
      throw StudyError(path + ": unknown entry '" + key +
                       "' (scene, seed, duration, settings, grid, samples, random, vary_seed, converged_below, metrics, "
                       "save, comment)");
    }
  }
  auto entry = [&](const std::string& name) { return path + ": '" + name + "'"; };

  // the base scene, relative to the study
  if (!j.contains("scene") || !j["scene"].is_string()) throw StudyError(entry("scene") + ": the base scene's path is needed");
  std::filesystem::path scene = j["scene"].get<std::string>();
  if (scene.is_relative()) scene = std::filesystem::path(path).parent_path() / scene;
  study.scene_path_ = scene.lexically_normal().string();
  try {
    study.base_scene_ = std::make_shared<const Scene>(Scene::Load(study.scene_path_, {}, study.load_options_));
  } catch (const SceneError& e) {
    throw StudyError(entry("scene") + ": " + e.what());
  }
  const Scene& base = *study.base_scene_;
  study.base_settings_ = RunSettings::FromScene(base);
  if (j.contains("duration")) {
    if (!j["duration"].is_number() || !(j["duration"].get<double>() > 0)) throw StudyError(entry("duration") + ": seconds > 0");
    study.duration_ = j["duration"].get<double>();
  }
  if (j.contains("seed")) {
    if (!j["seed"].is_number_integer() || j["seed"].get<long long>() < 0) throw StudyError(entry("seed") + ": an integer >= 0");
    study.seed_ = j["seed"].get<uint64_t>();
  }
  if (j.contains("vary_seed")) {
    if (!j["vary_seed"].is_boolean()) throw StudyError(entry("vary_seed") + ": true or false");
    study.vary_seed_ = j["vary_seed"].get<bool>();
  }
  if (j.contains("converged_below")) {
    if (!j["converged_below"].is_number() || !(j["converged_below"].get<double>() > 0)) {
      throw StudyError(entry("converged_below") + ": a tracking error in m, > 0");
    }
    study.converged_below_ = j["converged_below"].get<double>();
  }

  // a run's settings from its values, checked as a run would check them
  auto settings_for = [&](const Scene& s, const std::vector<std::pair<std::string, ParameterValue>>& run_values) {
    return RunSettingsOf(s, study.duration_, std::nullopt, run_values);
  };
  // one value tried on the scene: a wrong key, type or value fails here, before any run
  auto try_value = [&](const std::string& where, const std::string& name, const ParameterValue& v) {
    CustomValues values = study.base_values_;
    std::vector<std::pair<std::string, ParameterValue>> run_values = study.base_run_values_;
    Apply(name, v, &values, &run_values);
    try {
      if (values.empty()) {
        settings_for(base, run_values);
      } else {
        const Scene s = Scene::Load(study.scene_path_, values, study.load_options_);
        settings_for(s, run_values);
      }
    } catch (const std::exception& e) {
      throw StudyError(path + ": " + where + " (" + name + ") = " + ValueText(v) + ": " + e.what());
    }
  };

  // a parameter that the study itself sets for every run would be overridden silently
  auto conflict = [&](const std::string& name, const std::string& where) {
    if (name == "flotilla/duration" && study.duration_) {
      throw StudyError(path + ": " + where + " (" + name + "): the study's \"duration\" is every run's; leave it out to "
                       "take each run's from its scene");
    }
    if ((name == "flotilla/seed" || name == "seed") && study.vary_seed_) {
      throw StudyError(path + ": " + where + " (" + name + "): \"vary_seed\" gives each run its own seed");
    }
  };
  // fixed settings for every run
  if (j.contains("settings")) {
    if (!j["settings"].is_object()) throw StudyError(entry("settings") + ": an object of parameter values by name");
    // all of them at once, then tried together: a law and its gains may come in any order
    std::vector<std::pair<std::string, ParameterValue>> run_values;
    std::string given;
    for (const auto& [name, value] : j["settings"].items()) {
      conflict(name, "settings");
      const ParameterValue v = ValueOf(name, value, path + ": settings");
      Apply(name, v, &study.base_values_, &run_values);
      given += (given.empty() ? "" : ", ") + name + " = " + ValueText(v);
    }
    study.base_run_values_ = run_values;
    try {
      if (study.base_values_.empty()) {
        settings_for(base, run_values);
      } else {
        settings_for(Scene::Load(study.scene_path_, study.base_values_, study.load_options_), run_values);
      }
    } catch (const std::exception& e) {
      throw StudyError(path + ": settings (" + given + "): " + e.what());
    }
  }

  std::set<std::string> names;
  auto add_parameter = [&](Parameter p) {
    conflict(p.name, p.entry);
    if (!names.insert(p.name).second) throw StudyError(path + ": " + p.entry + ": parameter '" + p.name + "' is varied twice");
    study.parameters_.push_back(std::move(p));
  };
  if (j.contains("grid")) {
    if (!j["grid"].is_array() || j["grid"].empty()) throw StudyError(entry("grid") + ": a non-empty array of {parameter, values}");
    for (size_t g = 0; g < j["grid"].size(); ++g) {
      const json& e = j["grid"][g];
      Parameter p;
      p.entry = "grid[" + std::to_string(g) + "]";
      if (!e.is_object() || !e.contains("parameter") || !e["parameter"].is_string()) {
        throw StudyError(path + ": " + p.entry + ": needs \"parameter\" (a name) and \"values\"");
      }
      p.name = e["parameter"].get<std::string>();
      if (!e.contains("values") || !e["values"].is_array() || e["values"].empty()) {
        throw StudyError(path + ": " + p.entry + " (" + p.name + "): \"values\" must be a non-empty array");
      }
      for (const json& x : e["values"]) {
        p.values.push_back(ValueOf(p.name, x, path + ": " + p.entry));
        try_value(p.entry, p.name, p.values.back());
      }
      study.grid_points_ *= static_cast<long>(p.values.size());
      if (study.grid_points_ > 100000000) throw StudyError(path + ": the grid has more than 1e8 points");
      add_parameter(std::move(p));
    }
  }
  study.grid_parameters_ = study.parameters_.size();
  if (j.contains("samples")) {
    if (!j["samples"].is_number_integer() || j["samples"].get<long long>() < 1 || j["samples"].get<long long>() > 100000000) {
      throw StudyError(entry("samples") + ": the number of Monte-Carlo samples per grid point, an integer 1 ... 1e8; got " +
                       j["samples"].dump());
    }
    study.samples_ = j["samples"].get<long>();
  }
  if (j.contains("random")) {
    if (!j["random"].is_array() || j["random"].empty()) throw StudyError(entry("random") + ": a non-empty array of distributions");
    for (size_t r = 0; r < j["random"].size(); ++r) {
      const json& e = j["random"][r];
      Parameter p;
      p.entry = "random[" + std::to_string(r) + "]";
      if (!e.is_object() || !e.contains("parameter") || !e["parameter"].is_string() || !e.contains("distribution") ||
          !e["distribution"].is_string()) {
        throw StudyError(path + ": " + p.entry + ": needs \"parameter\" and \"distribution\"");
      }
      p.name = e["parameter"].get<std::string>();
      p.distribution = e["distribution"].get<std::string>();
      const std::string where = path + ": " + p.entry + " (" + p.name + ")";
      auto numbers = [&](const char* key) {
        if (!e.contains(key)) throw StudyError(where + ": " + p.distribution + " needs \"" + key + "\"");
        const json& x = e[key];
        std::vector<double> out;
        if (x.is_number()) out.push_back(x.get<double>());
        else if (x.is_array() && !x.empty() && std::all_of(x.begin(), x.end(), [](const json& y) { return y.is_number(); })) {
          for (const json& y : x) out.push_back(y.get<double>());
        } else {
          throw StudyError(where + ": \"" + key + "\" must be a number or an array of numbers, got " + x.dump());
        }
        for (double v : out) {
          if (!std::isfinite(v)) throw StudyError(where + ": \"" + key + "\" holds a value that is not finite");
        }
        return out;
      };
      if (p.distribution == "uniform" || p.distribution == "log-uniform") {
        p.low = numbers("low");
        p.high = numbers("high");
        if (p.low.size() != p.high.size()) throw StudyError(where + ": \"low\" and \"high\" need as many numbers");
        for (size_t k = 0; k < p.low.size(); ++k) {
          if (!(p.low[k] <= p.high[k])) throw StudyError(where + ": low " + Num(p.low[k]) + " > high " + Num(p.high[k]));
          if (p.distribution == "log-uniform" && !(p.low[k] > 0)) throw StudyError(where + ": log-uniform needs low > 0");
        }
      } else if (p.distribution == "normal") {
        p.mean = numbers("mean");
        p.std = numbers("std");
        if (p.mean.size() != p.std.size()) throw StudyError(where + ": \"mean\" and \"std\" need as many numbers");
        for (double s : p.std) {
          if (!(s >= 0)) throw StudyError(where + ": std must be >= 0");
        }
      } else if (p.distribution == "choice") {
        if (!e.contains("values") || !e["values"].is_array() || e["values"].empty()) {
          throw StudyError(where + ": choice needs a non-empty array \"values\"");
        }
        for (const json& x : e["values"]) {
          p.values.push_back(ValueOf(p.name, x, path + ": " + p.entry));
          try_value(p.entry, p.name, p.values.back());
        }
      } else {
        throw StudyError(where + ": unknown distribution '" + p.distribution + "' (uniform, normal, log-uniform, choice)");
      }
      if (p.distribution != "choice") {
        // typed as its parameter: a template value of the right shape, tried on the scene
        const size_t n = p.low.empty() ? p.mean.size() : p.low.size();
        json shape = n == 1 ? json(0.0) : json(std::vector<double>(n, 0.0));
        if (p.name == "seed") throw StudyError(where + ": a seed is varied with \"vary_seed\": true");
        ParameterValue probe = ValueOf(p.name, shape, path + ": " + p.entry);
        (void)probe;
      }
      add_parameter(std::move(p));
    }
    if (!j.contains("samples")) throw StudyError(entry("samples") + ": a study with random parameters needs a sample count");
  }
  study.runs_ = study.grid_points_ * study.samples_;
  if (study.runs_ > 10000000) throw StudyError(path + ": more than 1e7 runs (split the study)");
  // each random parameter's first draw, tried on the scene
  for (size_t p = study.grid_parameters_; p < study.parameters_.size(); ++p) {
    const StudyRun first = study.Run(0);
    try_value(study.parameters_[p].entry, study.parameters_[p].name, first.values[p]);
  }

  if (j.contains("metrics")) {
    if (!j["metrics"].is_array() || j["metrics"].empty()) throw StudyError(entry("metrics") + ": a non-empty array of names");
    for (const json& m : j["metrics"]) {
      const auto& all = StudyMetricNames();
      if (!m.is_string() || std::find(all.begin(), all.end(), m.get<std::string>()) == all.end()) {
        std::string known;
        for (const std::string& n : all) known += (known.empty() ? "" : ", ") + n;
        throw StudyError(entry("metrics") + ": " + m.dump() + " is not a metric (" + known + ")");
      }
      if (std::find(study.metrics_.begin(), study.metrics_.end(), m.get<std::string>()) != study.metrics_.end()) {
        throw StudyError(entry("metrics") + ": " + m.dump() + " is listed twice");
      }
      study.metrics_.push_back(m.get<std::string>());
    }
  } else {
    study.metrics_ = StudyMetricNames();
  }
  if (j.contains("save")) {
    const json& save = j["save"];
    if (!save.is_object()) throw StudyError(entry("save") + ": {\"csv\": [run indices], \"video\": [run indices]}");
    for (const auto& [key, value] : save.items()) {
      std::vector<long>* target = key == "csv" ? &study.save_csv_ : key == "video" ? &study.save_video_ : nullptr;
      if (!target) throw StudyError(entry("save") + ": unknown entry '" + key + "' (csv, video)");
      if (!value.is_array()) throw StudyError(entry("save") + ": \"" + key + "\" is an array of run indices");
      for (const json& i : value) {
        if (!i.is_number_integer() || i.get<long long>() < 0 || i.get<long long>() >= study.runs_) {
          throw StudyError(entry("save") + ": \"" + key + "\": " + i.dump() + " is not a run index (0 ... " +
                           std::to_string(study.runs_ - 1) + ")");
        }
        target->push_back(i.get<long>());
      }
    }
  }
  // the compiled model holds what the included files say too (the vessel types' hulls ...)
  std::string model;
  for (const mjModel* m : base.parts()) {
    std::string part(static_cast<size_t>(mj_sizeModel(m)), '\0');
    mj_saveModel(m, nullptr, part.data(), static_cast<int>(part.size()));
    model += part;
  }
  const uint64_t h = std::stoull(Fnv(j.dump()), nullptr, 16);
  study.fingerprint_ = Fnv(model, std::stoull(Fnv(ReadFile(study.scene_path_, "base scene"), h), nullptr, 16));
  return study;
}

uint64_t Study::RunSeed(long index) const {
  return StreamSeed(seed_, "study environment", static_cast<uint64_t>(index)) >> 11;  // within the 2^53 scenes allow
}

StudyRun Study::Run(long index) const {
  StudyRun run;
  run.index = index;
  long grid = index / samples_;
  // the grid's last parameter varies fastest
  std::vector<ParameterValue> grid_values(grid_parameters_);
  for (size_t p = grid_parameters_; p-- > 0;) {
    const long n = static_cast<long>(parameters_[p].values.size());
    grid_values[p] = parameters_[p].values[static_cast<size_t>(grid % n)];
    grid /= n;
  }
  run.values = grid_values;
  for (size_t p = grid_parameters_; p < parameters_.size(); ++p) {
    const Parameter& q = parameters_[p];
    // run i's draws: the study's seed, i and the parameter, nothing else
    uint64_t state = StreamSeed(StreamSeed(seed_, "study run", static_cast<uint64_t>(index)), "parameter", p);
    ParameterValue v;
    if (q.distribution == "choice") {
      v = q.values[std::min(q.values.size() - 1, static_cast<size_t>(Uniform(&state) * static_cast<double>(q.values.size())))];
    } else {
      const size_t n = q.low.empty() ? q.mean.size() : q.low.size();
      v.kind = n == 1 ? ParameterValue::Kind::kNumber : ParameterValue::Kind::kNumbers;
      for (size_t k = 0; k < n; ++k) {
        double x = 0;
        if (q.distribution == "uniform") {
          x = q.low[k] + (q.high[k] - q.low[k]) * Uniform(&state);
        } else if (q.distribution == "log-uniform") {
          x = std::exp(std::log(q.low[k]) + (std::log(q.high[k]) - std::log(q.low[k])) * Uniform(&state));
        } else {
          // Box-Muller, one draw per element
          const double u1 = Uniform(&state), u2 = Uniform(&state);
          x = q.mean[k] + q.std[k] * std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
        }
        v.numbers.push_back(x);
      }
    }
    run.values.push_back(v);
  }
  return run;
}

std::string Study::Header() const {
  std::string h = "index";
  for (const Parameter& p : parameters_) h += "," + Field(p.name);
  if (vary_seed_) h += ",seed";
  for (const std::string& m : metrics_) h += "," + m;
  return h + ",outcome,end_time,reason\n";
}

namespace {

// `path` and its parent as directories of our own: made when missing, never followed when they
// are links (a study writes into DIR/runs/<index>, not wherever a link there points)
void MakeOwnDirectory(const std::string& path) {
  const std::string parent = std::filesystem::path(path).parent_path().string();
  for (const std::string& dir : {parent, path}) {
    struct stat st;
    if (lstat(dir.c_str(), &st) == 0) {
      if (!S_ISDIR(st.st_mode)) {
        throw OutputError("refusing to write into '" + dir + "': it is " +
                          (S_ISLNK(st.st_mode) ? std::string("a symbolic link") : std::string("not a directory")) +
                          ", and a study writes only into directories of its own");
      }
    } else if (mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
      throw OutputError("cannot make '" + dir + "': " + std::strerror(errno));
    }
  }
}

// A run's saved files (CSV, video): a write error there is the study's, not the run's outcome.

}  // namespace

StudyRow Study::Execute(long index, const std::string& save_dir, bool instant, const std::atomic<int>* stop) const {
  const StudyRun run = Run(index);
  std::string row = std::to_string(index);
  for (const ParameterValue& v : run.values) row += "," + Field(ValueText(v));
  if (vary_seed_) row += "," + std::to_string(RunSeed(index));
  const auto& all = StudyMetricNames();
  std::vector<size_t> kept;
  for (const std::string& m : metrics_) kept.push_back(static_cast<size_t>(std::find(all.begin(), all.end(), m) - all.begin()));
  auto finish = [&](const std::vector<double>& metrics, StudyRow::Outcome outcome, double end, const std::string& reason) {
    for (size_t k : kept) row += "," + (k < metrics.size() && !std::isnan(metrics[k]) ? Num(metrics[k]) : std::string());
    static const char* kNames[5] = {"completed", "diverged", "failed", "interrupted", "collided"};
    row += std::string(",") + kNames[outcome] + "," + Num(end) + "," + Field(reason) + "\n";
    return StudyRow{index, outcome, row};
  };
  if (instant) return finish({}, StudyRow::kCompleted, 0, "");  // dispatch benchmarks: no simulation
  try {
    CustomValues values = base_values_;
    std::vector<std::pair<std::string, ParameterValue>> run_values = base_run_values_;
    for (size_t p = 0; p < parameters_.size(); ++p) Apply(parameters_[p].name, run.values[p], &values, &run_values);
    std::shared_ptr<const Scene> scene = base_scene_;
    if (!values.empty()) scene = std::make_shared<const Scene>(Scene::Load(scene_path_, values, load_options_));
    const RunSettings settings = RunSettingsOf(*scene, duration_, vary_seed_ ? std::optional<uint64_t>(RunSeed(index)) : std::nullopt,
                                               run_values);
    RunSession session(*scene, settings);
    RunOutputs outputs;  // a saved run's: its CSV also when it diverged, its video when it completed
    std::unique_ptr<CsvTrajectoryWriter> csv;
    std::unique_ptr<VideoOutput> video;
    const bool save_csv = std::find(save_csv_.begin(), save_csv_.end(), index) != save_csv_.end();
    const bool save_video = std::find(save_video_.begin(), save_video_.end(), index) != save_video_.end();
    if (!save_dir.empty() && (save_csv || save_video)) MakeOwnDirectory(save_dir);
    if (!save_dir.empty() && save_csv) {
      csv = std::make_unique<CsvTrajectoryWriter>(save_dir + "/trajectory.csv", *scene);
      outputs.Add({csv.get(), [&csv] { csv->Close(); }, [&csv] { csv->Commit(); }, true, ""});
    }
    if (!save_dir.empty() && save_video) {
      video = GetRenderer().video(*scene, save_dir + "/video.mp4", VideoSettings{}, settings.law, settings.duration);
      outputs.Add({video.get(), [&video] { video->Finish(); }, [&video] { video->Commit(); }, false, ""});
    }
    RunOptions options;
    options.stop = stop;
    const RunResult result = session.Execute(&outputs, options);
    if (outputs.write_failure()) std::rethrow_exception(outputs.write_failure());  // the run's outcome is unknown: no row
    // an interrupted run is run again: nothing of it is kept
    if (result.status == RunResult::Status::kCompleted || result.status == RunResult::Status::kCollided) {
      outputs.Finish({});
      outputs.Commit();
      if (csv) {  // the saved run as a replay, which the study's report links to
        try {
          nlohmann::json summary = SummaryJson(*scene, settings, result, scene_path_);
          summary["trajectory"] = TrajectoryFileJson(csv->bytes(), csv->fnv1a64());
          WriteReplay(save_dir + "/replay.html", *scene, summary, csv->path())->Commit();
        } catch (const ReplayError& e) {
          throw OutputError(save_dir + "/replay.html: " + e.what());
        }
      }
    } else if (result.status == RunResult::Status::kDiverged) {
      outputs.Commit(/*stopped=*/true);
    }
    const std::vector<double> metrics = StudyMetrics(result, converged_below_);
    const StudyRow::Outcome outcome = result.status == RunResult::Status::kCompleted   ? StudyRow::kCompleted
                                      : result.status == RunResult::Status::kDiverged  ? StudyRow::kDiverged
                                      : result.status == RunResult::Status::kInterrupted ? StudyRow::kInterrupted
                                      : result.status == RunResult::Status::kCollided  ? StudyRow::kCollided
                                                                                         : StudyRow::kFailed;
    return finish(metrics, outcome, result.end_time, result.message);
  } catch (const OutputError&) {
    throw;  // a saved file that cannot be written ends the study, as the journal's errors do
  } catch (const std::exception& e) {
    return finish({}, StudyRow::kFailed, 0, e.what());
  }
}

}  // namespace flotilla
