// The flotilla app as a user runs it: exit codes, messages and JSON.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_support.h"

namespace flotilla {
namespace {

using Result = testing::ShellResult;

Result RunFlotilla(const std::string& arguments) { return testing::RunShell(std::string(FLOTILLA_BINARY) + " " + arguments); }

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

namespace flotilla {
namespace {

std::string TempDir(const std::string& name) {
  const std::string dir = std::filesystem::temp_directory_path() / ("flotilla_cli_" + std::to_string(getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// every row has the header's 22 fields, numbers where numbers belong (gamma: followers only;
// the saturation flags: empty without actuator models)
void ExpectParseableCsv(const std::string& path, size_t min_rows) {
  const std::vector<std::string> lines = Lines(path);
  ASSERT_GE(lines.size(), 1 + min_rows) << path;
  EXPECT_EQ(lines[0], "t,agent,role,x,y,psi,u,v,r,hx,hy,hx_des,hy_des,error,F,T,shape_error,gamma,F_saturated,T_saturated,separation,clearance");
  for (size_t i = 1; i < lines.size(); ++i) {
    std::stringstream row(lines[i] + ",");  // so that getline also yields an empty last field
    std::vector<std::string> fields;
    for (std::string f; std::getline(row, f, ',');) fields.push_back(f);
    ASSERT_EQ(fields.size(), 22u) << "line " << i + 1 << ": " << lines[i];
    EXPECT_TRUE(fields[18].empty() && fields[19].empty()) << "line " << i + 1 << ": no actuator models here";
    const bool follower = fields[2] == "follower";
    EXPECT_EQ(fields[17].empty(), !follower) << "line " << i + 1 << ": gamma is for followers";
    EXPECT_TRUE(fields[21].empty()) << "line " << i + 1 << ": no obstacles here";
    for (size_t k : {0, 3, 4, 5, 13, 14, 15, 16, 17, 20}) {
      if (k == 17 && !follower) continue;
      size_t used = 0;
      std::stod(fields[k], &used);
      ASSERT_EQ(used, fields[k].size()) << "line " << i + 1 << " field " << k;
    }
  }
}

TEST(RunCommand, WritesTrajectoryAndSummary) {
  const std::string out = TempDir("run");
  const Result r = RunFlotilla("run " + Scene("paper_four_usv.xml") + " --out " + out + " --duration 3 --law no-velocity");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("usv3"), std::string::npos) << r.out;
  ExpectParseableCsv(out + "/trajectory.csv", 4 * 301);
  EXPECT_EQ(Lines(out + "/trajectory.csv").size(), 1 + 4 * 301u);  // 0, 0.01, ... 3 s
  std::ifstream in(out + "/summary.json");
  const auto j = nlohmann::json::parse(in);
  for (const char* key : {"scene", "law", "duration", "dt", "agents"}) EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["law"], "no-velocity");
  // enough to reproduce the run from its own output
  EXPECT_EQ(j["gains"]["k1"], 0.5);
  EXPECT_EQ(j["gains"]["gamma"], 5);
  EXPECT_EQ(j["sample_period"], 0.01);
  EXPECT_EQ(j["leader_motion"], "prescribed");
  EXPECT_EQ(j["scene_fnv1a64"].get<std::string>().size(), 16u);
  EXPECT_TRUE(j.contains("flotilla_version"));
  EXPECT_NEAR(j["duration"].get<double>(), 3.0, 1e-9);
  ASSERT_EQ(j["agents"].size(), 4u);
  for (const char* key : {"name", "role", "final_error", "max_error", "settle_time_0.1", "settle_time_0.01"}) {
    EXPECT_TRUE(j["agents"][2].contains(key)) << key;
  }
  EXPECT_TRUE(j["agents"][2]["settle_time_0.01"].is_null());  // not settled in 3 s
  EXPECT_EQ(j["agents"][0]["settle_time_0.01"].get<double>(), 0.0);  // a prescribed leader
  EXPECT_EQ(j["environment"], nlohmann::json::array({"disturbance"}));
  EXPECT_EQ(j["force_terms"], nlohmann::json::array({"damping", "nonlinear_damping", "coriolis"}));
}

TEST(RunCommand, UnwritableOutputFailsClearly) {
  const Result r = RunFlotilla("run " + Scene("paper_four_usv.xml") + " --out /proc/flotilla_cannot_write --duration 1");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("/proc/flotilla_cannot_write"), std::string::npos) << r.out;
}

TEST(RunCommand, DivergenceNamesTimeAndVesselAndWritesNoSummary) {
  const std::string out = TempDir("diverge");
  const Result r = RunFlotilla("run " + Scene("paper_four_usv.xml") + " --out " + out + " --dt 1");
  EXPECT_EQ(r.exit_code, 3) << r.out;  // diverged, not failed
  EXPECT_NE(r.out.find("diverged at t = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("vessel 'usv"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out + "/summary.json"));
  ExpectParseableCsv(out + "/trajectory.csv", 4);
}

TEST(RunCommand, InterruptLeavesParseableCsvAndNoSummary) {
  const std::string out = TempDir("sigint");
  std::filesystem::create_directories(out);
  { std::ofstream(out + "/summary.json") << "{\"stale\": true}"; }  // from an earlier run
  // start a long run, wait until it has written samples, then Ctrl-C it
  const std::string script = std::string(FLOTILLA_BINARY) + " run " + Scene("lattice_twelve.xml") + " --out " + out +
                             " --duration 600 > /dev/null 2>&1 & pid=$!; "
                             "for i in $(seq 200); do f=$(ls " + out + "/.trajectory.csv.*.flotilla-tmp 2>/dev/null); "
                             "[ -n \"$f\" ] && [ $(wc -l < $f) -gt 100 ] && break; sleep 0.05; done; "
                             "kill -INT $pid; wait $pid; echo $?";
  FILE* pipe = popen(("bash -c 'set -m; " + script + "'").c_str(), "r");
  char buffer[64] = "";
  ASSERT_TRUE(fgets(buffer, sizeof(buffer), pipe));
  pclose(pipe);
  EXPECT_EQ(std::atoi(buffer), 130);
  ExpectParseableCsv(out + "/trajectory.csv", 100);
  EXPECT_FALSE(std::filesystem::exists(out + "/summary.json"));
}

TEST(CompareCommand, PaperSceneAgreesWithBoundaryLayer) {
  const Result r = RunFlotilla("compare " + Scene("paper_four_usv.xml") + " --boundary-layer 0.01 --duration 10 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_LE(j["max_deviation_m"].get<double>(), 1e-4);
  ASSERT_EQ(j["agents"].size(), 4u);
  EXPECT_TRUE(j["agents"][3].contains("max_deviation_m"));
  // a tolerance below the measured deviation fails
  const Result strict = RunFlotilla("compare " + Scene("paper_four_usv.xml") + " --duration 10 --tolerance 1e-14");
  EXPECT_EQ(strict.exit_code, 1) << strict.out;
  EXPECT_NE(strict.out.find("DISAGREE"), std::string::npos) << strict.out;
}

}  // namespace
}  // namespace flotilla

namespace flotilla {
namespace {

TEST(Help, DocumentsTheRunOutcomesExitCodes) {
  for (const char* command : {"--help", "run --help"}) {
    const Result r = RunFlotilla(command);
    EXPECT_EQ(r.exit_code, 0) << command;
    for (const char* text : {"0 completed", "1 failed", "3 diverged", "128 + n interrupted"}) {
      EXPECT_NE(r.out.find(text), std::string::npos) << command << ": " << text << "\n" << r.out;
    }
  }
}

}  // namespace
}  // namespace flotilla
