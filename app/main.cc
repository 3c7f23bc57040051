// The flotilla command-line app: check, run and compare scenes.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "check.h"
#include "flotilla/hydrodynamics.h"
#include "run.h"

namespace {

int Check(const std::string& path, bool json) {
  const flotilla::Scene scene = flotilla::Scene::Load(path);
  const nlohmann::json report = flotilla::CheckReport(scene);
  if (json) std::cout << report.dump(2) << "\n";
  else std::cout << flotilla::CheckText(report);
  return 0;
}

// options shared by run and compare
void AddOverrides(CLI::App* command, flotilla::Overrides* o) {
  command->add_option("--law", o->law, "control law: velocity (law 1) or no-velocity (law 2); default: the scene's")
      ->check(CLI::IsMember({"velocity", "no-velocity"}));
  command->add_option("--duration", o->duration, "simulated seconds; default: the scene's")->check(CLI::PositiveNumber);
  command->add_option("--dt", o->dt, "time step in seconds; default: the scene's (1 ms)")->check(CLI::PositiveNumber);
  command->add_option("--boundary-layer", o->boundary_layer, "use sat(x/EPS) instead of sgn; 0 for sgn")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--gamma", o->gamma, "override the law's switching gain γ")->check(CLI::NonNegativeNumber);
  command->add_flag("--no-disturbances", o->no_disturbances, "ignore the scene's disturbances w(t)");
  command->add_flag("--euler", o->euler, "MuJoCo's semi-implicit Euler instead of RK4");
}

}  // namespace

int main(int argc, char** argv) {
  flotilla::InstallMujocoErrorHandlers();
  CLI::App app{"Flotilla: angle-based formation tracking of underactuated surface vessels on MuJoCo"};
  app.require_subcommand(1);

  std::string scene_path;
  bool json = false;
  CLI::App* check = app.add_subcommand(
      "check", "Check a scene: rigidity of its formation, desired hand points, the theorems' gain "
               "conditions and the internal-stability remark. Exit code 0 when well posed.");
  check->add_option("scene", scene_path, "scene file (MJCF)")->required();
  check->add_flag("--json", json, "print one JSON object instead of text");

  flotilla::RunCommand run_command;
  CLI::App* run = app.add_subcommand("run", "Run a scene headlessly in MuJoCo; writes DIR/trajectory.csv and DIR/summary.json.");
  run->add_option("scene", run_command.scene, "scene file (MJCF)")->required();
  run->add_option("--out", run_command.out, "output directory")->required();
  run->add_option("--sample-period", run_command.overrides.sample_period, "seconds between CSV samples (default 0.01)")
      ->check(CLI::PositiveNumber);
  AddOverrides(run, &run_command.overrides);
  run->add_flag("--video", run_command.video, "also write DIR/video.mp4 (H.264, yuv420p)");
  bool no_plots = false;
  run->add_flag("--no-plots", no_plots, "skip DIR/trajectories.png and DIR/errors.png");
  run->add_option("--width", run_command.video_settings.width, "video width in pixels (even; default 1280)")
      ->check(CLI::PositiveNumber);
  run->add_option("--height", run_command.video_settings.height, "video height in pixels (even; default 720)")
      ->check(CLI::PositiveNumber);
  run->add_option("--fps", run_command.video_settings.fps, "video frames per second (default 30)")->check(CLI::PositiveNumber);
  run->add_option("--encoder", run_command.video_settings.encoder, "libavcodec H.264 encoder (default libx264)");
  run->add_option("--preset", run_command.video_settings.preset, "encoder speed preset (default veryfast)");

  flotilla::CompareCommand compare_command;
  CLI::App* compare = app.add_subcommand(
      "compare", "Run the scene's closed loop in MuJoCo and on the analytic model with identical controllers; "
                 "report the largest hand-point deviation. Exit code 1 above the tolerance.");
  compare->add_option("scene", compare_command.scene, "scene file (MJCF)")->required();
  compare->add_option("--tolerance", compare_command.tolerance, "largest allowed deviation in m (default 1e-4)")
      ->check(CLI::PositiveNumber);
  compare->add_flag("--json", compare_command.json, "print one JSON object instead of text");
  AddOverrides(compare, &compare_command.overrides);

  CLI11_PARSE(app, argc, argv);
  try {
    if (check->parsed()) return Check(scene_path, json);
    if (run->parsed()) {
      run_command.plots = !no_plots;
      return flotilla::Run(run_command);
    }
    if (compare->parsed()) return flotilla::Compare(compare_command);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flotilla: %s\n", e.what());
    return 1;
  }
  return 0;
}
