// Helpers for the I/O tests: temporary folders, synthetic RGBA frames, and
// running the real ffmpeg/ffprobe tools.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "common/image.hpp"
#include "tests/support/process.hpp"

namespace toonface::io::testing {

// A fresh folder under the system temp dir, removed with its contents on
// destruction (the one every test folder uses).
using toonface::testing::TempDir;

// A 640x480-style RGBA test card: dark gradient background and a white
// 64x64 square whose top-left corner is at square_origin(k).
struct SquareFrames {
  int width_px = 640;
  int height_px = 480;
  static constexpr int kSquarePx = 64;

  std::vector<std::uint8_t> render(int k) const;
  // Top-left corner of the square in frame k.
  int square_x(int k) const { return 16 + (k * 5) % (width_px - kSquarePx - 32); }
  int square_y(int k) const { return 16 + (k * 3) % (height_px - kSquarePx - 32); }
  ImageView view(const std::vector<std::uint8_t>& pixels) const {
    return ImageView{pixels.data(), width_px, height_px, width_px * 4, PixelFormat::kRgba32};
  }
};

// stdout of a shell command (stderr passed through), and its exit status.
struct CommandOutput {
  std::string out;
  int exit_code = -1;
};
CommandOutput run_command(const std::string& command);

// `ffprobe -count_frames` of the first video stream and the format, as
// key=value pairs (width, height, avg_frame_rate, nb_read_frames, duration...).
std::map<std::string, std::string> ffprobe_video(const std::filesystem::path& file);

// "30/1" -> 30.0; 0 for anything unparsable.
double parse_rate(const std::string& rate);

// A free, even UDP port on 127.0.0.1 (RTP on it, RTCP on the next one).
int free_even_udp_port();

// True when some socket is bound to UDP `port` (per /proc/net/udp).
bool udp_port_bound(int port);

// A child process started with fork/exec, so the test can wait for it and
// stop exactly it.
class ChildProcess {
 public:
  // argv[0] is looked up in PATH; stdout and stderr go to `log_path`.
  ChildProcess(const std::vector<std::string>& argv, const std::filesystem::path& log_path);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool started() const { return pid_ > 0; }
  // Waits up to timeout_ms; on timeout sends SIGINT (ffmpeg then finalizes
  // its output), waits again, then SIGKILL. Returns the exit status, or -1.
  int wait(int timeout_ms);

 private:
  pid_t pid_ = -1;
};

std::string read_text(const std::filesystem::path& file);

}  // namespace toonface::io::testing
