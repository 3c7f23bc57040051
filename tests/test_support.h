// Helpers shared by the tests: load MJCF from a string (as MuJoCo's own tests do), build vessels.
#ifndef FLOTILLA_TESTS_TEST_SUPPORT_H_
#define FLOTILLA_TESTS_TEST_SUPPORT_H_

#include <mujoco/mujoco.h>

#include <memory>
#include <string>

#include "flotilla/scene.h"

namespace flotilla::testing {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

std::string SourceDir();

// a number for RecordProperty, in full precision
std::string Sci(double x);

// Loads MJCF text; "$MODELS" is replaced by the absolute path of models/. On failure returns null
// and puts MuJoCo's message in *error.
ModelPtr LoadXml(const std::string& xml, std::string* error = nullptr);

// Loads a scene from MJCF text ("$MODELS" replaced) as if it were a file in scenes/, writing none.
Scene LoadSceneXml(const std::string& xml);

// Writes MJCF text (with "$MODELS" replaced) to a fresh temporary file and returns its path. The
// file sits beside a link to models/ as the shipped scenes do, so "../models/..." resolves too.
std::string WriteTempXml(const std::string& xml);

// MJCF of one vessel body of class `type` at (x, y) with heading yaw_deg, and its two motors.
std::string VesselBody(const std::string& name, const std::string& type, double x, double y,
                       double yaw_deg);
std::string VesselMotors(const std::string& name);

// A whole model: common.xml, the shipped vessel types, the given bodies, motors and custom elements.
std::string SceneXml(const std::string& bodies, const std::string& motors,
                     const std::string& custom = "");

// The text of a shipped scene, with `from` replaced by `to` (once, which must be found).
std::string ShippedSceneWith(const std::string& scene, const std::string& from, const std::string& to);

// Runs a shell command (stdin closed); returns its exit code and what it printed (both streams).
struct ShellResult {
  int exit_code = -1;
  std::string out;
};
ShellResult RunShell(const std::string& command);

// The paper's disturbances on a vessel, as custom numerics.
std::string PaperDisturbance(const std::string& name);

}  // namespace flotilla::testing

#endif  // FLOTILLA_TESTS_TEST_SUPPORT_H_
