// The trainers' progress display (train smile / emotions / pose). On a
// terminal it is one line redrawn in place with '\r' (bar, step, percent,
// ETA); when stderr is a file or a pipe it prints a plain line every tenth
// of the work, so logs stay readable and short.
#pragma once

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace toonface::tracker {

// The text of one progress line, e.g.
// "train smile: [#######.............]  21/55  38%  rbf C=4 fold 2/5  ETA 3m05s".
// Requires total > 0 and done <= total. `elapsed_s` is the time spent on the
// `done` steps; ETA assumes the remaining steps cost as much on average and is
// left out while done == 0. `bar_width` 0 leaves the bar out.
std::string progress_text(const std::string& label, size_t done, size_t total,
                          const std::string& detail, double elapsed_s, int bar_width);

// "45s", "3m05s", "1h02m": ETA resolution that matches its precision.
std::string format_duration(double seconds);

class ProgressDisplay {
 public:
  // Writes to `out` (not owned; must outlive the display); redraws in place
  // when `out` is a terminal (isatty).
  ProgressDisplay(std::string label, size_t total, std::FILE* out = stderr);
  // Tests force either mode on a plain file.
  ProgressDisplay(std::string label, size_t total, std::FILE* out, bool terminal);
  // Ends an unfinished terminal line so later output starts on its own line.
  ~ProgressDisplay();
  ProgressDisplay(const ProgressDisplay&) = delete;
  ProgressDisplay& operator=(const ProgressDisplay&) = delete;

  // `done` of `total` steps are finished; `detail` says which (grid point,
  // fold, file). Safe to call from several worker threads; a `done` lower
  // than one already shown is ignored (workers finish out of order).
  void update(size_t done, const std::string& detail);
  // The final line (always printed, newline-terminated).
  void finish(const std::string& summary);

 private:
  std::string label_;
  size_t total_;
  std::FILE* out_;
  bool terminal_;
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
  size_t shown_ = 0;
  int last_tenth_ = 0;       // plain mode: tenths already printed
  double last_draw_s_ = -1;  // terminal mode: redraws are limited to ~10 per second
  bool line_open_ = false;
};

}  // namespace toonface::tracker
