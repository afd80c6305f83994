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

  // The next frame, converted to BGR24 at the source's own size, in a buffer
  // leased from `pool` (pool.buffer_bytes() >= width*height*3).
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
};

// Errors name the file: "clip.mp4: no video stream".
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
