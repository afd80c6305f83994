// Frame sinks: a video file, an RTP/H.264 stream, a v4l2loopback device.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "common/image.hpp"
#include "common/result.hpp"

namespace toonface::io {

enum class SinkKind { kFile, kRtp, kV4l2 };

// A parsed output URL:
//   "out.mp4", "out.mkv"      -> kFile (H.264 via libx264)
//   "rtp://HOST:PORT"         -> kRtp  (H.264 over RTP, SDP written to sdp_path)
//   "v4l2:/dev/videoN"        -> kV4l2 (v4l2loopback writer)
struct OutputSpec {
  SinkKind kind = SinkKind::kFile;
  std::string target;  // file path, "rtp://host:port", or device path
};

// Errors: "ftp://x: unknown output scheme (use a .mp4/.mkv path, rtp://HOST:PORT or
// v4l2:/dev/videoN)".
Result<OutputSpec> parse_output_url(const std::string& url);

enum class V4l2OutputFormat { kYuyv, kI420 };

struct SinkOptions {
  int width_px = 640;
  int height_px = 480;
  int fps = 30;
  std::string sdp_path;     // kRtp: where the SDP goes (required for kRtp)
  int bitrate_kbps = 2000;  // H.264 sinks
  V4l2OutputFormat v4l2_format = V4l2OutputFormat::kYuyv;
};

// One output. Created, written and closed on one thread (the render loop).
class FrameSink {
 public:
  virtual ~FrameSink() = default;

  // Requires frame.width_px/height_px == the SinkOptions size and format kRgba32.
  // pts_us is the output clock (frame k at k * 1e6 / fps). Must not block
  // for long: a v4l2 write with no reader, or a slow network, is not an error.
  virtual Status write(const ImageView& frame, std::int64_t pts_us) = 0;

  // Flushes and finalizes (the file plays afterwards). Idempotent.
  virtual Status close() = 0;

  virtual const std::string& describe() const = 0;

  // Frames write() accepted without passing on: a v4l2 write that would
  // block (no reader), or a frame whose pts rounds to the previous output
  // slot of an encoder sink. Counted, never an error.
  virtual std::uint64_t dropped_frames() const { return 0; }
};

// Opens the output. Writes the SDP (kRtp) before returning, so a receiver
// can start before the first packet. Refuses a v4l2 path that is not a
// character device.
Result<std::unique_ptr<FrameSink>> open_sink(const OutputSpec& spec, const SinkOptions& options);

}  // namespace toonface::io
