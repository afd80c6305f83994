#include "tracker/training_progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "common/check.hpp"

namespace toonface::tracker {
namespace {

constexpr int kBarWidth = 24;
// Redrawing more often than this only costs terminal bandwidth.
constexpr double kMinRedrawS = 0.1;

}  // namespace

std::string format_duration(double seconds) {
  const long s = std::lround(std::max(seconds, 0.0));
  char text[32];
  if (s < 60) {
    std::snprintf(text, sizeof text, "%lds", s);
  } else if (s < 3600) {
    std::snprintf(text, sizeof text, "%ldm%02lds", s / 60, s % 60);
  } else {
    std::snprintf(text, sizeof text, "%ldh%02ldm", s / 3600, (s % 3600) / 60);
  }
  return text;
}

std::string progress_text(const std::string& label, size_t done, size_t total,
                          const std::string& detail, double elapsed_s, int bar_width) {
  TOONFACE_CHECK(total > 0 && done <= total, "progress_text: done must be within 0..total");
  const double fraction = static_cast<double>(done) / static_cast<double>(total);
  std::string text = label + ": ";
  if (bar_width > 0) {
    const int filled = static_cast<int>(std::floor(fraction * bar_width));
    text += '[';
    text.append(static_cast<size_t>(filled), '#');
    text.append(static_cast<size_t>(bar_width - filled), '.');
    text += "] ";
  }
  char numbers[64];
  std::snprintf(numbers, sizeof numbers, "%zu/%zu %3d%%", done, total,
                static_cast<int>(std::floor(fraction * 100)));
  text += numbers;
  if (!detail.empty()) text += "  " + detail;
  if (done > 0 && done < total) {
    const double remaining_s =
        elapsed_s / static_cast<double>(done) * static_cast<double>(total - done);
    text += "  ETA " + format_duration(remaining_s);
  } else if (done == total) {
    text += "  in " + format_duration(elapsed_s);
  }
  return text;
}

ProgressDisplay::ProgressDisplay(std::string label, size_t total, std::FILE* out)
    : ProgressDisplay(std::move(label), total, out, isatty(fileno(out)) == 1) {}

ProgressDisplay::ProgressDisplay(std::string label, size_t total, std::FILE* out, bool terminal)
    : label_(std::move(label)),
      total_(total),
      out_(out),
      terminal_(terminal),
      start_(std::chrono::steady_clock::now()) {
  TOONFACE_CHECK(total_ > 0 && out_ != nullptr, "ProgressDisplay needs work and a stream");
}

ProgressDisplay::~ProgressDisplay() {
  std::lock_guard lock(mutex_);
  if (line_open_) std::fputc('\n', out_);
}

void ProgressDisplay::update(size_t done, const std::string& detail) {
  std::lock_guard lock(mutex_);
  if (done < shown_ || done > total_) return;
  shown_ = done;
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (terminal_) {
    if (done != total_ && last_draw_s_ >= 0 && elapsed_s - last_draw_s_ < kMinRedrawS) return;
    last_draw_s_ = elapsed_s;
    // "\033[K" clears what a longer previous line left behind.
    std::fprintf(out_, "\r%s\033[K",
                 progress_text(label_, done, total_, detail, elapsed_s, kBarWidth).c_str());
    std::fflush(out_);
    line_open_ = true;
    return;
  }
  const int tenth = static_cast<int>(done * 10 / total_);
  if (tenth <= last_tenth_) return;
  last_tenth_ = tenth;
  std::fprintf(out_, "%s\n", progress_text(label_, done, total_, detail, elapsed_s, 0).c_str());
}

void ProgressDisplay::finish(const std::string& summary) {
  std::lock_guard lock(mutex_);
  if (terminal_) {
    std::fprintf(out_, "\r%s: %s\033[K\n", label_.c_str(), summary.c_str());
  } else {
    std::fprintf(out_, "%s: %s\n", label_.c_str(), summary.c_str());
  }
  std::fflush(out_);
  line_open_ = false;
}

}  // namespace toonface::tracker
