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

// One output. Used by one thread at a time (the render loop, or the live
// pipeline's output thread), which hands it on with the thread's start/join.
class FrameSink {
 public:
  virtual ~FrameSink() = default;

  // Requires frame.width_px/height_px == the SinkOptions size and format kRgba32.
  // pts_us is the output clock (frame k at k * 1e6 / fps), rising; an
  // encoder's stream starts at the first frame written (its pts 0), so a
  // sink may join a clock already running. Must not block
  // for long: a v4l2 write with no reader, or a slow network, is not an error.
  virtual Status write(const ImageView& frame, std::int64_t pts_us) = 0;

  // The frame the next write() will get, handed over ahead of that write's
  // time (the live output thread, between two ticks): a sink may do its slow
  // part, a colour conversion, now, and write() then only sends it. Errors
  // show in that write().
  virtual void prepare(const ImageView& /*frame*/) {}

  // The same picture as the previous write() again, at a later pts (a live
  // output at a fixed rate whose renderer is late). A sink may reuse what
  // it made of that frame; by default it is written anew.
  virtual Status repeat(const ImageView& frame, std::int64_t pts_us) {
    return write(frame, pts_us);
  }

  // Flushes and finalizes (the file plays afterwards). Idempotent.
  virtual Status close() = 0;

  virtual const std::string& describe() const = 0;

  // Whether a live pipeline must write this sink at exactly its frame rate,
  // repeating the newest frame when the renderer is late: a sink whose
  // readers see no timestamps they trust (a v4l2loopback camera: video-call
  // programs expect a steady camera). Encoder sinks carry pts, so a late
  // frame shows as a gap a player fills.
  virtual bool wants_fixed_rate() const { return false; }

  // Frames write() accepted without passing on: a v4l2 write that would
  // block (no reader), or a frame whose pts rounds to the previous output
  // slot of an encoder sink. Counted, never an error.
  virtual std::uint64_t dropped_frames() const { return 0; }
};

// Opens the output. Writes the SDP (kRtp) before returning, so a receiver
// can start before the first packet, through a unique temporary name that
// never follows a symlink. Refuses a v4l2 path that is not a
// character device.
Result<std::unique_ptr<FrameSink>> open_sink(const OutputSpec& spec, const SinkOptions& options);

}  // namespace toonface::io
