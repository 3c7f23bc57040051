// The flotilla app as a user runs it: exit codes, messages and JSON.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "test_support.h"

namespace flotilla {
namespace {

struct Result {
  int exit_code = -1;
  std::string out;  // stdout and stderr
};

Result RunFlotilla(const std::string& arguments) {
  const std::string command = std::string(FLOTILLA_BINARY) + " " + arguments + " 2>&1 < /dev/null";
  Result result;
  FILE* pipe = popen(command.c_str(), "r");
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string Scene(const std::string& name) { return testing::SourceDir() + "/scenes/" + name; }

TEST(CheckCommand, HelpExplainsUsage) {
  Result r = RunFlotilla("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("check"), std::string::npos) << r.out;
  r = RunFlotilla("check --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--json"), std::string::npos) << r.out;
}

TEST(CheckCommand, PaperSceneJson) {
  const Result r = RunFlotilla("check " + Scene("paper_four_usv.xml") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["rigid"].get<bool>());
  EXPECT_EQ(j["rank"], 4);
  EXPECT_EQ(j["expected_rank"], 4);
  ASSERT_EQ(j["lff_eigenvalues"].size(), 4u);
  for (double e : j["lff_eigenvalues"]) EXPECT_GT(e, 0);
  ASSERT_EQ(j["agents"].size(), 4u);
  EXPECT_EQ(j["agents"][2]["name"], "usv3");
  EXPECT_EQ(j["agents"][2]["role"], "follower");
  EXPECT_NEAR(j["agents"][2]["desired"][0].get<double>(), 0, 1e-9);
  EXPECT_NEAR(j["agents"][2]["desired"][1].get<double>(), 10, 1e-9);
}

TEST(CheckCommand, EveryShippedSceneIsWellPosed) {
  for (const char* name : {"paper_four_usv.xml", "lattice_twelve.xml", "heterogeneous_six.xml", "three_leaders.xml"}) {
    const Result r = RunFlotilla(std::string("check ") + Scene(name));
    EXPECT_EQ(r.exit_code, 0) << name << "\n" << r.out;
    EXPECT_NE(r.out.find("angle rigid"), std::string::npos) << r.out;
  }
}

TEST(CheckCommand, BadSceneFailsWithMessage) {
  const std::string path = testing::WriteTempXml("<mujoco><worldbody/></mujoco>");
  Result r = RunFlotilla("check " + path);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find(path), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("worldbody"), std::string::npos) << r.out;
  r = RunFlotilla("check /no/such/scene.xml");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("/no/such/scene.xml"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace flotilla
