// Maneuvering leaders: prescribed leaders exactly on h_i(t) = c(t) + s(t) R(θ(t)) (h_i(0) - c(0))
// in every engine, the leaders' own triangle keeping its angles, MuJoCo against the analytic
// model, and every new scene key refusing a bad value.
#include <gtest/gtest.h>

#include <cmath>

#include "flotilla/runner.h"
#include "flotilla/simulation.h"
#include "engine_comparison.h"
#include "test_support.h"

namespace flotilla {
namespace {

const std::string kV0 = "<numeric name=\"flotilla/v0\" data=\"0.35 -0.1\"/>";

// the three-leader scene with its v0 replaced by `motion`
std::string ThreeLeadersWith(const std::string& motion) {
  return testing::WriteTempXml(testing::ShippedSceneWith("three_leaders.xml", kV0, motion));
}

const std::string kArcTurningAndBreathing =
    "<text name=\"flotilla/leader_path\" data=\"arc\"/><numeric name=\"flotilla/arc\" data=\"0.4 0.03 -0.3\"/>"
    "<numeric name=\"flotilla/rotation_rate\" data=\"0.02\"/><numeric name=\"flotilla/scale_sine\" data=\"1 0.2 0.3 0\"/>";

double Angle(const Vec2& at, const Vec2& a, const Vec2& b) {
  const Vec2 u = a - at, v = b - at;
  return std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v));
}

// records the largest distance of each leader from the similarity motion, and how far the
// leaders' triangle's angles move
class LeaderCheck final : public SampleSink {
 public:
  LeaderCheck(const Scene& scene) : scene_(scene) {
    for (int a : scene.formation().leaders()) start_.push_back(HandPoint(scene.agents()[a].initial, scene.vessels()[a].hull.l));
    for (const Vec2& h : start_) centroid_ += h / static_cast<double>(start_.size());
  }
  void Write(double t, const std::vector<AgentSample>& samples) override {
    const auto& leaders = scene_.formation().leaders();
    std::vector<Vec2> h;
    // the formula, written out here independently of leader_motion.cc
    const double s = 1 + 0.2 * std::sin(0.3 * t), theta = 0.02 * t;
    Eigen::Matrix2d R;
    R << std::cos(theta), -std::sin(theta), std::sin(theta), std::cos(theta);
    const double phi = -0.3 + 0.03 * t;
    const Vec2 c = centroid_ + 0.4 / 0.03 * Vec2(std::sin(phi) - std::sin(-0.3), std::cos(-0.3) - std::cos(phi));
    for (size_t k = 0; k < leaders.size(); ++k) {
      h.push_back(samples[leaders[k]].motion.hand_point);
      off_track = std::max(off_track, (h.back() - (c + s * R * (start_[k] - centroid_))).norm());
    }
    if (angles_.empty()) angles_ = {Angle(h[0], h[1], h[2]), Angle(h[1], h[2], h[0]), Angle(h[2], h[0], h[1])};
    const double now[3] = {Angle(h[0], h[1], h[2]), Angle(h[1], h[2], h[0]), Angle(h[2], h[0], h[1])};
    for (int i = 0; i < 3; ++i) angle_drift = std::max(angle_drift, std::fabs(now[i] - angles_[i]));
  }
  double off_track = 0, angle_drift = 0;

 private:
  const Scene& scene_;
  std::vector<Vec2> start_;
  Vec2 centroid_ = Vec2::Zero();
  std::vector<double> angles_;
};

TEST(ManeuveringLeaders, PrescribedLeadersFollowTheSimilarityMotionInEveryEngine) {
  const Scene scene = Scene::Load(ThreeLeadersWith(kArcTurningAndBreathing));
  ASSERT_EQ(scene.formation().leaders().size(), 3u);
  RunSettings settings = RunSettings::FromScene(scene);
  settings.duration = 30;
  settings.boundary_layer = 0.01;
  for (const auto engine : {RunSettings::Engine::kVesselModels, RunSettings::Engine::kSingleModel}) {
    settings.engine = engine;
    for (bool analytic : {false, true}) {
      auto simulation = analytic ? MakeAnalyticSimulation(scene, settings) : MakeSimulation(scene, settings);
      LeaderCheck check(scene);
      const RunResult result = RunSimulation(*simulation, scene, settings, &check);
      ASSERT_EQ(result.status, RunResult::Status::kCompleted) << result.message;
      std::printf("%s: leaders off their trajectory by %.2e m at most, their angles by %.2e rad; shape error %.3f rad "
                  "at most over 15-30 s, %.3f rad at 30 s\n",
                  analytic ? "analytic" : engine == RunSettings::Engine::kSingleModel ? "single" : "vessels",
                  check.off_track, check.angle_drift, result.shape_error_late_max, result.shape_error_final);
      EXPECT_LT(check.off_track, 1e-9);
      EXPECT_LT(check.angle_drift, 1e-9);
      // the followers keep up, with a lag: the paper's laws see a maneuver only as an error (on
      // this turning, rotating and breathing trajectory 0.6-1.4 m at 30 s)
      for (const AgentSummary& a : result.agents) EXPECT_LT(a.final_error, 2.0) << a.name;
    }
  }
}

TEST(ManeuveringLeaders, MujocoMatchesTheAnalyticModel) {
  const Scene scene = Scene::Load(ThreeLeadersWith(kArcTurningAndBreathing));
  RunSettings settings = RunSettings::FromScene(scene);
  settings.boundary_layer = 0.01;
  EXPECT_LE(testing::WorstOnEveryEngine(scene, settings, "three leaders on an arc, rotating and breathing"), 1e-6);
}

TEST(ManeuveringLeaders, VesselLeadersTrackTheTrajectoryWithFeedForward) {
  std::string xml = testing::ShippedSceneWith("three_leaders.xml", kV0, kArcTurningAndBreathing);
  const std::string from = "data=\"prescribed\"";
  xml.replace(xml.find(from), from.size(), "data=\"vessel\"");
  const Scene scene = testing::LoadSceneXml(xml);
  RunSettings settings = RunSettings::FromScene(scene);
  settings.duration = 30;
  auto simulation = MakeSimulation(scene, settings);
  const RunResult result = RunSimulation(*simulation, scene, settings, nullptr);
  ASSERT_EQ(result.status, RunResult::Status::kCompleted) << result.message;
  for (const AgentSummary& a : result.agents) {
    if (a.role == Role::kLeader) {
      std::printf("vessel leader %s: largest error %.3e m\n", a.name.c_str(), a.max_error);
      // 7.8e-5 m with the reference acceleration fed forward, 1.8e-4 to 2.4e-4 m without
      EXPECT_LT(a.max_error, 1e-4) << a.name;
    }
  }
}

TEST(ManeuveringLeaders, CheckSaysTheTheoremsAssumeConstantVelocity) {
  const testing::ShellResult r =
      testing::RunShell(std::string(FLOTILLA_BINARY) + " check --strict " + ThreeLeadersWith(kArcTurningAndBreathing));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("Assumption 2 (leaders at one constant velocity): the leaders maneuver"), std::string::npos) << r.out;
  const testing::ShellResult paper = testing::RunShell(std::string(FLOTILLA_BINARY) + " check --strict " +
                                                       testing::SourceDir() + "/scenes/three_leaders.xml");
  EXPECT_EQ(paper.out.find("Assumption 2"), std::string::npos) << paper.out;
}

// The paper's formation, leaders still (v0 = 0) but rotating about their centre at ω: the
// followers' steady error (largest over 60-90 s) grows with ω, about as ω² (the desired hand
// points circle with centripetal acceleration ω² r that neither law feeds forward), and tends to
// the static formation's as ω -> 0.
TEST(ManeuveringLeaders, RotatingFormationErrorGrowsWithTheRateAndVanishesWithIt) {
  const std::vector<double> rates = {0, 0.001, 0.005, 0.02, 0.05};
  for (const std::string law : {"velocity", "no-velocity"}) {
    std::vector<double> steady;
    for (double w : rates) {
      const std::string motion = "<numeric name=\"flotilla/v0\" data=\"0 0\"/>" +
                                 (w > 0 ? "<numeric name=\"flotilla/rotation_rate\" data=\"" + std::to_string(w) + "\"/>" : "");
      const Scene scene =
          testing::LoadSceneXml(testing::ShippedSceneWith("paper_four_usv.xml", "<numeric name=\"flotilla/v0\" data=\"0.4 0.1\"/>", motion));
      RunSettings settings = RunSettings::FromScene(scene);
      settings.law = law;
      settings.duration = 90;
      auto simulation = MakeSimulation(scene, settings);
      struct Late final : SampleSink {
        void Write(double t, const std::vector<AgentSample>& samples) override {
          if (t < 60) return;
          for (const AgentSample& a : samples) worst = std::max(worst, a.error);
        }
        double worst = 0;
      } late;
      const RunResult result = RunSimulation(*simulation, scene, settings, &late);
      ASSERT_EQ(result.status, RunResult::Status::kCompleted) << result.message;
      steady.push_back(late.worst);
      std::printf("%s, omega = %.3f rad/s: steady error (60-90 s) %.3e m, shape error %.3e rad\n", law.c_str(), w, late.worst,
                  result.shape_error_late_max);
    }
    for (size_t k = 3; k < rates.size(); ++k) EXPECT_GT(steady[k], steady[k - 1]) << law << " at " << rates[k];
    EXPECT_GT(steady[2], steady[1]) << law;
    EXPECT_LT(steady[1], 2 * steady[0]) << law << ": slow rotation is as good as none";
    EXPECT_GT(steady[4], 10 * steady[0]) << law;
  }
}

TEST(ManeuveringLeaders, EveryKeyRefusesABadValue) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"<text name=\"flotilla/leader_path\" data=\"spiral\"/>", "'spiral' is none of 'constant', 'arc', 'waypoints'"},
      {"<text name=\"flotilla/leader_path\" data=\"arc\"/>", "custom numeric 'flotilla/arc': missing"},
      {"<text name=\"flotilla/leader_path\" data=\"arc\"/><numeric name=\"flotilla/arc\" data=\"0 0.1 0\"/>",
       "speed 0 m/s must be in [1e-06, 1000)"},
      {"<text name=\"flotilla/leader_path\" data=\"arc\"/><numeric name=\"flotilla/arc\" data=\"0.4 0.1\"/>",
       "has 2 numbers, needs 3"},
      {kV0 + "<numeric name=\"flotilla/arc\" data=\"0.4 0.1 0\"/>", "is for flotilla/leader_path 'arc', and the path is 'constant'"},
      {"<text name=\"flotilla/leader_path\" data=\"waypoints\"/><numeric name=\"flotilla/waypoints\" data=\"0.5 30 0 30 0\"/>",
       "waypoint 2 (30, 0) is where the path already is: a segment of zero length"},
      {"<text name=\"flotilla/leader_path\" data=\"waypoints\"/><numeric name=\"flotilla/waypoints\" data=\"0.5 30\"/>",
       "needs a speed and x y pairs"},
      {"<text name=\"flotilla/leader_path\" data=\"waypoints\"/><numeric name=\"flotilla/waypoints\" data=\"-1 30 0\"/>",
       "speed -1 m/s must be in [1e-06, 1000)"},
      // absurd travel: a table of the whole path once took 4 GB, or never ended
      {"<text name=\"flotilla/leader_path\" data=\"waypoints\"/><numeric name=\"flotilla/waypoints\" data=\"1e-9 20 10\"/>",
       "speed 1e-09 m/s must be in [1e-06, 1000)"},
      {"<text name=\"flotilla/leader_path\" data=\"waypoints\"/><numeric name=\"flotilla/waypoints\" data=\"0.5 1e14 1e14\"/>",
       "waypoint 1 (1e+14, 1e+14) is farther than 1e+09 m out"},
      {"<text name=\"flotilla/leader_path\" data=\"waypoints\"/><numeric name=\"flotilla/waypoints\" data=\"1e-6 2e4 0 2e4 1e4\"/>",
       "s at 1e-06 m/s, longer than any run (1e+10 s)"},
      {"<text name=\"flotilla/leader_path\" data=\"arc\"/>" + kV0, "flotilla/v0': is for flotilla/leader_path 'constant'"},
      {kV0 + "<text name=\"flotilla/rotation\" data=\"spin\"/>", "'spin' is neither 'none' nor 'course'"},
      {kV0 + "<text name=\"flotilla/rotation\" data=\"course\"/><numeric name=\"flotilla/rotation_rate\" data=\"0.1\"/>",
       "both given: choose one"},
      {kV0 + "<numeric name=\"flotilla/scale_ramp\" data=\"1 -0.5 10 20\"/>", "both scales must be > 0"},
      {kV0 + "<numeric name=\"flotilla/scale_ramp\" data=\"1 0.5 20 10\"/>", "needs 0 <= t0 < t1"},
      {kV0 + "<numeric name=\"flotilla/scale_sine\" data=\"1 1.5 0.1 0\"/>", "mean - |amplitude| must be > 0"},
      {kV0 + "<numeric name=\"flotilla/scale_sine\" data=\"1 0.5 0.1 0\"/><numeric name=\"flotilla/scale_ramp\" data=\"1 0.5 1 2\"/>",
       "both given: choose one"},
      {kV0 + "<numeric name=\"flotilla/rotation_rate\" data=\"1e9\"/>", "rad/s is too fast"},
      {kV0 + "<numeric name=\"flotilla/scale_rampe\" data=\"1 0.5 1 2\"/>", "did you mean 'flotilla/scale_ramp'"},
  };
  for (const auto& [motion, message] : cases) {
    try {
      Scene::Load(ThreeLeadersWith(motion));
      ADD_FAILURE() << "loaded: " << motion;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << motion << "\n" << e.what();
    }
  }
}

}  // namespace
}  // namespace flotilla
