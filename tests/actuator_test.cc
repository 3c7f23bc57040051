// The actuate stage: saturation, first-order thrusters and rate limits, on their own and in the
// paper's scene on every engine; limits that never bind change nothing; every key is checked.
#include "flotilla/actuators.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <map>

#include "engine_comparison.h"
#include "flotilla/runner.h"
#include "flotilla/simulation.h"
#include "test_support.h"

namespace flotilla {
namespace {

const std::string kV0 = "<numeric name=\"flotilla/v0\" data=\"0.4 0.1\"/>";

std::string PaperSceneWith(const std::string& extra) {
  return testing::WriteTempXml(testing::ShippedSceneWith("paper_four_usv.xml", kV0, kV0 + extra));
}

std::string Limits(const std::string& scope, const std::vector<std::pair<std::string, double>>& values) {
  std::string out;
  char number[64];
  for (const auto& [name, value] : values) {
    std::snprintf(number, sizeof(number), "%.17g", value);
    out += "<numeric name=\"" + scope + name + "\" data=\"" + number + "\"/>";
  }
  return out;
}

// the realistic limits: |F| <= 500 N, |T| <= 1000 N m, thrusters of 0.2 s
const std::string kRealistic =
    Limits("flotilla/actuators/", {{"F_min", -500}, {"F_max", 500}, {"T_min", -1000}, {"T_max", 1000}, {"tau", 0.2}});

TEST(Actuator, SaturatesWithoutTouchingWhatIsWithin) {
  ActuatorLimits l;
  l.F_min = -100, l.F_max = 500, l.T_min = -1000, l.T_max = 1000;
  const Actuator a(l);
  EXPECT_EQ(a.state_size(), 0);
  Actuation x = a.Apply(600, -2000, nullptr, nullptr);
  EXPECT_EQ(x.F, 500);
  EXPECT_EQ(x.T, -1000);
  EXPECT_TRUE(x.F_saturated && x.T_saturated);
  x = a.Apply(-250, 999.5, nullptr, nullptr);
  EXPECT_EQ(x.F, -100);  // reverse thrust has its own limit
  EXPECT_TRUE(x.F_saturated);
  EXPECT_FALSE(x.T_saturated);
  x = a.Apply(0.1 + 0.2, -7.25e-3, nullptr, nullptr);
  EXPECT_EQ(x.F, 0.1 + 0.2);
  EXPECT_EQ(x.T, -7.25e-3);
  EXPECT_FALSE(x.F_saturated || x.T_saturated);
}

// a first-order thruster from rest under a constant command reaches 1 - 1/e at one time constant;
// a rate limit caps its slope
TEST(Actuator, FirstOrderStepResponseAndRateLimit) {
  ActuatorLimits l;
  l.tau = 0.2;
  const Actuator a(l);
  ASSERT_EQ(a.state_size(), 2);
  auto integrate = [&](const Actuator& act, double F, double T, double until, double* worst_rate) {
    std::vector<double> x = {0, 0};
    const double h = 1e-4;
    for (double t = 0; t < until - h / 2; t += h) {
      double k[4][2], s[2];
      const double c[4] = {0, 0.5, 0.5, 1};
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 2; ++j) s[j] = x[j] + (i ? c[i] * h * k[i - 1][j] : 0);
        act.Apply(F, T, s, k[i]);
      }
      for (int j = 0; j < 2; ++j) {
        const double step = h / 6 * (k[0][j] + 2 * k[1][j] + 2 * k[2][j] + k[3][j]);
        if (worst_rate) *worst_rate = std::max(*worst_rate, std::fabs(step / h) * (j == 0 ? 1 : 0));
        x[j] += step;
      }
    }
    return x;
  };
  const std::vector<double> at_tau = integrate(a, 300, -80, 0.2, nullptr);
  EXPECT_NEAR(at_tau[0] / 300, 1 - std::exp(-1.0), 0.01 * (1 - std::exp(-1.0)));
  EXPECT_NEAR(at_tau[1] / -80, 1 - std::exp(-1.0), 0.01 * (1 - std::exp(-1.0)));
  double no_state[2] = {0, 0}, d[2];
  EXPECT_EQ(a.Apply(300, -80, no_state, d).F, 0);  // the output is the state, not the command
  ActuatorLimits limited = l;
  limited.F_rate = 500;  // N/s: 300 N takes at least 0.6 s
  double worst = 0;
  const std::vector<double> slow = integrate(Actuator(limited), 300, 0, 0.2, &worst);
  EXPECT_LE(worst, 500 * (1 + 1e-12));
  EXPECT_NEAR(slow[0], 100, 1e-9);  // at the rate limit all the way
}

ActuatorLimits OtterPropellers(double tau) {
  ActuatorLimits l;
  l.prop_arm = 0.395, l.prop_k_forward = 0.01108, l.prop_k_reverse = 0.006445;
  l.prop_n_max = 103.93086427398005, l.prop_n_min = -101.73666550381692, l.prop_tau = tau;
  return l;
}

// the Otter's allocation: inside what the propellers can give, exactly the command; outside,
// saturated at the propellers with the signs kept
TEST(TwinPropellers, AllocationReproducesTheCommandAndSaturatesWithoutSignErrors) {
  const Actuator otter(OtterPropellers(0));
  EXPECT_EQ(otter.state_size(), 0);
  ASSERT_EQ(otter.limits().Problem(), "");
  const double fwd = 0.01108 * 103.93086427398005 * 103.93086427398005, rev = 0.006445 * 101.73666550381692 * 101.73666550381692;
  int inside = 0;
  for (double F = -300; F <= 300; F += 7.5) {
    for (double T = -100; T <= 100; T += 2.5) {
      const double t1 = F / 2 - T / 0.79, t2 = F / 2 + T / 0.79;  // what each propeller must give
      const bool reachable = t1 <= fwd && t1 >= -rev && t2 <= fwd && t2 >= -rev;
      const Actuation a = otter.Apply(F, T, nullptr, nullptr);
      if (reachable) {
        ++inside;
        EXPECT_NEAR(a.F, F, 1e-9) << F << " " << T;
        EXPECT_NEAR(a.T, T, 1e-9) << F << " " << T;
        EXPECT_FALSE(a.F_saturated);
      } else {
        EXPECT_TRUE(a.F_saturated && a.T_saturated);
        // each propeller pushes the way it was asked to, as far as it can
        const double g1 = a.F / 2 - a.T / 0.79, g2 = a.F / 2 + a.T / 0.79;
        EXPECT_TRUE(g1 == 0 || (g1 > 0) == (t1 > 0)) << F << " " << T;
        EXPECT_TRUE(g2 == 0 || (g2 > 0) == (t2 > 0)) << F << " " << T;
        EXPECT_LE(std::fabs(g1), std::fabs(t1) + 1e-9);
        EXPECT_LE(std::fabs(g2), std::fabs(t2) + 1e-9);
        EXPECT_LE(std::max(g1, g2), fwd + 1e-9);
        EXPECT_GE(std::min(g1, g2), -rev - 1e-9);
      }
    }
  }
  EXPECT_GT(inside, 100);
  // the extremes: full ahead, full astern, and turning on the spot
  EXPECT_NEAR(otter.Apply(1e4, 0, nullptr, nullptr).F, 2 * fwd, 1e-9);
  EXPECT_NEAR(otter.Apply(-1e4, 0, nullptr, nullptr).F, -2 * rev, 1e-9);
  const Actuation spin = otter.Apply(0, 1e4, nullptr, nullptr);
  EXPECT_NEAR(spin.T, 0.395 * (fwd + rev), 1e-9);  // right ahead, left astern
  EXPECT_NEAR(spin.F, fwd - rev, 1e-9);
  // with shaft dynamics: the thrust follows the shafts, which follow the allocation at 0.1 s
  const Actuator lagging(OtterPropellers(0.1));
  EXPECT_EQ(lagging.state_size(), 2);
  double n[2] = {0, 0}, dn[2];
  const Actuation start = lagging.Apply(100, 20, n, dn);
  EXPECT_EQ(start.F, 0);
  double target[2];
  EXPECT_FALSE(lagging.Allocate(100, 20, target));
  EXPECT_NEAR(dn[0], target[0] / 0.1, 1e-12);
  EXPECT_NEAR(dn[1], target[1] / 0.1, 1e-12);
}

// every step's applied input within the limits, in the paper's scene, both laws
TEST(Actuators, LimitsHoldAtEveryStepOfThePaperScene) {
  const Scene scene = Scene::Load(PaperSceneWith(kRealistic + Limits("usv4/actuators/", {{"F_rate", 2000}, {"T_rate", 5000}})));
  ASSERT_TRUE(scene.has_actuators());
  EXPECT_EQ(scene.actuators()[3].F_rate, 2000);
  EXPECT_TRUE(std::isinf(scene.actuators()[2].F_rate));
  struct Every final : SampleSink {
    void Write(double, const std::vector<AgentSample>& samples) override {
      for (size_t a = 2; a < 4; ++a) {
        F = std::max(F, std::fabs(samples[a].input.F));
        T = std::max(T, std::fabs(samples[a].input.T));
        if (a == 3 && !first) {
          rate_F = std::max(rate_F, std::fabs(samples[a].input.F - last_F) / 1e-3);
          rate_T = std::max(rate_T, std::fabs(samples[a].input.T - last_T) / 1e-3);
        }
        if (a == 3) last_F = samples[a].input.F, last_T = samples[a].input.T;
        saturated = saturated || samples[a].F_saturated || samples[a].T_saturated;
      }
      first = false;
    }
    double F = 0, T = 0, rate_F = 0, rate_T = 0, last_F = 0, last_T = 0;
    bool first = true, saturated = false;
  };
  for (const std::string law : {"velocity", "no-velocity"}) {
    RunSettings settings = RunSettings::FromScene(scene);
    settings.law = law;
    settings.duration = 20;
    settings.sample_period = settings.timestep;  // every step
    auto simulation = MakeSimulation(scene, settings);
    Every every;
    const RunResult result = RunSimulation(*simulation, scene, settings, &every);
    ASSERT_EQ(result.status, RunResult::Status::kCompleted) << result.message;
    std::printf("%s: largest |F| %.3f N, |T| %.3f N m; usv4's fastest dF/dt %.1f N/s, dT/dt %.1f N m/s; saturated %.1f %% of "
                "the time (usv3 F)\n",
                law.c_str(), every.F, every.T, every.rate_F, every.rate_T, 100 * result.agents[2].saturated_F);
    EXPECT_LE(every.F, 500);
    EXPECT_LE(every.T, 1000);
    EXPECT_LE(every.rate_F, 2000 * (1 + 1e-9));
    EXPECT_LE(every.rate_T, 5000 * (1 + 1e-9));
    EXPECT_TRUE(every.saturated) << "the paper's gains ask for more than 500 N";
    EXPECT_GT(result.agents[2].saturated_F + result.agents[2].saturated_T, 0);
    EXPECT_LE(result.agents[2].saturated_F, 1);
  }
}

// limits far beyond what is asked, without thruster dynamics: the paper's run, bit for bit
TEST(Actuators, LimitsThatNeverBindChangeNothing) {
  const Scene wide = Scene::Load(PaperSceneWith(Limits("flotilla/actuators/", {{"F_min", -1e9}, {"F_max", 1e9}, {"T_max", 1e9}})));
  const Scene paper = Scene::Load(PaperSceneWith(""));
  ASSERT_TRUE(wide.has_actuators());
  ASSERT_FALSE(paper.has_actuators());
  RunSettings settings = RunSettings::FromScene(paper);
  settings.duration = 10;
  std::vector<AgentSample> a, b;
  auto one = MakeSimulation(wide, settings), two = MakeSimulation(paper, settings);
  for (long k = 0; k < StepCount(settings); ++k) {
    one->Step();
    two->Step();
  }
  one->Sample(&a);
  two->Sample(&b);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].motion.hand_point, b[i].motion.hand_point);
    EXPECT_EQ(a[i].input.F, b[i].input.F);
  }
}

TEST(Actuators, MujocoMatchesTheAnalyticModelWithThrusterDynamics) {
  const Scene scene = Scene::Load(PaperSceneWith(kRealistic + Limits("flotilla/actuators/", {{"F_rate", 3000}})));
  RunSettings settings = RunSettings::FromScene(scene);
  settings.duration = 20;
  settings.boundary_layer = 0.01;
  EXPECT_LE(testing::WorstOnEveryEngine(scene, settings, "saturated thrusters of 0.2 s"), 1e-6);
}

TEST(TwinPropellers, TheOtterSceneMatchesTheAnalyticModel) {
  const Scene scene = Scene::Load(testing::SourceDir() + "/scenes/otter_four.xml");
  ASSERT_TRUE(scene.actuators()[2].propellers());
  RunSettings settings = RunSettings::FromScene(scene);
  settings.duration = 10;
  settings.boundary_layer = 0.01;
  EXPECT_LE(testing::WorstOnEveryEngine(scene, settings, "otter_four", {"velocity"}), 1e-6);
}

TEST(Actuators, SummaryRecordsLimitsAndSaturation) {
  const std::string scene = PaperSceneWith(kRealistic);
  const std::string out = ::testing::TempDir() + "/actuator_run";
  const testing::ShellResult run = testing::RunShell(std::string(FLOTILLA_BINARY) + " run " + scene + " --no-plots --duration 5 --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  std::ifstream file(out + "/summary.json");
  const nlohmann::json j = nlohmann::json::parse(file);
  EXPECT_EQ(j["actuators"][2]["F_max"], 500);
  EXPECT_EQ(j["actuators"][2]["tau"], 0.2);
  EXPECT_TRUE(j["actuators"][2]["F_rate"].is_null());  // none
  const double f = j["agents"][2]["saturated_fraction"]["F"].get<double>();
  EXPECT_GT(f, 0);
  EXPECT_LT(f, 1);
  EXPECT_EQ(j["agents"][0]["saturated_fraction"]["F"], 0);  // prescribed leaders have no actuators
}

// The README's table: the paper's scene, 60 s, with the realistic actuators, 20 Hz digital
// control, 5 cm noise on relative positions, links of 50 ms delay and 5 % loss.
TEST(Robustness, RealisticActuatorsAndSensors) {
  const std::string digital = "<numeric name=\"flotilla/control_rate\" data=\"20\"/>"
                              "<numeric name=\"flotilla/sensor_noise\" data=\"0.05 0 0 0 0\"/>";
  const std::vector<std::pair<std::string, std::string>> conditions = {
      {"none", ""}, {"actuators", kRealistic}, {"20 Hz, noise", digital}, {"both", kRealistic + digital},
      {"links", digital + "<numeric name=\"flotilla/links\" data=\"0.05 0 0.05 0\"/>"},
      {"all", kRealistic + digital + "<numeric name=\"flotilla/links\" data=\"0.05 0 0.05 0\"/>"}};
  std::map<std::string, double> final_error;
  for (const auto& [name, keys] : conditions) {
    const Scene scene = Scene::Load(PaperSceneWith(keys));
    for (const std::string law : {"velocity", "no-velocity"}) {
      RunSettings settings = RunSettings::FromScene(scene);
      settings.law = law;
      settings.duration = 60;
      auto simulation = MakeSimulation(scene, settings);
      const RunResult r = RunSimulation(*simulation, scene, settings, nullptr);
      ASSERT_EQ(r.status, RunResult::Status::kCompleted) << r.message;
      double worst = 0, rms = 0, iae = 0, effort = 0, saturated = 0;
      for (const AgentSummary& a : r.agents) {
        if (a.role != Role::kFollower) continue;
        worst = std::max(worst, a.final_error);
        rms = std::max(rms, a.rms_settled);
        iae += a.iae;
        effort += a.effort_T;
        saturated = std::max(saturated, a.saturated_T);
      }
      std::printf("%-14s %-12s final %.2e m, RMS after 30 s %.2e m, IAE %.1f m s, effort |T| %.0f N m s, T saturated %.0f %%\n",
                  name.c_str(), law.c_str(), worst, rms, iae, effort, 100 * saturated);
      final_error[name + " " + law] = worst;
    }
  }
  // law 1 holds the formation under all of it; law 2 does not with the limits (it asks for more
  // than they give nearly all the time and never settles)
  // (law 1: within 0.2 m at the end in every condition; 9.2e-2 m with everything at once)
  for (const char* name : {"none", "actuators", "20 Hz, noise", "both", "links", "all"}) {
    EXPECT_LT(final_error[std::string(name) + " velocity"], 0.2) << name;
  }
  EXPECT_LT(final_error["20 Hz, noise no-velocity"], 0.2);
  EXPECT_GT(final_error["actuators no-velocity"], 1.0);
  EXPECT_GT(final_error["both no-velocity"], 1.0);
  EXPECT_GT(final_error["all no-velocity"], 1.0);
}

TEST(Actuators, EveryKeyRefusesABadValue) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {Limits("flotilla/actuators/", {{"F_min", 5}}), "vessel 'usv1''s actuators: F_min = 5 and F_max = inf must hold 0"},
      {Limits("flotilla/actuators/", {{"T_max", -5}}), "T_min = -inf and T_max = -5 must hold 0"},
      {Limits("flotilla/actuators/", {{"F_rate", 100}}), "a rate limit needs thruster dynamics: tau > 0"},
      {Limits("flotilla/actuators/", {{"tau", 0.1}, {"F_rate", -1}}), "rate limits F_rate = -1, T_rate = inf must be > 0"},
      {Limits("flotilla/actuators/", {{"tau", -0.1}}), "tau = -0.1 s must be >= 0"},
      {Limits("flotilla/actuators/", {{"F_maxx", 1}}), "'F_maxx' is not an actuator parameter"},
      {Limits("flotilla/actuators/catamaran/", {{"F_max", 1}}), "is for vessel type 'catamaran', which gives no hull by name"},
      {Limits("usv3/actuators/", {{"F_mx", 1}}), "is not a vessel key of Flotilla's"},
      {"<numeric name=\"flotilla/actuators/F_max\" data=\"1 2\"/>", "has 2 numbers, needs 1 (forward surge force limit, N (>= 0))"},
      {Limits("usv3/actuators/", {{"F_max", -3}}), "custom numeric 'usv3/actuators/F_max': vessel 'usv3''s actuators"},
      {Limits("flotilla/actuators/paper_usv/", {{"T_min", 1}}), "custom numeric 'flotilla/actuators/paper_usv/T_min': vessel 'usv1''s"},
      {Limits("flotilla/actuators/", {{"prop_arm", 0.4}}), "propellers need prop_k_forward and prop_k_reverse > 0"},
      {Limits("flotilla/actuators/", {{"prop_arm", 0.4}, {"prop_k_forward", 0.01}, {"prop_k_reverse", 0.01}, {"prop_n_max", 100}}),
       "propellers need prop_n_min < 0 < prop_n_max"},
      {Limits("flotilla/actuators/", {{"prop_arm", 0.4}, {"prop_k_forward", 0.01}, {"prop_k_reverse", 0.01}, {"prop_n_max", 100},
                                      {"prop_n_min", -100}, {"F_max", 10}}),
       "propellers give their own limits and dynamics"},
      {Limits("flotilla/actuators/", {{"prop_arm", -1}}), "prop_arm = -1 m must be > 0"},
  };
  for (const auto& [keys, message] : cases) {
    try {
      Scene::Load(PaperSceneWith(keys));
      ADD_FAILURE() << "loaded: " << keys;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << keys << "\n" << e.what();
    }
  }
  // the nearest scope wins: the vessel's over its type's over the fleet's
  const Scene scene = Scene::Load(PaperSceneWith(Limits("flotilla/actuators/", {{"F_max", 100}}) +
                                                 Limits("flotilla/actuators/paper_usv/", {{"F_max", 200}}) +
                                                 Limits("usv4/actuators/", {{"F_max", 300}})));
  EXPECT_EQ(scene.actuators()[2].F_max, 200);
  EXPECT_EQ(scene.actuators()[3].F_max, 300);
}

}  // namespace
}  // namespace flotilla
