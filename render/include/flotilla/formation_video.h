// The formation seen from above at an angle, drawn with MuJoCo's own renderer: leaders red,
// followers blue, hand-point trails, the formation's triangles between hand points, the desired
// hand points, and an overlay with time, law and the largest follower error. Works from logged
// samples (its own mjData), so it draws MuJoCo and analytic runs alike.
#ifndef FLOTILLA_FORMATION_VIDEO_H_
#define FLOTILLA_FORMATION_VIDEO_H_

#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "flotilla/encoders.h"
#include "flotilla/offscreen.h"
#include "flotilla/runner.h"

namespace flotilla {

class FormationRenderer {
 public:
  // trail_points: hand-point history kept per agent (thinned for large fleets)
  FormationRenderer(const Scene& scene, int width, int height, const std::string& law, int trail_points = 600);
  ~FormationRenderer();

  // adds the samples' hand points to the trails and draws one frame into rgb (top row first)
  void Render(double t, const std::vector<AgentSample>& samples, std::vector<uint8_t>* rgb);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A sample sink that renders a frame every 1/fps seconds and streams it to an MP4. Frames are
// drawn on a thread of its own (which owns the renderer and its GL context), fed through a
// bounded queue, so that the simulation only waits when rendering falls several frames behind.
class VideoSink final : public VideoOutput {
 public:
  VideoSink(const Scene& scene, const std::string& path, const VideoSettings& settings, const std::string& law,
            double duration);
  ~VideoSink() override;  // without Finish(): stops the renderer, the MP4 is removed
  VideoSink(const VideoSink&) = delete;
  VideoSink& operator=(const VideoSink&) = delete;

  // queues the frames due by t (each copies the samples); rethrows the renderer's error
  void Write(double t, const std::vector<AgentSample>& samples) override;
  void Finish() override;                       // renders what is queued, completes the MP4 in its temporary file
  void Commit() override { writer_.Commit(); }  // the MP4 appears only now
  long frames() const override { return writer_.frames(); }

 private:
  struct Frame {
    double t;
    std::vector<AgentSample> samples;
  };
  void RenderLoop(const Scene& scene, const std::string& law);
  void Stop();

  VideoSettings settings_;
  long total_frames_;
  long queued_frames_ = 0;
  Mp4Writer writer_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Frame> queue_;
  bool started_ = false, closing_ = false, done_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace flotilla

#endif  // FLOTILLA_FORMATION_VIDEO_H_
