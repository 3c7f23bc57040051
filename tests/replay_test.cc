// replay.html's data (replay.h) and the strict CSV reader under it (trajectory_reader.h): the
// reader gives back every field as the writer wrote it; the page's payload holds the CSV's
// values; a truncated, edited or foreign file is refused with its name and line, and leaves no
// page; `flotilla export DIR --mcap` writes what the reference reader accepts.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "flotilla/replay.h"
#include "flotilla/report.h"
#include "flotilla/runner.h"
#include "flotilla/trajectory_reader.h"
#include "test_support.h"

namespace flotilla {
namespace {

namespace fs = std::filesystem;

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void Write(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

std::string Binary() { return FLOTILLA_BINARY; }

// a finished run of a shipped scene into a fresh directory
std::string RunScene(const std::string& scene, const std::string& options) {
  const std::string out = testing::MakeTempDir("replay") + "/run";
  const testing::ShellResult r =
      testing::RunShell("cd " + testing::SourceDir() + " && " + Binary() + " run scenes/" + scene + " --no-plots --out " + out + " " + options);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return out;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<uint8_t> Unbase64(const std::string& text) {
  std::vector<uint8_t> out;
  uint32_t v = 0;
  int bits = 0;
  for (char c : text) {
    const char* at = std::strchr("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/", c);
    if (c == '=' || !at || !c) continue;
    v = (v << 6) | static_cast<uint32_t>(at - "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/");
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<uint8_t>((v >> bits) & 0xff));
    }
  }
  return out;
}

// the page's header and payload, read back as the page's script reads them
struct Page {
  nlohmann::json meta;
  std::vector<uint8_t> bytes;
};
Page ReadPage(const std::string& path) {
  const std::string html = Read(path);
  Page page;
  const std::string open = "<script id=\"flotilla-meta\" type=\"application/json\">";
  const size_t m = html.find(open);
  EXPECT_NE(m, std::string::npos);
  page.meta = nlohmann::json::parse(html.substr(m + open.size(), html.find("</script>", m) - m - open.size()));
  const std::string data = "<script class=\"flotilla-data\" type=\"application/octet-stream\">";
  for (size_t at = html.find(data); at != std::string::npos; at = html.find(data, at + 1)) {
    const size_t from = at + data.size();
    const std::vector<uint8_t> chunk = Unbase64(html.substr(from, html.find("</script>", from) - from));
    page.bytes.insert(page.bytes.end(), chunk.begin(), chunk.end());
  }
  return page;
}

TEST(TrajectoryReader, GivesBackEveryFieldAsTheWriterWroteIt) {
  for (const std::string scene : {"paper_adaptive.xml", "harbour_island.xml", "paper_points.xml"}) {
    const std::string dir = RunScene(scene, "--duration 2 --no-replay");
    const std::vector<std::string> lines = Lines(Read(dir + "/trajectory.csv"));
    const nlohmann::json summary = nlohmann::json::parse(Read(dir + "/summary.json"));
    std::vector<std::string> names;
    std::vector<Role> roles;
    for (const auto& a : summary["agents"]) {
      names.push_back(a["name"]);
      roles.push_back(a["role"] == "leader" ? Role::kLeader : Role::kFollower);
    }
    TrajectoryReader reader(dir + "/trajectory.csv", names, roles);
    TrajectorySample s;
    size_t line = 1;
    bool any_gamma = false, any_separation = false;
    while (reader.Next(&s)) {
      for (size_t a = 0; a < names.size(); ++a, ++line) {
        // the row again, from what the reader gave, with the writer's formatting
        const AgentSample& x = s.agents[a];
        std::string row, t;
        AppendG(&t, s.t, 12);
        row = t + "," + names[a] + "," + ToString(roles[a]) + ",";
        const std::pair<double, int> fields[13] = {{x.motion.x, 15}, {x.motion.y, 15}, {x.motion.psi, 9}, {x.motion.u, 9}, {x.motion.v, 9},
                                                   {x.motion.r, 9}, {x.motion.hand_point.x(), 15}, {x.motion.hand_point.y(), 15},
                                                   {x.desired.x(), 15}, {x.desired.y(), 15}, {x.error, 6}, {x.input.F, 6}, {x.input.T, 6}};
        for (int i = 0; i < 13; ++i) {
          if (i) row += ',';
          AppendG(&row, fields[i].first, fields[i].second);
        }
        row += ',';
        AppendG(&row, s.shape_error, 6);
        row += ',';
        if (x.gamma) AppendG(&row, *x.gamma, 9);
        any_gamma = any_gamma || x.gamma.has_value();
        ASSERT_EQ(lines[line].substr(0, row.size() + 1), row + ",") << scene << " line " << line + 1;
        // the last four: saturation (0, 1 or empty) and the fleet's separation and clearance
        std::vector<std::string> tail;
        std::stringstream rest(lines[line].substr(row.size() + 1) + ",");
        for (std::string f; std::getline(rest, f, ',');) tail.push_back(f);
        ASSERT_EQ(tail.size(), 4u) << lines[line];
        EXPECT_EQ(tail[0] == "1", x.F_saturated);
        EXPECT_EQ(tail[1] == "1", x.T_saturated);
        for (int i = 0; i < 2; ++i) {
          const double d = i == 0 ? s.separation : s.clearance;
          std::string text;
          if (!std::isnan(d)) AppendG(&text, d, 9);
          EXPECT_EQ(tail[2 + static_cast<size_t>(i)], text) << scene << " line " << line + 1;
          any_separation = any_separation || !std::isnan(d);
        }
      }
    }
    EXPECT_EQ(line, lines.size()) << scene;
    EXPECT_EQ(reader.samples(), 201) << scene;
    if (scene == "paper_adaptive.xml") {
      EXPECT_TRUE(any_gamma);
    }
    if (scene == "harbour_island.xml") {
      EXPECT_TRUE(any_separation);
    }
  }
}

// every channel of every sample against its CSV field: float32 of the value (positions about the
// page's origin); NaN for an empty field
void ExpectPayloadIsTheCsv(const std::string& dir, const std::string& scene_name) {
  const Page page = ReadPage(dir + "/replay.html");
  const nlohmann::json& meta = page.meta;
  const std::vector<std::string> lines = Lines(Read(dir + "/trajectory.csv"));
  const size_t n = meta["agents"].size(), S = meta["samples"];
  ASSERT_EQ(meta["stride"], 1) << scene_name;
  ASSERT_EQ(S * n + 1, lines.size()) << scene_name;
  ASSERT_EQ(page.bytes.size(), meta["bytes"].get<size_t>()) << scene_name;
  const std::vector<std::string> channels = meta["channels"], frame = meta["frame_channels"];
  const double ox = meta["origin"][0], oy = meta["origin"][1];
  const std::map<std::string, std::pair<int, double>> column = {
      {"x", {3, ox}},         {"y", {4, oy}},       {"psi", {5, 0}},          {"hx", {9, ox}},          {"hy", {10, oy}},
      {"hx_des", {11, ox}},   {"hy_des", {12, oy}}, {"error", {13, 0}},       {"F", {14, 0}},           {"T", {15, 0}},
      {"gamma", {17, 0}},     {"F_saturated", {18, 0}}, {"T_saturated", {19, 0}}, {"shape_error", {16, 0}}, {"separation", {20, 0}},
      {"clearance", {21, 0}}};
  auto f32 = [&](size_t offset) {
    float v;
    std::memcpy(&v, page.bytes.data() + offset, 4);
    return static_cast<double>(v);
  };
  auto expect = [&](const std::string& name, const std::vector<std::string>& f, double value) {
    ASSERT_TRUE(column.count(name)) << "a channel the test does not know: " << name;
    const auto [i, shift] = column.at(name);
    const std::string& field = f[static_cast<size_t>(i)];
    if (field.empty()) {
      ASSERT_TRUE(std::isnan(value)) << name << " of " << f[1] << " at t = " << f[0] << " is empty in the CSV, " << value << " in the page";
      return;
    }
    const double csv = std::stod(field) - shift;
    ASSERT_NEAR(value, csv, 1e-6 * std::max(1.0, std::abs(csv))) << scene_name << ": " << name << " of " << f[1] << " at t = " << f[0];
  };
  const size_t agent_base = 8 * S + frame.size() * 4 * S;
  ASSERT_EQ(agent_base + channels.size() * 4 * S * n, page.bytes.size());
  for (size_t k = 0; k < S; ++k) {
    for (size_t a = 0; a < n; ++a) {
      std::vector<std::string> f;
      std::stringstream row(lines[1 + k * n + a] + ",");
      for (std::string x; std::getline(row, x, ',');) f.push_back(x);
      double t;
      std::memcpy(&t, page.bytes.data() + 8 * k, 8);
      ASSERT_EQ(t, std::stod(f[0]));
      for (size_t c = 0; c < frame.size(); ++c) expect(frame[c], f, f32(8 * S + 4 * (c * S + k)));
      for (size_t c = 0; c < channels.size(); ++c) expect(channels[c], f, f32(agent_base + 4 * (c * S * n + k * n + a)));
    }
  }
}

TEST(Replay, ThePagesPayloadHoldsTheCsvsValuesAndThinsOnlyPastItsBudget) {
  // thrusters (saturation) and γ; a law without γ (its channel left out); obstacles
  ExpectPayloadIsTheCsv(RunScene("otter_four.xml", "--duration 2"), "otter_four.xml");
  const std::string points = RunScene("paper_points.xml", "--duration 2 --law bearing-pd");
  ExpectPayloadIsTheCsv(points, "paper_points.xml");
  const std::vector<std::string> no_gamma = ReadPage(points + "/replay.html").meta["channels"];
  EXPECT_EQ(std::count(no_gamma.begin(), no_gamma.end(), "gamma"), 0);
  const std::string dir = RunScene("harbour_island.xml", "--duration 3");
  ExpectPayloadIsTheCsv(dir, "harbour_island.xml");
  const Page page = ReadPage(dir + "/replay.html");
  EXPECT_FALSE(page.meta["obstacles"].empty());
  const std::vector<std::string> lines = Lines(Read(dir + "/trajectory.csv"));
  const size_t n = page.meta["agents"].size(), S = page.meta["samples"];
  const std::vector<std::string> channels = page.meta["channels"];
  // a budget of fewer values than the run has: every stride-th sample and the last
  const nlohmann::json summary = nlohmann::json::parse(Read(dir + "/summary.json"));
  const Scene scene = Scene::Load(testing::SourceDir() + "/scenes/harbour_island.xml");
  ReplayOptions options;
  options.max_values = S * n * channels.size() / 4;
  std::unique_ptr<OutputFile> file = WriteReplay(dir + "/thin.html", scene, summary, dir + "/trajectory.csv", options);
  file->Commit();
  const Page thin = ReadPage(dir + "/thin.html");
  const size_t stride = thin.meta["stride"], kept = thin.meta["samples"];
  EXPECT_GE(stride, 4u);
  EXPECT_EQ(thin.meta["csv_samples"], S);
  EXPECT_EQ(kept, (S - 1) / stride + 1 + ((S - 1) % stride ? 1 : 0));
  EXPECT_LE((kept - 1) * n * channels.size(), options.max_values);  // within the budget, but for the last sample
  // the kept samples: every stride-th from the first, and the last
  for (size_t j = 0; j < kept; ++j) {
    double t;
    std::memcpy(&t, thin.bytes.data() + 8 * j, 8);
    const size_t k = j + 1 == kept ? S - 1 : j * stride;
    EXPECT_EQ(t, std::stod(lines[1 + k * n].substr(0, lines[1 + k * n].find(',')))) << "kept sample " << j;
  }
}

// `flotilla replay` and `flotilla export` on what is not a whole run: exit 1, the file named, no output
TEST(Replay, RefusesWhatIsNotAWholeRunAndLeavesNoPage) {
  const std::string good = RunScene("paper_four_usv.xml", "--duration 2 --no-replay");
  const std::string csv = Read(good + "/trajectory.csv");
  const std::vector<std::string> lines = Lines(csv);
  auto join = [](const std::vector<std::string>& v, size_t from, size_t to) {
    std::string s;
    for (size_t i = from; i < to; ++i) s += v[i] + "\n";
    return s;
  };
  struct Case {
    std::string name, csv, expected;
  };
  std::string edited = csv, changed = csv;
  edited.replace(edited.find(",usv3,follower,") + 15, 1, "x");
  // a digit of a follower's x at t = 1 s, a valid number still: only the summary's FNV-1a tells
  const size_t at = changed.find("\n1,usv3,follower,") + 18;
  changed[at] = changed[at] == '9' ? '8' : static_cast<char>(changed[at] + 1);
  const std::vector<Case> cases = {
      {"cut mid-line", csv.substr(0, csv.size() - 40), "cut off (no line break at its end): the file is truncated"},
      {"cut within a sample", join(lines, 0, lines.size() - 2), "the file ends within the sample"},
      {"cut between samples", join(lines, 0, lines.size() - 4), "the file is truncated"},
      {"a line gone", join(lines, 0, 7) + join(lines, 8, lines.size()), "where the run's agent"},
      {"an edited number", edited, "not a finite number"},
      {"a number changed to another", changed, "it was changed since the run, or is another run's"},
      {"a sample gone", join(lines, 0, 1 + 4 * 50) + join(lines, 1 + 4 * 51, lines.size()), "samples are missing"},
      {"another header", "t,agent,x\n" + join(lines, 1, lines.size()), "line 1 is not the header"},
      {"empty", "", "line 1 is not the header"},
  };
  for (const Case& c : cases) {
    const std::string dir = testing::MakeTempDir("bad_run");
    fs::copy_file(good + "/summary.json", dir + "/summary.json");
    Write(dir + "/trajectory.csv", c.csv);
    for (const std::string command : {" replay ", " export --mcap "}) {
      const testing::ShellResult r = testing::RunShell("cd " + testing::SourceDir() + " && " + Binary() + command + dir);
      EXPECT_EQ(r.exit_code, 1) << c.name << ": " << r.out;
      EXPECT_NE(r.out.find(c.expected), std::string::npos) << c.name << command << ": " << r.out;
      EXPECT_NE(r.out.find(dir + "/trajectory.csv"), std::string::npos) << c.name << ": " << r.out;
    }
    EXPECT_FALSE(fs::exists(dir + "/replay.html")) << c.name;
    EXPECT_FALSE(fs::exists(dir + "/run.mcap")) << c.name;
    for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().string().find("flotilla-tmp"), std::string::npos) << e.path();
  }
  // not a run's directory, a directory without a summary, a FIFO for a CSV, another scene
  const std::string empty = testing::MakeTempDir("no_run");
  testing::ShellResult r = testing::RunShell(Binary() + " replay " + empty);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("is not a finished run's directory: it has no summary.json"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_empty(empty)) << "a refused replay leaves nothing, not even a lock file";
  // a run whose last sample period is short: a cut at the sample before its end is still refused
  const std::string short_end = RunScene("paper_four_usv.xml", "--duration 1.05 --sample-period 0.1 --no-replay");
  const std::vector<std::string> short_lines = Lines(Read(short_end + "/trajectory.csv"));
  Write(short_end + "/trajectory.csv", join(short_lines, 0, short_lines.size() - 4));
  r = testing::RunShell("cd " + testing::SourceDir() + " && " + Binary() + " replay " + short_end);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("the file is truncated"), std::string::npos) << r.out;
  r = testing::RunShell(Binary() + " replay " + empty + "/nothing");
  EXPECT_NE(r.out.find("no such directory"), std::string::npos) << r.out;
  const std::string fifo = testing::MakeTempDir("fifo_run");
  fs::copy_file(good + "/summary.json", fifo + "/summary.json");
  ASSERT_EQ(mkfifo((fifo + "/trajectory.csv").c_str(), 0600), 0);
  r = testing::RunShell("cd " + testing::SourceDir() + " && timeout 20 " + Binary() + " replay " + fifo);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("not a regular file"), std::string::npos) << r.out;
  r = testing::RunShell("cd " + testing::SourceDir() + " && " + Binary() + " replay " + good + " --scene scenes/paper_adaptive.xml");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("is not that file as it was"), std::string::npos) << r.out;
  // from elsewhere the summary's relative scene is not found: --scene gives it
  r = testing::RunShell("cd / && " + Binary() + " replay " + good);
  EXPECT_NE(r.out.find("give it with --scene FILE"), std::string::npos) << r.out;
  r = testing::RunShell("cd / && " + Binary() + " replay " + good + " --scene " + testing::SourceDir() + "/scenes/paper_four_usv.xml");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(fs::exists(good + "/replay.html"));
}

TEST(Replay, ARunWritesItUnlessToldNotToAndNeverLeavesAnEarlierRunsPage) {
  const std::string dir = RunScene("paper_four_usv.xml", "--duration 1");
  ASSERT_TRUE(fs::exists(dir + "/replay.html"));
  const std::string page = Read(dir + "/replay.html");
  EXPECT_NE(page.find("flotilla-replay"), std::string::npos);
  // the same directory again without the page: the earlier page is gone with the earlier run
  const testing::ShellResult r = testing::RunShell("cd " + testing::SourceDir() + " && " + Binary() +
                                                   " run scenes/paper_four_usv.xml --duration 1 --no-plots --no-replay --out " + dir);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_FALSE(fs::exists(dir + "/replay.html"));
  // `flotilla replay` makes the same page as the run did
  const testing::ShellResult again = testing::RunShell("cd " + testing::SourceDir() + " && " + Binary() + " replay " + dir);
  EXPECT_EQ(again.exit_code, 0) << again.out;
  EXPECT_EQ(Read(dir + "/replay.html"), page);
}

// a scene path may hold "</script>" (a directory "a<" and one "script>"): the page's JSON stays whole
TEST(Replay, NoPathOrNameEndsThePagesDataEarly) {
  const std::string root = testing::MakeTempDir("script") + "/a</script><b>x";
  fs::create_directories(root + "/scenes");
  fs::create_directory_symlink(testing::SourceDir() + "/models", root + "/models");
  fs::copy_file(testing::SourceDir() + "/scenes/paper_four_usv.xml", root + "/scenes/paper.xml");
  const std::string out = testing::MakeTempDir("script_out");
  const testing::ShellResult r = testing::RunShell(Binary() + " run '" + root + "/scenes/paper.xml' --duration 1 --no-plots --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string html = Read(out + "/replay.html");
  const std::string open = "<script id=\"flotilla-meta\" type=\"application/json\">";
  const size_t from = html.find(open) + open.size(), to = html.find("</script>", from);
  const nlohmann::json meta = nlohmann::json::parse(html.substr(from, to - from));  // whole: it ends where it should
  EXPECT_EQ(meta["scene"], root + "/scenes/paper.xml");
}

TEST(Replay, ExportWritesTheMcapTheReferenceReaderAccepts) {
  const std::string web = testing::SourceDir() + "/web";
  FLOTILLA_REQUIRE_TOOL(testing::MissingNodePackage("@mcap/core"));  // the reference reader
  const std::string dir = RunScene("harbour_island.xml", "--duration 3 --mcap --no-replay");
  fs::rename(dir + "/run.mcap", dir + "/../during.mcap");
  const testing::ShellResult r = testing::RunShell("cd " + testing::SourceDir() + " && " + Binary() + " export " + dir + " --mcap");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const testing::ShellResult check = testing::RunShell("node " + web + "/test/check_mcap.mjs " + dir);
  EXPECT_EQ(check.exit_code, 0) << check.out;
  // the same records as the run's own: only the turned frames' quaternions, from ψ to 9 digits, may differ
  EXPECT_EQ(fs::file_size(dir + "/run.mcap") / 1000, fs::file_size(dir + "/../during.mcap") / 1000);
}

TEST(StudyReport, IsWrittenWithTheStudyAndRefusesFilesThatAreNotAFinishedStudys) {
  const std::string dir = testing::MakeTempDir("report");
  Write(dir + "/study.json", "{\"scene\": \"" + testing::SourceDir() + "/scenes/paper_four_usv.xml\", \"duration\": 1, "
        "\"grid\": [{\"parameter\": \"gamma\", \"values\": [0, 2]}], \"metrics\": [\"converged\"], \"save\": {\"csv\": [1]}}");
  const testing::ShellResult r = testing::RunShell(Binary() + " sweep " + dir + "/study.json --no-plots --out " + dir + "/out");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string out = dir + "/out";
  const std::string page = Read(out + "/report.html");
  EXPECT_NE(page.find("\"runs/1/replay.html\""), std::string::npos);  // the saved run's replay, linked
  EXPECT_EQ(page.find("\"runs/0/replay.html\""), std::string::npos);
  EXPECT_TRUE(fs::exists(out + "/runs/1/replay.html"));
  // --restart removes the report and the saved run's replay with the rest of the study
  const testing::ShellResult again = testing::RunShell(Binary() + " sweep " + dir + "/study.json --no-plots --restart --out " + out);
  EXPECT_EQ(again.exit_code, 0) << again.out;
  EXPECT_EQ(again.out.find("kept what a study does not write"), std::string::npos) << again.out;
  // a results.csv cut off, or of another count of runs than study.json's, is refused
  const std::string results = Read(out + "/results.csv");
  Write(out + "/results.csv", results.substr(0, results.size() - 3));
  EXPECT_THROW(
      {
        try {
          WriteStudyReport(out);
        } catch (const ReplayError& e) {
          EXPECT_NE(std::string(e.what()).find("results.csv: its last line is cut off"), std::string::npos) << e.what();
          throw;
        }
      },
      ReplayError);
  Write(out + "/results.csv", results.substr(0, results.find('\n') + 1));
  EXPECT_THROW(WriteStudyReport(out), ReplayError);
  fs::remove(out + "/study.json");
  EXPECT_THROW(WriteStudyReport(out), ReplayError);
}

}  // namespace
}  // namespace flotilla
