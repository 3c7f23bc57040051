// What the app and studies need of the renderer, without linking it: OSMesa (with LLVM) and
// FFmpeg's libraries are some 130 shared libraries, which cost every start of the program
// (flotilla --help took 40 ms). They are loaded with the render module, on the first video or
// plot. A program that links flotilla_render itself (the Python module, tests) says so with
// UseRenderer(LinkedRenderer()) and nothing is loaded.
#ifndef FLOTILLA_RENDER_API_H_
#define FLOTILLA_RENDER_API_H_

#include <memory>
#include <string>

#include "flotilla/output_file.h"
#include "flotilla/runner.h"
#include "flotilla/scene.h"

namespace flotilla {

struct VideoSettings {
  int width = 1280, height = 720, fps = 30;
  std::string encoder = "libx264";  // libavcodec encoder name
  std::string preset = "veryfast";
  int crf = 23;

  // sizes and rates outside these are refused before anything is rendered
  static constexpr int kMinSize = 16, kMaxWidth = 7680, kMaxHeight = 4320, kMaxFps = 240;
  // what is wrong, naming the option, or ""
  std::string Problem() const;
};

// A run's MP4, fed samples as the run goes (see VideoSink).
class VideoOutput : public SampleSink {
 public:
  virtual void Finish() = 0;  // renders what is queued, completes the MP4 in its temporary file
  virtual void Commit() = 0;  // the MP4 appears only now
  virtual long frames() const = 0;
};

struct Renderer {
  int abi = 0;  // kRendererAbi of the build that made it
  // size, rate, and that the encoder opens; throws std::invalid_argument naming what is wrong
  void (*check_video_settings)(const VideoSettings& settings) = nullptr;
  std::unique_ptr<VideoOutput> (*video)(const Scene& scene, const std::string& path, const VideoSettings& settings,
                                        const std::string& law, double duration) = nullptr;
};

// the layout both sides must agree on
constexpr int kRendererAbi = 1000 * static_cast<int>(sizeof(Renderer)) + static_cast<int>(sizeof(VideoSettings));

// The renderer: UseRenderer's, else the render module, loaded on the first call (OpenModule;
// FLOTILLA_RENDER_MODULE names another file). Throws std::runtime_error naming the file and
// what the loader said.
const Renderer& GetRenderer();
// throws GetRenderer's error now when the module's file is missing (it would load later)
void CheckRendererExists();
void UseRenderer(const Renderer& linked);
// the module's file name, for messages and the build
constexpr const char* kRenderModuleName = "libflotilla_render_module.so";

// defined in flotilla_render, for programs that link it
const Renderer& LinkedRenderer();

}  // namespace flotilla

#endif  // FLOTILLA_RENDER_API_H_
