// Raw frames into a v4l2loopback device, which video-call programs then
// open as a camera.
#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "common/check.hpp"
#include "daemon/io/av_util.hpp"
#include "daemon/io/sink_factories.hpp"
#include "daemon/io/v4l2_util.hpp"

namespace toonface::io::detail {
namespace {

class V4l2LoopbackSink final : public FrameSink {
 public:
  V4l2LoopbackSink(std::string device, SinkOptions options)
      : device_(std::move(device)), options_(std::move(options)) {
    describe_ = "v4l2loopback " + device_ +
                (options_.v4l2_format == V4l2OutputFormat::kYuyv ? " (YUYV)" : " (I420)");
  }

  ~V4l2LoopbackSink() override { (void)close(); }

  Status open() {
    // Checked before open(): opening a missing /dev/videoN with O_CREAT (as
    // a naive ofstream would) creates a regular file that then silently
    // swallows every frame.
    struct stat st {};
    if (::stat(device_.c_str(), &st) != 0) return fail(errno_string(errno));
    if (!S_ISCHR(st.st_mode)) return fail("not a character device (is v4l2loopback loaded?)");
    fd_ = ::open(device_.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) return fail(errno_string(errno));
    // The node could have been swapped between stat() and open().
    if (::fstat(fd_, &st) != 0 || !S_ISCHR(st.st_mode)) return fail("not a character device");

    v4l2_capability caps{};
    if (xioctl(fd_, VIDIOC_QUERYCAP, &caps) != 0) {
      if (errno == ENOTTY || errno == EINVAL) return fail("not a V4L2 device");
      return fail("VIDIOC_QUERYCAP: " + errno_string(errno));
    }
    const std::uint32_t node_caps =
        (caps.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? caps.device_caps : caps.capabilities;
    if ((node_caps & V4L2_CAP_VIDEO_OUTPUT) == 0) return fail("not a V4L2 output device");

    const int w = options_.width_px;
    const int h = options_.height_px;
    const bool yuyv = options_.v4l2_format == V4l2OutputFormat::kYuyv;
    frame_bytes_ =
        yuyv ? static_cast<std::size_t>(w) * h * 2 : static_cast<std::size_t>(w) * h * 3 / 2;
    v4l2_format format{};
    format.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    format.fmt.pix.width = static_cast<std::uint32_t>(w);
    format.fmt.pix.height = static_cast<std::uint32_t>(h);
    format.fmt.pix.pixelformat = yuyv ? V4L2_PIX_FMT_YUYV : V4L2_PIX_FMT_YUV420;
    format.fmt.pix.field = V4L2_FIELD_NONE;
    format.fmt.pix.bytesperline = static_cast<std::uint32_t>(yuyv ? w * 2 : w);
    format.fmt.pix.sizeimage = static_cast<std::uint32_t>(frame_bytes_);
    format.fmt.pix.colorspace = V4L2_COLORSPACE_SRGB;
    if (xioctl(fd_, VIDIOC_S_FMT, &format) != 0) {
      return fail("VIDIOC_S_FMT " + std::to_string(w) + "x" + std::to_string(h) + ": " +
                  errno_string(errno));
    }
    if (format.fmt.pix.width != static_cast<std::uint32_t>(w) ||
        format.fmt.pix.height != static_cast<std::uint32_t>(h) ||
        format.fmt.pix.pixelformat != (yuyv ? V4L2_PIX_FMT_YUYV : V4L2_PIX_FMT_YUV420)) {
      return fail("device refused " + std::to_string(w) + "x" + std::to_string(h) +
                  (yuyv ? " YUYV" : " I420") + " (another writer may own its format)");
    }

    // The rate is what readers see in their format negotiation; a
    // v4l2loopback without S_PARM support still carries the frames.
    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    parm.parm.output.timeperframe.numerator = 1;
    parm.parm.output.timeperframe.denominator = static_cast<std::uint32_t>(options_.fps);
    (void)xioctl(fd_, VIDIOC_S_PARM, &parm);

    // Frames go in with write(), but v4l2loopback (0.12) marks an opener as
    // its writer only on STREAMON. Without it, an exclusive_caps=1 device
    // offers no capture until the first write (early readers get ENODEV),
    // and after we close it offers no output either: a restarted daemon
    // finds "not a V4L2 output device" until the module is reloaded. With
    // it the device is a camera from here on. Not fatal where unsupported.
    v4l2_buf_type stream_type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    (void)xioctl(fd_, VIDIOC_STREAMON, &stream_type);

    buffer_.resize(frame_bytes_);
    sws_.reset(sws_getContext(w, h, AV_PIX_FMT_RGBA, w, h,
                              yuyv ? AV_PIX_FMT_YUYV422 : AV_PIX_FMT_YUV420P, SWS_BILINEAR, nullptr,
                              nullptr, nullptr));
    if (!sws_) return fail("cannot convert RGBA to the device format");
    return Status::success();
  }

  Status write(const ImageView& image, std::int64_t /*pts_us*/) override {
    if (fd_ < 0) return fail("write after close");
    if (!prepared_) convert(image);
    prepared_ = false;
    return write_buffer();
  }

  // Converts now; the next write() (with this frame) only sends it.
  void prepare(const ImageView& image) override {
    if (fd_ < 0) return;
    convert(image);
    prepared_ = true;
  }

  // The converted frame of the previous write() again: a repeat costs one
  // write(2), not a conversion (which is most of a write under emulation).
  Status repeat(const ImageView& image, std::int64_t pts_us) override {
    if (!have_frame_) return write(image, pts_us);
    if (fd_ < 0) return fail("write after close");
    return write_buffer();
  }

  Status close() override {
    if (fd_ >= 0) {
      ::close(fd_);
      fd_ = -1;
    }
    return Status::success();
  }

  const std::string& describe() const override { return describe_; }
  bool wants_fixed_rate() const override { return true; }
  std::uint64_t dropped_frames() const override { return dropped_frames_; }

 private:
  Error fail(const std::string& problem) const { return Error{device_ + ": " + problem}; }

  // RGBA -> the device format, into buffer_.
  void convert(const ImageView& image) {
    TOONFACE_CHECK(image.format == PixelFormat::kRgba32, "v4l2loopback sink takes RGBA frames");
    TOONFACE_CHECK(image.width_px == options_.width_px && image.height_px == options_.height_px,
                   "frame size differs from the sink's configured size");
    const int w = options_.width_px;
    const int h = options_.height_px;
    std::uint8_t* dst[4] = {};
    int dst_stride[4] = {};
    if (options_.v4l2_format == V4l2OutputFormat::kYuyv) {
      dst[0] = buffer_.data();
      dst_stride[0] = w * 2;
    } else {
      dst[0] = buffer_.data();
      dst[1] = dst[0] + static_cast<std::ptrdiff_t>(w) * h;
      dst[2] = dst[1] + static_cast<std::ptrdiff_t>(w / 2) * (h / 2);
      dst_stride[0] = w;
      dst_stride[1] = w / 2;
      dst_stride[2] = w / 2;
    }
    const std::uint8_t* src[4] = {image.data, nullptr, nullptr, nullptr};
    const int src_stride[4] = {image.stride_bytes, 0, 0, 0};
    sws_scale(sws_.get(), src, src_stride, 0, h, dst, dst_stride);
    have_frame_ = true;
  }

  Status write_buffer() {
    ssize_t written;
    do {
      written = ::write(fd_, buffer_.data(), buffer_.size());
    } while (written < 0 && errno == EINTR);
    if (written < 0) {
      if (errno == EAGAIN) {  // no reader, or the reader is behind
        ++dropped_frames_;
        return Status::success();
      }
      if (errno == ENODEV || errno == EIO) return fail("device gone (" + errno_string(errno) + ")");
      return fail("write: " + errno_string(errno));
    }
    if (static_cast<std::size_t>(written) != buffer_.size()) ++dropped_frames_;  // torn frame
    return Status::success();
  }

  std::string device_;
  SinkOptions options_;
  std::string describe_;
  int fd_ = -1;
  std::size_t frame_bytes_ = 0;
  std::vector<std::uint8_t> buffer_;
  SwsPtr sws_;
  bool have_frame_ = false;  // buffer_ holds a converted frame
  bool prepared_ = false;    // ... by prepare(), for the next write()
  std::uint64_t dropped_frames_ = 0;
};

}  // namespace

Result<std::unique_ptr<FrameSink>> open_v4l2_loopback_sink(const std::string& device,
                                                           const SinkOptions& options) {
  auto sink = std::make_unique<V4l2LoopbackSink>(device, options);
  if (Status opened = sink->open(); !opened.ok()) return opened.error();
  return std::unique_ptr<FrameSink>(std::move(sink));
}

}  // namespace toonface::io::detail
