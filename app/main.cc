// The flotilla command-line app: check, run and compare scenes.
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <limits>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "flotilla/check_report.h"
#include "flotilla/generate.h"
#include "flotilla/hydrodynamics.h"
#include "flotilla/law_library.h"
#include "flotilla/law_registry.h"
#include "flotilla/limits.h"
#include "flotilla/output_file.h"
#include "flotilla/settings.h"
#include "flotilla/figures.h"
#include "run.h"

namespace {

int Check(const std::string& path, const flotilla::LoadOptions& load, bool json, bool strict) {
  const flotilla::Scene scene = flotilla::Scene::Load(path, {}, load);
  const double checked = flotilla::CheckFirstStep(scene);
  const nlohmann::json report = flotilla::CheckReport(scene, checked);
  if (json) std::cout << report.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  else std::cout << flotilla::CheckText(report);
  return strict && !report["guarantees"]["all_hold"].get<bool>() ? flotilla::exit_status::kStrict
                                                                 : flotilla::exit_status::kCompleted;
}

std::string Text(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

// a finite real number in [lo, hi] (CLI11's ranges print 309-digit bounds and take "nan")
CLI::Validator Real(double lo, double hi, bool exclude_lo = false) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        errno = 0;
        char* end = nullptr;
        const double x = std::strtod(text.c_str(), &end);
        if (text.empty() || end == text.c_str() || *end != '\0') return "'" + text + "' is not a number";
        if (!std::isfinite(x) || errno == ERANGE) return "'" + text + "' is not a finite number in range";
        if (x < lo || x > hi || (exclude_lo && x == lo)) {
          return "'" + text + "' is outside " + std::string(exclude_lo ? "(" : "[") + Text(lo) + ", " + Text(hi) + "]";
        }
        return "";
      },
      exclude_lo ? "REAL > " + Text(lo) : "REAL >= " + Text(lo));
}

CLI::Validator Integer(long lo, long hi) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        errno = 0;
        char* end = nullptr;
        const long x = std::strtol(text.c_str(), &end, 10);
        if (text.empty() || end == text.c_str() || *end != '\0') return "'" + text + "' is not a whole number";
        if (errno == ERANGE || x < lo || x > hi) {
          return "'" + text + "' is outside " + std::to_string(lo) + " to " + std::to_string(hi);
        }
        return "";
      },
      "INT in " + std::to_string(lo) + ".." + std::to_string(hi));
}

constexpr double kBig = flotilla::limits::kMaxMagnitude;

// what was printed must have arrived: a full disk or a closed pipe on stdout is a failure too
int CheckedExit(int code) {
  std::cout.flush();
  const bool failed = !std::cout || std::fflush(stdout) != 0 || std::ferror(stdout);
  if (failed) {
    std::fprintf(stderr, "flotilla: writing to standard output failed: %s\n", std::strerror(errno));
    return code == 0 ? 1 : code;
  }
  return code;
}

// the run settings' options, shared by run and compare: one per setting of the schema
// (settings.h), with its help and its range
void AddOverrides(CLI::App* command, flotilla::Overrides* o, bool with_sample_period) {
  using flotilla::SettingSpec;
  for (const SettingSpec& spec : flotilla::RunSettingSchema()) {
    if (spec.option.empty() || (spec.name == "sample_period" && !with_sample_period)) continue;
    std::string help = spec.doc;
    if (spec.name == "law") {
      std::string laws;
      for (const std::string& name : flotilla::LawNames()) laws += (laws.empty() ? "" : ", ") + name;
      help += " (registered: " + laws + ")";
    }
    if (!spec.unit.empty()) help += "; in " + spec.unit;
    if (spec.type != SettingSpec::Type::kBool) help += "; default: " + spec.default_value;
    if (!spec.depends.empty()) help += "; " + spec.depends;
    switch (spec.type) {
      case SettingSpec::Type::kBool:
        command->add_flag(spec.option, o->flags[spec.name], help);
        break;
      case SettingSpec::Type::kGains:
        command->add_option(spec.option, o->gains, help + "; NAME=VALUE, repeatable")->allow_extra_args(false);
        break;
      case SettingSpec::Type::kNumber:
      case SettingSpec::Type::kOptionalNumber:
        command->add_option(spec.option, o->values[spec.name], help)->check(Real(spec.lo, spec.hi, spec.lo_open));
        break;
      case SettingSpec::Type::kInteger:
        command->add_option(spec.option, o->values[spec.name], help)
            ->check(Integer(static_cast<long>(spec.lo), static_cast<long>(spec.hi)));
        break;
      case SettingSpec::Type::kText: {
        CLI::Option* option = command->add_option(spec.option, o->values[spec.name], help);
        if (!spec.choices.empty()) option->check(CLI::IsMember(spec.choices));
        break;  // a law is checked once the law libraries are loaded
      }
    }
  }
}

// one path per --law-library, so that the scene after it stays the scene
void AddLawLibraries(CLI::App* command, std::vector<std::string>* libraries, flotilla::LoadOptions* load) {
  command->add_option("--law-library", *libraries, "load a law library (law_api.h) before the scene; repeatable")
      ->allow_extra_args(false);
  command->add_flag("--allow-scene-libraries", load->allow_scene_libraries,
                    "load the law libraries the scene names (flotilla/law_library): native code, refused without this");
}

}  // namespace

int main(int argc, char** argv) {
  flotilla::InstallMujocoErrorHandlers();
  std::signal(SIGPIPE, SIG_IGN);  // a closed stdout is an error we report, not a death mid-commit
  CLI::App app{"Flotilla: angle-based formation tracking of underactuated surface vessels on MuJoCo"};
  app.require_subcommand(1);
  const std::string exit_status =
      "Exit status: 0 completed; 1 failed (a bad scene or option, a write error, a MuJoCo error, a replaced "
      "MuJoCo callback; for compare also a deviation above the tolerance); 2 check --strict with a guarantee that "
      "does not hold; 3 diverged (the time and the vessel are named); 4 collided (flotilla/on_collision stop: the pair and the time are named); 100-127 the command line itself (CLI11); 128 + n "
      "interrupted by signal n (130 Ctrl-C, 143 SIGTERM, 129 SIGHUP).";
  app.footer(exit_status);

  std::string scene_path;
  bool json = false, strict = false;
  std::vector<std::string> law_libraries;
  CLI::App* check = app.add_subcommand(
      "check", "Check a scene: rigidity of its formation, desired hand points, the theorems' gain "
               "conditions and the internal-stability remark, and that a first step stays finite. Exit code 0 when "
               "well posed (even when a guarantee does not hold: --strict makes that exit code 2), 1 when not.");
  check->add_option("scene", scene_path, "scene file (MJCF)")->required();
  check->add_flag("--json", json, "print one JSON object instead of text");
  flotilla::LoadOptions check_load;
  AddLawLibraries(check, &law_libraries, &check_load);
  check->add_flag("--strict", strict, "exit 2 when Theorem 1 or 2 or the internal-stability remark does not hold");

  flotilla::RunCommand run_command;
  CLI::App* run = app.add_subcommand("run", "Run a scene headlessly in MuJoCo; writes DIR/trajectory.csv and DIR/summary.json.");
  run->footer(exit_status);
  CLI::Option* run_scene = run->add_option("scene", run_command.scene, "scene file (MJCF)");
  CLI::Option* run_out = run->add_option("--out", run_command.out, "output directory");
  CLI::Option* resume = run->add_option("--resume", run_command.resume,
                                        "go on with the run in DIR from its checkpoint.bin (its scene and settings; "
                                        "--duration extends it): the same outputs as a run never stopped");
  run->add_option("--checkpoint-every", run_command.checkpoint_every,
                  "write DIR/checkpoint.bin every S simulated seconds, at a stop and at the end, so that --resume "
                  "can go on after a kill")
      ->check(Real(0, kBig, true));
  run_scene->excludes(resume);
  run_out->excludes(resume);
  AddOverrides(run, &run_command.overrides, true);
  AddLawLibraries(run, &law_libraries, &run_command.load);
  run->add_flag("--video", run_command.video, "also write DIR/video.mp4 (H.264, yuv420p)");
  bool no_replay = false;
  run->add_flag("--no-replay", no_replay, "skip DIR/replay.html (the run in a browser)");
  run->add_flag("--mcap", run_command.mcap,
                "also write DIR/run.mcap for Foxglove or Lichtblick (JSON messages, Foxglove's schemas; not with checkpoints)");
  bool no_plots = false;
  run->add_flag("--no-plots", no_plots, "skip the figures (DIR/trajectories.png, errors.png, ...)");
  std::string figure_formats = "png";
  run->add_option("--figures", figure_formats, "the figures' formats, from png, svg, pdf (default png), e.g. png,svg,pdf");
  using flotilla::VideoSettings;
  run->add_option("--width", run_command.video_settings.width, "video width in pixels (even; default 1280)")
      ->check(Integer(VideoSettings::kMinSize, VideoSettings::kMaxWidth));
  run->add_option("--height", run_command.video_settings.height, "video height in pixels (even; default 720)")
      ->check(Integer(VideoSettings::kMinSize, VideoSettings::kMaxHeight));
  run->add_option("--fps", run_command.video_settings.fps, "video frames per second (default 30)")
      ->check(Integer(1, VideoSettings::kMaxFps));
  run->add_option("--encoder", run_command.video_settings.encoder, "libavcodec H.264 encoder (default libx264)");
  run->add_option("--preset", run_command.video_settings.preset, "encoder speed preset (default veryfast)");
  run->add_option("--test-raise-after-simulation", run_command.raise_after_simulation,
                  "for tests: raise this signal when the simulation has finished")
      ->check(CLI::IsMember({"INT", "TERM", "HUP"}))
      ->group("");  // hidden from --help

  bool settings_json = false;
  CLI::App* settings = app.add_subcommand("settings", "List the run settings: the options of run and compare, Python's "
                                                      "Scene.set / run keywords, a study's parameters.");
  settings->add_flag("--json", settings_json, "print a JSON array instead of text");

  bool law_info_json = false;
  std::string law_info_name;
  CLI::App* law_info = app.add_subcommand("law-info", "List the formation laws (or the one named): the family each is of, what it "
                                                      "measures of its neighbours, in which frame, the motions of the formation "
                                                      "it is invariant to, and its gains with their defaults.");
  law_info->add_option("law", law_info_name, "a registered law's name");
  law_info->add_flag("--json", law_info_json, "print JSON instead of text");
  law_info->add_option("--law-library", law_libraries, "load a law library (law_api.h) first; repeatable")->allow_extra_args(false);

  flotilla::PlotCommand plot_command;
  CLI::App* plot = app.add_subcommand(
      "plot", "Draw a finished run's figures again from DIR/trajectory.csv and DIR/summary.json (into DIR), or, given "
              "several run directories, their tracking errors on one figure (comparison_errors*.png, in the current "
              "directory or --out). Needs gnuplot.");
  plot->footer(exit_status);
  plot->add_option("dirs", plot_command.dirs, "run directories")->required();
  plot->add_option("--out", plot_command.out, "where the figures go (default: DIR for one run, else .)");
  plot->add_option("--figures", plot_command.formats, "formats, from png, svg, pdf (default png)");

  flotilla::RunFilesCommand replay_command, export_command;
  CLI::App* replay = app.add_subcommand(
      "replay", "Write DIR/replay.html again from a finished run's files (DIR/trajectory.csv, DIR/summary.json and the scene "
                "the summary names, as it was): one page that opens from disk in a browser, offline.");
  CLI::App* export_ = app.add_subcommand(
      "export", "Write a finished run's files in another format: --mcap writes DIR/run.mcap (Foxglove, Lichtblick), "
                "the same as flotilla run --mcap would have.");
  export_->add_flag("--mcap", export_command.mcap, "write DIR/run.mcap")->required();
  for (auto [command, options] : {std::pair{replay, &replay_command}, {export_, &export_command}}) {
    command->add_option("dir", options->dir, "a finished run's directory")->required();
    command->add_option("--scene", options->scene, "the run's scene file, when it is not where the summary says");
    AddLawLibraries(command, &law_libraries, &options->load);
  }

  flotilla::CompareCommand compare_command;
  CLI::App* compare = app.add_subcommand(
      "compare", "Run the scene's closed loop in MuJoCo and on the analytic model with identical controllers; "
                 "report the largest hand-point deviation. Exit code 1 above the tolerance.");
  compare->add_option("scene", compare_command.scene, "scene file (MJCF)")->required();
  compare->add_option("--tolerance", compare_command.tolerance, "largest allowed deviation in m (default 1e-4)")
      ->check(Real(0, kBig, true));
  compare->add_flag("--json", compare_command.json, "print one JSON object instead of text");
  AddOverrides(compare, &compare_command.overrides, false);
  AddLawLibraries(compare, &law_libraries, &compare_command.load);

  flotilla::SweepCommand sweep_command;
  CLI::App* sweep = app.add_subcommand(
      "sweep", "Run a study (a JSON file: a base scene, parameters on a grid or drawn at random, metrics) into DIR: "
               "DIR/results.csv (one row per run), DIR/study.json and DIR/plots. Resumable: run it again to do the runs "
               "that are missing. Under mpirun / srun the runs are spread over the processes.");
  sweep->footer(exit_status);
  sweep->add_option("study", sweep_command.study, "study file (JSON)")->required();
  sweep->add_option("--out", sweep_command.out, "output directory")->required();
  sweep->add_option("--threads", sweep_command.threads, "runs at a time in this process (default 1)")->check(Integer(1, 256));
  sweep->add_option("--rank0-threads", sweep_command.rank0_threads,
                    "under MPI: rank 0's own runs at a time (default: --threads; 0: it only hands out runs)")
      ->check(Integer(0, 256));
  sweep->add_option("--runs", sweep_command.runs, "FIRST:END: only these runs (a part of a split study)");
  sweep->add_option("--merge", sweep_command.merge, "take in the rows of a part's directory first (repeatable)")
      ->allow_extra_args(false);
  sweep->add_flag("--restart", sweep_command.restart, "discard the results of another (or a changed) study in DIR");
  bool no_sweep_plots = false;
  sweep->add_flag("--no-plots", no_sweep_plots, "skip DIR/plots");
  sweep->add_flag("--test-instant-runs", sweep_command.instant, "benchmarks: runs that simulate nothing")->group("");
  AddLawLibraries(sweep, &law_libraries, &sweep_command.load);

  flotilla::GenerateOptions generate_options;
  std::string generate_out;
  CLI::App* generate = app.add_subcommand("generate", "Write an angle-rigid scene of N vessels (a triangulated nominal shape).");
  generate->add_option("--vessels", generate_options.vessels, "number of vessels")->required()->check(Integer(3, 100000));
  generate->add_option("--shape", generate_options.shape, "lattice, ring or random")
      ->check(CLI::IsMember({"lattice", "ring", "random"}));
  generate->add_option("--leaders", generate_options.leaders,
                       "number of leaders (default: one per ten vessels, at least 2, spread over the shape)")
      ->check(Integer(2, 100000));
  generate->add_option("--seed", generate_options.seed, "random seed (default 1)")
      ->check(Integer(0, std::numeric_limits<long>::max()));
  generate->add_option("--type", generate_options.vessel_type, "vessel type from models/ (default paper_usv)")
      ->check(CLI::IsMember({"paper_usv", "monohull_ship"}));
  generate->add_option("--out", generate_out, "scene file to write")
      ->required()
      ->check(CLI::Validator([](std::string& s) { return s.empty() ? std::string("the path is empty") : std::string(); }, "FILE"));

  // a word that is no command gets its name said, not CLI11's "A subcommand is required"
  if (argc > 1 && argv[1][0] != '-') {
    try {
      app.get_subcommand(argv[1]);
    } catch (const CLI::OptionNotFound&) {
      // the commands as defined, so that the list cannot go stale
      std::string names;
      const auto commands = app.get_subcommands([](const CLI::App*) { return true; });
      for (size_t i = 0; i < commands.size(); ++i) {
        names += (i == 0 ? "" : i + 1 == commands.size() ? " or " : ", ") + commands[i]->get_name();
      }
      std::fprintf(stderr, "flotilla: '%s' is not a command: %s (flotilla --help)\n", argv[1], names.c_str());
      return static_cast<int>(CLI::ExitCodes::ExtrasError);
    }
  }
  CLI11_PARSE(app, argc, argv);
  try {
    for (const std::string& library : law_libraries) flotilla::LoadLawLibrary(library);
    if (check->parsed()) return CheckedExit(Check(scene_path, check_load, json, strict));
    if (run->parsed()) {
      if (run_command.resume.empty() && (run_command.scene.empty() || run_command.out.empty())) {
        std::fprintf(stderr, "flotilla run: a scene and --out DIR are required (or --resume DIR)\n");
        return static_cast<int>(CLI::ExitCodes::RequiredError);
      }
      run_command.plots = !no_plots;
      run_command.replay = !no_replay;
      run_command.figure_formats = flotilla::ParseFigureFormats(figure_formats);
      return CheckedExit(flotilla::Run(run_command));
    }
    if (settings->parsed()) return CheckedExit(flotilla::PrintSettings(settings_json));
    if (law_info->parsed()) return CheckedExit(flotilla::PrintLawInfo(law_info_name, law_info_json));
    if (plot->parsed()) return CheckedExit(flotilla::Plot(plot_command));
    if (replay->parsed()) return CheckedExit(flotilla::Replay(replay_command));
    if (export_->parsed()) return CheckedExit(flotilla::Export(export_command));
    if (compare->parsed()) return CheckedExit(flotilla::Compare(compare_command));
    if (sweep->parsed()) {
      sweep_command.plots = !no_sweep_plots;
      return CheckedExit(flotilla::Sweep(sweep_command));
    }
    if (generate->parsed()) {
      // models/ relative to where the scene goes
      const std::filesystem::path out = std::filesystem::absolute(generate_out);
      const std::filesystem::path models = std::filesystem::canonical(std::filesystem::path(FLOTILLA_MODELS_DIR));
      generate_options.models_dir = std::filesystem::relative(models, out.parent_path()).string();
      flotilla::CheckReplaceable(out.string());  // before the work, not only at the end
      const std::string xml = flotilla::GenerateScene(generate_options);
      flotilla::WriteFileAtomically(out.string(), xml);
      std::printf("wrote %s (%d vessels, %s)\n", out.c_str(), generate_options.vessels, generate_options.shape.c_str());
      return CheckedExit(0);
    }
  } catch (const flotilla::DivergenceError& e) {
    std::fprintf(stderr, "flotilla: %s\n", e.what());
    return flotilla::exit_status::kDiverged;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flotilla: %s\n", e.what());
    return flotilla::exit_status::kFailed;
  } catch (...) {
    std::fprintf(stderr, "flotilla: failed with an exception that is not a std::exception\n");
    return flotilla::exit_status::kFailed;
  }
  return 0;
}
