#include "run.h"

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <set>
#include <iostream>

#include "flotilla/checkpoint.h"
#include "flotilla/run_session.h"
#include "flotilla/figures.h"
#include "flotilla/hash.h"
#include "flotilla/render_api.h"
#include "flotilla/law_registry.h"
#include "flotilla/mcap_sink.h"
#include "flotilla/output_file.h"
#include "flotilla/replay.h"
#include "flotilla/settings.h"
#include "flotilla/sweep.h"

namespace flotilla {
namespace {

// the signal that asked the run to stop, 0 while none did
std::atomic<int> g_signal{0};
extern "C" void OnSignal(int signal) { g_signal.store(signal); }

// SIGINT, SIGTERM and SIGHUP end a run the same way, at any point of it: the next whole sample
// ends the simulation, nothing else is written. A second signal of a kind kills as usual.
class ScopedSignals {
 public:
  ScopedSignals() {
    g_signal.store(0);
    struct sigaction action {};
    action.sa_handler = OnSignal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART | SA_RESETHAND;
    for (size_t i = 0; i < 3; ++i) {
      sigaction(kSignals[i], nullptr, &previous_[i]);
      // a signal ignored by whoever started us (nohup, trap '') stays ignored
      if (previous_[i].sa_handler != SIG_IGN) sigaction(kSignals[i], &action, nullptr);
    }
  }
  ~ScopedSignals() {
    for (size_t i = 0; i < 3; ++i) sigaction(kSignals[i], &previous_[i], nullptr);
  }
  ScopedSignals(const ScopedSignals&) = delete;
  ScopedSignals& operator=(const ScopedSignals&) = delete;

 private:
  static constexpr int kSignals[3] = {SIGINT, SIGTERM, SIGHUP};
  struct sigaction previous_[3];
};

const char* SignalName(int signal) {
  switch (signal) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "a signal";
  }
}

// the files a run may write, the summary first: an earlier run's are removed before a new one
// starts, and a summary must never outlive the files it describes
const std::vector<std::string> kRunOutputs = [] {
  std::vector<std::string> names = {"summary.json", "trajectory.csv", "video.mp4", "run.mcap", "replay.html", "trajectory.csv.part", "checkpoint.bin"};
  for (const std::string& f : AllFigureFileNames()) names.push_back(f);
  return names;
}();

// the figures drawn by `draw`, written (checked) into temporary files beside path_of(file), not
// yet committed; a failure leaves nothing
std::vector<std::unique_ptr<OutputFile>> DrawFigureFiles(const std::vector<std::string>& names, const std::vector<std::string>& formats,
                                                         const std::function<std::string(const std::string&)>& path_of,
                                                         const std::function<void(std::vector<FigureJob>*)>& draw) {
  std::vector<std::unique_ptr<OutputFile>> files;
  std::vector<FigureJob> jobs;
  for (const std::string& name : names) {
    FigureJob job;
    job.name = name;
    job.formats = formats;
    for (const std::string& format : formats) files.push_back(std::make_unique<OutputFile>(path_of(name + "." + format)));
    jobs.push_back(job);
  }
  draw(&jobs);
  size_t i = 0;
  for (FigureJob& job : jobs) {
    for (const std::string& format : formats) {
      files[i]->Write(job.bytes[format]);
      files[i++]->Close();
    }
  }
  return files;
}

std::string FileList(const std::vector<std::unique_ptr<OutputFile>>& files) {
  std::string list;
  for (size_t i = 0; i < files.size(); ++i) list += (i ? ", " : "") + files[i]->path();
  return list;
}

// the scene must not be among the files the run replaces
void CheckSceneIsNotAnOutput(const std::string& scene, const OutputDirectory& out, const std::vector<std::string>& names) {
  struct stat a, b;
  if (stat(scene.c_str(), &a) != 0) return;
  for (const std::string& name : names) {
    const std::string file = out.File(name);
    if (stat(file.c_str(), &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino) {
      throw OutputError("refusing to run: the scene '" + scene + "' is the output '" + file + "', which the run replaces");
    }
  }
}

nlohmann::json Optional(const std::optional<double>& x) { return x ? nlohmann::json(*x) : nlohmann::json(nullptr); }

void PrintSummary(const RunResult& r, const RunSettings& s) {
  std::printf("law %s, %.2f s simulated, dt %g s\n", s.law.c_str(), r.end_time, s.timestep);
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
  if (ReachedSecondHalf(r, s)) {
    std::printf("shape error (largest triangle-angle error): %.3e rad at the end, %.3e rad at most over the second half\n",
                r.shape_error_final, r.shape_error_late_max);
  } else {  // stopped early: there is no second half to speak of
    std::printf("shape error (largest triangle-angle error): %.3e rad at the end; the run stopped before the second "
                "half (%g s of %g s)\n", r.shape_error_final, r.end_time, s.duration);
  }
  const LawDefinition* law = FindLaw(s.law);
  if (law && law->adapts_gamma) {
    std::printf("adapted switching gains γ_i (final, largest):");
    for (const AgentSummary& a : r.agents) {
      if (a.gamma_final) std::printf(" %s %.4g, %.4g;", a.name.c_str(), *a.gamma_final, *a.gamma_max);
    }
    std::printf("\n");
  }
}

}  // namespace

bool Overrides::given(const std::string& name) const {
  if (name == "gains") return !gains.empty();
  const auto v = values.find(name);
  if (v != values.end()) return v->second.has_value();
  const auto f = flags.find(name);
  return f != flags.end() && f->second;
}

std::optional<std::string> Overrides::value(const std::string& name) const {
  const auto v = values.find(name);
  return v == values.end() ? std::nullopt : v->second;
}

RunSettings ApplyOverrides(const Scene& scene, const Overrides& o) {
  RunSettings s = RunSettings::FromScene(scene);
  // the law first: the gains given are its
  std::vector<const SettingSpec*> order;
  for (const SettingSpec& spec : RunSettingSchema()) order.push_back(&spec);
  std::stable_partition(order.begin(), order.end(), [](const SettingSpec* spec) { return spec->name == "law"; });
  for (const SettingSpec* spec : order) {
    if (!o.given(spec->name)) continue;
    SettingValue value;
    const std::string text = o.value(spec->name).value_or("");
    switch (spec->type) {
      case SettingSpec::Type::kBool:  // a flag says the opposite of the default where its name does
        value = SettingValue::Bool(spec->option.rfind("--no-", 0) != 0, spec->option);
        break;
      case SettingSpec::Type::kInteger:
        value = SettingValue::Integer(std::strtoll(text.c_str(), nullptr, 10), text);  // CLI11 checked its form and range
        break;
      case SettingSpec::Type::kNumber:
      case SettingSpec::Type::kOptionalNumber:
        value = SettingValue::Number(std::strtod(text.c_str(), nullptr), text);
        break;
      case SettingSpec::Type::kText:
        value = SettingValue::Text(text, "'" + text + "'");
        break;
      case SettingSpec::Type::kGains:
        value.kind = SettingValue::Kind::kGains;
        for (const std::string& gain : o.gains) {
          const size_t eq = gain.find('=');
          char* end = nullptr;
          const std::string number = eq == std::string::npos ? "" : gain.substr(eq + 1);
          const double x = number.empty() ? 0 : std::strtod(number.c_str(), &end);
          if (eq == std::string::npos || eq == 0 || number.empty() || *end != '\0' || !std::isfinite(x)) {
            throw std::invalid_argument("--gain '" + gain + "' is not NAME=VALUE with a finite number");
          }
          value.gains.emplace_back(gain.substr(0, eq), x);
        }
        break;
    }
    try {
      SetRunSetting(scene, &s, spec->name, value);
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      // the schema names a setting's value as Python does; here the option says which
      throw std::invalid_argument(what.rfind("law '", 0) == 0 ? "--" + what + "; a law library's laws need --law-library"
                                                              : spec->option + ": " + what);
    }
  }
  try {
    ValidateRunSettings(s);
  } catch (const std::invalid_argument& e) {
    std::string given;
    for (const char* name : {"duration", "dt", "sample_period"}) {
      if (o.given(name)) given += std::string(given.empty() ? "" : ", ") + FindRunSetting(name)->option + " " + *o.value(name);
    }
    throw std::invalid_argument(scene.path() + ": " + e.what() + (given.empty() ? "" : " (with " + given + ")"));
  }
  try {
    ControllerSettings(scene, s);  // the law's gains, as overridden, before anything starts
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(scene.path() + ": " + e.what());
  }
  return s;
}

// what a run or a comparison was: the scene and the settings it used
// FNV-1a of the scene file's bytes: which file version a summary came from
namespace {

constexpr const char* kCheckpoint = "checkpoint.bin";
constexpr const char* kCsvInProgress = "trajectory.csv.part";

// what --resume may be given besides the directory: the run's settings are its checkpoint's
void CheckResumeOptions(const RunCommand& c) {
  std::string given;
  auto add = [&](bool is_given, const std::string& name) {
    if (is_given) given += std::string(given.empty() ? "" : ", ") + name;
  };
  add(!c.scene.empty(), "a scene");
  add(!c.out.empty(), "--out");
  for (const SettingSpec& spec : RunSettingSchema()) add(spec.name != "duration" && c.overrides.given(spec.name), spec.option);
  add(c.video, "--video");
  add(c.checkpoint_every > 0, "--checkpoint-every");
  if (!given.empty()) {
    throw std::invalid_argument("--resume goes on with the run's own scene, directory and settings (its checkpoint's); only "
                                "--duration (to extend it) and the figure options may be given, not " + given);
  }
}

}  // namespace

int Run(const RunCommand& command) {
  const bool resuming = !command.resume.empty();
  if (resuming) CheckResumeOptions(command);
  if (command.checkpoint_every > 0 && command.video) {
    throw std::invalid_argument("--checkpoint-every cannot be combined with --video: a video encoder's state is not "
                                "checkpointed (draw the video with a run of its own)");
  }
  // gnuplot draws the figures after the run, from its files: a missing one stops the run before
  // it starts; one without the terminals is found beside the run (40 ms) and said at once
  const std::string gnuplot = command.plots ? FindGnuplot() : "";
  std::future<std::string> gnuplot_problem;
  if (command.plots) {
    gnuplot_problem = std::async(std::launch::async, [gnuplot] {
      std::string problem = GnuplotProblem(gnuplot);
      if (!problem.empty()) std::fprintf(stderr, "flotilla: warning: %s; the run goes on, without its figures\n", problem.c_str());
      return problem;
    });
  }
  const std::string out_path = resuming ? command.resume : command.out;
  std::unique_ptr<OutputDirectory> out_lock;
  Checkpoint checkpoint;
  std::string scene_file = command.scene, scene_name;
  LoadOptions load = command.load;
  if (resuming) {
    struct stat st;
    if (stat(out_path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
      throw CheckpointError("--resume " + out_path + ": not a run's directory");
    }
    out_lock = std::make_unique<OutputDirectory>(out_path);  // no run may write there while we read
    checkpoint = ReadCheckpointFile(out_lock->File(kCheckpoint));
    // the scene as the run named it, from where the run was started
    scene_name = checkpoint.scene_path;
    scene_file = std::filesystem::path(scene_name).is_absolute() ? scene_name : (std::filesystem::path(checkpoint.working_directory) / scene_name).string();
    // native code runs only when the user says so, now: a checkpoint file cannot allow it
    if (checkpoint.allow_scene_libraries && !load.allow_scene_libraries) {
      throw CheckpointError(out_lock->File(kCheckpoint) + ": the run was started with --allow-scene-libraries (its scene loads "
                            "native code); give --allow-scene-libraries again to resume it");
    }
  }
  const Scene scene = Scene::Load(scene_file, {}, load);
  RunSettings settings;
  if (resuming) {
    std::optional<double> duration;
    if (const auto text = command.overrides.value("duration")) duration = std::strtod(text->c_str(), nullptr);
    settings = ResumedSettings(checkpoint, scene, out_lock->File(kCheckpoint), duration, "--duration");
  } else {
    settings = ApplyOverrides(scene, command.overrides);
  }
  if (command.video) GetRenderer().check_video_settings(command.video_settings);  // size, rate, encoder and preset
  if (!resuming && command.checkpoint_every > 0 && command.checkpoint_every < settings.timestep) {
    throw std::invalid_argument("--checkpoint-every " + Optional(command.checkpoint_every).dump() + " s is shorter than the time step dt = " +
                                Optional(settings.timestep).dump() + " s");
  }
  RunSession session(scene, settings, resuming ? &checkpoint : nullptr, resuming ? out_lock->File(kCheckpoint) : "");
  ScopedSignals signals;

  // the directory, locked, without an earlier run's outputs; refuses what it must not replace
  if (!out_lock) out_lock = std::make_unique<OutputDirectory>(out_path);
  OutputDirectory& out = *out_lock;
  const double checkpoint_every = resuming ? checkpoint.checkpoint_every : command.checkpoint_every;
  std::vector<std::string> names = {"summary.json", "trajectory.csv"};  // the files it may write
  if (command.video) names.push_back("video.mp4");
  names.push_back("run.mcap");  // never an earlier run's beside this one's summary
  names.push_back("replay.html");
  if (command.mcap && checkpoint_every > 0) {
    throw std::invalid_argument("--mcap with --checkpoint-every or --resume: a run.mcap cannot be resumed yet");
  }
  if (checkpoint_every > 0) {
    names.push_back(kCsvInProgress);
    names.push_back(kCheckpoint);
  }
  // every figure file, drawn or not (which ones depends on the run and --figures): none of an
  // earlier run's, or of an earlier `plot`'s, may sit beside this run's summary
  for (const std::string& name : AllFigureFileNames()) names.push_back(name);
  CheckSceneIsNotAnOutput(scene_file, out, kRunOutputs);
  const std::string part = out.File(kCsvInProgress);
  bool renamed = false;  // a finished run's trajectory.csv, to go on with
  if (resuming) {
    // killed: the in-progress CSV; stopped by a signal, diverged or finished: the CSV under its
    // name. Everything that could refuse is checked before anything changes.
    struct stat st;
    const bool killed = lstat(part.c_str(), &st) == 0;
    const std::string source = killed ? part : out.File("trajectory.csv");
    for (const std::string& name : names) CheckReplaceable(out.File(name));
    if (const std::string problem = CsvPrefixProblem(source, checkpoint.csv_bytes, checkpoint.csv_fnv1a64); !problem.empty()) {
      throw CheckpointError(out.File(kCheckpoint) + ": cannot go on with " + source + ": " + problem);
    }
    if (!killed) {
      // the summary goes first: it must never describe files that are not all there
      if (unlink(out.File("summary.json").c_str()) != 0 && errno != ENOENT) {
        throw OutputError("cannot remove '" + out.File("summary.json") + "': " + std::strerror(errno));
      }
      if (std::rename(out.File("trajectory.csv").c_str(), part.c_str()) != 0) {
        throw OutputError("cannot rename '" + out.File("trajectory.csv") + "' to '" + part + "' to go on with it: " +
                          std::strerror(errno));
      }
      renamed = true;
    }
    out.Claim(names, kRunOutputs, {kCsvInProgress, kCheckpoint});
  } else {
    out.Claim(names, kRunOutputs);
  }
  // the video first: a bad size or a missing encoder must stop the run before it starts
  std::unique_ptr<VideoOutput> video;
  if (command.video) {
    video = GetRenderer().video(scene, out.File("video.mp4"), command.video_settings, settings.law, settings.duration);
  }
  std::unique_ptr<CsvTrajectoryWriter> csv_file;
  try {
    if (checkpoint_every <= 0) {
      csv_file = std::make_unique<CsvTrajectoryWriter>(out.File("trajectory.csv"), scene);
    } else if (resuming) {
      csv_file = std::make_unique<CsvTrajectoryWriter>(out.File("trajectory.csv"), scene, part,
                                                       static_cast<long long>(checkpoint.csv_bytes), checkpoint.csv_fnv1a64);
    } else {
      csv_file = std::make_unique<CsvTrajectoryWriter>(out.File("trajectory.csv"), scene, part, -1, 0);
    }
  } catch (...) {
    if (renamed) std::rename(part.c_str(), out.File("trajectory.csv").c_str());  // as it was
    throw;
  }
  CsvTrajectoryWriter& csv = *csv_file;
  // finished and committed in this order: the summary, last, says all are there
  RunOutputs outputs;
  outputs.Add({&csv, [&csv] { csv.Close(); }, [&csv] { csv.Commit(); }, true, "after the simulation"});
  if (video) outputs.Add({video.get(), [&video] { video->Finish(); }, [&video] { video->Commit(); }, false, "after the simulation"});
  std::unique_ptr<McapSink> mcap;
  if (command.mcap) {
    mcap = std::make_unique<McapSink>(out.File("run.mcap"), scene);
    outputs.Add({mcap.get(), [&mcap] { mcap->Finish(); }, [&mcap] { mcap->Commit(); }, false, "after the simulation"});
  }

  RunOptions options;
  options.stop = &g_signal;
  const bool terminal = isatty(STDERR_FILENO);
  if (terminal) {
    options.progress = [](double t, double end) { std::fprintf(stderr, "\r  t = %6.1f / %.1f s", t, end); };
  }
  long checkpoints_written = resuming ? 1 : 0;
  if (checkpoint_every > 0) {
    options.checkpoint_every = checkpoint_every;
    const std::string path = out.File(kCheckpoint);
    session.SetCheckpoints(CheckpointHeader(scene, command.scene, settings, checkpoint_every, load.allow_scene_libraries,
                                            resuming ? &checkpoint : nullptr),
                           [&csv, path, &checkpoints_written](Checkpoint& next) {
                             csv.Sync();  // the bytes it counts on are on disk first
                             next.csv_bytes = csv.bytes();
                             next.csv_fnv1a64 = csv.fnv1a64();
                             WriteFileAtomically(path, SerializeCheckpoint(next));
                             ++checkpoints_written;
                           });
  }
  const RunResult result = session.Execute(&outputs, options);
  if (!command.raise_after_simulation.empty()) {
    const std::string& name = command.raise_after_simulation;
    std::raise(name == "INT" ? SIGINT : name == "TERM" ? SIGTERM : SIGHUP);
  }
  if (terminal) std::fprintf(stderr, "\r%40s\r", "");

  PrintSummary(result, settings);
  switch (result.status) {
    case RunResult::Status::kCompleted:
      break;
    case RunResult::Status::kCollided:
      // a run that ended as the scene asked: its outputs are whole up to the contact
      std::fprintf(stderr, "flotilla: %s: %s (flotilla/on_collision stop)\n", scene.path().c_str(), result.message.c_str());
      break;
    case RunResult::Status::kFailed:
      if (checkpoint_every > 0 && checkpoints_written > 0) {
        csv.Keep();  // what the last checkpoint counts on
        std::fprintf(stderr, "flotilla: %s: %s; no summary written; %s holds the run up to its last checkpoint "
                     "(flotilla run --resume %s goes on from there)\n", scene.path().c_str(), result.message.c_str(),
                     out.File(kCheckpoint).c_str(), out_path.c_str());
        return exit_status::kFailed;
      }
      if (checkpoint_every > 0) unlink(part.c_str());  // ours, and no checkpoint counts on it
      // the CSV itself may be what failed: nothing is kept
      std::fprintf(stderr, "flotilla: %s: %s; nothing written\n", scene.path().c_str(), result.message.c_str());
      return exit_status::kFailed;
    case RunResult::Status::kInterrupted:
    case RunResult::Status::kDiverged:
      outputs.Commit(/*stopped=*/true);  // the CSV's whole samples up to the stop
      std::fprintf(stderr, "flotilla: %s: %s; %s holds the %ld samples up to then, no summary written\n",
                   scene.path().c_str(), result.message.c_str(), csv.path().c_str(), result.samples);
      return result.status == RunResult::Status::kInterrupted ? exit_status::kSignal + result.signal
                                                              : exit_status::kDiverged;
  }

  // a signal after the simulation: the CSV is complete, nothing else is written
  auto interrupted = [&](const std::string& when) {
    const int signal = g_signal.load();
    outputs.Commit(/*stopped=*/true);
    std::fprintf(stderr, "flotilla: %s: interrupted by %s %s; %s is complete, no video, figures or summary written\n",
                 scene.path().c_str(), SignalName(signal), when.c_str(), csv.path().c_str());
    return exit_status::kSignal + signal;
  };
  nlohmann::json summary_json = SummaryJson(scene, settings, result, scene_name);
  summary_json["trajectory"] = TrajectoryFileJson(csv.bytes(), csv.fnv1a64());
  // the figures from the CSV as written, as `flotilla plot` draws them
  std::vector<std::unique_ptr<OutputFile>> figures;
  std::string figures_failed;
  if (command.plots) {
    outputs.Add({nullptr,
                 [&] {
                   try {
                     if (const std::string problem = gnuplot_problem.get(); !problem.empty()) throw FigureError(problem);
                     const RunRecord record = ReadRun(csv.temporary_path(), summary_json,
                                                      std::filesystem::path(out_path).lexically_normal().filename().string());
                     figures = DrawFigureFiles(RunFigureNames(record), command.figure_formats, [&](const std::string& f) { return out.File(f); },
                                               [&](std::vector<FigureJob>* jobs) { DrawRunFigures(record, gnuplot, jobs); });
                   } catch (const FigureError& e) {
                     figures_failed = e.what();  // gnuplot's trouble, not the run's: its CSV and summary are kept
                     figures.clear();
                   }
                 },
                 [&figures] {
                   for (auto& f : figures) f->Commit();
                 },
                 false, "while the figures were drawn"});
  }
  // the replay page from the CSV as written, as `flotilla replay` makes it
  std::unique_ptr<OutputFile> replay;
  if (command.replay) {
    outputs.Add({nullptr,
                 [&] {
                   try {
                     replay = WriteReplay(out.File("replay.html"), scene, summary_json, csv.temporary_path());
                   } catch (const ReplayError& e) {
                     throw OutputError(out.File("replay.html") + ": " + e.what());
                   }
                 },
                 [&replay] { replay->Commit(); }, false, "while the replay was written"});
  }
  OutputFile summary(out.File("summary.json"));
  outputs.Add({nullptr,
               [&] {
                 summary.Write(summary_json.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
                 summary.Close();
               },
               [&summary] { summary.Commit(); }, false, "while finishing the outputs"});  // fsync can take seconds
  // each written and closed (a full disk shows here), a signal stopping before the next; then all
  // under their names
  if (const std::string when = outputs.Finish([] { return g_signal.load() != 0; }); !when.empty()) return interrupted(when);
  outputs.Commit();
  std::printf("wrote %s\n", csv.path().c_str());
  if (video) std::printf("wrote %s (%ld frames)\n", out.File("video.mp4").c_str(), video->frames());
  if (mcap) std::printf("wrote %s\n", out.File("run.mcap").c_str());
  if (replay) std::printf("wrote %s\n", replay->path().c_str());
  if (!figures.empty()) std::printf("wrote %s\n", FileList(figures).c_str());
  std::printf("wrote %s\n", summary.path().c_str());
  if (!figures_failed.empty()) {
    std::fprintf(stderr, "flotilla: no figures: %s; %s and %s are complete (flotilla plot %s draws them)\n", figures_failed.c_str(),
                 csv.path().c_str(), summary.path().c_str(), out_path.c_str());
    return exit_status::kFailed;
  }
  return result.status == RunResult::Status::kCollided ? exit_status::kCollided : exit_status::kCompleted;
}

int PrintSettings(bool json) {
  nlohmann::json list = nlohmann::json::array();
  for (const SettingSpec& spec : RunSettingSchema()) {
    list.push_back({{"name", spec.name}, {"option", spec.option}, {"type", TypeName(spec.type)}, {"unit", spec.unit},
                    {"range", spec.range}, {"choices", spec.choices}, {"default", spec.default_value}, {"doc", spec.doc},
                    {"depends", spec.depends}, {"study", spec.study}});
  }
  if (json) {
    std::cout << list.dump(2) << "\n";
    return exit_status::kCompleted;
  }
  for (const SettingSpec& spec : RunSettingSchema()) {
    std::printf("%-15s %-18s %-15s %s%s\n", spec.name.c_str(), spec.option.c_str(), TypeName(spec.type),
                spec.range.c_str(), spec.unit.empty() ? "" : (" " + spec.unit).c_str());
    std::printf("    %s\n    default: %s%s%s\n", spec.doc.c_str(), spec.default_value.c_str(),
                spec.depends.empty() ? "" : "; ", spec.depends.c_str());
    if (spec.study) std::printf("    a study may vary it (as %s)\n", spec.name == "gains" ? "gain/<name>" : spec.name.c_str());
  }
  return exit_status::kCompleted;
}

namespace {
std::vector<std::string> LawAgents(const LawDefinition& law) {
  std::vector<std::string> agents;
  if (law.drives_vessels) agents.push_back("vessel");
  if (law.drives_points) agents.push_back("point");
  return agents;
}
}  // namespace

int PrintLawInfo(const std::string& name, bool json) {
  std::vector<std::string> names = name.empty() ? LawNames() : std::vector<std::string>{name};
  if (!name.empty() && !FindLaw(name)) {
    std::string known;
    for (const std::string& n : LawNames()) known += (known.empty() ? "" : ", ") + n;
    std::fprintf(stderr, "flotilla law-info: no law named '%s' is registered (%s)\n", name.c_str(), known.c_str());
    return exit_status::kFailed;
  }
  nlohmann::json list = nlohmann::json::array();
  for (const std::string& n : names) {
    const LawDefinition& law = *FindLaw(n);
    list.push_back({{"name", law.name}, {"family", law.family}, {"summary", law.summary}, {"measures", law.measures},
                    {"frame", ToString(law.frame)}, {"invariant_to", law.invariant_to}, {"gains", law.gains},
                    {"defaults", law.defaults}, {"adapts_gamma", law.adapts_gamma}, {"agents", LawAgents(law)}});
  }
  if (json) {
    std::cout << (name.empty() ? list : list[0]).dump(2) << "\n";
    return exit_status::kCompleted;
  }
  for (const nlohmann::json& law : list) {
    const std::string frame = law["frame"] == "local"    ? "its own frame (no compass)"
                              : law["frame"] == "common" ? "a common frame (needs a compass)"
                                                         : "(not stated)";
    std::string gains;
    for (size_t i = 0; i < law["gains"].size(); ++i) {
      gains += (i ? " " : "") + law["gains"][i].get<std::string>();
      if (!law["defaults"].empty()) {
        char value[32];
        std::snprintf(value, sizeof(value), "=%g", law["defaults"][i].get<double>());
        gains += value;
      }
    }
    const auto text = [](const nlohmann::json& s) { return s.get<std::string>().empty() ? std::string("(not stated)") : s.get<std::string>(); };
    std::string agents;
    for (const auto& a : law["agents"]) {
      agents += std::string(agents.empty() ? "" : ", ") + (a == "vessel" ? "vessels (at the hand point)" : "point agents");
    }
    std::printf("%s\n  family:       %s\n  law:          %s\n  measures:     %s\n  frame:        %s\n  invariant to: %s\n"
                "  drives:       %s\n  gains:        %s%s\n",
                law["name"].get<std::string>().c_str(), text(law["family"]).c_str(), text(law["summary"]).c_str(),
                text(law["measures"]).c_str(), frame.c_str(), text(law["invariant_to"]).c_str(), agents.c_str(), gains.c_str(),
                law["adapts_gamma"].get<bool>() ? " (γ adapts)" : "");
  }
  return exit_status::kCompleted;
}

int Plot(const PlotCommand& command) {
  const std::vector<std::string> formats = ParseFigureFormats(command.formats);
  const std::string gnuplot = FindGnuplot();
  // legends name runs by their directories' names, or, where two share one, by the paths given
  std::map<std::string, int> named;
  for (const std::string& dir : command.dirs) ++named[std::filesystem::path(dir).lexically_normal().filename().string()];
  const std::string out = !command.out.empty() ? command.out : command.dirs.size() == 1 ? command.dirs[0] : std::string(".");
  // lock, then read: a run into a directory while we read it would leave figures of another run.
  // The output exclusively (as a run does), each input for reading (shared with other readers,
  // nothing written there); each directory once, by device and inode.
  auto identity = [](const std::string& dir) -> std::pair<dev_t, ino_t> {
    struct stat st;
    if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return {0, 0};
    return {st.st_dev, st.st_ino};
  };
  for (const std::string& dir : command.dirs) {
    // not a run's directory: said before anything is made or locked (ReadRunDirectory says why)
    struct stat st;
    const bool whole = identity(dir).second != 0 && stat((dir + "/trajectory.csv").c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
                       stat((dir + "/summary.json").c_str(), &st) == 0 && S_ISREG(st.st_mode);
    if (!whole) ReadRunDirectory(dir, "");
  }
  std::unique_ptr<OutputDirectory> out_lock = std::make_unique<OutputDirectory>(out);
  std::set<std::pair<dev_t, ino_t>> locked = {identity(out)};
  std::vector<std::unique_ptr<DirectoryReadLock>> read_locks;
  for (const std::string& dir : command.dirs) {
    const auto id = identity(dir);
    if (locked.insert(id).second) read_locks.push_back(std::make_unique<DirectoryReadLock>(dir));
  }
  std::vector<RunRecord> runs;
  for (const std::string& dir : command.dirs) {
    const bool shared = named[std::filesystem::path(dir).lexically_normal().filename().string()] > 1;
    runs.push_back(ReadRunDirectory(dir, shared ? dir : ""));
    if (!runs.back().truncation.empty()) std::fprintf(stderr, "flotilla: warning: %s\n", runs.back().truncation.c_str());
  }
  auto path_of = [&](const std::string& f) { return (std::filesystem::path(out) / f).string(); };
  std::vector<std::unique_ptr<OutputFile>> figures;
  if (runs.size() == 1) {
    figures = DrawFigureFiles(RunFigureNames(runs[0]), formats, path_of,
                              [&](std::vector<FigureJob>* jobs) { DrawRunFigures(runs[0], gnuplot, jobs); });
  } else {
    figures = DrawFigureFiles(ComparisonFigureNames(), formats, path_of,
                              [&](std::vector<FigureJob>* jobs) { DrawComparisonFigures(runs, gnuplot, jobs); });
  }
  for (auto& f : figures) f->Commit();
  std::printf("wrote %s\n", FileList(figures).c_str());
  return exit_status::kCompleted;
}

int Compare(const CompareCommand& command) {
  const Scene scene = Scene::Load(command.scene, {}, command.load);
  const RunSettings settings = ApplyOverrides(scene, command.overrides);
  const nlohmann::json j = CompareJson(scene, settings, command.tolerance);
  const bool pass = j["pass"].get<bool>();
  if (command.json) {
    std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  } else {
    std::printf("MuJoCo against the analytic model, law %s, %.1f s, dt %g s, boundary layer %g\n", settings.law.c_str(),
                settings.duration, settings.timestep, settings.boundary_layer);
    for (const auto& a : j["agents"]) {
      std::printf("  %-10s max hand-point deviation %.3e m\n", a["name"].get<std::string>().c_str(),
                  a["max_deviation_m"].get<double>());
    }
    std::printf("  overall %.3e m: %s (tolerance %g m)\n", j["max_deviation_m"].get<double>(), pass ? "agree" : "DISAGREE",
                command.tolerance);
  }
  return pass ? exit_status::kCompleted : exit_status::kFailed;
}

int Sweep(const SweepCommand& command) {
  const Study study = Study::Load(command.study, command.load);
  ScopedSignals signals;
  SweepOptions options;
  options.out = command.out;
  options.threads = command.threads;
  options.rank0_threads = command.rank0_threads;
  options.restart = command.restart;
  options.merge = command.merge;
  if (!command.runs.empty()) {
    char* end = nullptr;
    const size_t colon = command.runs.find(':');
    options.first = std::strtol(command.runs.c_str(), &end, 10);
    const bool first_ok = colon != std::string::npos && end == command.runs.c_str() + colon;
    options.end = first_ok ? std::strtol(command.runs.c_str() + colon + 1, &end, 10) : -1;
    if (!first_ok || *end != '\0' || options.first < 0 || options.end <= options.first || options.end > study.run_count()) {
      throw std::invalid_argument("--runs '" + command.runs + "' is not FIRST:END with 0 <= FIRST < END <= " +
                                  std::to_string(study.run_count()) + " (the study's runs)");
    }
  }
  options.instant = command.instant;
  options.stop = &g_signal;
  const bool mpi = LaunchedByMpi();
  if (mpi && !BuiltWithMpi()) {
    throw std::runtime_error("started by mpirun, but this Flotilla was built without MPI (scripts/setup installs "
                             "libopenmpi-dev; then rebuild)");
  }
  const bool terminal = isatty(STDERR_FILENO);
  if (terminal) {
    options.progress = [](long done, long total, long diverged, long failed, double elapsed) {
      static long first = -1;
      static double first_time = 0;
      if (first < 0) first = done, first_time = elapsed;
      const double rate = elapsed > first_time ? static_cast<double>(done - first) / (elapsed - first_time) : 0;
      const int width = 30, filled = total > 0 ? static_cast<int>(width * done / total) : width;
      char eta[32] = "-";
      if (rate > 0) std::snprintf(eta, sizeof(eta), "%.0f s", static_cast<double>(total - done) / rate);
      std::fprintf(stderr, "\r  [%.*s%*s] %ld/%ld runs (%ld diverged, %ld failed), %.1f runs/s, ETA %s   ", filled,
                   "##############################", width - filled, "", done, total, diverged, failed, rate, eta);
    };
  }
  const SweepTotals totals = mpi ? RunSweepMpi(study, options) : RunSweep(study, options);
  if (terminal) std::fprintf(stderr, "\r%100s\r", "");
  if (totals.processes == 0) return exit_status::kCompleted;  // a worker rank: rank 0 reports
  std::printf("study %s: %ld runs, %ld done before, %ld now (%ld completed, %ld diverged, %ld failed, %ld collided) in %.1f s "
              "on %d process(es) x %d thread(s)\n",
              study.path().c_str(), totals.runs, totals.done_before, totals.done, totals.completed, totals.diverged,
              totals.failed, totals.collided, totals.wall, totals.processes, command.threads);
  if (totals.interrupted) {
    const int signal = g_signal.load();
    std::fprintf(stderr, "flotilla: interrupted by %s: %s/results.journal holds the runs done; run the same command "
                 "again to do the rest\n", SignalName(signal), command.out.c_str());
    return exit_status::kSignal + signal;
  }
  if (totals.done_before + totals.done < totals.runs) {
    std::printf("%ld of the study's %ld runs are in %s/results.journal; results.csv comes when all are there (run the "
                "rest, or --merge the other parts' directories)\n", totals.done_before + totals.done, totals.runs,
                command.out.c_str());
    return exit_status::kCompleted;
  }
  std::printf("wrote %s/results.csv and %s/study.json\n", command.out.c_str(), command.out.c_str());
  std::printf("wrote %s/report.html\n", command.out.c_str());
  if (command.plots) {
    const std::string plots = StudyPlots(command.out);
    if (!plots.empty()) {
      std::fprintf(stderr, "flotilla: %s\n", plots.c_str());
      return exit_status::kFailed;
    }
    std::printf("wrote the plots in %s/plots\n", command.out.c_str());
  }
  return exit_status::kCompleted;
}

}  // namespace flotilla
