// Law libraries: loading one by path (the example's gradient law), and every way a library, its
// laws or their gains can be wrong, in-process and through the command line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engine_comparison.h"
#include "flotilla/law_api.h"
#include "flotilla/law_library.h"
#include "flotilla/law_registry.h"
#include "test_support.h"

namespace flotilla {
namespace {

std::string Library(const std::string& name) { return std::string(LAW_LIBRARY_DIR) + "/libtest_" + name + ".so"; }

std::string LoadError(const std::string& path) {
  try {
    LoadLawLibrary(path);
  } catch (const LawLibraryError& e) {
    return e.what();
  }
  return "loaded";
}

testing::ShellResult Flotilla(const std::string& arguments) {
  return testing::RunShell(std::string(FLOTILLA_BINARY) + " " + arguments);
}

std::string Paper() { return testing::SourceDir() + "/scenes/paper_four_usv.xml"; }

TEST(LawLibrary, TheExampleLawLoadsByPathAndAgreesWithTheAnalyticModelOnBothEngines) {
  EXPECT_EQ(LoadLawLibrary(Library("gradient_law")), std::vector<std::string>{"gradient"});
  EXPECT_EQ(LoadLawLibrary(Library("gradient_law")), std::vector<std::string>{"gradient"});  // once only
  const LawDefinition* law = FindLaw("gradient");
  ASSERT_NE(law, nullptr);
  EXPECT_EQ(law->gains, (std::vector<std::string>{"k_P", "k_D"}));

  const Scene scene = Scene::Load(Paper());
  RunSettings settings = RunSettings::FromScene(scene);
  settings.law = "gradient";  // on its defaults: the paper's scene has no flotilla/gradient_gains
  settings.duration = 20;
  EXPECT_LT(testing::WorstOnEveryEngine(scene, settings, "gradient law", {"gradient"}), 1e-9);

  // it steers the followers into the formation (without disturbances: it does not reject them)
  settings.disturbances = false;
  settings.duration = 60;
  settings.gains = {{"k_P", 2}};
  auto simulation = MakeSimulation(scene, settings);
  const RunResult result = RunSimulation(*simulation, scene, settings, nullptr);
  ASSERT_EQ(result.status, RunResult::Status::kCompleted) << result.message;
  for (const AgentSummary& a : result.agents) {
    if (a.role == Role::kFollower) {
      EXPECT_GT(a.max_error, 1.0) << a.name;
      EXPECT_LT(a.final_error, 1e-3) << a.name;
    }
  }
}

TEST(LawLibrary, BrokenLibrariesAreRefusedNamingTheFile) {
  std::string e = LoadError("/nonexistent/liblaw.so");
  EXPECT_NE(e.find("law library '/nonexistent/liblaw.so': No such file or directory"), std::string::npos) << e;
  e = LoadError(LAW_LIBRARY_DIR);
  EXPECT_NE(e.find("not a regular file"), std::string::npos) << e;
  const std::string text = testing::WriteTempXml("this is not a shared object");
  e = LoadError(text);
  EXPECT_NE(e.find("law library '" + text + "': cannot be loaded:"), std::string::npos) << e;
  e = LoadError(Library("no_entry_points"));
  EXPECT_NE(e.find("not a Flotilla law library"), std::string::npos) << e;
  e = LoadError(Library("bad_version"));
  EXPECT_NE(e.find("built against law API version 999, and this Flotilla's is " + std::to_string(FLOTILLA_LAW_API_VERSION) + ": rebuild the library"), std::string::npos)
      << e;
  e = LoadError(Library("no_laws"));
  EXPECT_NE(e.find("libtest_no_laws.so': registers no laws"), std::string::npos) << e;
  e = LoadError(Library("throwing"));
  EXPECT_NE(e.find("registering its laws failed: no licence for this law"), std::string::npos) << e;
  EXPECT_EQ(FindLaw("throwing-first"), nullptr);
  // all or none: the library's fresh law is not registered beside the refused one
  // a library replaced at a path loaded before: dlopen would hand back the old one
  const std::string copy = std::filesystem::path(text).parent_path() / "libreplaced.so";
  std::filesystem::copy_file(Library("gradient_law"), copy, std::filesystem::copy_options::overwrite_existing);
  if (!FindLaw("gradient")) {
    EXPECT_EQ(LoadLawLibrary(copy), std::vector<std::string>{"gradient"});
    std::filesystem::remove(copy);
    std::filesystem::copy_file(Library("no_laws"), copy);
    e = LoadError(copy);
    EXPECT_NE(e.find("another file was loaded from this path before"), std::string::npos) << e;
  }
  e = LoadError(Library("taken_name"));
  EXPECT_NE(e.find("libtest_taken_name.so': a law named 'velocity' is already registered"), std::string::npos) << e;
  EXPECT_EQ(FindLaw("fresh-law"), nullptr);
}

TEST(LawLibrary, TheCommandLineLoadsLibrariesAndNamesWhatIsWrong) {
  const std::string library = " --law-library " + Library("gradient_law");
  testing::ShellResult r = Flotilla("compare " + Paper() + library + " --law gradient --duration 5 --tolerance 1e-9");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("law gradient"), std::string::npos) << r.out;

  r = Flotilla("run " + Paper() + " --law-library /nonexistent/liblaw.so --out /tmp/unused");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("flotilla: law library '/nonexistent/liblaw.so': No such file or directory"), std::string::npos) << r.out;
  r = Flotilla("check " + Paper() + " --law-library " + Library("bad_version"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("version 999"), std::string::npos) << r.out;
  r = Flotilla("compare " + Paper() + " --law gradient");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("--law 'gradient' is not a registered law ("), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("need --law-library"), std::string::npos) << r.out;
  r = Flotilla("compare " + Paper() + library + " --law gradient --gain k_P=-1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("paper_four_usv.xml: law 'gradient': k_P = -1 must be > 0"), std::string::npos) << r.out;
  r = Flotilla("compare " + Paper() + library + " --law gradient --gain gamma=1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("gain 'gamma': law 'gradient' has the gains k_P, k_D"), std::string::npos) << r.out;
  // each option takes one value: the scene may come after them
  r = Flotilla("compare" + library + " --gain k_P=2 " + Paper() + " --law gradient --duration 1 --gain k_D=3 --json");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("\"gains\": {\n    \"k_D\": 3.0,\n    \"k_P\": 2.0\n  }"), std::string::npos) << r.out;
  r = Flotilla("compare " + Paper() + " --duration 1 --gamma 1 --gain gamma=2");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("gamma is given twice"), std::string::npos) << r.out;
  r = Flotilla("compare " + Paper() + " --gain k_P");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("--gain 'k_P' is not NAME=VALUE"), std::string::npos) << r.out;
}

// a scene names its library (relative to itself) and its law, and gives the law's gains
std::string SceneWithLibrary(const std::string& library, const std::string& gains, const std::string& law = "gradient") {
  const std::string name = std::filesystem::path(library).filename().string();
  const std::string path = testing::WriteTempXml(testing::ShippedSceneWith(
      "paper_four_usv.xml", "<text name=\"flotilla/law\" data=\"velocity\"/>",
      "<text name=\"flotilla/law_library\" data=\"" + name + "\"/><text name=\"flotilla/law\" data=\"" + law + "\"/>" + gains));
  const std::filesystem::path link = std::filesystem::path(path).parent_path() / name;
  std::filesystem::remove(link);
  std::filesystem::create_symlink(library, link);
  return path;
}

TEST(LawLibrary, ASceneNamesItsLibraryAndTheLawsGainsAreChecked) {
  const std::string good = SceneWithLibrary(Library("gradient_law"), "<numeric name=\"flotilla/gradient_gains\" data=\"2 3\"/>");
  testing::ShellResult r = Flotilla("check " + good + " --json --allow-scene-libraries");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("law gradient is not one of the paper's"), std::string::npos) << r.out;
  LoadOptions allow;
  allow.allow_scene_libraries = true;
  const Scene scene = Scene::Load(good, {}, allow);
  EXPECT_EQ(scene.law(), "gradient");
  EXPECT_EQ((*scene.gains("gradient"))["k_D"], 3);

  const std::string bad = SceneWithLibrary(Library("gradient_law"), "<numeric name=\"flotilla/gradient_gains\" data=\"-1 3\"/>");
  r = Flotilla("check " + bad + " --allow-scene-libraries");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("custom numeric 'flotilla/gradient_gains': k_P = -1 must be > 0"), std::string::npos) << r.out;
  const std::string broken = SceneWithLibrary(Library("no_laws"), "");
  r = Flotilla("check " + broken + " --allow-scene-libraries");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("custom text 'flotilla/law_library'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("registers no laws"), std::string::npos) << r.out;
}

// A scene file is data: the library it names is not loaded (its constructors never run) unless
// the user says so, and the refusal says how. Once loaded it was a marker file in `check`.
TEST(LawLibrary, AScenesLibraryIsNotLoadedUnlessTheUserSaysSo) {
  const std::string scene = SceneWithLibrary(Library("hostile"), "<numeric name=\"flotilla/exploding_check_gains\" data=\"1\"/>", "velocity");
  const std::string marker = std::filesystem::path(scene).parent_path() / "loaded.marker";
  std::filesystem::remove(marker);
  const std::string env = "FLOTILLA_TEST_MARKER=" + marker + " ";
  for (const std::string& command : {"check " + scene, "run " + scene + " --out " + marker + ".run --duration 0.1",
                                     "compare " + scene + " --duration 0.1"}) {
    const testing::ShellResult r = testing::RunShell(env + FLOTILLA_BINARY + " " + command);
    EXPECT_EQ(r.exit_code, 1) << command << r.out;
    EXPECT_NE(r.out.find("custom text 'flotilla/law_library': the scene asks to load the law library"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("--allow-scene-libraries"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("--law-library"), std::string::npos) << r.out;
    EXPECT_FALSE(std::filesystem::exists(marker)) << command << ": the library's code ran";
  }
  EXPECT_THROW(Scene::Load(scene), SceneError);
  EXPECT_FALSE(std::filesystem::exists(marker));
  // allowed, or loaded by the user first: it loads (and its code runs, as the user asked)
  testing::ShellResult r = testing::RunShell(env + FLOTILLA_BINARY + " check " + scene + " --allow-scene-libraries");
  EXPECT_TRUE(std::filesystem::exists(marker));
  std::filesystem::remove(marker);
  r = testing::RunShell(env + FLOTILLA_BINARY + " check " + scene + " --law-library " + Library("hostile"));
  EXPECT_TRUE(std::filesystem::exists(marker)) << r.out;
  // (both fail later, on the library's laws: the next test)
}

// A library's law whose state_size() is 1e8 is refused by name (it once took 8 GB and ended in
// bad_alloc), and a gain check that throws names the law and the library.
TEST(LawLibrary, AbsurdStatesAndThrowingChecksAreRefusedNamingTheLaw) {
  ASSERT_EQ(LoadLawLibrary(Library("hostile")), (std::vector<std::string>{"huge-state", "exploding-check"}));
  const Scene scene = Scene::Load(Paper());
  RunSettings settings = RunSettings::FromScene(scene);
  settings.law = "huge-state";
  try {
    MakeSimulation(scene, settings);
    ADD_FAILURE() << "a state of 1e8 was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("law 'huge-state' (agent "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("state_size() = 100000000 is not in 0 ... 64"), std::string::npos)
        << e.what();
  }
  const LawDefinition* exploding = FindLaw("exploding-check");
  ASSERT_NE(exploding, nullptr);
  const std::string problem = exploding->check(LawGains({"k"}, {1.0}));
  EXPECT_NE(problem.find("law 'exploding-check' of law library '" + Library("hostile") + "': its gain check threw: check exploded"),
            std::string::npos) << problem;
  const std::string path = SceneWithLibrary(Library("hostile"), "<numeric name=\"flotilla/exploding_check_gains\" data=\"1\"/>", "velocity");
  const testing::ShellResult r = Flotilla("check " + path + " --allow-scene-libraries");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("custom numeric 'flotilla/exploding_check_gains': law 'exploding-check' of law library"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("check exploded"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace flotilla
