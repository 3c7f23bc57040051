// run.mcap (mcap.h, mcap_sink.h): read back by the reference reader, @mcap/core from npm
// (web/test/check_mcap.mjs): every record valid, the indexes lead to every message, and each
// agent's values equal the CSV's.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "test_support.h"

namespace flotilla {
namespace {

TEST(Mcap, TheReferenceReaderReadsEveryRecordAndTheCsvsValues) {
  const std::string web = testing::SourceDir() + "/web";
  FLOTILLA_REQUIRE_TOOL(testing::MissingNodePackage("@mcap/core"));  // the reference reader (npm, not Debian)
  for (const std::string scene : {"paper_four_usv.xml", "harbour_island.xml", "paper_points.xml"}) {
    const std::string out = testing::MakeTempDir("mcap") + "/run";
    const testing::ShellResult run = testing::RunShell(std::string(FLOTILLA_BINARY) + " run " + testing::SourceDir() + "/scenes/" +
                                                       scene + " --duration 3 --mcap --no-plots --out " + out);
    ASSERT_EQ(run.exit_code, 0) << run.out;
    const testing::ShellResult check = testing::RunShell("node " + web + "/test/check_mcap.mjs " + out);
    EXPECT_EQ(check.exit_code, 0) << scene << ": " << check.out;
    std::printf("%s: %s", scene.c_str(), check.out.c_str());
  }
}

TEST(Mcap, IsRefusedWithCheckpointsAndLeavesNoFileWhenRefused) {
  const std::string out = testing::MakeTempDir("mcap_refused") + "/run";
  const testing::ShellResult r = testing::RunShell(std::string(FLOTILLA_BINARY) + " run " + testing::SourceDir() +
                                                   "/scenes/paper_four_usv.xml --duration 1 --mcap --checkpoint-every 0.5 --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("--mcap with --checkpoint-every or --resume"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out + "/run.mcap"));
}

}  // namespace
}  // namespace flotilla
