// Leader groups: formations side by side, each led at its own velocity (the crossing scene), and
// the refusals of groups that cannot hold a shape.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine_comparison.h"
#include "flotilla/runner.h"
#include "flotilla/settings.h"
#include "flotilla/simulation.h"
#include "test_support.h"

namespace flotilla {
namespace {

const char* kCrossing = "crossing_formations.xml";

// the crossing with prescribed leaders and no filter: every reference is known in closed form
Scene PrescribedCrossing() {
  return testing::LoadSceneXml(testing::ShippedSceneWith(kCrossing, "data=\"vessel\"", "data=\"prescribed\""));
}

TEST(LeaderGroups, EachGroupMovesAtItsOwnVelocityAndItsFollowersWithIt) {
  const Scene scene = PrescribedCrossing();
  ASSERT_EQ(scene.leader_groups().size(), 1u);
  EXPECT_EQ(scene.leader_groups()[0].name, "north");
  EXPECT_EQ(scene.formation().part_count(), 2);
  RunSettings settings = RunSettings::FromScene(scene);
  settings.safety.clear();
  settings.duration = 4;
  auto simulation = MakeAnalyticSimulation(scene, settings);
  std::vector<AgentSample> start, end;
  simulation->Sample(&start);
  for (long k = 0; k < StepCount(settings); ++k) simulation->Step();
  simulation->Sample(&end);
  const double t = simulation->time();
  for (size_t a = 0; a < scene.agents().size(); ++a) {
    const std::string& name = scene.agents()[a].name;
    const Vec2 v0 = name[0] == 'b' ? Vec2(0, 0.5) : Vec2(0.5, 0);  // group north, else the scene's v0
    // the desired points move with their own formation's leaders: a translation at its v0
    EXPECT_NEAR((end[a].desired - start[a].desired - v0 * t).norm(), 0, 1e-9) << name;
    // prescribed leaders are on their references
    if (scene.agents()[a].role == Role::kLeader) {
      EXPECT_NEAR((end[a].motion.hand_point - end[a].desired).norm(), 0, 1e-9) << name;
    }
  }
}

TEST(LeaderGroups, MujocoMatchesTheAnalyticModel) {
  const Scene scene = PrescribedCrossing();
  RunSettings settings = RunSettings::FromScene(scene);
  settings.duration = 3;  // the filter on: followers of both formations react to each other's
  EXPECT_LE(testing::WorstOnEveryEngine(scene, settings, "two formations crossing", {"velocity"}), 1e-6);
}

// the shipped scene: hulls of the two formations meet without the filter, never with it
TEST(LeaderGroups, TheFormationsCrossOnlyWithTheFilter) {
  const Scene scene = Scene::Load(testing::SourceDir() + "/scenes/" + kCrossing);
  for (const bool filter : {false, true}) {
    RunSettings settings = RunSettings::FromScene(scene);
    if (!filter) settings.safety.clear();
    auto simulation = MakeSimulation(scene, settings);
    const RunResult r = RunSimulation(*simulation, scene, settings, nullptr);
    ASSERT_EQ(r.status, RunResult::Status::kCompleted) << r.message;
    if (!filter) {
      EXPECT_GE(r.safety.collision_count, 1);
      continue;
    }
    EXPECT_EQ(r.safety.collisions.size(), 0u);
    EXPECT_GE(r.safety.closest.distance, 0.3);
    EXPECT_EQ(r.safety.time_below_safety, 0);
    for (const AgentSummary& a : r.agents) EXPECT_LT(a.final_error, 0.05) << a.name;
  }
}

// the 100-vessel swap (examples/lattice_swap): two halves, each led by its own leaders
TEST(LeaderGroups, TheLatticeSwapIsTwoFormations) {
  const Scene scene = Scene::Load(testing::SourceDir() + "/examples/lattice_swap/lattice_swap.xml");
  EXPECT_EQ(scene.agents().size(), 100u);
  EXPECT_EQ(scene.formation().part_count(), 2);
  ASSERT_EQ(scene.leader_groups().size(), 1u);
  EXPECT_EQ(scene.leader_groups()[0].v0, Vec2(-0.5, 0));
  EXPECT_TRUE(scene.rigidity().rigid);
}

std::string LoadError(const std::string& from, const std::string& to) {
  try {
    testing::LoadSceneXml(testing::ShippedSceneWith(kCrossing, from, to));
    return "loaded";
  } catch (const std::exception& e) {
    return e.what();
  }
}

TEST(LeaderGroups, BadGroupsAreRefusedNamingTheElement) {
  const std::string group = "<text name=\"flotilla/leader_group/north\" data=\"b1 b2\"/>";
  std::string e = LoadError(group, "<text name=\"flotilla/leader_group/north\" data=\"b1 b9\"/>");
  EXPECT_NE(e.find("custom text 'flotilla/leader_group/north'"), std::string::npos) << e;
  EXPECT_NE(e.find("'b9'"), std::string::npos) << e;
  e = LoadError(group, "<text name=\"flotilla/leader_group/north\" data=\"b1 b3\"/>");
  EXPECT_NE(e.find("'b3' is not a leader"), std::string::npos) << e;
  e = LoadError(group, group + "<text name=\"flotilla/leader_group/south\" data=\"b2\"/>"
                               "<numeric name=\"flotilla/leader_group/south/v0\" data=\"0 -1\"/>");
  EXPECT_NE(e.find("'b2' is already in leader group 'north'"), std::string::npos) << e;
  e = LoadError("<numeric name=\"flotilla/leader_group/north/v0\" data=\"0 0.5\"/>", "");
  EXPECT_NE(e.find("custom numeric 'flotilla/leader_group/north/v0'"), std::string::npos) << e;
  EXPECT_NE(e.find("missing"), std::string::npos) << e;
  e = LoadError("<numeric name=\"flotilla/leader_group/north/v0\" data=\"0 0.5\"/>",
                "<numeric name=\"flotilla/leader_group/north/v0\" data=\"0 1e4\"/>");
  EXPECT_NE(e.find("too fast"), std::string::npos) << e;
  e = LoadError(group, "<numeric name=\"flotilla/leader_group/west/v0\" data=\"0 1\"/>" + group);
  EXPECT_NE(e.find("custom numeric 'flotilla/leader_group/west/v0'"), std::string::npos) << e;
  EXPECT_NE(e.find("no custom text 'flotilla/leader_group/west'"), std::string::npos) << e;
  e = LoadError(group, "<text name=\"flotilla/leader_group/north\" data=\"b1 b2 a1 a2\"/>");
  EXPECT_NE(e.find("every leader is in a group"), std::string::npos) << e;
  // a follower's link to a vessel of the other formation carries what the filter senses: taken
  // with the scene's filter on, refused as carrying nothing without it
  const std::string link = "<numeric name=\"flotilla/control_rate\" data=\"20\"/><numeric name=\"flotilla/link/a3/b4\" data=\"0.1 0 0 0\"/>";
  EXPECT_EQ(LoadError(group, group + link), "loaded");
  const std::string off = LoadError("<text name=\"flotilla/safety\" data=\"cbf\"/>", link);
  EXPECT_NE(off.find("custom numeric 'flotilla/link/a3/b4'"), std::string::npos) << off;
  EXPECT_NE(off.find("exchange no messages"), std::string::npos) << off;
  // a group's leader in the other formation: its triangles join two groups
  e = LoadError(group, "<text name=\"flotilla/leader_group/north\" data=\"b1 a2\"/>");
  EXPECT_NE(e.find("custom tuples 'flotilla/triangle...'"), std::string::npos) << e;
  EXPECT_NE(e.find("which move apart"), std::string::npos) << e;
}

}  // namespace
}  // namespace flotilla
