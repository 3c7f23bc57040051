// Whole commands as a user runs them: wall time (each iteration a fresh process) and the
// child's peak memory, beside their floors (MuJoCo's own mujoco-testspeed on the same file).
// Fleets come from `flotilla generate` (lattice, one leader per ten vessels).
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

extern char** environ;

namespace {

const std::string kBinary = FLOTILLA_BINARY;
const std::string kPaper = std::string(FLOTILLA_SOURCE_DIR) + "/scenes/paper_four_usv.xml";

std::filesystem::path Scratch() {
  const auto dir = std::filesystem::temp_directory_path() / "flotilla_process_bench";
  std::filesystem::create_directories(dir);
  return dir;
}

// runs argv with stdout and stderr to /dev/null; returns the child's peak resident set in MB
double Spawn(const std::vector<std::string>& argv, benchmark::State& state) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int failed = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (failed) {
    state.SkipWithError(("cannot start " + argv[0]).c_str());
    return 0;
  }
  int status = 0;
  struct rusage usage {};
  wait4(pid, &status, 0, &usage);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) state.SkipWithError((argv[0] + " " + argv[1] + " failed").c_str());
  return static_cast<double>(usage.ru_maxrss) / 1024;
}

void Time(benchmark::State& state, const std::vector<std::string>& argv, const std::string& out = "") {
  double peak = 0;
  for (auto _ : state) {
    if (!out.empty()) {
      state.PauseTiming();
      std::filesystem::remove_all(out);
      state.ResumeTiming();
    }
    peak = std::max(peak, Spawn(argv, state));
  }
  state.counters["peak_MB"] = peak;
}

// a generated lattice of n vessels, written once
std::string Fleet(int n) {
  static std::map<int, std::string> paths;
  auto it = paths.find(n);
  if (it != paths.end()) return it->second;
  const std::string path = (Scratch() / ("lattice_" + std::to_string(n) + ".xml")).string();
  if (!std::filesystem::exists(path)) {
    const std::string command = kBinary + " generate --vessels " + std::to_string(n) + " --out " + path + " > /dev/null";
    if (std::system(command.c_str()) != 0) return "";
  }
  return paths[n] = path;
}

void BM_Help(benchmark::State& state) { Time(state, {kBinary, "--help"}); }

void BM_CheckPaper(benchmark::State& state) { Time(state, {kBinary, "check", kPaper}); }

// the floor of a run: MuJoCo's own tool stepping the same file for the same 40 s
void BM_MujocoTestspeedPaper(benchmark::State& state) {
  Time(state, {"/usr/bin/mujoco-testspeed", kPaper, "40000", "1"});
}

// default outputs: CSV, summary and the two plots
void BM_RunPaper(benchmark::State& state) {
  const std::string out = (Scratch() / "run_paper").string();
  Time(state, {kBinary, "run", kPaper, "--out", out}, out);
}

void BM_RunPaperNoPlots(benchmark::State& state) {
  const std::string out = (Scratch() / "run_paper_noplots").string();
  Time(state, {kBinary, "run", kPaper, "--no-plots", "--out", out}, out);
}

// what replay.html costs a run: the run without it, and `flotilla replay` of the run alone
void BM_RunPaperNoPlotsNoReplay(benchmark::State& state) {
  const std::string out = (Scratch() / "run_paper_noreplay").string();
  Time(state, {kBinary, "run", kPaper, "--no-plots", "--no-replay", "--out", out}, out);
}

void BM_ReplayPaper(benchmark::State& state) {
  const std::string out = (Scratch() / "replay_paper").string();
  if (std::system((kBinary + " run " + kPaper + " --no-plots --no-replay --out " + out + " > /dev/null").c_str()) != 0) {
    state.SkipWithError("the paper's run failed");
    return;
  }
  Time(state, {kBinary, "replay", out});
}

// 40 s at 1280x720, 30 fps
void BM_VideoPaper(benchmark::State& state) {
  const std::string out = (Scratch() / "video_paper").string();
  Time(state, {kBinary, "run", kPaper, "--video", "--out", out}, out);
}

// load and check a generated fleet: growth with n is what counts (n log n or better)
void BM_CheckFleet(benchmark::State& state) {
  const std::string path = Fleet(static_cast<int>(state.range(0)));
  if (path.empty()) return state.SkipWithError("flotilla generate failed");
  Time(state, {kBinary, "check", path});
}

// one simulated second with the CSV at 1 Hz, on both cores
void BM_RunFleetOneSecond(benchmark::State& state) {
  const std::string path = Fleet(static_cast<int>(state.range(0)));
  if (path.empty()) return state.SkipWithError("flotilla generate failed");
  const std::string out = (Scratch() / ("run_" + std::to_string(state.range(0)))).string();
  Time(state, {kBinary, "run", path, "--duration", "1", "--sample-period", "1", "--threads", "2", "--out", out}, out);
}

// `flotilla run --resume` of a 100,000-vessel run from its checkpoint (the run itself, 0.1 s with
// a checkpoint at the end, is made once beforehand): scene load, checkpoint, the CSV checked, the
// summary written
void BM_ResumeFleet(benchmark::State& state) {
  const std::string path = Fleet(static_cast<int>(state.range(0)));
  if (path.empty()) return state.SkipWithError("flotilla generate failed");
  const std::string out = (Scratch() / ("resume_" + std::to_string(state.range(0)))).string();
  std::filesystem::remove_all(out);
  const std::string run = kBinary + " run " + path + " --duration 0.1 --sample-period 0.1 --threads 2 --no-plots "
                          "--checkpoint-every 0.1 --out " + out + " > /dev/null";
  if (std::system(run.c_str()) != 0) return state.SkipWithError("the run to resume failed");
  Time(state, {kBinary, "run", "--resume", out, "--no-plots"});
}

BENCHMARK(BM_Help)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CheckPaper)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MujocoTestspeedPaper)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RunPaper)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RunPaperNoPlots)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RunPaperNoPlotsNoReplay)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReplayPaper)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_VideoPaper)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_CheckFleet)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK(BM_CheckFleet)->Name("BM_CheckFleet100k")->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_RunFleetOneSecond)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_RunFleetOneSecond)->Name("BM_RunFleetOneSecond100k")->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace

BENCHMARK(BM_ResumeFleet)->Name("BM_ResumeFleet100k")->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

BENCHMARK_MAIN();
