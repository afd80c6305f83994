// Frame sources: a recorded video (libavformat/libavcodec) or a V4L2 camera.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "common/result.hpp"
#include "daemon/io/frame.hpp"

namespace toonface::io {

struct SourceInfo {
  int width_px = 0;
  int height_px = 0;
  double fps = 0;           // nominal rate: the file's average rate or the camera's interval
  double duration_s = 0;    // 0 when unknown (cameras)
  std::string description;  // for logs: "video14.wmv (wmv2 640x480 15 fps)"
};

// A source delivers frames in order on the thread that calls read().
// Not thread-safe: one thread (the capture thread) owns a source.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual const SourceInfo& info() const = 0;

  // The next frame, converted to BGR24 at the source's own size, rows
  // bgr24_stride_bytes(width) apart (daemon/io/frame.hpp), in a buffer
  // leased from `pool` (pool.buffer_bytes() >= bgr24_frame_bytes(width, height)).
  //   value with a frame  -> a new frame
  //   value nullopt       -> clean end of stream (files only)
  //   Error               -> the source failed (corrupt data, device gone,
  //                          select() timeout); the caller may reopen.
  // When the pool has no free buffer the source still consumes the frame
  // (capture never stalls), counts it in dropped_no_buffer() and goes on to
  // the next one.
  virtual Result<std::optional<Frame>> read(FramePool& pool) = 0;

  virtual std::uint64_t dropped_no_buffer() const = 0;
};

struct FileSourceOptions {
  // Pace delivery at the file's own rate, as a camera would deliver it.
  bool realtime = false;
  // At the end of the stream, read() gives an Error instead of the clean end
  // when the file delivered no frame at all, or ended well before the
  // duration its header announces (more than max(0.5 s, 3 frames) short:
  // FFmpeg reads many cut files to a "clean" end). For the commands that
  // read a file once (replay, track-video, bench, eval); the daemon's file
  // input, which may loop, leaves it off.
  bool require_complete = true;
};

// The frame sizes a file may have (either way round): below 16x16 there is
// no face to find, and above 8K (8192x4320) each pooled BGR24 frame would
// take over 100 MB. Checked before anything is decoded (libavcodec is also
// told the limit, so a stream that lies in its header cannot allocate more).
inline constexpr int kMinFileFrameSide = 16;
inline constexpr int kMaxFileFrameSide = 8192;
inline constexpr long long kMaxFileFramePixels = 8192LL * 4320;

// Timestamps that jump forward or back by more than this from one frame to
// the next are a broken clock, not time that passed: the frame comes one
// nominal frame interval after the one before. (A replay renders every
// output tick up to the last frame's time: one pts flipped to 9308 s made
// 41 MB of output.)
inline constexpr double kMaxTimestampJumpS = 5.0;

// Only regular files: a FIFO or a device is refused at once (reading one
// would block for ever; a camera is "v4l2:/dev/videoN"), and only the
// "file" protocol (no "pipe:", no network URLs). Errors name the file:
// "clip.mp4: no video stream", "big.mkv: frame size 16000x16000 is beyond
// 8192x4320".
Result<std::unique_ptr<FrameSource>> open_file_source(const std::string& path,
                                                      const FileSourceOptions& options);

struct V4l2SourceOptions {
  int width_px = 640;
  int height_px = 480;
  double fps = 30;
  int timeout_ms = 2000;  // select() timeout before read() reports the camera stalled
};

// mmap streaming, YUYV or MJPEG (whichever the device offers at that size,
// YUYV preferred). Errors name the device: "/dev/video0: not a V4L2 capture device".
Result<std::unique_ptr<FrameSource>> open_v4l2_source(const std::string& device,
                                                      const V4l2SourceOptions& options);

}  // namespace toonface::io
