#include "flotilla/offscreen.h"

#include "flotilla/mujoco_call.h"

#include <GL/osmesa.h>

#include <cstring>
#include <stdexcept>
#include <string>

namespace flotilla {

struct OffscreenContext::Impl {
  OSMesaContext osmesa = nullptr;
  std::vector<unsigned char> buffer;  // OSMesa's window buffer; MuJoCo draws to its own FBO
};

OffscreenContext::OffscreenContext(const mjModel* m, int width, int height, int fontscale)
    : impl_(std::make_unique<Impl>()), width_(width), height_(height) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("image size must be positive");
  // a compatibility-profile context: MuJoCo 2.2.2 needs the fixed-function pipeline
  impl_->osmesa = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!impl_->osmesa) throw std::runtime_error("OSMesa: cannot create an offscreen OpenGL context");
  impl_->buffer.resize(static_cast<size_t>(width) * height * 4);
  if (!OSMesaMakeCurrent(impl_->osmesa, impl_->buffer.data(), GL_UNSIGNED_BYTE, width, height)) {
    OSMesaDestroyContext(impl_->osmesa);
    throw std::runtime_error("OSMesa: cannot make the context current");
  }
  // MuJoCo sizes its offscreen buffer from the model: give it exactly this image, no multisampling
  mjModel* sized = nullptr;
  try {
    CallMujoco([m, &sized] { sized = mj_copyModel(nullptr, m); });
  } catch (...) {
    OSMesaDestroyContext(impl_->osmesa);
    throw;
  }
  sized->vis.global.offwidth = width;
  sized->vis.global.offheight = height;
  sized->vis.quality.offsamples = 0;
  sized->vis.quality.shadowsize = 64;  // shadows are off; the default 4096^2 map costs 64 MB
  mjr_defaultContext(&context_);
  mjrContext* context = &context_;
  try {
    CallMujoco([sized, context, fontscale] { mjr_makeContext(sized, context, fontscale); });
  } catch (...) {
    mj_deleteModel(sized);
    mjr_freeContext(&context_);
    OSMesaDestroyContext(impl_->osmesa);
    throw;
  }
  mj_deleteModel(sized);
  try {
    CallMujoco([context] { mjr_setBuffer(mjFB_OFFSCREEN, context); });
  } catch (...) {
    mjr_freeContext(&context_);
    OSMesaDestroyContext(impl_->osmesa);
    throw;
  }
  if (context_.currentBuffer != mjFB_OFFSCREEN) {
    mjr_freeContext(&context_);
    OSMesaDestroyContext(impl_->osmesa);
    throw std::runtime_error("MuJoCo: offscreen rendering is not supported by this OpenGL context");
  }
}

OffscreenContext::~OffscreenContext() {
  mjr_freeContext(&context_);
  OSMesaDestroyContext(impl_->osmesa);
}

void OffscreenContext::ReadRgb(std::vector<uint8_t>* rgb) {
  const size_t row = static_cast<size_t>(width_) * 3;
  bottom_up_.resize(row * height_);
  rgb->resize(row * height_);
  unsigned char* pixels = bottom_up_.data();
  const mjrRect where = viewport();
  const mjrContext* context = &context_;
  CallMujoco([pixels, where, context] { mjr_readPixels(pixels, nullptr, where, context); });
  // OpenGL rows run bottom-up
  for (int y = 0; y < height_; ++y) {
    std::memcpy(rgb->data() + row * y, bottom_up_.data() + row * (height_ - 1 - y), row);
  }
}

}  // namespace flotilla
