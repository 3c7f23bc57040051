// `flotilla run` and `flotilla compare`.
#ifndef FLOTILLA_APP_RUN_H_
#define FLOTILLA_APP_RUN_H_

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "flotilla/encoders.h"
#include "flotilla/runner.h"

namespace flotilla {

// the command line's overrides of a scene's settings
struct Overrides {
  std::optional<std::string> law;
  std::optional<double> duration, dt, boundary_layer, gamma, sample_period;
  bool no_disturbances = false;
  bool euler = false;
  int threads = 1;
  std::string engine = "vessels";
};
RunSettings ApplyOverrides(const Scene& scene, const Overrides& overrides);

struct RunCommand {
  std::string scene;
  std::string out;
  Overrides overrides;
  bool video = false;
  bool plots = true;
  VideoSettings video_settings;
  std::string raise_after_simulation;  // tests only: INT, TERM or HUP raised when the loop ends
};
int Run(const RunCommand& command);

struct CompareCommand {
  std::string scene;
  Overrides overrides;
  double tolerance = 1e-4;
  bool json = false;
};
int Compare(const CompareCommand& command);

nlohmann::json SummaryJson(const Scene& scene, const RunSettings& settings, const RunResult& result);

}  // namespace flotilla

#endif  // FLOTILLA_APP_RUN_H_
