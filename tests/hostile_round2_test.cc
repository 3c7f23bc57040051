// The app against an unkind user, second round (issue 25): files MuJoCo would open that block,
// paths that never end, settings accepted without a word. Each test failed on the code before it;
// a hang is bounded by `timeout`, so it fails instead of stalling the suite.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "test_support.h"

namespace flotilla {
namespace {

namespace fs = std::filesystem;
using Result = testing::ShellResult;

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

Result Flotilla(const std::string& arguments, const std::string& env = "") {
  return testing::RunShell(env + "timeout -s KILL 60 " + std::string(FLOTILLA_BINARY) + " " + arguments);
}

// the paper scene with `from` replaced by `to`, in the test's scenes/ folder
std::string PaperWith(const std::string& from, const std::string& to) {
  return testing::WriteTempXml(testing::ShippedSceneWith("paper_four_usv.xml", from, to));
}
const std::string kIncludes = "<include file=\"../models/paper_usv.xml\"/>";
std::string PaperWithAsset(const std::string& xml) { return PaperWith(kIncludes, kIncludes + xml); }
const std::string kDuration = "<numeric name=\"flotilla/duration\" data=\"40\"/>";

// a FIFO at `name` beside the scenes WriteTempXml writes (made once)
std::string Fifo(const std::string& scenes, const std::string& name) {
  const std::string path = scenes + "/" + name;
  fs::create_directories(fs::path(path).parent_path());
  if (!fs::is_fifo(path)) {
    EXPECT_EQ(mkfifo(path.c_str(), 0600), 0) << path;
  }
  return path;
}

//---------------------------------------------------------------------------------------------
// 4. every file MuJoCo opens, resolved as MuJoCo 2.2.2 does, must be a regular file

TEST(AssetFiles, AFifoAnywhereMuJoCoWouldOpenItIsRefusedNotWaitedOn) {
  const std::string scenes = fs::path(PaperWithAsset("")).parent_path();
  const std::string tag = "r2_" + std::to_string(getpid());
  Fifo(scenes, tag + ".stl");
  Fifo(scenes, tag + ".png");
  Fifo(scenes, tag + ".mtl");
  Fifo(scenes, "meshes_" + tag + "/hull.stl");
  Fifo(scenes, "textures_" + tag + "/sky.png");
  Fifo(scenes, "abs_" + tag + "/inc.xml");
  Fifo(scenes, tag + ".xml");
  Fifo(scenes, tag + ".skn");
  { std::ofstream(scenes + "/" + tag + ".obj") << "mtllib " << tag << ".mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"; }
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"<asset><mesh name=\"m\" file=\"" + tag + ".stl\"/></asset>", "mesh file='" + tag + ".stl'"},
      {"<compiler meshdir=\"meshes_" + tag + "\"/><asset><mesh name=\"m\" file=\"hull.stl\"/></asset>", "mesh file='hull.stl'"},
      {"<compiler strippath=\"true\"/><asset><mesh name=\"m\" file=\"/elsewhere/" + tag + ".stl\"/></asset>",
       "mesh file='/elsewhere/" + tag + ".stl'"},
      {"<asset><texture name=\"t\" type=\"2d\" file=\"" + tag + ".png\"/></asset>", "texture file='" + tag + ".png'"},
      {"<compiler texturedir=\"textures_" + tag + "/\"/><asset><texture name=\"t\" type=\"2d\" file=\"sky.png\"/></asset>",
       "texture file='sky.png'"},
      {"<asset><texture name=\"t\" type=\"cube\" fileright=\"" + tag + ".png\" fileleft=\"" + tag + ".png\" fileup=\"" + tag +
           ".png\" filedown=\"" + tag + ".png\" filefront=\"" + tag + ".png\" fileback=\"" + tag + ".png\"/></asset>",
       "texture fileright='" + tag + ".png'"},
      {"<asset><hfield name=\"h\" file=\"" + tag + ".png\" size=\"1 1 1 1\"/></asset>", "hfield file='" + tag + ".png'"},
      {"<asset><mesh name=\"m\" file=\"" + tag + ".obj\"/></asset>", "mesh file='" + tag + ".obj''s mtllib '" + tag + ".mtl'"},
      // MuJoCo 2.2.2 appends an include's path to the scene's directory, even one that starts with '/'
      {"<include file=\"/abs_" + tag + "/inc.xml\"/>", "include '/abs_" + tag + "/inc.xml' (opened as '" + scenes + "//abs_" + tag},
      // and finds <include> whatever its case
      {"<INCLUDE file=\"" + tag + ".xml\"/>", "include '" + tag + ".xml'"},
  };
  for (const auto& [xml, message] : cases) {
    const std::string scene = PaperWithAsset(xml);
    for (const std::string& command : {"check " + scene, "run " + scene + " --out " + scene + ".out --duration 0.1 --no-plots"}) {
      const Result r = Flotilla(command);
      EXPECT_EQ(r.exit_code, 1) << command << "\n" << r.out;
      EXPECT_TRUE(Contains(r.out, scene + ": " + message)) << message << "\n" << r.out;
      EXPECT_TRUE(Contains(r.out, "is not a regular file")) << r.out;
    }
  }
  // a directory where a mesh should be is no regular file either
  fs::create_directories(scenes + "/" + tag + "_dir.stl");
  const Result r = Flotilla("check " + PaperWithAsset("<asset><mesh name=\"m\" file=\"" + tag + "_dir.stl\"/></asset>"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "is not a regular file")) << r.out;
}

TEST(AssetFiles, RegularAssetsStillLoad) {
  const std::string scenes = fs::path(PaperWithAsset("")).parent_path();
  const std::string tag = "r2ok_" + std::to_string(getpid());
  fs::create_directories(scenes + "/" + tag);
  { std::ofstream(scenes + "/" + tag + "/tri.mtl") << "newmtl a\nKd 1 0 0\n"; }
  { std::ofstream(scenes + "/" + tag + "/tri.obj") << "mtllib tri.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"; }
  const Result r = Flotilla("check " + PaperWithAsset("<compiler meshdir=\"" + tag + "\"/><asset><mesh name=\"m\" file=\"tri.obj\"/></asset>"));
  EXPECT_EQ(r.exit_code, 0) << r.out;
}

// After review: what else MuJoCo opens, or reads whole
TEST(AssetFiles, HugeFilesDeepIncludesUrdfAndOddObjNamesAreRefused) {
  const std::string scenes = fs::path(PaperWithAsset("")).parent_path();
  const std::string tag = "r2b_" + std::to_string(getpid());
  Fifo(scenes, tag + ".mtl");
  // a sparse 600 MiB mesh: MuJoCo would read it whole
  { std::ofstream(scenes + "/" + tag + "_big.stl"); }
  fs::resize_file(scenes + "/" + tag + "_big.stl", std::uintmax_t{600} << 20);
  Result r = Flotilla("check " + PaperWithAsset("<asset><mesh name=\"m\" file=\"" + tag + "_big.stl\"/></asset>"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "is 600 MiB; a file a scene opens is at most 512 MiB")) << r.out;
  fs::remove(scenes + "/" + tag + "_big.stl");
  // a chain of 30 includes that ends in a FIFO (once only 20 deep were looked at)
  for (int k = 0; k < 30; ++k) {
    std::ofstream(scenes + "/" + tag + "_chain" + std::to_string(k) + ".xml")
        << "<mujoco><include file=\"" << (k + 1 < 30 ? tag + "_chain" + std::to_string(k + 1) + ".xml" : tag + ".mtl") << "\"/></mujoco>";
  }
  r = Flotilla("check " + PaperWithAsset("<include file=\"" + tag + "_chain0.xml\"/>"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "include '" + tag + ".mtl'") && Contains(r.out, "is not a regular file")) << r.out;
  // URDF: MuJoCo would open its meshes by filename=
  const std::string urdf = scenes + "/" + tag + ".urdf.xml";
  std::ofstream(urdf) << "<robot name=\"r\"><link name=\"a\"><visual><geometry><mesh filename=\"" << tag
                      << ".mtl\"/></geometry></visual></link></robot>";
  r = Flotilla("check " + urdf);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "its root element is <robot>: a scene is an MJCF file (<mujoco>)")) << r.out;
  // an OBJ by MuJoCo's test (the name's last three letters), with lines ended by CR alone
  std::ofstream(scenes + "/" + tag + "_hullobj") << "v 0 0 0\rv 1 0 0\rv 0 1 0\rmtllib " << tag << ".mtl\rf 1 2 3\r";
  r = Flotilla("check " + PaperWithAsset("<asset><mesh name=\"m\" file=\"" + tag + "_hullobj\"/></asset>"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "mtllib '" + tag + ".mtl'") && Contains(r.out, "is not a regular file")) << r.out;
}

//---------------------------------------------------------------------------------------------
// 3. waypoint paths cost what their segments cost, whatever their travel time

TEST(Waypoints, ALongPathChecksAtOnceAndAbsurdOnesAreRefused) {
  const std::string v0 = "<numeric name=\"flotilla/v0\" data=\"0.4 0.1\"/>";
  auto path = [&](const std::string& data) {
    return PaperWith(v0, "<text name=\"flotilla/leader_path\" data=\"waypoints\"/><numeric name=\"flotilla/waypoints\" data=\"" + data + "\"/>");
  };
  // 2.8e6 s of travel: 43 s and 4.2 GB before (a table every 0.01 s); the timeout kills a relapse
  Result r = testing::RunShell("timeout -s KILL 20 " + std::string(FLOTILLA_BINARY) + " check " + path("0.5 1e6 1e6"));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  // a spline that overshoots the speed limit between points is the path's fault, and says so
  r = Flotilla("check " + path("700 1000 7.5 5 7.5"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "the spline through the waypoints reaches")) << r.out;
  EXPECT_FALSE(Contains(r.out, "diverges")) << r.out;
  r = Flotilla("check " + path("1e-9 20 10"));  // once std::bad_alloc
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "custom numeric 'flotilla/waypoints': speed 1e-09 m/s must be in [1e-06, 1000)")) << r.out;
  r = Flotilla("check " + path("0.5 1e14 1e14"));  // once never ended
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "waypoint 1 (1e+14, 1e+14) is farther than 1e+09 m out")) << r.out;
  EXPECT_FALSE(Contains(r.out, "bad_alloc")) << r.out;
}

//---------------------------------------------------------------------------------------------
// 9. accepted without a word before

TEST(SilentSettings, ALinkGivenBothWaysIsRefused) {
  const std::string rate = "<numeric name=\"flotilla/control_rate\" data=\"20\"/>";
  Result r = Flotilla("check " + PaperWith(kDuration, kDuration + rate +
                                                          "<numeric name=\"flotilla/link/usv3/usv4\" data=\"0.1 0 0 0\"/>"
                                                          "<numeric name=\"flotilla/link/usv4/usv3\" data=\"0.2 0 0 0\"/>"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "custom numeric 'flotilla/link/usv4/usv3': gives the link between 'usv4' and 'usv3' again: "
                              "custom numeric 'flotilla/link/usv3/usv4' gives it already"))
      << r.out;
  r = Flotilla("check " + PaperWith(kDuration, kDuration + rate + "<numeric name=\"flotilla/link/usv3/usv4\" data=\"0.1 0 0 0\"/>"));
  EXPECT_EQ(r.exit_code, 0) << r.out;
}

TEST(SilentSettings, AKeyInTheWrongCaseIsRefusedWithTheRightOne) {
  Result r = Flotilla("check " + PaperWith(kDuration, "<numeric name=\"Flotilla/duration\" data=\"10\"/>"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "custom numeric 'Flotilla/duration': is not a key of Flotilla's: Flotilla's keys begin with "
                              "'flotilla/', in lower case (did you mean 'flotilla/duration'?)"))
      << r.out;
  r = Flotilla("check " + PaperWith(kDuration, kDuration + "<text name=\"FLOTILLA/Whatever\" data=\"x\"/>"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "custom text 'FLOTILLA/Whatever': is not a key of Flotilla's")) << r.out;
}

TEST(SilentSettings, ABadMemoryLimitIsRefusedNamingTheVariable) {
  const std::string paper = testing::SourceDir() + "/scenes/paper_four_usv.xml";
  for (const char* value : {"abc", "-1", "0", "nan", "inf", "12MB", ""}) {
    const Result r = Flotilla("check " + paper, std::string("FLOTILLA_MEMORY_LIMIT_MB='") + value + "' ");
    EXPECT_EQ(r.exit_code, 1) << value << r.out;
    EXPECT_TRUE(Contains(r.out, std::string("FLOTILLA_MEMORY_LIMIT_MB='") + value + "' is not a memory limit")) << r.out;
  }
  EXPECT_EQ(Flotilla("check " + paper, "FLOTILLA_MEMORY_LIMIT_MB=4096.5 ").exit_code, 0);
}

//---------------------------------------------------------------------------------------------
// 11. messages that name the setting, the value and the true limit

TEST(Messages, TheSeedsLimitIsTheOneItsMessageGives) {
  Result r = Flotilla("check " + PaperWith(kDuration, kDuration + "<numeric name=\"flotilla/seed\" data=\"9007199254740992\"/>"));
  EXPECT_EQ(r.exit_code, 0) << "2^53 is a seed, as for run --seed: " << r.out;
  r = Flotilla("check " + PaperWith(kDuration, kDuration + "<numeric name=\"flotilla/seed\" data=\"1e16\"/>"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "custom numeric 'flotilla/seed': 1e+16 is not an integer in [0, 2^53]")) << r.out;
  EXPECT_FALSE(Contains(r.out, "1e+15")) << r.out;
}

TEST(Messages, AnUnknownCommandIsNamed) {
  const Result r = Flotilla("frobnicate");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(Contains(r.out, "'frobnicate' is not a command: check, run, settings, law-info, plot, replay, export, compare, sweep or generate")) << r.out;
}

TEST(Messages, AnInterruptedRunClaimsNoSecondHalf) {
  const std::string out = fs::path(PaperWithAsset("")).parent_path().string() + "/interrupted_" + std::to_string(getpid());
  // SIGTERM once the run holds its directory (its signal handlers are in place by then)
  const Result r = testing::RunShell("bash -c '" + std::string(FLOTILLA_BINARY) + " run " + testing::SourceDir() +
                                     "/scenes/paper_four_usv.xml --out " + out + " --duration 400 --dt 1e-4 --no-plots & p=$!; "
                                     "while [ ! -e " + out + "/.flotilla.lock ]; do sleep 0.05; done; sleep 0.5; kill -TERM $p; wait $p'");
  EXPECT_EQ(r.exit_code, 143) << r.out;  // SIGTERM: a background job of a script ignores SIGINT
  EXPECT_TRUE(Contains(r.out, "the run stopped before the second half")) << r.out;
  EXPECT_FALSE(Contains(r.out, "at most over the second half")) << r.out;
}

// The app's report is written after the run's files: a lost report leaves them whole (README).
TEST(Messages, ARunWhoseReportCannotBeWrittenKeepsItsFilesAndExitsOne) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "this machine has no /dev/full";
  const std::string out = fs::path(PaperWithAsset("")).parent_path().string() + "/full_stdout_" + std::to_string(getpid());
  const Result r = testing::RunShell("bash -c '" + std::string(FLOTILLA_BINARY) + " run " + testing::SourceDir() +
                                     "/scenes/paper_four_usv.xml --out " + out + " --duration 1 --no-plots > /dev/full'");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "writing to standard output failed")) << r.out;
  EXPECT_TRUE(fs::exists(out + "/summary.json"));
  EXPECT_TRUE(fs::exists(out + "/trajectory.csv"));
}

TEST(Messages, PlotNamesWhatItCannotRead) {
  const std::string scenes = fs::path(PaperWithAsset("")).parent_path();
  const std::string run = scenes + "/plot_src_" + std::to_string(getpid());
  ASSERT_EQ(Flotilla("run " + testing::SourceDir() + "/scenes/paper_four_usv.xml --out " + run + " --duration 1 --no-plots").exit_code, 0);
  // trajectory.csv a FIFO, then a link to a device
  const std::string fifo = scenes + "/plot_fifo_" + std::to_string(getpid());
  fs::create_directories(fifo);
  fs::copy_file(run + "/summary.json", fifo + "/summary.json", fs::copy_options::overwrite_existing);
  Fifo(fifo, "trajectory.csv");
  Result r = Flotilla("plot " + fifo);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, fifo + "/trajectory.csv is a FIFO (or a link to one), not a run's file")) << r.out;
  const std::string device = scenes + "/plot_device_" + std::to_string(getpid());
  fs::create_directories(device);
  fs::copy_file(run + "/summary.json", device + "/summary.json", fs::copy_options::overwrite_existing);
  fs::remove(device + "/trajectory.csv");
  fs::create_symlink("/dev/zero", device + "/trajectory.csv");
  r = Flotilla("plot " + device);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, device + "/trajectory.csv is a character device (or a link to one)")) << r.out;
  // a summary that lists fewer agents than its triangles name
  const std::string fewer = scenes + "/plot_fewer_" + std::to_string(getpid());
  fs::create_directories(fewer);
  fs::copy_file(run + "/trajectory.csv", fewer + "/trajectory.csv", fs::copy_options::overwrite_existing);
  nlohmann::json summary;
  {
    std::ifstream in(run + "/summary.json");
    summary = nlohmann::json::parse(in);
  }
  summary["agents"] = nlohmann::json::array({summary["agents"][0]});  // only the first agent
  std::ofstream(fewer + "/summary.json") << summary.dump(2);
  r = Flotilla("plot " + fewer);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "summary of " + fewer + "/trajectory.csv: triangle [")) << r.out;
  EXPECT_TRUE(Contains(r.out, "names no agent of its 1")) << r.out;
}

TEST(Messages, AStudyCannotVaryWhatAnIncludedFileDefines) {
  const std::string dir = fs::path(PaperWithAsset("")).parent_path();
  const std::string study = dir + "/hull_study_" + std::to_string(getpid()) + ".json";
  std::ofstream(study) << "{\"scene\": \"" << testing::SourceDir() << "/scenes/paper_four_usv.xml\", \"duration\": 1, "
                       << "\"grid\": [{\"parameter\": \"flotilla/hull/paper_usv/m11\", \"values\": [200, 250]}]}";
  const Result r = Flotilla("sweep " + study + " --out " + study + ".out");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "custom numeric 'flotilla/hull/paper_usv/m11' cannot be given: the included file "
                              "'../models/paper_usv.xml' defines it")) << r.out;
  EXPECT_TRUE(Contains(r.out, "hull_error")) << r.out;
  EXPECT_FALSE(Contains(r.out, "repeated name")) << r.out;
}

}  // namespace
}  // namespace flotilla
