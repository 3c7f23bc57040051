// Image and video files through FFmpeg's libraries: H.264 MP4 (libx264, yuv420p) and PNG.
#ifndef FLOTILLA_ENCODERS_H_
#define FLOTILLA_ENCODERS_H_

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace flotilla {

struct VideoSettings {
  int width = 1280, height = 720, fps = 30;
  std::string encoder = "libx264";  // libavcodec encoder name
  std::string preset = "veryfast";
  int crf = 23;
};

// Encodes RGB frames (top row first) on a thread of its own, so rendering and encoding overlap.
// Writes to "<path>.part" and renames to path only in Finish(); a failed or abandoned video
// leaves nothing behind. Throws std::runtime_error naming the path or encoder.
class Mp4Writer {
 public:
  Mp4Writer(const std::string& path, const VideoSettings& settings);
  ~Mp4Writer();  // without Finish(): removes the partial file
  Mp4Writer(const Mp4Writer&) = delete;
  Mp4Writer& operator=(const Mp4Writer&) = delete;

  void Push(std::vector<uint8_t> rgb);  // blocks when the encoder is several frames behind
  void Finish();                         // flushes, closes, renames; rethrows encoder errors
  long frames() const { return frames_; }

 private:
  struct Codec;
  void EncoderLoop();
  void EncodeOne(const std::vector<uint8_t>& rgb);

  std::string path_, part_path_;
  VideoSettings settings_;
  std::unique_ptr<Codec> codec_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::vector<uint8_t>> queue_;
  bool closing_ = false, finished_ = false;
  std::string error_;
  std::thread thread_;
  long frames_ = 0;
};

// Writes an RGB image (top row first) as PNG with libavcodec's PNG encoder, atomically.
void WritePng(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb);

}  // namespace flotilla

#endif  // FLOTILLA_ENCODERS_H_
