#include "flotilla/formation_video.h"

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

// a round tick interval: 1, 2, 2.5, 4 or 5 times a power of ten, at least x
double NiceStep(double x) {
  const double decade = std::pow(10.0, std::floor(std::log10(x)));
  for (double m : {1.0, 2.0, 2.5, 4.0, 5.0, 10.0}) {
    if (m * decade >= x) return m * decade;
  }
  return 10 * decade;
}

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
      SetVesselKinematics(model.get(), data, scene.vessels()[a], {m.x, m.y, m.psi, m.u, m.v, m.r});
      // a point every kTrailStride frames (each segment is a geom that llvmpipe draws on its own)
      auto& trail = trails[a];
      if (frames % kTrailStride == 0) trail.push_back(m.hand_point);
      if (trail.size() > trail_points / kTrailStride) trail.pop_front();
    }
    ++frames;
    mj_kinematics(model.get(), data);
    mj_camlight(model.get(), data);
    FollowFleet(samples);
    mjv_updateScene(model.get(), data, &option, nullptr, &camera, mjCAT_ALL, &scn);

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
    mjr_render(viewport, &scn, gl->context());
    char left[256], right[256];
    std::snprintf(left, sizeof(left), "time\nlaw\nlargest follower error");
    std::snprintf(right, sizeof(right), "%.2f s\n%s\n%.4f m", t, law.c_str(), worst);
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, left, right, gl->context());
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

OffscreenPlotDrawer::OffscreenPlotDrawer(const Scene& scene, int width, int height) {
  thread_ = std::thread([this, &scene, width, height] { Loop(scene, width, height); });
}

OffscreenPlotDrawer::~OffscreenPlotDrawer() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void OffscreenPlotDrawer::Loop(const Scene& scene, int width, int height) {
  std::unique_ptr<OffscreenContext> gl;
  std::exception_ptr failed;
  try {
    gl = std::make_unique<OffscreenContext>(scene.parts().front(), width, height, mjFONTSCALE_200);  // any model: figures only
    // llvmpipe compiles its shaders at the first draw: a figure of nothing, while the run goes
    auto figure = std::make_unique<mjvFigure>();
    mjv_defaultFigure(figure.get());
    figure->linepnt[0] = 2;
    figure->linedata[0][2] = figure->linedata[0][3] = 1;
    mjr_rectangle(gl->viewport(), 1, 1, 1, 1);
    mjr_figure(gl->viewport(), figure.get(), gl->context());
    std::vector<uint8_t> rgb;
    gl->ReadRgb(&rgb);
  } catch (...) {
    failed = std::current_exception();
  }
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [this] { return requested_ || quit_; });
  if (!requested_) return;
  try {
    if (failed) std::rethrow_exception(failed);
    DrawPlots(*gl, *samples_, trajectories_, errors_);
  } catch (...) {
    error_ = std::current_exception();
  }
  done_ = true;
  changed_.notify_all();
}

void OffscreenPlotDrawer::Draw(const PlotSamples& samples, OutputFile* trajectories, OutputFile* errors) {
  if (samples.times().empty()) throw std::runtime_error("no samples to plot");
  std::unique_lock<std::mutex> lock(mutex_);
  if (requested_) throw std::logic_error("OffscreenPlotDrawer::Draw: the plots are drawn once");
  samples_ = &samples;
  trajectories_ = trajectories;
  errors_ = errors;
  requested_ = true;
  changed_.notify_all();
  changed_.wait(lock, [this] { return done_; });
  if (error_) std::rethrow_exception(error_);
}

void DrawPlots(OffscreenContext& gl, const PlotSamples& samples, OutputFile* trajectories_file, OutputFile* errors_file) {
  const int width = gl.width(), height = gl.height();
  const Scene& scene_ = samples.scene();
  const std::vector<double>& times_ = samples.times();
  const std::vector<std::vector<Vec2>>& hand_points_ = samples.hand_points();
  const std::vector<std::vector<double>>& errors_ = samples.errors();
  auto figure = std::make_unique<mjvFigure>();
  std::vector<uint8_t> rgb;
  const size_t n = scene_.agents().size();
  const size_t points = std::min<size_t>(times_.size(), mjMAXLINEPNT);
  auto style = [&](mjvFigure* fig) {
    mjv_defaultFigure(fig);
    fig->flg_legend = 1;
    fig->flg_extend = 0;
    fig->linewidth = 2.5f;
    fig->gridsize[0] = 9;
    fig->gridsize[1] = 7;
    const float white[4] = {1, 1, 1, 1}, pane[4] = {1, 1, 1, 1};
    std::memcpy(fig->figurergba, white, sizeof(white));
    std::memcpy(fig->panergba, pane, sizeof(pane));
    fig->legendrgba[0] = fig->legendrgba[1] = fig->legendrgba[2] = 0.95f;
    fig->legendrgba[3] = 0.9f;
    fig->textrgb[0] = fig->textrgb[1] = fig->textrgb[2] = 0.1f;
    fig->gridrgb[0] = fig->gridrgb[1] = fig->gridrgb[2] = 0.75f;
  };

  // tracking error of each follower over time (the paper's Fig. 3b/4b)
  style(figure.get());
  std::snprintf(figure->title, sizeof(figure->title), "tracking error |h_i - h_i*| of each follower (m)");
  std::snprintf(figure->xlabel, sizeof(figure->xlabel), "time (s)");
  std::snprintf(figure->xformat, sizeof(figure->xformat), "%%.0f");
  std::snprintf(figure->yformat, sizeof(figure->yformat), "%%.3g");
  static const float palette[10][3] = {{0.12f, 0.47f, 0.71f}, {1.0f, 0.5f, 0.05f}, {0.17f, 0.63f, 0.17f},
                                       {0.84f, 0.15f, 0.16f}, {0.58f, 0.4f, 0.74f}, {0.55f, 0.34f, 0.29f},
                                       {0.89f, 0.47f, 0.76f}, {0.5f, 0.5f, 0.5f},   {0.74f, 0.74f, 0.13f},
                                       {0.09f, 0.75f, 0.81f}};
  int line = 0;
  float top = 0;
  for (size_t a = 0; a < n && line < mjMAXLINE; ++a) {
    if (scene_.agents()[a].role != Role::kFollower) continue;
    std::memcpy(figure->linergb[line], palette[line % 10], sizeof(float) * 3);
    std::snprintf(figure->linename[line], sizeof(figure->linename[line]), "%s", scene_.agents()[a].name.c_str());
    for (size_t k = 0; k < points; ++k) {
      const size_t i = k * times_.size() / points;
      figure->linedata[line][2 * k] = static_cast<float>(times_[i]);
      figure->linedata[line][2 * k + 1] = static_cast<float>(errors_[a][i]);
      top = std::max(top, static_cast<float>(errors_[a][i]));
    }
    figure->linepnt[line++] = static_cast<int>(points);
  }
  figure->range[0][0] = 0;
  figure->range[0][1] = static_cast<float>(times_.back());
  figure->range[1][0] = 0;
  figure->range[1][1] = static_cast<float>(6 * NiceStep(top > 0 ? top / 6 : 0.1));  // 7 grid lines
  mjr_rectangle(gl.viewport(), 1, 1, 1, 1);
  mjr_figure(gl.viewport(), figure.get(), gl.context());
  gl.ReadRgb(&rgb);
  // encoded while the other figure is drawn
  std::vector<uint8_t> errors_rgb = std::move(rgb);
  auto errors_png = std::async(std::launch::async, [&] { WritePng(errors_file, width, height, errors_rgb); });

  // hand-point paths with the formation at a few instants (the paper's Fig. 3a/4a)
  style(figure.get());
  const double T = times_.back();
  std::snprintf(figure->title, sizeof(figure->title),
                "hand-point paths (y in m): leaders red, followers blue; formation at t = 0, %.0f, %.0f, %.0f s", T / 3,
                2 * T / 3, T);
  std::snprintf(figure->xlabel, sizeof(figure->xlabel), "x (m)");
  std::snprintf(figure->xformat, sizeof(figure->xformat), "%%.0f");
  std::snprintf(figure->yformat, sizeof(figure->yformat), "%%.0f");
  Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& path : hand_points_) {
    for (const Vec2& p : path) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  }
  // legend: the first leader and the first follower carry the names; paths first, then shapes
  std::vector<size_t> order;
  for (Role role : {Role::kLeader, Role::kFollower}) {
    for (size_t a = 0; a < n; ++a) if (scene_.agents()[a].role == role) order.push_back(a);
  }
  std::stable_partition(order.begin() + 1, order.end(), [&](size_t a) { return scene_.agents()[a].role == Role::kFollower; });
  line = 0;
  for (size_t a : order) {
    if (line >= mjMAXLINE) break;
    const bool leader = scene_.agents()[a].role == Role::kLeader;
    const float* rgb_line = leader ? kLeaderRgba : kFollowerRgba;
    std::memcpy(figure->linergb[line], rgb_line, sizeof(float) * 3);
    figure->linename[line][0] = '\0';
    if (line == 0) std::snprintf(figure->linename[line], 100, "leaders");
    if (line == 1) std::snprintf(figure->linename[line], 100, "followers");
    for (size_t k = 0; k < points; ++k) {
      const size_t i = k * times_.size() / points;
      figure->linedata[line][2 * k] = static_cast<float>(hand_points_[a][i].x());
      figure->linedata[line][2 * k + 1] = static_cast<float>(hand_points_[a][i].y());
    }
    figure->linepnt[line++] = static_cast<int>(points);
  }
  figure->legendoffset = 0;
  for (int instant = 0; instant < 4; ++instant) {
    const size_t i = std::min(times_.size() - 1, static_cast<size_t>(instant) * (times_.size() - 1) / 3);
    for (const Triangle& tri : scene_.formation().triangles()) {
      if (line >= mjMAXLINE) break;
      const int v[4] = {tri.i, tri.j, tri.k, tri.i};
      figure->linergb[line][0] = figure->linergb[line][1] = figure->linergb[line][2] = 0.35f;
      figure->linename[line][0] = '\0';
      for (int k = 0; k < 4; ++k) {
        figure->linedata[line][2 * k] = static_cast<float>(hand_points_[v[k]][i].x());
        figure->linedata[line][2 * k + 1] = static_cast<float>(hand_points_[v[k]][i].y());
      }
      figure->linepnt[line++] = 4;
    }
  }
  // one round tick interval on both axes, 8 across and 6 up: metres per pixel about equal
  const Vec2 centre = (lo + hi) / 2, size = hi - lo;
  const double step = NiceStep(std::max({size.x() / 7, size.y() / 5, 0.5}));
  const double x0 = std::round(centre.x() / step) * step - 4 * step, y0 = std::round(centre.y() / step) * step - 3 * step;
  figure->range[0][0] = static_cast<float>(x0);
  figure->range[0][1] = static_cast<float>(x0 + 8 * step);
  figure->range[1][0] = static_cast<float>(y0);
  figure->range[1][1] = static_cast<float>(y0 + 6 * step);
  mjr_rectangle(gl.viewport(), 1, 1, 1, 1);
  mjr_figure(gl.viewport(), figure.get(), gl.context());
  gl.ReadRgb(&rgb);
  WritePng(trajectories_file, width, height, rgb);
  errors_png.get();
}

}  // namespace flotilla
