// Cost of one simulation step: bare MuJoCo (the floor), the full closed loop, the analytic model.
// Scenes come from `flotilla generate` (lattice, one leader per ten vessels).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include "flotilla/fleet_footprints.h"
#include "flotilla/generate.h"
#include "flotilla/hydrodynamics.h"
#include "flotilla/simulation.h"

namespace flotilla {
namespace {

// one generated scene per fleet size, loaded once
const Scene& SceneOf(int n) {
  static std::map<int, std::unique_ptr<Scene>> scenes;
  auto it = scenes.find(n);
  if (it == scenes.end()) {
    GenerateOptions options;
    options.vessels = n;
    options.leaders = std::max(2, n / 10);
    // MuJoCo resolves includes relative to the scene: a scenes/ folder beside a link to models/
    const auto dir = std::filesystem::temp_directory_path() / "flotilla_bench";
    std::filesystem::create_directories(dir / "scenes");
    std::error_code ignored;
    std::filesystem::create_directory_symlink(FLOTILLA_MODELS_DIR, dir / "models", ignored);
    options.models_dir = "../models";
    const std::string path = dir / "scenes" / ("generated_" + std::to_string(n) + ".xml");
    std::ofstream(path) << GenerateScene(options);
    it = scenes.emplace(n, std::make_unique<Scene>(Scene::Load(path))).first;
  }
  return *it->second;
}

void Counters(benchmark::State& state, int n) {
  state.counters["steps/s"] = benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["vessel-steps/s"] = benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
}

// saves MuJoCo's callbacks and clears them: the bare floor runs none of ours
struct NoCallbacks {
  mjfGeneric passive = mjcb_passive, control = mjcb_control;
  NoCallbacks() { mjcb_passive = mjcb_control = nullptr; }
  ~NoCallbacks() { mjcb_passive = passive; mjcb_control = control; }
};

// mj_step (RK4) of the scene's single N-vessel model, constant controls
void BM_BareMuJoCoStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scene& scene = SceneOf(n);
  NoCallbacks none;
  mjModel* m = mj_copyModel(nullptr, scene.model());
  mjData* d = mj_makeData(m);
  for (int i = 0; i < m->nu; ++i) d->ctrl[i] = i % 2 ? 10 : 100;
  for (auto _ : state) mj_step(m, d);
  Counters(state, n);
  mj_deleteData(d);
  mj_deleteModel(m);
}

// mj_step of the fleet as the vessel-model engine holds it (8 vessels per compiled model, one
// mjData per 8 vessels, the same disabled stages), constant controls, no callbacks: that
// engine's floor, with no fleet-wide matrices; args: N, integrator (0 RK4, 1 Euler)
void BM_BareVesselModelStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  constexpr int kPerModel = 8;
  NoCallbacks none;
  auto model_of = [](int count) {
    std::string bodies, motors;
    for (int k = 0; k < count; ++k) {
      const std::string name = "v" + std::to_string(k);
      bodies += "<body name=\"" + name + "\"><joint type=\"slide\" axis=\"1 0 0\"/><joint type=\"slide\" axis=\"0 1 0\"/>"
                "<joint type=\"hinge\" axis=\"0 0 1\"/><inertial pos=\"0 0 0\" mass=\"180\" diaginertia=\"10 90 98.55\"/>"
                "<site name=\"" + name + "\"/></body>";
      motors += "<motor site=\"" + name + "\" gear=\"1 0 0 0 0 0\"/><motor site=\"" + name + "\" gear=\"0 0 0 0 0 1\"/>";
    }
    const std::string xml =
        "<mujoco><option gravity=\"0 0 0\"><flag contact=\"disable\" constraint=\"disable\" equality=\"disable\" "
        "frictionloss=\"disable\" limit=\"disable\" gravity=\"disable\"/></option>"
        "<size nstack=\"20000\" njmax=\"1\" nconmax=\"1\"/><worldbody>" + bodies + "</worldbody><actuator>" + motors +
        "</actuator></mujoco>";
    const std::string path = std::filesystem::temp_directory_path() / ("flotilla_bench_group_" + std::to_string(count) + ".xml");
    std::ofstream(path) << xml;
    char error[1000] = "";
    return mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  };
  std::vector<std::pair<mjModel*, mjData*>> groups;
  for (int first = 0; first < n; first += kPerModel) {
    mjModel* m = model_of(std::min(kPerModel, n - first));
    m->opt.integrator = state.range(1) ? mjINT_EULER : mjINT_RK4;
    mjData* d = mj_makeData(m);
    for (int i = 0; i < m->nu; ++i) d->ctrl[i] = i % 2 ? 10 : 100;
    groups.push_back({m, d});
  }
  for (auto _ : state) {
    for (auto& [m, d] : groups) mj_step(m, d);
  }
  Counters(state, n);
  for (auto& [m, d] : groups) {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
}

// the full closed loop: hydrodynamics, controllers through mjcb_control, prescribed leaders, a
// CSV sample every 10 steps (0.01 s); args: N, law (0 velocity, 1 no-velocity), threads,
// integrator (0 RK4, 1 Euler), engine (0 a model per vessel kind, 1 the scene's single model)
void BM_ClosedLoopStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scene& scene = SceneOf(n);
  RunSettings settings = RunSettings::FromScene(scene);
  settings.law = state.range(1) ? "no-velocity" : "velocity";
  settings.threads = static_cast<int>(state.range(2));
  settings.euler = state.range(3) == 1;
  settings.engine = state.range(4) == 1 ? RunSettings::Engine::kSingleModel : RunSettings::Engine::kVesselModels;
  auto sim = MakeSimulation(scene, settings);
  std::vector<AgentSample> samples;
  long k = 0;
  for (auto _ : state) {
    sim->Step();
    if (++k % 10 == 0) sim->Sample(&samples);
  }
  Counters(state, n);
}

// the same closed loop with the safety filter (cbf, 0.5 m between footprints) between each law and
// its hull, sensing every stage; args: N, law, threads. Its target: at most 1.5 times
// BM_ClosedLoopStep at the same N, law and threads
void BM_FilteredClosedLoopStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scene& scene = SceneOf(n);
  RunSettings settings = RunSettings::FromScene(scene);
  settings.law = state.range(1) ? "no-velocity" : "velocity";
  settings.threads = static_cast<int>(state.range(2));
  settings.safety = "cbf";
  settings.safety_distance = 0.5;
  auto sim = MakeSimulation(scene, settings);
  std::vector<AgentSample> samples;
  long k = 0, active = 0;
  for (auto _ : state) {
    sim->Step();
    if (++k % 10 == 0) {
      sim->Sample(&samples);
      for (const AgentSample& s : samples) active += s.safety.active ? 1 : 0;
    }
  }
  Counters(state, n);
  // how often the filter changed a command: a benchmark where it never acts would measure only the sensing
  state.counters["active"] = k >= 10 ? static_cast<double>(active) / static_cast<double>(n * (k / 10)) : 0;
}

// what the runner adds to each step for hull contacts (flotilla/collision_check step): every
// footprint placed at its vessel's pose, and the pairs closer than the band (0: contacts) found
// through the grid; the fleet at its initial poses (the lattice, followers near their places)
void BM_FootprintCheck(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scene& scene = SceneOf(n);
  FleetFootprints fleet(scene.footprints());
  std::vector<NearPair> near;
  const double band = static_cast<double>(state.range(1));
  std::vector<AgentMotion> poses;  // as the engines hand them to the runner, cos and sin known
  for (const Agent& agent : scene.agents()) {
    const VesselState& p = agent.initial;
    poses.push_back(MotionOf(p.x, p.y, p.psi, p.u, p.v, p.r, 0));
  }
  for (auto _ : state) {
    for (size_t a = 0; a < scene.agents().size(); ++a) {
      fleet.Place(a, poses[a].x, poses[a].y, Heading(poses[a].cos_psi, poses[a].sin_psi));
    }
    fleet.Near(band, &near);
    benchmark::DoNotOptimize(near.data());
  }
  state.counters["pairs"] = static_cast<double>(near.size());
  Counters(state, n);
}

// what the runner adds to each sample: the closest pair of the whole fleet's footprints (a sweep)
void BM_FootprintClosest(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scene& scene = SceneOf(n);
  FleetFootprints fleet(scene.footprints());
  for (size_t a = 0; a < scene.agents().size(); ++a) fleet.Place(a, scene.agents()[a].initial.x, scene.agents()[a].initial.y, scene.agents()[a].initial.psi);
  for (auto _ : state) benchmark::DoNotOptimize(fleet.Closest());
  Counters(state, n);
}

// the same closed loop on the analytic model (one RK4 over every vessel and controller)
void BM_AnalyticStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scene& scene = SceneOf(n);
  RunSettings settings = RunSettings::FromScene(scene);
  settings.law = state.range(1) ? "no-velocity" : "velocity";
  auto sim = MakeAnalyticSimulation(scene, settings);
  for (auto _ : state) sim->Step();
  Counters(state, n);
}

BENCHMARK(BM_BareMuJoCoStep)->Arg(4)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BareVesselModelStep)
    ->ArgsProduct({{4, 10, 100, 1000}, {0}})
    ->Args({1000, 1})
    ->ArgNames({"N", "euler"})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ClosedLoopStep)
    ->ArgsProduct({{4, 10, 100, 1000}, {0, 1}, {1}, {0}, {0}})
    ->ArgsProduct({{4, 10, 100}, {0, 1}, {1}, {0}, {1}})
    ->ArgsProduct({{1000}, {0, 1}, {2}, {0, 1}, {0}})
    ->ArgsProduct({{1000}, {0}, {1}, {1}, {0}})
    ->ArgNames({"N", "law", "threads", "euler", "single"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK(BM_FilteredClosedLoopStep)
    ->ArgsProduct({{100, 1000}, {0, 1}, {1, 2}})
    ->ArgNames({"N", "law", "threads"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK(BM_FootprintCheck)->ArgsProduct({{1000, 10000, 100000}, {0, 1}})->ArgNames({"N", "band"})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FootprintClosest)->Arg(1000)->Arg(10000)->Arg(100000)->ArgName("N")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AnalyticStep)->ArgsProduct({{4, 10, 100, 1000}, {0, 1}})->ArgNames({"N", "law"})->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace flotilla

int main(int argc, char** argv) {
  flotilla::InstallMujocoErrorHandlers();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
