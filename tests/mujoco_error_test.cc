// Errors at the MuJoCo boundary: an error MuJoCo raises mid-step (here from a passive callback of
// another library, installed before ours and so called by ours) ends the run as "failed", on the
// main thread and on a worker, with no hang, no terminate and no step after it.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <functional>

// built with AddressSanitizer (g++ says so with a macro, clang with __has_feature)
#if defined(__SANITIZE_ADDRESS__)
#define FLOTILLA_TEST_LSAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FLOTILLA_TEST_LSAN 1
#endif
#endif
#ifdef FLOTILLA_TEST_LSAN
#include <sanitizer/lsan_interface.h>
#endif
#include <thread>

#include "flotilla/generate.h"
#include "flotilla/runner.h"
#include "flotilla/simulation.h"
#include "test_support.h"

namespace flotilla {
namespace {

// which stepping data the other library fails on: agents from `first_agent` (the vessel engine
// puts the first agent of a data's group in userdata[0]), after `after` seconds
std::atomic<bool> g_armed{false};
std::atomic<int> g_first_agent{-1};  // -1: any data
std::atomic<bool> g_failed_off_main_thread{false};
std::thread::id g_main_thread;

void OtherLibrarysPassive(const mjModel* m, mjData* d) {
  if (!g_armed.load() || d->time < 0.05) return;
  const int first = g_first_agent.load();
  if (first >= 0 && (m->nuserdata < 1 || static_cast<int>(d->userdata[0]) != first)) return;
  g_failed_off_main_thread = std::this_thread::get_id() != g_main_thread;
  mju_error("injected failure in another library's passive callback");
}

// installed before any Hydrodynamics exists in this process, so ours chains to it
const bool kInstalled = [] {
  mjcb_passive = OtherLibrarysPassive;
  return true;
}();

Scene Fleet(int vessels) {
  GenerateOptions options;
  options.vessels = vessels;
  return testing::LoadSceneXml(GenerateScene(options));
}

struct Armed {
  explicit Armed(int first_agent) {
    g_main_thread = std::this_thread::get_id();
    g_failed_off_main_thread = false;
    g_first_agent = first_agent;
    g_armed = true;
  }
  ~Armed() { g_armed = false; }
};

void ExpectFailedNotDiverged(const RunResult& result) {
  EXPECT_EQ(result.status, RunResult::Status::kFailed) << result.message;
  EXPECT_NE(result.message.find("failed at t = 0.049 s"), std::string::npos) << result.message;
  EXPECT_NE(result.message.find("MuJoCo error: injected failure"), std::string::npos) << result.message;
  EXPECT_LT(result.end_time, 0.06);
}

TEST(MujocoErrors, OnAWorkerThreadFailTheRunOnEveryThread) {
  ASSERT_TRUE(kInstalled);
  const Scene scene = Fleet(16);  // two models of 8 vessels: the second is stepped by the worker
  RunSettings settings = RunSettings::FromScene(scene);
  settings.duration = 0.2;
  settings.threads = 2;
  auto simulation = MakeVesselModelsSimulation(scene, settings);
  {
    Armed armed(8);
    ExpectFailedNotDiverged(RunSimulation(*simulation, scene, settings, nullptr));
    EXPECT_TRUE(g_failed_off_main_thread) << "the failure was meant to happen on the worker";
  }
  // no step on a data MuJoCo left mid-step; and destroying the simulation joins its worker
  EXPECT_THROW(simulation->Step(), std::logic_error);
  simulation.reset();
}

TEST(MujocoErrors, OnTheMainThreadFailTheRunInBothEngines) {
  const Scene scene = Fleet(4);
  for (const auto engine : {RunSettings::Engine::kVesselModels, RunSettings::Engine::kSingleModel}) {
    RunSettings settings = RunSettings::FromScene(scene);
    settings.duration = 0.2;
    settings.engine = engine;
    auto simulation = MakeSimulation(scene, settings);
    Armed armed(-1);
    ExpectFailedNotDiverged(RunSimulation(*simulation, scene, settings, nullptr));
    EXPECT_FALSE(g_failed_off_main_thread);
    EXPECT_THROW(simulation->Step(), std::logic_error);
  }
}

TEST(MujocoErrors, OutsideARunStillThrowAndTheNextRunIsClean) {
  // after a failure, a fresh simulation of the same scene runs to completion
  const Scene scene = Fleet(16);
  RunSettings settings = RunSettings::FromScene(scene);
  settings.duration = 0.1;
  settings.threads = 2;
  {
    auto failing = MakeVesselModelsSimulation(scene, settings);
    Armed armed(0);
    EXPECT_EQ(RunSimulation(*failing, scene, settings, nullptr).status, RunResult::Status::kFailed);
  }
  auto simulation = MakeVesselModelsSimulation(scene, settings);
  const RunResult result = RunSimulation(*simulation, scene, settings, nullptr);
  EXPECT_EQ(result.status, RunResult::Status::kCompleted) << result.message;
  // MuJoCo called by hand, outside any CallMujoco: the handler throws rather than return
  testing::ModelPtr model = testing::LoadXml("<mujoco><worldbody><body><freejoint/><geom size=\"1\"/></body></worldbody></mujoco>");
  ASSERT_TRUE(model);
  EXPECT_THROW(ReportFromCallback("by hand"), MujocoError);
  EXPECT_THROW(mju_error("by hand"), MujocoError);
  EXPECT_THROW(CallMujoco([] { ReportFromCallback("inside"); }), MujocoError);
}

TEST(MujocoErrors, NestedCallsEachCatchTheirOwnAndLeaveNoStaleJumpPoint) {
  std::string inner, outer;
  try {
    CallMujoco([&inner] {
      try {
        CallMujoco([] { mju_error("inner"); });
      } catch (const MujocoError& e) {
        inner = e.what();
      }
      mju_error("outer");  // the outer jump point is in place again
    });
  } catch (const MujocoError& e) {
    outer = e.what();
  }
  EXPECT_EQ(inner, "MuJoCo error: inner");
  EXPECT_EQ(outer, "MuJoCo error: outer");
  // a C++ exception out of the body (not through MuJoCo) restores the jump point too
  EXPECT_THROW(CallMujoco([] { throw std::runtime_error("ours"); }), std::runtime_error);
  EXPECT_THROW(mju_error("after"), MujocoError);  // thrown, not a jump into a frame that is gone
}

// MuJoCo's allocator failing (its mju_error "Could not allocate memory") at each allocation in
// turn, while a scene loads (mj_loadXML, mj_makeData) and while both engines are built
// (mj_copyModel, mj_loadXML, mj_makeData): every time a clean exception, never a crash or a throw
// through MuJoCo's frames; and afterwards everything works as before.
std::atomic<long> g_allocations{0};
std::atomic<long> g_fail_at{-1};  // the allocation that fails; -1: none
void* CountingMalloc(size_t size) {
  const long n = g_allocations.fetch_add(1);
  if (n == g_fail_at.load()) return nullptr;
  return std::aligned_alloc(64, (size + 63) / 64 * 64);
}
void PlainFree(void* p) { std::free(p); }

// MuJoCo 2.2.2 does not free what it allocated before an allocation that fails (mju_error leaves
// by longjmp), so each injected failure leaks MuJoCo's own buffers of that call; LeakSanitizer
// is told to ignore the allocations made meanwhile (ours are freed and checked elsewhere)
struct IgnoreMujocosLeaks {
#ifdef FLOTILLA_TEST_LSAN
  IgnoreMujocosLeaks() { __lsan_disable(); }
  ~IgnoreMujocosLeaks() { __lsan_enable(); }
#else
  IgnoreMujocosLeaks() {}  // user-provided: no unused-variable warning where it does nothing
#endif
};

TEST(MujocoErrors, EveryAllocationThatFailsInALoadOrABuildIsACleanError) {
  const std::string path = testing::SourceDir() + "/scenes/paper_four_usv.xml";
  mju_user_malloc = CountingMalloc;
  mju_user_free = PlainFree;
  auto count = [](const std::function<void()>& work) {
    g_fail_at = -1;
    g_allocations = 0;
    work();
    return g_allocations.load();
  };
  const long load = count([&] { Scene::Load(path); });
  ASSERT_GT(load, 3);
  int failed = 0;
  for (long k = 0; k < load; ++k) {
    IgnoreMujocosLeaks ignore;
    g_allocations = 0;
    g_fail_at = k;
    try {
      Scene::Load(path);
      ADD_FAILURE() << "allocation " << k << " failed, yet the scene loaded";
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find("Could not allocate memory"), std::string::npos) << k << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      ++failed;
    }
  }
  EXPECT_EQ(failed, load);
  g_fail_at = -1;
  const Scene scene = Scene::Load(path);
  for (const auto engine : {RunSettings::Engine::kVesselModels, RunSettings::Engine::kSingleModel}) {
    RunSettings settings = RunSettings::FromScene(scene);
    settings.engine = engine;
    settings.duration = 0.1;
    const long build = count([&] { MakeSimulation(scene, settings); });
    ASSERT_GT(build, 1);
    for (long k = 0; k < build; ++k) {
      IgnoreMujocosLeaks ignore;
      g_allocations = 0;
      g_fail_at = k;
      try {
        MakeSimulation(scene, settings);
        ADD_FAILURE() << "allocation " << k << " failed, yet the engine was built";
      } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("Could not allocate memory"), std::string::npos) << k << ": " << e.what();
      }
    }
    g_fail_at = -1;
    auto simulation = MakeSimulation(scene, settings);
    EXPECT_EQ(RunSimulation(*simulation, scene, settings, nullptr).status, RunResult::Status::kCompleted);
  }
  mju_user_malloc = nullptr;
  mju_user_free = nullptr;
}

}  // namespace
}  // namespace flotilla
