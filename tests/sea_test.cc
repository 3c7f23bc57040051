// Seas and hulls in closed loop: the paper's scene in a current on every engine, what the laws
// make of it, reproducibility of the random parts, and every new scene key refusing bad values.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

#include "flotilla/runner.h"
#include "flotilla/simulation.h"
#include "test_support.h"

namespace flotilla {
namespace {

const std::string kV0 = "<numeric name=\"flotilla/v0\" data=\"0.4 0.1\"/>";

// the paper's scene with `sea` added to its custom elements
std::string PaperSceneWith(const std::string& sea) {
  return testing::WriteTempXml(testing::ShippedSceneWith("paper_four_usv.xml", kV0, kV0 + sea));
}

// 0.2 m/s across the leaders' course (14.04 degrees), and a varying one
const std::string kCrossCurrent = "<numeric name=\"flotilla/current\" data=\"0.2 104.036\"/>";
const std::string kVaryingCurrent =
    "<numeric name=\"flotilla/current\" data=\"0.2 104.036\"/>"
    "<numeric name=\"flotilla/current_variation\" data=\"0.1 0.05 0 0.5 0.5\"/><numeric name=\"flotilla/seed\" data=\"7\"/>";

TEST(Current, MujocoMatchesTheAnalyticModelInClosedLoop) {
  const Scene scene = Scene::Load(PaperSceneWith(kVaryingCurrent));
  ASSERT_TRUE(scene.current().has_value());
  EXPECT_EQ(scene.seed(), 7u);
  RunSettings settings = RunSettings::FromScene(scene);
  settings.duration = 20;
  settings.boundary_layer = 0.01;
  for (const std::string law : {"velocity", "no-velocity"}) {
    for (const auto engine : {RunSettings::Engine::kVesselModels, RunSettings::Engine::kSingleModel}) {
      settings.law = law;
      settings.engine = engine;
      auto mujoco = MakeSimulation(scene, settings);
      auto analytic = MakeAnalyticSimulation(scene, settings);
      const std::vector<double> deviation = LargestHandPointDeviation(*mujoco, *analytic, StepCount(settings));
      const double worst = *std::max_element(deviation.begin(), deviation.end());
      std::printf("%s, %s engine, varying current: MuJoCo vs analytic %.2e m over 20 s\n", law.c_str(),
                  engine == RunSettings::Engine::kSingleModel ? "single" : "vessels", worst);
      EXPECT_LE(worst, 1e-6);
    }
  }
}

// the robustness table's current row: both laws still converge, to a few millimetres
TEST(Current, ThePaperSceneInACrossCurrent) {
  const Scene scene = Scene::Load(PaperSceneWith(kCrossCurrent));
  for (const std::string law : {"velocity", "no-velocity"}) {
    RunSettings settings = RunSettings::FromScene(scene);
    settings.law = law;
    auto simulation = MakeSimulation(scene, settings);
    const RunResult result = RunSimulation(*simulation, scene, settings, nullptr);
    ASSERT_EQ(result.status, RunResult::Status::kCompleted) << result.message;
    double worst = 0;
    for (const AgentSummary& a : result.agents) worst = std::max(worst, a.final_error);
    std::printf("%s in a 0.2 m/s cross current: final error %.3e m\n", law.c_str(), worst);
    ::testing::Test::RecordProperty(law + "_final_error_m", testing::Sci(worst));
    EXPECT_LT(worst, 0.01) << law;
  }
}

TEST(Current, ASeedGivesOneRunOnAnyThreadCountAndAnotherSeedAnother) {
  const Scene scene = Scene::Load(PaperSceneWith(kVaryingCurrent));
  auto last = [&](uint64_t seed, int threads) {
    RunSettings settings = RunSettings::FromScene(scene);
    settings.duration = 5;
    settings.seed = seed;
    settings.threads = threads;
    auto simulation = MakeSimulation(scene, settings);
    for (long k = 0; k < StepCount(settings); ++k) simulation->Step();
    std::vector<AgentSample> samples;
    simulation->Sample(&samples);
    return samples[2].motion.hand_point;
  };
  const Vec2 a = last(7, 1);
  EXPECT_EQ(a, last(7, 2));
  EXPECT_EQ(a, last(7, 1));
  EXPECT_NE(a, last(8, 1));
}

TEST(Current, RunRecordsItAndSeedOverridesTheScenes) {
  const std::string scene = PaperSceneWith(kVaryingCurrent);
  const std::string out = ::testing::TempDir() + "/sea_run";
  const testing::ShellResult run =
      testing::RunShell(std::string(FLOTILLA_BINARY) + " run " + scene + " --no-plots --duration 2 --seed 11 --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  std::ifstream file(out + "/summary.json");
  const nlohmann::json summary = nlohmann::json::parse(file);
  EXPECT_EQ(summary["seed"], 11);
  EXPECT_NEAR(summary["current"]["speed"].get<double>(), 0.2, 1e-12);
  EXPECT_NEAR(summary["current"]["direction_deg"].get<double>(), 104.036, 1e-9);
  EXPECT_EQ(summary["current"]["variation"]["interval"], 0.5);
  EXPECT_EQ(summary["environment"], nlohmann::json::array({"disturbance", "current"}));
}

TEST(SeaKeys, EveryOneRefusesABadValue) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"<numeric name=\"flotilla/current\" data=\"-0.2 0\"/>", "'flotilla/current': speed -0.2 m/s must be in [0, 1000) m/s"},
      {"<numeric name=\"flotilla/current\" data=\"0.2\"/>", "'flotilla/current': data=\"0.2\" has 1 numbers, needs 2"},
      {"<numeric name=\"flotilla/current\" data=\"0.2 400\"/>", "direction 400 degrees must be within [-360, 360]"},
      {"<numeric name=\"flotilla/current_variation\" data=\"0.1 0.05 0 0.5 0.5\"/>",
       "'flotilla/current_variation': varies a current, and flotilla/current gives none"},
      {kCrossCurrent + "<numeric name=\"flotilla/current_variation\" data=\"0 0.05 0 0.5 0.5\"/>", "mu = 0 1/s must be > 0"},
      {kCrossCurrent + "<numeric name=\"flotilla/current_variation\" data=\"0.1 -0.05 0 0.5 0.5\"/>", "sigma = -0.05 m/s must be >= 0"},
      {kCrossCurrent + "<numeric name=\"flotilla/current_variation\" data=\"0.1 0.05 0.3 0.5 0.5\"/>",
       "needs 0 <= v_min <= the mean speed 0.2 <= v_max"},
      {kCrossCurrent + "<numeric name=\"flotilla/current_variation\" data=\"0.1 0.05 0 0.1 0.5\"/>",
       "needs 0 <= v_min <= the mean speed 0.2 <= v_max"},
      {kCrossCurrent + "<numeric name=\"flotilla/current_variation\" data=\"0.1 0.05 0 0.5 0.0001\"/>",
       "interval = 0.0001 s must be at least one time step (0.001 s)"},
      {kCrossCurrent + "<numeric name=\"flotilla/current_variation\" data=\"0.1 0.05 0 0.5\"/>", "has 4 numbers, needs 5"},
      {"<numeric name=\"flotilla/seed\" data=\"-1\"/>", "'flotilla/seed': -1 is not an integer in [0, 2^53]"},
      {"<numeric name=\"flotilla/seed\" data=\"1.5\"/>", "'flotilla/seed': 1.5 is not an integer in [0, 2^53]"},
      {"<numeric name=\"flotilla/curent\" data=\"0.2 0\"/>", "did you mean 'flotilla/current'"},
  };
  for (const auto& [sea, message] : cases) {
    try {
      Scene::Load(PaperSceneWith(sea));
      ADD_FAILURE() << "loaded: " << sea;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << sea << "\n" << e.what();
    }
  }
}

}  // namespace
}  // namespace flotilla
