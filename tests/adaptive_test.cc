// Adaptive switching gains (the paper's second future direction): the wrapper against the law it
// wraps, the registry and scene keys, and the paper scene run from γ_0 = 0 with and without the
// paper's disturbances, with and without the dead zone.
#include "flotilla/adaptive.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "flotilla/paper.h"
#include "flotilla/runner.h"
#include "flotilla/simulation.h"
#include "engine_comparison.h"
#include "test_support.h"

namespace flotilla {
namespace {

const HullParameters kPaperHull = HullParameters::FromArray(std::array<double, 9>{220, 295, 745, 3, 75, 105, 50, -25, 1.4}.data());
const std::string kLaw1 = "<text name=\"flotilla/law\" data=\"velocity\"/>";

// the paper scene running `law` with `gains` for `duration` s
std::string PaperSceneWith(const std::string& law, const std::string& gains, double duration = 80) {
  std::string xml = testing::ShippedSceneWith(
      "paper_four_usv.xml", kLaw1,
      "<text name=\"flotilla/law\" data=\"" + law + "\"/><numeric name=\"" + GainsKey(law) + "\" data=\"" + gains + "\"/>");
  const std::string from = "name=\"flotilla/duration\" data=\"40\"";
  xml.replace(xml.find(from), from.size(), "name=\"flotilla/duration\" data=\"" + std::to_string(duration) + "\"");
  return testing::WriteTempXml(xml);
}

// the two adaptive laws with the paper's k's, κ = 1, dead zone `eps_a`, no leakage, from γ_0 = 0
struct AdaptiveCase {
  std::string law, gains;
  double paper_gamma;
};
std::vector<AdaptiveCase> Cases(const std::string& eps_a, const std::string& lambda = "0") {
  return {{"velocity-adaptive", "3 1.5 0.15 1 " + eps_a + " " + lambda + " 0", paper::kVelocityGains.gamma},
          {"no-velocity-adaptive", "0.5 5 5 1 " + eps_a + " " + lambda + " 0", paper::kNoVelocityGains.gamma}};
}

// each follower's γ at whole seconds and its largest error from `from` seconds on
class GainLog final : public SampleSink {
 public:
  GainLog(const Scene& scene, double from) : scene_(scene), from_(from) {}
  void Write(double t, const std::vector<AgentSample>& samples) override {
    const bool whole = std::fabs(t - std::round(t)) < 1e-9;
    for (int a : scene_.formation().followers()) {
      ASSERT_TRUE(samples[a].gamma.has_value());
      if (whole) gamma[a][static_cast<int>(std::lround(t))] = *samples[a].gamma;
      if (t >= from_ - 1e-9) late_error[a] = std::max(late_error[a], samples[a].error);
    }
  }
  std::map<int, std::map<int, double>> gamma;  // agent -> second -> γ
  std::map<int, double> late_error;

 private:
  const Scene& scene_;
  double from_;
};

struct Outcome {
  std::map<int, std::map<int, double>> gamma;
  std::map<int, double> late_error;
};

Outcome RunPaperScene(const AdaptiveCase& c, double duration, bool disturbances) {
  const Scene scene = Scene::Load(PaperSceneWith(c.law, c.gains, duration));
  RunSettings settings = RunSettings::FromScene(scene);
  EXPECT_EQ(settings.law, c.law);
  settings.disturbances = disturbances;
  auto simulation = MakeSimulation(scene, settings);
  GainLog log(scene, duration - 10);
  const RunResult result = RunSimulation(*simulation, scene, settings, &log);
  EXPECT_EQ(result.status, RunResult::Status::kCompleted) << result.message;
  return {log.gamma, log.late_error};
}

Formation Triangle3() { return Formation(3, {0, 1}, {Triangle{0, 1, 2, M_PI / 3, M_PI / 3, M_PI / 3, "t"}}); }

FollowerObservation SomeObservation() {
  return {{0.4, 0.2, 0.1, 0.05}, {Vec2(3, -1), Vec2(2.5, 2)}, {Vec2(0.1, 0.3), Vec2(-0.2, 0.05)}};
}

TEST(AdaptiveGainLaw, IsTheWrappedLawWithItsGammaAsAState) {
  const Formation f = Triangle3();
  const Adaptation adaptation{2.0, 0.01, 0.1, 0.5};
  const AdaptiveGainLaw adaptive(std::make_unique<VelocityLaw>(f, 2, kPaperHull, VelocityLaw::Gains{3, 1.5, 0.15, 0}, SwitchingFunction{}),
                                 adaptation);
  ASSERT_EQ(adaptive.state_size(), 3);
  EXPECT_TRUE(adaptive.needs_relative_velocity());
  double state[3];
  adaptive.InitialState(FollowerStart{Vec2(0.1, -0.2), Vec2::Zero(), Vec2::Zero()}, state);
  EXPECT_EQ(state[0], 0.1);
  EXPECT_EQ(state[1], -0.2);
  EXPECT_EQ(state[2], 0.5);  // γ_0
  state[2] = 1.7;
  EXPECT_EQ(adaptive.SwitchingGain(state), 1.7);

  // the same input and ϑ' as the fixed law with γ = 1.7, bit for bit
  const VelocityLaw fixed(f, 2, kPaperHull, VelocityLaw::Gains{3, 1.5, 0.15, 1.7}, SwitchingFunction{});
  const FollowerObservation obs = SomeObservation();
  double d_adaptive[3], d_fixed[2];
  const ControlInput a = adaptive.Compute(obs, state, d_adaptive);
  const ControlInput b = fixed.Compute(obs, state, d_fixed);
  EXPECT_EQ(a.F, b.F);
  EXPECT_EQ(a.T, b.T);
  EXPECT_EQ(d_adaptive[0], d_fixed[0]);
  EXPECT_EQ(d_adaptive[1], d_fixed[1]);
  // γ' = κ |s|_1 - λ (γ - γ_0), s the sliding variable, written out here from the law's definition
  Vec2 sigma;
  fixed.ComputeWithGain(obs, state, d_fixed, 1.7, &sigma);
  const OwnState& own = obs.own;
  const Eigen::Matrix2d R = (Eigen::Matrix2d() << own.cos_psi, -own.sin_psi, own.sin_psi, own.cos_psi).finished();
  const Vec2 hand_velocity = R * Vec2(own.u, own.v + own.r * kPaperHull.l);
  const Vec2 grad = f.LocalGradientOf(2)(obs.relative_position);
  const Vec2 s = R.transpose() * (hand_velocity + 1.5 * grad + 0.15 * Vec2(state[0], state[1]));
  EXPECT_NEAR((sigma - s).norm(), 0, 1e-12);
  EXPECT_NEAR(d_adaptive[2], 2.0 * (std::fabs(s.x()) + std::fabs(s.y())) - 0.1 * (1.7 - 0.5), 1e-12);
}

TEST(AdaptiveGainLaw, DeadZoneAndLeakage) {
  const Formation f = Triangle3();
  const AdaptiveGainLaw law(std::make_unique<NoVelocityLaw>(f, 2, kPaperHull, NoVelocityLaw::Gains{0.5, 5, 5, 0}, SwitchingFunction{}),
                            Adaptation{3.0, 0.1, 0.5, 1.0});
  EXPECT_EQ(law.state_size(), 5);
  EXPECT_FALSE(law.needs_relative_velocity());
  // inside the dead zone (|σ|inf <= ε_a) only the leakage acts
  EXPECT_EQ(law.GainRate(Vec2(0.1, -0.05), 1.0), 0.0);
  EXPECT_EQ(law.GainRate(Vec2(0.1, -0.05), 3.0), -0.5 * 2.0);
  // outside: κ |σ|_1, the 1-norm although the zone is on the ∞-norm
  EXPECT_DOUBLE_EQ(law.GainRate(Vec2(0.2, -0.05), 1.0), 3.0 * 0.25);
  const AdaptiveGainLaw no_zone(std::make_unique<NoVelocityLaw>(f, 2, kPaperHull, NoVelocityLaw::Gains{0.5, 5, 5, 0}, SwitchingFunction{}),
                                Adaptation{3.0, 0, 0, 0});
  EXPECT_DOUBLE_EQ(no_zone.GainRate(Vec2(1e-9, 0), 0.0), 3e-9);
  EXPECT_EQ(no_zone.GainRate(Vec2(0, 0), 0.0), 0.0);
  // the law 2 σ is η - v_h: with η = v_h there is nothing to adapt to
  const FollowerObservation obs = SomeObservation();
  const AgentMotion me = MotionOf(0, 0, 0.4, 0.2, 0.1, 0.05, kPaperHull.l);
  double state[5] = {0, 0, me.hand_velocity.x(), me.hand_velocity.y(), 1.0}, d[5];
  law.Compute(obs, state, d);
  EXPECT_NEAR(d[4], 0.0, 1e-15);
}

TEST(AdaptiveLaws, AreRegisteredWithTheirGainsAndChecks) {
  for (const auto& [name, base] : {std::pair<std::string, std::string>{"velocity-adaptive", "k k_P k_I"},
                                   {"no-velocity-adaptive", "k1 k2 k3"}}) {
    const LawDefinition* law = FindLaw(name);
    ASSERT_NE(law, nullptr) << name;
    EXPECT_TRUE(law->adapts_gamma);
    EXPECT_FALSE(FindLaw(name.substr(0, name.size() - 9))->adapts_gamma);
    std::string names;
    for (const std::string& g : law->gains) names += (names.empty() ? "" : " ") + g;
    EXPECT_EQ(names, base + " kappa eps_a lambda gamma0");
    EXPECT_EQ(GainsKey(name), name == "velocity-adaptive" ? "flotilla/velocity_adaptive_gains" : "flotilla/no_velocity_adaptive_gains");
    EXPECT_EQ(law->check(LawGains(law->gains, {1, 1, 1, 1, 0, 0, 0})), "");
  }
  const std::vector<std::string> names = LawNames();
  ASSERT_GE(names.size(), 4u);
  EXPECT_EQ(names[2], "velocity-adaptive");
  EXPECT_EQ(names[3], "no-velocity-adaptive");
}

TEST(AdaptiveLaws, SceneKeysRefuseBadValues) {
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"velocity-adaptive", "3 1.5 0.15 0 0.005 0 0", "kappa = 0 must be > 0 (the adaptation rate)"},
      {"velocity-adaptive", "3 1.5 0.15 1 -0.005 0 0", "eps_a = -0.005 must be >= 0"},
      {"velocity-adaptive", "3 1.5 0.15 1 0.005 -1 0", "lambda = -1 must be >= 0"},
      {"velocity-adaptive", "3 1.5 0.15 1 0.005 0 -2", "gamma0 = -2 must be >= 0"},
      {"velocity-adaptive", "0 1.5 0.15 1 0.005 0 0", "k = 0 must be > 0"},
      {"velocity-adaptive", "3 1.5 0.15 1 0.005 0", "has 6 numbers, needs 7"},
      {"no-velocity-adaptive", "0.5 5 5 -1 0.005 0 0", "kappa = -1 must be > 0"},
      {"no-velocity-adaptive", "0.5 -5 5 1 0.005 0 0", "k2 = -5 must be > 0"},
      {"no-velocity-adaptive", "0.5 5 5 1 0.005 0 0 4", "has 8 numbers, needs 7"},
  };
  for (const auto& [law, gains, message] : cases) {
    try {
      Scene::Load(PaperSceneWith(law, gains));
      ADD_FAILURE() << "loaded: " << law << " " << gains;
    } catch (const SceneError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(message), std::string::npos) << law << " " << gains << "\n" << what;
      EXPECT_NE(what.find(GainsKey(law)), std::string::npos) << what;
    }
  }
  // the law without its gains names the key it needs
  try {
    testing::LoadSceneXml(testing::ShippedSceneWith("paper_four_usv.xml", kLaw1, "<text name=\"flotilla/law\" data=\"velocity-adaptive\"/>"));
    ADD_FAILURE() << "loaded without gains";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("flotilla/velocity_adaptive_gains': missing (k k_P k_I kappa eps_a lambda gamma0)"),
              std::string::npos)
        << e.what();
  }
}

// The measurements: from γ_0 = 0 both laws hold the paper's 1e-3 m over 70-80 s with the
// paper's disturbances, and γ_i stops growing; without disturbances γ_i stays below the paper's γ.
TEST(AdaptiveLaws, FromZeroGammaOnThePaperScene) {
  for (const AdaptiveCase& c : Cases("0.005")) {
    const Outcome on = RunPaperScene(c, 80, true);
    const Outcome off = RunPaperScene(c, 80, false);
    for (const auto& [agent, gamma] : on.gamma) {
      const double g80 = gamma.at(80), g40 = gamma.at(40), g_off = off.gamma.at(agent).at(80);
      std::printf("%s, follower %d: error over 70-80 s %.2e m; γ %.4f at 40 s, %.4f at 80 s; without disturbances γ %.4f, "
                  "error %.2e m\n",
                  c.law.c_str(), agent, on.late_error.at(agent), g40, g80, g_off, off.late_error.at(agent));
      ::testing::Test::RecordProperty(c.law + "_" + std::to_string(agent) + "_gamma_final", testing::Sci(g80));
      EXPECT_LT(on.late_error.at(agent), 1e-3) << c.law << " " << agent;
      EXPECT_GT(g80, 0) << "γ never grew";
      // bounded: settled by 40 s (the dead zone holds it once the transient is over)
      EXPECT_LE(g80 - g40, 1e-3 * g80) << c.law << " " << agent;
      EXPECT_LT(g_off, c.paper_gamma) << c.law << " " << agent;
      EXPECT_LT(off.late_error.at(agent), 1e-3) << c.law << " " << agent;
      // γ only grows without leakage
      double previous = 0;
      for (const auto& [second, value] : gamma) {
        EXPECT_GE(value, previous) << c.law << " at " << second << " s";
        previous = value;
      }
    }
  }
}

// Without the dead zone, sgn's chattering keeps |σ| of the order of γ dt, so γ' ~ κ γ dt: γ never
// stops growing, and grows faster the larger it is. With the dead zone it stops.
TEST(AdaptiveLaws, WithoutTheDeadZoneGammaNeverStopsGrowing) {
  for (const AdaptiveCase& c : Cases("0")) {
    const Outcome o = RunPaperScene(c, 200, true);
    for (const auto& [agent, gamma] : o.gamma) {
      const double early = gamma.at(100) - gamma.at(50), late = gamma.at(200) - gamma.at(150);
      std::printf("%s, follower %d, eps_a = 0: γ %.4f at 50 s, %.4f at 100 s, %.4f at 150 s, %.4f at 200 s; error over "
                  "190-200 s %.2e m\n",
                  c.law.c_str(), agent, gamma.at(50), gamma.at(100), gamma.at(150), gamma.at(200), o.late_error.at(agent));
      EXPECT_GT(early, 0) << c.law << " " << agent;
      EXPECT_GT(late, early) << c.law << " " << agent << ": the growth does not slow down";
    }
  }
}

// Leakage bounds γ without a dead zone, at a price: γ settles below the disturbance bound (0.5 for
// law 1), and the error is no longer 1e-4 m but some 1e-3 m.
TEST(AdaptiveLaws, LeakageBoundsGammaWithoutTheDeadZone) {
  const AdaptiveCase c = Cases("0", "0.01")[0];
  const Outcome o = RunPaperScene(c, 200, true);
  for (const auto& [agent, gamma] : o.gamma) {
    std::printf("%s, follower %d, eps_a = 0, λ = 0.01: γ %.4f at 100 s, %.4f at 200 s; error over 190-200 s %.2e m\n",
                c.law.c_str(), agent, gamma.at(100), gamma.at(200), o.late_error.at(agent));
    EXPECT_LT(std::fabs(gamma.at(200) - gamma.at(150)), 0.01) << agent;
    EXPECT_LT(gamma.at(200), gamma.at(20)) << agent << ": the leakage pulls γ down after the transient";
    EXPECT_LT(o.late_error.at(agent), 1e-2) << agent;
  }
}

TEST(AdaptiveLaws, MujocoMatchesTheAnalyticModelOnEveryEngine) {
  for (const AdaptiveCase& c : Cases("0.005")) {
    const Scene scene = Scene::Load(PaperSceneWith(c.law, c.gains, 20));
    RunSettings settings = RunSettings::FromScene(scene);
    settings.boundary_layer = 0.01;
    EXPECT_LE(testing::WorstOnEveryEngine(scene, settings, "the paper's scene", {c.law}), 1e-6);
  }
}

TEST(AdaptiveLaws, SameResultOnAnyThreadCount) {
  const AdaptiveCase c = Cases("0.005")[1];
  const Scene scene = Scene::Load(PaperSceneWith(c.law, c.gains, 5));
  std::vector<std::vector<AgentSample>> last(2);
  for (int threads : {1, 2}) {
    RunSettings settings = RunSettings::FromScene(scene);
    settings.threads = threads;
    auto simulation = MakeSimulation(scene, settings);
    for (long k = 0; k < StepCount(settings); ++k) simulation->Step();
    simulation->Sample(&last[threads - 1]);
  }
  for (size_t a = 0; a < last[0].size(); ++a) {
    EXPECT_EQ(last[0][a].motion.hand_point, last[1][a].motion.hand_point);
    EXPECT_EQ(last[0][a].gamma, last[1][a].gamma);
  }
}

TEST(AdaptiveLaws, RunLogsGammaAndCheckSaysTheBoundIsNotNeeded) {
  const std::string scene = PaperSceneWith("velocity-adaptive", "3 1.5 0.15 1 0.005 0 0", 3);
  const std::string out = ::testing::TempDir() + "/adaptive_run";
  const testing::ShellResult run = testing::RunShell(std::string(FLOTILLA_BINARY) + " run " + scene + " --no-plots --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("adapted switching gains γ_i (final, largest): usv3 "), std::string::npos) << run.out;
  // the CSV's gamma: empty for leaders, γ_i(t) for followers, from γ_0 = 0 upwards
  std::ifstream csv(out + "/trajectory.csv");
  std::string line;
  std::getline(csv, line);
  ASSERT_EQ(line.substr(line.size() - 62), "shape_error,gamma,F_saturated,T_saturated,separation,clearance");
  double first = -1, last = -1;
  while (std::getline(csv, line)) {
    std::stringstream row(line + ",");
    std::vector<std::string> fields;
    for (std::string f; std::getline(row, f, ',');) fields.push_back(f);
    ASSERT_EQ(fields.size(), 22u) << line;
    EXPECT_TRUE(fields[18].empty() && fields[19].empty()) << "no actuator models: " << line;
    const std::string gamma = fields[17];
    if (line.find(",leader,") != std::string::npos) {
      EXPECT_EQ(gamma, "") << line;
    } else if (line.find(",usv3,") != std::string::npos) {
      if (first < 0) first = std::stod(gamma);
      last = std::stod(gamma);
    }
  }
  EXPECT_EQ(first, 0.0);
  EXPECT_GT(last, 0.1);
  std::ifstream summary_file(out + "/summary.json");
  const nlohmann::json summary = nlohmann::json::parse(summary_file);
  EXPECT_NEAR(summary["agents"][2]["gamma_final"].get<double>(), last, 1e-8 * last);  // the CSV has 9 digits
  EXPECT_GE(summary["agents"][2]["gamma_max"].get<double>(), last);
  EXPECT_FALSE(summary["agents"][0].contains("gamma_final"));
  EXPECT_EQ(summary["gains"]["kappa"], 1.0);

  const testing::ShellResult check = testing::RunShell(std::string(FLOTILLA_BINARY) + " check --strict " + scene);
  EXPECT_EQ(check.exit_code, 2) << check.out;
  EXPECT_NE(check.out.find("the disturbance bound is not needed; each γ_i adapts"), std::string::npos) << check.out;
  EXPECT_NE(check.out.find("law velocity-adaptive adapts gamma, which the paper's theorems do not cover"), std::string::npos)
      << check.out;
  const testing::ShellResult json = testing::RunShell(std::string(FLOTILLA_BINARY) + " check --json " + scene + " 2>/dev/null");
  const nlohmann::json report = nlohmann::json::parse(json.out);
  EXPECT_FALSE(report["adaptive_gain"]["disturbance_bound_needed"].get<bool>());
  EXPECT_EQ(report["adaptive_gain"]["eps_a"], 0.005);
  // the fixed law's scene says nothing of it
  const testing::ShellResult paper = testing::RunShell(std::string(FLOTILLA_BINARY) + " check " + testing::SourceDir() +
                                                       "/scenes/paper_four_usv.xml");
  EXPECT_EQ(paper.out.find("adaptive"), std::string::npos) << paper.out;
  // --gamma does not apply: the adaptive law has no fixed γ
  const testing::ShellResult gamma =
      testing::RunShell(std::string(FLOTILLA_BINARY) + " run " + scene + " --no-plots --gamma 2 --out " + out + "_gamma");
  EXPECT_EQ(gamma.exit_code, 1) << gamma.out;
  EXPECT_NE(gamma.out.find("--gamma: law 'velocity-adaptive' has no gain gamma"), std::string::npos) << gamma.out;
}

}  // namespace
}  // namespace flotilla
