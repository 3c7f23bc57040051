// Large fleets: generated scenes, the vessel-per-model engine's exactness, threads.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>

#include "flotilla/generate.h"
#include "flotilla/runner.h"
#include "flotilla/simulation.h"
#include "test_support.h"

namespace flotilla {
namespace {

Scene Generated(int n, const std::string& shape, uint64_t seed = 1) {
  GenerateOptions options;
  options.vessels = n;
  options.shape = shape;
  options.seed = seed;
  return testing::LoadSceneXml(GenerateScene(options));
}

TEST(Generate, ScenesOf10And100And1000VesselsAreAngleRigid) {
  for (const auto& [n, shape] : std::vector<std::pair<int, std::string>>{
           {10, "lattice"}, {10, "ring"}, {10, "random"}, {100, "lattice"}, {100, "ring"}, {100, "random"}, {1000, "lattice"}}) {
    SCOPED_TRACE(std::to_string(n) + " " + shape);
    const Scene scene = Generated(n, shape);
    const RigidityReport report = scene.formation().Rigidity();
    EXPECT_EQ(report.rank, 2 * n - 4);
    EXPECT_TRUE(report.rigid);
    EXPECT_TRUE(report.lff_positive_definite);
    EXPECT_EQ(scene.formation().leaders().size(), static_cast<size_t>(std::max(2, n / 10)));
  }
}

// a large fleet's smallest eigenvalue of L_ff is estimated when asked for, not at load: the same
// number as the full report, and a bound the dense spectrum does not undercut
TEST(Generate, ALargeFleetsSmallestEigenvalueComesOnFirstUse) {
  const Scene scene = Generated(1000, "lattice");
  const RigidityReport quick = scene.formation().Rigidity(1e-10, false);
  EXPECT_TRUE(std::isnan(quick.lff_smallest_eigenvalue));
  EXPECT_TRUE(quick.lff_positive_definite);
  const RigidityReport full = scene.formation().Rigidity();
  ASSERT_GT(full.lff_smallest_eigenvalue, 0);
  EXPECT_EQ(scene.rigidity().lff_smallest_eigenvalue, full.lff_smallest_eigenvalue);
  EXPECT_EQ(scene.rigidity().lff_smallest_converged, full.lff_smallest_converged);
  EXPECT_EQ(scene.rigidity().rank, full.rank);
  const Eigen::MatrixXd lff = Eigen::MatrixXd(scene.formation().Lff());
  const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(lff, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
  EXPECT_GE(full.lff_smallest_eigenvalue, smallest * (1 - 1e-9));  // a Rayleigh quotient: from above
  EXPECT_LT(full.lff_smallest_eigenvalue, smallest * 1.01);
}

TEST(Generate, CheckCommandAcceptsA1000VesselScene) {
  const std::string path = testing::WriteTempXml(GenerateScene({1000, "ring", 0, 7}));
  const auto r = testing::RunShell(std::string(FLOTILLA_BINARY) + " check " + path);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("rank R_A = 1996, needs 2n - 4 = 1996: angle rigid"), std::string::npos) << r.out;
}

TEST(Generate, BadOptionsAreRefused) {
  EXPECT_THROW(GenerateScene({10, "hexagon"}), std::invalid_argument);
  EXPECT_THROW(GenerateScene({2, "lattice"}), std::invalid_argument);
  EXPECT_THROW(GenerateScene({10, "lattice", 10}), std::invalid_argument);
  const auto r = testing::RunShell(std::string(FLOTILLA_BINARY) + " generate --vessels 10 --shape hexagon --out /tmp/x.xml");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("hexagon"), std::string::npos) << r.out;
}

TEST(Generate, HundredVesselsConvergeUnderBothLaws) {
  const Scene scene = Generated(100, "lattice");
  for (const std::string law : {"velocity", "no-velocity"}) {
    SCOPED_TRACE(law);
    RunSettings settings = RunSettings::FromScene(scene);
    settings.law = law;
    settings.threads = 2;
    auto sim = MakeSimulation(scene, settings);
    const RunResult result = RunSimulation(*sim, scene, settings, nullptr);
    ASSERT_EQ(result.status, RunResult::Status::kCompleted) << result.message;
    double worst = 0, start = 0;
    for (const AgentSummary& a : result.agents) {
      worst = std::max(worst, a.final_error);
      start = std::max(start, a.max_error);
    }
    std::printf("%s: largest follower error %.3f m at the start, %.2e m at %.0f s\n", law.c_str(), start, worst,
                result.end_time);
    EXPECT_LT(worst, 0.05);
    EXPECT_GT(start, 0.5);
  }
}

std::vector<std::vector<AgentSample>> Trace(const Scene& scene, RunSettings settings, double seconds) {
  auto sim = MakeSimulation(scene, settings);
  std::vector<std::vector<AgentSample>> trace;
  const long steps = std::lround(seconds / settings.timestep);
  for (long k = 1; k <= steps; ++k) {
    sim->Step();
    if (k % 50 == 0) {
      trace.emplace_back();
      sim->Sample(&trace.back());
    }
  }
  return trace;
}

TEST(VesselModels, TwoThreadsAreBitIdenticalToOne) {
  const Scene scene = Generated(100, "random", 3);
  RunSettings settings = RunSettings::FromScene(scene);
  settings.engine = RunSettings::Engine::kVesselModels;
  settings.law = "no-velocity";
  const auto one = Trace(scene, settings, 1.0);
  settings.threads = 2;
  const auto two = Trace(scene, settings, 1.0);
  ASSERT_EQ(one.size(), two.size());
  for (size_t k = 0; k < one.size(); ++k) {
    for (size_t a = 0; a < one[k].size(); ++a) {
      ASSERT_EQ(one[k][a].motion.x, two[k][a].motion.x) << "sample " << k << " agent " << a;
      ASSERT_EQ(one[k][a].motion.psi, two[k][a].motion.psi);
      ASSERT_EQ(one[k][a].motion.v, two[k][a].motion.v);
      ASSERT_EQ(one[k][a].input.T, two[k][a].input.T);
    }
  }
}

double LargestDeviation(const std::vector<std::vector<AgentSample>>& a, const std::vector<std::vector<AgentSample>>& b) {
  double worst = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    for (size_t i = 0; i < a[k].size(); ++i) worst = std::max(worst, (a[k][i].motion.hand_point - b[k][i].motion.hand_point).norm());
  }
  return worst;
}

TEST(VesselModels, StayExactAgainstTheSingleModelAndTheAnalyticModel) {
  const Scene scene = Scene::Load(testing::SourceDir() + "/scenes/paper_four_usv.xml");
  RunSettings settings = RunSettings::FromScene(scene);
  settings.boundary_layer = 0.01;
  settings.engine = RunSettings::Engine::kVesselModels;
  const auto vessels = Trace(scene, settings, 40);
  settings.engine = RunSettings::Engine::kSingleModel;
  const auto single = Trace(scene, settings, 40);
  auto analytic_sim = MakeAnalyticSimulation(scene, settings);
  std::vector<std::vector<AgentSample>> analytic;
  for (long k = 1; k <= 40000; ++k) {
    analytic_sim->Step();
    if (k % 50 == 0) {
      analytic.emplace_back();
      analytic_sim->Sample(&analytic.back());
    }
  }
  const double against_single = LargestDeviation(vessels, single), against_analytic = LargestDeviation(vessels, analytic);
  RecordProperty("vessel_models_vs_single_model_m", testing::Sci(against_single));
  RecordProperty("vessel_models_vs_analytic_m", testing::Sci(against_analytic));
  std::printf("vessel models: %.2e m from the single model, %.2e m from the analytic model over 40 s\n", against_single,
              against_analytic);
  EXPECT_LT(against_single, 1e-9);
  EXPECT_LT(against_analytic, 1e-9);

  // MuJoCo's semi-implicit Euler, reproduced step for step
  settings.euler = true;
  settings.engine = RunSettings::Engine::kVesselModels;
  const auto vessels_euler = Trace(scene, settings, 10);
  settings.engine = RunSettings::Engine::kSingleModel;
  const auto single_euler = Trace(scene, settings, 10);
  EXPECT_LT(LargestDeviation(vessels_euler, single_euler), 1e-9);
}

}  // namespace
}  // namespace flotilla
