// Videos and plots as a user gets them from `flotilla run --video`, checked with ffprobe/ffmpeg.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "flotilla/figures.h"
#include "flotilla/footprint.h"
#include "flotilla/scene.h"
#include "test_support.h"

namespace flotilla {
namespace {

using testing::RunShell;

std::string Flotilla() { return FLOTILLA_BINARY; }
std::string PaperScene() { return testing::SourceDir() + "/scenes/paper_four_usv.xml"; }
std::string TempDir(const std::string& name, bool fresh = true) {
  const std::string dir = std::filesystem::temp_directory_path() / ("flotilla_render_" + std::to_string(getpid()) + "_" + name);
  if (fresh) std::filesystem::remove_all(dir);
  return dir;
}

nlohmann::json Probe(const std::string& file, bool count_frames) {
  const auto r = RunShell("ffprobe -v error -select_streams v:0 " + std::string(count_frames ? "-count_frames " : "") +
                          "-show_entries stream=codec_name,pix_fmt,width,height,r_frame_rate,nb_read_frames -of json " + file);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return nlohmann::json::parse(r.out)["streams"][0];
}

// decodes one frame (or a PNG) to raw RGB
std::vector<uint8_t> DecodeRgb(const std::string& file, int frame, int width, int height) {
  const std::string raw = file + "." + std::to_string(frame) + ".rgb";
  const auto r = RunShell("ffmpeg -v error -y -i " + file + " -vf 'select=eq(n\\," + std::to_string(frame) +
                          ")' -vframes 1 -f rawvideo -pix_fmt rgb24 " + raw);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  std::ifstream in(raw, std::ios::binary);
  std::vector<uint8_t> rgb((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(rgb.size(), static_cast<size_t>(width) * height * 3);
  return rgb;
}

struct Colours {
  long red = 0, blue = 0, distinct = 0, non_white = 0;
  double red_x = 0, blue_x = 0;  // mean column of the red and of the blue pixels
};
Colours Count(const std::vector<uint8_t>& rgb, int width = 1) {
  Colours c;
  std::vector<bool> seen(1 << 12, false);
  for (size_t i = 0; i + 2 < rgb.size(); i += 3) {
    const int r = rgb[i], g = rgb[i + 1], b = rgb[i + 2];
    const double column = static_cast<double>((i / 3) % static_cast<size_t>(width));
    if (r > 150 && r > g + 80 && r > b + 80) { ++c.red; c.red_x += column; }
    if (b > 150 && b > r + 80 && b > g + 60) { ++c.blue; c.blue_x += column; }
    if (r < 200 || g < 200 || b < 200) ++c.non_white;
    const int key = (r >> 4) << 8 | (g >> 4) << 4 | (b >> 4);
    if (!seen[key]) { seen[key] = true; ++c.distinct; }
  }
  if (c.red) c.red_x /= static_cast<double>(c.red);
  if (c.blue) c.blue_x /= static_cast<double>(c.blue);
  return c;
}

TEST(Video, ShortRunMakesAPlayableH264WithTheFleetInIt) {
  const std::string out = TempDir("video");
  const auto r = RunShell(Flotilla() + " run " + PaperScene() + " --out " + out + " --duration 3 --video");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string video = out + "/video.mp4";
  const nlohmann::json stream = Probe(video, true);
  EXPECT_EQ(stream["codec_name"], "h264");
  EXPECT_EQ(stream["pix_fmt"], "yuv420p");
  EXPECT_EQ(stream["width"], 1280);
  EXPECT_EQ(stream["height"], 720);
  EXPECT_EQ(stream["r_frame_rate"], "30/1");
  EXPECT_EQ(stream["nb_read_frames"], "90");
  for (int frame : {0, 60}) {
    const Colours c = Count(DecodeRgb(video, frame, 1280, 720), 1280);
    EXPECT_GT(c.distinct, 20) << "frame " << frame << " looks blank";
    EXPECT_GT(c.red, 500) << "frame " << frame << ": no red leaders";
    EXPECT_GT(c.blue, 500) << "frame " << frame << ": no blue followers";
    // the camera looks north, x to the right: the leaders (x ~ 5 m) are right of the followers
    // (x ~ -2 m) in the paper scene's first seconds
    EXPECT_GT(c.red_x, c.blue_x + 100) << "frame " << frame;
  }
  EXPECT_FALSE(std::filesystem::exists(video + ".part"));
}

TEST(Video, SizeAndFrameRateAreSettable) {
  const std::string out = TempDir("small");
  const auto r = RunShell(Flotilla() + " run " + PaperScene() + " --out " + out +
                          " --duration 2 --video --no-plots --width 640 --height 360 --fps 24");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json stream = Probe(out + "/video.mp4", true);
  EXPECT_EQ(stream["width"], 640);
  EXPECT_EQ(stream["height"], 360);
  EXPECT_EQ(stream["r_frame_rate"], "24/1");
  EXPECT_EQ(stream["nb_read_frames"], "48");
  EXPECT_FALSE(std::filesystem::exists(out + "/errors.png"));
}

TEST(Video, UnwritableDirectoryFailsClearlyWithNoMp4) {
  const std::string out = TempDir("readonly");
  std::filesystem::create_directories(out);
  std::filesystem::permissions(out, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  // root ignores permission bits: a path below a regular file is unwritable for anyone
  { std::ofstream(out + "/file") << "x"; }
  const auto r = RunShell(Flotilla() + " run " + PaperScene() + " --out " + out + "/file/sub --duration 1 --video");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find(out + "/file/sub"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out + "/file/sub/video.mp4"));
  std::filesystem::permissions(out, std::filesystem::perms::owner_all);
}

TEST(Video, MissingEncoderFailsClearlyWithNoMp4) {
  const std::string out = TempDir("noencoder");
  const auto r = RunShell(Flotilla() + " run " + PaperScene() + " --out " + out + " --duration 1 --video --encoder libnothing264");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("video encoder 'libnothing264' is not available"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out + "/video.mp4"));
  EXPECT_FALSE(std::filesystem::exists(out + "/video.mp4.part"));
  EXPECT_FALSE(std::filesystem::exists(out + "/summary.json"));
  EXPECT_FALSE(std::filesystem::exists(out + "/trajectory.csv"));  // nothing that looks like a run
}

TEST(Video, OddSizeIsRefusedBeforeAnyFileIsWritten) {
  const std::string out = TempDir("odd");
  const auto r = RunShell(Flotilla() + " run " + PaperScene() + " --out " + out + " --duration 1 --video --width 641");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("641x720 must be even"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out + "/trajectory.csv"));
  EXPECT_FALSE(std::filesystem::exists(out + "/video.mp4"));
}

TEST(Video, InterruptedRunLeavesNoTruncatedMp4) {
  const std::string out = TempDir("interrupted");
  const std::string script = Flotilla() + " run " + PaperScene() + " --out " + out +
                             " --duration 400 --video > /dev/null 2> " + out + ".stderr & pid=$!; "
                             "for i in $(seq 300); do f=$(ls " + out + "/.trajectory.csv.*.flotilla-tmp 2>/dev/null); "
                             "[ -n \"$f\" ] && [ $(wc -l < $f) -gt 40 ] && break; sleep 0.05; done; "
                             "kill -INT $pid; wait $pid; echo code=$?; cat " + out + ".stderr";  // a sanitizer's report shows
  const auto r = RunShell("bash -c 'set -m; " + script + "'");  // job control: SIGINT not ignored
  EXPECT_NE(r.out.find("code=130"), std::string::npos) << r.out;
  std::filesystem::remove(out + ".stderr");
  EXPECT_FALSE(std::filesystem::exists(out + "/video.mp4"));
  EXPECT_FALSE(std::filesystem::exists(out + "/video.mp4.part"));
  for (const auto& entry : std::filesystem::directory_iterator(out)) {
    EXPECT_EQ(entry.path().filename().string().find("flotilla-tmp"), std::string::npos) << entry.path();
  }
}

// which shared objects a command loads (the dynamic loader's own account)
std::string LoadedLibraries(const std::string& arguments) {
  return RunShell("(LD_DEBUG=libs " + Flotilla() + " " + arguments + " 2>&1 >/dev/null | grep 'calling init:')").out;
}

TEST(RenderModule, RenderingAndMpiLibrariesLoadOnlyWhenUsed) {
  // the figures are gnuplot's, in processes of their own: a run with them loads no renderer
  for (const std::string& arguments : {std::string("--help"), "check " + PaperScene(),
                                       "run " + PaperScene() + " --duration 0.5 --no-plots --out " + TempDir("noplots"),
                                       "run " + PaperScene() + " --duration 0.5 --out " + TempDir("figures")}) {
    const std::string loaded = LoadedLibraries(arguments);
    EXPECT_NE(loaded.find("libmujoco"), std::string::npos) << arguments << "\n" << loaded;
    for (const char* library : {"libOSMesa", "libavcodec", "libLLVM", "libmpi", "flotilla_render_module", "libcairo"}) {
      EXPECT_EQ(loaded.find(library), std::string::npos) << arguments << " loads " << library;
    }
  }
  EXPECT_TRUE(std::filesystem::exists(TempDir("figures", false) + "/trajectories.png"));
  const std::string dir = TempDir("video_module");
  const std::string loaded = LoadedLibraries("run " + PaperScene() + " --duration 0.5 --no-plots --video --out " + dir);
  EXPECT_NE(loaded.find("flotilla_render_module"), std::string::npos) << loaded;
  EXPECT_NE(loaded.find("libOSMesa"), std::string::npos) << loaded;
  EXPECT_TRUE(std::filesystem::exists(dir + "/video.mp4"));
}

TEST(RenderModule, AMissingModuleIsAClearErrorAndLeavesNoOutputs) {
  const std::string dir = TempDir("missing");
  // a video needs the module: refused before the run, not after it (40 s here)
  const auto r = RunShell("FLOTILLA_RENDER_MODULE=/nonexistent/librender.so " + Flotilla() + " run " + PaperScene() +
                          " --video --out " + dir + " 2>&1");
  EXPECT_EQ(r.out.find("final err"), std::string::npos) << r.out;
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("cannot load libflotilla_render_module.so: /nonexistent/librender.so: no such file"), std::string::npos)
      << r.out;
  for (const char* name : {"trajectory.csv", "summary.json", "trajectories.png", "video.mp4"}) {
    EXPECT_FALSE(std::filesystem::exists(dir + "/" + name)) << name;
  }
  // figures do not need it
  const auto plain = RunShell("FLOTILLA_RENDER_MODULE=/nonexistent/librender.so " + Flotilla() + " run " + PaperScene() +
                              " --duration 0.5 --out " + dir + " 2>&1");
  EXPECT_EQ(plain.exit_code, 0) << plain.out;
  EXPECT_TRUE(std::filesystem::exists(dir + "/trajectories.png"));
}


// ---- figures (gnuplot, render/figures) ----

const char* const kRunFigures[] = {"trajectories", "errors", "errors_log", "inputs", "sway", "separation"};

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// no file at all under dir that a figure or a temporary file would be
void ExpectNoFigures(const std::string& dir) {
  if (!std::filesystem::exists(dir)) return;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    for (const char* ext : {".png", ".svg", ".pdf", "flotilla-tmp"}) EXPECT_EQ(name.find(ext), std::string::npos) << name;
  }
}

// a short run of the paper scene with its figures in all three formats (shared by the tests)
const std::string& PaperRun() {
  static const std::string dir = [] {
    const std::string out = TempDir("figures_paper");
    const auto r = RunShell(Flotilla() + " run " + PaperScene() + " --out " + out + " --duration 12 --figures png,svg,pdf");
    EXPECT_EQ(r.exit_code, 0) << r.out;
    return out;
  }();
  return dir;
}

TEST(Figures, EachFigureExistsInEachFormatValidAndNotBlank) {
  const std::string out = PaperRun();
  for (const char* name : kRunFigures) {
    const std::string base = out + "/" + name;
    const nlohmann::json stream = Probe(base + ".png", false);
    EXPECT_EQ(stream["codec_name"], "png") << name;
    EXPECT_EQ(stream["width"], 1050) << name << ": 3.5 in at 300 dpi";
    const int height = stream["height"];
    const Colours c = Count(DecodeRgb(base + ".png", 0, 1050, height));
    EXPECT_GT(c.distinct, 8) << name;
    EXPECT_GT(c.non_white, 1050L * height / 100) << name << ": axes, labels and curves cover over 1 %";
    EXPECT_GT(c.blue, 200) << name << ": the first follower's curve is blue";
    if (std::string(name) == "trajectories") {
      EXPECT_GT(c.red, 200) << "the leaders' paths are red";
    }
    const std::string svg = Read(base + ".svg");
    EXPECT_NE(svg.find("<svg"), std::string::npos) << name;
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << name;
    EXPECT_GT(std::count(svg.begin(), svg.end(), 'M'), 20) << name << ": paths drawn";
    const std::string pdf = Read(base + ".pdf");
    EXPECT_EQ(pdf.rfind("%PDF-", 0), 0u) << name;
    EXPECT_NE(pdf.find("%%EOF", pdf.size() - 16), std::string::npos) << name;
    EXPECT_GT(pdf.size(), 5000u) << name;
  }
  // what the paper scene does not have
  for (const char* name : {"gamma", "shape_error", "saturation"}) EXPECT_FALSE(std::filesystem::exists(out + "/" + name + ".png"));
  // the legend and the thresholds are text in the SVG
  const std::string errors = Read(out + "/errors_log.svg");
  for (const char* text : {"usv3", "usv4", "0.1 m", "0.01 m", "t [s]"}) EXPECT_NE(errors.find(text), std::string::npos) << text;
}

TEST(Figures, TheTrajectoryFigureHasEqualScales) {
  // gnuplot's own account of the plot area (pixels) and the axes' ranges (m), for the run's data
  const std::string out = PaperRun();
  const RunRecord run = ReadRunDirectory(out);
  std::vector<FigureJob> jobs(1);
  jobs[0].name = "trajectories";
  jobs[0].formats = {"png"};
  DrawRunFigures(run, FindGnuplot(), &jobs);
  const FigureAxes& a = jobs[0].axes;
  ASSERT_GT(a.x_max, a.x_min);
  ASSERT_GT(a.y_max, a.y_min);
  EXPECT_NEAR(a.x_per_unit() / a.y_per_unit(), 1.0, 0.01) << a.x_per_unit() << " px/m across, " << a.y_per_unit() << " up";
  EXPECT_GT(a.x_per_unit(), 10);  // the fleet fills the width, not a corner
  // the image is what was measured: the plot area lies inside the PNG's width
  const nlohmann::json stream = Probe(out + "/trajectories.png", false);
  EXPECT_LE(a.term_x_max, stream["width"].get<double>());
  EXPECT_EQ(jobs[0].bytes["png"], Read(out + "/trajectories.png")) << "the run's figure is this drawing";
  // the errors figure, by contrast, is not scaled equally: the check can tell
  std::vector<FigureJob> errors(1);
  errors[0].name = "errors";
  errors[0].formats = {"png"};
  DrawRunFigures(run, FindGnuplot(), &errors);
  EXPECT_GT(std::fabs(errors[0].axes.x_per_unit() / errors[0].axes.y_per_unit() - 1), 0.5);
}

// the strait's walls: in summary.json as outlines, read back for the trajectory figure, drawn there
TEST(Figures, TheTrajectoryFigureDrawsTheObstacles) {
  const std::string out = ::testing::TempDir() + "/strait_figure";
  std::filesystem::remove_all(out);
  const testing::ShellResult r = testing::RunShell(std::string(FLOTILLA_BINARY) + " run " + testing::SourceDir() +
                                                   "/scenes/paper_rotate_scale.xml --duration 1 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const RunRecord run = ReadRunDirectory(out);
  const Scene scene = Scene::Load(testing::SourceDir() + "/scenes/paper_rotate_scale.xml");
  ASSERT_EQ(run.obstacles.size(), scene.obstacles().size());
  ASSERT_EQ(run.obstacles.size(), 2u);
  const std::vector<Eigen::Vector2d> wall = Outline(PlacedFootprint(scene.obstacles()[0].footprint, 0, 0, 0.0));
  ASSERT_EQ(run.obstacles[0].size(), wall.size());
  for (size_t i = 0; i < wall.size(); ++i) {
    EXPECT_EQ(run.obstacles[0][i].first, wall[i].x());
    EXPECT_EQ(run.obstacles[0][i].second, wall[i].y());
  }
  // each sample's closest footprints in the CSV: at t = 0 those of the start, by pairs here
  ASSERT_FALSE(run.clearance.empty());
  double pairs = INFINITY, clearance = INFINITY;
  const std::vector<Agent>& agents = scene.agents();
  for (size_t a = 0; a < agents.size(); ++a) {
    const PlacedFootprint fa(scene.footprints()[a], agents[a].initial.x, agents[a].initial.y, agents[a].initial.psi);
    for (size_t b = a + 1; b < agents.size(); ++b) {
      const PlacedFootprint fb(scene.footprints()[b], agents[b].initial.x, agents[b].initial.y, agents[b].initial.psi);
      pairs = std::min(pairs, SignedSeparation(fa, fb).distance);
    }
    for (const Scene::Obstacle& o : scene.obstacles()) {
      clearance = std::min(clearance, SignedSeparation(fa, PlacedFootprint(o.footprint, 0, 0, 0.0)).distance);
    }
  }
  EXPECT_NEAR(run.separation[0], pairs, 1e-6);  // as the CSV writes it, to 9 digits
  EXPECT_NEAR(run.clearance[0], clearance, 1e-6);
  for (size_t k = 0; k < run.samples(); ++k) {
    EXPECT_TRUE(std::isfinite(run.separation[k]) && std::isfinite(run.clearance[k])) << k;
  }
  // drawn: the figure without them is another picture
  RunRecord bare = run;
  bare.obstacles.clear();
  std::vector<FigureJob> with(1), without(1);
  with[0] = {"trajectories", {"png"}, {}, {}};
  without[0] = with[0];
  DrawRunFigures(run, FindGnuplot(), &with);
  DrawRunFigures(bare, FindGnuplot(), &without);
  EXPECT_NE(with[0].bytes["png"], without[0].bytes["png"]);
}

TEST(Figures, PlotRedrawsTheRunsFiguresFromItsFiles) {
  const std::string copy = TempDir("figures_copy");
  std::filesystem::create_directories(copy);
  for (const char* f : {"trajectory.csv", "summary.json"}) std::filesystem::copy_file(PaperRun() + "/" + f, copy + "/" + f);
  const auto r = RunShell(Flotilla() + " plot " + copy + " --figures png,svg 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* name : kRunFigures) {
    for (const char* ext : {".png", ".svg"}) {
      EXPECT_EQ(Read(copy + "/" + name + ext), Read(PaperRun() + "/" + name + ext)) << name << ext << " differs from the run's";
    }
  }
  EXPECT_FALSE(std::filesystem::exists(copy + "/trajectories.pdf")) << "only the formats asked for";
}

TEST(Figures, ATruncatedCsvIsPlottedAsFarAsItIsWholeAndSaysSo) {
  const std::string dir = TempDir("figures_truncated");
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(PaperRun() + "/summary.json", dir + "/summary.json");
  std::string csv = Read(PaperRun() + "/trajectory.csv");
  csv.resize(csv.size() / 2 + 37);  // mid-line, mid-sample
  { std::ofstream(dir + "/trajectory.csv", std::ios::binary) << csv; }
  const auto r = RunShell(Flotilla() + " plot " + dir + " 2>&1");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("trajectory.csv is truncated (its last line is cut off"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("whole samples, up to t = "), std::string::npos) << r.out;
  for (const char* name : kRunFigures) EXPECT_TRUE(std::filesystem::exists(dir + "/" + name + ".png")) << name;
  // the whole samples: up to about half the run
  const RunRecord run = ReadRunDirectory(dir);
  EXPECT_GT(run.t.back(), 4.0);
  EXPECT_LT(run.t.back(), 8.0);
  EXPECT_EQ(run.x.size(), run.t.size() * run.agents());
}

TEST(Figures, ADirectoryThatIsNotARunFailsClearly) {
  const std::string dir = TempDir("figures_not_a_run");
  std::filesystem::create_directories(dir);
  auto r = RunShell(Flotilla() + " plot " + dir + " 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find(dir + " is not a finished run's directory: it has no trajectory.csv"), std::string::npos) << r.out;
  { std::ofstream(dir + "/trajectory.csv") << "a,b,c\n1,2,3\n"; }
  { std::ofstream(dir + "/summary.json") << R"({"law": "velocity", "agents": [{"name": "x", "role": "leader"}]})"; }
  r = RunShell(Flotilla() + " plot " + dir + " 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find(dir + "/trajectory.csv: not a run's trajectory"), std::string::npos) << r.out;
  r = RunShell(Flotilla() + " plot " + dir + "/nothing 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("nothing: no such directory"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/nothing")) << "plot made the directory it was to read";
  r = RunShell(Flotilla() + " plot " + dir + "/trajectory.csv 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("trajectory.csv: not a directory"), std::string::npos) << r.out;
  r = RunShell(Flotilla() + " plot " + PaperRun() + " --figures png,gif 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("'gif' is not a figure format (png, svg, pdf)"), std::string::npos) << r.out;
  ExpectNoFigures(dir);
}

// a gnuplot that passes the test of its terminals (gnuplot -d SCRIPT) and fails on any figure
std::string FailingGnuplot() {
  const std::string path = TempDir("failing_gnuplot.sh");
  std::ofstream(path) << "#!/bin/sh\ngrep -q 'set output' \"$2\" && { echo 'cannot draw this' >&2; exit 1; }\nexec gnuplot \"$@\"\n";
  std::filesystem::permissions(path, std::filesystem::perms::owner_all);
  return path;
}

TEST(Figures, AMissingOrFailingGnuplotIsAClearErrorAndNoPartialFiles) {
  // a run is refused before it simulates when there is no gnuplot
  const std::string dir = TempDir("figures_no_gnuplot");
  auto r = RunShell("FLOTILLA_GNUPLOT=/nonexistent/gnuplot " + Flotilla() + " run " + PaperScene() + " --out " + dir + " 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("FLOTILLA_GNUPLOT=/nonexistent/gnuplot is not an executable file"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("final err"), std::string::npos) << "refused before the run: " << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/trajectory.csv"));
  r = RunShell("PATH=/nonexistent " + Flotilla() + " run " + PaperScene() + " --out " + dir + " 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("gnuplot is not installed (Debian's gnuplot-nox"), std::string::npos) << r.out;
  // one without the cairo terminals: said at once, the run goes on and keeps its CSV and summary
  r = RunShell("FLOTILLA_GNUPLOT=/bin/false " + Flotilla() + " run " + PaperScene() + " --duration 1 --out " + dir + " 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("warning: cannot make figures: /bin/false does not draw PNG, PDF and SVG through cairo"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("the run goes on, without its figures"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(dir + "/trajectory.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/summary.json"));
  ExpectNoFigures(dir);
  // one that fails on the figures after the run: no figure, but the run's CSV and summary stay
  r = RunShell("FLOTILLA_GNUPLOT=" + FailingGnuplot() + " " + Flotilla() + " run " + PaperScene() + " --duration 1 --out " + dir + " 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("no figures: gnuplot failed on the figures"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cannot draw this"), std::string::npos) << "gnuplot's own words: " << r.out;
  EXPECT_NE(r.out.find("(flotilla plot " + dir + " draws them)"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(dir + "/trajectory.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/summary.json"));
  ExpectNoFigures(dir);
  // `plot` alike: nothing half-made
  const std::string copy = TempDir("figures_no_gnuplot_copy");
  std::filesystem::create_directories(copy);
  for (const char* f : {"trajectory.csv", "summary.json"}) std::filesystem::copy_file(PaperRun() + "/" + f, copy + "/" + f);
  const std::string scratch = TempDir("figures_scratch");
  std::filesystem::create_directories(scratch);
  r = RunShell("TMPDIR=" + scratch + " FLOTILLA_GNUPLOT=" + FailingGnuplot() + " " + Flotilla() + " plot " + copy + " 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  ExpectNoFigures(copy);
  EXPECT_TRUE(std::filesystem::is_empty(scratch)) << "gnuplot's scripts and files are removed";
}

TEST(Figures, TheSameRunGivesTheSameFilesWhateverTheUsersGnuplotSettings) {
  const std::string copy = TempDir("figures_same"), home = TempDir("figures_home");
  std::filesystem::create_directories(copy);
  std::filesystem::create_directories(home);
  for (const char* f : {"trajectory.csv", "summary.json"}) std::filesystem::copy_file(PaperRun() + "/" + f, copy + "/" + f);
  std::ofstream(home + "/.gnuplot") << "set decimalsign ','\nset linetype 1 lc rgb 'green'\n";
  const auto r = RunShell("HOME=" + home + " " + Flotilla() + " plot " + copy + " --figures png,svg,pdf 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* name : kRunFigures) {
    for (const char* ext : {".png", ".svg", ".pdf"}) {
      EXPECT_EQ(Read(copy + "/" + name + ext), Read(PaperRun() + "/" + name + ext)) << name << ext;
    }
  }
}

TEST(Figures, BadValuesAndCutsAtASampleAreNamed) {
  const std::string dir = TempDir("figures_values");
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(PaperRun() + "/summary.json", dir + "/summary.json");
  const std::string csv = Read(PaperRun() + "/trajectory.csv");
  // a cut between two samples (4 agents a sample): the samples end before the summary's run
  size_t at = 0;
  for (int line = 0; line < 1 + 4 * 300; ++line) at = csv.find('\n', at) + 1;
  { std::ofstream(dir + "/trajectory.csv", std::ios::binary) << csv.substr(0, at); }
  auto r = RunShell(Flotilla() + " plot " + dir + " 2>&1");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("is truncated (its samples end at t = 2.99 s, and its summary's run at 12 s)"), std::string::npos) << r.out;
  // a non-finite number: named with its line and column
  std::string bad = csv;
  const size_t row = bad.find('\n', bad.find('\n') + 1) + 1;  // line 3
  const size_t hx = [&] {
    size_t p = row;
    for (int comma = 0; comma < 9; ++comma) p = bad.find(',', p) + 1;
    return p;
  }();
  bad.replace(hx, bad.find(',', hx) - hx, "inf");
  { std::ofstream(dir + "/trajectory.csv", std::ios::binary) << bad; }
  r = RunShell(Flotilla() + " plot " + dir + " 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("trajectory.csv: line 3: hx is 'inf', not a finite number"), std::string::npos) << r.out;
  // every error exactly 0: the logarithmic figure falls back to a linear axis instead of failing
  std::string zero;
  std::istringstream lines(csv);
  for (std::string line; std::getline(lines, line);) {
    if (zero.empty()) {
      zero = line + "\n";
      continue;
    }
    std::vector<std::string> f;
    std::stringstream fields(line + ",");
    for (std::string x; std::getline(fields, x, ',');) f.push_back(x);
    f[13] = "0";
    for (size_t i = 0; i < f.size(); ++i) zero += (i ? "," : "") + f[i];
    zero += "\n";
  }
  { std::ofstream(dir + "/trajectory.csv", std::ios::binary) << zero; }
  r = RunShell(Flotilla() + " plot " + dir + " 2>&1");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(std::filesystem::exists(dir + "/errors_log.png"));
  r = RunShell(Flotilla() + " plot " + dir + " --figures png, 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("'png,' ends with a comma"), std::string::npos) << r.out;
}

TEST(Figures, ARunRemovesEveryEarlierFigure) {
  const std::string dir = TempDir("figures_stale");
  ASSERT_EQ(RunShell(Flotilla() + " run " + PaperScene() + " --duration 1 --out " + dir).exit_code, 0);
  ASSERT_EQ(RunShell(Flotilla() + " plot " + dir + " --figures svg").exit_code, 0);
  ASSERT_TRUE(std::filesystem::exists(dir + "/errors.svg"));
  ASSERT_EQ(RunShell(Flotilla() + " run " + PaperScene() + " --duration 0.5 --no-plots --out " + dir).exit_code, 0);
  ExpectNoFigures(dir);  // neither the run's PNGs nor plot's SVGs describe this run
}

TEST(Figures, SeveralRunsOverlayTheirErrorCurves) {
  const std::string a = TempDir("figures_law1"), b = TempDir("figures_law2"), out = TempDir("figures_comparison");
  ASSERT_EQ(RunShell(Flotilla() + " run " + PaperScene() + " --duration 6 --no-plots --out " + a).exit_code, 0);
  ASSERT_EQ(RunShell(Flotilla() + " run " + PaperScene() + " --duration 6 --no-plots --law no-velocity --out " + b).exit_code, 0);
  const auto r = RunShell(Flotilla() + " plot " + a + " " + b + " --out " + out + " --figures svg,png 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* name : {"comparison_errors", "comparison_errors_log"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + std::string(name) + ".png")) << name;
    const std::string svg = Read(out + "/" + std::string(name) + ".svg");
    for (const std::string label : {"figures_law1 (velocity): usv3", "figures_law2 (no-velocity): usv4"}) {
      EXPECT_NE(svg.find(label), std::string::npos) << name << ": " << label;
    }
  }
  ExpectNoFigures(a);  // the runs' own directories are left alone
}

TEST(Figures, AdaptiveManeuveringAndActuatedRunsGetTheirFigures) {
  struct Case {
    std::string scene, figure;
  };
  const std::string actuated = testing::WriteTempXml(testing::ShippedSceneWith(
      "paper_four_usv.xml", "<custom>",
      "<custom><numeric name=\"flotilla/actuators/F_max\" data=\"300\"/><numeric name=\"flotilla/actuators/F_min\" data=\"-300\"/>"));
  for (const Case& c : {Case{testing::SourceDir() + "/scenes/paper_adaptive.xml", "gamma"},
                        Case{testing::SourceDir() + "/scenes/paper_turning.xml", "shape_error"}, Case{actuated, "saturation"}}) {
    const std::string out = TempDir("figures_" + c.figure);
    const auto r = RunShell(Flotilla() + " run " + c.scene + " --duration 4 --out " + out + " 2>&1");
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const std::string png = out + "/" + c.figure + ".png";
    ASSERT_TRUE(std::filesystem::exists(png)) << c.figure;
    const nlohmann::json stream = Probe(png, false);
    const Colours colours = Count(DecodeRgb(png, 0, 1050, stream["height"].get<int>()));
    EXPECT_GT(colours.blue, 200) << c.figure << ": a curve is drawn";
  }
}

// Issue 25, 5: a gnuplot that never returns is stopped at the time limit, with its children, and
// the run keeps its CSV and summary; a bad limit is refused before the run.
TEST(Figures, AGnuplotThatNeverReturnsIsStopped) {
  const std::string hang = TempDir("hanging_gnuplot.sh");
  const std::string pidfile = TempDir("hanging_gnuplot.pid");
  std::ofstream(hang) << "#!/bin/sh\ngrep -q 'set output' \"$2\" && { echo $$ > " << pidfile << "; exec sleep 1000; }\nexec gnuplot \"$@\"\n";
  std::filesystem::permissions(hang, std::filesystem::perms::owner_all);
  const std::string dir = TempDir("figures_hang");
  auto r = RunShell("FLOTILLA_GNUPLOT_TIMEOUT_S=1.5 FLOTILLA_GNUPLOT=" + hang + " timeout -s KILL 60 " + Flotilla() + " run " +
                    PaperScene() + " --duration 1 --out " + dir + " 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("within 1.5 s and was stopped (FLOTILLA_GNUPLOT_TIMEOUT_S sets the limit)"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(dir + "/trajectory.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/summary.json"));
  ExpectNoFigures(dir);
  std::string pid = Read(pidfile);
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  ASSERT_FALSE(pid.empty());
  EXPECT_NE(RunShell("kill -0 " + pid + " 2>/dev/null").exit_code, 0) << "gnuplot's sleep still runs";
  r = RunShell("FLOTILLA_GNUPLOT_TIMEOUT_S=1.5 FLOTILLA_GNUPLOT=" + hang + " timeout -s KILL 60 " + Flotilla() + " plot " + dir + " 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("and was stopped"), std::string::npos) << r.out;
  ExpectNoFigures(dir);
  for (const char* bad : {"0", "-1", "abc", "nan"}) {
    r = RunShell(std::string("FLOTILLA_GNUPLOT_TIMEOUT_S=") + bad + " " + Flotilla() + " run " + PaperScene() + " --out " +
                 TempDir("figures_bad_timeout") + " 2>&1");
    EXPECT_EQ(r.exit_code, 1) << r.out;
    EXPECT_NE(r.out.find(std::string("FLOTILLA_GNUPLOT_TIMEOUT_S='") + bad + "' is not a time limit"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("final err"), std::string::npos) << "refused before the run: " << r.out;
  }
}

// Issue 25, 7: plot locks the run's directory before it reads it, so a run there cannot slip in
// between: with the directory in use, plot says so and reads nothing (here a broken CSV it would
// otherwise have complained of).
TEST(Figures, PlotLocksTheDirectoryBeforeReadingIt) {
  const std::string copy = TempDir("figures_locked");
  std::filesystem::create_directories(copy);
  std::filesystem::copy_file(PaperRun() + "/summary.json", copy + "/summary.json");
  std::ofstream(copy + "/trajectory.csv") << "not,a,trajectory\n";
  // a run holding the lock: flock(1) on the directory's lock file while plot runs
  const auto r = RunShell("flock " + copy + "/.flotilla.lock " + Flotilla() + " plot " + copy + " 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("is in use by another flotilla run"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("not,a,trajectory"), std::string::npos) << "read before locking: " << r.out;
  EXPECT_EQ(r.out.find("header"), std::string::npos) << "read before locking: " << r.out;
  // inputs are held for reading only: a read-only run directory of another's plots, two plots of
  // it may run at once, and a run into it meanwhile is refused
  const std::string other = TempDir("figures_compare_out");
  std::filesystem::create_directories(other);
  const auto both = RunShell("flock -s " + PaperRun() + "/.flotilla.lock " + Flotilla() + " plot " + PaperRun() + " " + PaperRun() +
                             " --out " + other + " 2>&1");
  EXPECT_EQ(both.exit_code, 0) << "a shared hold and the same directory twice: " << both.out;
  const auto run = RunShell("flock -s " + PaperRun() + "/.flotilla.lock " + Flotilla() + " run " + PaperScene() + " --out " +
                            PaperRun() + " --duration 0.1 --no-plots 2>&1");
  EXPECT_EQ(run.exit_code, 1) << run.out;
  EXPECT_NE(run.out.find("is in use by another flotilla run"), std::string::npos) << run.out;
}

}  // namespace
}  // namespace flotilla
