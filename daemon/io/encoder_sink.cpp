// H.264 sinks: one libx264 encoder feeding either a file muxer (mp4/mkv) or
// the RTP muxer (with an SDP file for receivers).
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>

#include "common/check.hpp"
#include "common/file_write.hpp"
#include "daemon/io/av_util.hpp"
#include "daemon/io/sink_factories.hpp"

extern "C" {
#include <libavutil/opt.h>
}

namespace toonface::io::detail {
namespace {

// Packets small enough to cross any path (and loopback) without IP fragmentation.
constexpr int kRtpPacketBytes = 1200;

struct OutputContextDeleter {
  void operator()(AVFormatContext* context) const {
    if (context == nullptr) return;
    if (context->pb != nullptr && (context->oformat->flags & AVFMT_NOFILE) == 0) {
      avio_closep(&context->pb);
    }
    avformat_free_context(context);
  }
};
using OutputContextPtr = std::unique_ptr<AVFormatContext, OutputContextDeleter>;

enum class Transport { kFile, kRtp };

// Through a temporary file renamed into place (write_file_replacing), so a
// receiver polling for the SDP never reads half a file. 0644: receivers may
// run as another user, and the SDP holds nothing secret.
Status write_sdp(const std::string& sdp_path, const std::string& sdp, const std::string& url) {
  std::string text = sdp;
  if (text.empty() || text.back() != '\n') text += '\n';
  return write_file_replacing(sdp_path, text, "the SDP for " + url, 0644);
}

class EncoderSink final : public FrameSink {
 public:
  EncoderSink(Transport transport, std::string target, SinkOptions options)
      : transport_(transport), target_(std::move(target)), options_(std::move(options)) {
    describe_ = (transport_ == Transport::kRtp ? "H.264/RTP " : "H.264 file ") + target_;
  }

  ~EncoderSink() override {
    // close() reports its failure to callers that ask; a destructor cannot.
    (void)close();
  }

  Status open() {
    quiet_libav_logging();
    if (transport_ == Transport::kRtp && options_.sdp_path.empty()) {
      return fail("RTP output needs an SDP path");
    }
    const std::string muxer = muxer_name();
    if (muxer.empty()) return fail("cannot tell the container from the extension (.mp4 or .mkv)");
    // "file:" keeps a path with a colon in it from being read as a protocol.
    const std::string io_url = transport_ == Transport::kRtp
                                   ? target_ + "?pkt_size=" + std::to_string(kRtpPacketBytes)
                                   : "file:" + target_;
    AVFormatContext* raw_output = nullptr;
    int rc = avformat_alloc_output_context2(&raw_output, nullptr, muxer.c_str(), io_url.c_str());
    if (rc < 0 || raw_output == nullptr)
      return fail("no " + muxer + " muxer: " + av_error_string(rc));
    output_.reset(raw_output);

    if (Status s = open_encoder(); !s.ok()) return s;

    stream_ = avformat_new_stream(output_.get(), nullptr);
    if (stream_ == nullptr) return fail("out of memory creating the stream");
    rc = avcodec_parameters_from_context(stream_->codecpar, encoder_.get());
    if (rc < 0) return fail("cannot copy encoder parameters: " + av_error_string(rc));
    stream_->time_base = encoder_->time_base;
    stream_->avg_frame_rate = encoder_->framerate;
    stream_->r_frame_rate = encoder_->framerate;

    if (transport_ == Transport::kRtp) {
      if (Status s = open_header_repeater(); !s.ok()) return s;
    }

    if ((output_->oformat->flags & AVFMT_NOFILE) == 0) {
      rc = avio_open2(&output_->pb, io_url.c_str(), AVIO_FLAG_WRITE, nullptr, nullptr);
      if (rc < 0) return fail(av_error_string(rc));
    }
    // A file must survive the daemon being killed: fragmented MP4 (a moov
    // without samples first, then a fragment per keyframe, i.e. per second)
    // and Matroska clusters of at most a second, each packet flushed to the
    // file. What a crash loses is the unfinished second. Fragments also keep
    // memory flat: a plain MP4 holds every sample's entry until its moov.
    AVDictionary* muxer_options = nullptr;
    if (muxer == "mp4")
      av_dict_set(&muxer_options, "movflags", "+frag_keyframe+empty_moov+default_base_moof", 0);
    if (muxer == "matroska") av_dict_set(&muxer_options, "cluster_time_limit", "1000", 0);
    if (transport_ == Transport::kFile) output_->flush_packets = 1;
    rc = avformat_write_header(output_.get(), &muxer_options);
    av_dict_free(&muxer_options);
    if (rc < 0) return fail("cannot write the " + muxer + " header: " + av_error_string(rc));
    header_written_ = true;

    if (transport_ == Transport::kRtp) {
      char sdp[4096] = {};
      AVFormatContext* contexts[] = {output_.get()};
      rc = av_sdp_create(contexts, 1, sdp, sizeof(sdp));
      if (rc < 0) return fail("cannot create the SDP: " + av_error_string(rc));
      if (Status s = write_sdp(options_.sdp_path, sdp, target_); !s.ok()) return s;
    }

    frame_.reset(av_frame_alloc());
    packet_.reset(av_packet_alloc());
    if (!frame_ || !packet_) return fail("out of memory");
    frame_->format = encoder_->pix_fmt;
    frame_->width = encoder_->width;
    frame_->height = encoder_->height;
    rc = av_frame_get_buffer(frame_.get(), 0);
    if (rc < 0) return fail("cannot allocate the frame: " + av_error_string(rc));

    sws_.reset(sws_getContext(options_.width_px, options_.height_px, AV_PIX_FMT_RGBA,
                              options_.width_px, options_.height_px, AV_PIX_FMT_YUV420P,
                              SWS_BILINEAR, nullptr, nullptr, nullptr));
    if (!sws_) return fail("cannot convert RGBA to YUV 4:2:0");
    open_ = true;
    return Status::success();
  }

  Status write(const ImageView& image, std::int64_t pts_us) override {
    TOONFACE_CHECK(image.format == PixelFormat::kRgba32, "encoder sinks take RGBA frames");
    TOONFACE_CHECK(image.width_px == options_.width_px && image.height_px == options_.height_px,
                   "frame size differs from the sink's configured size");
    TOONFACE_CHECK(image.data != nullptr, "null frame");
    if (!open_) return fail("write after close");

    // The stream starts at the first frame written, whatever its pts_us (a
    // daemon's new output joins a clock that has run for a while).
    const std::int64_t slot = std::llround(static_cast<double>(pts_us) * options_.fps / 1e6);
    if (!first_slot_) first_slot_ = slot;
    const std::int64_t pts = slot - *first_slot_;
    // Two frames landing in one output slot: the muxer would reject the
    // second (non-increasing timestamps), so it is dropped and counted.
    if (last_pts_ && pts <= *last_pts_) {
      ++dropped_frames_;
      return Status::success();
    }
    int rc = av_frame_make_writable(frame_.get());
    if (rc < 0) return fail("cannot get a writable frame: " + av_error_string(rc));
    const std::uint8_t* src[4] = {image.data, nullptr, nullptr, nullptr};
    const int src_stride[4] = {image.stride_bytes, 0, 0, 0};
    sws_scale(sws_.get(), src, src_stride, 0, image.height_px, frame_->data, frame_->linesize);
    frame_->pts = pts;
    last_pts_ = pts;
    rc = avcodec_send_frame(encoder_.get(), frame_.get());
    if (rc < 0) return fail("encoder rejected a frame: " + av_error_string(rc));
    return drain_encoder();
  }

  Status close() override {
    if (!open_) {
      if (header_written_ && !trailer_written_) {
        // open() failed after the header: still finalize what exists.
        trailer_written_ = true;
        av_write_trailer(output_.get());
      }
      return Status::success();
    }
    open_ = false;
    Status result;
    int rc = avcodec_send_frame(encoder_.get(), nullptr);
    if (rc < 0 && rc != AVERROR_EOF)
      result = fail("cannot flush the encoder: " + av_error_string(rc));
    if (Status s = drain_encoder(); !s.ok() && result.ok()) result = s;
    if (bsf_) {
      av_bsf_send_packet(bsf_.get(), nullptr);
      if (Status s = drain_bsf(); !s.ok() && result.ok()) result = s;
    }
    trailer_written_ = true;
    rc = av_write_trailer(output_.get());
    if (rc < 0 && result.ok()) result = fail("cannot finalize: " + av_error_string(rc));
    if (output_->pb != nullptr && (output_->oformat->flags & AVFMT_NOFILE) == 0) {
      rc = avio_closep(&output_->pb);
      if (rc < 0 && result.ok()) result = fail("cannot close: " + av_error_string(rc));
    }
    return result;
  }

  const std::string& describe() const override { return describe_; }
  std::uint64_t dropped_frames() const override { return dropped_frames_; }

 private:
  Error fail(const std::string& problem) const { return Error{target_ + ": " + problem}; }

  std::string muxer_name() const {
    if (transport_ == Transport::kRtp) return "rtp";
    std::string extension = std::filesystem::path(target_).extension().string();
    for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (extension == ".mp4") return "mp4";
    if (extension == ".mkv") return "matroska";
    return "";
  }

  Status open_encoder() {
    const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
    if (codec == nullptr) return fail("libavcodec was built without libx264");
    encoder_.reset(avcodec_alloc_context3(codec));
    if (!encoder_) return fail("out of memory allocating the encoder");
    AVCodecContext* c = encoder_.get();
    c->width = options_.width_px;
    c->height = options_.height_px;
    c->pix_fmt = AV_PIX_FMT_YUV420P;
    c->time_base = AVRational{1, options_.fps};
    c->framerate = AVRational{options_.fps, 1};
    c->bit_rate = static_cast<std::int64_t>(options_.bitrate_kbps) * 1000;
    // A keyframe a second: a late RTP receiver waits at most that for a
    // picture it can decode, and a file is cut into one-second fragments.
    c->gop_size = options_.fps;
    c->max_b_frames = 0;
    c->color_range = AVCOL_RANGE_MPEG;
    c->colorspace = AVCOL_SPC_SMPTE170M;  // libswscale's default matrix is BT.601
    c->color_primaries = AVCOL_PRI_BT709;
    c->color_trc = AVCOL_TRC_IEC61966_2_1;
    if (transport_ == Transport::kRtp) {
      // A VBV cap keeps keyframes from arriving as bursts that overflow
      // socket buffers.
      c->rc_max_rate = c->bit_rate;
      c->rc_buffer_size = static_cast<int>(c->bit_rate / 2);
    }
    // mp4/mkv keep SPS/PPS in the header; for RTP they go into the SDP
    // (sprop-parameter-sets), which both need as extradata.
    if (transport_ == Transport::kRtp || (output_->oformat->flags & AVFMT_GLOBALHEADER) != 0) {
      c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    }
    AVDictionary* x264_options = nullptr;
    av_dict_set(&x264_options, "preset", "ultrafast", 0);
    av_dict_set(&x264_options, "tune", "zerolatency", 0);
    const int rc = avcodec_open2(c, codec, &x264_options);
    av_dict_free(&x264_options);
    if (rc < 0) return fail("cannot open libx264: " + av_error_string(rc));
    return Status::success();
  }

  // Global headers take SPS/PPS out of the stream; dump_extra puts them back
  // in front of every keyframe so a receiver that missed the SDP's copy (or
  // joined late) can still start decoding.
  Status open_header_repeater() {
    const AVBitStreamFilter* filter = av_bsf_get_by_name("dump_extra");
    if (filter == nullptr) return fail("libavcodec has no dump_extra bitstream filter");
    AVBSFContext* raw = nullptr;
    int rc = av_bsf_alloc(filter, &raw);
    if (rc < 0) return fail("cannot allocate dump_extra: " + av_error_string(rc));
    bsf_.reset(raw);
    rc = avcodec_parameters_copy(bsf_->par_in, stream_->codecpar);
    if (rc < 0) return fail("cannot configure dump_extra: " + av_error_string(rc));
    bsf_->time_base_in = encoder_->time_base;
    rc = av_bsf_init(bsf_.get());
    if (rc < 0) return fail("cannot start dump_extra: " + av_error_string(rc));
    return Status::success();
  }

  Status drain_encoder() {
    while (true) {
      int rc = avcodec_receive_packet(encoder_.get(), packet_.get());
      if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return Status::success();
      if (rc < 0) return fail("encoder failed: " + av_error_string(rc));
      packet_->duration = 1;  // one frame in the 1/fps time base
      if (bsf_) {
        rc = av_bsf_send_packet(bsf_.get(), packet_.get());
        av_packet_unref(packet_.get());
        if (rc < 0) return fail("dump_extra failed: " + av_error_string(rc));
        if (Status s = drain_bsf(); !s.ok()) return s;
      } else if (Status s = mux(); !s.ok()) {
        return s;
      }
    }
  }

  Status drain_bsf() {
    while (true) {
      const int rc = av_bsf_receive_packet(bsf_.get(), packet_.get());
      if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return Status::success();
      if (rc < 0) return fail("dump_extra failed: " + av_error_string(rc));
      if (Status s = mux(); !s.ok()) return s;
    }
  }

  Status mux() {
    av_packet_rescale_ts(packet_.get(), encoder_->time_base, stream_->time_base);
    packet_->stream_index = stream_->index;
    const int rc = av_interleaved_write_frame(output_.get(), packet_.get());
    av_packet_unref(packet_.get());
    if (rc < 0) return fail("cannot write: " + av_error_string(rc));
    return Status::success();
  }

  Transport transport_;
  std::string target_;
  SinkOptions options_;
  std::string describe_;
  OutputContextPtr output_;
  CodecContextPtr encoder_;
  BsfPtr bsf_;
  AVStream* stream_ = nullptr;  // owned by output_
  FramePtr frame_;
  PacketPtr packet_;
  SwsPtr sws_;
  bool open_ = false;
  bool header_written_ = false;
  bool trailer_written_ = false;
  std::optional<std::int64_t> first_slot_;
  std::optional<std::int64_t> last_pts_;
  std::uint64_t dropped_frames_ = 0;
};

}  // namespace

Result<std::unique_ptr<FrameSink>> open_file_sink(const std::string& path,
                                                  const SinkOptions& options) {
  auto sink = std::make_unique<EncoderSink>(Transport::kFile, path, options);
  if (Status opened = sink->open(); !opened.ok()) return opened.error();
  return std::unique_ptr<FrameSink>(std::move(sink));
}

Result<std::unique_ptr<FrameSink>> open_rtp_sink(const std::string& url,
                                                 const SinkOptions& options) {
  auto sink = std::make_unique<EncoderSink>(Transport::kRtp, url, options);
  if (Status opened = sink->open(); !opened.ok()) return opened.error();
  return std::unique_ptr<FrameSink>(std::move(sink));
}

}  // namespace toonface::io::detail
