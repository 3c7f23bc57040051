// Videos and plots as a user gets them from `flotilla run --video`, checked with ffprobe/ffmpeg.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.h"

namespace flotilla {
namespace {

using testing::RunShell;

std::string Flotilla() { return FLOTILLA_BINARY; }
std::string PaperScene() { return testing::SourceDir() + "/scenes/paper_four_usv.xml"; }
std::string TempDir(const std::string& name) {
  const std::string dir = std::filesystem::temp_directory_path() / ("flotilla_render_" + std::to_string(getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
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

TEST(Plots, ValidPngsOfTheStatedSizeAndNotBlank) {
  const std::string out = TempDir("plots");
  const auto r = RunShell(Flotilla() + " run " + PaperScene() + " --out " + out + " --duration 5");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* name : {"trajectories.png", "errors.png"}) {
    const std::string png = out + "/" + name;
    const nlohmann::json stream = Probe(png, false);
    EXPECT_EQ(stream["codec_name"], "png") << name;
    EXPECT_EQ(stream["width"], 1280) << name;
    EXPECT_EQ(stream["height"], 960) << name;
    std::ifstream in(png, std::ios::binary);
    char magic[8];
    in.read(magic, 8);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG");
    const Colours c = Count(DecodeRgb(png, 0, 1280, 960));
    EXPECT_GT(c.distinct, 4) << name;
    EXPECT_GT(c.non_white, 1280 * 960 / 100) << name << ": axes, labels and lines cover over 1 %";
    if (std::string(name) == "trajectories.png") {
      EXPECT_GT(c.red, 200) << "leaders' paths";
      EXPECT_GT(c.blue, 200) << "followers' paths";
    }
  }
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
                             " --duration 400 --video > /dev/null 2>&1 & pid=$!; "
                             "for i in $(seq 300); do f=$(ls " + out + "/.trajectory.csv.*.flotilla-tmp 2>/dev/null); "
                             "[ -n \"$f\" ] && [ $(wc -l < $f) -gt 40 ] && break; sleep 0.05; done; "
                             "kill -INT $pid; wait $pid; echo code=$?";
  const auto r = RunShell("bash -c 'set -m; " + script + "'");  // job control: SIGINT not ignored
  EXPECT_NE(r.out.find("code=130"), std::string::npos) << r.out;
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
  for (const std::string& arguments : {std::string("--help"), "check " + PaperScene(),
                                       "run " + PaperScene() + " --duration 0.5 --no-plots --out " + TempDir("noplots")}) {
    const std::string loaded = LoadedLibraries(arguments);
    EXPECT_NE(loaded.find("libmujoco"), std::string::npos) << arguments << "\n" << loaded;
    for (const char* library : {"libOSMesa", "libavcodec", "libLLVM", "libmpi", "flotilla_render_module"}) {
      EXPECT_EQ(loaded.find(library), std::string::npos) << arguments << " loads " << library;
    }
  }
  const std::string dir = TempDir("plots");
  const std::string loaded = LoadedLibraries("run " + PaperScene() + " --duration 0.5 --out " + dir);
  EXPECT_NE(loaded.find("flotilla_render_module"), std::string::npos) << loaded;
  EXPECT_NE(loaded.find("libOSMesa"), std::string::npos) << loaded;
  EXPECT_TRUE(std::filesystem::exists(dir + "/trajectories.png"));
}

TEST(RenderModule, AMissingModuleIsAClearErrorAndLeavesNoOutputs) {
  const std::string dir = TempDir("missing");
  // refused before the run, not after it (40 s here)
  const auto r = RunShell("FLOTILLA_RENDER_MODULE=/nonexistent/librender.so " + Flotilla() + " run " + PaperScene() +
                          " --out " + dir + " 2>&1");
  EXPECT_EQ(r.out.find("final err"), std::string::npos) << r.out;
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("cannot load libflotilla_render_module.so: /nonexistent/librender.so: no such file"), std::string::npos)
      << r.out;
  for (const char* name : {"trajectory.csv", "summary.json", "trajectories.png"}) {
    EXPECT_FALSE(std::filesystem::exists(dir + "/" + name)) << name;
  }
  // without plots the renderer is not needed
  const auto plain = RunShell("FLOTILLA_RENDER_MODULE=/nonexistent/librender.so " + Flotilla() + " run " + PaperScene() +
                              " --duration 0.5 --no-plots --out " + dir + " 2>&1");
  EXPECT_EQ(plain.exit_code, 0) << plain.out;
}

}  // namespace
}  // namespace flotilla
