#include "run.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "flotilla/formation_video.h"

namespace flotilla {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void OnSigint(int) { g_stop.store(true); }

nlohmann::json Optional(const std::optional<double>& x) { return x ? nlohmann::json(*x) : nlohmann::json(nullptr); }

// writes text to path atomically: a reader sees the old file, or the whole new one
void WriteAtomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw std::runtime_error("cannot write '" + tmp.string() + "'");
  }
  std::filesystem::rename(tmp, path);
}

void PrintSummary(const RunResult& r, const RunSettings& s) {
  std::printf("law %s, %.2f s simulated, dt %g s\n", ToString(s.law), r.end_time, s.timestep);
  std::printf("%-10s %-9s %12s %10s %10s %10s %10s %9s\n", "agent", "role", "final err m", "t<0.1 m", "t<0.01 m",
              "peak |F|", "peak |T|", "peak |v|");
  for (const AgentSummary& a : r.agents) {
    auto time = [](const std::optional<double>& t) {
      char buf[32];
      if (t) std::snprintf(buf, sizeof(buf), "%.2f s", *t);
      else std::snprintf(buf, sizeof(buf), "never");
      return std::string(buf);
    };
    std::printf("%-10s %-9s %12.3e %10s %10s %10.1f %10.1f %9.3f\n", a.name.c_str(), ToString(a.role), a.final_error,
                time(a.settle_time_01).c_str(), time(a.settle_time_001).c_str(), a.peak_F, a.peak_T, a.peak_sway);
  }
}

}  // namespace

RunSettings ApplyOverrides(const Scene& scene, const Overrides& o) {
  RunSettings s = RunSettings::FromScene(scene);
  if (o.law) {
    auto law = ParseControlLaw(*o.law);
    if (!law) throw std::invalid_argument("--law '" + *o.law + "' is neither 'velocity' nor 'no-velocity'");
    s.law = *law;
  }
  if (o.duration) {
    if (!(*o.duration > 0)) throw std::invalid_argument("--duration must be > 0");
    s.duration = *o.duration;
  }
  if (o.dt) {
    if (!(*o.dt > 0)) throw std::invalid_argument("--dt must be > 0");
    s.timestep = *o.dt;
  }
  if (o.sample_period) {
    if (!(*o.sample_period > 0)) throw std::invalid_argument("--sample-period must be > 0");
    s.sample_period = *o.sample_period;
  }
  if (o.boundary_layer) {
    if (*o.boundary_layer < 0) throw std::invalid_argument("--boundary-layer must be >= 0");
    s.boundary_layer = *o.boundary_layer;
  }
  s.gamma = o.gamma;
  s.disturbances = !o.no_disturbances;
  if (o.euler) s.euler = true;
  if (o.threads < 1) throw std::invalid_argument("--threads must be at least 1");
  s.threads = o.threads;
  s.engine = o.engine == "single" ? RunSettings::Engine::kSingleModel : RunSettings::Engine::kVesselModels;
  return s;
}

// what a run or a comparison was: the scene and the settings it used
nlohmann::json SettingsJson(const Scene& scene, const RunSettings& settings, double duration) {
  return {{"scene", scene.path()},
          {"law", ToString(settings.law)},
          {"duration", duration},
          {"dt", settings.timestep},
          {"boundary_layer", settings.boundary_layer},
          {"disturbances", settings.disturbances},
          {"integrator", settings.euler ? "euler" : "rk4"},
          {"engine", settings.engine == RunSettings::Engine::kSingleModel ? "single" : "vessels"},
          {"threads", settings.threads}};
}

nlohmann::json SummaryJson(const Scene& scene, const RunSettings& settings, const RunResult& result) {
  nlohmann::json j = SettingsJson(scene, settings, result.end_time);
  j["status"] = result.status == RunResult::Status::kCompleted ? "completed" : "stopped";
  nlohmann::json agents = nlohmann::json::array();
  for (const AgentSummary& a : result.agents) {
    agents.push_back({{"name", a.name}, {"role", ToString(a.role)}, {"final_error", a.final_error},
                      {"max_error", a.max_error}, {"settle_time_0.1", Optional(a.settle_time_01)},
                      {"settle_time_0.01", Optional(a.settle_time_001)}, {"peak_F", a.peak_F},
                      {"peak_T", a.peak_T}, {"peak_sway", a.peak_sway}});
  }
  j["agents"] = agents;
  return j;
}

int Run(const RunCommand& command) {
  const Scene scene = Scene::Load(command.scene);
  const RunSettings settings = ApplyOverrides(scene, command.overrides);
  auto simulation = MakeSimulation(scene, settings);

  // output directory; a summary from an earlier run must not outlive this one
  const std::filesystem::path out(command.out);
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw std::runtime_error("cannot create output directory '" + out.string() + "': " + ec.message());
  std::filesystem::remove(out / "summary.json", ec);
  // the video first: a bad size or a missing encoder must stop the run before any file appears
  std::unique_ptr<VideoSink> video;
  if (command.video) {
    video = std::make_unique<VideoSink>(scene, (out / "video.mp4").string(), command.video_settings,
                                        ToString(settings.law), settings.duration);
  }
  CsvTrajectoryWriter csv((out / "trajectory.csv").string(), scene);
  TeeSink sinks;
  sinks.Add(&csv);
  if (video) sinks.Add(video.get());
  std::unique_ptr<PlotRecorder> plots;
  if (command.plots) {
    plots = std::make_unique<PlotRecorder>(scene, settings.duration);
    sinks.Add(plots.get());
  }

  g_stop.store(false);
  auto previous = std::signal(SIGINT, OnSigint);
  RunOptions options;
  options.stop = &g_stop;
  const bool terminal = isatty(STDERR_FILENO);
  if (terminal) {
    options.progress = [](double t, double end) { std::fprintf(stderr, "\r  t = %6.1f / %.1f s", t, end); };
  }
  const RunResult result = RunSimulation(*simulation, scene, settings, &sinks, options);
  std::signal(SIGINT, previous);
  csv.Flush();
  if (terminal) std::fprintf(stderr, "\r%40s\r", "");

  PrintSummary(result, settings);
  if (result.status != RunResult::Status::kCompleted) {
    std::fprintf(stderr, "flotilla: %s: %s; %s holds the %ld samples up to then, no summary written\n",
                 scene.path().c_str(), result.message.c_str(), (out / "trajectory.csv").c_str(), result.samples);
    return result.status == RunResult::Status::kInterrupted ? 130 : 1;
  }
  std::printf("wrote %s\n", (out / "trajectory.csv").c_str());
  if (video) {
    video->Finish();
    std::printf("wrote %s (%ld frames)\n", (out / "video.mp4").c_str(), video->frames());
  }
  if (plots) {
    plots->WritePlots((out / "trajectories.png").string(), (out / "errors.png").string());
    std::printf("wrote %s and %s\n", (out / "trajectories.png").c_str(), (out / "errors.png").c_str());
  }
  WriteAtomically(out / "summary.json", SummaryJson(scene, settings, result).dump(2) + "\n");
  std::printf("wrote %s\n", (out / "summary.json").c_str());
  return 0;
}

int Compare(const CompareCommand& command) {
  const Scene scene = Scene::Load(command.scene);
  const RunSettings settings = ApplyOverrides(scene, command.overrides);
  auto mujoco = MakeSimulation(scene, settings);
  auto analytic = MakeAnalyticSimulation(scene, settings);
  const size_t n = scene.agents().size();
  const std::vector<double> deviation =
      LargestHandPointDeviation(*mujoco, *analytic, std::lround(settings.duration / settings.timestep));
  const double worst = *std::max_element(deviation.begin(), deviation.end());
  const bool pass = worst <= command.tolerance;
  if (command.json) {
    nlohmann::json j = SettingsJson(scene, settings, settings.duration);
    j["tolerance"] = command.tolerance;
    j["max_deviation_m"] = worst;
    j["pass"] = pass;
    nlohmann::json agents = nlohmann::json::array();
    for (size_t i = 0; i < n; ++i) agents.push_back({{"name", scene.agents()[i].name}, {"max_deviation_m", deviation[i]}});
    j["agents"] = agents;
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("MuJoCo against the analytic model, law %s, %.1f s, dt %g s, boundary layer %g\n", ToString(settings.law),
                settings.duration, settings.timestep, settings.boundary_layer);
    for (size_t i = 0; i < n; ++i) std::printf("  %-10s max hand-point deviation %.3e m\n", scene.agents()[i].name.c_str(), deviation[i]);
    std::printf("  overall %.3e m: %s (tolerance %g m)\n", worst, pass ? "agree" : "DISAGREE", command.tolerance);
  }
  return pass ? 0 : 1;
}

}  // namespace flotilla
