// A V4L2 camera as a frame source: mmap streaming, YUYV (libswscale) or
// MJPEG (libavcodec) to BGR24.
#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/select.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <optional>
#include <vector>

#include "common/check.hpp"
#include "daemon/io/av_util.hpp"
#include "daemon/io/capture_format.hpp"
#include "daemon/io/source.hpp"
#include "daemon/io/v4l2_util.hpp"

namespace toonface::io {
namespace {

using detail::errno_string;
using detail::xioctl;

using detail::av_error_string;

constexpr unsigned kRequestedBuffers = 4;

std::string fourcc_name(std::uint32_t fourcc) {
  std::string name(4, ' ');
  for (int i = 0; i < 4; ++i)
    name[static_cast<std::size_t>(i)] = static_cast<char>((fourcc >> (8 * i)) & 0xff);
  return name;
}

struct MappedBuffer {
  void* start = MAP_FAILED;
  std::size_t length = 0;
};

class V4l2Source final : public FrameSource {
 public:
  V4l2Source(std::string device, V4l2SourceOptions options)
      : device_(std::move(device)), options_(options) {}

  ~V4l2Source() override { release(); }

  Status open() {
    struct stat st {};
    if (::stat(device_.c_str(), &st) != 0) return fail(errno_string(errno));
    if (!S_ISCHR(st.st_mode)) return fail("not a character device");
    fd_ = ::open(device_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) return fail(errno_string(errno));

    v4l2_capability caps{};
    if (xioctl(fd_, VIDIOC_QUERYCAP, &caps) != 0) {
      if (errno == ENOTTY || errno == EINVAL) return fail("not a V4L2 capture device");
      return fail("VIDIOC_QUERYCAP: " + errno_string(errno));
    }
    // device_caps describes this node; capabilities the whole physical device.
    const std::uint32_t node_caps =
        (caps.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? caps.device_caps : caps.capabilities;
    if ((node_caps & V4L2_CAP_VIDEO_CAPTURE) == 0) return fail("not a V4L2 capture device");
    if ((node_caps & V4L2_CAP_STREAMING) == 0) return fail("does not support streaming I/O");
    card_ = reinterpret_cast<const char*>(caps.card);

    if (Status s = negotiate_format(); !s.ok()) return s;
    set_frame_interval();
    if (Status s = start_streaming(); !s.ok()) return s;
    if (pixel_format_ == V4L2_PIX_FMT_MJPEG) {
      if (Status s = open_mjpeg_decoder(); !s.ok()) return s;
    }

    info_.width_px = width_;
    info_.height_px = height_;
    info_.duration_s = 0;
    info_.description = device_ + " (" + card_ + ", " + fourcc_name(pixel_format_) + " " +
                        std::to_string(width_) + "x" + std::to_string(height_) + " " +
                        std::to_string(static_cast<int>(std::lround(info_.fps))) + " fps)";
    return Status::success();
  }

  const SourceInfo& info() const override { return info_; }
  std::uint64_t dropped_no_buffer() const override { return dropped_no_buffer_; }

  Result<std::optional<Frame>> read(FramePool& pool) override {
    if (fd_ < 0) return fail("device gone (closed after an earlier error)");
    while (true) {
      if (Status s = wait_readable(); !s.ok()) return s.error();
      v4l2_buffer buffer{};
      buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      buffer.memory = V4L2_MEMORY_MMAP;
      if (xioctl(fd_, VIDIOC_DQBUF, &buffer) != 0) {
        if (errno == EAGAIN) continue;  // woken without a filled buffer
        return device_error("VIDIOC_DQBUF", errno);
      }
      auto frame = deliver(buffer, pool);
      // The buffer goes back to the driver whatever happened to its frame,
      // or capture would run out of buffers.
      if (xioctl(fd_, VIDIOC_QBUF, &buffer) != 0) return device_error("VIDIOC_QBUF", errno);
      if (!frame.ok()) return frame.error();
      if (frame.value()) return std::move(frame.value());
    }
  }

 private:
  Error fail(const std::string& problem) const { return Error{device_ + ": " + problem}; }

  // A device that is gone is let go at once (buffers unmapped, fd closed),
  // whoever still owns this source: an open fd or a mapping would keep the
  // driver in use, so its module could not be removed and a driver that
  // reconnects when its last user leaves (vivid) would never come back.
  Error device_error(const char* what, int err) {
    if (err == ENODEV || err == EIO) {
      release();
      return fail("device gone (" + errno_string(err) + ")");
    }
    return fail(std::string(what) + ": " + errno_string(err));
  }

  void release() {
    if (fd_ < 0) return;
    if (streaming_) {
      v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      xioctl(fd_, VIDIOC_STREAMOFF, &type);
      streaming_ = false;
    }
    for (MappedBuffer& buffer : buffers_) {
      if (buffer.start != MAP_FAILED) ::munmap(buffer.start, buffer.length);
      buffer.start = MAP_FAILED;
    }
    buffers_.clear();
    ::close(fd_);
    fd_ = -1;
  }

  bool offers_format(std::uint32_t fourcc) const {
    v4l2_fmtdesc desc{};
    desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    for (desc.index = 0; xioctl(fd_, VIDIOC_ENUM_FMT, &desc) == 0; ++desc.index) {
      if (desc.pixelformat == fourcc) return true;
    }
    return false;
  }

  // The highest rate the driver lists for a format at a size; 0 when it
  // lists none (VIDIOC_ENUM_FRAMEINTERVALS is optional).
  double max_fps(std::uint32_t fourcc, int width_px, int height_px) const {
    v4l2_frmivalenum ival{};
    ival.pixel_format = fourcc;
    ival.width = static_cast<std::uint32_t>(width_px);
    ival.height = static_cast<std::uint32_t>(height_px);
    double best = 0;
    for (ival.index = 0; xioctl(fd_, VIDIOC_ENUM_FRAMEINTERVALS, &ival) == 0; ++ival.index) {
      // Discrete: one interval per entry; stepwise and continuous: the
      // shortest interval is `min`, in the first and only entry.
      const v4l2_fract f =
          ival.type == V4L2_FRMIVAL_TYPE_DISCRETE ? ival.discrete : ival.stepwise.min;
      if (f.numerator > 0) best = std::max(best, static_cast<double>(f.denominator) / f.numerator);
      if (ival.type != V4L2_FRMIVAL_TYPE_DISCRETE) break;
    }
    return best;
  }

  // S_FMT may adjust the size or the format; a format the driver swaps for
  // another is not accepted, a different size is (the frames say their size).
  // Of YUYV and MJPEG, the one choose_capture_format() picks from what the
  // driver would give (TRY_FMT) is tried first.
  Status negotiate_format() {
    std::vector<CaptureFormatOffer> offers;
    for (std::uint32_t fourcc : {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG}) {
      if (!offers_format(fourcc)) continue;
      CaptureFormatOffer o{fourcc, options_.width_px, options_.height_px, 0};
      v4l2_format format = requested_format(fourcc);
      if (xioctl(fd_, VIDIOC_TRY_FMT, &format) == 0 && format.fmt.pix.pixelformat == fourcc) {
        o.width_px = static_cast<int>(format.fmt.pix.width);
        o.height_px = static_cast<int>(format.fmt.pix.height);
      }
      o.max_fps = max_fps(fourcc, o.width_px, o.height_px);
      offers.push_back(o);
    }
    if (offers.empty()) return fail("offers neither YUYV nor MJPEG");
    const std::size_t first =
        choose_capture_format(offers, options_.width_px, options_.height_px, options_.fps);
    std::rotate(offers.begin(), offers.begin() + static_cast<long>(first),
                offers.begin() + static_cast<long>(first) + 1);
    for (const CaptureFormatOffer& o : offers) {
      const std::uint32_t fourcc = o.fourcc;
      v4l2_format format = requested_format(fourcc);
      if (xioctl(fd_, VIDIOC_S_FMT, &format) != 0) {
        if (errno == EBUSY) return fail("busy (another program is capturing)");
        continue;
      }
      if (format.fmt.pix.pixelformat != fourcc) continue;
      pixel_format_ = fourcc;
      width_ = static_cast<int>(format.fmt.pix.width);
      height_ = static_cast<int>(format.fmt.pix.height);
      bytes_per_line_ = static_cast<int>(format.fmt.pix.bytesperline);
      if (fourcc == V4L2_PIX_FMT_YUYV && bytes_per_line_ < width_ * 2) bytes_per_line_ = width_ * 2;
      return Status::success();
    }
    return fail("cannot set YUYV or MJPEG at " + std::to_string(options_.width_px) + "x" +
                std::to_string(options_.height_px));
  }

  v4l2_format requested_format(std::uint32_t fourcc) const {
    v4l2_format format{};
    format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    format.fmt.pix.width = static_cast<std::uint32_t>(options_.width_px);
    format.fmt.pix.height = static_cast<std::uint32_t>(options_.height_px);
    format.fmt.pix.pixelformat = fourcc;
    format.fmt.pix.field = V4L2_FIELD_NONE;
    return format;
  }

  // The frame interval is a request: drivers round it to what they support,
  // and some have no S_PARM at all, so failure only leaves the default rate.
  void set_frame_interval() {
    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd_, VIDIOC_G_PARM, &parm) == 0 &&
        (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME) != 0 && options_.fps > 0) {
      parm.parm.capture.timeperframe.numerator = 1000;
      parm.parm.capture.timeperframe.denominator =
          static_cast<std::uint32_t>(std::lround(options_.fps * 1000.0));
      xioctl(fd_, VIDIOC_S_PARM, &parm);
    }
    const v4l2_fract interval = parm.parm.capture.timeperframe;
    if (xioctl(fd_, VIDIOC_G_PARM, &parm) == 0 && parm.parm.capture.timeperframe.numerator > 0) {
      info_.fps = static_cast<double>(parm.parm.capture.timeperframe.denominator) /
                  parm.parm.capture.timeperframe.numerator;
    } else if (interval.numerator > 0) {
      info_.fps = static_cast<double>(interval.denominator) / interval.numerator;
    } else {
      info_.fps = options_.fps;
    }
  }

  Status start_streaming() {
    v4l2_requestbuffers request{};
    request.count = kRequestedBuffers;
    request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    request.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_REQBUFS, &request) != 0) {
      return fail("VIDIOC_REQBUFS: " + errno_string(errno));
    }
    if (request.count < 2)
      return fail("driver granted only " + std::to_string(request.count) + " capture buffers");
    buffers_.resize(request.count);
    for (std::uint32_t i = 0; i < request.count; ++i) {
      v4l2_buffer buffer{};
      buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      buffer.memory = V4L2_MEMORY_MMAP;
      buffer.index = i;
      if (xioctl(fd_, VIDIOC_QUERYBUF, &buffer) != 0)
        return fail("VIDIOC_QUERYBUF: " + errno_string(errno));
      void* start =
          ::mmap(nullptr, buffer.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buffer.m.offset);
      if (start == MAP_FAILED) return fail("mmap: " + errno_string(errno));
      buffers_[i] = MappedBuffer{start, buffer.length};
    }
    for (std::uint32_t i = 0; i < request.count; ++i) {
      v4l2_buffer buffer{};
      buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      buffer.memory = V4L2_MEMORY_MMAP;
      buffer.index = i;
      if (xioctl(fd_, VIDIOC_QBUF, &buffer) != 0)
        return fail("VIDIOC_QBUF: " + errno_string(errno));
    }
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd_, VIDIOC_STREAMON, &type) != 0)
      return fail("VIDIOC_STREAMON: " + errno_string(errno));
    streaming_ = true;
    return Status::success();
  }

  Status open_mjpeg_decoder() {
    const AVCodec* codec = avcodec_find_decoder(AV_CODEC_ID_MJPEG);
    if (codec == nullptr) return fail("libavcodec has no MJPEG decoder");
    decoder_.reset(avcodec_alloc_context3(codec));
    if (!decoder_) return fail("out of memory allocating the MJPEG decoder");
    const int rc = avcodec_open2(decoder_.get(), codec, nullptr);
    if (rc < 0) return fail("cannot open the MJPEG decoder: " + av_error_string(rc));
    packet_.reset(av_packet_alloc());
    decoded_.reset(av_frame_alloc());
    if (!packet_ || !decoded_) return fail("out of memory");
    return Status::success();
  }

  Status wait_readable() {
    while (true) {
      fd_set readable;
      FD_ZERO(&readable);
      FD_SET(fd_, &readable);
      timeval timeout{};
      timeout.tv_sec = options_.timeout_ms / 1000;
      timeout.tv_usec = (options_.timeout_ms % 1000) * 1000;
      const int rc = ::select(fd_ + 1, &readable, nullptr, nullptr, &timeout);
      if (rc > 0) return Status::success();
      if (rc == 0)
        return fail("no frame within " + std::to_string(options_.timeout_ms) +
                    " ms (camera stalled)");
      if (errno == EINTR) continue;
      return device_error("select", errno);
    }
  }

  // nullopt: the frame was consumed without being delivered (no free pool
  // buffer, an MJPEG frame that does not decode, an error-flagged buffer).
  Result<std::optional<Frame>> deliver(const v4l2_buffer& buffer, FramePool& pool) {
    const std::uint64_t sequence = next_sequence(buffer.sequence);
    const std::int64_t stamp_us =
        static_cast<std::int64_t>(buffer.timestamp.tv_sec) * 1'000'000 + buffer.timestamp.tv_usec;
    if (!first_stamp_us_) first_stamp_us_ = stamp_us;
    std::int64_t time_us = stamp_us - *first_stamp_us_;
    if (last_time_us_ && time_us <= *last_time_us_) time_us = *last_time_us_ + 1;
    last_time_us_ = time_us;

    if (buffer.index >= buffers_.size()) return fail("driver returned an unknown buffer index");
    if ((buffer.flags & V4L2_BUF_FLAG_ERROR) != 0) return std::optional<Frame>{};

    std::optional<FrameLease> lease = pool.acquire();
    if (!lease) {
      ++dropped_no_buffer_;
      return std::optional<Frame>{};
    }
    Frame out;
    out.width_px = width_;
    out.height_px = height_;
    out.stride_bytes = bgr24_stride_bytes(width_);
    out.format = PixelFormat::kBgr24;
    out.capture_time_us = time_us;
    out.sequence = sequence;
    TOONFACE_CHECK(lease->size_bytes() >= static_cast<std::size_t>(out.stride_bytes) *
                                              static_cast<std::size_t>(out.height_px),
                   "FramePool buffers are smaller than the camera's BGR24 frames");
    out.pixels = std::move(*lease);

    const auto* bytes = static_cast<const std::uint8_t*>(buffers_[buffer.index].start);
    const std::size_t used = std::min<std::size_t>(buffer.bytesused, buffers_[buffer.index].length);
    auto converted = pixel_format_ == V4L2_PIX_FMT_YUYV ? convert_yuyv(bytes, used, out)
                                                        : convert_mjpeg(bytes, used, out);
    if (!converted.ok()) return converted.error();
    if (!converted.value()) return std::optional<Frame>{};
    return std::optional<Frame>{std::move(out)};
  }

  // The driver's 32-bit sequence, from 0 at the first frame, so frames the
  // driver dropped (the reader fell behind) show as gaps. A driver that does
  // not count (or restarts its count) still gets rising numbers.
  std::uint64_t next_sequence(std::uint32_t driver_sequence) {
    std::uint64_t sequence = 0;
    if (last_driver_sequence_) {
      const std::uint32_t step = driver_sequence - *last_driver_sequence_;  // wraps
      constexpr std::uint32_t kPlausibleGap = 1u << 16;
      sequence = last_sequence_ + (step >= 1 && step <= kPlausibleGap ? step : 1);
    }
    last_driver_sequence_ = driver_sequence;
    last_sequence_ = sequence;
    return sequence;
  }

  Result<bool> convert_yuyv(const std::uint8_t* bytes, std::size_t used, const Frame& out) {
    if (used < static_cast<std::size_t>(bytes_per_line_) * static_cast<std::size_t>(height_)) {
      return false;  // a short buffer is a damaged frame, not a dead camera
    }
    sws_ = detail::SwsPtr(sws_getCachedContext(sws_.release(), width_, height_, AV_PIX_FMT_YUYV422,
                                               width_, height_, AV_PIX_FMT_BGR24, SWS_BILINEAR,
                                               nullptr, nullptr, nullptr));
    if (!sws_) return fail("cannot convert YUYV to BGR24");
    const std::uint8_t* src[4] = {bytes, nullptr, nullptr, nullptr};
    const int src_stride[4] = {bytes_per_line_, 0, 0, 0};
    std::uint8_t* dst[4] = {out.pixels.data(), nullptr, nullptr, nullptr};
    const int dst_stride[4] = {out.stride_bytes, 0, 0, 0};
    sws_scale(sws_.get(), src, src_stride, 0, height_, dst, dst_stride);
    return true;
  }

  Result<bool> convert_mjpeg(const std::uint8_t* bytes, std::size_t used, const Frame& out) {
    if (used == 0) return false;
    // The packet borrows the mmap'd bytes: the decoder copies what it keeps
    // before avcodec_send_packet returns for an unref-counted packet.
    packet_->data = const_cast<std::uint8_t*>(bytes);
    packet_->size = static_cast<int>(used);
    int rc = avcodec_send_packet(decoder_.get(), packet_.get());
    packet_->data = nullptr;
    packet_->size = 0;
    if (rc < 0) return false;  // one corrupt JPEG: skip it
    rc = avcodec_receive_frame(decoder_.get(), decoded_.get());
    if (rc < 0) return false;
    if (decoded_->width != width_ || decoded_->height != height_) {
      av_frame_unref(decoded_.get());
      return false;
    }
    sws_ = detail::SwsPtr(sws_getCachedContext(
        sws_.release(), width_, height_, static_cast<AVPixelFormat>(decoded_->format), width_,
        height_, AV_PIX_FMT_BGR24, SWS_BILINEAR, nullptr, nullptr, nullptr));
    if (!sws_) {
      av_frame_unref(decoded_.get());
      return fail("cannot convert decoded MJPEG to BGR24");
    }
    std::uint8_t* dst[4] = {out.pixels.data(), nullptr, nullptr, nullptr};
    const int dst_stride[4] = {out.stride_bytes, 0, 0, 0};
    sws_scale(sws_.get(), decoded_->data, decoded_->linesize, 0, height_, dst, dst_stride);
    av_frame_unref(decoded_.get());
    return true;
  }

  std::string device_;
  V4l2SourceOptions options_;
  SourceInfo info_;
  std::string card_;
  int fd_ = -1;
  bool streaming_ = false;
  std::vector<MappedBuffer> buffers_;
  std::uint32_t pixel_format_ = 0;
  int width_ = 0;
  int height_ = 0;
  int bytes_per_line_ = 0;
  detail::SwsPtr sws_;
  detail::CodecContextPtr decoder_;
  detail::PacketPtr packet_;
  detail::FramePtr decoded_;
  std::optional<std::int64_t> first_stamp_us_;
  std::optional<std::int64_t> last_time_us_;
  std::optional<std::uint32_t> last_driver_sequence_;
  std::uint64_t last_sequence_ = 0;
  std::uint64_t dropped_no_buffer_ = 0;
};

}  // namespace

Result<std::unique_ptr<FrameSource>> open_v4l2_source(const std::string& device,
                                                      const V4l2SourceOptions& options) {
  TOONFACE_CHECK(options.width_px > 0 && options.height_px > 0, "V4L2 size must be positive");
  TOONFACE_CHECK(options.timeout_ms > 0, "V4L2 timeout must be positive");
  auto source = std::make_unique<V4l2Source>(device, options);
  if (Status opened = source->open(); !opened.ok()) return opened.error();
  return std::unique_ptr<FrameSource>(std::move(source));
}

}  // namespace toonface::io
