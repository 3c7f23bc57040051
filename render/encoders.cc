#include "flotilla/encoders.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace flotilla {
namespace {

std::string AvError(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = "";
  av_strerror(code, text, sizeof(text));
  return text;
}

// RGB24 (top row first) into an allocated frame of the frame's format
void Convert(SwsContext* sws, const std::vector<uint8_t>& rgb, int width, int height, AVFrame* frame) {
  const uint8_t* source[1] = {rgb.data()};
  const int stride[1] = {3 * width};
  sws_scale(sws, source, stride, 0, height, frame->data, frame->linesize);
}

}  // namespace

namespace {

// the encoder, checked to be H.264 (the README's and --help's promise)
const AVCodec* FindEncoder(const VideoSettings& settings) {
  const AVCodec* encoder = avcodec_find_encoder_by_name(settings.encoder.c_str());
  if (!encoder) {
    throw std::invalid_argument("video encoder '" + settings.encoder + "' is not available in this libavcodec " +
                                "(Debian's libavcodec59 provides libx264; install it or pass --encoder)");
  }
  if (encoder->type != AVMEDIA_TYPE_VIDEO || encoder->id != AV_CODEC_ID_H264) {
    throw std::invalid_argument("video encoder '" + settings.encoder + "' is not an H.264 encoder (e.g. libx264)");
  }
  return encoder;
}

// the encoder's settings on a context, as the writer and the check use them
void Configure(AVCodecContext* context, const VideoSettings& settings) {
  context->width = settings.width;
  context->height = settings.height;
  context->time_base = AVRational{1, settings.fps};
  context->framerate = AVRational{settings.fps, 1};
  context->pix_fmt = AV_PIX_FMT_YUV420P;
  context->gop_size = 2 * settings.fps;
}

}  // namespace

void CheckVideoSettings(const VideoSettings& settings) {
  av_log_set_level(AV_LOG_ERROR);
  if (const std::string problem = settings.Problem(); !problem.empty()) throw std::invalid_argument(problem);
  const AVCodec* encoder = FindEncoder(settings);
  AVCodecContext* context = avcodec_alloc_context3(encoder);
  if (!context) throw std::runtime_error("cannot allocate a video encoder");
  Configure(context, settings);
  int ret = av_opt_set(context->priv_data, "preset", settings.preset.c_str(), 0);
  if (ret >= 0) ret = av_opt_set(context->priv_data, "crf", std::to_string(settings.crf).c_str(), 0);
  if (ret >= 0) ret = avcodec_open2(context, encoder, nullptr);
  avcodec_free_context(&context);
  if (ret < 0) {
    throw std::invalid_argument("video encoder '" + settings.encoder + "' does not open with preset '" + settings.preset +
                                "' and crf " + std::to_string(settings.crf) + ": " + AvError(ret));
  }
}

struct Mp4Writer::Codec {
  AVFormatContext* format = nullptr;
  AVCodecContext* context = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  SwsContext* sws = nullptr;
  bool header_written = false;
  int64_t next_pts = 0;

  ~Codec() {
    sws_freeContext(sws);
    av_packet_free(&packet);
    av_frame_free(&frame);
    avcodec_free_context(&context);
    if (format) {
      if (format->pb) avio_closep(&format->pb);
      avformat_free_context(format);
    }
  }

  // sends a frame (or nullptr to flush) and writes the packets that come out
  void Send(AVFrame* f) {
    int ret = avcodec_send_frame(context, f);
    if (ret < 0) throw std::runtime_error("encoding a video frame failed: " + AvError(ret));
    while ((ret = avcodec_receive_packet(context, packet)) >= 0) {
      av_packet_rescale_ts(packet, context->time_base, stream->time_base);
      packet->stream_index = stream->index;
      ret = av_interleaved_write_frame(format, packet);
      if (ret < 0) throw OutputError("video data: " + AvError(ret));
    }
    if (ret != AVERROR(EAGAIN) && ret != AVERROR_EOF) throw std::runtime_error("encoding failed: " + AvError(ret));
  }
};

Mp4Writer::Mp4Writer(const std::string& path, const VideoSettings& settings)
    : file_(path), settings_(settings), codec_(std::make_unique<Codec>()) {
  av_log_set_level(AV_LOG_ERROR);  // libx264's statistics are noise on our terminal
  if (const std::string problem = settings.Problem(); !problem.empty()) throw std::invalid_argument(problem);
  const AVCodec* encoder = FindEncoder(settings);
  Codec& c = *codec_;
  const std::string& part = file_.temporary_path();
  if (avformat_alloc_output_context2(&c.format, nullptr, "mp4", part.c_str()) < 0 || !c.format) {
    throw std::runtime_error("cannot set up an MP4 muxer");
  }
  c.stream = avformat_new_stream(c.format, nullptr);
  c.context = avcodec_alloc_context3(encoder);
  Configure(c.context, settings);
  if (c.format->oformat->flags & AVFMT_GLOBALHEADER) c.context->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  av_opt_set(c.context->priv_data, "preset", settings.preset.c_str(), 0);
  av_opt_set(c.context->priv_data, "crf", std::to_string(settings.crf).c_str(), 0);
  int ret = avcodec_open2(c.context, encoder, nullptr);
  if (ret < 0) throw std::runtime_error("cannot open video encoder '" + settings.encoder + "': " + AvError(ret));
  avcodec_parameters_from_context(c.stream->codecpar, c.context);
  c.stream->time_base = c.context->time_base;
  c.stream->avg_frame_rate = c.context->framerate;
  ret = avio_open(&c.format->pb, part.c_str(), AVIO_FLAG_WRITE);
  if (ret < 0) throw OutputError("cannot write '" + file_.path() + "': " + AvError(ret));
  ret = avformat_write_header(c.format, nullptr);
  if (ret < 0) throw OutputError("cannot write the MP4 header of '" + file_.path() + "': " + AvError(ret));
  c.header_written = true;
  c.frame = av_frame_alloc();
  c.frame->format = AV_PIX_FMT_YUV420P;
  c.frame->width = settings.width;
  c.frame->height = settings.height;
  av_frame_get_buffer(c.frame, 0);
  c.packet = av_packet_alloc();
  c.sws = sws_getContext(settings.width, settings.height, AV_PIX_FMT_RGB24, settings.width, settings.height,
                         AV_PIX_FMT_YUV420P, SWS_FAST_BILINEAR, nullptr, nullptr, nullptr);
  thread_ = std::thread(&Mp4Writer::EncoderLoop, this);
}

Mp4Writer::~Mp4Writer() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
    queue_.clear();
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (!finished_) codec_.reset();  // before file_ removes the temporary file
}

void Mp4Writer::Push(std::vector<uint8_t>* rgb) {
  if (rgb->size() != static_cast<size_t>(settings_.width) * settings_.height * 3) {
    throw std::invalid_argument("video frame of the wrong size");
  }
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return queue_.size() < 8 || !error_.empty(); });
  if (failure_) std::rethrow_exception(failure_);
  queue_.push_back(std::move(*rgb));
  rgb->clear();
  if (!spare_.empty()) {
    rgb->swap(spare_.front());
    spare_.pop_front();
  }
  ++frames_;
  changed_.notify_all();
}

void Mp4Writer::EncoderLoop() {
  for (;;) {
    std::vector<uint8_t> rgb;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return !queue_.empty() || closing_; });
      if (queue_.empty()) return;
      rgb = std::move(queue_.front());
      queue_.pop_front();
    }
    changed_.notify_all();
    try {
      EncodeOne(rgb);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = e.what();
      failure_ = std::current_exception();
      queue_.clear();
      changed_.notify_all();
      return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (spare_.size() < 2) spare_.push_back(std::move(rgb));
  }
}

void Mp4Writer::EncodeOne(const std::vector<uint8_t>& rgb) {
  Codec& c = *codec_;
  av_frame_make_writable(c.frame);
  Convert(c.sws, rgb, settings_.width, settings_.height, c.frame);
  c.frame->pts = c.next_pts++;
  try {
    c.Send(c.frame);
  } catch (const OutputError& e) {
    throw OutputError("writing '" + file_.path() + "' failed: " + e.what());  // the codec knows no file
  }
}

void Mp4Writer::Finish() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  changed_.notify_all();
  thread_.join();
  if (failure_) std::rethrow_exception(failure_);
  Codec& c = *codec_;
  try {
    c.Send(nullptr);
  } catch (const OutputError& e) {
    throw OutputError("writing '" + file_.path() + "' failed: " + e.what());
  }
  int ret = av_write_trailer(c.format);
  if (ret < 0) throw OutputError("writing '" + file_.path() + "' failed: " + AvError(ret));
  // avio keeps a failed flush's error in pb->error; closing reports a failed close
  if (c.format->pb->error < 0) throw OutputError("writing '" + file_.path() + "' failed: " + AvError(c.format->pb->error));
  ret = avio_closep(&c.format->pb);
  if (ret < 0) throw OutputError("writing '" + file_.path() + "' failed: " + AvError(ret));
  file_.Close();
  finished_ = true;
}

void WritePng(OutputFile* file, int width, int height, const std::vector<uint8_t>& rgb) {
  const AVCodec* png = avcodec_find_encoder(AV_CODEC_ID_PNG);
  if (!png) throw std::runtime_error("libavcodec has no PNG encoder");
  AVCodecContext* context = avcodec_alloc_context3(png);
  context->width = width;
  context->height = height;
  context->pix_fmt = AV_PIX_FMT_RGB24;
  context->time_base = AVRational{1, 1};
  context->compression_level = 3;  // zlib's 6 takes twice as long for a few per cent on flat figures
  AVFrame* frame = av_frame_alloc();
  AVPacket* packet = av_packet_alloc();
  std::string error;
  if (avcodec_open2(context, png, nullptr) < 0) error = "cannot open the PNG encoder";
  if (error.empty()) {
    frame->format = AV_PIX_FMT_RGB24;
    frame->width = width;
    frame->height = height;
    av_frame_get_buffer(frame, 0);
    for (int y = 0; y < height; ++y) std::memcpy(frame->data[0] + y * frame->linesize[0], rgb.data() + 3 * width * y, 3 * width);
    frame->pts = 0;
    if (avcodec_send_frame(context, frame) < 0 || avcodec_send_frame(context, nullptr) < 0 ||
        avcodec_receive_packet(context, packet) < 0) {
      error = "PNG encoding failed";
    }
  }
  std::string bytes;
  if (error.empty()) bytes.assign(reinterpret_cast<const char*>(packet->data), static_cast<size_t>(packet->size));
  av_packet_free(&packet);
  av_frame_free(&frame);
  avcodec_free_context(&context);
  if (!error.empty()) throw std::runtime_error(error);
  file->Write(bytes);
}

void WritePng(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb) {
  OutputFile file(path);
  WritePng(&file, width, height, rgb);
  file.Commit();
}

}  // namespace flotilla
