// The pages in a real browser: Debian's Chromium, headless, driven by puppeteer-core
// (web/test/*.mjs). Skipped, saying why, only where there is no browser or no web/node_modules;
// on CI (CI=true) scripts/test installs Chromium and scripts/setup the npm packages, and a missing one fails.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "test_support.h"

namespace flotilla {
namespace {

namespace fs = std::filesystem;

std::string RunScene(const std::string& scene, const std::string& options) {
  const std::string out = testing::MakeTempDir("browser") + "/" + fs::path(scene).stem().string();
  const testing::ShellResult r = testing::RunShell("cd " + testing::SourceDir() + " && " + FLOTILLA_BINARY + " run scenes/" + scene +
                                                   " --no-plots --out " + out + " " + options);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return out;
}

// the paper's run whole; a collision at the start (lattice_twelve); obstacles (harbour_island)
TEST(Browser, TheReplayShowsWhatTheCsvSays) {
  FLOTILLA_REQUIRE_TOOL(testing::MissingBrowser());
  const std::string dirs = RunScene("paper_four_usv.xml", "") + " " + RunScene("lattice_twelve.xml", "--duration 6") + " " +
                           RunScene("harbour_island.xml", "--duration 20");
  const testing::ShellResult r = testing::RunShell("node " + testing::SourceDir() + "/web/test/replay_test.mjs " + dirs);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  std::printf("%s", r.out.c_str());
}

// a small study of the paper's scene: a grid and random starts, two runs saved
TEST(Browser, TheStudyReportListsEveryRunAsResultsCsvHasIt) {
  FLOTILLA_REQUIRE_TOOL(testing::MissingBrowser());
  const std::string dir = testing::MakeTempDir("report");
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
