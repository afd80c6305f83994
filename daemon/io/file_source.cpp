// Recorded video as a frame source: libavformat demux, libavcodec decode,
// libswscale to BGR24.
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>
#include <vector>

#include "common/check.hpp"
#include "common/file_read.hpp"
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

// Source times are kept within +-30 years, so sums and differences of two
// of them never overflow, whatever a crafted file's pts say.
constexpr std::int64_t kMaxTimeUs = 1'000'000'000'000'000;

std::string format_fps(double fps) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.4g", fps);
  return text;
}

// Why a frame size cannot be read, or nullopt when it is within bounds.
std::optional<std::string> frame_size_problem(int width, int height) {
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  if (width < kMinFileFrameSide || height < kMinFileFrameSide)
    return "frame size " + size + " is below " + std::to_string(kMinFileFrameSide) + "x" +
           std::to_string(kMinFileFrameSide);
  if (width > kMaxFileFrameSide || height > kMaxFileFrameSide ||
      static_cast<long long>(width) * height > kMaxFileFramePixels)
    return "frame size " + size + " is beyond 8192x4320";
  return std::nullopt;
}

class FileSource final : public FrameSource {
 public:
  FileSource(std::string path, FileSourceOptions options)
      : path_(std::move(path)), options_(options) {}

  Status open() {
    detail::quiet_libav_logging();
    if (Status kind = check_kind(); !kind.ok()) return kind;
    AVFormatContext* raw_input = nullptr;
    // Files only, also for what a file refers to (a playlist's entries).
    AVDictionary* open_options = nullptr;
    av_dict_set(&open_options, "protocol_whitelist", "file", 0);
    int rc = avformat_open_input(&raw_input, path_.c_str(), nullptr, &open_options);
    av_dict_free(&open_options);
    if (rc < 0) return fail(av_error_string(rc));
    input_.reset(raw_input);
    // The sizes the container declares, before probing: the probe's decoders
    // forget a size beyond their limit (below), which would leave only "no
    // size" to say.
    std::vector<std::optional<std::string>> declared_problem(input_->nb_streams);
    for (unsigned i = 0; i < input_->nb_streams; ++i) {
      const AVCodecParameters* par = input_->streams[i]->codecpar;
      if (par->codec_type == AVMEDIA_TYPE_VIDEO && par->width > 0 && par->height > 0)
        declared_problem[i] = frame_size_problem(par->width, par->height);
    }
    // Probing decodes a frame or two: the decoders it opens refuse pictures
    // beyond the size limit instead of allocating them (a 123 kB file of
    // 16000x16000 frames took 4 GB).
    std::vector<AVDictionary*> probe_options(input_->nb_streams, nullptr);
    for (AVDictionary*& options : probe_options)
      av_dict_set_int(&options, "max_pixels", kMaxFileFramePixels, 0);
    rc = avformat_find_stream_info(input_.get(), probe_options.data());
    for (AVDictionary*& options : probe_options) av_dict_free(&options);
    if (rc < 0) return fail("cannot read stream info: " + av_error_string(rc));

    const AVCodec* codec = nullptr;
    rc = av_find_best_stream(input_.get(), AVMEDIA_TYPE_VIDEO, -1, -1, &codec, 0);
    if (rc == AVERROR_STREAM_NOT_FOUND) return fail("no video stream");
    if (rc < 0 || codec == nullptr) return fail("no decoder for the video stream");
    stream_index_ = rc;
    if (declared_problem[static_cast<std::size_t>(stream_index_)])
      return fail(*declared_problem[static_cast<std::size_t>(stream_index_)]);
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
    // A picture bigger than the limit later in the stream is a decode error.
    decoder_->max_pixels = kMaxFileFramePixels;
    rc = avcodec_open2(decoder_.get(), codec, nullptr);
    if (rc < 0)
      return fail(std::string("cannot open the ") + codec->name +
                  " decoder: " + av_error_string(rc));
    // Some containers leave the size to the decoder (it reads it from the
    // codec's own headers as it opens).
    if (decoder_->width <= 0 || decoder_->height <= 0) return fail("video stream has no size");
    if (auto problem = frame_size_problem(decoder_->width, decoder_->height)) return fail(*problem);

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
      if (!decoded.value()) {
        if (options_.require_complete) {
          if (auto incomplete = check_complete()) return *incomplete;
        }
        return std::optional<Frame>{};  // clean end
      }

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
      out.stride_bytes = bgr24_stride_bytes(info_.width_px);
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

  // A regular file, or a path libavformat reports on ("No such file or
  // directory"); never a FIFO or a device, which would block the open.
  Status check_kind() const {
    const char* protocol = avio_find_protocol_name(path_.c_str());
    if (protocol != nullptr && std::string_view(protocol) != "file")
      return fail(std::string("is a ") + protocol +
                  ": URL; the input is a video file or a camera (v4l2:/dev/videoN)");
    struct stat st {};
    if (::stat(path_.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return Status::success();
    std::string problem = std::string("is ") + special_file_kind(st.st_mode) + ", not a video file";
    if (S_ISCHR(st.st_mode)) problem += " (a camera is v4l2:" + path_ + ")";
    return fail(problem);
  }

  // The clean end of a file that delivered nothing, or much less than its
  // header announces (FileSourceOptions::require_complete).
  std::optional<Error> check_complete() const {
    char announced[64] = "";
    if (info_.duration_s > 0)
      std::snprintf(announced, sizeof announced, " (its header announces %.2f s)",
                    info_.duration_s);
    if (next_sequence_ == 0) return fail(std::string("no video frames") + announced);
    if (info_.duration_s <= 0) return std::nullopt;
    // The span of the stream's own clock, so a frame whose pts jumped (a
    // discontinuity, see frame_time_us) does not make a whole file look cut.
    const double span_s = static_cast<double>(max_raw_us_ - min_raw_us_) / 1e6;
    const double slack_s = std::max(0.5, info_.fps > 0 ? 3.0 / info_.fps : 0.5);
    if (span_s + slack_s >= info_.duration_s) return std::nullopt;
    char text[160];
    std::snprintf(text, sizeof text,
                  "stream ends at %.2f s of the %.2f s its header announces (truncated or corrupt)",
                  span_s, info_.duration_s);
    return fail(text);
  }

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
  // A jump beyond kMaxTimestampJumpS either way is a discontinuity: the
  // clock goes on one frame interval after the previous frame.
  std::int64_t frame_time_us() {
    const std::int64_t pts = frame_->best_effort_timestamp;
    const double fps = info_.fps > 0 ? info_.fps : 30.0;
    std::int64_t raw_us;
    if (pts == AV_NOPTS_VALUE) {
      raw_us = std::llround(static_cast<double>(next_sequence_) * 1e6 / fps);
    } else {
      if (first_pts_ == AV_NOPTS_VALUE) first_pts_ = pts;
      std::int64_t delta = 0;
      if (__builtin_sub_overflow(pts, first_pts_, &delta))
        delta = pts > first_pts_ ? INT64_MAX : INT64_MIN;
      // av_rescale_q gives INT64_MIN when the result does not fit.
      raw_us = av_rescale_q(delta, time_base_, AVRational{1, 1'000'000});
      if (raw_us == INT64_MIN) raw_us = delta > 0 ? kMaxTimeUs : -kMaxTimeUs;
    }
    raw_us = std::clamp(raw_us, -kMaxTimeUs, kMaxTimeUs);
    min_raw_us_ = std::min(min_raw_us_, raw_us);
    max_raw_us_ = std::max(max_raw_us_, raw_us);
    constexpr auto kMaxJumpUs = static_cast<std::int64_t>(kMaxTimestampJumpS * 1e6);
    if (last_raw_us_ && std::abs(raw_us - *last_raw_us_) > kMaxJumpUs)
      offset_us_ = *last_time_us_ + std::llround(1e6 / fps) - raw_us;
    last_raw_us_ = raw_us;
    std::int64_t time_us = raw_us + offset_us_;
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
  // The stream's own clock (pts from the first frame's) of the previous
  // frame, its extremes, and what discontinuities added to it.
  std::optional<std::int64_t> last_raw_us_;
  std::int64_t min_raw_us_ = 0;
  std::int64_t max_raw_us_ = 0;
  std::int64_t offset_us_ = 0;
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
