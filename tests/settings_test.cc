// The run settings' schema is the one place a setting is declared: the command line's options and
// --help, `flotilla settings`, a study's parameters and the checks all come from it.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "flotilla/settings.h"
#include "flotilla/summary.h"
#include "run.h"
#include "test_support.h"

namespace flotilla {
namespace {

const std::string kPaper = testing::SourceDir() + "/scenes/paper_four_usv.xml";

testing::ShellResult Flotilla(const std::string& arguments) { return testing::RunShell(std::string(FLOTILLA_BINARY) + " " + arguments); }

TEST(Settings, EveryOneIsAnOptionOfRunAndCompareWithItsHelp) {
  const std::string run = Flotilla("run --help").out, compare = Flotilla("compare --help").out;
  for (const SettingSpec& spec : RunSettingSchema()) {
    ASSERT_FALSE(spec.option.empty()) << spec.name;
    EXPECT_NE(run.find("  " + spec.option + " "), std::string::npos) << spec.option << "\n" << run;
    if (spec.name != "sample_period") {
      EXPECT_NE(compare.find("  " + spec.option + " "), std::string::npos) << spec.option;
    }
    EXPECT_NE(run.find(spec.doc.substr(0, 30)), std::string::npos) << spec.name << ": its doc is its help";
    EXPECT_FALSE(spec.range.empty() || spec.default_value.empty() || spec.doc.empty()) << spec.name;
  }
}

TEST(Settings, TheListingIsTheSchema) {
  const testing::ShellResult r = Flotilla("settings --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), RunSettingSchema().size());
  for (size_t i = 0; i < j.size(); ++i) {
    const SettingSpec& spec = RunSettingSchema()[i];
    EXPECT_EQ(j[i]["name"], spec.name);
    EXPECT_EQ(j[i]["option"], spec.option);
    EXPECT_EQ(j[i]["type"], TypeName(spec.type));
    EXPECT_EQ(j[i]["study"], spec.study);
  }
  const testing::ShellResult text = Flotilla("settings");
  for (const SettingSpec& spec : RunSettingSchema()) EXPECT_NE(text.out.find(spec.name + " "), std::string::npos) << spec.name;
}

// one rule, one place: the sample period follows dt unless given, however dt was given
TEST(Settings, TheCommandLineAndTheSchemaSetTheSame) {
  const Scene scene = Scene::Load(kPaper);
  Overrides o;
  o.values["dt"] = "0.02";
  o.values["seed"] = "42";
  o.values["law"] = "no-velocity";
  o.values["engine"] = "single";
  o.flags["disturbances"] = true;  // --no-disturbances
  o.gains = {"k1=0.7"};
  const RunSettings cli = ApplyOverrides(scene, o);
  const RunSettings schema = RunSettingsWith(
      scene, {{"dt", SettingValue::Number(0.02, "0.02")}, {"seed", SettingValue::Integer(42, "42")},
              {"gains", [] {
                 SettingValue v;
                 v.kind = SettingValue::Kind::kGains;
                 v.gains = {{"k1", 0.7}};
                 return v;
               }()},
              {"law", SettingValue::Text("no-velocity", "'no-velocity'")}, {"engine", SettingValue::Text("single", "'single'")},
              {"disturbances", SettingValue::Bool(false, "False")}});
  for (const RunSettings* s : {&cli, &schema}) {
    EXPECT_EQ(s->timestep, 0.02);
    EXPECT_EQ(s->sample_period, 0.02);  // followed dt
    EXPECT_EQ(s->seed, 42u);
    EXPECT_EQ(s->law, "no-velocity");
    EXPECT_FALSE(s->disturbances);
    EXPECT_EQ(s->engine, RunSettings::Engine::kSingleModel);
    ASSERT_EQ(s->gains.size(), 1u);
    EXPECT_EQ(s->gains[0].second, 0.7);
  }
  // each setting refuses a value of another kind, naming itself; an unknown one lists them all
  for (const SettingSpec& spec : RunSettingSchema()) {
    RunSettings s = RunSettings::FromScene(scene);
    SettingValue other;
    other.kind = SettingValue::Kind::kOther;
    other.given = "[1, 2]";
    try {
      SetRunSetting(scene, &s, spec.name, other);
      ADD_FAILURE() << spec.name << " took a list";
    } catch (const SettingTypeError& e) {
      EXPECT_NE(std::string(e.what()).find("'" + spec.name + "'"), std::string::npos) << e.what();
    }
  }
  RunSettings s;
  try {
    SetRunSetting(scene, &s, "durations", SettingValue::Number(1, "1"));
    FAIL();
  } catch (const SettingTypeError& e) {
    EXPECT_EQ(std::string(e.what()), "unknown setting 'durations' (" + RunSettingNames() + ")");
  }
}

// summary.json and the check report hold every setting under its schema name, as the run used it
TEST(Settings, TheSummaryAndTheCheckReportEverySettingByTheSchema) {
  const std::string out = ::testing::TempDir() + "/settings_summary";
  testing::RunShell("rm -rf " + out);
  const testing::ShellResult r = Flotilla("run " + kPaper + " --duration 0.2 --dt 0.02 --seed 42 --law no-velocity --gamma 3 "
                                          "--threads 2 --no-plots --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream in(out + "/summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  const Scene scene = Scene::Load(kPaper);
  Overrides o;
  o.values = {{"duration", "0.2"}, {"dt", "0.02"}, {"seed", "42"}, {"law", "no-velocity"}, {"gamma", "3"}, {"threads", "2"}};
  const nlohmann::json expected = RunSettingsJson(scene, ApplyOverrides(scene, o));
  for (const SettingSpec& spec : RunSettingSchema()) {
    ASSERT_TRUE(summary.contains(spec.name)) << spec.name;
    EXPECT_EQ(summary[spec.name], expected[spec.name]) << spec.name;
  }
  // the values themselves, not only the same function twice
  EXPECT_EQ(summary["dt"], 0.02);
  EXPECT_EQ(summary["sample_period"], 0.02);  // followed dt
  EXPECT_EQ(summary["seed"], 42);
  EXPECT_EQ(summary["law"], "no-velocity");
  EXPECT_EQ(summary["gamma"], 3.0);
  EXPECT_EQ(summary["gains"]["gamma"], 3.0);  // as used
  EXPECT_EQ(summary["threads"], 2);
  EXPECT_EQ(summary["euler"], false);
  EXPECT_EQ(summary["integrator"], "rk4");
  EXPECT_EQ(summary["engine"], "vessels");
  const testing::ShellResult check = Flotilla("check " + kPaper + " --json");
  ASSERT_EQ(check.exit_code, 0) << check.out;
  const nlohmann::json report = nlohmann::json::parse(check.out);
  const nlohmann::json defaults = RunSettingsJson(scene, RunSettings::FromScene(scene));
  for (const SettingSpec& spec : RunSettingSchema()) EXPECT_EQ(report["settings"][spec.name], defaults[spec.name]) << spec.name;
  EXPECT_EQ(report["settings"]["dt"], 0.001);
  EXPECT_EQ(report["settings"]["gamma"], nullptr);
  EXPECT_NE(Flotilla("check " + kPaper).out.find("run settings: law velocity, gains "), std::string::npos);
}

// a study's parameters are the schema's study settings: its message lists exactly those
TEST(Settings, AStudyVariesTheSchemasStudySettings) {
  const std::string dir = ::testing::TempDir() + "/settings_study";
  testing::RunShell("mkdir -p " + dir);
  const std::string study = dir + "/study.json";
  testing::RunShell("printf '%s' '{\"scene\": \"" + kPaper + "\", \"duration\": 0.1, \"grid\": [{\"parameter\": \"gama\", \"values\": [1]}]}' > " + study);
  const testing::ShellResult r = Flotilla("sweep " + study + " --out " + dir + "/out");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("unknown parameter 'gama' (did you mean 'gamma'?)"), std::string::npos) << r.out;
  std::string list;
  for (const SettingSpec& spec : RunSettingSchema()) {
    if (spec.study) list += (list.empty() ? "" : ", ") + (spec.name == "gains" ? std::string("gain/<name>") : spec.name);
  }
  EXPECT_NE(r.out.find("parameters are " + list + ", or a scene key"), std::string::npos) << r.out;
}

// the schema's own values set back give the same run (a checkpoint does so): γ and the gain γ
// may then both be given, as one value; two values are still refused
TEST(Settings, TheSchemasValuesSetBackGiveTheSameSettings) {
  const Scene scene = Scene::Load(kPaper);
  const RunSettings s = RunSettingsWith(scene, {{"law", SettingValue::Text("no-velocity", "")}, {"gamma", SettingValue::Number(3, "3")},
                                                {"dt", SettingValue::Number(0.002, "")}});
  const RunSettings back = RunSettingsWith(scene, RunSettingValues(scene, s));
  EXPECT_EQ(ControllerSettings(scene, back).gains.values(), ControllerSettings(scene, s).gains.values());
  EXPECT_EQ(back.gamma, s.gamma);
  EXPECT_EQ(back.timestep, s.timestep);
  EXPECT_EQ(back.sample_period, s.sample_period);
  SettingValue gains;
  gains.kind = SettingValue::Kind::kGains;
  for (double other : {2.0, -0.0}) {
    gains.gains = {{"gamma", other}};
    const double gamma = other == 2.0 ? 3.0 : 0.0;
    EXPECT_THROW(RunSettingsWith(scene, {{"gamma", SettingValue::Number(gamma, "")}, {"gains", gains}}), std::invalid_argument) << other;
  }
}

}  // namespace
}  // namespace flotilla
