// Output URL parsing and the open_sink() dispatch.
#include <algorithm>
#include <cctype>
#include <charconv>

#include "daemon/io/sink.hpp"
#include "daemon/io/sink_factories.hpp"

namespace toonface::io {
namespace {

constexpr const char* kUsage = "(use a .mp4/.mkv path, rtp://HOST:PORT or v4l2:/dev/videoN)";

bool starts_with(const std::string& text, const std::string& prefix) {
  return text.rfind(prefix, 0) == 0;
}

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

Result<OutputSpec> parse_rtp(const std::string& url) {
  const std::string rest = url.substr(std::string("rtp://").size());
  // IPv6 literals come bracketed ("[::1]:5004"), so the port is after the last colon.
  const auto colon = rest.rfind(':');
  if (colon == std::string::npos) return Error{url + ": RTP output needs a port (rtp://HOST:PORT)"};
  const std::string host = rest.substr(0, colon);
  const std::string port_text = rest.substr(colon + 1);
  if (host.empty() || host == "[]")
    return Error{url + ": RTP output needs a host (rtp://HOST:PORT)"};
  if (host.find_first_of("/?#@") != std::string::npos) {
    return Error{url + ": bad RTP host '" + host + "'"};
  }
  if (host.find(':') != std::string::npos && !(host.front() == '[' && host.back() == ']')) {
    return Error{url + ": IPv6 RTP hosts must be bracketed (rtp://[::1]:PORT)"};
  }
  int port = 0;
  const char* begin = port_text.data();
  const char* end = begin + port_text.size();
  const auto [parsed_end, ec] = std::from_chars(begin, end, port);
  if (port_text.empty() || ec != std::errc() || parsed_end != end || port < 1 || port > 65535) {
    return Error{url + ": bad RTP port '" + port_text + "' (1-65535)"};
  }
  return OutputSpec{SinkKind::kRtp, url};
}

}  // namespace

Result<OutputSpec> parse_output_url(const std::string& url) {
  if (url.empty()) return Error{std::string("empty output URL ") + kUsage};
  if (starts_with(url, "rtp://")) return parse_rtp(url);
  if (starts_with(url, "v4l2:")) {
    const std::string device = url.substr(std::string("v4l2:").size());
    if (device.empty() || device.front() != '/') {
      return Error{url + ": v4l2 output needs an absolute device path (v4l2:/dev/videoN)"};
    }
    return OutputSpec{SinkKind::kV4l2, device};
  }
  if (url.find("://") != std::string::npos) {
    return Error{url + ": unknown output scheme " + kUsage};
  }
  const std::string lower = lowercase(url);
  const auto has_suffix = [&](const std::string& suffix) {
    return lower.size() > suffix.size() &&
           lower.compare(lower.size() - suffix.size(), suffix.size(), suffix) == 0 &&
           lower[lower.size() - suffix.size() - 1] != '/';
  };
  if (has_suffix(".mp4") || has_suffix(".mkv")) return OutputSpec{SinkKind::kFile, url};
  return Error{url + ": unknown output type " + kUsage};
}

Result<std::unique_ptr<FrameSink>> open_sink(const OutputSpec& spec, const SinkOptions& options) {
  const std::string& target = spec.target;
  if (options.width_px <= 0 || options.height_px <= 0 || options.width_px % 2 != 0 ||
      options.height_px % 2 != 0) {
    return Error{target + ": output size " + std::to_string(options.width_px) + "x" +
                 std::to_string(options.height_px) + " must be positive and even"};
  }
  if (options.fps < 1 || options.fps > 240) {
    return Error{target + ": output frame rate " + std::to_string(options.fps) +
                 " out of range (1-240)"};
  }
  switch (spec.kind) {
    case SinkKind::kFile:
      return detail::open_file_sink(target, options);
    case SinkKind::kRtp:
      return detail::open_rtp_sink(target, options);
    case SinkKind::kV4l2:
      return detail::open_v4l2_loopback_sink(target, options);
  }
  return Error{target + ": unknown sink kind"};
}

}  // namespace toonface::io
