// libFuzzer target: the input bytes are the text of a scene file (MJCF). It is loaded the way
// `flotilla check` loads it: Scene::Load, then the check report as text and as JSON.
//
// A clean error (any std::exception: SceneError, MuJoCo's error through our handler, JSON's) is a
// pass. A crash, a sanitizer report, a timeout or running out of memory is a finding.
//
// The input is written to <private temp dir>/scenes/input.xml, beside a link
// <private temp dir>/models -> <source>/models, so that the shipped scenes'
// <include file="../models/..."/> resolve (as tests/test_support.cc does). Set FLOTILLA_MODELS_DIR
// to use another models/ folder, FLOTILLA_FUZZ_VERBOSE=1 to see MuJoCo's warnings and the errors.
#include <mujoco/mujoco.h>
#include <sys/stat.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>

#include "flotilla/check_report.h"
#include "flotilla/hydrodynamics.h"
#include "flotilla/scene.h"

namespace {

std::filesystem::path g_dir;   // the private temporary directory
std::string g_scene;           // g_dir/scenes/input.xml
bool g_verbose = false;

void QuietWarning(const char*) {}

void RemoveTempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(g_dir, ignored);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  flotilla::InstallMujocoErrorHandlers();
  g_verbose = std::getenv("FLOTILLA_FUZZ_VERBOSE") != nullptr;
  if (!g_verbose) mju_user_warning = QuietWarning;  // MuJoCo's warnings would drown libFuzzer's log

  const char* models = std::getenv("FLOTILLA_MODELS_DIR");
  const std::filesystem::path models_dir = models ? models : FLOTILLA_MODELS_DIR;
  if (!std::filesystem::is_directory(models_dir)) {
    std::fprintf(stderr, "scene_fuzzer: no models folder at %s (set FLOTILLA_MODELS_DIR)\n",
                 models_dir.c_str());
    std::abort();
  }
  std::string pattern = (std::filesystem::temp_directory_path() / "flotilla_fuzz.XXXXXX").string();
  if (!mkdtemp(pattern.data())) {
    std::perror("scene_fuzzer: mkdtemp");
    std::abort();
  }
  g_dir = pattern;
  std::filesystem::create_directory(g_dir / "scenes");
  std::filesystem::create_directory_symlink(std::filesystem::absolute(models_dir), g_dir / "models");
  // what a hostile scene may point at beside itself: FIFOs (opening one blocks), a directory, and
  // an OBJ whose material library is a FIFO (a refusal is a pass, a hang a finding)
  for (const char* fifo : {"fifo.xml", "fifo.stl", "fifo.png", "fifo.obj", "fifo.mtl", "fifo"}) {
    if (mkfifo((g_dir / "scenes" / fifo).c_str(), 0600) != 0) {
      std::perror("scene_fuzzer: mkfifo");
      std::abort();
    }
  }
  std::filesystem::create_directory(g_dir / "scenes" / "dir.stl");
  if (FILE* obj = std::fopen((g_dir / "scenes" / "tri.obj").c_str(), "w")) {
    std::fputs("mtllib fifo.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n", obj);
    std::fclose(obj);
  }
  g_scene = (g_dir / "scenes" / "input.xml").string();
  std::atexit(RemoveTempDir);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FILE* file = std::fopen(g_scene.c_str(), "wb");
  if (!file) {
    std::perror("scene_fuzzer: cannot write the scene file");
    std::abort();
  }
  if (size > 0 && std::fwrite(data, 1, size, file) != size) std::abort();
  std::fclose(file);

  try {
    const flotilla::Scene scene = flotilla::Scene::Load(g_scene);
    const nlohmann::json report = flotilla::CheckReport(scene, 0);
    const std::string text = flotilla::CheckText(report);
    const std::string json = report.dump();
    if (g_verbose) std::fprintf(stderr, "scene_fuzzer: loaded, %zu + %zu bytes of report\n", text.size(), json.size());
  } catch (const std::exception& e) {
    if (g_verbose) std::fprintf(stderr, "scene_fuzzer: clean error: %s\n", e.what());
  }
  return 0;
}
