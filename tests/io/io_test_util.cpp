#include "tests/io/io_test_util.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

namespace toonface::io::testing {

std::vector<std::uint8_t> SquareFrames::render(int k) const {
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(width_px) * height_px * 4);
  const int sx = square_x(k);
  const int sy = square_y(k);
  for (int y = 0; y < height_px; ++y) {
    for (int x = 0; x < width_px; ++x) {
      std::uint8_t* p = &pixels[(static_cast<std::size_t>(y) * width_px + x) * 4];
      const bool in_square = x >= sx && x < sx + kSquarePx && y >= sy && y < sy + kSquarePx;
      p[0] = in_square ? 255 : static_cast<std::uint8_t>(20 + x * 40 / width_px);
      p[1] = in_square ? 255 : static_cast<std::uint8_t>(20 + y * 40 / height_px);
      p[2] = in_square ? 255 : 40;
      p[3] = 255;
    }
  }
  return pixels;
}

CommandOutput run_command(const std::string& command) {
  CommandOutput result;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  std::size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    result.out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::map<std::string, std::string> ffprobe_video(const std::filesystem::path& file) {
  const auto output = run_command(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=codec_name,width,height,avg_frame_rate,r_frame_rate,nb_read_frames:format=duration "
      "-of default=noprint_wrappers=1 '" +
      file.string() + "'");
  std::map<std::string, std::string> fields;
  std::istringstream lines(output.out);
  std::string line;
  while (std::getline(lines, line)) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) fields[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return fields;
}

double parse_rate(const std::string& rate) {
  double num = 0;
  double den = 1;
  if (std::sscanf(rate.c_str(), "%lf/%lf", &num, &den) < 1 || den == 0) return 0;
  return num / den;
}

int free_even_udp_port() {
  for (int attempt = 0; attempt < 50; ++attempt) {
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    if (fd < 0) return -1;
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    address.sin_port = 0;
    socklen_t length = sizeof(address);
    int port = -1;
    if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0 &&
        ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0) {
      port = ntohs(address.sin_port);
    }
    ::close(fd);
    if (port > 0 && port % 2 == 0 && port < 65534 && !udp_port_bound(port + 1)) return port;
  }
  return -1;
}

bool udp_port_bound(int port) {
  std::ifstream table("/proc/net/udp");
  std::string line;
  char suffix[16];
  std::snprintf(suffix, sizeof(suffix), ":%04X", port);
  std::getline(table, line);  // header
  while (std::getline(table, line)) {
    std::istringstream fields(line);
    std::string slot, local;
    fields >> slot >> local;
    if (local.size() > 5 && local.compare(local.size() - 5, 5, suffix) == 0) return true;
  }
  return false;
}

ChildProcess::ChildProcess(const std::vector<std::string>& argv,
                           const std::filesystem::path& log_path) {
  std::vector<char*> args;
  for (const auto& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (log >= 0) {
      ::dup2(log, STDOUT_FILENO);
      ::dup2(log, STDERR_FILENO);
    }
    const int null_in = ::open("/dev/null", O_RDONLY);
    if (null_in >= 0) ::dup2(null_in, STDIN_FILENO);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  pid_ = pid;
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0) wait(0);
}

int ChildProcess::wait(int timeout_ms) {
  if (pid_ <= 0) return -1;
  const auto poll_until = [this](std::chrono::steady_clock::time_point deadline, int& status) {
    while (true) {
      const pid_t done = ::waitpid(pid_, &status, WNOHANG);
      if (done == pid_) return true;
      if (done < 0) return true;
      if (std::chrono::steady_clock::now() >= deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  };
  int status = 0;
  const auto now = std::chrono::steady_clock::now();
  bool done = poll_until(now + std::chrono::milliseconds(timeout_ms), status);
  if (!done) {
    ::kill(pid_, SIGINT);
    done = poll_until(std::chrono::steady_clock::now() + std::chrono::seconds(5), status);
  }
  if (!done) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status, 0);
  }
  pid_ = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace toonface::io::testing
