// The MuJoCo vessel (plugin) against the analytic model, closed forms and bad parameters.
#include "flotilla/hydrodynamics.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <thread>
#include <vector>

#include "flotilla/analytic_vessel.h"
#include "flotilla/integrator.h"
#include "flotilla/waves.h"
#include "flotilla/wind.h"
#include "flotilla/scene.h"
#include "test_support.h"

namespace flotilla {
namespace {

using testing::DataPtr;
using testing::LoadXml;
using testing::ModelPtr;
using testing::PaperDisturbance;
using testing::SceneXml;
using testing::VesselBody;
using testing::VesselMotors;

// A model from MJCF text and the hulls its file gives by name (the shipped types do): the
// compiled model keeps no class names, so, like Scene::Load, the test hands them to the plugin.
struct Loaded {
  ModelPtr model;
  std::map<std::string, NamedHull> hulls;
  HydrodynamicsOptions options() const {
    HydrodynamicsOptions o;
    o.named_hulls = &hulls;
    return o;
  }
  mjModel* get() const { return model.get(); }
  explicit operator bool() const { return model != nullptr; }
};

Loaded LoadWithHulls(const std::string& xml, std::string* error = nullptr) {
  const std::string path = testing::WriteTempXml(xml);
  char message[1000] = "";
  Loaded loaded;
  loaded.model.reset(mj_loadXML(path.c_str(), nullptr, message, sizeof(message)));
  if (loaded.model) loaded.hulls = ReadNamedHulls(path, loaded.model.get());
  std::remove(path.c_str());
  if (!loaded.model && error) *error = message;
  return loaded;
}

// open-loop inputs exciting surge, sway and yaw together
double SurgeForce(double t) { return 200 + 150 * std::sin(0.5 * t); }
double YawMoment(double t) { return 80 * std::sin(0.3 * t) + 40 * std::cos(1.1 * t); }

// stateless, so it serves every model and thread; evaluated at each RK4 stage time
void OpenLoopControl(const mjModel* m, mjData* d) {
  for (int i = 0; i + 1 < m->nu; i += 2) {
    d->ctrl[i] = SurgeForce(d->time);
    d->ctrl[i + 1] = YawMoment(d->time);
  }
}
void NoControl(const mjModel*, mjData*) {}

struct Deviation {
  double position = 0, heading = 0;
};

const VesselState kStart{3.0, -2.0, 0.6, 1.2, -0.3, 0.15};

VesselVector ToState(const VesselState& k) {
  VesselVector s;
  s << k.x, k.y, k.psi, k.u, k.v, k.r;
  return s;
}

// runs every vessel of the model open loop in MuJoCo and on its own analytic model, in still water
// or in `current`
Deviation CompareOpenLoop(const Loaded& loaded, int integrator, double dt, double duration,
                          std::shared_ptr<const Flow> current = nullptr, std::shared_ptr<const Flow> wind = nullptr,
                          std::shared_ptr<const Waves> waves = nullptr) {
  mjModel* m = loaded.get();
  m->opt.integrator = integrator;
  m->opt.timestep = dt;
  std::vector<Disturbance> disturbances;
  for (const VesselBinding& v : FindVessels(m, loaded.options())) disturbances.push_back(v.disturbance);
  Environment environment;
  environment.Add(std::make_unique<DisturbanceEffect>(disturbances));
  environment.SetCurrent(current);
  if (wind) {
    std::vector<HullParameters> hulls;
    for (const VesselBinding& v : FindVessels(m, loaded.options())) hulls.push_back(v.hull);
    environment.SetWind(wind);
    environment.Add(std::make_unique<WindEffect>(wind, hulls));
  }
  if (waves) {
    std::vector<HullParameters> hulls;
    for (const VesselBinding& v : FindVessels(m, loaded.options())) hulls.push_back(v.hull);
    environment.SetWaves(waves);
    environment.Add(std::make_unique<WaveEffect>(waves, hulls));
  }
  HydrodynamicsOptions options = loaded.options();
  options.environment = &environment;
  Hydrodynamics hydro(m, options);
  DataPtr d(mj_makeData(m));
  std::vector<AnalyticVessel> models;
  std::vector<VesselVector> states;
  for (size_t i = 0; i < hydro.vessels().size(); ++i) {
    const VesselBinding& v = hydro.vessels()[i];
    VesselState k = kStart;
    k.y += 10.0 * static_cast<double>(i);
    SetVesselState(m, d.get(), v, k);
    models.emplace_back(v.hull, v.disturbance, AnalyticSea{current.get(), wind.get(), waves.get()});
    states.push_back(ToState(k));
  }
  mjcb_control = OpenLoopControl;
  Deviation dev;
  const long steps = std::lround(duration / dt);
  for (long n = 0; n < steps; ++n) {
    const double t = static_cast<double>(n) * dt;
    mj_step(m, d.get());
    for (size_t i = 0; i < models.size(); ++i) {
      const AnalyticVessel& model = models[i];
      std::function<VesselVector(double, const VesselVector&)> f =
          [&model](double tau, const VesselVector& x) {
            return model.Derivative(tau, x, SurgeForce(tau), YawMoment(tau));
          };
      states[i] = Rk4::Step(f, t, states[i], dt);
      const VesselState k = GetVesselState(m, d.get(), hydro.vessels()[i]);
      dev.position = std::max(dev.position, std::hypot(k.x - states[i][0], k.y - states[i][1]));
      dev.heading = std::max(dev.heading, std::fabs(k.psi - states[i][2]));
    }
  }
  mjcb_control = nullptr;
  return dev;
}

std::string OneVessel(const std::string& type) {
  return SceneXml(VesselBody("boat", type, 0, 0, 0), VesselMotors("boat"), PaperDisturbance("boat"));
}

class OpenLoopRk4 : public ::testing::TestWithParam<const char*> {};

TEST_P(OpenLoopRk4, MatchesAnalyticModelOver40s) {
  std::string error;
  Loaded m = LoadWithHulls(OneVessel(GetParam()), &error);
  ASSERT_TRUE(m) << error;
  const Deviation dev = CompareOpenLoop(m, mjINT_RK4, 1e-3, 40.0);
  RecordProperty("max_position_deviation_m", testing::Sci(dev.position));
  RecordProperty("max_heading_deviation_rad", testing::Sci(dev.heading));
  std::printf("%s: max position deviation %.3e m, heading %.3e rad\n", GetParam(), dev.position,
              dev.heading);
  EXPECT_LE(dev.position, 1e-6);
  EXPECT_LE(dev.heading, 1e-6);
}

// cybership2: nonlinear damping and a non-symmetric D_L, driven hard by the same inputs
INSTANTIATE_TEST_SUITE_P(EveryVesselType, OpenLoopRk4,
                         ::testing::Values("paper_usv", "monohull_ship", "cybership2"));

TEST(OpenLoopEuler, DeviationShrinksLinearlyWithTimestep) {
  std::string error;
  Loaded m = LoadWithHulls(OneVessel("paper_usv"), &error);
  ASSERT_TRUE(m) << error;
  const double coarse = CompareOpenLoop(m, mjINT_EULER, 2e-3, 40.0).position;
  const double fine = CompareOpenLoop(m, mjINT_EULER, 1e-3, 40.0).position;
  const double finer = CompareOpenLoop(m, mjINT_EULER, 5e-4, 40.0).position;
  const double order1 = std::log2(coarse / fine), order2 = std::log2(fine / finer);
  std::printf("Euler: deviation %.3e / %.3e / %.3e m at dt = 2 / 1 / 0.5 ms, order %.3f, %.3f\n",
              coarse, fine, finer, order1, order2);
  RecordProperty("euler_order", testing::Sci(order2));
  EXPECT_NEAR(order1, 1.0, 0.1);
  EXPECT_NEAR(order2, 1.0, 0.1);
}

TEST(HeterogeneousFleet, EachVesselFollowsItsOwnModel) {
  std::string bodies, motors, custom;
  const char* types[4] = {"paper_usv", "monohull_ship", "paper_usv", "monohull_ship"};
  for (int i = 0; i < 4; ++i) {
    const std::string name = "v" + std::to_string(i);
    bodies += VesselBody(name, types[i], 0, 0, 0);
    motors += VesselMotors(name);
    custom += PaperDisturbance(name);
  }
  std::string error;
  Loaded m = LoadWithHulls(SceneXml(bodies, motors, custom), &error);
  ASSERT_TRUE(m) << error;
  const Deviation dev = CompareOpenLoop(m, mjINT_RK4, 1e-3, 20.0);
  EXPECT_LE(dev.position, 1e-6);
  EXPECT_LE(dev.heading, 1e-6);
  // the two types really differ: same inputs, different paths
  Hydrodynamics hydro(m.get(), m.options());
  EXPECT_NE(hydro.vessels()[0].hull.m33, hydro.vessels()[1].hull.m33);
}

TEST(ClosedForm, ConstantSurgeForceFromRest) {
  std::string error;
  Loaded m = LoadWithHulls(SceneXml(VesselBody("boat", "paper_usv", 1, 2, 35), VesselMotors("boat")), &error);
  ASSERT_TRUE(m) << error;
  Hydrodynamics hydro(m.get(), m.options());
  DataPtr d(mj_makeData(m.get()));
  mjcb_control = NoControl;
  const double F = 300, d11 = 75, m11 = 220;
  d->ctrl[0] = F;
  double worst = 0, sideways = 0;
  for (int n = 1; n <= 20000; ++n) {
    mj_step(m.get(), d.get());
    const VesselState k = GetVesselState(m.get(), d.get(), hydro.vessels()[0]);
    const double expected = F / d11 * (1 - std::exp(-d11 * d->time / m11));
    worst = std::max(worst, std::fabs(k.u - expected));
    sideways = std::max({sideways, std::fabs(k.v), std::fabs(k.r)});
  }
  mjcb_control = nullptr;
  EXPECT_LT(worst, 1e-10);
  // v and r stay at zero up to round-off (the yaw-rotated frame rounds at 1e-16 per step)
  EXPECT_LT(sideways, 1e-9);
}

//---------------------------------------------------------------------------------------------
// ocean current

std::shared_ptr<const Flow> ConstantCurrent(double speed, double direction_deg) {
  FlowSpec spec;
  spec.speed = speed;
  spec.direction = direction_deg * M_PI / 180;
  return std::make_shared<const Flow>(spec, 1, 0);
}

std::shared_ptr<const Flow> VaryingCurrent(uint64_t seed, double duration) {
  FlowSpec spec;
  spec.speed = 0.3;
  spec.direction = 2.0;
  spec.variation = FlowSpec::Variation{0.1, 0.15, 0.0, 0.8, 0.5};
  return std::make_shared<const Flow>(spec, seed, duration);
}

std::shared_ptr<const Flow> GustyWind(uint64_t seed, double duration) {
  FlowSpec spec;
  spec.speed = 8;
  spec.direction = 200 * M_PI / 180;
  spec.variation = FlowSpec::Variation{0.2, 1.5, 2, 14, 0.5};
  return std::make_shared<const Flow>(spec, seed, duration, "wind");
}

std::shared_ptr<const Waves> JonswapSea(uint64_t seed) {
  return std::make_shared<const Waves>(WaveSpec{0.5, 4, 3.3, 30 * M_PI / 180, 100}, seed);
}

// each part of the sea on its own and all together, open loop, MuJoCo against the analytic model
class InTheSea : public ::testing::TestWithParam<const char*> {};

TEST_P(InTheSea, MujocoMatchesTheAnalyticModelOver40s) {
  std::string error;
  Loaded m = LoadWithHulls(OneVessel(GetParam()), &error);
  ASSERT_TRUE(m) << error;
  struct Sea {
    const char* name;
    std::shared_ptr<const Flow> current, wind;
    std::shared_ptr<const Waves> waves;
  };
  const Sea seas[] = {{"constant current", ConstantCurrent(0.4, 120), nullptr, nullptr},
                      {"gauss_markov current", VaryingCurrent(5, 40), nullptr, nullptr},
                      {"gusty wind", nullptr, GustyWind(5, 40), nullptr},
                      {"jonswap waves", nullptr, nullptr, JonswapSea(5)},
                      {"all together", VaryingCurrent(6, 40), GustyWind(6, 40), JonswapSea(6)}};
  for (const Sea& sea : seas) {
    const Deviation dev = CompareOpenLoop(m, mjINT_RK4, 1e-3, 40.0, sea.current, sea.wind, sea.waves);
    std::string key = sea.name;
    for (char& c : key) c = c == ' ' ? '_' : c;
    RecordProperty(key + "_max_position_deviation_m", testing::Sci(dev.position));
    RecordProperty(key + "_max_heading_deviation_rad", testing::Sci(dev.heading));
    std::printf("%s, %s: max position deviation %.3e m, heading %.3e rad\n", GetParam(), sea.name, dev.position, dev.heading);
    EXPECT_LE(dev.position, 1e-6) << sea.name;
    EXPECT_LE(dev.heading, 1e-6) << sea.name;
  }
}

INSTANTIATE_TEST_SUITE_P(EveryVesselType, InTheSea, ::testing::Values("paper_usv", "monohull_ship", "cybership2"));

// the generated sea at a point over an hour: its mean square is H_s^2/16 and its spectrum peaks at T_p
TEST(JonswapSea, HasItsHeightAndPeakPeriodAndIsReproducible) {
  const WaveSpec spec{0.5, 4, 3.3, 0.4, 100};
  const Waves a(spec, 9), b(spec, 9), c(spec, 10);
  const double dt = 0.1;
  const int n = 36000;
  std::vector<double> record(n);
  double mean_square = 0;
  for (int k = 0; k < n; ++k) {
    record[k] = a.Elevation(3, -2, k * dt);
    mean_square += record[k] * record[k] / n;
  }
  // the periodogram on a grid of 0.005 rad/s, band-averaged over +-0.1 rad/s (some five harmonics)
  std::vector<double> omegas, power;
  for (double w = 0.6; w < 4.0; w += 0.005) {
    double re = 0, im = 0;
    for (int k = 0; k < n; ++k) {
      re += record[k] * std::cos(w * k * dt);
      im += record[k] * std::sin(w * k * dt);
    }
    omegas.push_back(w);
    power.push_back(re * re + im * im);
  }
  size_t peak = 0;
  double best = 0;
  for (size_t i = 20; i + 20 < power.size(); ++i) {
    double smooth = 0;
    for (size_t j = i - 20; j <= i + 20; ++j) smooth += power[j];
    if (smooth > best) { best = smooth; peak = i; }
  }
  const double tp = 2 * M_PI / omegas[peak];
  std::printf("JONSWAP Hs 0.5 m, Tp 4 s: mean square %.6f m^2 (Hs^2/16 = %.6f), peak period %.3f s\n", mean_square,
              0.25 / 16, tp);
  RecordProperty("mean_square_relative_error", testing::Sci(mean_square / (0.25 / 16) - 1));
  RecordProperty("peak_period_s", testing::Sci(tp));
  EXPECT_NEAR(mean_square / (0.25 / 16), 1, 0.05);
  EXPECT_NEAR(tp / 4, 1, 0.05);
  EXPECT_EQ(a.Elevation(1, 2, 33.3), b.Elevation(1, 2, 33.3));
  EXPECT_NE(a.Elevation(1, 2, 33.3), c.Elevation(1, 2, 33.3));
  // the harmonics hold H_s^2/16 exactly, and the slope is the elevation's derivative along the travel
  double sum = 0;
  for (const Waves::Harmonic& h : a.harmonics()) sum += h.amplitude * h.amplitude / 2;
  EXPECT_NEAR(sum, 0.25 / 16, 1e-15);
  const double e = 1e-6, x = 4, y = 1, t = 17;
  const double along = (a.Elevation(x + e * std::cos(0.4), y + e * std::sin(0.4), t) -
                        a.Elevation(x - e * std::cos(0.4), y - e * std::sin(0.4), t)) / (2 * e);
  EXPECT_NEAR(a.Slope(x, y, t), along, 1e-7);
}

// the world velocity of a MuJoCo vessel
std::array<double, 2> GroundVelocity(const mjModel* m, const mjData* d, const VesselBinding& v) {
  const VesselState k = GetVesselState(m, d, v);
  return {std::cos(k.psi) * k.u - std::sin(k.psi) * k.v, std::sin(k.psi) * k.u + std::cos(k.psi) * k.v};
}

// a vessel at rest with no inputs in a constant current drifts until it moves with the water
TEST(ClosedForm, AVesselAtRestDriftsToTheCurrentsVelocity) {
  // (the slowest mode: the paper USV's yaw, m33 / d33 = 15 s; CyberShip II's surge, 36 s)
  for (const auto& [type, seconds] : {std::pair{"paper_usv", 400}, {"cybership2", 600}}) {
    std::string error;
    Loaded m = LoadWithHulls(SceneXml(VesselBody("boat", type, 1, 2, 35), VesselMotors("boat")), &error);
    ASSERT_TRUE(m) << error;
    const auto current = ConstantCurrent(0.3, 60);
    Environment environment;
    environment.SetCurrent(current);
    HydrodynamicsOptions options = m.options();
    options.environment = &environment;
    Hydrodynamics hydro(m.get(), options);
    DataPtr d(mj_makeData(m.get()));
    mjcb_control = NoControl;
    for (int n = 0; n < seconds * 1000; ++n) mj_step(m.get(), d.get());
    mjcb_control = nullptr;
    const auto velocity = GroundVelocity(m.get(), d.get(), hydro.vessels()[0]);
    const FlowVelocity water = current->At(d->time);
    std::printf("%s after %d s: ground velocity (%.9f, %.9f), current (%.9f, %.9f) m/s\n", type, seconds, velocity[0],
                velocity[1], water.vx, water.vy);
    EXPECT_LT(std::hypot(velocity[0] - water.vx, velocity[1] - water.vy), 1e-6) << type;
    EXPECT_LT(std::fabs(GetVesselState(m.get(), d.get(), hydro.vessels()[0]).r), 1e-6) << type;
  }
}

// without damping or inputs, a constant current leaves 1/2 nu_r^T M nu_r where it was
TEST(ClosedForm, RelativeKineticEnergyIsConservedInAConstantCurrent) {
  const std::string xml = SceneXml(
      "<body name=\"boat\" pos=\"0 0 0\" childclass=\"paper_usv\"><joint class=\"vessel_x\"/>"
      "<joint class=\"vessel_y\"/><joint class=\"vessel_yaw\"/><geom user=\"220 295 745 3 0 0 0 0 1.4\"/><site name=\"boat\"/></body>",
      VesselMotors("boat"));
  std::string error;
  ModelPtr m = LoadXml(xml, &error);
  ASSERT_TRUE(m) << error;
  const auto current = ConstantCurrent(0.5, -40);
  Environment environment;
  environment.SetCurrent(current);
  HydrodynamicsOptions options;
  options.environment = &environment;
  Hydrodynamics hydro(m.get(), options);
  const VesselBinding& v = hydro.vessels()[0];
  DataPtr d(mj_makeData(m.get()));
  SetVesselState(m.get(), d.get(), v, {0, 0, 0.3, 1.5, -0.8, 0.4});
  auto relative_energy = [&] {
    const VesselState k = GetVesselState(m.get(), d.get(), v);
    const FlowVelocity c = current->At(d->time);
    const double u = k.u - (std::cos(k.psi) * c.vx + std::sin(k.psi) * c.vy);
    const double w = k.v - (-std::sin(k.psi) * c.vx + std::cos(k.psi) * c.vy);
    const HullParameters& p = v.hull;
    return 0.5 * (p.m11 * u * u + p.m22 * w * w + 2 * p.m23 * w * k.r + p.m33 * k.r * k.r);
  };
  mjcb_control = NoControl;
  const double e0 = relative_energy();
  for (int n = 0; n < 40000; ++n) mj_step(m.get(), d.get());
  mjcb_control = nullptr;
  const double drift = relative_energy() / e0 - 1;
  RecordProperty("relative_energy_drift", testing::Sci(drift));
  EXPECT_LE(std::fabs(drift), 1e-9);
  // and the ground-frame energy is not conserved: the current does work
  const VesselState k = GetVesselState(m.get(), d.get(), v);
  const double ground = 0.5 * (220 * k.u * k.u + 295 * k.v * k.v + 6 * k.v * k.r + 745 * k.r * k.r);
  EXPECT_GT(std::fabs(ground / e0 - 1), 1e-3);
}

// x' + mu x = w sampled exactly: stationary variance sigma^2, the same knots for the same seed
TEST(GaussMarkovCurrent, HasItsVarianceAndIsReproducible) {
  FlowSpec spec;
  spec.speed = 0.5;
  spec.direction = 0.3;
  spec.variation = FlowSpec::Variation{0.05, 0.1, 0.0, 100.0, 1.0};
  const Flow a(spec, 42, 2e5), b(spec, 42, 2e5), c(spec, 43, 2e5);
  double sum = 0, squares = 0;
  for (double v : a.knots()) {
    sum += v - 0.5;
    squares += (v - 0.5) * (v - 0.5);
  }
  const double n = static_cast<double>(a.knots().size());
  const double variance = squares / n - (sum / n) * (sum / n);
  std::printf("Gauss-Markov current: %zu knots, mean %.5f m/s, variance %.6f (theory %.6f) m^2/s^2\n", a.knots().size(),
              0.5 + sum / n, variance, 0.01);
  RecordProperty("variance_relative_error", testing::Sci(variance / 0.01 - 1));
  EXPECT_NEAR(variance, 0.01, 0.001);
  EXPECT_NEAR(sum / n, 0, 0.01);
  EXPECT_EQ(a.knots(), b.knots());
  EXPECT_NE(a.knots(), c.knots());
  // the lag-one correlation of exact sampling is e^{-mu interval}
  double lag = 0;
  for (size_t k = 1; k < a.knots().size(); ++k) lag += (a.knots()[k] - 0.5) * (a.knots()[k - 1] - 0.5);
  EXPECT_NEAR(lag / (n - 1) / variance, std::exp(-0.05), 0.01);
  // bounds hold, also between knots, and the acceleration is the speed's derivative
  spec.variation->v_min = 0.45;
  spec.variation->v_max = 0.52;
  const Flow bounded(spec, 42, 1000);
  for (double t = 0; t < 1000; t += 0.01) {
    ASSERT_GE(bounded.Speed(t), 0.45 - 1e-12) << t;  // to round-off
    ASSERT_LE(bounded.Speed(t), 0.52 + 1e-12) << t;
  }
  const double t = 10.25, h = 1e-6;
  const FlowVelocity at = bounded.At(t);
  EXPECT_NEAR(at.ax, (bounded.At(t + h).vx - bounded.At(t - h).vx) / (2 * h), 1e-6);
  EXPECT_NEAR(bounded.At(11.0 - 1e-12).ax, bounded.At(11.0).ax, 1e-9);  // continuous at a knot
  EXPECT_NEAR(std::hypot(at.vx, at.vy), bounded.Speed(t), 1e-15);
}

// a vessel type with quadratic surge damping only (d11 = 0, d11_u = X): a constant force F gives
// the terminal speed sqrt(F / X)
TEST(ClosedForm, QuadraticSurgeDampingGivesTerminalSpeed) {
  // slow enough that straight-ahead motion is stable (at 5.5 m/s the Munk moment turns this hull)
  const double F = 300, X = 100;
  const std::string xml =
      "<mujoco><include file=\"$MODELS/common.xml\"/><default><default class=\"quad\"><geom type=\"box\" "
      "size=\"1 0.4 0.2\" mass=\"100\"/></default></default><worldbody>" +
      VesselBody("boat", "quad", 0, 0, 20) + "</worldbody><actuator>" + VesselMotors("boat") +
      "</actuator><custom>"
      "<numeric name=\"flotilla/hull/quad/m11\" data=\"220\"/><numeric name=\"flotilla/hull/quad/m22\" data=\"295\"/>"
      "<numeric name=\"flotilla/hull/quad/m33\" data=\"745\"/><numeric name=\"flotilla/hull/quad/m23\" data=\"0\"/>"
      "<numeric name=\"flotilla/hull/quad/d11\" data=\"0\"/><numeric name=\"flotilla/hull/quad/d22\" data=\"105\"/>"
      "<numeric name=\"flotilla/hull/quad/d33\" data=\"50\"/><numeric name=\"flotilla/hull/quad/d23\" data=\"0\"/>"
      "<numeric name=\"flotilla/hull/quad/l\" data=\"1.4\"/><numeric name=\"flotilla/hull/quad/d11_u\" data=\"100\"/>"
      "</custom></mujoco>";
  std::string error;
  Loaded m = LoadWithHulls(xml, &error);
  ASSERT_TRUE(m) << error;
  Hydrodynamics hydro(m.get(), m.options());
  ASSERT_EQ(hydro.vessels()[0].hull.d11_u, X);
  DataPtr d(mj_makeData(m.get()));
  mjcb_control = NoControl;
  d->ctrl[0] = F;
  // u' = (F - X u^2) / m11 from rest: u = u_t tanh(t X u_t / m11), u_t = 1.73 m/s
  const double terminal = std::sqrt(F / X);
  double worst = 0;
  for (int n = 1; n <= 40000; ++n) {
    mj_step(m.get(), d.get());
    const double u = GetVesselState(m.get(), d.get(), hydro.vessels()[0]).u;
    worst = std::max(worst, std::fabs(u - terminal * std::tanh(d->time * X * terminal / 220)));
  }
  mjcb_control = nullptr;
  const double u = GetVesselState(m.get(), d.get(), hydro.vessels()[0]).u;
  RecordProperty("terminal_speed_relative_error", testing::Sci(u / terminal - 1));
  EXPECT_LT(std::fabs(u / terminal - 1), 1e-6);
  EXPECT_LT(worst, 1e-9);
}

// kinetic energy 1/2 nu^T M nu of the MuJoCo vessel
double KineticEnergy(const mjModel* m, const mjData* d, const VesselBinding& v) {
  const VesselState k = GetVesselState(m, d, v);
  const HullParameters& p = v.hull;
  return 0.5 * (p.m11 * k.u * k.u + p.m22 * k.v * k.v + 2 * p.m23 * k.v * k.r + p.m33 * k.r * k.r);
}

double EnergyRatioAfter40s(const std::string& hull_user) {
  const std::string xml = SceneXml(
      "<body name=\"boat\" pos=\"0 0 0\" childclass=\"paper_usv\"><joint class=\"vessel_x\"/>"
      "<joint class=\"vessel_y\"/><joint class=\"vessel_yaw\"/><geom user=\"" + hull_user +
          "\"/><site name=\"boat\"/></body>",
      VesselMotors("boat"));
  std::string error;
  ModelPtr m = LoadXml(xml, &error);
  EXPECT_TRUE(m) << error;
  if (!m) return NAN;
  Hydrodynamics hydro(m.get());
  DataPtr d(mj_makeData(m.get()));
  SetVesselState(m.get(), d.get(), hydro.vessels()[0], {0, 0, 0.3, 1.5, -0.8, 0.4});
  mjcb_control = NoControl;
  const double e0 = KineticEnergy(m.get(), d.get(), hydro.vessels()[0]);
  for (int n = 0; n < 40000; ++n) mj_step(m.get(), d.get());
  mjcb_control = nullptr;
  return KineticEnergy(m.get(), d.get(), hydro.vessels()[0]) / e0;
}

TEST(ClosedForm, KineticEnergyConservedWithoutDamping) {
  const double ratio = EnergyRatioAfter40s("220 295 745 3 0 0 0 0 1.4");
  RecordProperty("energy_relative_drift", testing::Sci(ratio - 1));
  EXPECT_LE(std::fabs(ratio - 1), 1e-9);
}

TEST(ClosedForm, KineticEnergyDecaysWithDamping) {
  EXPECT_LT(EnergyRatioAfter40s("220 295 745 3 75 105 50 -25 1.4"), 0.01);
}

TEST(AddedMass, MassMatrixHoldsFullInertiaAndEnergyMatches) {
  Loaded m = LoadWithHulls(OneVessel("paper_usv"));
  ASSERT_TRUE(m);
  Hydrodynamics hydro(m.get(), m.options());
  DataPtr d(mj_makeData(m.get()));
  SetVesselState(m.get(), d.get(), hydro.vessels()[0], {0, 0, 0.7, 1.0, 0.5, -0.2});
  mjcb_control = NoControl;
  mj_forward(m.get(), d.get());
  mjcb_control = nullptr;
  // MuJoCo's own energy sees the added mass because it lives in qM
  mjtNum dense[9];
  mj_fullM(m.get(), dense, d->qM);
  const double c = std::cos(0.7), s = std::sin(0.7);
  // J M J^T with J = blockdiag(R, 1)
  EXPECT_NEAR(dense[0], c * c * 220 + s * s * 295, 1e-9);
  EXPECT_NEAR(dense[1], c * s * (220 - 295), 1e-9);
  EXPECT_NEAR(dense[2], -s * 3, 1e-9);
  EXPECT_NEAR(dense[8], 745, 1e-9);
  // a second callback run must not add the added mass twice
  hydro.Apply(m.get(), d.get());
  mjtNum again[9];
  mj_fullM(m.get(), again, d->qM);
  for (int i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(again[i], dense[i]);
}

// a heading kept with its angle is reused at exactly that angle (its bits: not at -0 for +0)
TEST(KnownHeading, IsReusedAtTheSameAngleOnly) {
  KnownHeading k;
  EXPECT_EQ(k.At(0.3).c, std::cos(0.3));  // none kept yet
  k.Set(0.3, Heading(7, 8));               // not the heading of 0.3: shows when it is reused
  EXPECT_EQ(k.At(0.3).c, 7);
  EXPECT_EQ(k.At(std::nextafter(0.3, 1.0)).c, std::cos(std::nextafter(0.3, 1.0)));
  k.Set(0.0, Heading(0.0));
  EXPECT_TRUE(std::signbit(k.At(-0.0).s));
  EXPECT_FALSE(std::signbit(k.At(0.0).s));
}

// the hydrodynamics with the engine's headings: bit for bit as without them, and it uses them
TEST(KnownHeading, TheHydrodynamicsGivesTheSameForcesWithThem) {
  Loaded m = LoadWithHulls(OneVessel("paper_usv"));
  ASSERT_TRUE(m);
  Hydrodynamics hydro(m.get(), m.options());
  DataPtr d(mj_makeData(m.get()));
  SetVesselState(m.get(), d.get(), hydro.vessels()[0], {1, 2, 0.7, 1.0, 0.5, -0.2});
  mj_kinematics(m.get(), d.get());
  auto forces = [&](const KnownHeading* known) {
    mju_zero(d->qfrc_passive, m.get()->nv);
    hydro.Apply(m.get(), d.get(), 0, known);
    return std::vector<double>(d->qfrc_passive, d->qfrc_passive + m.get()->nv);
  };
  const std::vector<double> without = forces(nullptr);
  const double yaw = d->qpos[hydro.vessels()[0].qpos_adr + 2];
  KnownHeading known;
  known.Set(yaw, Heading(yaw));
  EXPECT_EQ(forces(&known), without);
  known.Set(yaw, Heading(0.6, 0.8));
  EXPECT_NE(forces(&known), without);
  known.Set(std::nextafter(yaw, 10.0), Heading(0.6, 0.8));  // another angle: not used
  EXPECT_EQ(forces(&known), without);
}

// MuJoCo's bias force qfrc_bias for a lone body on slide x, slide y, hinge z with its centre of
// mass at `ipos`, gravity off, at a moving state
std::vector<double> RigidBias(const std::string& ipos) {
  ModelPtr m = LoadXml(
      "<mujoco><option><flag gravity=\"disable\"/></option><worldbody><body name=\"v\">"
      "<joint type=\"slide\" axis=\"1 0 0\"/><joint type=\"slide\" axis=\"0 1 0\"/><joint type=\"hinge\" axis=\"0 0 1\"/>"
      "<inertial pos=\"" + ipos + "\" quat=\"0.9 0 0 0.3\" mass=\"180\" diaginertia=\"10 90 98.55\"/>"
      "</body></worldbody></mujoco>");
  DataPtr d(mj_makeData(m.get()));
  const double q[3] = {3.0, -2.0, 0.7}, v[3] = {1.5, -0.8, 0.9};
  std::copy(q, q + 3, d->qpos);
  std::copy(v, v + 3, d->qvel);
  mj_forward(m.get(), d.get());
  return std::vector<double>(d->qfrc_bias, d->qfrc_bias + 3);
}

// The vessel engine skips mj_comVel and mj_rne for its vessel models (VesselForward's
// bias_free): what the hydrodynamics accepts, a centre of mass at the body origin, has a constant
// rigid mass matrix and so no bias force at all. Off the origin, the same body has one.
TEST(RigidBias, IsZeroWithTheCentreOfMassAtTheBodyOrigin) {
  for (double f : RigidBias("0 0 0")) EXPECT_LE(std::fabs(f), 1e-12);
  const std::vector<double> offset = RigidBias("0.3 0 0");
  EXPECT_GT(std::fabs(offset[0]) + std::fabs(offset[1]), 10.0);  // m * x_g * r^2 = 43.7 N
}

// runs one vessel for a few seconds and returns its final qpos
std::vector<double> RunAlone(const std::string& type) {
  Loaded m = LoadWithHulls(OneVessel(type));
  Hydrodynamics hydro(m.get(), m.options());
  DataPtr d(mj_makeData(m.get()));
  SetVesselState(m.get(), d.get(), hydro.vessels()[0], kStart);
  for (int n = 0; n < 5000; ++n) mj_step(m.get(), d.get());
  return std::vector<double>(d->qpos, d->qpos + m.get()->nq);
}

TEST(Registry, TwoThreadsGiveBitIdenticalResults) {
  mjcb_control = OpenLoopControl;
  const std::vector<double> a_alone = RunAlone("paper_usv");
  const std::vector<double> b_alone = RunAlone("monohull_ship");
  std::vector<double> a_thread, b_thread;
  std::thread ta([&] { a_thread = RunAlone("paper_usv"); });
  std::thread tb([&] { b_thread = RunAlone("monohull_ship"); });
  ta.join();
  tb.join();
  mjcb_control = nullptr;
  EXPECT_EQ(a_alone, a_thread);
  EXPECT_EQ(b_alone, b_thread);
  EXPECT_NE(a_alone, b_alone);
}

// loading a vessel with a hull user string must fail naming the vessel and parameter
std::string AttachError(const std::string& hull_user, const std::string& extra = "") {
  const std::string xml = SceneXml(
      "<body name=\"skiff\" childclass=\"paper_usv\"><joint class=\"vessel_x\"/>"
      "<joint class=\"vessel_y\"/><joint class=\"vessel_yaw\"/><geom user=\"" + hull_user +
          "\"/><site name=\"skiff\"/></body>",
      VesselMotors("skiff"), extra);
  std::string error;
  ModelPtr m = LoadXml(xml, &error);
  if (!m) return "load failed: " + error;
  try {
    Hydrodynamics hydro(m.get());
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(BadParameters, MissingHullParameters) {
  const std::string error = AttachError("0 0 0 0 0 0 0 0 0");
  EXPECT_NE(error.find("vessel 'skiff'"), std::string::npos) << error;
  EXPECT_NE(error.find("no hull parameters"), std::string::npos) << error;
}

TEST(BadParameters, MissingValueLeavesZero) {
  // l missing: MuJoCo sizes geom user data by the longest entry, so 8 values is what it holds
  std::string error = AttachError("220 295 745 3 75 105 50 -25");
  EXPECT_NE(error.find("vessel 'skiff'"), std::string::npos) << error;
  EXPECT_NE(error.find("holds 8 values; the hull needs 9"), std::string::npos) << error;
  // with room for 9 values MuJoCo pads with zero, which the check reports as l = 0
  error = AttachError("220 295 745 3 75 105 50 -25", "</custom><size nuser_geom=\"9\"/><custom>");
  EXPECT_NE(error.find("vessel 'skiff'"), std::string::npos) << error;
  EXPECT_NE(error.find("l = 0"), std::string::npos) << error;
}

TEST(BadParameters, InertiaNotPositiveDefinite) {
  const std::string error = AttachError("220 295 745 600 75 105 50 -25 1.4");
  EXPECT_NE(error.find("vessel 'skiff'"), std::string::npos) << error;
  EXPECT_NE(error.find("m23 = 600"), std::string::npos) << error;
  EXPECT_NE(error.find("positive definite"), std::string::npos) << error;
  EXPECT_NE(AttachError("-220 295 745 3 75 105 50 -25 1.4").find("m11 = -220"), std::string::npos);
}

TEST(BadParameters, NegativeDamping) {
  const std::string error = AttachError("220 295 745 3 -75 105 50 -25 1.4");
  EXPECT_NE(error.find("vessel 'skiff'"), std::string::npos) << error;
  EXPECT_NE(error.find("d11 = -75"), std::string::npos) << error;
  EXPECT_NE(error.find("negative damping"), std::string::npos) << error;
  EXPECT_NE(AttachError("220 295 745 3 75 105 50 -250 1.4").find("d23 = -250"), std::string::npos);
}

TEST(BadParameters, MalformedDisturbance) {
  const std::string error = AttachError("220 295 745 3 75 105 50 -25 1.4",
                                        "<numeric name=\"skiff/w_u\" data=\"50 30 2\"/>");
  EXPECT_NE(error.find("vessel 'skiff'"), std::string::npos) << error;
  EXPECT_NE(error.find("skiff/w_u"), std::string::npos) << error;
}

TEST(NamedHulls, ReplaceTheUserDataOfTheirBodies) {
  // standalone: the caller says which bodies have which hull (Scene::Load does it from the file)
  const std::string xml = SceneXml(
      "<body name=\"skiff\" childclass=\"paper_usv\"><joint class=\"vessel_x\"/><joint class=\"vessel_y\"/>"
      "<joint class=\"vessel_yaw\"/><geom user=\"220 295 745 3 75 105 50 -25 1.4\"/><site name=\"skiff\"/></body>",
      VesselMotors("skiff"));
  ModelPtr m = LoadXml(xml);
  ASSERT_TRUE(m);
  std::map<std::string, NamedHull> hulls;
  hulls["skiff"] = NamedHull{0, "skiff_type", HullParameters::FromArray(std::array<double, 9>{200, 250, 80, 0, 80, 100, 50, 0, 1}.data())};
  HydrodynamicsOptions options;
  options.named_hulls = &hulls;
  EXPECT_EQ(FindVessels(m.get(), options)[0].hull.d11, 80);
  EXPECT_EQ(FindVessels(m.get())[0].hull.d11, 75);  // without them, the user data
  auto error = [&] {
    try {
      FindVessels(m.get(), options);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  hulls["skiff"].hull.d11 = -80;
  EXPECT_NE(error().find("vessel 'skiff': hull parameter d11 = -80 is negative damping (custom numeric "
                         "'flotilla/hull/skiff_type/d11')"), std::string::npos) << error();
  hulls["skiff"].geom = 3;
  EXPECT_NE(error().find("its hull geom 3 is not one of its 1 geoms"), std::string::npos) << error();
}

TEST(Disturbance, EvaluatesConstantPlusSinusoids) {
  const double data[7] = {50, 30, 2, 0, 30, 10, 0.5};
  AxisDisturbance w;
  ASSERT_EQ(AxisDisturbance::Parse(data, 7, &w), "");
  EXPECT_DOUBLE_EQ(w(0.3), 50 + 30 * std::sin(0.6) + 30 * std::sin(3.0 + 0.5));
  EXPECT_DOUBLE_EQ(w.Bound(), 110);
}

TEST(ModelYaw, PoseRoundTripsThroughJoints) {
  Loaded m = LoadWithHulls(SceneXml(VesselBody("boat", "paper_usv", 4, -1, 30), VesselMotors("boat")));
  ASSERT_TRUE(m);
  Hydrodynamics hydro(m.get(), m.options());
  DataPtr d(mj_makeData(m.get()));
  // at qpos = 0 the vessel sits where the body is declared
  VesselState k = GetVesselState(m.get(), d.get(), hydro.vessels()[0]);
  EXPECT_NEAR(k.x, 4, 1e-12);
  EXPECT_NEAR(k.y, -1, 1e-12);
  EXPECT_NEAR(k.psi, M_PI / 6, 1e-12);
  SetVesselState(m.get(), d.get(), hydro.vessels()[0], {1, 2, -0.4, 0.5, 0.2, 0.1});
  mj_kinematics(m.get(), d.get());
  k = GetVesselState(m.get(), d.get(), hydro.vessels()[0]);
  EXPECT_NEAR(d->xpos[3 * 1 + 0], 1, 1e-12);
  EXPECT_NEAR(d->xpos[3 * 1 + 1], 2, 1e-12);
  EXPECT_NEAR(k.psi, -0.4, 1e-12);
  EXPECT_NEAR(k.u, 0.5, 1e-12);
  EXPECT_NEAR(k.v, 0.2, 1e-12);
}

}  // namespace
}  // namespace flotilla
