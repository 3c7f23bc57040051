// Studies: validation before any run, determinism over threads and processes, resuming after
// SIGKILL, failures recorded, rows equal to single runs; scene values in place of the file's.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "engine_comparison.h"
#include "flotilla/study.h"
#include "test_support.h"

namespace flotilla {
namespace {

std::string Paper() { return testing::SourceDir() + "/scenes/paper_four_usv.xml"; }

// Built with MPI (scripts/setup installs OpenMPI), mpirun must be there: its absence fails, not skips.
bool MpiAvailable() {
#ifdef FLOTILLA_TEST_MPI
  EXPECT_EQ(std::system("command -v mpirun > /dev/null 2>&1"), 0) << "built with MPI, but no mpirun (openmpi-bin)";
  return true;
#else
  return false;
#endif
}

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("flotilla_study_" + std::to_string(getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  return dir.string();
}

std::string WriteStudy(const std::string& name, const std::string& json) {
  std::filesystem::create_directories(TempDir("studies"));
  const std::string path = std::filesystem::temp_directory_path() / ("flotilla_study_" + std::to_string(getpid()) + "_studies");
  const std::string file = path + "/" + name + ".json";
  std::ofstream(file) << json;
  return file;
}

testing::ShellResult Flotilla(const std::string& arguments) {
  return testing::RunShell(std::string(FLOTILLA_BINARY) + " " + arguments);
}

// a small study: 2 x 4 runs of 1 s, random follower starts and a grid over γ
std::string SmallStudy(const std::string& extra = "") {
  return "{\"scene\": \"" + Paper() + "\", \"seed\": 11, \"duration\": 1, " + extra +
         "\"grid\": [{\"parameter\": \"gamma\", \"values\": [1, 3]}], \"samples\": 4, "
         "\"random\": [{\"parameter\": \"usv3/initial_offset\", \"distribution\": \"uniform\", \"low\": [-2, -2, -30], "
         "\"high\": [2, 2, 30]}, {\"parameter\": \"gain/k_P\", \"distribution\": \"log-uniform\", \"low\": 0.5, \"high\": 2}]}";
}

std::string StudyError(const std::string& json) {
  try {
    Study::Load(WriteStudy("bad", json));
  } catch (const flotilla::StudyError& e) {
    return e.what();
  }
  return "loaded";
}

TEST(Study, BadStudiesFailBeforeAnyRunNamingTheEntry) {
  const std::string scene = "\"scene\": \"" + Paper() + "\"";
  std::string e = StudyError("{" + scene + ", \"grid\": [{\"parameter\": \"flotilla/curent\", \"values\": [[0.1, 90]]}]}");
  EXPECT_NE(e.find("grid[0] (flotilla/curent) = 0.1 90: "), std::string::npos) << e;
  EXPECT_NE(e.find("is not a key of Flotilla's (did you mean 'flotilla/current'?)"), std::string::npos) << e;
  e = StudyError("{" + scene + ", \"grid\": [{\"parameter\": \"speed\", \"values\": [1]}]}");
  EXPECT_NE(e.find("grid[0]: unknown parameter 'speed'"), std::string::npos) << e;
  e = StudyError("{" + scene + ", \"grid\": [{\"parameter\": \"gamma\", \"values\": [\"big\"]}]}");
  EXPECT_NE(e.find("grid[0] (gamma): a number is needed, got \"big\""), std::string::npos) << e;
  e = StudyError("{" + scene + ", \"grid\": [{\"parameter\": \"law\", \"values\": [3]}]}");
  EXPECT_NE(e.find("grid[0] (law): a law's name is a string, got 3"), std::string::npos) << e;
  e = StudyError("{" + scene + ", \"grid\": [{\"parameter\": \"gamma\", \"values\": []}]}");
  EXPECT_NE(e.find("grid[0] (gamma): \"values\" must be a non-empty array"), std::string::npos) << e;
  e = StudyError("{" + scene + ", \"grid\": []}");
  EXPECT_NE(e.find("'grid': a non-empty array"), std::string::npos) << e;
  e = StudyError("{" + scene + ", \"samples\": -3, \"random\": [{\"parameter\": \"gamma\", \"distribution\": \"uniform\", "
                 "\"low\": 0, \"high\": 1}]}");
  EXPECT_NE(e.find("'samples': the number of Monte-Carlo samples per grid point, an integer 1 ... 1e8; got -3"),
            std::string::npos) << e;
  e = StudyError("{\"scene\": \"/nonexistent/scene.xml\"}");
  EXPECT_NE(e.find("'scene': /nonexistent/scene.xml: no such scene file"), std::string::npos) << e;
  e = StudyError("{" + scene + ", \"grid\": [{\"parameter\": \"flotilla/waves\", \"values\": [[-1, 4, 3.3, 0]]}]}");
  EXPECT_NE(e.find("grid[0] (flotilla/waves) = -1 4 3.3 0: "), std::string::npos) << e;
  e = StudyError("{" + scene + ", \"random\": [{\"parameter\": \"gamma\", \"distribution\": \"beta\"}], \"samples\": 2}");
  EXPECT_NE(e.find("random[0] (gamma): unknown distribution 'beta'"), std::string::npos) << e;
  e = StudyError("{" + scene + ", \"random\": [{\"parameter\": \"usv3/initial_offset\", \"distribution\": \"uniform\", "
                 "\"low\": [0, 0], \"high\": [1, 1, 1]}], \"samples\": 2}");
  EXPECT_NE(e.find("\"low\" and \"high\" need as many numbers"), std::string::npos) << e;
  e = StudyError("{" + scene + ", \"metrics\": [\"speed\"]}");
  EXPECT_NE(e.find("'metrics': \"speed\" is not a metric"), std::string::npos) << e;
  e = StudyError("{" + scene + ", \"gird\": []}");
  EXPECT_NE(e.find("unknown entry 'gird'"), std::string::npos) << e;
  e = StudyError("{" + scene + ", \"save\": {\"csv\": [5]}}");
  EXPECT_NE(e.find("'save': \"csv\": 5 is not a run index (0 ... 0)"), std::string::npos) << e;
  e = StudyError("not json");
  EXPECT_NE(e.find("not JSON"), std::string::npos) << e;
  // and the command line makes no directory for a bad study
  const std::string out = TempDir("bad_out");
  const testing::ShellResult r = Flotilla("sweep " + WriteStudy("bad2", "{" + scene + ", \"samples\": 0}") + " --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(Study, ARunsDrawsDependOnlyOnTheSeedAndTheIndex) {
  const Study a = Study::Load(WriteStudy("a", SmallStudy()));
  const Study b = Study::Load(WriteStudy("b", SmallStudy()));
  ASSERT_EQ(a.run_count(), 8);
  for (long i : {7L, 0L, 3L}) {
    const StudyRun x = a.Run(i), y = b.Run(i);
    ASSERT_EQ(x.values.size(), 3u);
    for (size_t p = 0; p < 3; ++p) EXPECT_EQ(x.values[p].numbers, y.values[p].numbers);
    EXPECT_EQ(x.values[0].numbers[0], i < 4 ? 1 : 3);  // the grid: 4 samples per point
    EXPECT_GE(x.values[2].numbers[0], 0.5);
    EXPECT_LE(x.values[2].numbers[0], 2);
  }
  EXPECT_NE(a.Run(0).values[1].numbers, a.Run(1).values[1].numbers);
  const Study c = Study::Load(WriteStudy("c", SmallStudy("\"comment\": \"the same draws\", ")));
  EXPECT_EQ(c.Run(5).values[1].numbers, a.Run(5).values[1].numbers);  // a comment changes no draw
}

// results.csv of a sweep, and the command's output
std::string Sweep(const std::string& study, const std::string& out, const std::string& options, std::string* log = nullptr) {
  const testing::ShellResult r = Flotilla("sweep " + study + " --out " + out + " --no-plots " + options);
  if (log) *log = r.out;
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return Read(out + "/results.csv");
}

TEST(Study, TheTableIsTheSameOnOneAndTwoThreadsAndTwoProcesses) {
  const std::string study = WriteStudy("threads", SmallStudy());
  const std::string one = Sweep(study, TempDir("one"), "--threads 1");
  const std::string two = Sweep(study, TempDir("two"), "--threads 2");
  EXPECT_EQ(std::count(one.begin(), one.end(), '\n'), 9);
  EXPECT_EQ(one, two);
  if (MpiAvailable()) {
    const std::string out = TempDir("mpi");
    const std::string mpi = testing::RunShell("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -n 2 --oversubscribe " +
                                              std::string(FLOTILLA_BINARY) + " sweep " + study + " --out " + out +
                                              " --no-plots").out;
    EXPECT_NE(mpi.find("on 2 process(es)"), std::string::npos) << mpi;
    EXPECT_EQ(Read(out + "/results.csv"), one);
  }
}

TEST(Study, AStudySplitInPartsAndMergedIsTheWholeStudy) {
  const std::string study = WriteStudy("split", SmallStudy());
  const std::string whole = Sweep(study, TempDir("whole"), "--threads 2");
  std::string log;
  const std::string a = TempDir("part_a"), b = TempDir("part_b"), merged = TempDir("merged");
  Sweep(study, a, "--runs 0:3", &log);
  EXPECT_NE(log.find("3 of the study's 8 runs are in"), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(a + "/results.csv"));
  Sweep(study, b, "--runs 3:8 --threads 2", &log);
  EXPECT_EQ(Sweep(study, merged, "--merge " + a + " --merge " + b, &log), whole);
  EXPECT_NE(log.find("8 done before, 0 now"), std::string::npos) << log;
  testing::ShellResult r = Flotilla("sweep " + study + " --out " + TempDir("bad_runs") + " --runs 5:2 --no-plots");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("--runs '5:2' is not FIRST:END with 0 <= FIRST < END <= 8"), std::string::npos) << r.out;
  r = Flotilla("sweep " + WriteStudy("other", SmallStudy("\"seed\": 12, ")) + " --out " + TempDir("other") +
               " --merge " + a + " --no-plots");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("holds the results of another study"), std::string::npos) << r.out;
}

TEST(Study, AStudyKilledMidwayAndResumedHasEveryRunOnce) {
  // 12 runs of 3 s: killed after a few, resumed
  const std::string study = WriteStudy("killed", "{\"scene\": \"" + Paper() + "\", \"duration\": 3, \"samples\": 12, "
                                        "\"random\": [{\"parameter\": \"usv4/initial_offset\", \"distribution\": \"normal\", "
                                        "\"mean\": [0, 0, 0], \"std\": [1, 1, 10]}]}");
  const std::string out = TempDir("killed");
  const pid_t child = fork();
  if (child == 0) {
    execl(FLOTILLA_BINARY, FLOTILLA_BINARY, "sweep", study.c_str(), "--out", out.c_str(), "--no-plots", nullptr);
    _exit(127);
  }
  // until a few rows are in the journal
  for (int k = 0; k < 600; ++k) {
    const std::string journal = Read(out + "/results.journal");
    if (std::count(journal.begin(), journal.end(), '\n') >= 4) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  const std::string partial = Read(out + "/results.journal");
  const long before = std::count(partial.begin(), partial.end(), '\n') - 1;
  EXPECT_GE(before, 3);
  EXPECT_LT(before, 12);
  EXPECT_FALSE(std::filesystem::exists(out + "/results.csv"));
  std::string log;
  const std::string resumed = Sweep(study, out, "--threads 2", &log);
  EXPECT_NE(log.find(std::to_string(before) + " done before, " + std::to_string(12 - before) + " now"), std::string::npos) << log;
  // every run once, and the same table as a study never killed
  std::set<long> seen;
  std::istringstream lines(resumed);
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) EXPECT_TRUE(seen.insert(std::stol(line)).second) << line;
  EXPECT_EQ(seen.size(), 12u);
  EXPECT_EQ(resumed, Sweep(study, TempDir("never_killed"), "--threads 2"));
  // run again: nothing to do, the same table
  EXPECT_EQ(Sweep(study, out, "", &log), resumed);
  EXPECT_NE(log.find("12 done before, 0 now"), std::string::npos) << log;
}

TEST(Study, AChangedStudyIsRefusedForItsDirectoryUnlessRestarted) {
  const std::string out = TempDir("changed");
  Sweep(WriteStudy("first", SmallStudy()), out, "");
  const std::string changed = WriteStudy("second", SmallStudy("\"converged_below\": 0.5, "));
  testing::ShellResult r = Flotilla("sweep " + changed + " --out " + out + " --no-plots");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("holds the results of another study"), std::string::npos) << r.out;
  r = Flotilla("sweep " + changed + " --out " + out + " --no-plots --restart");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("0 done before, 8 now"), std::string::npos) << r.out;
}

TEST(Study, RunsThatDivergeOrFailAreRecordedAndTheStudyGoesOn) {
  // k1 = 1e9 diverges; a negative disturbance scale drawn later fails at load; the rest complete
  // a seed whose first draw (tried at load) is >= 0 and some later ones < 0
  std::string study;
  int negative = 0;
  for (int seed = 1; seed < 100 && negative == 0; ++seed) {
    study = WriteStudy("failing", "{\"scene\": \"" + Paper() + "\", \"duration\": 1, \"seed\": " + std::to_string(seed) +
                       ", \"settings\": {\"law\": \"no-velocity\"}, "
                       "\"grid\": [{\"parameter\": \"gain/k1\", \"values\": [0.5, 1e9]}], \"samples\": 6, "
                       "\"random\": [{\"parameter\": \"flotilla/disturbance_scale\", \"distribution\": "
                       "\"uniform\", \"low\": -1, \"high\": 1}]}");
    try {
      const Study s = Study::Load(study);
      for (long i = 0; i < s.run_count(); ++i) negative += s.Run(i).values[1].numbers[0] < 0;
    } catch (const flotilla::StudyError& e) {
      EXPECT_NE(std::string(e.what()).find("random[0] (flotilla/disturbance_scale) = -"), std::string::npos) << e.what();
    }
  }
  ASSERT_GT(negative, 0);
  const std::string table = Sweep(study, TempDir("failing"), "--threads 2");
  std::map<std::string, int> outcomes;
  std::istringstream lines(table);
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    for (const char* o : {",completed,", ",diverged,", ",failed,"}) {
      if (line.find(o) != std::string::npos) ++outcomes[o];
    }
    if (line.find(",failed,") != std::string::npos) {
      EXPECT_NE(line.find("custom numeric 'flotilla/disturbance_scale'"), std::string::npos) << line;
    }
    if (line.find(",diverged,") != std::string::npos) {
      EXPECT_NE(line.find("diverged"), std::string::npos) << line;
    }
  }
  EXPECT_GT(outcomes[",completed,"], 0);
  EXPECT_GT(outcomes[",diverged,"], 0);
  EXPECT_EQ(outcomes[",failed,"], negative);
}

TEST(Study, ARowsMetricsAreThoseOfASingleRun) {
  const std::string study = WriteStudy("single", "{\"scene\": \"" + Paper() + "\", \"duration\": 2, "
                                       "\"grid\": [{\"parameter\": \"gamma\", \"values\": [0.5, 2]}, "
                                       "{\"parameter\": \"law\", \"values\": [\"velocity\", \"no-velocity\"]}]}");
  const std::string table = Sweep(study, TempDir("single"), "");
  std::istringstream lines(table);
  std::string header, row;
  std::getline(lines, header);
  for (int k = 0; k < 4 && std::getline(lines, row); ++k) {
    const std::string law = k % 2 ? "no-velocity" : "velocity", gamma = k < 2 ? "0.5" : "2";
    const std::string out = TempDir("single_run_" + std::to_string(k));
    const testing::ShellResult r =
        Flotilla("run " + Paper() + " --out " + out + " --no-plots --duration 2 --law " + law + " --gamma " + gamma);
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const nlohmann::json summary = nlohmann::json::parse(Read(out + "/summary.json"));
    double final_max = 0, effort = 0;
    for (const auto& a : summary["agents"]) {
      if (a["role"] == "follower") final_max = std::max(final_max, a["final_error"].get<double>());
    }
    effort = summary["fleet"]["effort"]["F2"].get<double>();
    std::vector<std::string> fields;
    std::istringstream cells(row), names(header);
    std::map<std::string, std::string> cell;
    for (std::string name, value; std::getline(names, name, ',') && std::getline(cells, value, ',');) cell[name] = value;
    EXPECT_EQ(cell["law"], law);
    EXPECT_EQ(std::stod(cell["final_error_max"]), final_max) << row;
    EXPECT_EQ(std::stod(cell["effort_F2"]), effort) << row;
    EXPECT_EQ(std::stod(cell["iae"]), summary["fleet"]["iae"].get<double>()) << row;
    EXPECT_EQ(std::stod(cell["closest_approach"]), summary["fleet"]["closest_approach"]["distance"].get<double>()) << row;
    EXPECT_EQ(std::stod(cell["closest_footprints"]), summary["safety"]["closest_approach"]["distance"].get<double>()) << row;
    EXPECT_EQ(std::stod(cell["collisions"]), summary["safety"]["collisions"].get<double>()) << row;
    EXPECT_EQ(std::stod(cell["deepest_penetration"]), summary["safety"]["deepest_penetration"].get<double>()) << row;
  }
}

TEST(Study, ValuesApplyAsTheyWouldInASingleRun) {
  // a law's gains in any order; each run's duration from its scene; fields with line breaks
  std::string log;
  const std::string table = Sweep(
      WriteStudy("order", "{\"scene\": \"" + Paper() + "\", \"settings\": {\"gain/k1\": 0.7, \"law\": \"no-velocity\"}, "
                 "\"grid\": [{\"parameter\": \"flotilla/duration\", \"values\": [0.5, 1]}, "
                 "{\"parameter\": \"flotilla/leaders\", \"values\": [\"usv1\\nusv2\", \"usv1 usv2\"]}], "
                 "\"metrics\": [\"final_error_max\"]}"),
      TempDir("order"), "", &log);
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 5) << table;
  EXPECT_NE(table.find("0,0.5,usv1 usv2,"), std::string::npos) << table;  // the line break, a space
  EXPECT_NE(table.find(",completed,0.5,"), std::string::npos) << table;
  EXPECT_NE(table.find(",completed,1,"), std::string::npos) << table;
  const std::string out = TempDir("order_run");
  const testing::ShellResult r = Flotilla("run " + Paper() + " --out " + out + " --no-plots --duration 1 --law no-velocity --gain k1=0.7");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json summary = nlohmann::json::parse(Read(out + "/summary.json"));
  double final_max = 0;
  for (const auto& a : summary["agents"]) {
    if (a["role"] == "follower") final_max = std::max(final_max, a["final_error"].get<double>());
  }
  std::istringstream lines(table);
  std::string line;
  std::getline(lines, line);
  std::getline(lines, line);
  std::getline(lines, line);
  std::getline(lines, line);  // run 2: duration 1, the first leaders text
  EXPECT_EQ(line.substr(0, 2), "2,") << line;
  EXPECT_EQ(std::stod(line.substr(line.find(",", line.find(",", 2) + 1) + 1)), final_max) << line;
  // a parameter the study sets itself is refused, not overridden
  EXPECT_NE(StudyError("{\"scene\": \"" + Paper() + "\", \"duration\": 2, \"grid\": [{\"parameter\": \"flotilla/duration\", "
                       "\"values\": [1]}]}").find("the study's \"duration\" is every run's"),
            std::string::npos);
  EXPECT_NE(StudyError("{\"scene\": \"" + Paper() + "\", \"vary_seed\": true, \"grid\": [{\"parameter\": \"seed\", "
                       "\"values\": [1]}]}").find("\"vary_seed\" gives each run its own seed"),
            std::string::npos);
  // with vary_seed, each row says its seed
  const std::string seeded = Sweep(WriteStudy("seeded", "{\"scene\": \"" + Paper() + "\", \"duration\": 0.2, \"vary_seed\": true, "
                                              "\"samples\": 2, \"metrics\": [\"iae\"]}"),
                                   TempDir("seeded"), "");
  EXPECT_EQ(seeded.substr(0, seeded.find('\n')), "index,seed,iae,outcome,end_time,reason");
}

TEST(Study, AnIncludedFileThatChangedMakesItAnotherStudy) {
  const std::string dir = TempDir("included");
  std::filesystem::create_directories(dir);
  std::filesystem::create_directory_symlink(testing::SourceDir() + "/models", dir + "/models");
  std::filesystem::create_directories(dir + "/scenes");
  std::string scene = Read(Paper());
  scene.replace(scene.find("</mujoco>"), 9, "<include file=\"extra.xml\"/></mujoco>");
  std::ofstream(dir + "/scenes/scene.xml") << scene;
  std::ofstream(dir + "/scenes/extra.xml") << "<mujoco><custom><numeric name=\"flotilla/sample_period\" data=\"0.01\"/></custom></mujoco>";
  const std::string study = WriteStudy("included", "{\"scene\": \"" + dir + "/scenes/scene.xml\", \"duration\": 0.2, \"samples\": 2}");
  const std::string out = TempDir("included_out");
  Sweep(study, out, "");
  std::ofstream(dir + "/scenes/extra.xml") << "<mujoco><custom><numeric name=\"flotilla/sample_period\" data=\"0.02\"/></custom></mujoco>";
  const testing::ShellResult r = Flotilla("sweep " + study + " --out " + out + " --no-plots");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("holds the results of another study"), std::string::npos) << r.out;
}

TEST(Study, AFailureOnRankZeroEndsEveryRank) {
  if (!MpiAvailable()) GTEST_SKIP() << "this build has no MPI (OpenMPI's development files were not found)";
  const std::string out = TempDir("mpi_fail");
  Sweep(WriteStudy("mpi_fail_a", SmallStudy()), out, "");
  const testing::ShellResult r = testing::RunShell(
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 timeout -s KILL 120 mpirun -n 2 --oversubscribe " +
      std::string(FLOTILLA_BINARY) + " sweep " + WriteStudy("mpi_fail_b", SmallStudy("\"seed\": 5, ")) + " --out " + out +
      " --no-plots");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.exit_code, 137) << "killed by the timeout: a rank waited forever";
  EXPECT_NE(r.out.find("holds the results of another study"), std::string::npos) << r.out;
}

TEST(Study, PlotsAreMadeForGridsAndMonteCarlo) {
  auto png = [](const std::string& path) { return Read(path).substr(0, 8) == "\x89PNG\r\n\x1a\n"; };
  const std::string out = TempDir("plots");
  const testing::ShellResult r = Flotilla("sweep " + WriteStudy("plots", SmallStudy("\"metrics\": [\"converged\", "
                                                                                   "\"final_error_max\"], \"save\": "
                                                                                   "{\"csv\": [2], \"video\": [5]}, ")) +
                                          " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  // the runs asked for, saved whole; no others
  const std::string saved = Read(out + "/runs/2/trajectory.csv");
  EXPECT_EQ(std::count(saved.begin(), saved.end(), '\n'), 1 + 101 * 4);
  EXPECT_EQ(Read(out + "/runs/5/video.mp4").substr(4, 4), "ftyp");
  EXPECT_FALSE(std::filesystem::exists(out + "/runs/0"));
  for (const char* name : {"final_error_max.png", "converged.png", "final_error_max_histogram.png", "convergence.png"}) {
    EXPECT_TRUE(png(out + "/plots/" + name)) << name;
  }
  const std::string two = TempDir("plots2");
  const testing::ShellResult heat = Flotilla(
      "sweep " + WriteStudy("plots2", "{\"scene\": \"" + Paper() + "\", \"duration\": 0.5, \"metrics\": [\"iae\"], "
                            "\"grid\": [{\"parameter\": \"gamma\", \"values\": [1, 2]}, {\"parameter\": \"law\", "
                            "\"values\": [\"velocity\", \"no-velocity\"]}]}") + " --out " + two);
  ASSERT_EQ(heat.exit_code, 0) << heat.out;
  EXPECT_TRUE(png(two + "/plots/iae.png"));
  for (const auto& entry : std::filesystem::directory_iterator(two + "/plots")) {
    EXPECT_NE(entry.path().filename().string()[0], '.') << "a temporary file left: " << entry.path();
  }
}

TEST(SceneValues, TakeThePlaceOfTheFilesAndAreCheckedAlike) {
  const Scene base = Scene::Load(Paper());
  CustomValues values;
  values["usv3/initial_offset"] = {false, {1.5, -2, 90}, ""};
  values["flotilla/disturbance_scale"] = {false, {2}, ""};
  values["flotilla/law"] = {true, {}, "no-velocity"};
  const Scene scene = Scene::Load(Paper(), values);
  EXPECT_EQ(scene.law(), "no-velocity");
  EXPECT_DOUBLE_EQ(scene.agents()[2].initial.x, base.agents()[2].initial.x + 1.5);
  EXPECT_DOUBLE_EQ(scene.agents()[2].initial.y, base.agents()[2].initial.y - 2);
  EXPECT_DOUBLE_EQ(scene.agents()[2].initial.psi, base.agents()[2].initial.psi + M_PI / 2);
  EXPECT_DOUBLE_EQ(scene.vessels()[3].disturbance.u.Bound(), 2 * base.vessels()[3].disturbance.u.Bound());
  // the scaled disturbance acts the same on MuJoCo and on the analytic model
  RunSettings settings = RunSettings::FromScene(scene);
  settings.duration = 2;
  settings.boundary_layer = 0.01;
  EXPECT_LT(testing::WorstOnEveryEngine(scene, settings, "scaled disturbance"), 1e-9);
  auto error = [](const CustomValues& v) {
    try {
      Scene::Load(Paper(), v);
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("loaded");
  };
  std::string e = error({{"usv3/initial_offset", {false, {1, 2}, ""}}});
  EXPECT_NE(e.find("custom numeric 'usv3/initial_offset': data=\"1 2\" has 2 numbers, needs 3"), std::string::npos) << e;
  e = error({{"flotilla/disturbance_scale", {false, {-1}, ""}}});
  EXPECT_NE(e.find("custom numeric 'flotilla/disturbance_scale': -1 must be >= 0"), std::string::npos) << e;
  // a key an included file defines: refused by name (MuJoCo would refuse the repeated name)
  e = error({{"flotilla/hull/paper_usv/d11", {false, {80}, ""}}});
  EXPECT_NE(e.find("custom numeric 'flotilla/hull/paper_usv/d11' cannot be given: the included file '../models/paper_usv.xml' "
                   "defines it"), std::string::npos) << e;
}

// Issue 25, 1: --restart removes only what a study made. A folder that never held a study keeps
// everything (it once lost runs/ and plots/ whole), and a study's own folder keeps the user's files.
TEST(Study, RestartRemovesOnlyWhatAStudyMade) {
  const std::string out = TempDir("restart_not_a_study");
  std::filesystem::create_directories(out + "/plots/2023");
  std::filesystem::create_directories(out + "/runs/important");
  std::ofstream(out + "/plots/2023/fig.pdf") << "x";
  std::ofstream(out + "/runs/important/data.txt") << "y";
  const std::string study = WriteStudy("restart", SmallStudy("\"save\": {\"csv\": [1]}, "));
  testing::ShellResult r = Flotilla("sweep " + study + " --out " + out + " --no-plots --restart");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("--restart: '" + out + "' holds no study (no study.json), yet it has '" + out + "/runs'"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("Flotilla removes only what a study of its made"), std::string::npos) << r.out;
  EXPECT_EQ(Read(out + "/plots/2023/fig.pdf"), "x");
  EXPECT_EQ(Read(out + "/runs/important/data.txt"), "y");
  EXPECT_FALSE(std::filesystem::exists(out + "/study.json"));
  // a study.json of the user's (here a study file) where a study's would be: refused, kept
  const std::string theirs = TempDir("restart_their_study_json");
  std::filesystem::create_directories(theirs);
  std::filesystem::copy_file(study, theirs + "/study.json");
  r = Flotilla("sweep " + study + " --out " + theirs + " --no-plots --restart");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("its study.json is not a study's"), std::string::npos) << r.out;
  EXPECT_EQ(Read(theirs + "/study.json"), Read(study));

  // a study's own directory, with a file of the user's in runs/ and in a run's folder
  const std::string mine = TempDir("restart_a_study");
  Sweep(study, mine, "");
  ASSERT_TRUE(std::filesystem::exists(mine + "/runs/1/trajectory.csv"));
  std::ofstream(mine + "/runs/1/notes.txt") << "mine";
  std::ofstream(mine + "/runs/README") << "mine too";
  std::filesystem::create_directories(mine + "/runs/2023");  // all digits, but no run of the study's
  std::ofstream(mine + "/runs/2023/trajectory.csv") << "the user's";
  std::filesystem::create_directories(mine + "/plots");
  std::ofstream(mine + "/plots/final_error_max.png") << "a plot of the study's";
  std::ofstream(mine + "/plots/poster.png") << "the user's";
  const std::string changed = WriteStudy("restart_changed", SmallStudy("\"save\": {\"csv\": [2]}, \"converged_below\": 0.5, "));
  r = Flotilla("sweep " + changed + " --out " + mine + " --no-plots --restart");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("0 done before, 8 now"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--restart kept what a study does not write: "), std::string::npos) << r.out;
  for (const char* kept : {"/runs/1/notes.txt", "/runs/README", "/runs/2023", "/plots/poster.png"}) {
    EXPECT_NE(r.out.find(mine + kept), std::string::npos) << kept << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists(mine + "/runs/1/trajectory.csv"));  // the earlier study's
  EXPECT_TRUE(std::filesystem::exists(mine + "/runs/2/trajectory.csv"));   // this one's
  EXPECT_EQ(Read(mine + "/runs/1/notes.txt"), "mine");
  EXPECT_EQ(Read(mine + "/runs/README"), "mine too");
  EXPECT_EQ(Read(mine + "/runs/2023/trajectory.csv"), "the user's");
  // a run folder the earlier study saved nothing in keeps a CSV of the user's, and a study that
  // would save there refuses to start rather than replace it
  const std::string third = TempDir("restart_unsaved_run");
  Sweep(WriteStudy("restart_base", SmallStudy("\"save\": {\"csv\": [1]}, ")), third, "");  // saves run 1 only
  std::filesystem::create_directories(third + "/runs/5");
  std::ofstream(third + "/runs/5/trajectory.csv") << "a run of my own";
  const std::string saves_five = WriteStudy("restart_saves_five", SmallStudy("\"save\": {\"csv\": [5]}, \"converged_below\": 0.2, "));
  r = Flotilla("sweep " + saves_five + " --out " + third + " --no-plots --restart");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("'" + third + "/runs/5/trajectory.csv' is there already, and not of this study's"), std::string::npos) << r.out;
  EXPECT_EQ(Read(third + "/runs/5/trajectory.csv"), "a run of my own");
  EXPECT_FALSE(std::filesystem::exists(third + "/results.journal")) << "a refused study leaves no journal behind";
  EXPECT_EQ(Read(mine + "/plots/poster.png"), "the user's");
  EXPECT_FALSE(std::filesystem::exists(mine + "/plots/final_error_max.png"));
}

// A study writes only into directories of its own: a link at runs/, runs/<index> or plots/ is
// refused (its target keeps its files), and a folder that holds what a study writes but no study
// is not taken over.
TEST(Study, ASweepNeverWritesThroughLinksNorTakesOverAFolder) {
  const std::string study = WriteStudy("links", SmallStudy("\"save\": {\"csv\": [0]}, "));
  const std::string elsewhere = TempDir("links_elsewhere");
  std::filesystem::create_directories(elsewhere);
  std::ofstream(elsewhere + "/trajectory.csv") << "keep";
  for (const std::string& link : {std::string("runs/0"), std::string("runs"), std::string("plots")}) {
    const std::string out = TempDir("links_out");
    Sweep(study, out, "");  // a study of its own there first
    std::filesystem::remove_all(out + "/" + link);
    std::filesystem::create_directories(std::filesystem::path(out + "/" + link).parent_path());
    std::filesystem::create_directory_symlink(elsewhere, out + "/" + link);
    const testing::ShellResult r = Flotilla("sweep " + study + " --out " + out + " --no-plots --restart");
    EXPECT_EQ(r.exit_code, 1) << link << r.out;
    EXPECT_TRUE(r.out.find("symbolic link") != std::string::npos || r.out.find("not a directory of a study's") != std::string::npos ||
                r.out.find("is there already, and not of this study's") != std::string::npos)
        << link << r.out;
    EXPECT_EQ(Read(elsewhere + "/trajectory.csv"), "keep") << link;
  }
  // a folder with a results.csv and runs/ of the user's, and no study: refused, kept
  const std::string mine = TempDir("links_mine");
  std::filesystem::create_directories(mine + "/runs/0");
  std::ofstream(mine + "/runs/0/trajectory.csv") << "mine";
  std::ofstream(mine + "/results.csv") << "my,data\n";
  const testing::ShellResult r = Flotilla("sweep " + study + " --out " + mine + " --no-plots");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("holds no study, yet it has '" + mine + "/results.csv'"), std::string::npos) << r.out;
  EXPECT_EQ(Read(mine + "/runs/0/trajectory.csv"), "mine");
  EXPECT_EQ(Read(mine + "/results.csv"), "my,data\n");
}

}  // namespace
}  // namespace flotilla
