// Explicit state, checkpoints and resume: a run stopped anywhere and resumed from its state (in
// memory, through checkpoint.bin, or after a SIGKILL of the process) ends exactly as a run never
// stopped, on every engine, with every kind of state on at once.
#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "flotilla/checkpoint.h"
#include "flotilla/hash.h"
#include "flotilla/run_session.h"
#include "flotilla/runner.h"
#include "flotilla/settings.h"
#include "flotilla/simulation.h"
#include "test_support.h"

namespace flotilla {
namespace {

// the paper's scene with adaptive γ, 20 Hz digital control with noise and bias, links with delay
// and loss, thrusters with limits and lags, a Gauss-Markov current and the safety filter: every
// kind of state
const std::string kEverything =
    "<numeric name=\"flotilla/control_rate\" data=\"20\"/>"
    "<numeric name=\"flotilla/sensor_noise\" data=\"0.05 0.05 0.01 0.005 0.005\"/>"
    "<numeric name=\"flotilla/sensor_bias\" data=\"0.01 0 0 0 0.002\"/>"
    "<numeric name=\"flotilla/links\" data=\"0.1 0 0.2 0\"/>"
    "<numeric name=\"flotilla/actuators/F_min\" data=\"-500\"/><numeric name=\"flotilla/actuators/F_max\" data=\"500\"/>"
    "<numeric name=\"flotilla/actuators/T_min\" data=\"-1000\"/><numeric name=\"flotilla/actuators/T_max\" data=\"1000\"/>"
    "<numeric name=\"flotilla/actuators/tau\" data=\"0.2\"/>"
    "<numeric name=\"flotilla/current\" data=\"0.2 104\"/>"
    "<numeric name=\"flotilla/current_variation\" data=\"0.1 0.05 0 0.5 0.5\"/><numeric name=\"flotilla/seed\" data=\"7\"/>"
    "<text name=\"flotilla/safety\" data=\"cbf\"/><numeric name=\"flotilla/safety_distance\" data=\"0.2\"/>";

std::string EverythingScene() {
  static const std::string path = testing::WriteTempXml(testing::ShippedSceneWith(
      "paper_adaptive.xml", "<numeric name=\"flotilla/v0\" data=\"0.4 0.1\"/>",
      "<numeric name=\"flotilla/v0\" data=\"0.4 0.1\"/>" + kEverything));
  return path;
}

std::unique_ptr<Simulation> Make(const Scene& scene, const RunSettings& settings, int engine) {
  return engine == 2 ? MakeAnalyticSimulation(scene, settings) : MakeSimulation(scene, settings);
}

RunSettings SettingsFor(const Scene& scene, int engine) {
  RunSettings s = RunSettings::FromScene(scene);
  s.duration = 3;
  s.engine = engine == 1 ? RunSettings::Engine::kSingleModel : RunSettings::Engine::kVesselModels;
  s.threads = engine == 0 ? 2 : 1;
  return s;
}

bool SameSamples(const std::vector<AgentSample>& a, const std::vector<AgentSample>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    const AgentMotion &p = a[i].motion, &q = b[i].motion;
    if (p.x != q.x || p.y != q.y || p.psi != q.psi || p.u != q.u || p.v != q.v || p.r != q.r || a[i].input.F != b[i].input.F ||
        a[i].input.T != b[i].input.T || a[i].gamma != b[i].gamma || a[i].error != b[i].error ||
        a[i].F_saturated != b[i].F_saturated || a[i].T_saturated != b[i].T_saturated ||
        a[i].safety.active != b[i].safety.active || a[i].safety.slack != b[i].safety.slack) {
      return false;
    }
  }
  return true;
}

class EveryEngineState : public ::testing::TestWithParam<int> {};

// stepping from a state set on a fresh simulation is stepping on: the same samples and states,
// bit for bit, and sampling changes nothing
TEST_P(EveryEngineState, ASimulationSetToAnothersStateGoesOnExactlyAsIt) {
  const Scene scene = Scene::Load(EverythingScene());
  const RunSettings settings = SettingsFor(scene, GetParam());
  auto a = Make(scene, settings, GetParam());
  for (int k = 0; k < 1234; ++k) a->Step();  // mid control period, mid current interval
  const SimulationState at = a->GetState();
  std::vector<AgentSample> s1, s2;
  a->Sample(&s1);
  a->Sample(&s2);
  EXPECT_TRUE(SameSamples(s1, s2));
  EXPECT_TRUE(a->GetState() == at) << "sampling changed the state";
  EXPECT_GT(at.discrete.updates, 0);
  EXPECT_GT(at.discrete.messages_lost, 0);
  EXPECT_FALSE(at.discrete.history.empty());
  EXPECT_EQ(at.discrete.held_safety.size(), scene.agents().size());

  auto b = Make(scene, settings, GetParam());
  b->SetState(at);
  EXPECT_TRUE(b->GetState() == at);
  EXPECT_EQ(b->time(), a->time());
  for (int k = 0; k < 567; ++k) {
    a->Step();
    b->Step();
    if (k % 50 == 0) {
      a->Sample(&s1);
      b->Sample(&s2);
      ASSERT_TRUE(SameSamples(s1, s2)) << "step " << k;
    }
  }
  EXPECT_TRUE(a->GetState() == b->GetState());
}

// RunSimulation stopped at any checkpoint and resumed from it (through the file format) gives the
// uninterrupted run's result and samples
TEST_P(EveryEngineState, ARunResumedFromAnyCheckpointEndsAsTheUninterruptedOne) {
  const Scene scene = Scene::Load(EverythingScene());
  const RunSettings settings = SettingsFor(scene, GetParam());
  struct Recorder final : SampleSink {
    std::vector<std::pair<double, std::vector<AgentSample>>> samples;
    void Write(double t, const std::vector<AgentSample>& s) override { samples.emplace_back(t, s); }
  };
  Recorder whole;
  std::vector<std::string> checkpoints;
  std::vector<size_t> samples_at;
  RunOptions options;
  options.checkpoint_every = 0.37;
  options.checkpoint = [&](const Simulation& s, const RunnerState& r) {
    Checkpoint c;
    c.scene_path = scene.path();
    c.scene_fnv1a64 = FileFnv1a(scene.path());
    c.settings = RunSettingValues(scene, settings);
    c.checkpoint_every = 0.37;
    c.simulation = s.GetState();
    c.runner = r;
    checkpoints.push_back(SerializeCheckpoint(c));
    samples_at.push_back(whole.samples.size());
  };
  auto a = Make(scene, settings, GetParam());
  const RunResult full = RunSimulation(*a, scene, settings, &whole, options);
  ASSERT_EQ(full.status, RunResult::Status::kCompleted) << full.message;
  ASSERT_EQ(checkpoints.size(), 9u);  // 8 within 3 s, and the end
  double filtered = 0;
  for (const AgentSummary& x : full.agents) filtered += x.filtered;
  EXPECT_GT(filtered, 0) << "the safety filter never acted: its state is not tested";

  for (size_t i : {size_t{0}, size_t{3}, size_t{7}}) {
    const Checkpoint c = ParseCheckpoint(checkpoints[i], "checkpoint.bin");
    const RunSettings resumed = ResumedSettings(c, scene, "checkpoint.bin", std::nullopt, "--duration");
    EXPECT_EQ(resumed.seed, settings.seed);
    EXPECT_EQ(resumed.law, settings.law);
    auto b = Make(scene, resumed, GetParam());
    b->SetState(c.simulation);
    Recorder rest;
    RunOptions resume;
    resume.resume = &c.runner;
    const RunResult r = RunSimulation(*b, scene, resumed, &rest, resume);
    ASSERT_EQ(r.status, RunResult::Status::kCompleted) << r.message;
    ASSERT_EQ(samples_at[i] + rest.samples.size(), whole.samples.size()) << "checkpoint " << i;
    for (size_t k = 0; k < rest.samples.size(); ++k) {
      ASSERT_EQ(rest.samples[k].first, whole.samples[samples_at[i] + k].first);
      ASSERT_TRUE(SameSamples(rest.samples[k].second, whole.samples[samples_at[i] + k].second)) << "sample " << k;
    }
    EXPECT_EQ(r.samples, full.samples);
    EXPECT_EQ(r.shape_error_late_max, full.shape_error_late_max);
    EXPECT_EQ(r.closest.distance, full.closest.distance);
    for (size_t k = 0; k < r.agents.size(); ++k) {
      const AgentSummary &x = r.agents[k], &y = full.agents[k];
      EXPECT_EQ(x.iae, y.iae);
      EXPECT_EQ(x.ise, y.ise);
      EXPECT_EQ(x.rms_settled, y.rms_settled);
      EXPECT_EQ(x.effort_T2, y.effort_T2);
      EXPECT_EQ(x.saturated_T, y.saturated_T);
      EXPECT_EQ(x.settle_time_01, y.settle_time_01);
      EXPECT_EQ(x.gamma_max, y.gamma_max);
      EXPECT_EQ(x.filtered, y.filtered);
      EXPECT_EQ(x.max_slack, y.max_slack);
    }
    EXPECT_TRUE(b->GetState() == a->GetState());
  }
}

INSTANTIATE_TEST_SUITE_P(Engines, EveryEngineState, ::testing::Values(0, 1, 2), [](const auto& p) {
  return std::string(p.param == 0 ? "Vessels" : p.param == 1 ? "Single" : "Analytic");
});

TEST(Checkpoint, AStateOfAnotherEngineOrSizeIsRefused) {
  const Scene scene = Scene::Load(EverythingScene());
  auto vessels = Make(scene, SettingsFor(scene, 0), 0);
  auto single = Make(scene, SettingsFor(scene, 1), 1);
  SimulationState s = vessels->GetState();
  try {
    single->SetState(s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("a state of the 'vessels' engine cannot be set on the 'single' engine"), std::string::npos);
  }
  s.plant.pop_back();
  EXPECT_THROW(vessels->SetState(s), std::invalid_argument);
  // a discrete state of other sizes (a crafted checkpoint's) is refused before anything reads it
  for (int k = 0; k < 100; ++k) vessels->Step();
  const SimulationState good = vessels->GetState();
  ASSERT_FALSE(good.discrete.held_input.empty());
  ASSERT_FALSE(good.discrete.history.empty());
  std::vector<SimulationState> bad(5, good);
  bad[0].discrete.held_input.pop_back();
  bad[1].discrete.history[0].pop_back();
  bad[2].discrete.held_message[2].clear();
  bad[3].discrete.held_state_dot.push_back(0);
  bad[4].discrete.measured[2].relative_position.pop_back();
  for (const SimulationState& b : bad) {
    try {
      vessels->SetState(b);
      ADD_FAILURE() << "a discrete state of other sizes was set";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("does not fit this simulation's controllers"), std::string::npos) << e.what();
    }
  }
  vessels->SetState(good);  // and the right one still is
}

// a checkpoint cut off, damaged, of another format or version, or of another scene: refused,
// with the reason
TEST(Checkpoint, WhatDoesNotBelongIsRefusedWithTheReason) {
  const Scene scene = Scene::Load(EverythingScene());
  const RunSettings settings = SettingsFor(scene, 0);
  auto simulation = Make(scene, settings, 0);
  simulation->Step();
  Checkpoint c;
  c.scene_path = scene.path();
  c.scene_fnv1a64 = FileFnv1a(scene.path());
  c.settings = RunSettingValues(scene, settings);
  c.checkpoint_every = 1;
  c.simulation = simulation->GetState();
  c.runner.step = 1;
  c.runner.result.agents.resize(scene.agents().size());
  for (size_t a = 0; a < scene.agents().size(); ++a) c.runner.result.agents[a].name = scene.agents()[a].name;
  const std::string bytes = SerializeCheckpoint(c);
  auto message = [&](const std::string& b) {
    try {
      const Checkpoint parsed = ParseCheckpoint(b, "DIR/checkpoint.bin");
      CheckCheckpointFits(parsed, scene, "DIR/checkpoint.bin");
      return std::string("accepted");
    } catch (const CheckpointError& e) {
      return std::string(e.what());
    }
  };
  EXPECT_EQ(message(bytes), "accepted");
  const Checkpoint back = ParseCheckpoint(bytes, "x");
  EXPECT_TRUE(back.simulation == c.simulation);
  EXPECT_EQ(SerializeCheckpoint(back), bytes);  // every field read back as written

  EXPECT_NE(message(bytes.substr(0, bytes.size() / 2)).find("DIR/checkpoint.bin: "), std::string::npos);
  EXPECT_NE(message("hello").find("not a Flotilla checkpoint"), std::string::npos);
  std::string damaged = bytes;
  damaged[bytes.size() / 2] ^= 0x10;
  EXPECT_NE(message(damaged).find("damaged: its checksum does not match"), std::string::npos);
  std::string format = bytes;
  format[20] = 9;  // the format number follows the 20-byte magic
  EXPECT_NE(message(format).find("a checkpoint of format 9; this Flotilla reads format 6 only"), std::string::npos);
  // another version, with a checksum that fits
  std::string version = bytes;
  const size_t at = version.find(FLOTILLA_VERSION_FOR_TESTS);
  ASSERT_NE(at, std::string::npos);
  version[at] = version[at] == '9' ? '8' : '9';
  const uint64_t h = Fnv1a64(std::string_view(version).substr(0, version.size() - 8));
  for (int i = 0; i < 8; ++i) version[version.size() - 8 + i] = static_cast<char>((h >> (8 * i)) & 0xff);
  EXPECT_NE(message(version).find("not by this one"), std::string::npos) << message(version);

  // the scene changed since
  Checkpoint other = c;
  other.scene_fnv1a64 = "0123456789abcdef";
  EXPECT_NE(message(SerializeCheckpoint(other)).find("is not that file as it was: it has changed since the run started, or is another scene"), std::string::npos);
  other = c;
  other.runner.result.closest.a = 0;  // b stays -1: a pair of one agent
  EXPECT_NE(message(SerializeCheckpoint(other)).find("the closest pair names no two agents"), std::string::npos);
  other = c;
  other.runner.result.agents[1].gamma_final = 1.0;
  EXPECT_NE(message(SerializeCheckpoint(other)).find("a final switching gain without its largest"), std::string::npos);
  other = c;
  other.checkpoint_every = settings.timestep / 2;
  EXPECT_NE(message(SerializeCheckpoint(other)).find("at least one time step"), std::string::npos);
  other = c;
  other.runner.result.agents[2].name = "usv9";
  EXPECT_NE(message(SerializeCheckpoint(other)).find("agent 2 is 'usv9' in the checkpoint, 'usv3' in the scene"), std::string::npos);
}

// every setting of the schema survives a checkpoint, written and set back through the schema
// alone; a setting the checkpoint lacks, or of another kind, is refused naming it
TEST(Checkpoint, EverySettingOfTheSchemaIsKept) {
  const Scene scene = Scene::Load(testing::SourceDir() + "/scenes/paper_four_usv.xml");
  SettingValue gains;
  gains.kind = SettingValue::Kind::kGains;
  gains.gains = {{"k1", 0.7}};
  const RunSettings changed = RunSettingsWith(
      scene, {{"law", SettingValue::Text("no-velocity", "")}, {"gains", gains}, {"gamma", SettingValue::Number(3, "")},
              {"duration", SettingValue::Number(7, "")}, {"dt", SettingValue::Number(0.002, "")},
              {"sample_period", SettingValue::Number(0.05, "")}, {"boundary_layer", SettingValue::Number(0.1, "")},
              {"disturbances", SettingValue::Bool(false, "")}, {"seed", SettingValue::Integer(99, "")},
              {"euler", SettingValue::Bool(true, "")}, {"threads", SettingValue::Integer(3, "")},
              {"engine", SettingValue::Text("single", "")}, {"safety_filter", SettingValue::Text("cbf", "")},
              {"safety_distance", SettingValue::Number(0.25, "")}});
  const RunSettings defaults = RunSettings::FromScene(scene);
  Checkpoint c;
  c.scene_fnv1a64 = scene.fnv1a64();
  c.settings = RunSettingValues(scene, changed);
  c.checkpoint_every = 1;
  c.runner.result.agents.resize(scene.agents().size());
  for (size_t a = 0; a < scene.agents().size(); ++a) c.runner.result.agents[a].name = scene.agents()[a].name;
  const Checkpoint read = ParseCheckpoint(SerializeCheckpoint(c), "x");
  EXPECT_EQ(CheckpointTimestep(read), 0.002);
  const RunSettings back = ResumedSettings(read, scene, "x", std::nullopt, "--duration");
  for (const SettingSpec& spec : RunSettingSchema()) {
    const SettingValue was = spec.get(scene, changed), now = spec.get(scene, back), before = spec.get(scene, defaults);
    EXPECT_TRUE(was.number != before.number || was.text != before.text || was.truth != before.truth || was.gains != before.gains ||
                was.kind != before.kind)
        << spec.name << ": this test must change it";
    EXPECT_EQ(was.number, now.number) << spec.name;
    EXPECT_EQ(was.text, now.text) << spec.name;
    EXPECT_EQ(was.truth, now.truth) << spec.name;
    EXPECT_EQ(was.gains, now.gains) << spec.name;
    EXPECT_EQ(static_cast<int>(was.kind), static_cast<int>(now.kind)) << spec.name;
  }
  EXPECT_EQ(back.sample_period, changed.sample_period);
  EXPECT_EQ(back.timestep, changed.timestep);
  EXPECT_EQ(ControllerSettings(scene, back).gains.values(), ControllerSettings(scene, changed).gains.values());

  auto refusal = [&](const Checkpoint& bad) {
    try {
      ResumedSettings(ParseCheckpoint(SerializeCheckpoint(bad), "DIR/checkpoint.bin"), scene, "DIR/checkpoint.bin", std::nullopt, "");
      return std::string("accepted");
    } catch (const CheckpointError& e) {
      return std::string(e.what());
    }
  };
  Checkpoint lacking = c;
  lacking.settings.pop_back();
  EXPECT_NE(refusal(lacking).find("DIR/checkpoint.bin: not a usable checkpoint: " + std::to_string(c.settings.size() - 1) +
                                  " settings, not this Flotilla's " + std::to_string(c.settings.size())),
            std::string::npos)
      << refusal(lacking);
  Checkpoint swapped = c;
  std::swap(swapped.settings[0], swapped.settings[1]);
  EXPECT_NE(refusal(swapped).find("setting 0 is 'gains', not 'law'"), std::string::npos) << refusal(swapped);
  Checkpoint kind = c;
  kind.settings[0].second = SettingValue::Number(2, "2");
  EXPECT_NE(refusal(kind).find("DIR/checkpoint.bin: its setting law: setting 'law' must be a law's name, got 2"), std::string::npos)
      << refusal(kind);
  Checkpoint range = c;
  for (auto& [name, v] : range.settings) {
    if (name == "threads") v = SettingValue::Integer(65, "65");
  }
  EXPECT_NE(refusal(range).find("its setting threads: setting 'threads' = 65 must be in 1 ... 64"), std::string::npos) << refusal(range);
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The user-facing proof: `flotilla run --checkpoint-every` killed (SIGKILL) at random instants and
// resumed with `--resume` writes the same trajectory.csv and summary.json, byte for byte, as the
// run never stopped, on both MuJoCo engines.
TEST(Checkpoint, AKilledRunResumedGivesTheSameBytesOnBothEngines) {
  const std::string flotilla = FLOTILLA_BINARY;
  const std::string dir = ::testing::TempDir() + "/checkpoint_kill";
  testing::RunShell("rm -rf " + dir);
  const std::string scene = EverythingScene();
  std::mt19937 random(static_cast<unsigned>(std::chrono::steady_clock::now().time_since_epoch().count()));
  for (const std::string engine : {"vessels", "single"}) {
    const std::string run = flotilla + " run " + scene + " --no-plots --duration 60 --checkpoint-every 1.3 --engine " + engine;
    const auto start = std::chrono::steady_clock::now();
    const testing::ShellResult whole = testing::RunShell(run + " --out " + dir + "/whole-" + engine);
    const double took_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    ASSERT_EQ(whole.exit_code, 0) << whole.out;
    const std::string csv = ReadAll(dir + "/whole-" + engine + "/trajectory.csv"), summary = ReadAll(dir + "/whole-" + engine + "/summary.json");
    ASSERT_GT(csv.size(), 100000u);
    for (int attempt = 0; attempt < 2; ++attempt) {
      // kill while it runs: at a random instant between a tenth and nine tenths of its time
      const int ms = static_cast<int>(took_ms * (0.1 + 0.8 * std::uniform_real_distribution<double>(0, 1)(random)));
      const std::string out = dir + "/killed-" + engine + "-" + std::to_string(attempt);
      const testing::ShellResult killed = testing::RunShell("(" + run + " --out " + out + " >/dev/null 2>&1 & pid=$!; sleep " +
                                                            std::to_string(ms / 1000.0) + "; kill -9 $pid; wait $pid; true)");
      struct stat st;
      if (stat((out + "/summary.json").c_str(), &st) == 0) {
        std::printf("(%s: the run finished before the kill at %d ms)\n", engine.c_str(), ms);
      } else if (stat((out + "/checkpoint.bin").c_str(), &st) != 0) {
        std::printf("(%s: killed at %d ms, before its first checkpoint)\n", engine.c_str(), ms);
        continue;
      }
      const testing::ShellResult resumed = testing::RunShell(flotilla + " run --resume " + out + " --no-plots");
      ASSERT_EQ(resumed.exit_code, 0) << "killed at " << ms << " ms: " << resumed.out;
      EXPECT_TRUE(ReadAll(out + "/trajectory.csv") == csv) << engine << ", killed at " << ms << " ms";
      EXPECT_EQ(ReadAll(out + "/summary.json"), summary) << engine << ", killed at " << ms << " ms";
      EXPECT_NE(stat((out + "/trajectory.csv.part").c_str(), &st), 0) << "the in-progress file stayed";
    }
  }
}

// stopped by a signal, resumed; a finished run extended; what --resume refuses
TEST(Checkpoint, AnInterruptedRunGoesOnAndAFinishedOneIsExtended) {
  const std::string flotilla = FLOTILLA_BINARY;
  const std::string dir = ::testing::TempDir() + "/checkpoint_extend";
  testing::RunShell("rm -rf " + dir);
  const std::string scene = testing::SourceDir() + "/scenes/paper_four_usv.xml";
  const std::string run = flotilla + " run " + scene + " --no-plots --checkpoint-every 2";
  ASSERT_EQ(testing::RunShell(run + " --duration 8 --out " + dir + "/whole").exit_code, 0);
  // a signal at the end of the loop: the CSV is committed, the checkpoint written
  const testing::ShellResult stopped = testing::RunShell(run + " --duration 8 --out " + dir + "/stopped --test-raise-after-simulation INT");
  ASSERT_EQ(stopped.exit_code, 130) << stopped.out;
  ASSERT_EQ(testing::RunShell(flotilla + " run --resume " + dir + "/stopped --no-plots").exit_code, 0);
  EXPECT_EQ(ReadAll(dir + "/stopped/trajectory.csv"), ReadAll(dir + "/whole/trajectory.csv"));
  EXPECT_EQ(ReadAll(dir + "/stopped/summary.json"), ReadAll(dir + "/whole/summary.json"));

  // 8 s extended to 12 s: the trajectory of a 12 s run; the summary's settled window stays 4 s on
  ASSERT_EQ(testing::RunShell(run + " --duration 12 --out " + dir + "/long").exit_code, 0);
  const testing::ShellResult extended = testing::RunShell(flotilla + " run --resume " + dir + "/whole --duration 12 --no-plots");
  ASSERT_EQ(extended.exit_code, 0) << extended.out;
  EXPECT_EQ(ReadAll(dir + "/whole/trajectory.csv"), ReadAll(dir + "/long/trajectory.csv"));
  EXPECT_NE(ReadAll(dir + "/whole/summary.json").find("\"settling_time\": 4.0"), std::string::npos);
  EXPECT_NE(ReadAll(dir + "/whole/summary.json").find("\"duration\": 12.0"), std::string::npos);

  const testing::ShellResult back = testing::RunShell(flotilla + " run --resume " + dir + "/whole --duration 5 --no-plots");
  EXPECT_EQ(back.exit_code, 1);
  EXPECT_NE(back.out.find("--duration 5.0 s is before the checkpoint's t = 12.0 s"), std::string::npos) << back.out;
  const testing::ShellResult tenths = testing::RunShell(flotilla + " run --resume " + dir + "/whole --duration 0.7 --no-plots");
  EXPECT_NE(tenths.out.find("--duration 0.7 s is before"), std::string::npos) << tenths.out;  // as given, not 0.69999...
  const testing::ShellResult nan = testing::RunShell(flotilla + " run --resume " + dir + "/whole --duration nan --no-plots");
  EXPECT_NE(nan.exit_code, 0);
  EXPECT_EQ(nan.out.find("is before the checkpoint"), std::string::npos) << nan.out;
  const testing::ShellResult law = testing::RunShell(flotilla + " run --resume " + dir + "/whole --law no-velocity");
  EXPECT_EQ(law.exit_code, 1);
  EXPECT_NE(law.out.find("only --duration (to extend it) and the figure options may be given, not --law"), std::string::npos) << law.out;
  const testing::ShellResult none = testing::RunShell("mkdir -p " + dir + "/empty && " + flotilla + " run --resume " + dir + "/empty");
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.out.find("no checkpoint to resume from (a run writes one with --checkpoint-every S)"), std::string::npos) << none.out;
  const testing::ShellResult video = testing::RunShell(run + " --duration 1 --video --out " + dir + "/video");
  EXPECT_EQ(video.exit_code, 1);
  EXPECT_NE(video.out.find("--checkpoint-every cannot be combined with --video"), std::string::npos) << video.out;
  const testing::ShellResult tiny =
      testing::RunShell(flotilla + " run " + scene + " --no-plots --duration 1 --checkpoint-every 1e-20 --out " + dir + "/tiny");
  EXPECT_EQ(tiny.exit_code, 1);
  EXPECT_NE(tiny.out.find("is shorter than the time step"), std::string::npos) << tiny.out;

  // a resume refused for a changed trajectory.csv changes nothing: summary and CSV stay
  {
    std::string csv = ReadAll(dir + "/long/trajectory.csv");
    csv[csv.size() / 2] = csv[csv.size() / 2] == '1' ? '2' : '1';
    std::ofstream(dir + "/long/trajectory.csv", std::ios::binary) << csv;
    const std::string summary = ReadAll(dir + "/long/summary.json");
    const testing::ShellResult refused = testing::RunShell(flotilla + " run --resume " + dir + "/long --duration 14 --no-plots");
    EXPECT_EQ(refused.exit_code, 1);
    EXPECT_NE(refused.out.find("are not those the checkpoint was written after"), std::string::npos) << refused.out;
    EXPECT_EQ(ReadAll(dir + "/long/summary.json"), summary);
    EXPECT_EQ(ReadAll(dir + "/long/trajectory.csv"), csv);
  }
  // a checkpoint cannot allow native code: --allow-scene-libraries must be given again
  {
    Checkpoint c = ParseCheckpoint(ReadAll(dir + "/long/checkpoint.bin"), "c");
    c.allow_scene_libraries = true;
    std::ofstream(dir + "/long/checkpoint.bin", std::ios::binary) << SerializeCheckpoint(c);
    const testing::ShellResult native = testing::RunShell(flotilla + " run --resume " + dir + "/long --no-plots");
    EXPECT_EQ(native.exit_code, 1);
    EXPECT_NE(native.out.find("give --allow-scene-libraries again to resume it"), std::string::npos) << native.out;
  }

  // a fresh run in a checkpointed run's directory leaves none of its checkpoint behind
  ASSERT_EQ(testing::RunShell(flotilla + " run " + scene + " --no-plots --duration 1 --out " + dir + "/stopped").exit_code, 0);
  struct stat st;
  EXPECT_NE(stat((dir + "/stopped/checkpoint.bin").c_str(), &st), 0);
}

}  // namespace
}  // namespace flotilla
