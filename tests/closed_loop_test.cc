// The closed loop: both laws on the paper scene, the predicted decay rate, disturbance rejection,
// MuJoCo against the analytic model, leaders, locality of the controllers, every shipped scene.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "flotilla/law_registry.h"
#include "flotilla/runner.h"
#include "flotilla/simulation.h"
#include "test_support.h"

namespace flotilla {
namespace {

std::string PaperScene() { return testing::SourceDir() + "/scenes/paper_four_usv.xml"; }

// remembers the followers' largest error at each sample time
class ErrorTrace final : public SampleSink {
 public:
  explicit ErrorTrace(const Scene& scene) : scene_(scene) {}
  void Write(double t, const std::vector<AgentSample>& samples) override {
    double worst = 0, leader = 0;
    for (size_t a = 0; a < samples.size(); ++a) {
      if (scene_.agents()[a].role == Role::kFollower) worst = std::max(worst, samples[a].error);
      else leader = std::max(leader, samples[a].error);
    }
    follower_error[std::lround(t * 1000)] = worst;
    max_leader_error = std::max(max_leader_error, leader);
  }
  double At(double t) const { return follower_error.at(std::lround(t * 1000)); }
  std::map<long, double> follower_error;  // by millisecond
  double max_leader_error = 0;

 private:
  const Scene& scene_;
};

struct Outcome {
  RunResult result;
  ErrorTrace trace;
};

Outcome RunScene(const Scene& scene, RunSettings settings) {
  auto sim = MakeSimulation(scene, settings);
  Outcome out{{}, ErrorTrace(scene)};
  out.result = RunSimulation(*sim, scene, settings, &out.trace);
  return out;
}

using Engine = RunSettings::Engine;

std::string EngineName(Engine engine) { return engine == Engine::kSingleModel ? "single" : "vessels"; }

// every closed-loop test runs on both MuJoCo engines: they must simulate the same thing
class ClosedLoop : public ::testing::TestWithParam<Engine> {
 protected:
  RunSettings Settings(const Scene& scene) const {
    RunSettings settings = RunSettings::FromScene(scene);
    settings.engine = GetParam();
    return settings;
  }
};

class PaperScene_ : public ::testing::TestWithParam<std::tuple<std::string, bool, Engine>> {};

TEST_P(PaperScene_, FollowersReachTheFormation) {
  const Scene scene = Scene::Load(PaperScene());
  RunSettings settings = RunSettings::FromScene(scene);
  settings.law = std::get<0>(GetParam());
  settings.disturbances = std::get<1>(GetParam());
  settings.engine = std::get<2>(GetParam());
  const Outcome out = RunScene(scene, settings);
  ASSERT_EQ(out.result.status, RunResult::Status::kCompleted) << out.result.message;
  EXPECT_NEAR(out.result.end_time, 40.0, 1e-9);
  for (const AgentSummary& a : out.result.agents) {
    if (a.role != Role::kFollower) continue;
    EXPECT_LT(a.final_error, 0.01) << a.name;
  }
  EXPECT_LT(out.trace.At(40), out.trace.At(10));
  EXPECT_GT(out.trace.At(0), 1.0);  // a real transient
}

INSTANTIATE_TEST_SUITE_P(BothLawsWithAndWithoutDisturbances, PaperScene_,
                         ::testing::Combine(::testing::Values("velocity", "no-velocity"),
                                            ::testing::Bool(),
                                            ::testing::Values(Engine::kVesselModels, Engine::kSingleModel)),
                         [](const auto& p) {
                           return std::string(std::get<0>(p.param) == "velocity" ? "velocity" : "no_velocity") +
                                  (std::get<1>(p.param) ? "_disturbed_" : "_calm_") + EngineName(std::get<2>(p.param));
                         });

TEST_P(ClosedLoop, VelocityLawDecaysAtTheSlowestEigenvalueAfterSliding) {
  const Scene scene = Scene::Load(PaperScene());
  RunSettings settings = Settings(scene);
  settings.duration = 80;
  const Outcome out = RunScene(scene, settings);
  ASSERT_EQ(out.result.status, RunResult::Status::kCompleted);

  // predicted: the slowest eigenvalue of [[-k_P L_ff, -k_I I], [L_ff, 0]]
  const Eigen::MatrixXd Lff = scene.formation().Lff();
  const VelocityLaw::Gains g = VelocityLaw::FromNamed(*scene.gains("velocity"));
  const Eigen::Index m = Lff.rows();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * m, 2 * m);
  A.topLeftCorner(m, m) = -g.k_P * Lff;
  A.topRightCorner(m, m) = -g.k_I * Eigen::MatrixXd::Identity(m, m);
  A.bottomLeftCorner(m, m) = Lff;
  const double predicted = Eigen::EigenSolver<Eigen::MatrixXd>(A).eigenvalues().real().maxCoeff();

  // measured: least-squares slope of log(error) well after the sliding phase
  double sx = 0, sy = 0, sxx = 0, sxy = 0, count = 0;
  for (double t = 40; t <= 80; t += 0.5) {
    const double y = std::log(out.trace.At(t));
    sx += t; sy += y; sxx += t * t; sxy += t * y; ++count;
  }
  const double measured = (count * sxy - sx * sy) / (count * sxx - sx * sx);
  RecordProperty("predicted_rate", testing::Sci(predicted));
  RecordProperty("measured_rate", testing::Sci(measured));
  std::printf("decay rate: predicted %.4f /s, measured %.4f /s\n", predicted, measured);
  EXPECT_NEAR(measured, predicted, 0.1 * std::fabs(predicted));
}

TEST_P(ClosedLoop, VelocityLawDisturbanceRejectionNeedsGamma) {
  const Scene scene = Scene::Load(PaperScene());
  RunSettings settings = Settings(scene);
  settings.duration = 80;  // long enough for the transient to be gone from the window below
  settings.gamma = 0.0;
  const Outcome without = RunScene(scene, settings);
  settings.gamma.reset();
  const Outcome with = RunScene(scene, settings);
  double tail_without = 0, tail_with = 0;
  for (double t = 70; t <= 80; t += 0.01) {
    tail_without = std::max(tail_without, without.trace.At(t));
    tail_with = std::max(tail_with, with.trace.At(t));
  }
  std::printf("largest error over 70-80 s: %.3e m with gamma = 0, %.3e m with gamma = 2\n", tail_without, tail_with);
  RecordProperty("tail_error_gamma0_m", testing::Sci(tail_without));
  RecordProperty("tail_error_gamma2_m", testing::Sci(tail_with));
  EXPECT_GT(tail_without, 0.01);
  EXPECT_LT(tail_with, 0.001);
  EXPECT_GT(tail_without, 20 * tail_with);
}

double CompareDeviation(const Scene& scene, RunSettings settings) {
  auto mujoco = MakeSimulation(scene, settings);
  auto analytic = MakeAnalyticSimulation(scene, settings);
  const std::vector<double> deviation =
      LargestHandPointDeviation(*mujoco, *analytic, std::lround(settings.duration / settings.timestep));
  return *std::max_element(deviation.begin(), deviation.end());
}

TEST_P(ClosedLoop, CompareMujocoMatchesAnalyticClosedLoopWithBoundaryLayer) {
  const Scene scene = Scene::Load(PaperScene());
  RunSettings settings = Settings(scene);
  settings.boundary_layer = 0.01;
  for (const std::string law : {"velocity", "no-velocity"}) {
    settings.law = law;
    const double deviation = CompareDeviation(scene, settings);
    RecordProperty("max_deviation_m_" + law, testing::Sci(deviation));
    std::printf("%s engine, %s, boundary layer 0.01: max deviation %.3e m\n", EngineName(GetParam()).c_str(),
                law.c_str(), deviation);
    EXPECT_LE(deviation, 1e-4);
  }
}

TEST_P(ClosedLoop, CompareWithSgnTheSwitchingAmplifiesRoundOff) {
  // sgn switches on which side of s = 0 a stage lands; the two integrations round differently,
  // so some switches differ by a stage. The deviation stays far below the formation's scale.
  const Scene scene = Scene::Load(PaperScene());
  const double deviation = CompareDeviation(scene, Settings(scene));
  RecordProperty("max_deviation_m_sgn", testing::Sci(deviation));
  std::printf("velocity, sgn: max deviation %.3e m\n", deviation);
  EXPECT_LE(deviation, 1e-4);
}

TEST_P(ClosedLoop, PrescribedLeadersMoveExactlyAtV0) {
  const Scene scene = Scene::Load(PaperScene());
  const Outcome out = RunScene(scene, Settings(scene));
  EXPECT_LT(out.trace.max_leader_error, 1e-9);
}

TEST_P(ClosedLoop, VesselLeadersTrackTheirReference) {
  const Scene scene = testing::LoadSceneXml(testing::ShippedSceneWith("paper_four_usv.xml", "data=\"prescribed\"", "data=\"vessel\""));
  ASSERT_EQ(scene.leader_motion(), LeaderMotion::kVessel);
  const Outcome out = RunScene(scene, Settings(scene));
  ASSERT_EQ(out.result.status, RunResult::Status::kCompleted);
  std::printf("vessel leaders: max hand-point error %.3e m\n", out.trace.max_leader_error);
  EXPECT_LT(out.trace.max_leader_error, 1e-2);
  EXPECT_GT(out.trace.max_leader_error, 0);  // they are really simulated
  for (const AgentSummary& a : out.result.agents) EXPECT_LT(a.final_error, 0.01) << a.name;
}

TEST_P(ClosedLoop, LocalityFollowerIgnoresNonNeighbours) {
  const Scene scene = Scene::Load(PaperScene());
  auto sim = MakeSimulation(scene, Settings(scene));
  std::vector<AgentSample> samples;
  sim->Sample(&samples);
  const FleetController& controller = sim->controller();
  const int usv3 = scene.AgentIndex("usv3"), usv1 = scene.AgentIndex("usv1"), usv4 = scene.AgentIndex("usv4");
  const std::vector<int>& neighbours = scene.formation().NeighboursOf(usv3);
  ASSERT_EQ(std::count(neighbours.begin(), neighbours.end(), usv1), 0);  // Δ243 only

  std::vector<AgentMotion> motion;
  for (const AgentSample& s : samples) motion.push_back(s.motion);
  const Eigen::VectorXd z = Eigen::VectorXd::Constant(controller.state_size(), 0.3);
  auto input_of_usv3 = [&](const std::vector<AgentMotion>& m) {
    std::vector<ControlInput> inputs(m.size());
    Eigen::VectorXd z_dot(controller.state_size());
    FleetController::Workspace workspace = controller.MakeWorkspace();
    controller.Evaluate(1.0, m, z.data(), ControllerDiscreteState{}, &workspace, &inputs, z_dot.data());
    return std::make_pair(inputs[usv3], Eigen::Vector2d(z_dot.segment<2>(controller.StateOffset(usv3))));
  };
  const auto base = input_of_usv3(motion);
  std::vector<AgentMotion> moved = motion;
  moved[usv1] = MotionOf(40, -7, 2.0, 1.5, 0.3, -0.2, 1.4);
  const auto perturbed = input_of_usv3(moved);
  EXPECT_EQ(base.first.F, perturbed.first.F);
  EXPECT_EQ(base.first.T, perturbed.first.T);
  EXPECT_EQ(base.second, perturbed.second);
  // a neighbour does matter
  moved = motion;
  moved[usv4] = MotionOf(40, -7, 2.0, 1.5, 0.3, -0.2, 1.4);
  EXPECT_NE(base.first.F, input_of_usv3(moved).first.F);
}

TEST_P(ClosedLoop, ShippedScenesEveryOneRunsToItsDurationAndConverges) {
  for (const auto& entry : std::filesystem::directory_iterator(testing::SourceDir() + "/scenes")) {
    if (entry.path().extension() != ".xml") continue;
    const Scene scene = Scene::Load(entry.path().string());
    // every law the scene has gains for: the paper's two, or their adaptive variants
    for (const std::string& law : LawNames()) {
      if (!scene.gains(law)) continue;
      SCOPED_TRACE(entry.path().filename().string() + " " + law);
      RunSettings settings = Settings(scene);
      settings.law = law;
      const Outcome out = RunScene(scene, settings);
      ASSERT_EQ(out.result.status, RunResult::Status::kCompleted) << out.result.message;
      EXPECT_NEAR(out.result.end_time, scene.duration(), 1e-9);
      if (entry.path().filename() == "otter_four.xml" && law == "no-velocity") {
        // measured, and in the README: law 2 asks for more than the Otter's propellers give and never settles
        double worst = 0;
        for (const AgentSummary& a : out.result.agents) worst = std::max(worst, a.final_error);
        EXPECT_GT(worst, 1.0);
      } else if (scene.trajectory()->is_translation()) {
        for (const AgentSummary& a : out.result.agents) EXPECT_LT(a.final_error, 0.05) << a.name;
      } else {
        // maneuvering leaders: the paper's laws lag (law 1 by up to 0.19 m, law 2 by 0.07 m on
        // the shipped scenes) but keep the shape: below 0.15 rad from half time on
        for (const AgentSummary& a : out.result.agents) EXPECT_LT(a.final_error, 0.25) << a.name;
        EXPECT_LT(out.result.shape_error_late_max, 0.15);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(BothEngines, ClosedLoop, ::testing::Values(Engine::kVesselModels, Engine::kSingleModel),
                         [](const auto& p) { return EngineName(p.param); });

}  // namespace
}  // namespace flotilla

namespace flotilla {
namespace {

void NotOurs(const mjModel*, mjData*) {}

// a library that replaces MuJoCo's process-wide callbacks after a simulation was built must not
// leave the run completing with the wrong physics
TEST(Callbacks, AReplacedCallbackFailsTheNextStepInBothEngines) {
  const Scene scene = Scene::Load(testing::SourceDir() + "/scenes/paper_four_usv.xml");
  for (const auto engine : {RunSettings::Engine::kVesselModels, RunSettings::Engine::kSingleModel}) {
    for (mjfGeneric* callback : {&mjcb_control, &mjcb_passive}) {
      RunSettings settings = RunSettings::FromScene(scene);
      settings.engine = engine;
      auto simulation = MakeSimulation(scene, settings);
      simulation->Step();
      const mjfGeneric ours = *callback;
      *callback = NotOurs;
      try {
        simulation->Step();
        ADD_FAILURE() << "stepped with a replaced callback";
      } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("was replaced after the simulation was built"), std::string::npos) << e.what();
        EXPECT_EQ(dynamic_cast<const DivergenceError*>(&e), nullptr) << "not a divergence";
      }
      // and a run with it ends as failed, with the reason
      const RunResult result = RunSimulation(*simulation, scene, settings, nullptr);
      EXPECT_EQ(result.status, RunResult::Status::kFailed) << result.message;
      EXPECT_NE(result.message.find("was replaced after the simulation was built"), std::string::npos) << result.message;
      *callback = ours;
      simulation->Step();  // ours again: it goes on
    }
  }
}

}  // namespace
}  // namespace flotilla
