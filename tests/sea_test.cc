// Seas and hulls in closed loop: the paper's scene in a current on every engine, what the laws
// make of it, reproducibility of the random parts, and every new scene key refusing bad values.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

#include "flotilla/runner.h"
#include "flotilla/simulation.h"
#include "flotilla/waves.h"
#include "engine_comparison.h"
#include "test_support.h"

namespace flotilla {
namespace {

const std::string kV0 = "<numeric name=\"flotilla/v0\" data=\"0.4 0.1\"/>";

// the paper's scene with `sea` added to its custom elements, and every vessel type included
std::string PaperSceneWith(const std::string& sea) {
  std::string xml = testing::ShippedSceneWith("paper_four_usv.xml", kV0, kV0 + sea);
  const std::string usv = "<include file=\"../models/paper_usv.xml\"/>";
  xml.replace(xml.find(usv), usv.size(),
              usv + "<include file=\"../models/monohull_ship.xml\"/><include file=\"../models/cybership2.xml\"/>");
  return testing::WriteTempXml(xml);
}

// 0.2 m/s across the leaders' course (14.04 degrees), and a varying one
const std::string kCrossCurrent = "<numeric name=\"flotilla/current\" data=\"0.2 104.036\"/>";
const std::string kVaryingCurrent =
    "<numeric name=\"flotilla/current\" data=\"0.2 104.036\"/>"
    "<numeric name=\"flotilla/current_variation\" data=\"0.1 0.05 0 0.5 0.5\"/><numeric name=\"flotilla/seed\" data=\"7\"/>";

const std::string kJonswap = "<numeric name=\"flotilla/waves\" data=\"0.5 4 3.3 104.036\"/>";
const std::string kGustyWind =
    "<numeric name=\"flotilla/wind\" data=\"10 104.036\"/><numeric name=\"flotilla/wind_gusts\" data=\"0.2 2 0 20 0.5\"/>";

// the largest final follower error of a run of the whole scene
double FinalError(const Scene& scene, const std::string& law) {
  RunSettings settings = RunSettings::FromScene(scene);
  settings.law = law;
  auto simulation = MakeSimulation(scene, settings);
  const RunResult result = RunSimulation(*simulation, scene, settings, nullptr);
  EXPECT_EQ(result.status, RunResult::Status::kCompleted) << result.message;
  double worst = 0;
  for (const AgentSummary& a : result.agents) worst = std::max(worst, a.final_error);
  return worst;
}

// the README's robustness table: the paper's scene, 40 s, each law, in each condition
TEST(Robustness, ThePaperSceneInCurrentsWavesWindAndWithAWrongHull) {
  const std::vector<std::pair<std::string, std::string>> conditions = {
      {"none (the paper's scene)", ""},
      {"0.2 m/s cross current", kCrossCurrent},
      {"JONSWAP sea, Hs 0.5 m, Tp 4 s, abeam", kJonswap},
      {"10 m/s gusty wind abeam", kGustyWind},
      {"hull 20 % heavier and more damped than the controllers think",
       "<numeric name=\"flotilla/hull_error\" data=\"-0.1666666666666667\"/>"},
      {"controllers' hull +20 %", "<numeric name=\"flotilla/hull_error\" data=\"0.2\"/>"},
      {"controllers' hull -20 %", "<numeric name=\"flotilla/hull_error\" data=\"-0.2\"/>"},
      {"all of the sea together, hull +20 %", kVaryingCurrent + kJonswap + kGustyWind + "<numeric name=\"flotilla/hull_error\" data=\"0.2\"/>"},
  };
  for (const auto& [name, sea] : conditions) {
    const Scene scene = Scene::Load(PaperSceneWith(sea));
    for (const std::string law : {"velocity", "no-velocity"}) {
      const double error = FinalError(scene, law);
      std::printf("%-66s %-12s final error %.3e m\n", name.c_str(), law.c_str(), error);
      EXPECT_LT(error, 0.01) << name << ", " << law;
    }
  }
}

TEST(Mismatch, NoErrorIsTheTrueHullAndANominalTypeIsUsed) {
  const Scene exact = Scene::Load(PaperSceneWith("<numeric name=\"flotilla/hull_error\" data=\"0\"/>"));
  const Scene paper = Scene::Load(PaperSceneWith(""));
  EXPECT_EQ(FinalError(exact, "velocity"), FinalError(paper, "velocity"));
  // a follower whose controller thinks it is a monohull ship: the hand point stays its own
  const Scene wrong = Scene::Load(PaperSceneWith("<text name=\"usv3/nominal_hull\" data=\"monohull_ship\"/>"));
  EXPECT_EQ(wrong.nominal_hulls()[2].m11, 200);
  EXPECT_EQ(wrong.nominal_hulls()[2].l, 1.4);
  EXPECT_EQ(wrong.nominal_hulls()[3].m11, 220);
  EXPECT_EQ(wrong.vessels()[2].hull.m11, 220);
  // eight errors, each on its own parameter; leaders keep theirs under the fleet's error
  const Scene eight = Scene::Load(PaperSceneWith("<numeric name=\"usv4/hull_error\" data=\"0.1 0 0 0 0 -0.5 0 0\"/>"
                                                 "<numeric name=\"flotilla/hull_error\" data=\"0.3\"/>"));
  EXPECT_NEAR(eight.nominal_hulls()[3].m11, 242, 1e-12);
  EXPECT_NEAR(eight.nominal_hulls()[3].d22, 52.5, 1e-12);
  EXPECT_EQ(eight.nominal_hulls()[3].m22, 295);
  EXPECT_NEAR(eight.nominal_hulls()[2].m22, 295 * 1.3, 1e-9);
  EXPECT_EQ(eight.nominal_hulls()[0].m22, 295);
  // MuJoCo and the analytic model run the same mismatched controllers
  RunSettings settings = RunSettings::FromScene(wrong);
  settings.duration = 10;
  settings.boundary_layer = 0.01;
  EXPECT_LE(testing::MujocoAgainstAnalytic(wrong, settings, "usv3 assuming a monohull ship"), 1e-6);
}

// CyberShip II's nonlinear damping and non-symmetric D_L reach every engine (the vessel engine's
// small models carry the whole hull, not its nine numbers), in still water and in a sea
TEST(CyberShip2, EveryEngineMatchesTheAnalyticModelInClosedLoop) {
  const std::string scene_path = testing::SourceDir() + "/scenes/cybership2_four.xml";
  const std::string sea = "<numeric name=\"flotilla/current\" data=\"0.05 104\"/>"
                          "<numeric name=\"flotilla/waves\" data=\"0.05 1.5 3.3 104\"/><numeric name=\"flotilla/wind\" data=\"3 104\"/>";
  const std::string v0 = "<numeric name=\"flotilla/v0\" data=\"0.1 0.025\"/>";
  for (const std::string& path : {scene_path, testing::WriteTempXml(testing::ShippedSceneWith("cybership2_four.xml", v0, v0 + sea))}) {
    const Scene scene = Scene::Load(path);
    ASSERT_TRUE(scene.vessels()[2].hull.has_nonlinear_damping());
    RunSettings settings = RunSettings::FromScene(scene);
    settings.duration = 20;
    settings.boundary_layer = 0.01;
    EXPECT_LE(testing::WorstOnEveryEngine(scene, settings, path == scene_path ? "cybership2_four" : "cybership2_four in a sea"), 1e-6);
  }
}

TEST(Sea, AllOfItTogetherMujocoMatchesTheAnalyticModel) {
  const Scene scene = Scene::Load(PaperSceneWith(kVaryingCurrent + kJonswap + kGustyWind));
  RunSettings settings = RunSettings::FromScene(scene);
  settings.duration = 20;
  settings.boundary_layer = 0.01;
  EXPECT_LE(testing::WorstOnEveryEngine(scene, settings, "current, waves and wind", {"velocity"}), 1e-6);
}

TEST(Flow, MujocoMatchesTheAnalyticModelInClosedLoop) {
  const Scene scene = Scene::Load(PaperSceneWith(kVaryingCurrent));
  ASSERT_TRUE(scene.current().has_value());
  EXPECT_EQ(scene.seed(), 7u);
  RunSettings settings = RunSettings::FromScene(scene);
  settings.duration = 20;
  settings.boundary_layer = 0.01;
  EXPECT_LE(testing::WorstOnEveryEngine(scene, settings, "varying current"), 1e-6);
}

TEST(Flow, ASeedGivesOneRunOnAnyThreadCountAndAnotherSeedAnother) {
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

TEST(Flow, RunRecordsItAndSeedOverridesTheScenes) {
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
  EXPECT_FALSE(summary["hull_mismatch"].get<bool>());
  // and the wind, the waves and a mismatch
  const std::string all = PaperSceneWith(kGustyWind + kJonswap + "<numeric name=\"flotilla/hull_error\" data=\"0.2\"/>");
  const testing::ShellResult run2 =
      testing::RunShell(std::string(FLOTILLA_BINARY) + " run " + all + " --no-plots --duration 1 --out " + out + "_all");
  ASSERT_EQ(run2.exit_code, 0) << run2.out;
  std::ifstream file2(out + "_all/summary.json");
  const nlohmann::json s2 = nlohmann::json::parse(file2);
  EXPECT_EQ(s2["environment"], nlohmann::json::array({"disturbance", "wind", "waves"}));
  EXPECT_EQ(s2["wind"]["variation"]["v_max"], 20);
  EXPECT_EQ(s2["waves"]["Hs"], 0.5);
  EXPECT_EQ(s2["waves"]["harmonics"], 100);
  EXPECT_TRUE(s2["hull_mismatch"].get<bool>());
}

nlohmann::json CheckJson(const std::string& scene) {
  const testing::ShellResult r = testing::RunShell(std::string(FLOTILLA_BINARY) + " check --json " + scene + " 2>/dev/null");
  return nlohmann::json::parse(r.out);
}

// check adds what it can bound of the sea to the theorems' bound, and says what it cannot
TEST(Check, BoundsWindAndWavesAndSaysWhatItCannotBound) {
  const nlohmann::json calm = CheckJson(PaperSceneWith(""));
  const double w = calm["agents"][2]["disturbance_bound"].get<double>();
  EXPECT_EQ(calm["agents"][2]["vessel_type"], "paper_usv");
  EXPECT_TRUE(calm["agents"][2]["not_bounded"].empty());

  // wind: 1/2 rho (V_max + |v0|)^2 c A, at the gusts' largest speed
  const nlohmann::json windy = CheckJson(PaperSceneWith(kGustyWind));
  const double v = 20 + std::hypot(0.4, 0.1), q = 0.5 * 1.21 * v * v;
  const auto& wind = windy["agents"][2]["disturbance_bound_parts"]["wind_force"];
  EXPECT_NEAR(wind[0].get<double>(), q * 0.7 * 0.27, 1e-9);
  EXPECT_NEAR(wind[1].get<double>(), q * 0.8 * 0.72, 1e-9);
  EXPECT_NEAR(wind[2].get<double>(), q * 0.1 * 0.72 * 2.4, 1e-9);
  EXPECT_GT(windy["agents"][2]["disturbance_bound"].get<double>(), w);

  // waves: K times the slope's bound sum k_k A_k, the same sea as the run's (scene's seed)
  const nlohmann::json wavy = CheckJson(PaperSceneWith(kJonswap));
  const double slope = Waves(WaveSpec{0.5, 4, 3.3, 104.036 * M_PI / 180, 100}, 1).SlopeBound();
  EXPECT_NEAR(wavy["agents"][3]["disturbance_bound_parts"]["wave_force"][1].get<double>(), 1766 * slope, 1e-9);
  EXPECT_GT(wavy["agents"][3]["disturbance_bound"].get<double>(), w);

  // a current and a wrong hull: named, and the theorems cannot be checked
  const std::string both = PaperSceneWith(kCrossCurrent + "<numeric name=\"flotilla/hull_error\" data=\"0.2\"/>");
  const nlohmann::json j = CheckJson(both);
  EXPECT_EQ(j["agents"][2]["not_bounded"], nlohmann::json::array({"current", "hull mismatch"}));
  EXPECT_FALSE(j["agents"][0].contains("not_bounded"));  // leaders: no bound at all
  const testing::ShellResult strict = testing::RunShell(std::string(FLOTILLA_BINARY) + " check --strict " + both);
  EXPECT_EQ(strict.exit_code, 2) << strict.out;
  EXPECT_NE(strict.out.find("Theorems 1 and 2 for usv3: cannot be checked: check does not bound the current and the hull mismatch"),
            std::string::npos)
      << strict.out;
}

TEST(SeaKeys, EveryOneRefusesABadValue) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"<numeric name=\"flotilla/current\" data=\"-0.2 0\"/>", "'flotilla/current': speed -0.2 m/s must be in [0, 1000) m/s"},
      {"<numeric name=\"flotilla/current\" data=\"0.2\"/>", "'flotilla/current': data=\"0.2\" has 1 numbers, needs 2"},
      {"<numeric name=\"flotilla/current\" data=\"0.2 400\"/>", "direction 400 degrees must be within [-360, 360]"},
      {"<numeric name=\"flotilla/current_variation\" data=\"0.1 0.05 0 0.5 0.5\"/>",
       "'flotilla/current_variation': varies a flow that flotilla/current does not give"},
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
      {"<numeric name=\"flotilla/wind\" data=\"-3 0\"/>", "'flotilla/wind': speed -3 m/s must be in"},
      {"<numeric name=\"flotilla/wind_gusts\" data=\"0.2 2 0 20 0.5\"/>", "'flotilla/wind_gusts': varies a flow that flotilla/wind does not give"},
      {kGustyWind.substr(0, kGustyWind.find("<numeric name=\"flotilla/wind_gusts")) +
           "<numeric name=\"flotilla/wind_gusts\" data=\"0.2 2 12 20 0.5\"/>",
       "needs 0 <= v_min <= the mean speed 10 <= v_max"},
      {"<numeric name=\"flotilla/waves\" data=\"0 4 3.3 0\"/>", "Hs = 0 m must be in (0, 30]"},
      {"<numeric name=\"flotilla/waves\" data=\"0.5 0.1 3.3 0\"/>", "Tp = 0.1 s must be in [0.5, 40]"},
      {"<numeric name=\"flotilla/waves\" data=\"0.5 4 0.5 0\"/>", "gamma = 0.5 must be in [1, 20]"},
      {"<numeric name=\"flotilla/waves\" data=\"0.5 4 3.3\"/>", "has 3 numbers, needs 4"},
      {"<numeric name=\"flotilla/wave_harmonics\" data=\"50\"/>", "is for a sea that flotilla/waves does not give"},
      {kJonswap + "<numeric name=\"flotilla/wave_harmonics\" data=\"2.5\"/>", "2.5 is not an integer in [1, 10000]"},
      {kJonswap + "<numeric name=\"flotilla/wave_harmonics\" data=\"0\"/>", "0 is not an integer in [1, 10000]"},
      {"<numeric name=\"flotilla/hull_error\" data=\"-1\"/>", "'flotilla/hull_error': error -1 must be in (-1, 10]"},
      {"<numeric name=\"flotilla/hull_error\" data=\"0.1 0.2\"/>", "has 2 numbers, needs 1 or 8"},
      {"<numeric name=\"usv3/hull_error\" data=\"0 0 0 0 0 0 0 -0.99\"/>", ""},  // loads: d23 may shrink
      {"<numeric name=\"usv3/hull_error\" data=\"0 0 0 300 0 0 0 0\"/>", "error 300 must be in (-1, 10]"},
      {"<numeric name=\"usv3/hull_error\" data=\"0 0 0 0 0 0 0 9\"/>",
       "'usv3/hull_error': gives vessel 'usv3''s controller a hull with d23 = -250 makes D indefinite"},
      {"<text name=\"usv3/nominal_hull\" data=\"catamaran\"/>",
       "'usv3/nominal_hull': 'catamaran' is not a vessel type with a hull by name (cybership2, monohull_ship, paper_usv)"},
      {"<text name=\"usv3/nominal_hull\" data=\"monohull_ship\"/><numeric name=\"usv3/hull_error\" data=\"0.1\"/>",
       "are both given: choose one"},
      {"<numeric name=\"usv3/nominal_hull\" data=\"1\"/>", "'usv3/nominal_hull': must be a <text>"},
      {"<text name=\"usv9/nominal_hull\" data=\"paper_usv\"/>", "'usv9' is not a vessel of this scene"},
  };
  for (const auto& [sea, message] : cases) {
    try {
      Scene::Load(PaperSceneWith(sea));
      if (!message.empty()) ADD_FAILURE() << "loaded: " << sea;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << sea << "\n" << e.what();
    }
  }
}

}  // namespace
}  // namespace flotilla
