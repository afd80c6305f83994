// The concrete sinks behind open_sink(). Internal to toonface_io.
#pragma once

#include <memory>
#include <string>

#include "daemon/io/sink.hpp"

namespace toonface::io::detail {

// H.264 (libx264) into an .mp4/.mkv file. The container follows the extension.
Result<std::unique_ptr<FrameSink>> open_file_sink(const std::string& path,
                                                  const SinkOptions& options);

// H.264 over RTP to "rtp://host:port"; options.sdp_path receives the SDP
// before this returns.
Result<std::unique_ptr<FrameSink>> open_rtp_sink(const std::string& url,
                                                 const SinkOptions& options);

// Raw YUYV/I420 frames written to a v4l2loopback device node.
Result<std::unique_ptr<FrameSink>> open_v4l2_loopback_sink(const std::string& device,
                                                           const SinkOptions& options);

}  // namespace toonface::io::detail
