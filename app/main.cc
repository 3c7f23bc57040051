// The flotilla command-line app: check, run, compare and generate scenes.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "check.h"
#include "flotilla/hydrodynamics.h"

namespace {

int Check(const std::string& path, bool json) {
  const flotilla::Scene scene = flotilla::Scene::Load(path);
  const nlohmann::json report = flotilla::CheckReport(scene);
  if (json) std::cout << report.dump(2) << "\n";
  else std::cout << flotilla::CheckText(report);
  return 0;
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

  CLI11_PARSE(app, argc, argv);
  try {
    if (check->parsed()) return Check(scene_path, json);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flotilla: %s\n", e.what());
    return 1;
  }
  return 0;
}
