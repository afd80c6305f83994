// Running the real toonface binary and real ffmpeg/ffprobe from tests.
#pragma once

#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace toonface::testing {

struct CommandResult {
  int exit_code = -1;   // -1 when killed by a signal
  int term_signal = 0;  // the signal, when killed
  long max_rss_kb = 0;  // the process's peak resident memory
  std::string out;
  std::string err;
};

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// A temp folder removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "toonface-test-XXXXXX").string();
    const char* made = mkdtemp(pattern.data());
    if (made == nullptr) {
      std::perror(("cannot create a temp dir " + pattern).c_str());
      std::abort();
    }
    path_ = made;
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// A process started with /bin/sh -c, its output going to files.
class Process {
 public:
  Process(const std::string& command, const std::filesystem::path& dir, const std::string& tag)
      : out_(dir / (tag + ".out")), err_(dir / (tag + ".err")) {
    const std::string line =
        "exec " + command + " >" + shell_quote(out_.string()) + " 2>" + shell_quote(err_.string());
    const char* argv[] = {"/bin/sh", "-c", line.c_str(), nullptr};
    // Unblock the signals toonface blocks for its own watcher thread.
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    sigset_t none;
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&attr, &none);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK);
    if (posix_spawn(&pid_, "/bin/sh", nullptr, &attr, const_cast<char* const*>(argv), environ) != 0)
      pid_ = -1;
    posix_spawnattr_destroy(&attr);
  }
  ~Process() {
    if (pid_ > 0 && !done_) {
      kill(pid_, SIGKILL);
      wait();
    }
  }
  bool started() const { return pid_ > 0; }
  void signal(int sig) const {
    if (pid_ > 0 && !done_) kill(pid_, sig);
  }
  // Waits at most `timeout`; kills the process after that.
  CommandResult wait(std::chrono::seconds timeout = std::chrono::seconds(600)) {
    CommandResult r;
    if (pid_ <= 0) return r;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    struct rusage usage {};
    while (!done_) {
      const pid_t got = wait4(pid_, &status, WNOHANG, &usage);
      if (got == pid_) {
        done_ = true;
        break;
      }
      if (std::chrono::steady_clock::now() > deadline) {
        kill(pid_, SIGKILL);
        wait4(pid_, &status, 0, &usage);
        done_ = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.term_signal = WTERMSIG(status);
    r.max_rss_kb = usage.ru_maxrss;
    r.out = read_file(out_);
    r.err = read_file(err_);
    return r;
  }
  std::string err_so_far() const { return read_file(err_); }

 private:
  pid_t pid_ = -1;
  bool done_ = false;
  std::filesystem::path out_, err_;
};

inline CommandResult run(const std::string& command, const std::filesystem::path& dir,
                         const std::string& tag = "cmd",
                         std::chrono::seconds timeout = std::chrono::seconds(600)) {
  Process p(command, dir, tag);
  return p.wait(timeout);
}

// Creates the stderr file of a Process tagged `tag` in `dir` and returns its
// "DEVICE:INODE", the value systemd gives $JOURNAL_STREAM when stderr is the
// journal (the Process's 2> redirection truncates the file, keeping it).
inline std::string journal_stream_for(const std::filesystem::path& dir, const std::string& tag) {
  const auto path = dir / (tag + ".err");
  std::ofstream(path).flush();
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) return "0:0";
  return std::to_string(static_cast<unsigned long long>(st.st_dev)) + ":" +
         std::to_string(static_cast<unsigned long long>(st.st_ino));
}

inline std::string toonface_exe() {
  return TOONFACE_EXE;
}

inline bool wait_for_file(const std::filesystem::path& path, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (std::filesystem::exists(path) && std::filesystem::file_size(path) > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

}  // namespace toonface::testing
