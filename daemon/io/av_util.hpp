// Small RAII and error helpers shared by the FFmpeg-based sources and sinks.
// Internal to toonface_io (not part of its interface).
#pragma once

#include <memory>
#include <string>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavcodec/bsf.h>
#include <libavformat/avformat.h>
#include <libavutil/frame.h>
#include <libswscale/swscale.h>
}

namespace toonface::io::detail {

// av_strerror() as a std::string ("No such file or directory", "Invalid data found ...").
std::string av_error_string(int errnum);

struct InputContextDeleter {
  void operator()(AVFormatContext* context) const { avformat_close_input(&context); }
};
struct CodecContextDeleter {
  void operator()(AVCodecContext* context) const { avcodec_free_context(&context); }
};
struct FrameDeleter {
  void operator()(AVFrame* frame) const { av_frame_free(&frame); }
};
struct PacketDeleter {
  void operator()(AVPacket* packet) const { av_packet_free(&packet); }
};
struct SwsDeleter {
  void operator()(SwsContext* context) const { sws_freeContext(context); }
};
struct BsfDeleter {
  void operator()(AVBSFContext* context) const { av_bsf_free(&context); }
};

using InputContextPtr = std::unique_ptr<AVFormatContext, InputContextDeleter>;
using CodecContextPtr = std::unique_ptr<AVCodecContext, CodecContextDeleter>;
using FramePtr = std::unique_ptr<AVFrame, FrameDeleter>;
using PacketPtr = std::unique_ptr<AVPacket, PacketDeleter>;
using SwsPtr = std::unique_ptr<SwsContext, SwsDeleter>;
using BsfPtr = std::unique_ptr<AVBSFContext, BsfDeleter>;

// Silences libav's console logging (unless someone already chose a level
// other than the default): failures reach callers as Error values, and a
// damaged stream's per-macroblock complaints would otherwise flood the journal.
void quiet_libav_logging();

}  // namespace toonface::io::detail
