// Hull contacts as the runner sees them: vessels moved along known paths (a simulation that only
// places them), so that when they touch, how deep and when they part are known in closed form.
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "flotilla/checkpoint.h"
#include "flotilla/footprint.h"
#include "flotilla/settings.h"
#include "flotilla/runner.h"
#include "test_support.h"

namespace flotilla {
namespace {

// The paper scene's four hulls (2.4 m x 0.9 m) moved along given paths: by default 0 and 1
// head-on along y = 0 at 2 m/s each, 2 across 3 at 100 m/s (`crossing_offset` to the side),
// centred at t = 3.05 s.
class PlacedFleet final : public Simulation {
 public:
  using Paths = std::function<void(long step, double t, std::vector<AgentMotion>* motion)>;
  PlacedFleet(double dt, Paths paths) : dt_(dt), paths_(std::move(paths)), inputs_(4), motion_(4) { Place(); }
  PlacedFleet(double dt, double crossing_offset)
      : PlacedFleet(dt, [crossing_offset](long, double t, std::vector<AgentMotion>* m) {
          (*m)[0] = MotionOf(-10 + 2 * t, 0, 0, 2, 0, 0, 0.5);
          (*m)[1] = MotionOf(10 - 2 * t, 0, M_PI, 2, 0, 0, 0.5);
          (*m)[2] = MotionOf(50 + crossing_offset, 100 + 100 * (t - 3.05), M_PI / 2, 100, 0, 0, 0.5);
          (*m)[3] = MotionOf(50, 100, 0, 0, 0, 0, 0.5);
        }) {}
  double time() const override { return static_cast<double>(steps_) * dt_; }
  void Step() override {
    ++steps_;
    Place();
  }
  void Sample(std::vector<AgentSample>* samples) const override {
    samples->assign(4, AgentSample());
    for (size_t a = 0; a < 4; ++a) (*samples)[a].motion = motion_[a];
  }
  const FleetController& controller() const override { throw std::logic_error("no controller"); }
  const ControllerDiscreteState& discrete_state() const override { return discrete_; }
  SimulationState GetState() const override {
    SimulationState state;
    state.steps = steps_;
    return state;
  }
  void SetState(const SimulationState& state) override {
    steps_ = state.steps;
    Place();
  }
  const std::vector<ControlInput>& step_inputs() const override { return inputs_; }
  const std::vector<AgentMotion>& motion() const override { return motion_; }

 private:
  void Place() { paths_(steps_, time(), &motion_); }
  double dt_;
  Paths paths_;
  long steps_ = 0;
  ControllerDiscreteState discrete_;
  std::vector<ControlInput> inputs_;
  std::vector<AgentMotion> motion_;
};

Scene PaperWith(const std::string& custom) {
  return testing::LoadSceneXml(testing::ShippedSceneWith("paper_four_usv.xml", "<custom>", "<custom>" + custom));
}

// the runner's state at its first checkpoint at or after `at` of a run of the placed fleet
RunnerState StateAt(const Scene& scene, const RunSettings& settings, double crossing_offset, double at) {
  std::vector<RunnerState> taken;
  RunOptions options;
  options.checkpoint_every = at;
  options.checkpoint = [&](const Simulation&, const RunnerState& r) { taken.push_back(r); };
  PlacedFleet fleet(settings.timestep, crossing_offset);
  RunSimulation(fleet, scene, settings, nullptr, options);
  return taken.front();
}

// 0.01 s steps, a sample every 0.1 s
RunSettings PlacedSettings(const Scene& scene, double duration) {
  RunSettings settings = RunSettings::FromScene(scene);
  settings.timestep = 0.01;
  settings.sample_period = 0.1;
  settings.duration = duration;
  return settings;
}

RunResult RunPlaced(const Scene& scene, double crossing_offset) {
  RunSettings settings = PlacedSettings(scene, 8);
  PlacedFleet fleet(settings.timestep, crossing_offset);
  return RunSimulation(fleet, scene, settings, nullptr);
}

TEST(Collisions, TwoHullsHeadOnTouchWhenPredictedAndPartWhenPredicted) {
  const RunResult r = RunPlaced(PaperWith(""), 30);  // 2 far from 3
  ASSERT_EQ(r.status, RunResult::Status::kCompleted) << r.message;
  const SafetyResult& s = r.safety;
  ASSERT_EQ(s.collisions.size(), 1u);
  const CollisionEvent& e = s.collisions[0];
  EXPECT_EQ(e.a, 0);
  EXPECT_EQ(e.b, 1);
  // the bows meet when 20 - 4t = 2.4 and the sterns part when 4t - 20 = 2.4: within one step after
  EXPECT_GT(e.start, 4.4 - 1e-9);
  EXPECT_LE(e.start, 4.4 + 0.01 + 1e-9);
  EXPECT_GT(e.end, 5.6 - 1e-9);
  EXPECT_LE(e.end, 5.6 + 0.01 + 1e-9);
  // side by side the shortest way out is sideways: the beam, 0.9 m, from |dx| = 1.5 m on
  EXPECT_NEAR(e.deepest, 0.9, 1e-9);
  EXPECT_GE(e.deepest_time, 5 - 1.5 / 4 - 1e-9);  // on the plateau |dx| <= 1.5 m (where rounding puts its top)
  EXPECT_LE(e.deepest_time, 5 + 1.5 / 4 + 1e-9);
  EXPECT_EQ(s.collision_count, 1);
  EXPECT_NEAR(s.time_in_collision, 1.2, 0.02 + 1e-9);
  EXPECT_NEAR(s.closest.distance, -0.9, 1e-9);
  EXPECT_EQ(s.closest.a, 0);
  EXPECT_EQ(s.closest.b, 1);
}

// the head-on pair closer than a 1 m safety distance from 20 - 4t - 2.4 = 1 to 4t - 20 - 2.4 = 1,
// and each sample's separation as the bows close: 17.6 - 4t
TEST(Collisions, TimeBelowTheSafetyDistanceAndEachSamplesSeparation) {
  const Scene scene = PaperWith("");
  RunSettings settings = PlacedSettings(scene, 8);
  settings.safety_distance = 1;
  struct Separations final : SampleSink {
    void Write(double, const std::vector<AgentSample>&) override { ADD_FAILURE() << "the runner hands over the separations"; }
    void WriteWithSeparation(double t, const std::vector<AgentSample>&, const FleetSeparation& s) override {
      times.push_back(t);
      kept.push_back(s);
    }
    std::vector<double> times;
    std::vector<FleetSeparation> kept;
  } sink;
  PlacedFleet fleet(settings.timestep, 30);
  const RunResult r = RunSimulation(fleet, scene, settings, &sink);
  ASSERT_EQ(r.status, RunResult::Status::kCompleted) << r.message;
  EXPECT_NEAR(r.safety.time_below_safety, 1.7, 0.02 + 1e-9);
  EXPECT_TRUE(r.safety.encounters.empty());  // the near-miss band (0 m) is not the safety distance
  ASSERT_EQ(sink.times.size(), 81u);
  for (size_t k = 0; k < sink.times.size(); ++k) {
    const double t = sink.times[k];
    EXPECT_TRUE(std::isnan(sink.kept[k].obstacles));  // no obstacles
    if (t < 4.3) {
      EXPECT_NEAR(sink.kept[k].vessels, 17.6 - 4 * t, 1e-9) << t;
    } else if (t > 4.5 && t < 5.5) {
      EXPECT_LT(sink.kept[k].vessels, 0) << t;  // overlapping
    }
  }
  // without a safety distance only the contact counts
  settings.safety_distance = 0;
  PlacedFleet again(settings.timestep, 30);
  EXPECT_NEAR(RunSimulation(again, scene, settings, nullptr).safety.time_below_safety, 1.2, 0.02 + 1e-9);
}

// vessel 0 laid on vessel 1 in three windows, the first two 1 s apart (one collision, as VRX
// counts them: within 3 s of parting), the third 4 s after (another); 2 and 3 far away
TEST(Collisions, ContactsWithin3SecondsOfPartingAreOneCollision) {
  const Scene scene = PaperWith("");
  RunSettings settings = PlacedSettings(scene, 9);
  PlacedFleet fleet(settings.timestep, [](long k, double, std::vector<AgentMotion>* m) {
    // in steps of 0.01 s: on vessel 1 at [100, 150), [250, 300), [700, 750)
    const bool on = (k >= 100 && k < 150) || (k >= 250 && k < 300) || (k >= 700 && k < 750);
    (*m)[0] = MotionOf(on ? 0.5 : 20, 0.3, 0, 0, 0, 0, 0.5);
    (*m)[1] = MotionOf(0, 0, 0, 0, 0, 0, 0.5);
    (*m)[2] = MotionOf(50, 50, 0, 0, 0, 0, 0.5);
    (*m)[3] = MotionOf(-50, 50, 0, 0, 0, 0, 0.5);
  });
  const RunResult r = RunSimulation(fleet, scene, settings, nullptr);
  ASSERT_EQ(r.status, RunResult::Status::kCompleted) << r.message;
  ASSERT_EQ(r.safety.collisions.size(), 3u);  // three contacts
  const double starts[3] = {1, 2.5, 7}, ends[3] = {1.5, 3, 7.5};
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.safety.collisions[i].start, starts[i], 1e-9) << i;
    EXPECT_NEAR(r.safety.collisions[i].end, ends[i], 1e-9) << i;
  }
  EXPECT_EQ(r.safety.collision_count, 2);  // the second within 3 s of the first's end: the same collision
  EXPECT_NEAR(r.safety.time_in_collision, 1.5, 1e-9);
}

// 2 crosses 3 in 0.033 s, between two samples 0.1 s apart: every step sees it, the samples do not
TEST(Collisions, AContactShorterThanTheSamplePeriodIsCounted) {
  const RunResult every_step = RunPlaced(PaperWith(""), 0);
  ASSERT_EQ(every_step.safety.collisions.size(), 2u);
  const CollisionEvent& crossing = every_step.safety.collisions[0];  // the first to start
  EXPECT_EQ(crossing.a, 2);
  EXPECT_EQ(crossing.b, 3);
  EXPECT_LT(crossing.end - crossing.start, 0.05);
  EXPECT_EQ(every_step.safety.collision_count, 2);
  const RunResult sampled = RunPlaced(PaperWith("<text name=\"flotilla/collision_check\" data=\"sample\"/>"), 0);
  ASSERT_EQ(sampled.safety.collisions.size(), 1u);
  EXPECT_EQ(sampled.safety.collisions[0].a, 0);  // only the slow one
}

// passing 0.5 m clear: a near miss within a 1 m band, none within 0.3 m
TEST(Collisions, ANearMissIsAnEncounterInTheBandThatNeverTouched) {
  // the crossing hull's side is 0.45 m from its centre line, the other's bow 1.2 m from its centre
  const double offset = 1.2 + 0.45 + 0.5;
  EXPECT_EQ(RunPlaced(PaperWith("<numeric name=\"flotilla/near_miss\" data=\"1\"/>"), offset).safety.near_misses, 1);
  EXPECT_EQ(RunPlaced(PaperWith("<numeric name=\"flotilla/near_miss\" data=\"0.3\"/>"), offset).safety.near_misses, 0);
  // the head-on pair touched inside its band: a collision, not a near miss
  const RunResult touched = RunPlaced(PaperWith("<numeric name=\"flotilla/near_miss\" data=\"1\"/>"), 30);
  EXPECT_EQ(touched.safety.near_misses, 0);
  EXPECT_EQ(touched.safety.collision_count, 1);
  // and the crossing's closest approach is its clearance (the head-on pair's overlap is deeper)
  const RunResult clear = RunPlaced(PaperWith("<numeric name=\"flotilla/near_miss\" data=\"1\"/>"), offset);
  EXPECT_NEAR(clear.safety.closest.distance, -0.9, 1e-9);
  // each encounter with its CPA and TCPA: the crossing passes the bow 0.5 m clear while its side
  // is abeam of the bow's face, |y - 100| <= 1.65 m, about t = 3.05 s (one step either way)
  const Encounter* crossing = nullptr;
  const Encounter* head_on = nullptr;
  for (const Encounter& e : clear.safety.encounters) {
    if (e.a == 2 && e.b == 3) crossing = &e;
    if (e.a == 0 && e.b == 1) head_on = &e;
  }
  ASSERT_NE(crossing, nullptr);
  EXPECT_NEAR(crossing->cpa, 0.5, 1e-9);
  EXPECT_GE(crossing->tcpa, 3.05 - 0.0165 - 0.01 - 1e-9);
  EXPECT_LE(crossing->tcpa, 3.05 + 0.0165 + 0.01 + 1e-9);
  EXPECT_FALSE(crossing->touched);
  EXPECT_LT(crossing->start, crossing->tcpa);
  EXPECT_GT(crossing->end, crossing->tcpa);
  ASSERT_NE(head_on, nullptr);
  EXPECT_TRUE(head_on->touched);
  EXPECT_NEAR(head_on->cpa, -0.9, 1e-9);
}

// stopped mid-contact and in a near-miss encounter, its record through a checkpoint's bytes, and
// resumed: the same record as a run never stopped
TEST(Collisions, AResumedRunKeepsItsContactsAndEncounters) {
  const Scene scene = PaperWith("<numeric name=\"flotilla/near_miss\" data=\"1\"/>");
  RunSettings settings = PlacedSettings(scene, 8);
  const double offset = 1.2 + 0.45 + 0.5;
  PlacedFleet whole(settings.timestep, offset);
  const RunResult full = RunSimulation(whole, scene, settings, nullptr);
  for (const double at : {3.05, 4.5, 5.0}) {
    Checkpoint c;
    c.runner = StateAt(scene, settings, offset, at);
    c.checkpoint_every = 1;
    c.settings = RunSettingValues(scene, settings);
    const Checkpoint back = ParseCheckpoint(SerializeCheckpoint(c), "x");
    PlacedFleet rest(settings.timestep, offset);
    SimulationState state;
    state.steps = back.runner.step;
    rest.SetState(state);
    RunOptions resume;
    resume.resume = &back.runner;
    const RunResult r = RunSimulation(rest, scene, settings, nullptr, resume);
    EXPECT_TRUE(r.safety.collisions == full.safety.collisions) << at;
    EXPECT_EQ(r.safety.collision_count, full.safety.collision_count) << at;
    EXPECT_EQ(r.safety.near_misses, full.safety.near_misses) << at;
    EXPECT_EQ(r.safety.time_in_collision, full.safety.time_in_collision) << at;
    EXPECT_EQ(r.safety.closest.distance, full.safety.closest.distance) << at;
    ASSERT_EQ(r.safety.encounters.size(), full.safety.encounters.size()) << at;
    for (size_t k = 0; k < r.safety.encounters.size(); ++k) {
      const Encounter &x = r.safety.encounters[k], &y = full.safety.encounters[k];
      EXPECT_TRUE(x.a == y.a && x.b == y.b && x.start == y.start && x.cpa == y.cpa && x.tcpa == y.tcpa && x.touched == y.touched &&
                  (x.end == y.end || (std::isnan(x.end) && std::isnan(y.end))))
          << at << " encounter " << k;
    }
  }
  EXPECT_EQ(full.safety.near_misses, 1);
  EXPECT_EQ(full.safety.collision_count, 1);

  // a crafted record is refused, not resumed: a contact left open without being listed, a listed
  // one that has ended
  Checkpoint c;
  c.runner = StateAt(scene, settings, offset, 4.5);
  c.checkpoint_every = 1;
  c.settings = RunSettingValues(scene, settings);
  ASSERT_EQ(c.runner.open_collisions.size(), 1u);
  auto refusal = [](const Checkpoint& bad) {
    try {
      ParseCheckpoint(SerializeCheckpoint(bad), "x");
      return std::string("accepted");
    } catch (const CheckpointError& e) {
      return std::string(e.what());
    }
  };
  EXPECT_EQ(refusal(c), "accepted");
  Checkpoint unlisted = c;
  unlisted.runner.open_collisions.clear();
  EXPECT_NE(refusal(unlisted).find("a collision without an end that is not open"), std::string::npos) << refusal(unlisted);
  Checkpoint ended = c;
  ended.runner.result.safety.collisions[static_cast<size_t>(ended.runner.open_collisions[0])].end = 1;
  EXPECT_NE(refusal(ended).find("an open collision that has ended"), std::string::npos) << refusal(ended);
}

// an encounter still in the band when the run ends counts
TEST(Collisions, ANearMissStillInTheBandAtTheEndCounts) {
  const Scene scene = PaperWith("<numeric name=\"flotilla/near_miss\" data=\"1\"/>");
  RunSettings settings = PlacedSettings(scene, 3.05);  // the crossing is abeam: 0.5 m clear
  PlacedFleet fleet(settings.timestep, 1.2 + 0.45 + 0.5);
  const RunResult r = RunSimulation(fleet, scene, settings, nullptr);
  EXPECT_EQ(r.safety.near_misses, 1);
  // listed as open: no end
  bool open = false;
  for (const Encounter& e : r.safety.encounters) open = open || (e.a == 2 && e.b == 3 && std::isnan(e.end));
  EXPECT_TRUE(open);
}

// the paper scene with `geoms` in its worldbody and flotilla/obstacles = `names`
std::string PaperXmlWithObstacles(const std::string& geoms, const std::string& names) {
  std::string xml = testing::ShippedSceneWith("paper_four_usv.xml", "<worldbody>", "<worldbody>" + geoms);
  return xml.replace(xml.find("<custom>"), 8, "<custom><text name=\"flotilla/obstacles\" data=\"" + names + "\"/>");
}

// a post (a 0.5 m cylinder) in vessel 0's path: its bow meets it at t = 1.65 s, its stern leaves
// it at 3.35 s; abeam, the shortest way out is sideways, 0.45 + 0.5 m
TEST(Obstacles, AHullMeetsAnObstacleWhenPredicted) {
  const Scene scene = testing::LoadSceneXml(PaperXmlWithObstacles(
      "<geom name=\"post\" type=\"cylinder\" size=\"0.5 1\" pos=\"-5 0 0\" contype=\"0\" conaffinity=\"0\"/>", "post"));
  ASSERT_EQ(scene.obstacles().size(), 1u);
  EXPECT_EQ(scene.obstacles()[0].name, "post");
  EXPECT_EQ(scene.obstacles()[0].footprint.radius, 0.5);
  EXPECT_EQ(scene.obstacles()[0].footprint.offset, Eigen::Vector2d(-5, 0));
  const RunResult r = RunPlaced(scene, 30);
  ASSERT_EQ(r.status, RunResult::Status::kCompleted) << r.message;
  ASSERT_EQ(r.safety.collisions.size(), 3u);  // the post, vessel 1 head-on, then vessel 1 at the post
  EXPECT_EQ(r.safety.collisions[2].a, 1);
  EXPECT_EQ(r.safety.collisions[2].b, 4);
  const CollisionEvent& post = r.safety.collisions[0];
  EXPECT_EQ(post.a, 0);
  EXPECT_EQ(post.b, 4);  // obstacle 0, after the four agents
  EXPECT_GT(post.start, 1.65 - 1e-9);
  EXPECT_LE(post.start, 1.65 + 0.01 + 1e-9);
  EXPECT_GT(post.end, 3.35 - 1e-9);
  EXPECT_LE(post.end, 3.35 + 0.01 + 1e-9);
  EXPECT_NEAR(post.deepest, 0.95, 1e-9);
  EXPECT_NEAR(r.safety.obstacle_clearance.distance, -0.95, 1e-9);
  EXPECT_EQ(r.safety.obstacle_clearance.b, 4);
  EXPECT_EQ(r.safety.closest.b, 1);  // the vessels' closest pair is two vessels
  EXPECT_EQ(r.safety.obstacles, 1);
}

// flotilla/on_collision stop: the first contact ends the run as collided, the pair and the time
// named, with the contact's step sampled last
TEST(Collisions, OnCollisionStopEndsTheRunAtTheFirstContact) {
  const Scene scene = PaperWith("<text name=\"flotilla/on_collision\" data=\"stop\"/>");
  ASSERT_EQ(scene.on_collision(), Scene::OnCollision::kStop);
  RunSettings settings = PlacedSettings(scene, 8);
  PlacedFleet fleet(settings.timestep, 30);
  struct Times final : SampleSink {
    std::vector<double> t;
    void Write(double at, const std::vector<AgentSample>&) override { t.push_back(at); }
  } times;
  const RunResult r = RunSimulation(fleet, scene, settings, &times);
  ASSERT_EQ(r.status, RunResult::Status::kCollided) << r.message;
  EXPECT_STREQ(ToString(r.status), "collided");
  ASSERT_EQ(r.safety.collisions.size(), 1u);
  const double start = r.safety.collisions[0].start;
  EXPECT_GT(start, 4.4 - 1e-9);
  EXPECT_LE(start, 4.4 + 0.01 + 1e-9);
  EXPECT_EQ(r.end_time, start);
  ASSERT_FALSE(times.t.empty());
  EXPECT_EQ(times.t.back(), start);
  EXPECT_NE(r.message.find("vessel 'usv1' and vessel 'usv2' collided at t = 4.4"), std::string::npos) << r.message;
  EXPECT_TRUE(std::isnan(r.safety.collisions[0].end));  // still touching when it stopped

  // an obstacle: named as such
  std::string xml = PaperXmlWithObstacles(
      "<geom name=\"post\" type=\"cylinder\" size=\"0.5 1\" pos=\"-5 0 0\" contype=\"0\" conaffinity=\"0\"/>", "post");
  xml.replace(xml.find("<custom>"), 8, "<custom><text name=\"flotilla/on_collision\" data=\"stop\"/>");
  const RunResult post = RunPlaced(testing::LoadSceneXml(xml), 30);
  ASSERT_EQ(post.status, RunResult::Status::kCollided);
  EXPECT_NE(post.message.find("vessel 'usv1' hit obstacle 'post' at t = 1.6"), std::string::npos) << post.message;
  // record, the default, goes on
  EXPECT_EQ(RunPlaced(PaperWith("<text name=\"flotilla/on_collision\" data=\"record\"/>"), 30).status, RunResult::Status::kCompleted);
}

TEST(Obstacles, BadOnesAreRefusedNamingTheElement) {
  auto error = [](const std::string& geoms, const std::string& names) {
    try {
      testing::LoadSceneXml(PaperXmlWithObstacles(geoms, names));
      return std::string("accepted");
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
  };
  const std::string wall = "<geom name=\"wall\" type=\"box\" size=\"20 0.5 1\" pos=\"0 -10 0\" contype=\"0\" conaffinity=\"0\"/>";
  EXPECT_EQ(error(wall, "wall"), "accepted");
  EXPECT_NE(error(wall, "quay").find("custom text 'flotilla/obstacles': names geom 'quay', which the scene does not have"), std::string::npos);
  EXPECT_NE(error(wall, "wall wall").find("names geom 'wall' twice"), std::string::npos);
  // across usv4's start at (-3.5, 2)
  EXPECT_NE(error("<geom name=\"rock\" type=\"box\" size=\"1 1 1\" pos=\"-3.5 2 0\" contype=\"0\" conaffinity=\"0\"/>", "rock")
                .find("vessel 'usv4' starts inside obstacle 'rock' (overlapping it by"),
            std::string::npos);
  EXPECT_NE(error("<geom name=\"ramp\" type=\"box\" size=\"5 1 1\" pos=\"0 -20 0\" euler=\"20 0 0\" contype=\"0\" conaffinity=\"0\"/>", "ramp")
                .find("geom 'ramp' as an obstacle: its geom is tilted out of the plane"),
            std::string::npos);
}

std::string WithMeshes(const std::string& xml, const std::string& meshes) {
  std::string out = xml;
  return out.replace(out.find("<worldbody>"), 11, "<asset>" + meshes + "</asset><worldbody>");
}

// a mesh box (its eight corners, turned and moved by its geom) is the box geom at that pose, to
// the float precision MuJoCo keeps a mesh's vertices in; the run's contacts are the same
TEST(Obstacles, AConvexMeshIsTheOutlineOfItsHull) {
  const std::string pose = "pos=\"-6.5 -0.3 0\" euler=\"0 0 25\" contype=\"0\" conaffinity=\"0\"";
  const Scene box = testing::LoadSceneXml(PaperXmlWithObstacles("<geom name=\"pier\" type=\"box\" size=\"1.5 0.6 1\" " + pose + "/>", "pier"));
  const Scene mesh = testing::LoadSceneXml(WithMeshes(
      PaperXmlWithObstacles("<geom name=\"pier\" type=\"mesh\" mesh=\"pier\" " + pose + "/>", "pier"),
      "<mesh name=\"pier\" vertex=\"-1.5 -0.6 -1  1.5 -0.6 -1  1.5 0.6 -1  -1.5 0.6 -1  -1.5 -0.6 1  1.5 -0.6 1  1.5 0.6 1  -1.5 0.6 1\"/>"));
  const Footprint& f = mesh.obstacles()[0].footprint;
  ASSERT_EQ(f.core, Footprint::Core::kPolygon);
  EXPECT_EQ(f.polygon->size(), 4u);
  std::mt19937_64 random(3);
  std::uniform_real_distribution<double> position(-9, 1), angle(-M_PI, M_PI);
  const PlacedFootprint as_box(box.obstacles()[0].footprint, 0, 0, 0.0), as_mesh(f, 0, 0, 0.0);
  for (int n = 0; n < 1000; ++n) {
    const PlacedFootprint hull(box.footprints()[0], position(random), position(random) + 4, angle(random));
    ASSERT_NEAR(SignedSeparation(hull, as_mesh).distance, SignedSeparation(hull, as_box).distance, 1e-6) << n;
  }
  const RunResult a = RunPlaced(box, 30), b = RunPlaced(mesh, 30);
  ASSERT_GE(a.safety.collisions.size(), 2u);  // vessel 0 runs into it, and vessel 1
  ASSERT_EQ(a.safety.collisions.size(), b.safety.collisions.size());
  for (size_t i = 0; i < a.safety.collisions.size(); ++i) {
    EXPECT_EQ(a.safety.collisions[i].start, b.safety.collisions[i].start);
    EXPECT_NEAR(a.safety.collisions[i].deepest, b.safety.collisions[i].deepest, 1e-6);
  }
}

// a hexagonal prism turned 17 degrees and moved off the origin, its faces given (each side of one
// winding, the caps of the other): convex, though MuJoCo moves its float vertices to the centre
TEST(Obstacles, AConvexMeshWithItsFacesIsAcceptedWhicheverWayTheyAreWound) {
  std::string vertex, face;
  for (int z = 0; z < 2; ++z) {
    for (int k = 0; k < 6; ++k) {
      const double t = k * M_PI / 3 + 17 * M_PI / 180;
      vertex += std::to_string(31.3 + 2.7 * std::cos(t)) + " " + std::to_string(-7.9 + 2.7 * std::sin(t)) + " " + (z ? "0.6 " : "-0.4 ");
    }
  }
  for (int k = 1; k < 5; ++k) face += "0 " + std::to_string(k) + " " + std::to_string(k + 1) + " 6 " + std::to_string(6 + k + 1) + " " + std::to_string(6 + k) + " ";
  for (int k = 0; k < 6; ++k) {
    const int j = (k + 1) % 6;
    face += std::to_string(k) + " " + std::to_string(6 + j) + " " + std::to_string(j) + " " + std::to_string(k) + " " + std::to_string(6 + k) + " " +
            std::to_string(6 + j) + " ";
  }
  const Scene scene = testing::LoadSceneXml(WithMeshes(
      PaperXmlWithObstacles("<geom name=\"rock\" type=\"mesh\" mesh=\"hex\" contype=\"0\" conaffinity=\"0\"/>", "rock"),
      "<mesh name=\"hex\" vertex=\"" + vertex + "\" face=\"" + face + "\"/>"));
  const std::vector<Eigen::Vector2d> outline = Outline(PlacedFootprint(scene.obstacles()[0].footprint, 0, 0, 0.0));
  ASSERT_EQ(outline.size(), 6u);
  for (const Eigen::Vector2d& q : outline) EXPECT_NEAR((q - Eigen::Vector2d(31.3, -7.9)).norm(), 2.7, 1e-5);
}

// an L-shaped prism with its faces: not convex, refused naming the geom, a vertex and a face
TEST(Obstacles, ANonConvexMeshIsRefusedNamingTheGeom) {
  const std::string ell =
      "<mesh name=\"ell\" vertex=\"0 0 -0.5 2 0 -0.5 2 1 -0.5 1 1 -0.5 1 2 -0.5 0 2 -0.5 0 0 0.5 2 0 0.5 2 1 0.5 1 1 0.5 1 2 0.5 0 2 0.5\" "
      "face=\"6 7 8 6 8 9 6 9 10 6 10 11 0 2 1 0 3 2 0 4 3 0 5 4 0 1 7 0 7 6 1 2 8 1 8 7 2 3 9 2 9 8 3 4 10 3 10 9 4 5 11 4 11 10 5 0 6 "
      "5 6 11\"/>";
  try {
    testing::LoadSceneXml(WithMeshes(
        PaperXmlWithObstacles("<geom name=\"quay\" type=\"mesh\" mesh=\"ell\" pos=\"0 -15 0\" contype=\"0\" conaffinity=\"0\"/>", "quay"),
        ell));
    ADD_FAILURE() << "accepted";
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("custom text 'flotilla/obstacles': geom 'quay' as an obstacle: its mesh is not convex (vertices lie on "
                        "both sides of the plane of face "),
              std::string::npos)
        << what;
    EXPECT_NE(what.find(", vertex 4 1 m from it)"), std::string::npos) << what;  // the inner corner, 1 m into the L
    EXPECT_NE(what.find("give a non-convex coastline as several convex geoms"), std::string::npos) << what;
  }
}

TEST(Collisions, BadSettingsAreRefusedNamingTheElement) {
  EXPECT_THROW(PaperWith("<numeric name=\"flotilla/near_miss\" data=\"-1\"/>"), SceneError);
  try {
    PaperWith("<text name=\"flotilla/collision_check\" data=\"often\"/>");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("custom text 'flotilla/collision_check': 'often' is neither 'step' nor 'sample'"), std::string::npos)
        << e.what();
  }
  try {
    PaperWith("<text name=\"flotilla/on_collision\" data=\"halt\"/>");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("custom text 'flotilla/on_collision': 'halt' is neither 'record' nor 'stop'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace flotilla
