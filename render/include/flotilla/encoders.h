// Image and video files through FFmpeg's libraries: H.264 MP4 (libx264, yuv420p) and PNG.
#ifndef FLOTILLA_ENCODERS_H_
#define FLOTILLA_ENCODERS_H_

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "flotilla/output_file.h"
#include "flotilla/render_api.h"

namespace flotilla {

// Checks the size and rate, and that the encoder exists, is an H.264 encoder and opens with the
// preset and crf, by opening it once; throws std::invalid_argument naming what is wrong.
void CheckVideoSettings(const VideoSettings& settings);

// Encodes RGB frames (top row first) on a thread of its own, so rendering and encoding overlap.
// Writes into a temporary OutputFile: Finish() completes it, Commit() puts it under its name; a
// failed or abandoned video leaves nothing behind. Throws std::runtime_error (OutputError for
// the file) naming the path or encoder.
class Mp4Writer {
 public:
  Mp4Writer(const std::string& path, const VideoSettings& settings);
  ~Mp4Writer();  // without Finish(): removes the partial file
  Mp4Writer(const Mp4Writer&) = delete;
  Mp4Writer& operator=(const Mp4Writer&) = delete;

  // takes the frame, leaving in *rgb a buffer the encoder is done with (frames are megabytes:
  // reused, not allocated, copied and zeroed each time); blocks when the encoder is several
  // frames behind
  void Push(std::vector<uint8_t>* rgb);
  void Finish();                         // flushes and closes, checked; rethrows encoder errors
  void Commit() { file_.Commit(); }      // after Finish(): the MP4 appears under its name
  long frames() const { return frames_; }

 private:
  struct Codec;
  void EncoderLoop();
  void EncodeOne(const std::vector<uint8_t>& rgb);

  OutputFile file_;
  VideoSettings settings_;
  std::unique_ptr<Codec> codec_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::vector<uint8_t>> queue_, spare_;
  bool closing_ = false, finished_ = false;
  std::string error_;
  std::exception_ptr failure_;  // the encoder thread's, thrown again as it was (an OutputError stays one)
  std::thread thread_;
  long frames_ = 0;
};

// Writes an RGB image (top row first) as PNG with libavcodec's PNG encoder into file, which the
// caller commits; or atomically to path.
void WritePng(OutputFile* file, int width, int height, const std::vector<uint8_t>& rgb);
void WritePng(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb);

}  // namespace flotilla

#endif  // FLOTILLA_ENCODERS_H_
