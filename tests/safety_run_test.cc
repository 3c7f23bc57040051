// The safety filter in closed loop: what it buys on the random-start study, that it is the same on
// every engine and thread count, and its refusals.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "flotilla/controllers.h"
#include "flotilla/generate.h"
#include "flotilla/runner.h"
#include "flotilla/settings.h"
#include "flotilla/simulation.h"
#include "test_support.h"

namespace flotilla {
namespace {

std::vector<std::map<std::string, std::string>> ReadResults(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  for (std::stringstream s(line); std::getline(s, line, ',');) header.push_back(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::map<std::string, std::string> row;
    std::stringstream s(line);
    for (const std::string& h : header) {
      std::string cell;
      std::getline(s, cell, ',');
      row[h] = cell;
    }
    rows.push_back(row);
  }
  return rows;
}

// the shipped study's random follower starts (both laws, γ = 0.5), with the given settings and
// duration; results.csv's rows
std::vector<std::map<std::string, std::string>> RandomStarts(const std::string& name, const std::string& settings,
                                                             double duration) {
  const std::string dir = ::testing::TempDir() + "/safety_" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/study.json") << R"({"scene": ")" << testing::SourceDir() << R"(/scenes/paper_four_usv.xml",
    "seed": 2026, "duration": )" << duration << R"(, "settings": {)" << settings << R"(},
    "grid": [{"parameter": "law", "values": ["velocity", "no-velocity"]}, {"parameter": "gamma", "values": [0.5]}],
    "samples": 20,
    "random": [
      {"parameter": "usv3/initial_offset", "distribution": "uniform", "low": [-5, -5, -60], "high": [5, 5, 60]},
      {"parameter": "usv4/initial_offset", "distribution": "uniform", "low": [-5, -5, -60], "high": [5, 5, 60]}],
    "metrics": ["collisions", "closest_footprints", "deepest_penetration"]})";
  const testing::ShellResult r =
      testing::RunShell(std::string(FLOTILLA_BINARY) + " sweep " + dir + "/study.json --no-plots --out " + dir + "/out");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return ReadResults(dir + "/out/results.csv");
}

// Without the filter the laws drive hulls through each other; with it no run has a contact it did
// not start in (one of the 40 starts overlaps: it keeps that one contact, never deeper), and every
// run keeps its footprints the safety distance apart or, when they start closer, never closer than
// at the start. No tolerance: at the default rate (2/s) every start is inside the barriers' safe
// set or recovers (at 1/s two starts approach too fast and dip 4.5 cm into contact; README)
TEST(SafetyFilter, RandomStartsCollideWithoutItAndNeverWithIt) {
  const double distance = 0.3;
  const auto unfiltered = RandomStarts("none", R"("safety_filter": "none")", 30);
  const auto filtered = RandomStarts("cbf", R"("safety_filter": "cbf", "safety_distance": 0.3)", 30);
  const auto start = RandomStarts("start", R"("safety_filter": "none")", 0.01);
  ASSERT_EQ(unfiltered.size(), 40u);
  ASSERT_EQ(filtered.size(), 40u);
  ASSERT_EQ(start.size(), 40u);
  int collided = 0;
  for (const auto& row : unfiltered) collided += std::stod(row.at("collisions")) > 0 ? 1 : 0;
  EXPECT_GE(collided, 10) << "the unfiltered laws were expected to collide in many runs";
  for (size_t k = 0; k < filtered.size(); ++k) {
    ASSERT_EQ(filtered[k].at("outcome"), "completed") << "run " << k;
    const double closest = std::stod(filtered[k].at("closest_footprints"));
    const double at_start = std::stod(start[k].at("closest_footprints"));
    EXPECT_EQ(std::stod(filtered[k].at("collisions")), at_start < 0 ? 1 : 0) << "run " << k;
    EXPECT_EQ(std::stod(filtered[k].at("deepest_penetration")), std::max(0.0, -at_start)) << "run " << k;
    EXPECT_GE(closest, std::min(distance, at_start)) << "run " << k;
  }
}

bool SameSamples(const std::vector<AgentSample>& a, const std::vector<AgentSample>& b) {
  for (size_t i = 0; i < a.size(); ++i) {
    const AgentMotion &p = a[i].motion, &q = b[i].motion;
    if (p.x != q.x || p.y != q.y || p.psi != q.psi || p.u != q.u || p.v != q.v || p.r != q.r || a[i].input.F != b[i].input.F ||
        a[i].input.T != b[i].input.T || a[i].safety.active != b[i].safety.active || a[i].safety.slack != b[i].safety.slack) {
      return false;
    }
  }
  return a.size() == b.size();
}

// continuous laws filtered at every RK4 stage: bit-identical on 1, 2 or 3 threads (each thread
// senses with scratch of its own); 40 vessels are 5 models, so 3 threads are 3
TEST(SafetyFilter, TheSameOnEveryThreadCount) {
  GenerateOptions options;
  options.vessels = 40;
  std::string xml = GenerateScene(options);
  xml.replace(xml.find("</custom>"), 9,
              "<text name=\"flotilla/safety\" data=\"cbf\"/><numeric name=\"flotilla/safety_distance\" data=\"0.5\"/></custom>");
  const Scene scene = testing::LoadSceneXml(xml);
  RunSettings settings = RunSettings::FromScene(scene);
  ASSERT_EQ(settings.safety, "cbf");
  std::vector<std::unique_ptr<Simulation>> runs;
  for (int k = 0; k < 3; ++k) {
    RunSettings s = settings;
    s.threads = k + 1;
    runs.push_back(MakeSimulation(scene, s));
  }
  std::vector<AgentSample> first, other;
  int active = 0;
  for (int step = 1; step <= 1500; ++step) {
    for (auto& r : runs) r->Step();
    if (step % 100 != 0) continue;
    runs[0]->Sample(&first);
    for (const AgentSample& s : first) active += s.safety.active ? 1 : 0;
    for (int k = 1; k < 3; ++k) {
      runs[k]->Sample(&other);
      ASSERT_TRUE(SameSamples(first, other)) << k + 1 << " threads at step " << step;
    }
  }
  EXPECT_GT(active, 0) << "the filter never acted";
}

// a digital filter's neighbours through the links: usv1 moves 0.1 m east at each 20 Hz update
// (8 m behind usv3) while the others stay; usv3's filter sees it where it was `delay` ago, and with every message
// lost, where it was when the ring's oldest message was sent
TEST(SafetyFilter, ADigitalFilterSeesItsNeighboursThroughTheLinks) {
  for (const auto& [links, late] : {std::pair<std::string, long>{"0.1 0 0 0", 2}, {"0.15 0 0.999999 0", -1}}) {
    const Scene scene = testing::LoadSceneXml(testing::ShippedSceneWith(
        "paper_four_usv.xml", "</custom>",
        "<numeric name=\"flotilla/control_rate\" data=\"20\"/><numeric name=\"flotilla/links\" data=\"" + links +
            "\"/><text name=\"flotilla/safety\" data=\"cbf\"/></custom>"));
    RunSettings settings = RunSettings::FromScene(scene);
    const auto simulation = MakeAnalyticSimulation(scene, settings);
    const FleetController& c = simulation->controller();
    const int usv1 = scene.AgentIndex("usv1"), usv3 = scene.AgentIndex("usv3");
    const double l = scene.vessels()[usv1].hull.l, point = SafetyPoint(scene.vessels()[usv1].hull, 0.5);
    const double x1 = scene.agents()[usv3].initial.x - 8, y1 = scene.agents()[usv3].initial.y + 1;  // in range of usv3
    auto fleet_at = [&](long k) {
      std::vector<AgentMotion> m;
      for (const Agent& a : scene.agents()) m.push_back(MotionOf(a.initial.x, a.initial.y, a.initial.psi, 0, 0, 0, l));
      m[usv1] = MotionOf(x1 + 0.1 * static_cast<double>(k), y1, 0, 2, 0, 0, l);
      return m;
    };
    ControllerDiscreteState d;
    const Eigen::VectorXd z = Eigen::VectorXd::Zero(c.state_size());
    constexpr long kUpdates = 40;
    for (long k = 0; k <= kUpdates; ++k) c.Update(0.05 * static_cast<double>(k), fleet_at(k), z.data(), &d);
    const std::vector<AgentMotion> now = fleet_at(kUpdates);
    FleetController::SafetyScratch scratch = c.MakeSafetyScratch();
    c.IndexSafety(now, &scratch);
    c.MeasureSafety(usv3, kUpdates, now, OwnState(now[usv3].psi, 0, 0, 0), d, &scratch);
    // delay 0.1 s: 2 updates; all lost: the oldest of the ring (3 updates for 0.15 s, and 20 more)
    const long sent = late >= 0 ? kUpdates - late : kUpdates - (4 + FleetController::kSafetyHold - 1);
    const Vec2 mine(now[usv3].x + point * std::cos(now[usv3].psi), now[usv3].y + point * std::sin(now[usv3].psi));
    const Vec2 theirs(x1 + 0.1 * static_cast<double>(sent) + point, y1);
    bool seen = false;
    for (const SafetyNeighbour& n : scratch.observation.neighbours) {
      if ((n.relative_position - (theirs - mine)).norm() < 1e-12) {
        seen = true;
        EXPECT_NEAR((n.relative_velocity - Vec2(2, 0)).norm(), 0, 1e-12) << links;  // it moves at 2 m/s, usv3 not
      }
    }
    std::string saw;
    for (const SafetyNeighbour& n : scratch.observation.neighbours) saw += " (" + std::to_string(n.relative_position.x()) + ", " + std::to_string(n.relative_position.y()) + ")";
    EXPECT_TRUE(seen) << links << ": usv1 is not where it was " << kUpdates - sent << " updates ago: " << (theirs - mine).transpose() << " vs" << saw;
  }
}

// the sense stage: a wall's distance and its normal towards the vessel's safety point, exact
TEST(SafetyFilter, TheSenseStageMeasuresObstaclesFromTheSafetyPoint) {
  std::string xml = testing::ShippedSceneWith(
      "paper_four_usv.xml", "<worldbody>",
      "<worldbody><geom name=\"quay\" type=\"box\" size=\"20 0.5 1\" pos=\"0 -4 0\" contype=\"0\" conaffinity=\"0\"/>");
  xml.replace(xml.find("</custom>"), 9,
              "<text name=\"flotilla/obstacles\" data=\"quay\"/><text name=\"flotilla/safety\" data=\"cbf\"/>"
              "<numeric name=\"flotilla/safety_range\" data=\"30\"/></custom>");
  const Scene scene = testing::LoadSceneXml(xml);
  const RunSettings settings = RunSettings::FromScene(scene);
  std::vector<Vec2> starts;
  for (size_t a = 0; a < scene.agents().size(); ++a) starts.push_back(HandPoint(scene.agents()[a].initial, scene.vessels()[a].hull.l));
  const FleetController controller(scene.formation(), scene.nominal_hulls(), starts, ControllerSettings(scene, settings));
  FleetController::Workspace w = controller.MakeWorkspace();
  std::vector<AgentMotion> motion;
  for (size_t a = 0; a < scene.agents().size(); ++a) {
    const VesselState& s = scene.agents()[a].initial;
    motion.push_back(MotionOf(s.x, s.y, s.psi, 0, 0, 0, scene.nominal_hulls()[a].l));
  }
  const int a = 2;  // a follower
  controller.IndexSafety(motion, &w.safety[0]);
  controller.SenseSafety(a, motion, &w.safety[0]);
  const SafetyObservation& o = w.safety[0].observation;
  ASSERT_EQ(o.obstacles.size(), 1u);
  const double c = SafetyPoint(scene.nominal_hulls()[a], 0.5);
  const double qy = motion[a].y + std::sin(motion[a].psi) * c;
  EXPECT_NEAR(o.obstacles[0].distance, qy - (-3.5), 1e-9);  // the quay's north face at y = -3.5
  EXPECT_NEAR(o.obstacles[0].normal.y(), 1, 1e-12);         // from the quay towards the vessel
  EXPECT_EQ(o.neighbours.size(), scene.agents().size() - 1);  // all within 30 m
}

// the shipped harbour: without the filter usv2 and usv3 run through the island; with it (the
// scene's setting) no hull touches anything, every obstacle is kept 0.3 m off, and the formation
// is whole again by the end
TEST(SafetyFilter, TheHarbourIslandIsPassedOnlyWithTheFilter) {
  const Scene scene = Scene::Load(testing::SourceDir() + "/scenes/harbour_island.xml");
  for (const std::string law : {"velocity", "no-velocity"}) {
    for (const bool filter : {true, false}) {
      RunSettings settings = RunSettings::FromScene(scene);
      settings.law = law;
      if (!filter) settings.safety.clear();
      auto simulation = MakeSimulation(scene, settings);
      const RunResult r = RunSimulation(*simulation, scene, settings, nullptr);
      ASSERT_EQ(r.status, RunResult::Status::kCompleted) << r.message;
      if (!filter) {
        ASSERT_EQ(r.safety.collision_count, 2) << law;
        EXPECT_EQ(r.safety.collisions[0].b, 4 + 2);  // the island, after the agents and two breakwaters
        continue;
      }
      EXPECT_EQ(r.safety.collisions.size(), 0u) << law;
      EXPECT_GE(r.safety.obstacle_clearance.distance, 0.3) << law;
      EXPECT_GE(r.safety.closest.distance, 0.3) << law;
      for (const AgentSummary& a : r.agents) EXPECT_LT(a.final_error, 0.01) << law << " " << a.name;
    }
  }
}

std::string LoadError(const std::string& custom) {
  try {
    testing::LoadSceneXml(testing::ShippedSceneWith("paper_four_usv.xml", "</custom>", custom + "</custom>"));
    return "loaded";
  } catch (const std::exception& e) {
    return e.what();
  }
}

TEST(SafetyFilter, BadSettingsAreRefusedNamingTheElementAndTheValue) {
  std::string e = LoadError("<text name=\"flotilla/safety\" data=\"cfb\"/>");
  EXPECT_NE(e.find("custom text 'flotilla/safety'"), std::string::npos) << e;
  EXPECT_NE(e.find("'cfb' is not a safety filter (none, cbf)"), std::string::npos) << e;
  e = LoadError("<numeric name=\"flotilla/safety_distance\" data=\"-0.5\"/>");
  EXPECT_NE(e.find("custom numeric 'flotilla/safety_distance'"), std::string::npos) << e;
  EXPECT_NE(e.find("-0.5 must be in [0, 1e6]"), std::string::npos) << e;
  e = LoadError("<numeric name=\"flotilla/safety_range\" data=\"0\"/>");
  EXPECT_NE(e.find("'flotilla/safety_range'"), std::string::npos) << e;
  // shorter than the paper hulls' margin, 0.3 m + 2 x 1.96 m: refused at load (`flotilla check` too)
  e = LoadError("<text name=\"flotilla/safety\" data=\"cbf\"/><numeric name=\"flotilla/safety_distance\" data=\"0.3\"/>"
                "<numeric name=\"flotilla/safety_range\" data=\"3\"/>");
  EXPECT_NE(e.find("custom numeric 'flotilla/safety_range': 3 m is shorter than the largest pair's margin, 4.2"), std::string::npos) << e;
  e = LoadError("<numeric name=\"flotilla/safety_rate\" data=\"nan\"/>");
  EXPECT_NE(e.find("'flotilla/safety_rate'"), std::string::npos) << e;
  e = LoadError("<numeric name=\"flotilla/safety_point\" data=\"1.5\"/>");
  EXPECT_NE(e.find("custom numeric 'flotilla/safety_point': 1.5 must be in (0, 1]"), std::string::npos) << e;
  e = LoadError("<numeric name=\"flotilla/safety_point\" data=\"0\"/>");
  EXPECT_NE(e.find("custom numeric 'flotilla/safety_point'"), std::string::npos) << e;

  const Scene scene = Scene::Load(testing::SourceDir() + "/scenes/paper_four_usv.xml");
  RunSettings s = RunSettings::FromScene(scene);
  EXPECT_EQ(s.safety, "");
  try {
    SetRunSetting(scene, &s, "safety_filter", SettingValue::Text("barrier", "'barrier'"));
    ADD_FAILURE() << "accepted";
  } catch (const SettingValueError& x) {
    EXPECT_NE(std::string(x.what()).find("safety filter 'barrier' is not registered (none, cbf)"), std::string::npos) << x.what();
  }
  s.safety_distance = -1;
  EXPECT_THROW(ValidateRunSettings(s), std::invalid_argument);
  const testing::ShellResult r = testing::RunShell(std::string(FLOTILLA_BINARY) + " run " + testing::SourceDir() +
                                                   "/scenes/paper_four_usv.xml --safety cbf --safety-distance -1 --out " +
                                                   ::testing::TempDir() + "/safety_bad");
  EXPECT_GE(r.exit_code, 100) << r.out;  // the command line's own
  EXPECT_NE(r.out.find("--safety-distance: '-1' is outside [0, 1e+06]"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(::testing::TempDir() + "/safety_bad/summary.json"));
}

// the command line: a collided run exits 4 with its outputs whole and its summary saying so; in a
// study it is a row whose outcome is collided
TEST(OnCollision, StopExitsFourWithTheSummaryAndIsAStudyOutcome) {
  const std::string scene = testing::WriteTempXml(testing::ShippedSceneWith(
      "paper_rotate_scale.xml", "</custom>", "<text name=\"flotilla/on_collision\" data=\"stop\"/></custom>"));
  const std::string out = ::testing::TempDir() + "/collided_run";
  std::filesystem::remove_all(out);
  const testing::ShellResult r = testing::RunShell(std::string(FLOTILLA_BINARY) + " run " + scene + " --no-plots --out " + out);
  EXPECT_EQ(r.exit_code, 4) << r.out;
  EXPECT_NE(r.out.find("vessel 'usv2' and vessel 'usv3' collided at t = 27.997 s"), std::string::npos) << r.out;
  std::ifstream summary(out + "/summary.json");
  std::stringstream text;
  text << summary.rdbuf();
  EXPECT_NE(text.str().find("\"status\": \"collided\""), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(out + "/trajectory.csv"));

  const std::string dir = ::testing::TempDir() + "/collided_study";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/study.json") << R"({"scene": ")" << scene << R"(", "duration": 40,
    "grid": [{"parameter": "safety_filter", "values": ["none", "cbf"]}], "metrics": ["collisions"]})";
  const testing::ShellResult s =
      testing::RunShell(std::string(FLOTILLA_BINARY) + " sweep " + dir + "/study.json --no-plots --out " + dir + "/out");
  EXPECT_EQ(s.exit_code, 0) << s.out;
  EXPECT_NE(s.out.find("(1 completed, 0 diverged, 0 failed, 1 collided)"), std::string::npos) << s.out;
  const auto rows = ReadResults(dir + "/out/results.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].at("outcome"), "collided");
  EXPECT_EQ(rows[1].at("outcome"), "completed");  // the filter kept the shrunk formation's hulls apart
  EXPECT_EQ(rows[1].at("collisions"), "0");
}

}  // namespace
}  // namespace flotilla
