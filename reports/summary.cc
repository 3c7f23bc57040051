#include "flotilla/summary.h"

#include <cmath>
#include <cstdio>

#include "flotilla/hash.h"
#include "flotilla/settings.h"

namespace flotilla {
namespace {

constexpr size_t kSafetyEvents = 1000;  // contacts listed in summary.json (all are counted)

nlohmann::json Optional(const std::optional<double>& x) { return x ? nlohmann::json(*x) : nlohmann::json(nullptr); }

}  // namespace

nlohmann::json RunSettingsJson(const Scene& scene, const RunSettings& settings) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, v] : RunSettingValues(scene, settings)) {
    nlohmann::json& value = j[name];
    switch (v.kind) {
      case SettingValue::Kind::kNumber: value = v.number; break;
      case SettingValue::Kind::kInteger: value = v.integer; break;
      case SettingValue::Kind::kBool: value = v.truth; break;
      case SettingValue::Kind::kText: value = v.text; break;
      case SettingValue::Kind::kGains:
        value = nlohmann::json::object();
        for (const auto& [gain, x] : v.gains) value[gain] = x;
        break;
      case SettingValue::Kind::kNone:
      case SettingValue::Kind::kOther: value = nullptr; break;
    }
  }
  return j;
}

nlohmann::json TrajectoryFileJson(uint64_t bytes, uint64_t fnv1a64) {
  return {{"file", "trajectory.csv"}, {"bytes", bytes}, {"fnv1a64", Fnv1a(fnv1a64).hex()}};
}

bool ReachedSecondHalf(const RunResult& r, const RunSettings& s) { return r.end_time >= s.duration / 2; }

nlohmann::json LeaderGroupsJson(const Scene& scene) {
  nlohmann::json groups = nlohmann::json::array();
  for (const Scene::LeaderGroup& g : scene.leader_groups()) {
    nlohmann::json names = nlohmann::json::array();
    for (int a : g.leaders) names.push_back(scene.agents()[static_cast<size_t>(a)].name);
    groups.push_back({{"name", g.name}, {"v0", {g.v0.x(), g.v0.y()}}, {"leaders", names}});
  }
  return groups;
}

nlohmann::json SettingsJson(const Scene& scene, const RunSettings& settings, double duration, const std::string& scene_name) {
  // the run settings from their schema (the gains as used: γ after --gamma), the rest from the scene
  nlohmann::json j = RunSettingsJson(scene, settings);
  const FleetController::Settings c = ControllerSettings(scene, settings);
  j["duration"] = duration;
  j["scene"] = scene_name.empty() ? scene.path() : scene_name;
  j["scene_fnv1a64"] = scene.fnv1a64();
  j["flotilla_version"] = FLOTILLA_VERSION;
  j["leader_motion"] = ToString(scene.leader_motion());
  j["v0"] = {c.v0.x(), c.v0.y()};
  if (!scene.leader_groups().empty()) j["leader_groups"] = LeaderGroupsJson(scene);
  j["integrator"] = settings.euler ? "euler" : "rk4";  // `euler` in words, as summaries before it had
  j["environment"] = EnvironmentEffects(scene, settings);
  j["force_terms"] = ForceTermNames();
  for (const auto& [name, flow] : {std::pair{"current", &scene.current()}, {"wind", &scene.wind()}}) {
    if (!*flow) continue;
    j[name] = {{"speed", (*flow)->speed}, {"direction_deg", (*flow)->direction * 180 / M_PI}};
    if (const auto& g = (*flow)->variation) {
      j[name]["variation"] = {{"mu", g->mu}, {"sigma", g->sigma}, {"v_min", g->v_min}, {"v_max", g->v_max}, {"interval", g->interval}};
    }
  }
  if (const auto& w = scene.waves()) {
    j["waves"] = {{"Hs", w->Hs}, {"Tp", w->Tp}, {"gamma", w->gamma}, {"direction_deg", w->direction * 180 / M_PI},
                  {"harmonics", w->harmonics}};
  }
  if (scene.has_actuators()) {
    nlohmann::json actuators = nlohmann::json::array();
    for (size_t a = 0; a < scene.actuators().size(); ++a) {
      const ActuatorLimits& l = scene.actuators()[a];
      auto finite = [](double x) { return std::isinf(x) ? nlohmann::json(nullptr) : nlohmann::json(x); };
      actuators.push_back({{"name", scene.agents()[a].name}, {"F_min", finite(l.F_min)}, {"F_max", finite(l.F_max)},
                           {"T_min", finite(l.T_min)}, {"T_max", finite(l.T_max)}, {"F_rate", finite(l.F_rate)},
                           {"T_rate", finite(l.T_rate)}, {"tau", l.tau}});
      if (l.propellers()) {
        actuators.back()["propellers"] = {{"arm", l.prop_arm}, {"k_forward", l.prop_k_forward}, {"k_reverse", l.prop_k_reverse},
                                          {"n_max", l.prop_n_max}, {"n_min", l.prop_n_min}, {"tau", l.prop_tau}};
      }
    }
    j["actuators"] = actuators;
  }
  bool mismatch = false;
  for (size_t a = 0; a < scene.vessels().size(); ++a) {
    mismatch = mismatch || !scene.nominal_hulls()[a].SameModel(scene.vessels()[a].hull);
  }
  j["hull_mismatch"] = mismatch;
  if (scene.leader_motion() == LeaderMotion::kVessel) {
    j["leader_gains"] = {{"k", c.leader_gains.k}, {"k_P", c.leader_gains.k_P}, {"k_I", c.leader_gains.k_I},
                         {"gamma", c.leader_gains.gamma}};
  }
  return j;
}

nlohmann::json SummaryJson(const Scene& scene, const RunSettings& settings, const RunResult& result,
                           const std::string& scene_name) {
  nlohmann::json j = SettingsJson(scene, settings, result.end_time, scene_name);
  j["status"] = ToString(result.status);
  nlohmann::json agents = nlohmann::json::array();
  for (const AgentSummary& a : result.agents) {
    agents.push_back({{"name", a.name}, {"role", ToString(a.role)}, {"final_error", a.final_error},
                      {"max_error", a.max_error}, {"settle_time_0.1", Optional(a.settle_time_01)},
                      {"settle_time_0.01", Optional(a.settle_time_001)}, {"peak_F", a.peak_F},
                      {"peak_T", a.peak_T}, {"peak_sway", a.peak_sway}});
    if (a.gamma_final) {
      agents.back()["gamma_final"] = *a.gamma_final;
      agents.back()["gamma_max"] = *a.gamma_max;
    }
    if (scene.has_actuators()) agents.back()["saturated_fraction"] = {{"F", a.saturated_F}, {"T", a.saturated_T}};
    nlohmann::json& e = agents.back();
    if (!settings.safety.empty()) e["safety_filter"] = {{"active_fraction", a.filtered}, {"max_slack", a.max_slack}};
    e["iae"] = a.iae;
    e["ise"] = a.ise;
    e["rms_error_settled"] = a.rms_settled;
    e["effort"] = {{"abs_F", a.effort_F}, {"abs_T", a.effort_T}, {"F2", a.effort_F2}, {"T2", a.effort_T2}};
    e["step_peak_F"] = a.step_peak_F;
    e["step_peak_T"] = a.step_peak_T;
    nlohmann::json settle = nlohmann::json::object();
    for (size_t k = 0; k < a.settle_times.size(); ++k) {
      char key[32];
      std::snprintf(key, sizeof(key), "%g", result.settle_thresholds[k]);
      settle[key] = Optional(a.settle_times[k]);
    }
    e["settle_times"] = settle;
  }
  j["agents"] = agents;
  // the formation's triangles, as indices into "agents" (the figures draw the shape)
  nlohmann::json triangles = nlohmann::json::array();
  for (const Triangle& t : scene.formation().triangles()) triangles.push_back({t.i, t.j, t.k});
  j["triangles"] = triangles;
  j["maneuvering"] = scene.trajectory() && !scene.trajectory()->is_translation();
  j["shape_error"] = {{"final", result.shape_error_final},
                      {"largest_over_second_half", ReachedSecondHalf(result, settings) ? nlohmann::json(result.shape_error_late_max)
                                                                                      : nlohmann::json(nullptr)}};
  // the fleet's: sums over the followers, and the closest approach of any two vessels' centres
  nlohmann::json fleet = {{"iae", 0.0}, {"ise", 0.0}, {"effort", {{"abs_F", 0.0}, {"abs_T", 0.0}, {"F2", 0.0}, {"T2", 0.0}}}};
  for (const AgentSummary& a : result.agents) {
    if (a.role != Role::kFollower) continue;
    fleet["iae"] = fleet["iae"].get<double>() + a.iae;
    fleet["ise"] = fleet["ise"].get<double>() + a.ise;
    for (const auto& [key, value] : {std::pair{"abs_F", a.effort_F}, {"abs_T", a.effort_T}, {"F2", a.effort_F2}, {"T2", a.effort_T2}}) {
      fleet["effort"][key] = fleet["effort"][key].get<double>() + value;
    }
  }
  fleet["settling_time"] = result.settling_time;
  if (result.closest.a >= 0) {
    fleet["closest_approach"] = {{"distance", result.closest.distance},
                                 {"between", {result.agents[result.closest.a].name, result.agents[result.closest.b].name}},
                                 {"time", result.closest.time}};
  }
  j["fleet"] = fleet;
  // the hulls' footprints: contacts (the first kSafetyEvents of them listed), near misses, the
  // closest approach (negative: the deepest overlap)
  const SafetyResult& safety = result.safety;
  auto time_or_null = [](double t) { return std::isnan(t) ? nlohmann::json(nullptr) : nlohmann::json(t); };
  // b counts the obstacles after the agents
  auto name = [&](int k) {
    const size_t i = static_cast<size_t>(k);
    return i < result.agents.size() ? result.agents[i].name : scene.obstacles()[i - result.agents.size()].name;
  };
  nlohmann::json events = nlohmann::json::array();
  double deepest = 0;
  for (const CollisionEvent& e : safety.collisions) {
    deepest = std::max(deepest, e.deepest);
    if (events.size() >= kSafetyEvents) continue;
    events.push_back({{"between", {name(e.a), name(e.b)}},
                      {"start", e.start}, {"end", time_or_null(e.end)}, {"deepest", e.deepest}, {"deepest_time", e.deepest_time}});
  }
  // encounters in the near-miss band, each with its closest point of approach (CPA) and its time
  nlohmann::json encounters = nlohmann::json::array();
  for (const Encounter& e : safety.encounters) {
    if (encounters.size() >= kSafetyEvents) break;
    encounters.push_back({{"between", {name(e.a), name(e.b)}}, {"start", e.start}, {"end", time_or_null(e.end)},
                          {"cpa", e.cpa}, {"tcpa", e.tcpa}, {"touched", e.touched}});
  }
  nlohmann::json s = {{"check", scene.collision_check() == Scene::CollisionCheck::kStep ? "step" : "sample"},
                      {"collisions", safety.collision_count},
                      {"contacts", safety.collisions.size()},
                      {"debounce", SafetyResult::kDebounce},
                      {"time_in_collision", safety.time_in_collision},
                      {"deepest_penetration", deepest},
                      {"near_miss", scene.near_miss()},
                      {"near_misses", safety.near_misses},
                      {"safety_distance", settings.safety_distance},
                      {"time_below_safety_distance", safety.time_below_safety},
                      {"encounters", encounters},
                      {"events", events}};
  if (safety.closest.a >= 0) {
    s["closest_approach"] = {{"distance", safety.closest.distance},
                             {"between", {name(safety.closest.a), name(safety.closest.b)}},
                             {"time", safety.closest.time}};
  }
  s["obstacles"] = safety.obstacles;
  // their outlines, for the figures
  nlohmann::json outlines = nlohmann::json::array();
  for (const Scene::Obstacle& o : scene.obstacles()) {
    nlohmann::json points = nlohmann::json::array();
    for (const Eigen::Vector2d& q : Outline(PlacedFootprint(o.footprint, 0, 0, 0.0))) points.push_back({q.x(), q.y()});
    outlines.push_back({{"name", o.name}, {"outline", points}});
  }
  s["obstacle_outlines"] = outlines;
  if (safety.obstacle_clearance.a >= 0) {
    s["obstacle_clearance"] = {{"distance", safety.obstacle_clearance.distance},
                               {"between", {name(safety.obstacle_clearance.a), name(safety.obstacle_clearance.b)}},
                               {"time", safety.obstacle_clearance.time}};
  }
  if (!settings.safety.empty()) {
    // how often the filter changed a command (over agents and samples) and whether it had to relax
    const FleetController::Settings c = ControllerSettings(scene, settings);
    // over the vessels it filters: prescribed leaders keep their course
    double active = 0, slack = 0;
    size_t filtered = 0;
    for (const AgentSummary& a : result.agents) {
      if (a.role == Role::kLeader && scene.leader_motion() != LeaderMotion::kVessel) continue;
      active += a.filtered, slack = std::max(slack, a.max_slack);
      ++filtered;
    }
    s["filter"] = {{"name", settings.safety},
                   {"distance", c.safety.distance},
                   {"range", c.safety.range},
                   {"rate", c.safety.rate},
                   {"point", c.safety.point},
                   {"active_fraction", filtered == 0 ? 0.0 : active / static_cast<double>(filtered)},
                   {"max_slack", slack}};
  }
  j["safety"] = s;
  return j;
}

nlohmann::json CompareJson(const Scene& scene, const RunSettings& settings, double tolerance,
                           const std::function<bool()>& stop) {
  auto mujoco = MakeSimulation(scene, settings);
  auto analytic = MakeAnalyticSimulation(scene, settings);
  std::vector<double> deviation;
  try {
    deviation = LargestHandPointDeviation(*mujoco, *analytic, StepCount(settings), "MuJoCo", "analytic model", stop);
  } catch (const DivergenceError& e) {
    throw DivergenceError(scene.path() + ": " + e.what());
  }
  const double worst = *std::max_element(deviation.begin(), deviation.end());
  nlohmann::json j = SettingsJson(scene, settings, settings.duration);
  j["tolerance"] = tolerance;
  j["max_deviation_m"] = worst;
  j["pass"] = worst <= tolerance;
  nlohmann::json agents = nlohmann::json::array();
  for (size_t i = 0; i < deviation.size(); ++i) {
    agents.push_back({{"name", scene.agents()[i].name}, {"max_deviation_m", deviation[i]}});
  }
  j["agents"] = agents;
  return j;
}

}  // namespace flotilla
