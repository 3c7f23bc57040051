// The app against an unkind user: bad files, bad numbers, bad paths, full disks and signals. One
// test (or more) per finding of the hostile-input issue; each would fail on the code before it.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <map>
#include <set>
#include <sstream>
#include <tuple>
#include <utility>
#include <vector>

#include "test_support.h"

namespace flotilla {
namespace {

namespace fs = std::filesystem;
using Result = testing::ShellResult;

Result Flotilla(const std::string& arguments) { return testing::RunShell(std::string(FLOTILLA_BINARY) + " " + arguments); }

std::string Shipped(const std::string& name) { return testing::SourceDir() + "/scenes/" + name; }
const std::string kPaper = "paper_four_usv.xml";

// the paper scene with each `from` replaced by its `to` (every occurrence), as a temporary file
std::string PaperWith(const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string xml = testing::ShippedSceneWith(kPaper, "<mujoco", "<mujoco");
  for (const auto& [from, to] : edits) {
    size_t at = xml.find(from);
    if (at == std::string::npos) throw std::runtime_error("'" + from + "' not in the paper scene");
    for (; at != std::string::npos; at = xml.find(from, at + to.size())) xml.replace(at, from.size(), to);
  }
  return testing::WriteTempXml(xml);
}
std::string PaperWith(const std::string& from, const std::string& to) { return PaperWith({{from, to}}); }

std::string TempDir(const std::string& name) {
  const std::string dir = fs::temp_directory_path() / ("flotilla_hostile_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(dir);
  return dir;
}

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// temporary files of ours left in dir
std::vector<std::string> Leftovers(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (Contains(name, "flotilla-tmp") || Contains(name, ".part") || Contains(name, ".tmp")) names.push_back(name);
  }
  return names;
}

// every line has the header's 22 fields
void ExpectWholeCsv(const std::string& path, size_t min_rows) {
  std::ifstream in(path);
  std::string line;
  size_t rows = 0;
  ASSERT_TRUE(std::getline(in, line)) << path;
  EXPECT_EQ(line, "t,agent,role,x,y,psi,u,v,r,hx,hy,hx_des,hy_des,error,F,T,shape_error,gamma,F_saturated,T_saturated,separation,clearance");
  while (std::getline(in, line)) {
    ++rows;
    ASSERT_EQ(std::count(line.begin(), line.end(), ','), 21) << path << " row " << rows << ": " << line;
  }
  EXPECT_GE(rows, min_rows);
  const std::string text = Read(path);
  EXPECT_EQ(text.back(), '\n') << "ends mid-line";
}

// each (from, to, message): the paper scene with `from` replaced by `to` fails check with message
void ExpectCheckRefuses(const std::vector<std::tuple<std::string, std::string, std::string>>& cases) {
  for (const auto& [from, to, message] : cases) {
    const Result r = Flotilla("check " + PaperWith(from, to));
    EXPECT_EQ(r.exit_code, 1) << to << r.out;
    EXPECT_TRUE(Contains(r.out, message)) << message << ": " << r.out;
    EXPECT_FALSE(Contains(r.out, "179769")) << "a 309-digit number: " << r.out;
  }
}

//---------------------------------------------------------------------------------------------
// 1. outputs never replace or follow what is not a regular file of ours

TEST(Outputs, GenerateRefusesSymlinksFifosAndDirectoriesAndLeavesThemAlone) {
  const std::string dir = TempDir("generate_targets");
  fs::create_directories(dir);
  { std::ofstream(dir + "/precious") << "precious"; }
  fs::create_symlink(dir + "/precious", dir + "/link.xml");
  ASSERT_EQ(mkfifo((dir + "/fifo.xml").c_str(), 0644), 0);
  fs::create_directories(dir + "/dir.xml");
  for (const char* target : {"/link.xml", "/fifo.xml", "/dir.xml"}) {
    const Result r = Flotilla("generate --vessels 10 --shape ring --out " + dir + target);
    EXPECT_EQ(r.exit_code, 1) << target << r.out;
    EXPECT_TRUE(Contains(r.out, dir + target)) << r.out;
    EXPECT_TRUE(Contains(r.out, "refusing")) << r.out;
  }
  EXPECT_TRUE(fs::is_symlink(dir + "/link.xml"));
  EXPECT_EQ(Read(dir + "/precious"), "precious");
  EXPECT_TRUE(fs::is_fifo(dir + "/fifo.xml"));
  EXPECT_TRUE(fs::is_directory(dir + "/dir.xml"));
  EXPECT_TRUE(Leftovers(dir).empty());
}

TEST(Outputs, GenerateRefusesADeviceNode) {
  if (geteuid() != 0) GTEST_SKIP() << "making a device node needs root";
  const std::string dir = TempDir("generate_device");
  fs::create_directories(dir);
  const std::string null = dir + "/null";  // a /dev/null of our own: never risk the system's
  ASSERT_EQ(mknod(null.c_str(), S_IFCHR | 0666, makedev(1, 3)), 0);
  const Result r = Flotilla("generate --vessels 10 --shape ring --out " + null);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "character device")) << r.out;
  EXPECT_TRUE(fs::is_character_file(null));
}

TEST(Outputs, GenerateKeepsAnExistingPartFileAndReplacesItsOwnOutput) {
  const std::string dir = TempDir("generate_part");
  fs::create_directories(dir);
  { std::ofstream(dir + "/scene.xml.part") << "not ours"; }
  { std::ofstream(dir + "/scene.xml") << "old"; }
  const Result r = Flotilla("generate --vessels 10 --shape ring --out " + dir + "/scene.xml");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(Read(dir + "/scene.xml.part"), "not ours");
  EXPECT_TRUE(Contains(Read(dir + "/scene.xml"), "<mujoco"));
  EXPECT_TRUE(Leftovers(dir) == std::vector<std::string>{"scene.xml.part"});
}

TEST(Outputs, RunRefusesASymlinkedOrSpecialOutputBeforeSimulating) {
  const std::string dir = TempDir("run_targets");
  fs::create_directories(dir);
  { std::ofstream(dir + "/../flotilla_hostile_victim_" + std::to_string(getpid())) << "victim"; }
  const std::string victim = fs::temp_directory_path() / ("flotilla_hostile_victim_" + std::to_string(getpid()));
  for (const char* name : {"trajectory.csv", "summary.json", "errors.png"}) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    fs::create_symlink(victim, dir + "/" + name);
    const Result r = Flotilla("run " + Shipped(kPaper) + " --out " + dir + " --duration 0.1");
    EXPECT_EQ(r.exit_code, 1) << name << r.out;
    EXPECT_TRUE(Contains(r.out, "symbolic link")) << r.out;
    EXPECT_FALSE(Contains(r.out, "law velocity")) << "simulated before refusing: " << r.out;
    EXPECT_TRUE(fs::is_symlink(dir + "/" + name));
    EXPECT_EQ(Read(victim), "victim");
  }
  fs::remove(victim);
  // the output directory itself must be a directory
  { std::ofstream(dir + "/file") << "x"; }
  const Result r = Flotilla("run " + Shipped(kPaper) + " --out " + dir + "/file --duration 0.1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.out, "not a directory")) << r.out;
}

//---------------------------------------------------------------------------------------------
// 2. names: validated at load, CSV written correctly

TEST(Names, LongOddAndNonUtf8NamesAreRefusedAtLoad) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {std::string(65, 'a'), "characters long"},
      {std::string(300000, 'a'), "characters long"},
      {"us,v3", "','"},
      {"us&#10;v3", "0x0a"},
      {"us\xff\xfev3", "0xff"},
      {"us v3", "' '"}};
  for (const auto& [name, message] : cases) {
    const std::string scene = PaperWith("usv3", name);
    for (const char* command : {"check ", "check --json ", "run --duration 0.01 --out /tmp/flotilla_never "}) {
      const Result r = Flotilla(std::string(command) + scene);
      EXPECT_EQ(r.exit_code, 1) << command << name.substr(0, 20) << r.out.substr(0, 500);
      EXPECT_TRUE(Contains(r.out, "vessel name")) << r.out.substr(0, 500);
      EXPECT_TRUE(Contains(r.out, message)) << message << ": " << r.out.substr(0, 500);
      EXPECT_LT(r.out.size(), 2000u) << "the message repeats the name";
    }
  }
  EXPECT_FALSE(fs::exists("/tmp/flotilla_never/trajectory.csv"));
}

TEST(Names, SixtyFourCharacterNamesMakeAWholeCsv) {
  const std::string name(64, 'n');
  const std::string out = TempDir("long_names");
  const Result r = Flotilla("run " + PaperWith("usv3", name) + " --out " + out + " --duration 0.5 --no-plots");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  ExpectWholeCsv(out + "/trajectory.csv", 4 * 51);
  EXPECT_TRUE(Contains(Read(out + "/trajectory.csv"), "," + name + ",follower,"));
}

//---------------------------------------------------------------------------------------------
// 3 and 6. runs of zero steps, or too many, are refused with the setting named

TEST(Steps, ZeroOrOverflowingStepCountsAreRefused) {
  const std::vector<std::tuple<std::string, std::string, bool>> cases = {
      {"--dt 1e9", "--dt: '1e9' is outside", true},
      {"--duration 1e-9", "shorter than one step of dt = 0.001 s", true},
      {"--dt 1e-300 --duration 0.001", "--dt: '1e-300' is outside", true},
      {"--duration 1e13", "steps; at most 1e+10", true},
      {"--duration 1e17", "--duration: '1e17' is outside", true},
      {"--sample-period 0.0001", "shorter than the time step", false},
      {"--duration nan", "not a finite number", true},
      {"--dt inf", "not a finite number", true}};
  for (const auto& [options, message, also_compare] : cases) {
    for (const std::string command : {"run", "compare"}) {
      if (command == "compare" && !also_compare) continue;
      const std::string out = command == "run" ? " --out " + TempDir("steps") : "";
      const Result r = Flotilla(command + " " + Shipped(kPaper) + out + " " + options);
      EXPECT_NE(r.exit_code, 0) << command << " " << options << r.out;
      EXPECT_LT(r.exit_code, 128) << "crashed: " << command << " " << options << r.out;
      EXPECT_TRUE(Contains(r.out, message)) << command << " " << options << ": " << r.out;
      EXPECT_FALSE(Contains(r.out, "wrote")) << r.out;
    }
  }
}

TEST(Steps, SceneTimestepsThatGiveNoStepAreRefusedByCheck) {
  for (const char* timestep : {"inf", "1e308", "nan", "0", "-1", "1e-300"}) {
    const std::string include = "<include file=\"../models/paper_usv.xml\"/>";
    const std::string scene = PaperWith(include, include + "<option timestep=\"" + timestep + "\"/>");
    for (const char* command : {"check ", "compare "}) {
      const Result r = Flotilla(command + scene);
      EXPECT_EQ(r.exit_code, 1) << timestep << r.out;
      EXPECT_TRUE(Contains(r.out, "timestep")) << timestep << r.out;
    }
  }
}

TEST(Steps, AHugeSamplePeriodSamplesTheStartAndTheEndOnly) {
  const std::string out = TempDir("sample_period");
  const Result r = Flotilla("run " + Shipped(kPaper) + " --out " + out + " --duration 0.05 --no-plots --sample-period 1e12");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  ExpectWholeCsv(out + "/trajectory.csv", 8);
  std::ifstream in(out + "/trajectory.csv");
  EXPECT_EQ(std::count(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(), '\n'), 1 + 2 * 4);
}

//---------------------------------------------------------------------------------------------
// 7. far from the origin (UTM-like coordinates) is not divergence

TEST(Positions, UtmLikeOffsetsRunLikeTheOrigin) {
  const double dx = 500000, dy = 5500000;
  std::vector<std::pair<std::string, std::string>> edits;
  const std::vector<std::pair<std::string, std::pair<double, double>>> bodies = {
      {"3.6418004998 4.6604501249 0", {3.6418004998, 4.6604501249}},
      {"3.6418004998 9.6604501249 0", {3.6418004998, 9.6604501249}},
      {"-3 12 0", {-3, 12}},
      {"-3.5 2 0", {-3.5, 2}}};
  for (const auto& [text, xy] : bodies) {
    std::ostringstream shifted;
    shifted.precision(17);
    shifted << xy.first + dx << " " << xy.second + dy << " 0";
    edits.push_back({"pos=\"" + text + "\"", "pos=\"" + shifted.str() + "\""});
  }
  const std::string far = TempDir("far"), near = TempDir("near");
  const Result a = Flotilla("run " + PaperWith(edits) + " --out " + far + " --duration 5 --no-plots");
  const Result b = Flotilla("run " + Shipped(kPaper) + " --out " + near + " --duration 5 --no-plots");
  ASSERT_EQ(a.exit_code, 0) << a.out;
  ASSERT_EQ(b.exit_code, 0) << b.out;
  std::ifstream fa(far + "/summary.json"), fb(near + "/summary.json");
  const auto ja = nlohmann::json::parse(fa), jb = nlohmann::json::parse(fb);
  for (int i = 2; i < 4; ++i) {
    const double ea = ja["agents"][i]["final_error"].get<double>(), eb = jb["agents"][i]["final_error"].get<double>();
    EXPECT_NEAR(ea, eb, 1e-6) << "agent " << i;  // rounding at 5.5e6 m is 1e-9 m
  }
  // and beyond the stated limit, check says so
  const Result r = Flotilla("check " + PaperWith("pos=\"-3 12 0\"", "pos=\"2e9 12 0\""));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.out, "vessel 'usv3'") && Contains(r.out, "out of range")) << r.out;
}

//---------------------------------------------------------------------------------------------
// 8. NaN, inf and absurd magnitudes are caught by check, with the element named

TEST(Numbers, NonFiniteOrAbsurdSceneValuesAreRefusedByCheck) {
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"pos=\"-3 12 0\"", "pos=\"nan 12 0\"", "body 'usv3' attribute pos=\"nan 12 0\": holds a value that is not a finite"},
      {"pos=\"-3 12 0\"", "pos=\"inf 12 0\"", "body 'usv3' attribute pos=\"inf 12 0\""},
      {"pos=\"-3 12 0\"", "pos=\"1e999 12 0\"", "problem reading attribute 'pos'"},  // MuJoCo's own
      {"euler=\"0 0 -30\"", "euler=\"0 0 nan\"", "body 'usv3' attribute euler=\"0 0 nan\""},
      {"data=\"0.4 0.1\"", "data=\"1e308 0.1\"", "custom numeric 'flotilla/v0'"},
      {"data=\"0.4 0.1\"", "data=\"1500 0.1\"", "custom numeric 'flotilla/v0'"},
      {"data=\"3 1.5 0.15 2\"/>\n    <numeric name=\"flotilla/no", "data=\"1e308 1.5 0.15 2\"/>\n    <numeric name=\"flotilla/no",
       "custom numeric 'flotilla/velocity_gains'"},
      {"<numeric name=\"usv3/w_u\"", "<numeric name=\"usv3/initial_velocity\" data=\"1e308 0 0\"/><numeric name=\"usv3/w_u\"",
       "custom numeric 'usv3/initial_velocity'"},
      {"<numeric name=\"usv3/w_u\"", "<numeric name=\"usv3/initial_velocity\" data=\"2000 0 0\"/><numeric name=\"usv3/w_u\"",
       "custom numeric 'usv3/initial_velocity'"},
      {"<numeric name=\"usv3/w_u\"", "<numeric name=\"usv3/theta0\" data=\"1e308 0\"/><numeric name=\"usv3/w_u\"",
       "custom numeric 'usv3/theta0'"},
      {"<geom/><site name=\"usv3\"/>", "<geom user=\"1e308 295 745 3 75 105 50 -25 1.4\"/><site name=\"usv3\"/>",
       "vessel 'usv3': hull parameter m11"},
      {"<geom/><site name=\"usv3\"/>", "<geom user=\"1e-300 295 745 3 75 105 50 -25 1.4\"/><site name=\"usv3\"/>",
       "vessel 'usv3': hull parameter m11"},
      // a gain that passes every range but makes the first step diverge
      {"data=\"3 1.5 0.15 2\"/>\n    <numeric name=\"flotilla/no", "data=\"3 1.5 0.15 1e15\"/>\n    <numeric name=\"flotilla/no",
       "diverges at its start"}};
  ExpectCheckRefuses(cases);
}

TEST(Numbers, NonFiniteOptionsAreRefused) {
  for (const char* option : {"--boundary-layer nan", "--gamma nan", "--gamma inf", "--tolerance nan", "--duration inf"}) {
    const Result r = Flotilla("compare " + Shipped(kPaper) + " --duration 0.1 " + option);
    EXPECT_NE(r.exit_code, 0) << option << r.out;
    EXPECT_TRUE(Contains(r.out, "not a finite number")) << option << r.out;
  }
  const Result r = Flotilla("compare " + Shipped(kPaper) + " --gamma abc");
  EXPECT_TRUE(Contains(r.out, "'abc' is not a number")) << r.out;
  const Result negative = Flotilla("compare " + Shipped(kPaper) + " --gamma -1");
  EXPECT_NE(negative.exit_code, 0);
  EXPECT_TRUE(Contains(negative.out, "'-1' is outside [0, 1e+15]")) << negative.out;
  EXPECT_FALSE(Contains(negative.out, "179769")) << negative.out;
}

//---------------------------------------------------------------------------------------------
// 9. duplicates have their own messages

TEST(Duplicates, RepeatedTrianglesAndLeadersAreRefused) {
  const std::string triangle =
      "<tuple name=\"flotilla/triangle/243\">\n      <element objtype=\"body\" objname=\"usv2\" prm=\"45\"/>";
  Result r = Flotilla("check " + PaperWith(triangle, "<tuple name=\"flotilla/triangle/again\">\n      <element objtype=\"body\" "
                                                     "objname=\"usv4\" prm=\"45\"/><element objtype=\"body\" objname=\"usv2\" "
                                                     "prm=\"45\"/><element objtype=\"body\" objname=\"usv3\" prm=\"90\"/></tuple>\n" +
                                                         triangle));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "repeats triangle")) << r.out;
  r = Flotilla("check " + PaperWith("data=\"usv1 usv2\"", "data=\"usv1 usv2 usv1\""));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "names 'usv1' twice")) << r.out;
  r = Flotilla("check " + PaperWith("data=\"usv1 usv2\"", "data=\"usv1 usv2 usv3 usv4\""));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "every vessel a leader")) << r.out;
}

//---------------------------------------------------------------------------------------------
// 10. messages say what is wrong

TEST(Messages, SayWhatIsWrong) {
  // a body with the wrong joints is not "not a vessel of this scene"
  Result r = Flotilla("check " + PaperWith("<body name=\"usv4\" pos=\"-3.5 2 0\" euler=\"0 0 40\" childclass=\"paper_usv\">\n      "
                                           "<joint class=\"vessel_x\"/><joint class=\"vessel_y\"/><joint class=\"vessel_yaw\"/>",
                                           "<body name=\"usv4\" pos=\"-3.5 2 0\" euler=\"0 0 40\" childclass=\"paper_usv\">\n      "
                                           "<joint class=\"vessel_x\"/><joint class=\"vessel_yaw\"/>"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.out, "body 'usv4' is not a vessel") && Contains(r.out, "it has slide (1 0 0), hinge (0 0 1)")) << r.out;
  // hull user data of the wrong length
  for (const auto& [user, count] : {std::pair<std::string, std::string>{"220 295 745 3 75 105 50 -25", "8"},
                                    {"220 295 745 3 75 105 50 -25 1.4 0", "10"}}) {
    r = Flotilla("check " + PaperWith("<geom/><site name=\"usv3\"/>", "<geom user=\"" + user + "\"/><site name=\"usv3\"/>"));
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_TRUE(Contains(r.out, "vessel 'usv3': its hull geom's user data has " + count + " values; a hull needs exactly 9"))
        << r.out;
  }
  // the hand point too close to the hull's centre: check names the vessel
  r = Flotilla("check " + PaperWith("<geom/><site name=\"usv3\"/>",
                                    "<geom user=\"220 295 745 30 75 105 50 -25 0.05\"/><site name=\"usv3\"/>"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.out, "vessel 'usv3'") && Contains(r.out, "b_v + b_r l")) << r.out;
  EXPECT_TRUE(Contains(r.out, ".xml: vessel 'usv3'")) << "names the file: " << r.out;
  // what is not a scene file
  const std::string dir = TempDir("not_scenes");
  fs::create_directories(dir);
  ASSERT_EQ(mkfifo((dir + "/fifo.xml").c_str(), 0644), 0);
  for (const auto& [path, message] : {std::pair<std::string, std::string>{dir, "is a directory"},
                                      {dir + "/fifo.xml", "is not a regular file"},
                                      {"/dev/null", "is not a regular file"},
                                      {dir + "/absent.xml", "no such scene file"}}) {
    r = Flotilla("check " + path);
    EXPECT_EQ(r.exit_code, 1) << path;
    EXPECT_TRUE(Contains(r.out, path + ": " + message)) << r.out;
  }
  // video sizes out of range are refused at once, before anything runs
  for (const char* size : {"--width 1000000000", "--width 100000", "--height 8", "--fps 2147483647", "--fps 0"}) {
    r = Flotilla("run " + Shipped(kPaper) + " --out " + dir + "/v --video --duration 0.1 " + size);
    EXPECT_NE(r.exit_code, 0) << size;
    EXPECT_TRUE(Contains(r.out, "is outside")) << size << r.out;
    EXPECT_FALSE(Contains(r.out, "bad_alloc")) << r.out;
    EXPECT_FALSE(fs::exists(dir + "/v/trajectory.csv"));
  }
  // divergence that MuJoCo detects names the vessel, not an internal actuator index
  for (const char* engine : {"vessels", "single"}) {
    r = Flotilla("run " + Shipped(kPaper) + " --out " + dir + "/d --gamma 1e15 --duration 0.1 --engine " + engine);
    EXPECT_EQ(r.exit_code, 3) << r.out;
    EXPECT_TRUE(Contains(r.out, "diverged at t = ") && Contains(r.out, "vessel 'usv3'")) << engine << r.out;
    EXPECT_FALSE(Contains(r.out, "ACTUATOR")) << r.out;
  }
}

TEST(Messages, UnreadableSceneSaysPermissionDenied) {
  if (geteuid() == 0) GTEST_SKIP() << "root reads any file";
  const std::string path = testing::WriteTempXml(testing::ShippedSceneWith(kPaper, "<mujoco", "<mujoco"));
  fs::permissions(path, fs::perms::none);
  const Result r = Flotilla("check " + path);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.out, "Permission denied")) << r.out;
}

TEST(Messages, KeysOfFlotillasAreCheckedNotIgnored) {
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"<numeric name=\"flotilla/duration\" data=\"40\"/>", "<numeric name=\"flotilla/durration\" data=\"1\"/>",
       "custom numeric 'flotilla/durration': is not a key of Flotilla's (did you mean 'flotilla/duration'?)"},
      {"<numeric name=\"usv3/w_u\"", "<numeric name=\"usv9/w_u\"", "custom numeric 'usv9/w_u': 'usv9' is not a vessel"},
      {"<numeric name=\"usv3/w_u\"", "<numeric name=\"usv3/w_x\"", "custom numeric 'usv3/w_x': is not a vessel key"},
      {"<text name=\"flotilla/law\" data=\"velocity\"/>", "<numeric name=\"flotilla/law\" data=\"1\"/>",
       "custom numeric 'flotilla/law': must be a <text>"},
      {"<numeric name=\"flotilla/v0\" data=\"0.4 0.1\"/>", "<text name=\"flotilla/v0\" data=\"0.4 0.1\"/>",
       "custom text 'flotilla/v0': must be a <numeric>"},
      {"<tuple name=\"flotilla/triangle/243\">", "<tuple name=\"flotilla/trianglefoo\">",
       "custom tuple 'flotilla/trianglefoo': is not a key of Flotilla's"},
      {"<numeric name=\"usv3/w_u\"", "<numeric name=\"flotilla/shape/usv3\" data=\"0 10\"/><numeric name=\"usv3/w_u\"",
       "custom numeric 'flotilla/shape/usv3': is not used"},
      {"data=\"50  30 2 0  30 10 0\"", "data=\"50  30 1e300 1e300  30 10 0\"", "out of range (|value| <= 1e+15)"},
      {"data=\"3 1.5 0.15 2\"/>\n    <numeric name=\"flotilla/no", "data=\"-1e-300 1.5 0.15 2\"/>\n    <numeric name=\"flotilla/no",
       "k = -1e-300 must be > 0"},
      // a gain that the first step survives and the first second does not
      {"data=\"3 1.5 0.15 2\"/>\n    <numeric name=\"flotilla/no", "data=\"3e3 1.5 0.15 2\"/>\n    <numeric name=\"flotilla/no",
       "the run diverges at its start"},
      {"<numeric name=\"flotilla/duration\" data=\"40\"/>", "<numeric name=\"flotilla/duration\" data=\"40.0005\"/>",
       "is not a whole number of time steps"}};
  ExpectCheckRefuses(cases);
}

TEST(Messages, EngineModelsWhatTheSceneSaysOrRefusesIt) {
  const std::string usv3 = "<body name=\"usv3\" pos=\"-3 12 0\" euler=\"0 0 -30\" childclass=\"paper_usv\">\n      "
                           "<joint class=\"vessel_x\"/>";
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {usv3, usv3.substr(0, usv3.size() - 2) + " damping=\"500\"/>", "damping = 500 is not modelled"},
      {"<motor name=\"usv3/F\" site=\"usv3\" class=\"vessel_surge_force\"/>",
       "<motor name=\"usv3/F\" site=\"usv3\" class=\"vessel_surge_force\" ctrllimited=\"true\" ctrlrange=\"-10 10\"/>",
       "actuator 'usv3/F': ctrlrange/forcerange are not modelled"},
      {"<motor name=\"usv3/T\" site=\"usv3\" class=\"vessel_yaw_moment\"/>", "", "actuator 'usv3/T': missing"},
      {"<geom name=\"sea\"", "<body name=\"buoy\" pos=\"50 50 0\"><freejoint/><geom size=\"1\"/></body><geom name=\"sea\"",
       "body 'buoy' is not a vessel"},
      // the single model would run without hydrodynamics or thrust, the vessel models with them
      {"<worldbody>", "<option><flag passive=\"disable\"/></option><worldbody>", "option flag passive: is \"disable\""},
      {"<worldbody>", "<option><flag actuation=\"disable\"/></option><worldbody>", "option flag actuation: is \"disable\""}};
  for (const auto& [from, to, message] : cases) {
    for (const char* command : {"check ", "run --out /tmp/flotilla_never_run --duration 0.1 --engine single ",
                                "run --out /tmp/flotilla_never_run --duration 0.1 --engine vessels "}) {
      const Result r = Flotilla(command + PaperWith(from, to));
      EXPECT_EQ(r.exit_code, 1) << command << to << r.out;
      EXPECT_TRUE(Contains(r.out, message)) << message << ": " << r.out;
    }
  }
}

TEST(Messages, IncludesThatAreNotFilesAreRefusedWithoutBlocking) {
  const std::string dir = TempDir("include_fifo");
  fs::create_directories(dir);
  ASSERT_EQ(mkfifo((dir + "/fifo.xml").c_str(), 0644), 0);
  { std::ofstream(dir + "/scene.xml") << "<mujoco><include file=\"fifo.xml\"/></mujoco>"; }
  { std::ofstream(dir + "/zero.xml") << "<mujoco><include file=\"/dev/zero\"/></mujoco>"; }
  const Result r = testing::RunShell("timeout 20 " + std::string(FLOTILLA_BINARY) + " check " + dir + "/scene.xml");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "include 'fifo.xml' (opened as '" + dir + "/fifo.xml'): is not a regular file")) << r.out;
  // MuJoCo 2.2.2 opens an include's path under the scene's directory even when it starts with
  // '/': that one is missing, and MuJoCo says so (round 2 of the hostile issue: not /dev/zero)
  const Result zero = testing::RunShell("timeout 20 " + std::string(FLOTILLA_BINARY) + " check " + dir + "/zero.xml");
  EXPECT_EQ(zero.exit_code, 1) << zero.out;
  EXPECT_TRUE(Contains(zero.out, "not a loadable MJCF model")) << zero.out;
}

TEST(Messages, OutputDirectoryThatIsAFileOrDanglingLinkSaysSo) {
  const std::string dir = TempDir("out_kinds");
  fs::create_directories(dir);
  { std::ofstream(dir + "/file") << "x"; }
  fs::create_symlink(dir + "/nowhere", dir + "/dangling");
  Result r = Flotilla("run " + Shipped(kPaper) + " --out " + dir + "/file --duration 0.1");
  EXPECT_TRUE(Contains(r.out, "is a regular file, not a directory")) << r.out;
  r = Flotilla("run " + Shipped(kPaper) + " --out " + dir + "/dangling --duration 0.1");
  EXPECT_TRUE(Contains(r.out, "dangling")) << r.out;
  EXPECT_FALSE(fs::exists(dir + "/nowhere"));
}

TEST(Steps, EverySampleHasItsOwnTimeAndAShortVideoHasAFrame) {
  const std::string out = TempDir("fine_time");
  Result r = Flotilla("run " + Shipped(kPaper) + " --out " + out + " --dt 1e-7 --duration 1e-6 --sample-period 1e-7 --no-plots");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream in(out + "/trajectory.csv");
  std::set<std::string> times;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) times.insert(line.substr(0, line.find(',')));
  EXPECT_EQ(times.size(), 11u);
  r = Flotilla("run " + Shipped(kPaper) + " --out " + out + " --video --duration 0.001 --no-plots");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(Contains(r.out, "(1 frames)")) << r.out;
  // a duration that is not a whole number of steps is refused, not silently lengthened
  r = Flotilla("run " + Shipped(kPaper) + " --out " + out + " --dt 0.4 --duration 1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, "not a whole number of time steps")) << r.out;
}

TEST(Steps, CheckAcceptsWhatRunAcceptsWithACoarseTimestep) {
  const std::string include = "<include file=\"../models/paper_usv.xml\"/>";
  const std::string scene = PaperWith(include, include + "<option timestep=\"0.02\"/>");
  const Result check = Flotilla("check " + scene);
  EXPECT_EQ(check.exit_code, 0) << check.out;
  const Result run = Flotilla("run " + scene + " --out " + TempDir("coarse") + " --duration 1 --no-plots");
  EXPECT_EQ(run.exit_code, 0) << run.out;
}

//---------------------------------------------------------------------------------------------
// 12. one run per output directory, never mixed with an earlier run's files

TEST(OutputDirectory, ADivergedRunLeavesNoEarlierVideoOrPlots) {
  const std::string out = TempDir("stale");
  ASSERT_EQ(Flotilla("run " + Shipped(kPaper) + " --out " + out + " --duration 0.2 --video").exit_code, 0);
  { std::ofstream(out + "/.trajectory.csv.AbCdEf.flotilla-tmp") << "as if killed"; }
  { std::ofstream(out + "/notes.txt") << "the user's"; }
  const Result r = Flotilla("run " + Shipped(kPaper) + " --out " + out + " --dt 1");
  EXPECT_EQ(r.exit_code, 3) << r.out;  // diverged
  for (const char* name : {"video.mp4", "errors.png", "trajectories.png", "summary.json"}) {
    EXPECT_FALSE(fs::exists(out + "/" + name)) << name;
  }
  ExpectWholeCsv(out + "/trajectory.csv", 4);
  EXPECT_TRUE(Leftovers(out).empty());
  EXPECT_EQ(Read(out + "/notes.txt"), "the user's");
}

TEST(OutputDirectory, FilesTheRunDoesNotWriteAreLeftAloneAndTheSceneIsNeverReplaced) {
  const std::string out = TempDir("not_ours");
  fs::create_directories(out);
  { std::ofstream(out + "/video.mp4") << "the user's own"; }
  const Result r = Flotilla("run " + Shipped(kPaper) + " --out " + out + " --duration 0.1 --no-plots");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(Read(out + "/video.mp4"), "the user's own");
  // a bad encoder or preset is refused before the directory is touched
  for (const char* option : {"--encoder bogus", "--preset bogus", "--encoder mpeg4"}) {
    const Result bad = Flotilla("run " + Shipped(kPaper) + " --out " + out + " --duration 0.1 --video " + option);
    EXPECT_EQ(bad.exit_code, 1) << option << bad.out;
    EXPECT_TRUE(fs::exists(out + "/summary.json")) << option;
  }
  // the scene as one of the outputs (in a scenes folder, so that its includes resolve)
  const std::string scenes = fs::path(PaperWith("usv3", "usv3")).parent_path().string();
  fs::copy_file(Shipped(kPaper), scenes + "/summary.json", fs::copy_options::overwrite_existing);
  const Result self = Flotilla("run " + scenes + "/summary.json --out " + scenes + " --duration 0.1 --no-plots");
  EXPECT_EQ(self.exit_code, 1) << self.out;
  EXPECT_TRUE(Contains(self.out, "is the output")) << self.out;
  EXPECT_TRUE(Contains(Read(scenes + "/summary.json"), "<mujoco")) << "the scene was replaced";
}

TEST(Stdout, AFullOrClosedStandardOutputIsAFailure) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "this machine has no /dev/full";
  for (const std::string& command : {"check --json " + Shipped(kPaper), "compare --duration 0.1 " + Shipped(kPaper)}) {
    const Result r = testing::RunShell("bash -c '" + std::string(FLOTILLA_BINARY) + " " + command + " > /dev/full'");
    EXPECT_EQ(r.exit_code, 1) << command << r.out;
    EXPECT_TRUE(Contains(r.out, "writing to standard output failed")) << r.out;
  }
  // a closed pipe: no SIGPIPE death before the outputs are committed
  const std::string out = TempDir("pipe");
  const Result r = testing::RunShell("bash -c 'set -o pipefail; " + std::string(FLOTILLA_BINARY) + " run " +
                                     Shipped("lattice_twelve.xml") + " --out " + out +
                                     " --duration 0.1 --no-plots | true; echo code=$?'");
  EXPECT_FALSE(Contains(r.out, "code=141")) << r.out;
  EXPECT_TRUE(fs::exists(out + "/summary.json")) << r.out;
}

TEST(Signals, IgnoredSignalsStayIgnored) {
  const std::string out = TempDir("nohup");
  const std::string script = "trap \"\" HUP; " + std::string(FLOTILLA_BINARY) + " run " + Shipped(kPaper) + " --out " + out +
                             " --duration 2 --no-plots > /dev/null 2>&1 & pid=$!; sleep 0.3; kill -HUP $pid; wait $pid; "
                             "echo code=$?";
  const Result r = testing::RunShell("bash -c 'set -m; " + script + "'");
  EXPECT_TRUE(Contains(r.out, "code=0")) << r.out;
  EXPECT_TRUE(fs::exists(out + "/summary.json"));
}

TEST(OutputDirectory, ASecondRunIntoTheSameDirectoryIsRefused) {
  const std::string out = TempDir("locked");
  const std::string script = std::string(FLOTILLA_BINARY) + " run " + Shipped("lattice_twelve.xml") + " --out " + out +
                             " --duration 600 > /dev/null 2>&1 & pid=$!; "
                             "for i in $(seq 200); do ls " + out + "/.trajectory.csv.*.flotilla-tmp > /dev/null 2>&1 && break; sleep 0.05; done; " +
                             FLOTILLA_BINARY + " run " + Shipped(kPaper) + " --out " + out + " --duration 0.1; echo \"second=$?\"; "
                             "kill -TERM $pid; wait $pid; echo \"first=$?\"";
  const Result r = testing::RunShell("bash -c 'set -m; " + script + "'");
  EXPECT_TRUE(Contains(r.out, "is in use by another flotilla run")) << r.out;
  EXPECT_TRUE(Contains(r.out, "second=1")) << r.out;
  EXPECT_TRUE(Contains(r.out, "first=143")) << r.out;
  ExpectWholeCsv(out + "/trajectory.csv", 12);
  EXPECT_TRUE(Leftovers(out).empty());
}

//---------------------------------------------------------------------------------------------
// 5. SIGINT, SIGTERM and SIGHUP end a run the same way, whenever they come

TEST(Signals, TermAndHupDuringTheSimulationLeaveWholeSamples) {
  for (const auto& [signal, code] : {std::pair<std::string, int>{"TERM", 143}, {"HUP", 129}, {"INT", 130}}) {
    const std::string out = TempDir("signal_" + signal);
    const std::string script = std::string(FLOTILLA_BINARY) + " run " + Shipped("lattice_twelve.xml") + " --out " + out +
                               " --video --duration 600 > /dev/null 2>&1 & pid=$!; "
                               "for i in $(seq 400); do f=$(ls " + out + "/.trajectory.csv.*.flotilla-tmp 2>/dev/null); "
                               "[ -n \"$f\" ] && [ $(wc -l < $f) -gt 100 ] && break; sleep 0.05; done; "
                               "kill -" + signal + " $pid; wait $pid; echo \"code=$?\"";
    const Result r = testing::RunShell("bash -c 'set -m; " + script + "'");
    EXPECT_TRUE(Contains(r.out, "code=" + std::to_string(code))) << signal << r.out;
    ExpectWholeCsv(out + "/trajectory.csv", 12);
    EXPECT_FALSE(fs::exists(out + "/summary.json"));
    EXPECT_FALSE(fs::exists(out + "/video.mp4"));
    EXPECT_TRUE(Leftovers(out).empty()) << Leftovers(out)[0];
  }
}

TEST(Signals, ASignalAfterTheSimulationWritesNoVideoPlotsOrSummary) {
  for (const auto& [signal, code] : {std::pair<std::string, int>{"INT", 130}, {"TERM", 143}, {"HUP", 129}}) {
    const std::string out = TempDir("late_" + signal);
    const Result r = Flotilla("run " + Shipped(kPaper) + " --out " + out + " --video --duration 0.5 --test-raise-after-simulation " +
                              signal);
    EXPECT_EQ(r.exit_code, code) << r.out;
    EXPECT_TRUE(Contains(r.out, "interrupted by SIG" + signal + " after the simulation")) << r.out;
    ExpectWholeCsv(out + "/trajectory.csv", 4 * 51);
    for (const char* name : {"summary.json", "video.mp4", "errors.png", "trajectories.png"}) {
      EXPECT_FALSE(fs::exists(out + "/" + name)) << name;
    }
    EXPECT_TRUE(Leftovers(out).empty());
  }
}

//---------------------------------------------------------------------------------------------
// 13. check says which guarantees do not hold; --strict makes that an exit code

TEST(CheckStrict, FailingGuaranteesAreListedAndStrictExitsTwo) {
  Result r = Flotilla("check --strict " + Shipped(kPaper));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(Contains(r.out, "hold for every agent")) << r.out;
  const std::string weak = PaperWith("data=\"3 1.5 0.15 2\"/>\n    <numeric name=\"flotilla/no",
                                     "data=\"3 1.5 0.15 0.1\"/>\n    <numeric name=\"flotilla/no");
  r = Flotilla("check " + weak);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(Contains(r.out, "do NOT hold") && Contains(r.out, "Theorem 1 (law velocity) for usv3")) << r.out;
  r = Flotilla("check --strict " + weak);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  r = Flotilla("check --json " + weak);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["guarantees"]["all_hold"].get<bool>());
  EXPECT_EQ(j["guarantees"]["not_holding"].size(), 2u);  // usv3 and usv4
}

//---------------------------------------------------------------------------------------------
// 4. a full disk: an error naming the file, a non-zero exit, nothing incomplete under a final name

class FullDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    if (geteuid() != 0) GTEST_SKIP() << "mounting a small tmpfs needs root";
    dir_ = TempDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    if (mount("tmpfs", dir_.c_str(), "tmpfs", 0, "size=1m") != 0) GTEST_SKIP() << "cannot mount a tmpfs here";
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) umount2(dir_.c_str(), MNT_DETACH);
  }
  // leaves `pages` free 4 KiB pages on the tmpfs
  void Fill(long pages) {
    struct statvfs s;
    ASSERT_EQ(statvfs(dir_.c_str(), &s), 0);
    const long free_pages = static_cast<long>(s.f_bavail * s.f_frsize / 4096);
    ASSERT_GE(free_pages, pages);
    std::ofstream(dir_ + "/filler", std::ios::binary) << std::string(static_cast<size_t>(free_pages - pages) * 4096, 'x');
  }
  void ExpectNothingIncomplete(const std::string& out) {
    for (const char* name : {"trajectory.csv", "summary.json", "video.mp4", "errors.png", "trajectories.png"}) {
      EXPECT_FALSE(fs::exists(out + "/" + name)) << name;
    }
    EXPECT_TRUE(Leftovers(out).empty());
  }
  std::string dir_;
  bool mounted_ = false;
};

TEST_F(FullDisk, CsvThatDoesNotFitFailsNamingIt) {
  const std::string out = dir_ + "/out";
  const Result r = Flotilla("run " + Shipped(kPaper) + " --out " + out + " --duration 40");
  EXPECT_EQ(r.exit_code, 1) << r.out;  // failed, not diverged (3)
  EXPECT_TRUE(Contains(r.out, out + "/trajectory.csv") && Contains(r.out, "No space left on device")) << r.out;
  EXPECT_TRUE(Contains(r.out, "failed at t = ") && !Contains(r.out, "diverged")) << r.out;
  EXPECT_FALSE(Contains(r.out, "wrote")) << r.out;
  ExpectNothingIncomplete(out);
}

TEST_F(FullDisk, PlotsOrSummaryThatDoNotFitFailAndNoFileAppears) {
  // the CSV of 0.5 s fits; then the plots (or, without plots, the replay page; without both, the summary) do not
  const std::string scratch = TempDir("csv_size");
  ASSERT_EQ(Flotilla("run " + Shipped(kPaper) + " --out " + scratch + " --duration 0.5 --no-plots").exit_code, 0);
  const long csv_pages = static_cast<long>((fs::file_size(scratch + "/trajectory.csv") + 4095) / 4096);
  const std::map<std::string, std::string> fails = {{"", ".png"}, {"--no-plots", "replay.html"}, {"--no-plots --no-replay", "summary.json"}};
  for (const auto& [given, file] : fails) {
    const char* options = given.c_str();
    fs::remove_all(dir_ + "/out");
    fs::remove(dir_ + "/filler");
    Fill(csv_pages + 1);  // and a page for the lock file's claim
    const std::string out = dir_ + "/out";
    const Result r = Flotilla("run " + Shipped(kPaper) + " --out " + out + " --duration 0.5 " + options);
    EXPECT_EQ(r.exit_code, 1) << options << r.out;
    EXPECT_TRUE(Contains(r.out, "No space left on device")) << r.out;
    EXPECT_TRUE(Contains(r.out, file)) << options << ": " << r.out;
    ExpectNothingIncomplete(out);
  }
}

TEST_F(FullDisk, AVideoRunThatDoesNotFitLeavesNothing) {
  const std::string scratch = TempDir("csv_size_video");
  ASSERT_EQ(Flotilla("run " + Shipped(kPaper) + " --out " + scratch + " --duration 2 --no-plots").exit_code, 0);
  const long csv_pages = static_cast<long>((fs::file_size(scratch + "/trajectory.csv") + 4095) / 4096);
  Fill(csv_pages + 3);
  const std::string out = dir_ + "/out";
  const Result r = Flotilla("run " + Shipped(kPaper) + " --out " + out + " --duration 2 --no-plots --video");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  // the video or the CSV (buffered, so written last) finds the disk full: either way, nothing appears
  EXPECT_TRUE(Contains(r.out, "No space left on device")) << r.out;
  ExpectNothingIncomplete(out);
}

TEST_F(FullDisk, GenerateThatDoesNotFitLeavesNothing) {
  Fill(4);
  const Result r = Flotilla("generate --vessels 2000 --shape lattice --out " + dir_ + "/big.xml");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, dir_ + "/big.xml") && Contains(r.out, "No space left on device")) << r.out;
  EXPECT_FALSE(fs::exists(dir_ + "/big.xml"));
  EXPECT_TRUE(Leftovers(dir_).empty());
}

// Issue 25, 8: a saved run's CSV that does not fit ends the study (as a journal error does):
// no row is recorded for that run, so that resuming with space runs it again.
TEST_F(FullDisk, AStudysSavedCsvThatDoesNotFitStopsTheStudyAndIsRunAgain) {
  const std::string studies = TempDir("full_disk_study");
  fs::create_directories(studies);
  const std::string study = studies + "/study.json";
  std::ofstream(study) << "{\"scene\": \"" << Shipped(kPaper) << "\", \"duration\": 40, "
                       << "\"grid\": [{\"parameter\": \"gamma\", \"values\": [1, 2]}], \"save\": {\"csv\": [0]}}";
  const std::string out = dir_ + "/study";
  Result r = Flotilla("sweep " + study + " --out " + out + " --no-plots");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, out + "/runs/0/trajectory.csv") && Contains(r.out, "No space left on device")) << r.out;
  const std::string journal = Read(out + "/results.journal");
  EXPECT_EQ(std::count(journal.begin(), journal.end(), '\n'), 1) << "only the header: " << journal;
  EXPECT_FALSE(fs::exists(out + "/runs/0/trajectory.csv"));
  EXPECT_TRUE(Leftovers(out + "/runs/0").empty());
  // with room again, the resumed study runs it
  fs::remove_all(out + "/runs");
  umount2(dir_.c_str(), MNT_DETACH);
  mounted_ = false;
  fs::create_directories(out);
  r = Flotilla("sweep " + study + " --out " + out + " --no-plots");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(Contains(r.out, "0 done before, 2 now")) << r.out;
  ExpectWholeCsv(out + "/runs/0/trajectory.csv", 4000);
}

// Issue 25, 11: a video that does not fit names its file.
TEST_F(FullDisk, AVideoThatDoesNotFitNamesItsFile) {
  Fill(40);
  const std::string out = dir_ + "/video";
  const Result r = Flotilla("run " + Shipped(kPaper) + " --out " + out + " --duration 20 --no-plots --video --sample-period 1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.out, out + "/video.mp4") && Contains(r.out, "No space left on device")) << r.out;
  ExpectNothingIncomplete(out);
}

}  // namespace
}  // namespace flotilla
