// The run's metrics against what they are sums of: IAE, ISE and the settled RMS error from the
// samples, control effort and peaks from every step's input, the closest approach against every
// pair, and the settle thresholds a scene asks for.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "flotilla/runner.h"
#include "flotilla/simulation.h"
#include "test_support.h"

namespace flotilla {
namespace {

const std::string kV0 = "<numeric name=\"flotilla/v0\" data=\"0.4 0.1\"/>";

std::string PaperSceneWith(const std::string& extra) {
  return testing::WriteTempXml(testing::ShippedSceneWith("paper_four_usv.xml", kV0, kV0 + extra));
}

// every sample, kept
class Keep final : public SampleSink {
 public:
  void Write(double t, const std::vector<AgentSample>& samples) override {
    times.push_back(t);
    all.push_back(samples);
  }
  std::vector<double> times;
  std::vector<std::vector<AgentSample>> all;
};

TEST(Metrics, AreTheSumsTheySayTheyAre) {
  const Scene scene = Scene::Load(PaperSceneWith("<numeric name=\"flotilla/settle_thresholds\" data=\"0.5 0.05 0.002\"/>"
                                                 "<numeric name=\"flotilla/settling_time\" data=\"12\"/>"));
  for (const std::string law : {"velocity", "no-velocity"}) {
    RunSettings settings = RunSettings::FromScene(scene);
    settings.law = law;
    settings.duration = 20;
    settings.sample_period = settings.timestep;  // a sample at every step
    auto simulation = MakeSimulation(scene, settings);
    Keep keep;
    const RunResult r = RunSimulation(*simulation, scene, settings, &keep);
    ASSERT_EQ(r.status, RunResult::Status::kCompleted) << r.message;
    EXPECT_EQ(r.settling_time, 12);
    ASSERT_EQ(r.settle_thresholds, (std::vector<double>{0.5, 0.05, 0.002}));
    for (size_t a = 2; a < 4; ++a) {
      const AgentSummary& s = r.agents[a];
      double iae = 0, ise = 0, squares = 0, effort = 0, effort2 = 0, peak = 0;
      long settled = 0;
      std::vector<double> last_above(3, -1);
      for (size_t k = 0; k < keep.times.size(); ++k) {
        const AgentSample& x = keep.all[k][a];
        if (k > 0) {
          const double dt = keep.times[k] - keep.times[k - 1], e0 = keep.all[k - 1][a].error;
          iae += dt * (e0 + x.error) / 2;
          ise += dt * (e0 * e0 + x.error * x.error) / 2;
        }
        if (keep.times[k] >= 12) squares += x.error * x.error, ++settled;
        // the input sampled at t_k is the one the next step starts with
        if (k + 1 < keep.times.size()) {
          effort += std::fabs(x.input.T) * 1e-3;
          effort2 += x.input.F * x.input.F * 1e-3;
          peak = std::max(peak, std::fabs(x.input.F));
        }
        for (int i = 0; i < 3; ++i) {
          if (x.error >= r.settle_thresholds[i]) last_above[i] = keep.times[k];
        }
      }
      EXPECT_NEAR(s.iae, iae, 1e-12 * iae) << law;
      EXPECT_NEAR(s.ise, ise, 1e-12 * ise) << law;
      EXPECT_NEAR(s.rms_settled, std::sqrt(squares / static_cast<double>(settled)), 1e-12) << law;
      EXPECT_NEAR(s.effort_T, effort, 1e-9 * effort) << law;
      EXPECT_NEAR(s.effort_F2, effort2, 1e-9 * effort2) << law;
      EXPECT_EQ(s.step_peak_F, peak) << law;
      ASSERT_EQ(s.settle_times.size(), 3u);
      for (int i = 0; i < 3; ++i) {
        if (s.final_error >= r.settle_thresholds[i]) {
          EXPECT_FALSE(s.settle_times[i].has_value());
        } else {
          ASSERT_TRUE(s.settle_times[i].has_value()) << i;
          EXPECT_NEAR(*s.settle_times[i], last_above[i] < 0 ? 0 : last_above[i] + 1e-3, 1e-9);
        }
      }
      std::printf("%s, %s: IAE %.4f m s, ISE %.4f m^2 s, RMS after 12 s %.3e m, effort |T| %.1f N m s, peak |F| %.1f N\n",
                  law.c_str(), s.name.c_str(), s.iae, s.ise, s.rms_settled, s.effort_T, s.step_peak_F);
    }
  }
}

// steps between samples count for peaks: a coarse sample period sees less than every step
TEST(Metrics, StepPeaksAreAtLeastTheSamplesPeaks) {
  const Scene scene = Scene::Load(PaperSceneWith(""));
  RunSettings settings = RunSettings::FromScene(scene);
  settings.duration = 10;
  settings.sample_period = 0.5;
  auto simulation = MakeSimulation(scene, settings);
  const RunResult r = RunSimulation(*simulation, scene, settings, nullptr);
  for (const AgentSummary& s : r.agents) {
    EXPECT_GE(s.step_peak_F, s.peak_F) << s.name;
    EXPECT_GE(s.step_peak_T, s.peak_T) << s.name;
  }
  // and some peak falls between two samples half a second apart
  bool between = false;
  for (size_t a = 2; a < 4; ++a) {
    between = between || r.agents[a].step_peak_F > r.agents[a].peak_F || r.agents[a].step_peak_T > r.agents[a].peak_T;
  }
  EXPECT_TRUE(between);
}

TEST(Metrics, ClosestPairIsTheNearestOfAllPairs) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> x(-50, 50);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<AgentSample> samples(2 + trial);
    for (AgentSample& s : samples) s.motion.x = x(rng), s.motion.y = x(rng);
    double best = INFINITY;
    int a = -1, b = -1;
    for (size_t i = 0; i < samples.size(); ++i) {
      for (size_t j = i + 1; j < samples.size(); ++j) {
        const double d = std::hypot(samples[i].motion.x - samples[j].motion.x, samples[i].motion.y - samples[j].motion.y);
        if (d < best) best = d, a = static_cast<int>(i), b = static_cast<int>(j);
      }
    }
    const ClosestApproach c = ClosestPair(samples);
    EXPECT_EQ(c.distance, best);
    EXPECT_EQ(c.a, a);
    EXPECT_EQ(c.b, b);
  }
}

TEST(Metrics, SummaryHoldsThemAndTheKeysAreChecked) {
  const std::string scene = PaperSceneWith("<numeric name=\"flotilla/settle_thresholds\" data=\"0.5 0.05\"/>");
  const std::string out = ::testing::TempDir() + "/metrics_run";
  const testing::ShellResult run = testing::RunShell(std::string(FLOTILLA_BINARY) + " run " + scene + " --no-plots --duration 10 --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  std::ifstream file(out + "/summary.json");
  const nlohmann::json j = nlohmann::json::parse(file);
  const nlohmann::json& usv3 = j["agents"][2];
  EXPECT_TRUE(usv3["settle_times"].contains("0.5"));
  EXPECT_TRUE(usv3["settle_times"].contains("0.05"));
  EXPECT_FALSE(usv3["settle_times"].contains("0.1"));
  EXPECT_GT(usv3["iae"].get<double>(), 0);
  EXPECT_GT(usv3["effort"]["F2"].get<double>(), 0);
  EXPECT_NEAR(j["fleet"]["iae"].get<double>(), usv3["iae"].get<double>() + j["agents"][3]["iae"].get<double>(), 1e-12);
  EXPECT_EQ(j["fleet"]["settling_time"], 5);
  EXPECT_GT(j["fleet"]["closest_approach"]["distance"].get<double>(), 0);
  EXPECT_EQ(j["fleet"]["closest_approach"]["between"].size(), 2u);
  for (const auto& [key, message] : std::vector<std::pair<std::string, std::string>>{
           {"<numeric name=\"flotilla/settle_thresholds\" data=\"0.1 -0.01\"/>", "threshold -0.01 m must be > 0"},
           {"<numeric name=\"flotilla/settling_time\" data=\"-1\"/>", "-1 s must be >= 0"},
           {"<numeric name=\"flotilla/settling_time\" data=\"1 2\"/>", "has 2 numbers, needs 1"}}) {
    try {
      Scene::Load(PaperSceneWith(key));
      ADD_FAILURE() << "loaded: " << key;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << key << "\n" << e.what();
    }
  }
}

}  // namespace
}  // namespace flotilla
