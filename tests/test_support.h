// Helpers shared by the tests: load MJCF from a string (as MuJoCo's own tests do), build vessels.
#ifndef FLOTILLA_TESTS_TEST_SUPPORT_H_
#define FLOTILLA_TESTS_TEST_SUPPORT_H_

#include <mujoco/mujoco.h>

#include <cstdlib>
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

// A fresh directory under the test's temporary directory, named "<name>_XXXXXX" (mkdtemp).
std::string MakeTempDir(const std::string& name);

// Why a test that needs a tool the suite installs (Chromium, an npm package of web/, Sphinx)
// cannot run here, or empty when it can.
std::string MissingNodePackage(const std::string& package);  // web/node_modules/<package>
std::string MissingBrowser();  // Chromium (FLOTILLA_CHROMIUM, else /usr/bin/chromium) and puppeteer-core
std::string MissingSphinx();   // Debian's python3-sphinx and python3-myst-parser

// The paper's disturbances on a vessel, as custom numerics.
std::string PaperDisturbance(const std::string& name);

}  // namespace flotilla::testing

// Skips the test, saying why, when `missing` (one of the Missing* above) is not empty; on CI
// (CI=true), where scripts/test installs every such tool, fails instead: there it never skips.
#define FLOTILLA_REQUIRE_TOOL(missing)                                                        \
  do {                                                                                        \
    const std::string flotilla_missing = (missing);                                           \
    if (!flotilla_missing.empty()) {                                                          \
      const char* flotilla_ci = std::getenv("CI");                                            \
      if (flotilla_ci && std::string(flotilla_ci) == "true") FAIL() << "on CI: " << flotilla_missing; \
      GTEST_SKIP() << flotilla_missing;                                                       \
    }                                                                                         \
  } while (0)

#endif  // FLOTILLA_TESTS_TEST_SUPPORT_H_
