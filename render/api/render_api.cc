#include "flotilla/render_api.h"

#include <mutex>
#include <stdexcept>

#include "flotilla/module_loader.h"

namespace flotilla {
namespace {

std::mutex g_mutex;
const Renderer* g_renderer = nullptr;

const Renderer* Load() {
  using Entry = const Renderer* (*)();
  const auto entry = reinterpret_cast<Entry>(OpenModule(kRenderModuleName, "FLOTILLA_RENDER_MODULE", "flotilla_renderer"));
  const Renderer* renderer = entry();
  if (!renderer || renderer->abi != kRendererAbi) {
    throw std::runtime_error(std::string(kRenderModuleName) + ": is a render module of another Flotilla build");
  }
  return renderer;
}

}  // namespace

std::string VideoSettings::Problem() const {
  if (width < kMinSize || width > kMaxWidth || height < kMinSize || height > kMaxHeight) {
    return "video size " + std::to_string(width) + "x" + std::to_string(height) + " is outside " +
           std::to_string(kMinSize) + "x" + std::to_string(kMinSize) + " to " + std::to_string(kMaxWidth) + "x" +
           std::to_string(kMaxHeight);
  }
  if (width % 2 || height % 2) {
    return "video size " + std::to_string(width) + "x" + std::to_string(height) +
           " must be even in both directions for yuv420p";
  }
  if (fps < 1 || fps > kMaxFps) return "video frame rate " + std::to_string(fps) + " is outside 1 to " + std::to_string(kMaxFps);
  return {};
}

const Renderer& GetRenderer() {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (!g_renderer) g_renderer = Load();
  return *g_renderer;
}

void CheckRendererExists() {
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    if (g_renderer) return;
  }
  CheckModuleExists(kRenderModuleName, "FLOTILLA_RENDER_MODULE");
}

void UseRenderer(const Renderer& linked) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_renderer = &linked;
}

}  // namespace flotilla
