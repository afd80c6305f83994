// Recorded video as a frame source: libavformat demux, libavcodec decode,
// libswscale to BGR24.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "common/check.hpp"
#include "daemon/io/av_util.hpp"
#include "daemon/io/source.hpp"

extern "C" {
#include <libavutil/imgutils.h>
#include <libavutil/pixdesc.h>
}

namespace toonface::io {
namespace {

using detail::av_error_string;

// A decoder error on one packet is often local damage (a dropped packet in
// a recording); this many in a row means the stream is unusable.
constexpr int kMaxConsecutiveDecodeErrors = 8;

// When pacing falls this far behind the file's clock (a slow consumer, a
// debugger pause) the clock is re-anchored instead of bursting to catch up.
constexpr std::chrono::microseconds kMaxPacingLag{500'000};

std::string format_fps(double fps) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.4g", fps);
  return text;
}

class FileSource final : public FrameSource {
 public:
  FileSource(std::string path, FileSourceOptions options)
      : path_(std::move(path)), options_(options) {}

  Status open() {
    detail::quiet_libav_logging();
    AVFormatContext* raw_input = nullptr;
    int rc = avformat_open_input(&raw_input, path_.c_str(), nullptr, nullptr);
    if (rc < 0) return fail(av_error_string(rc));
    input_.reset(raw_input);
    rc = avformat_find_stream_info(input_.get(), nullptr);
    if (rc < 0) return fail("cannot read stream info: " + av_error_string(rc));

    const AVCodec* codec = nullptr;
    rc = av_find_best_stream(input_.get(), AVMEDIA_TYPE_VIDEO, -1, -1, &codec, 0);
    if (rc == AVERROR_STREAM_NOT_FOUND) return fail("no video stream");
    if (rc < 0 || codec == nullptr) return fail("no decoder for the video stream");
    stream_index_ = rc;
    AVStream* stream = input_->streams[stream_index_];
    // Only the chosen video stream is demuxed; the rest (audio) is skipped
    // in the demuxer rather than decoded and thrown away.
    for (unsigned i = 0; i < input_->nb_streams; ++i) {
      if (static_cast<int>(i) != stream_index_) input_->streams[i]->discard = AVDISCARD_ALL;
    }

    decoder_.reset(avcodec_alloc_context3(codec));
    if (!decoder_) return fail("out of memory allocating the decoder");
    rc = avcodec_parameters_to_context(decoder_.get(), stream->codecpar);
    if (rc < 0) return fail("bad codec parameters: " + av_error_string(rc));
    decoder_->pkt_timebase = stream->time_base;
    rc = avcodec_open2(decoder_.get(), codec, nullptr);
    if (rc < 0)
      return fail(std::string("cannot open the ") + codec->name +
                  " decoder: " + av_error_string(rc));
    if (decoder_->width <= 0 || decoder_->height <= 0) return fail("video stream has no size");

    packet_.reset(av_packet_alloc());
    frame_.reset(av_frame_alloc());
    if (!packet_ || !frame_) return fail("out of memory");

    time_base_ = stream->time_base;
    info_.width_px = decoder_->width;
    info_.height_px = decoder_->height;
    const AVRational rate =
        stream->avg_frame_rate.num > 0 ? stream->avg_frame_rate : stream->r_frame_rate;
    info_.fps = rate.num > 0 && rate.den > 0 ? av_q2d(rate) : 0.0;
    if (stream->duration != AV_NOPTS_VALUE && stream->duration > 0) {
      info_.duration_s = static_cast<double>(stream->duration) * av_q2d(stream->time_base);
    } else if (input_->duration != AV_NOPTS_VALUE && input_->duration > 0) {
      info_.duration_s = static_cast<double>(input_->duration) / AV_TIME_BASE;
    }
    info_.description = std::filesystem::path(path_).filename().string() + " (" + codec->name +
                        " " + std::to_string(info_.width_px) + "x" +
                        std::to_string(info_.height_px) + " " + format_fps(info_.fps) + " fps)";
    return Status::success();
  }

  const SourceInfo& info() const override { return info_; }
  std::uint64_t dropped_no_buffer() const override { return dropped_no_buffer_; }

  Result<std::optional<Frame>> read(FramePool& pool) override {
    while (true) {
      auto decoded = next_decoded_frame();
      if (!decoded.ok()) return decoded.error();
      if (!decoded.value()) return std::optional<Frame>{};  // clean end

      const std::int64_t time_us = frame_time_us();
      const std::uint64_t sequence = next_sequence_++;
      std::optional<FrameLease> lease = pool.acquire();
      if (!lease) {
        ++dropped_no_buffer_;
        av_frame_unref(frame_.get());
        continue;
      }
      // Every frame comes at the size the stream opened with, which the
      // pools downstream are sized for: a stream that changes size midway
      // (spliced recordings, a crafted file) is scaled back to it.
      Frame out;
      out.width_px = info_.width_px;
      out.height_px = info_.height_px;
      out.stride_bytes = info_.width_px * 3;
      out.format = PixelFormat::kBgr24;
      out.capture_time_us = time_us;
      out.sequence = sequence;
      TOONFACE_CHECK(lease->size_bytes() >= static_cast<std::size_t>(out.stride_bytes) *
                                                static_cast<std::size_t>(out.height_px),
                     "FramePool buffers are smaller than the video's BGR24 frames (info())");
      out.pixels = std::move(*lease);
      if (Status converted = convert(out); !converted.ok()) return converted.error();
      av_frame_unref(frame_.get());
      if (options_.realtime) pace(time_us);
      return std::optional<Frame>{std::move(out)};
    }
  }

 private:
  Error fail(const std::string& problem) const { return Error{path_ + ": " + problem}; }

  // Leaves the next decoded picture in frame_; false at the clean end.
  Result<bool> next_decoded_frame() {
    while (true) {
      int rc = avcodec_receive_frame(decoder_.get(), frame_.get());
      if (rc == 0) {
        // The decoder concealed damage in this picture: a replay must not
        // pass a broken file off as good (a cut file often reads to a
        // "clean" end otherwise).
        if (frame_->decode_error_flags != 0 || (frame_->flags & AV_FRAME_FLAG_CORRUPT) != 0) {
          av_frame_unref(frame_.get());
          return fail("frame " + std::to_string(next_sequence_) +
                      " is damaged (the file is truncated or corrupt)");
        }
        consecutive_errors_ = 0;
        return true;
      }
      if (rc == AVERROR_EOF) return false;
      if (rc != AVERROR(EAGAIN)) {
        if (Status s = note_decode_error(rc); !s.ok()) return s.error();
        continue;
      }
      if (draining_) return false;  // decoder wants input after the flush: nothing left

      rc = av_read_frame(input_.get(), packet_.get());
      if (rc == AVERROR_EOF) {
        draining_ = true;
        avcodec_send_packet(decoder_.get(), nullptr);
        continue;
      }
      if (rc < 0)
        return fail("read error after frame " + std::to_string(next_sequence_) + ": " +
                    av_error_string(rc));
      if (packet_->stream_index != stream_index_) {
        av_packet_unref(packet_.get());
        continue;
      }
      rc = avcodec_send_packet(decoder_.get(), packet_.get());
      av_packet_unref(packet_.get());
      if (rc < 0 && rc != AVERROR(EAGAIN)) {
        if (Status s = note_decode_error(rc); !s.ok()) return s.error();
      }
    }
  }

  Status note_decode_error(int rc) {
    if (++consecutive_errors_ < kMaxConsecutiveDecodeErrors) return Status::success();
    return fail("corrupt video after frame " + std::to_string(next_sequence_) + ": " +
                av_error_string(rc));
  }

  // Source clock from the best-effort pts, relative to the first frame, kept
  // strictly increasing because the tracker's filters divide by time steps.
  std::int64_t frame_time_us() {
    const std::int64_t pts = frame_->best_effort_timestamp;
    std::int64_t time_us;
    if (pts == AV_NOPTS_VALUE) {
      const double fps = info_.fps > 0 ? info_.fps : 30.0;
      time_us = std::llround(static_cast<double>(next_sequence_) * 1e6 / fps);
    } else {
      if (first_pts_ == AV_NOPTS_VALUE) first_pts_ = pts;
      time_us = av_rescale_q(pts - first_pts_, time_base_, AVRational{1, 1'000'000});
    }
    if (last_time_us_ && time_us <= *last_time_us_) time_us = *last_time_us_ + 1;
    last_time_us_ = time_us;
    return time_us;
  }

  Status convert(const Frame& out) {
    const auto source_format = static_cast<AVPixelFormat>(frame_->format);
    sws_ = detail::SwsPtr(sws_getCachedContext(
        sws_.release(), frame_->width, frame_->height, source_format, out.width_px, out.height_px,
        AV_PIX_FMT_BGR24, SWS_BILINEAR, nullptr, nullptr, nullptr));
    if (!sws_) {
      const char* name = av_get_pix_fmt_name(source_format);
      return fail(std::string("cannot convert pixel format ") + (name ? name : "?") + " to BGR24");
    }
    std::uint8_t* dst[4] = {out.pixels.data(), nullptr, nullptr, nullptr};
    int dst_stride[4] = {out.stride_bytes, 0, 0, 0};
    sws_scale(sws_.get(), frame_->data, frame_->linesize, 0, frame_->height, dst, dst_stride);
    return Status::success();
  }

  void pace(std::int64_t time_us) {
    using Clock = std::chrono::steady_clock;
    const auto now = Clock::now();
    if (!pace_origin_) pace_origin_ = now - std::chrono::microseconds(time_us);
    const auto due = *pace_origin_ + std::chrono::microseconds(time_us);
    if (now - due > kMaxPacingLag) {
      pace_origin_ = now - std::chrono::microseconds(time_us);
      return;
    }
    std::this_thread::sleep_until(due);
  }

  std::string path_;
  FileSourceOptions options_;
  SourceInfo info_;
  detail::InputContextPtr input_;
  detail::CodecContextPtr decoder_;
  detail::PacketPtr packet_;
  detail::FramePtr frame_;
  detail::SwsPtr sws_;
  int stream_index_ = -1;
  AVRational time_base_{1, 1};
  bool draining_ = false;
  int consecutive_errors_ = 0;
  std::int64_t first_pts_ = AV_NOPTS_VALUE;
  std::optional<std::int64_t> last_time_us_;
  std::optional<std::chrono::steady_clock::time_point> pace_origin_;
  std::uint64_t next_sequence_ = 0;
  std::uint64_t dropped_no_buffer_ = 0;
};

}  // namespace

Result<std::unique_ptr<FrameSource>> open_file_source(const std::string& path,
                                                      const FileSourceOptions& options) {
  auto source = std::make_unique<FileSource>(path, options);
  if (Status opened = source->open(); !opened.ok()) return opened.error();
  return std::unique_ptr<FrameSource>(std::move(source));
}

}  // namespace toonface::io
