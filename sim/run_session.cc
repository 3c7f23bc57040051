#include "flotilla/run_session.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "flotilla/hash.h"
#include "flotilla/output_file.h"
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
  // its settings as the schema sets them: the same run's, from the same scene
  RunSettings settings = RunSettings::FromScene(scene);
  for (const auto& [setting, value] : checkpoint.settings) {
    try {
      SetRunSetting(scene, &settings, setting, value);
    } catch (const std::invalid_argument& e) {
      throw CheckpointError(name + ": its setting " + setting + ": " + e.what());
    }
  }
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
  c.settings = RunSettingValues(scene, settings);
  c.checkpoint_every = resumed ? resumed->checkpoint_every : every;
  return c;
}

namespace {
// the engine's refusals of the scene's settings (a safety range too short, ...) name the scene
std::unique_ptr<Simulation> MakeNamed(const Scene& scene, const RunSettings& settings) {
  try {
    return MakeSimulation(scene, settings);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    if (what.rfind(scene.path() + ":", 0) == 0) throw;
    throw std::invalid_argument(scene.path() + ": " + what);
  }
}
}  // namespace

RunSession::RunSession(const Scene& scene, const RunSettings& settings, const Checkpoint* resume, const std::string& resume_name)
    : scene_(scene), settings_(settings), resume_(resume), simulation_(MakeNamed(scene, settings)) {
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

void RunOutputs::Add(Output output) { outputs_.push_back(std::move(output)); }

void RunOutputs::WriteWithSeparation(double t, const std::vector<AgentSample>& samples, const FleetSeparation& separation) {
  for (const Output& o : outputs_) {
    if (!o.sink) continue;
    try {
      o.sink->WriteWithSeparation(t, samples, separation);
    } catch (const OutputError&) {
      if (!write_failure_) write_failure_ = std::current_exception();
      throw;
    }
  }
}

std::string RunOutputs::Finish(const std::function<bool()>& stop) {
  for (size_t i = 0; i < outputs_.size(); ++i) {
    if (i == 0 && stop && stop()) return outputs_[0].while_finishing;
    if (outputs_[i].finish) outputs_[i].finish();
    if (stop && stop()) return outputs_[i].while_finishing;
  }
  return "";
}

void RunOutputs::Commit(bool stopped) {
  for (const Output& o : outputs_) {
    if ((!stopped || o.kept_when_stopped) && o.commit) o.commit();
  }
}

}  // namespace flotilla
