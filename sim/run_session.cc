#include "flotilla/run_session.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "flotilla/hash.h"
#include "flotilla/settings.h"

namespace flotilla {
namespace {

// as JSON writes a double, the shortest text that reads back as it: 5.0, 0.7, 1e-05
std::string Seconds(double x) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof(text), x).ptr;
  std::string s(text, end);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

}  // namespace

RunSettings ResumedSettings(const Checkpoint& checkpoint, const Scene& scene, const std::string& name,
                            std::optional<double> duration, const std::string& duration_label) {
  CheckCheckpointFits(checkpoint, scene, name);
  RunSettings settings = checkpoint.settings;
  const double reached = static_cast<double>(checkpoint.runner.step) * settings.timestep;
  if (duration) {
    if (std::isfinite(*duration) && *duration < reached * (1 - 1e-12)) {
      throw std::invalid_argument(duration_label + " " + Seconds(*duration) + " s is before the checkpoint's t = " + Seconds(reached) +
                                  " s: a resumed run can only go on");
    }
    settings.duration = *duration;
  }
  CheckRunSettings(scene, settings);  // a NaN duration too; the law is registered (a library's must be loaded again)
  return settings;
}

Checkpoint CheckpointHeader(const Scene& scene, const std::string& scene_as_named, const RunSettings& settings, double every,
                            bool allow_scene_libraries, const Checkpoint* resumed) {
  Checkpoint c;
  c.scene_path = resumed ? resumed->scene_path : scene_as_named;
  c.working_directory = resumed ? resumed->working_directory : std::filesystem::current_path().string();
  c.scene_fnv1a64 = scene.fnv1a64();
  c.allow_scene_libraries = allow_scene_libraries;
  c.settings = settings;
  c.checkpoint_every = resumed ? resumed->checkpoint_every : every;
  return c;
}

RunSession::RunSession(const Scene& scene, const RunSettings& settings, const Checkpoint* resume, const std::string& resume_name)
    : scene_(scene), settings_(settings), resume_(resume), simulation_(MakeSimulation(scene, settings)) {
  if (!resume) return;
  try {
    simulation_->SetState(resume->simulation);
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(resume_name + ": " + e.what());
  }
}

void RunSession::SetCheckpoints(Checkpoint header, std::function<void(Checkpoint&)> write) {
  header_ = std::move(header);
  write_ = std::move(write);
}

RunResult RunSession::Execute(SampleSink* sink, RunOptions options) {
  options.resume = resume_ ? &resume_->runner : nullptr;
  options.checkpoint = nullptr;
  if (write_) {
    options.checkpoint = [this](const Simulation& s, const RunnerState& runner) {
      header_.simulation = s.GetState();
      header_.runner = runner;
      write_(header_);
    };
  }
  return RunSimulation(*simulation_, scene_, settings_, sink, options);
}

}  // namespace flotilla
