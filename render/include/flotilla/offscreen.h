// An OSMesa (software) OpenGL context with MuJoCo's renderer on it: no display, no GPU.
#ifndef FLOTILLA_OFFSCREEN_H_
#define FLOTILLA_OFFSCREEN_H_

#include <mujoco/mujoco.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace flotilla {

class OffscreenContext {
 public:
  // Makes a width x height context current on this thread and an mjrContext for m rendering
  // into MuJoCo's offscreen buffer, sized to the image whatever the model's
  // <visual><global offwidth offheight> say. Throws when OSMesa fails.
  OffscreenContext(const mjModel* m, int width, int height, int fontscale = mjFONTSCALE_150);
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  mjrContext* context() { return &context_; }
  mjrRect viewport() const { return {0, 0, width_, height_}; }
  int width() const { return width_; }
  int height() const { return height_; }
  // the offscreen buffer as RGB rows, top row first
  void ReadRgb(std::vector<uint8_t>* rgb);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  mjrContext context_;
  int width_, height_;
  std::vector<uint8_t> bottom_up_;
};

}  // namespace flotilla

#endif  // FLOTILLA_OFFSCREEN_H_
