// Checkpoints of large fleets: writing one (the state, serialised, written atomically and synced)
// and resuming from one (read, parsed, an engine built and set to it), beside their floor, the
// scene's load. Scenes come from `flotilla generate` (lattice, one leader per ten vessels).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "flotilla/checkpoint.h"
#include "flotilla/generate.h"
#include "flotilla/hash.h"
#include "flotilla/output_file.h"
#include "flotilla/run_session.h"

namespace flotilla {
namespace {

std::filesystem::path Dir() {
  const auto dir = std::filesystem::temp_directory_path() / "flotilla_checkpoint_bench";
  std::filesystem::create_directories(dir / "scenes");
  std::error_code ignored;
  std::filesystem::create_directory_symlink(FLOTILLA_MODELS_DIR, dir / "models", ignored);
  return dir;
}

std::string ScenePath(int n) {
  const std::string path = Dir() / "scenes" / ("generated_" + std::to_string(n) + ".xml");
  if (!std::filesystem::exists(path)) {
    GenerateOptions options;
    options.vessels = n;
    options.models_dir = "../models";
    std::ofstream(path) << GenerateScene(options);
  }
  return path;
}

const Scene& SceneOf(int n) {
  static std::map<int, std::unique_ptr<Scene>> scenes;
  auto it = scenes.find(n);
  if (it == scenes.end()) it = scenes.emplace(n, std::make_unique<Scene>(Scene::Load(ScenePath(n)))).first;
  return *it->second;
}

RunSettings Settings(const Scene& scene) {
  RunSettings s = RunSettings::FromScene(scene);
  s.threads = 2;
  return s;
}

// a checkpoint of the fleet after a few steps, as `flotilla run` writes it (CSV hash aside)
Checkpoint Take(const Scene& scene, const Simulation& simulation) {
  Checkpoint c;
  c.scene_path = scene.path();
  c.scene_fnv1a64 = scene.fnv1a64();
  c.settings = RunSettingValues(scene, Settings(scene));
  c.checkpoint_every = 1;
  c.simulation = simulation.GetState();
  c.runner.step = simulation.GetState().steps;
  c.runner.result.agents.resize(scene.agents().size());
  for (size_t a = 0; a < scene.agents().size(); ++a) c.runner.result.agents[a].name = scene.agents()[a].name;
  const size_t n = scene.agents().size();
  for (auto* v : {&c.runner.last_above_01, &c.runner.last_above_001, &c.runner.previous_error, &c.runner.settled_squares}) v->assign(n, 0);
  c.runner.last_above_threshold.assign(n, std::vector<double>(2, -1));
  return c;
}

// the floor: loading the scene, which any run and any resume does first
void BM_SceneLoad(benchmark::State& state) {
  const std::string path = ScenePath(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(Scene::Load(path));
}

void BM_CheckpointWrite(benchmark::State& state) {
  const Scene& scene = SceneOf(static_cast<int>(state.range(0)));
  auto simulation = MakeSimulation(scene, Settings(scene));
  for (int k = 0; k < 3; ++k) simulation->Step();
  const std::string path = Dir() / "checkpoint.bin";
  size_t bytes = 0;
  for (auto _ : state) {
    const std::string data = SerializeCheckpoint(Take(scene, *simulation));
    WriteFileAtomically(path, data);
    bytes = data.size();
  }
  state.counters["MB"] = static_cast<double>(bytes) / 1e6;
}

// what --resume does after loading the scene: read, parse, check, build the engine, set its state
void BM_CheckpointResume(benchmark::State& state) {
  const Scene& scene = SceneOf(static_cast<int>(state.range(0)));
  const std::string path = Dir() / "checkpoint_resume.bin";
  {
    auto simulation = MakeSimulation(scene, Settings(scene));
    for (int k = 0; k < 3; ++k) simulation->Step();
    WriteFileAtomically(path, SerializeCheckpoint(Take(scene, *simulation)));
  }
  for (auto _ : state) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream bytes;
    bytes << in.rdbuf();
    const Checkpoint c = ParseCheckpoint(bytes.str(), path);
    auto simulation = MakeSimulation(scene, ResumedSettings(c, scene, path, std::nullopt, "--duration"));
    simulation->SetState(c.simulation);
    benchmark::DoNotOptimize(simulation->time());
  }
}

BENCHMARK(BM_SceneLoad)->Arg(1000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_CheckpointWrite)->Arg(1000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_CheckpointResume)->Arg(1000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace
}  // namespace flotilla

BENCHMARK_MAIN();
