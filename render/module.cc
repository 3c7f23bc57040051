// The renderer as the render module gives it (render_api.h), and to programs that link it.
#include "flotilla/formation_video.h"
#include "flotilla/render_api.h"

namespace flotilla {
namespace {

std::unique_ptr<VideoOutput> MakeVideo(const Scene& scene, const std::string& path, const VideoSettings& settings,
                                       const std::string& law, double duration) {
  return std::make_unique<VideoSink>(scene, path, settings, law, duration);
}

const Renderer kRenderer{kRendererAbi, CheckVideoSettings, MakeVideo};

}  // namespace

const Renderer& LinkedRenderer() { return kRenderer; }

}  // namespace flotilla

extern "C" __attribute__((visibility("default"))) const flotilla::Renderer* flotilla_renderer() {
  return &flotilla::LinkedRenderer();
}
