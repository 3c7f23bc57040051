#include "flotilla/replay.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "flotilla/footprint.h"
#include "flotilla/hash.h"
#include "flotilla/trajectory_reader.h"
#include "page.h"

namespace flotilla {

namespace {

void AgentsOf(const Scene& scene, std::vector<std::string>* names, std::vector<Role>* roles) {
  for (const Agent& a : scene.agents()) {
    names->push_back(a.name);
    roles->push_back(a.role);
  }
}

}  // namespace

namespace {

nlohmann::json Points(const std::vector<Eigen::Vector2d>& outline) {
  nlohmann::json points = nlohmann::json::array();
  for (const Eigen::Vector2d& q : outline) points.push_back({q.x(), q.y()});
  return points;
}

std::string Num(double x) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", x);
  return text;
}

template <typename T>
void Append(std::string* bytes, const std::vector<T>& values) {
  bytes->append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

}  // namespace

long ReadRunSamples(const Scene& scene, const nlohmann::json& summary, const std::string& csv_path,
                    const std::function<void(const TrajectorySample&, long index, long count)>& each, const std::string& summary_name) {
  const size_t n = scene.agents().size();
  std::vector<std::string> names;
  std::vector<Role> roles;
  AgentsOf(scene, &names, &roles);
  double duration = 0, dt = 0, period = 0;
  const nlohmann::json* file = nullptr;
  try {
    const nlohmann::json& agents = summary.at("agents");
    if (agents.size() != n) {
      throw ReplayError(summary_name + ": " + std::to_string(agents.size()) + " agents, the scene " + scene.path() + " " + std::to_string(n));
    }
    for (size_t a = 0; a < n; ++a) {
      if (agents[a].at("name").get<std::string>() != names[a]) {
        throw ReplayError(summary_name + ": agent " + std::to_string(a) + " is '" + agents[a].at("name").get<std::string>() +
                          "', the scene's '" + names[a] + "': they are not of one run");
      }
    }
    duration = summary.at("duration").get<double>();
    dt = summary.at("dt").get<double>();
    period = summary.at("sample_period").get<double>();
    if (summary.contains("trajectory")) file = &summary.at("trajectory");
  } catch (const nlohmann::json::exception& e) {
    throw ReplayError(summary_name + ": not a run's summary (" + e.what() + ")");
  }
  if (!std::isfinite(duration) || duration < 0 || !std::isfinite(dt) || dt <= 0 || !std::isfinite(period) || period < dt ||
      duration / dt > 1e15) {
    throw ReplayError(summary_name + ": duration " + Num(duration) + " s, dt " + Num(dt) + " s and sample period " + Num(period) +
                      " s are not a run's");
  }
  // the samples the runner took: every `every` steps from 0, and the last step (sim/runner.cc)
  const long steps = std::lround(duration / dt), every = std::max(1L, std::lround(period / dt));
  const long count = steps / every + 1 + (steps % every ? 1 : 0);
  long index = 0;
  try {
    TrajectoryReader reader(csv_path, names, roles);
    TrajectorySample sample;
    while (reader.Next(&sample)) {
      const double t = index + 1 < count ? static_cast<double>(index * every) * dt : duration;
      if (index >= count) {
        throw ReplayError(csv_path + ": its samples go on past the summary's run (" + Num(duration) + " s, " + std::to_string(count) +
                          " samples): they are not of one run");
      }
      if (std::abs(sample.t - t) > 1e-10 * std::max(1.0, std::abs(t))) {
        throw ReplayError(csv_path + ": sample " + std::to_string(index + 1) + " is at t = " + Num(sample.t) + " s, where the run sampled at " +
                          Num(t) + " s: samples are missing or the file is not this run's");
      }
      each(sample, index, count);
      ++index;
    }
    if (index < count) {
      throw ReplayError(csv_path + ": " + std::to_string(index) + " samples, up to t = " + Num(sample.t) + " s, where the summary's run has " +
                        std::to_string(count) + " up to " + Num(duration) + " s: the file is truncated");
    }
    if (file) {
      const uint64_t bytes = file->value("bytes", uint64_t{0});
      const std::string fnv = file->value("fnv1a64", std::string());
      if (reader.bytes() != bytes || Fnv1a(reader.fnv1a64()).hex() != fnv) {
        throw ReplayError(csv_path + ": not the file " + summary_name + " describes (" + std::to_string(bytes) + " bytes of FNV-1a " + fnv +
                          "; it has " + std::to_string(reader.bytes()) + " of " + Fnv1a(reader.fnv1a64()).hex() +
                          "): it was changed since the run, or is another run's");
      }
    }
  } catch (const TrajectoryError& e) {
    throw ReplayError(e.what());
  } catch (const nlohmann::json::exception& e) {
    throw ReplayError(summary_name + ": its \"trajectory\" is not a run's (" + std::string(e.what()) + ")");
  }
  return count;
}

std::unique_ptr<OutputFile> WriteReplay(const std::string& path, const Scene& scene, const nlohmann::json& summary,
                                        const std::string& csv_path, const ReplayOptions& options) {
  const size_t n = scene.agents().size();
  std::vector<std::string> names;
  std::vector<Role> roles;
  AgentsOf(scene, &names, &roles);
  // every sample fits unless the page would pass max_values: then every stride-th (and the last)
  const bool actuated = scene.has_actuators();
  const size_t channels = 11 + (actuated ? 2 : 0);
  std::vector<double> t;
  std::vector<float> shape, separation, clearance;
  std::vector<std::vector<float>> agent(channels);
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  bool gamma = false;
  size_t stride = 1;
  auto keep = [&](const TrajectorySample& s) {
    t.push_back(s.t);
    shape.push_back(static_cast<float>(s.shape_error));
    separation.push_back(static_cast<float>(s.separation));
    clearance.push_back(static_cast<float>(s.clearance));
    for (const AgentSample& a : s.agents) {
      const AgentMotion& m = a.motion;
      const double values[13] = {m.x - origin.x(), m.y - origin.y(), m.psi, m.hand_point.x() - origin.x(), m.hand_point.y() - origin.y(),
                                 a.desired.x() - origin.x(), a.desired.y() - origin.y(), a.error, a.input.F, a.input.T,
                                 a.gamma ? *a.gamma : std::nan(""), a.F_saturated ? 1.0 : 0.0, a.T_saturated ? 1.0 : 0.0};
      for (size_t c = 0; c < channels; ++c) agent[c].push_back(static_cast<float>(values[c]));
      gamma = gamma || a.gamma.has_value();
    }
  };
  const std::string summary_name = options.summary_name.empty() ? "the run's summary" : options.summary_name;
  const long read = ReadRunSamples(
      scene, summary, csv_path,
      [&](const TrajectorySample& sample, long index, long count) {
        if (index == 0) {
          const double budget = static_cast<double>(std::max<size_t>(options.max_values, 1));
          stride = std::max<size_t>(1, static_cast<size_t>(std::ceil(static_cast<double>(count) * static_cast<double>(n * channels) / budget)));
          // float32 about the fleet's start: centimetres stay exact far from the world's origin
          for (const AgentSample& a : sample.agents) origin += a.motion.hand_point / static_cast<double>(n);
          origin = origin.array().round();
        }
        if (index % static_cast<long>(stride) == 0 || index + 1 == count) keep(sample);
      },
      summary_name);
  std::string law, status;
  try {
    law = summary.at("law").get<std::string>();
    status = summary.at("status").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw ReplayError(summary_name + ": not a run's summary (" + e.what() + ")");
  }

  nlohmann::json meta;
  meta["format"] = "flotilla-replay";
  meta["version"] = 1;
  meta["title"] = options.title.empty() ? std::filesystem::path(scene.path()).filename().string() : options.title;
  meta["scene"] = summary.value("scene", scene.path());
  meta["law"] = law;
  meta["status"] = status;
  meta["samples"] = t.size();
  meta["csv_samples"] = read;
  meta["stride"] = stride;
  meta["origin"] = {origin.x(), origin.y()};
  nlohmann::json agents = nlohmann::json::array();
  for (size_t a = 0; a < n; ++a) {
    agents.push_back({{"name", names[a]},
                      {"role", ToString(roles[a])},
                      {"kind", scene.vessels()[a].point ? "point agent" : "vessel"},
                      {"hull", Points(Outline(PlacedFootprint(scene.footprint(a), 0, 0, 0.0), 24))}});
  }
  meta["agents"] = agents;
  nlohmann::json triangles = nlohmann::json::array();
  for (const Triangle& tri : scene.formation().triangles()) triangles.push_back({tri.i, tri.j, tri.k});
  meta["triangles"] = triangles;
  nlohmann::json obstacles = nlohmann::json::array();
  std::map<std::string, int> index;
  for (size_t a = 0; a < n; ++a) index[names[a]] = static_cast<int>(a);
  for (const Scene::Obstacle& o : scene.obstacles()) {
    index[o.name] = static_cast<int>(n + obstacles.size());
    obstacles.push_back({{"name", o.name}, {"outline", Points(Outline(PlacedFootprint(o.footprint, 0, 0, 0.0)))}});
  }
  meta["obstacles"] = obstacles;
  nlohmann::json collisions = nlohmann::json::array();
  if (summary.contains("safety") && summary["safety"].contains("events")) {
    try {
      for (const nlohmann::json& e : summary["safety"]["events"]) {
        const auto between = e.at("between").get<std::vector<std::string>>();
        if (between.size() != 2 || !index.count(between[0]) || !index.count(between[1])) {
          throw ReplayError(summary_name + ": collision " + e.dump() + " names no pair of the scene's agents and obstacles");
        }
        collisions.push_back({{"a", index[between[0]]}, {"b", index[between[1]]}, {"start", e.at("start")}, {"end", e.at("end")}});
      }
    } catch (const nlohmann::json::exception& e) {
      throw ReplayError(summary_name + ": its safety events are not a run's (" + std::string(e.what()) + ")");
    }
  }
  meta["collisions"] = collisions;
  std::vector<std::string> names_of = {"x", "y", "psi", "hx", "hy", "hx_des", "hy_des", "error", "F", "T", "gamma", "F_saturated", "T_saturated"};
  names_of.resize(channels);
  if (!gamma) {  // no γ in the run: its channel would be all NaN
    agent.erase(agent.begin() + 10);
    names_of.erase(names_of.begin() + 10);
  }
  meta["channels"] = names_of;
  meta["frame_channels"] = {"shape_error", "separation", "clearance"};

  std::string bytes;
  Append(&bytes, t);
  Append(&bytes, shape);
  Append(&bytes, separation);
  Append(&bytes, clearance);
  for (const std::vector<float>& c : agent) Append(&bytes, c);
  meta["bytes"] = bytes.size();

  return pages::Write(path, pages::Page::kReplay, meta, bytes);
}

RunFiles ReadRunFiles(const std::string& dir, const std::string& scene_path, const LoadOptions& load) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw ReplayError(dir + (fs::exists(fs::symlink_status(dir, ec)) ? ": not a directory" : ": no such directory"));
  RunFiles run;
  run.csv_path = (fs::path(dir) / "trajectory.csv").string();
  run.summary_path = (fs::path(dir) / "summary.json").string();
  for (const std::string& f : {run.summary_path, run.csv_path}) {
    struct stat st;
    if (stat(f.c_str(), &st) != 0) {
      throw ReplayError(dir + " is not a finished run's directory: it has no " + fs::path(f).filename().string() +
                        (f == run.summary_path ? " (a run writes it last, when it completes)" : ""));
    }
    if (!S_ISREG(st.st_mode)) throw ReplayError(f + " is not a regular file");
  }
  const std::string text = pages::ReadRegularFile(run.summary_path, run.summary_path + ": not there");
  try {
    run.summary = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw ReplayError(run.summary_path + ": not JSON (" + e.what() + ")");
  }
  std::string scene_file = scene_path, fnv;
  try {
    if (scene_file.empty()) scene_file = run.summary.at("scene").get<std::string>();
    fnv = run.summary.at("scene_fnv1a64").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw ReplayError(run.summary_path + ": not a run's summary (" + e.what() + ")");
  }
  try {
    run.scene = std::make_unique<Scene>(Scene::Load(scene_file, {}, load));
  } catch (const std::exception& e) {
    throw ReplayError(std::string("the run's scene cannot be loaded (") + e.what() + "); give it with --scene FILE");
  }
  if (run.scene->fnv1a64() != fnv) {
    throw ReplayError(run.summary_path + ": the run's scene was of FNV-1a " + fnv + "; '" + scene_file + "' (FNV-1a " + run.scene->fnv1a64() +
                      ") is not that file as it was: it has changed since the run, or is another scene (--scene FILE gives the run's)");
  }
  return run;
}

}  // namespace flotilla
