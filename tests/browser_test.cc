// The pages in a real browser: Debian's Chromium, headless, driven by puppeteer-core
// (web/test/*.mjs). Skipped, saying why, only where there is no browser or no web/node_modules;
// on CI (CI=true) scripts/setup installs both, and a missing one fails.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "test_support.h"

namespace flotilla {
namespace {

namespace fs = std::filesystem;

std::string Temp(const std::string& name) {
  std::string pattern = ::testing::TempDir() + "/" + name + "_XXXXXX";
  if (!mkdtemp(pattern.data())) return "";
  return pattern;
}

// why the browser tests cannot run here, or empty
std::string Missing() {
  const char* given = std::getenv("FLOTILLA_CHROMIUM");
  const std::string chromium = given && *given ? given : "/usr/bin/chromium";
  if (access(chromium.c_str(), X_OK) != 0) return chromium + " is not there (Debian's chromium; scripts/setup installs it)";
  if (!fs::exists(testing::SourceDir() + "/web/node_modules/puppeteer-core")) return "web/node_modules has no puppeteer-core (scripts/setup runs npm ci)";
  return "";
}

#define REQUIRE_BROWSER()                                                              \
  do {                                                                                 \
    const std::string missing = Missing();                                             \
    if (!missing.empty()) {                                                            \
      const char* ci = std::getenv("CI");                                              \
      if (ci && std::string(ci) == "true") FAIL() << "on CI the browser must be there: " << missing; \
      GTEST_SKIP() << missing;                                                         \
    }                                                                                  \
  } while (0)

std::string RunScene(const std::string& scene, const std::string& options) {
  const std::string out = Temp("browser") + "/" + fs::path(scene).stem().string();
  const testing::ShellResult r = testing::RunShell("cd " + testing::SourceDir() + " && " + FLOTILLA_BINARY + " run scenes/" + scene +
                                                   " --no-plots --out " + out + " " + options);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return out;
}

// the paper's run whole; a collision at the start (lattice_twelve); obstacles (harbour_island)
TEST(Browser, TheReplayShowsWhatTheCsvSays) {
  REQUIRE_BROWSER();
  const std::string dirs = RunScene("paper_four_usv.xml", "") + " " + RunScene("lattice_twelve.xml", "--duration 6") + " " +
                           RunScene("harbour_island.xml", "--duration 20");
  const testing::ShellResult r = testing::RunShell("node " + testing::SourceDir() + "/web/test/replay_test.mjs " + dirs);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  std::printf("%s", r.out.c_str());
}

// a small study of the paper's scene: a grid and random starts, two runs saved
TEST(Browser, TheStudyReportListsEveryRunAsResultsCsvHasIt) {
  REQUIRE_BROWSER();
  const std::string dir = Temp("report");
  const std::string study = dir + "/study.json";
  FILE* f = std::fopen(study.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fprintf(f, R"({"scene": "%s/scenes/paper_four_usv.xml", "seed": 7, "duration": 4, "settings": {"law": "no-velocity"},
  "grid": [{"parameter": "gamma", "values": [0, 2, 1e9]}], "samples": 3,
  "random": [{"parameter": "usv3/initial_offset", "distribution": "uniform", "low": [-3, -3, -30], "high": [3, 3, 30]}],
  "converged_below": 0.5, "metrics": ["converged", "final_error_max", "closest_approach"], "save": {"csv": [0, 4]}})",
               testing::SourceDir().c_str());
  ASSERT_EQ(std::fclose(f), 0);
  const testing::ShellResult sweep = testing::RunShell(std::string(FLOTILLA_BINARY) + " sweep " + study + " --no-plots --threads 2 --out " + dir + "/out");
  ASSERT_EQ(sweep.exit_code, 0) << sweep.out;
  ASSERT_TRUE(fs::exists(dir + "/out/runs/4/replay.html"));
  // γ = 1e9 diverges at once: those rows' reasons are quoted, with commas, as the page must read them
  ASSERT_NE(testing::RunShell("grep -c ',\"diverged at t = .*, ' " + dir + "/out/results.csv").out, "0\n");
  const testing::ShellResult r = testing::RunShell("node " + testing::SourceDir() + "/web/test/report_test.mjs " + dir + "/out");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  std::printf("%s", r.out.c_str());
}

}  // namespace
}  // namespace flotilla
