#include "flotilla/formation_video.h"

#include <cxxabi.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <future>
#include <stdexcept>

namespace flotilla {
namespace {

constexpr float kLeaderRgba[4] = {0.85f, 0.15f, 0.15f, 1};
constexpr float kFollowerRgba[4] = {0.15f, 0.3f, 0.9f, 1};
constexpr float kLeaderTrail[4] = {0.9f, 0.35f, 0.35f, 1};
constexpr float kFollowerTrail[4] = {0.3f, 0.45f, 0.95f, 1};
constexpr float kTriangleRgba[4] = {0.15f, 0.15f, 0.15f, 1};
constexpr float kDesiredRgba[4] = {0.1f, 0.75f, 0.25f, 1};
constexpr double kLineHeight = 0.25;  // lines float just above the hulls' waterline

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};

bool AddLine(mjvScene* scn, const Vec2& a, const Vec2& b, const float rgba[4], double width) {
  if (scn->ngeom >= scn->maxgeom) return false;
  mjvGeom* g = scn->geoms + scn->ngeom++;
  mjv_initGeom(g, mjGEOM_LINE, nullptr, nullptr, nullptr, rgba);
  mjv_makeConnector(g, mjGEOM_LINE, width, a.x(), a.y(), kLineHeight, b.x(), b.y(), kLineHeight);
  g->category = mjCAT_DECOR;
  return true;
}

bool AddMarker(mjvScene* scn, const Vec2& p, double radius, const float rgba[4]) {
  if (scn->ngeom >= scn->maxgeom) return false;
  mjvGeom* g = scn->geoms + scn->ngeom++;
  const mjtNum size[3] = {radius, radius, radius};
  const mjtNum pos[3] = {p.x(), p.y(), kLineHeight};
  mjv_initGeom(g, mjGEOM_SPHERE, size, pos, nullptr, rgba);
  g->category = mjCAT_DECOR;
  return true;
}

}  // namespace

struct FormationRenderer::Impl {
  const Scene& scene;
  std::unique_ptr<mjModel, ModelDeleter> model;
  mjData* data = nullptr;
  std::unique_ptr<OffscreenContext> gl;
  mjvScene scn;
  mjvCamera camera;
  mjvOption option;
  std::string law;
  size_t trail_points;
  std::vector<std::deque<Vec2>> trails;
  static constexpr size_t kTrailStride = 3;
  size_t frames = 0;
  bool camera_ready = false;

  Impl(const Scene& s, int width, int height, const std::string& l, int trail)
      : scene(s), law(l) {
    const mjModel* source = s.model();
    mjModel* copy = nullptr;
    CallMujoco([source, &copy] { copy = mj_copyModel(nullptr, source); });
    model.reset(copy);
    // software rendering: no shadows or reflections (and no multisampling, see OffscreenContext)
    // colour the hulls by role, as in the paper's figures
    for (size_t a = 0; a < s.vessels().size(); ++a) {
      const int body = s.model_body(a);
      const float* rgba = s.agents()[a].role == Role::kLeader ? kLeaderRgba : kFollowerRgba;
      for (int g = model->body_geomadr[body]; g < model->body_geomadr[body] + model->body_geomnum[body]; ++g) {
        std::memcpy(model->geom_rgba + 4 * g, rgba, sizeof(float) * 4);
      }
    }
    const mjModel* m = model.get();
    mjData* d = nullptr;
    CallMujoco([m, &d] { d = mj_makeData(m); });
    data = d;
    gl = std::make_unique<OffscreenContext>(model.get(), width, height);
    const size_t n = s.agents().size();
    trail_points = std::max<size_t>(20, std::min<size_t>(static_cast<size_t>(trail), 20000 / std::max<size_t>(n, 1)));
    trails.resize(n);
    const int maxgeom = model->ngeom + static_cast<int>(n * (trail_points + 2) + 3 * s.formation().triangles().size()) + 100;
    mjv_defaultScene(&scn);
    mjvScene* scene_out = &scn;
    CallMujoco([m, scene_out, maxgeom] { mjv_makeScene(m, scene_out, maxgeom); });
    scn.flags[mjRND_SHADOW] = 0;
    scn.flags[mjRND_REFLECTION] = 0;
    scn.flags[mjRND_SKYBOX] = 0;
    mjv_defaultOption(&option);
    option.flags[mjVIS_LIGHT] = 0;
    mjv_defaultCamera(&camera);
    camera.type = mjCAMERA_FREE;
    camera.azimuth = 90;
    camera.elevation = -55;
  }

  ~Impl() {
    mjv_freeScene(&scn);
    gl.reset();
    mj_deleteData(data);
  }

  // a camera above the fleet at an angle, far enough to hold every hand point and target
  void FollowFleet(const std::vector<AgentSample>& samples) {
    Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
    for (const AgentSample& s : samples) {
      lo = lo.cwiseMin(s.motion.hand_point).cwiseMin(s.desired);
      hi = hi.cwiseMax(s.motion.hand_point).cwiseMax(s.desired);
    }
    const Vec2 centre = (lo + hi) / 2, extent = (hi - lo).cwiseMax(1.0) + Vec2(6, 6);
    const double aspect = static_cast<double>(gl->width()) / gl->height();
    const double half_fov = model->vis.global.fovy * M_PI / 360;
    const double needed = std::max(extent.x() / aspect, extent.y() * std::sin(55 * M_PI / 180)) / (2 * std::tan(half_fov));
    const double distance = 1.15 * needed;
    // ease the camera so it glides rather than jumps
    const double blend = camera_ready ? 0.08 : 1.0;
    camera.lookat[0] += blend * (centre.x() - camera.lookat[0]);
    camera.lookat[1] += blend * (centre.y() - 0.1 * extent.y() - camera.lookat[1]);
    camera.lookat[2] = 0;
    camera.distance += blend * (distance - camera.distance);
    camera_ready = true;
  }

  void Render(double t, const std::vector<AgentSample>& samples, std::vector<uint8_t>* rgb) {
    // pose the model from the samples
    for (size_t a = 0; a < samples.size(); ++a) {
      const AgentMotion& m = samples[a].motion;
      SetVesselState(model.get(), data, scene.vessels()[a], {m.x, m.y, m.psi, m.u, m.v, m.r});
      // a point every kTrailStride frames (each segment is a geom that llvmpipe draws on its own)
      auto& trail = trails[a];
      if (frames % kTrailStride == 0) trail.push_back(m.hand_point);
      if (trail.size() > trail_points / kTrailStride) trail.pop_front();
    }
    ++frames;
    const mjModel* m = model.get();
    mjData* d = data;
    CallMujoco([m, d] {
      mj_kinematics(m, d);
      mj_camlight(m, d);
    });
    FollowFleet(samples);
    mjvOption* opt = &option;
    mjvCamera* cam = &camera;
    mjvScene* out = &scn;
    CallMujoco([m, d, opt, cam, out] { mjv_updateScene(m, d, opt, nullptr, cam, mjCAT_ALL, out); });

    // trails, triangles between hand points, desired hand points
    double worst = 0;
    for (size_t a = 0; a < samples.size(); ++a) {
      const bool leader = scene.agents()[a].role == Role::kLeader;
      const auto& trail = trails[a];
      for (size_t k = 1; k < trail.size(); ++k) AddLine(&scn, trail[k - 1], trail[k], leader ? kLeaderTrail : kFollowerTrail, 2);
      if (!trail.empty()) AddLine(&scn, trail.back(), samples[a].motion.hand_point, leader ? kLeaderTrail : kFollowerTrail, 2);
      if (!leader) {
        AddMarker(&scn, samples[a].desired, 0.3, kDesiredRgba);
        worst = std::max(worst, samples[a].error);
      }
    }
    for (const Triangle& tri : scene.formation().triangles()) {
      const Vec2 &hi = samples[tri.i].motion.hand_point, &hj = samples[tri.j].motion.hand_point,
                 &hk = samples[tri.k].motion.hand_point;
      AddLine(&scn, hi, hj, kTriangleRgba, 2);
      AddLine(&scn, hj, hk, kTriangleRgba, 2);
      AddLine(&scn, hk, hi, kTriangleRgba, 2);
    }

    const mjrRect viewport = gl->viewport();
    const mjrContext* context = gl->context();
    char left[256], right[256];
    std::snprintf(left, sizeof(left), "time\nlaw\nlargest follower error");
    std::snprintf(right, sizeof(right), "%.2f s\n%s\n%.4f m", t, law.c_str(), worst);
    const char* l = left;
    const char* r = right;
    CallMujoco([viewport, out, context, l, r] {
      mjr_render(viewport, out, context);
      mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, l, r, context);
    });
    gl->ReadRgb(rgb);
  }
};

FormationRenderer::FormationRenderer(const Scene& scene, int width, int height, const std::string& law, int trail_points)
    : impl_(std::make_unique<Impl>(scene, width, height, law, trail_points)) {}
FormationRenderer::~FormationRenderer() = default;
void FormationRenderer::Render(double t, const std::vector<AgentSample>& samples, std::vector<uint8_t>* rgb) {
  impl_->Render(t, samples, rgb);
}

namespace {
constexpr size_t kQueuedFrames = 4;  // enough to keep the renderer busy, little memory for big fleets
}  // namespace

VideoSink::VideoSink(const Scene& scene, const std::string& path, const VideoSettings& settings,
                     const std::string& law, double duration)
    : settings_(settings),
      total_frames_(std::max(1L, std::lround(duration * settings.fps))),  // at least the t = 0 frame
      writer_(path, settings) {
  // the renderer is made on its thread, which its GL context is current on; its errors show here
  thread_ = std::thread([this, &scene, law] { RenderLoop(scene, law); });
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return started_ || done_; });
  if (error_) {
    lock.unlock();
    thread_.join();
    std::rethrow_exception(error_);
  }
}

VideoSink::~VideoSink() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.clear();  // without Finish() the MP4 is dropped: no point drawing what is queued
  }
  Stop();
}

void VideoSink::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void VideoSink::RenderLoop(const Scene& scene, const std::string& law) {
  try {
    FormationRenderer renderer(scene, settings_.width, settings_.height, law);
    std::vector<uint8_t> rgb;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      started_ = true;
    }
    changed_.notify_all();
    for (;;) {
      Frame frame;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [&] { return !queue_.empty() || closing_; });
        if (queue_.empty()) break;  // closing, and all drawn
        frame = std::move(queue_.front());
        queue_.pop_front();
      }
      changed_.notify_all();  // room in the queue
      renderer.Render(frame.t, frame.samples, &rgb);
      writer_.Push(&rgb);
    }
  } catch (abi::__forced_unwind&) {
    throw;  // a thread being ended: never swallowed
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = std::current_exception();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  changed_.notify_all();
}

void VideoSink::Write(double t, const std::vector<AgentSample>& samples) {
  // frame k shows time k / fps: drawn from the first sample at or after it
  while (queued_frames_ < total_frames_ && static_cast<double>(queued_frames_) / settings_.fps <= t + 1e-9) {
    Frame frame{static_cast<double>(queued_frames_) / settings_.fps, samples};
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return queue_.size() < kQueuedFrames || done_; });
    if (error_) std::rethrow_exception(error_);
    if (done_) throw std::logic_error("the video renderer stopped early");
    queue_.push_back(std::move(frame));
    ++queued_frames_;
    lock.unlock();
    changed_.notify_all();
  }
}

void VideoSink::Finish() {
  Stop();
  if (error_) std::rethrow_exception(error_);
  writer_.Finish();
}

}  // namespace flotilla
