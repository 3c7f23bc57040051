// Hulls given by name (the shipped models/) against the older nine-number form: the same values
// to the bit, and the same runs to the bit on both MuJoCo engines and the analytic model.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <unistd.h>

#include "flotilla/runner.h"
#include "flotilla/simulation.h"
#include "test_support.h"

namespace flotilla {
namespace {

namespace fs = std::filesystem;

// the shipped types as models/ wrote them before the named form: the hull as geom user data
const char* kNineNumberPaperUsv =
    "<default><default class=\"paper_usv\"><geom type=\"box\" size=\"1.2 0.45 0.2\" mass=\"180\" "
    "rgba=\"0.25 0.45 0.85 1\" user=\"220 295 745 3 75 105 50 -25 1.4\"/>"
    "<site type=\"sphere\" size=\"0.08\" rgba=\"1 1 1 1\"/></default></default>";
const char* kNineNumberMonohull =
    "<default><default class=\"monohull_ship\"><geom type=\"box\" size=\"0.75 0.25 0.15\" mass=\"150\" "
    "rgba=\"0.3 0.6 0.75 1\" user=\"200 250 80 0 70 100 50 0 1.0\"/>"
    "<site type=\"sphere\" size=\"0.06\" rgba=\"1 1 1 1\"/></default></default>";

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("'" + from + "' not found");
  return text.replace(at, from.size(), to);
}

// a shipped scene, and a copy of it whose vessel types give their hulls as nine numbers
struct BothForms {
  std::string named, nine_numbers;
};
BothForms Forms(const std::string& scene) {
  const std::string named = testing::SourceDir() + "/scenes/" + scene;
  std::string text = Read(named);
  text = Replace(text, "<include file=\"../models/paper_usv.xml\"/>", kNineNumberPaperUsv);
  if (text.find("../models/monohull_ship.xml") != std::string::npos) {
    text = Replace(text, "<include file=\"../models/monohull_ship.xml\"/>", kNineNumberMonohull);
  }
  return {named, testing::WriteTempXml(text)};
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

TEST(NamedHull, ShippedTypesGiveTheNineNumbersToTheBit) {
  const BothForms forms = Forms("heterogeneous_six.xml");
  const Scene named = Scene::Load(forms.named), nine = Scene::Load(forms.nine_numbers);
  // the named form is really in use in one and not in the other
  EXPECT_EQ(named.named_hulls().size(), named.vessels().size());
  EXPECT_TRUE(nine.named_hulls().empty());
  ASSERT_EQ(named.vessels().size(), nine.vessels().size());
  std::set<double> m11s;
  for (size_t a = 0; a < named.vessels().size(); ++a) {
    const HullParameters& p = named.vessels()[a].hull;
    const HullParameters& q = nine.vessels()[a].hull;
    const double x[9] = {p.m11, p.m22, p.m33, p.m23, p.d11, p.d22, p.d33, p.d23, p.l};
    const double y[9] = {q.m11, q.m22, q.m33, q.m23, q.d11, q.d22, q.d33, q.d23, q.l};
    for (int i = 0; i < 9; ++i) {
      EXPECT_TRUE(SameBits(x[i], y[i])) << named.vessels()[a].name << " " << HullParameters::kNames[i] << ": " << x[i]
                                        << " vs " << y[i];
    }
    EXPECT_EQ(named.vessels()[a].hull_geom, nine.vessels()[a].hull_geom);
    m11s.insert(p.m11);
  }
  EXPECT_EQ(m11s, (std::set<double>{200, 220}));  // both types are there
}

// every number of every sample, and the CSV as written
class Recorder final : public SampleSink {
 public:
  Recorder(const std::string& csv, const Scene& scene) : csv_(csv, scene) {}
  void Write(double t, const std::vector<AgentSample>& samples) override {
    values.push_back(t);
    for (const AgentSample& s : samples) {
      const AgentMotion& m = s.motion;
      for (double x : {m.x, m.y, m.psi, m.u, m.v, m.r, m.hand_point.x(), m.hand_point.y(), m.hand_velocity.x(),
                       m.hand_velocity.y(), s.desired.x(), s.desired.y(), s.error, s.input.F, s.input.T}) {
        values.push_back(x);
      }
    }
    csv_.Write(t, samples);
  }
  void Commit() {
    csv_.Close();
    csv_.Commit();
  }
  std::vector<double> values;

 private:
  CsvTrajectoryWriter csv_;
};

enum class Engine { kVesselModels, kSingleModel, kAnalytic };

struct Outcome {
  RunResult result;
  std::vector<double> values;
  std::string csv;
};

Outcome RunOn(Engine engine, const std::string& path, double duration, const std::string& tag) {
  const Scene scene = Scene::Load(path);
  RunSettings settings = RunSettings::FromScene(scene);
  if (duration > 0) settings.duration = duration;
  std::unique_ptr<Simulation> sim = engine == Engine::kVesselModels ? MakeVesselModelsSimulation(scene, settings)
                                    : engine == Engine::kSingleModel ? MakeSingleModelSimulation(scene, settings)
                                                                     : MakeAnalyticSimulation(scene, settings);
  const fs::path dir = fs::temp_directory_path() / ("flotilla_named_hull_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string csv = (dir / (tag + ".csv")).string();
  Recorder recorder(csv, scene);
  Outcome run;
  run.result = RunSimulation(*sim, scene, settings, &recorder);
  recorder.Commit();
  run.values = std::move(recorder.values);
  run.csv = Read(csv);
  fs::remove(csv);
  return run;
}

class BitIdentical : public ::testing::TestWithParam<std::tuple<Engine, const char*>> {};

TEST_P(BitIdentical, NamedAndNineNumberHullsRunTheSame) {
  const auto [engine, scene] = GetParam();
  const BothForms forms = Forms(scene);
  const double duration = std::string(scene) == "paper_four_usv.xml" ? 0 : 20;  // 0: the scene's (40 s)
  const std::string tag = std::to_string(static_cast<int>(engine)) + scene;
  const Outcome named = RunOn(engine, forms.named, duration, tag + "named");
  const Outcome nine = RunOn(engine, forms.nine_numbers, duration, tag + "nine");
  ASSERT_EQ(named.result.status, RunResult::Status::kCompleted) << named.result.message;
  ASSERT_EQ(nine.result.status, RunResult::Status::kCompleted) << nine.result.message;
  ASSERT_GT(named.values.size(), 1000u);
  ASSERT_EQ(named.values.size(), nine.values.size());
  size_t first_difference = named.values.size();
  for (size_t i = 0; i < named.values.size() && first_difference == named.values.size(); ++i) {
    if (!SameBits(named.values[i], nine.values[i])) first_difference = i;
  }
  EXPECT_EQ(first_difference, named.values.size())
      << "value " << first_difference << ": " << named.values[first_difference] << " vs " << nine.values[first_difference];
  EXPECT_TRUE(named.csv == nine.csv) << "trajectory.csv differs";  // not printed: megabytes
  EXPECT_GT(named.csv.size(), 1000u);
  ASSERT_EQ(named.result.agents.size(), nine.result.agents.size());
  for (size_t a = 0; a < named.result.agents.size(); ++a) {
    const AgentSummary &x = named.result.agents[a], &y = nine.result.agents[a];
    EXPECT_TRUE(SameBits(x.final_error, y.final_error) && SameBits(x.max_error, y.max_error) &&
                SameBits(x.peak_F, y.peak_F) && SameBits(x.peak_T, y.peak_T) && SameBits(x.peak_sway, y.peak_sway) &&
                x.settle_time_01 == y.settle_time_01 && x.settle_time_001 == y.settle_time_001)
        << x.name;
  }
}

std::string CaseName(const ::testing::TestParamInfo<BitIdentical::ParamType>& info) {
  static const char* kEngines[3] = {"VesselModels", "SingleModel", "Analytic"};
  const std::string scene = std::get<1>(info.param);
  return std::string(kEngines[static_cast<int>(std::get<0>(info.param))]) + "_" +
         (scene == "paper_four_usv.xml" ? "Paper" : "Heterogeneous");
}

INSTANTIATE_TEST_SUITE_P(EveryEngine, BitIdentical,
                         ::testing::Combine(::testing::Values(Engine::kVesselModels, Engine::kSingleModel, Engine::kAnalytic),
                                            ::testing::Values("paper_four_usv.xml", "heterogeneous_six.xml")),
                         CaseName);

// `flotilla run` as a user runs it: the same agents in summary.json and the same CSV
TEST(NamedHull, RunCommandWritesTheSameBothWays) {
  const BothForms forms = Forms("paper_four_usv.xml");
  nlohmann::json agents[2];
  std::string csv[2];
  const std::string paths[2] = {forms.named, forms.nine_numbers};
  for (int k = 0; k < 2; ++k) {
    const fs::path out = fs::temp_directory_path() / ("flotilla_named_hull_run_" + std::to_string(getpid()) + "_" +
                                                      std::to_string(k));
    fs::remove_all(out);
    const testing::ShellResult r =
        testing::RunShell(std::string(FLOTILLA_BINARY) + " run " + paths[k] + " --out " + out.string() + " --no-plots");
    ASSERT_EQ(r.exit_code, 0) << r.out;
    agents[k] = nlohmann::json::parse(Read((out / "summary.json").string()))["agents"];
    csv[k] = Read((out / "trajectory.csv").string());
    fs::remove_all(out);
  }
  EXPECT_EQ(agents[0].size(), 4u);
  EXPECT_EQ(agents[0], agents[1]);
  EXPECT_TRUE(csv[0] == csv[1]) << "trajectory.csv differs";
}

}  // namespace
}  // namespace flotilla
