// The documentation (issue 30): the site builds with Sphinx in strict mode (a broken link or a page
// in no table of contents fails it), every block marked runnable runs, and the site's search
// works from disk in Chromium. Skipped, saying why, where Sphinx or the browser is missing; on CI
// (CI=true) scripts/test installs both, and a missing one fails.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "test_support.h"

namespace flotilla {
namespace {

namespace fs = std::filesystem;

// scripts/docs' build, of a given source directory
std::string Sphinx(const std::string& source, const std::string& out) {
  return "/usr/bin/python3 -m sphinx -W --keep-going -q -b html -d " + out + ".doctrees " + source + " " + out;
}

TEST(Docs, TheSiteBuildsStrictlyAndABrokenLinkOrAnOrphanPageFailsIt) {
  FLOTILLA_REQUIRE_TOOL(testing::MissingSphinx());
  const std::string dir = testing::MakeTempDir("docs");
  testing::ShellResult r = testing::RunShell(testing::SourceDir() + "/scripts/docs " + dir + "/site");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(fs::exists(dir + "/site/index.html") && fs::exists(dir + "/site/searchindex.js"));
  // the same sources with a link to a page that is not there, and with a page no table of contents lists
  for (const bool orphan : {false, true}) {
    const std::string copy = dir + (orphan ? "/orphan" : "/broken");
    fs::copy(testing::SourceDir() + "/docs", copy, fs::copy_options::recursive);
    if (orphan) {
      std::ofstream(copy + "/orphan.md") << "# A page no table of contents lists\n";
    } else {
      std::ofstream(copy + "/limits.md", std::ios::app) << "\nSee [gone](no-such-page.md).\n";
    }
    r = testing::RunShell(Sphinx(copy, copy + "_site"));
    EXPECT_NE(r.exit_code, 0) << (orphan ? "an orphan page" : "a broken link") << " did not fail the build";
    EXPECT_NE(r.out.find(orphan ? "orphan" : "no-such-page"), std::string::npos) << r.out;
  }
}

TEST(Docs, EveryRunnableBlockRuns) {
  const testing::ShellResult r = testing::RunShell("cd " + testing::SourceDir() + " && /usr/bin/python3 docs/tools/run_blocks.py");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("ran README.md"), std::string::npos) << r.out;
  std::printf("%s", r.out.c_str());
}

TEST(Docs, TheSearchFindsAKeyAndATopicFromDisk) {
  FLOTILLA_REQUIRE_TOOL(testing::MissingSphinx());
  FLOTILLA_REQUIRE_TOOL(testing::MissingBrowser());
  const std::string dir = testing::MakeTempDir("docs_search");
  testing::ShellResult r = testing::RunShell(testing::SourceDir() + "/scripts/docs " + dir + "/site");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = testing::RunShell("node " + testing::SourceDir() + "/web/test/docs_test.mjs " + dir + "/site");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  std::printf("%s", r.out.c_str());
}

}  // namespace
}  // namespace flotilla
