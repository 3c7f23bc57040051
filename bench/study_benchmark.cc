// Studies: runs per second of a 200-run study of the paper scene on 1 and 2 threads, the bare
// run time it is made of, and the dispatch rate with runs that simulate nothing. MPI ranks are
// measured by bench/sweep_mpi.sh (mpirun cannot run inside a benchmark).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <unistd.h>

#include "flotilla/sweep.h"

namespace {

std::string StudyPath(const char* name) { return std::string(FLOTILLA_BENCH_DIR) + "/studies/" + name; }

std::string FreshDir() {
  const auto dir = std::filesystem::temp_directory_path() / ("flotilla_study_bench_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  return dir.string();
}

// the whole study, from an empty directory: results.csv, study.json (no plots)
void BM_Study200(benchmark::State& state) {
  const flotilla::Study study = flotilla::Study::Load(StudyPath("paper_200.json"));
  for (auto _ : state) {
    flotilla::SweepOptions options;
    options.out = FreshDir();
    options.threads = static_cast<int>(state.range(0));
    const flotilla::SweepTotals totals = flotilla::RunSweep(study, options);
    benchmark::DoNotOptimize(totals.done);
  }
  state.counters["runs/s"] = benchmark::Counter(static_cast<double>(state.iterations() * study.run_count()),
                                                benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Study200)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

// the floor: one of those runs alone, as `flotilla run` would do it (scene already loaded)
void BM_BareRun(benchmark::State& state) {
  const flotilla::Study study = flotilla::Study::Load(StudyPath("paper_200.json"));
  flotilla::RunSettings settings = flotilla::RunSettings::FromScene(study.base_scene());
  settings.duration = study.duration();
  for (auto _ : state) {
    auto simulation = flotilla::MakeSimulation(study.base_scene(), settings);
    const flotilla::RunResult result = flotilla::RunSimulation(*simulation, study.base_scene(), settings, nullptr);
    benchmark::DoNotOptimize(result.end_time);
  }
}
BENCHMARK(BM_BareRun)->Unit(benchmark::kMillisecond)->UseRealTime();

// one study run, as a study does it: the scene loaded with the run's values, metrics, its row
void BM_StudyRun(benchmark::State& state) {
  const flotilla::Study study = flotilla::Study::Load(StudyPath("paper_200.json"));
  long i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(study.Execute(i++ % study.run_count()).text);
}
BENCHMARK(BM_StudyRun)->Unit(benchmark::kMillisecond)->UseRealTime();

// handing out runs that do nothing, journal included
void BM_Dispatch(benchmark::State& state) {
  const flotilla::Study study = flotilla::Study::Load(StudyPath("instant_100k.json"));
  for (auto _ : state) {
    flotilla::SweepOptions options;
    options.out = FreshDir();
    options.instant = true;
    benchmark::DoNotOptimize(flotilla::RunSweep(study, options).done);
  }
  state.counters["runs/s"] = benchmark::Counter(static_cast<double>(state.iterations() * study.run_count()),
                                                benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Dispatch)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
