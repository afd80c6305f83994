// Measures how late the guest itself wakes a sleeping thread, to tell a
// toonface that misses output ticks from a guest (or an emulating host)
// that stalls everything. Run in the background by tests/v4l2/guest.sh
// beside toonface; on SIGTERM or SIGINT prints one line:
//   stalls: wakeups N, late >= 50 ms: L, >= 100 ms: M, worst W ms at T s
// (T: seconds since the probe started).
#include <csignal>
#include <cstdio>
#include <ctime>

namespace {

volatile std::sig_atomic_t stop = 0;

void on_signal(int) {
  stop = 1;
}

double now_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) / 1e9;
}

}  // namespace

int main() {
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  constexpr double kSleepS = 0.010;
  const double start = now_s();
  long wakeups = 0, late50 = 0, late100 = 0;
  double worst = 0, worst_at = 0;
  double before = start;
  while (stop == 0) {
    const timespec nap{0, static_cast<long>(kSleepS * 1e9)};
    nanosleep(&nap, nullptr);
    const double after = now_s();
    const double late = after - before - kSleepS;
    ++wakeups;
    if (late >= 0.050) ++late50;
    if (late >= 0.100) ++late100;
    if (late > worst) {
      worst = late;
      worst_at = after - start;
    }
    before = after;
  }
  std::printf("stalls: wakeups %ld, late >= 50 ms: %ld, >= 100 ms: %ld, worst %.0f ms at %.1f s\n",
              wakeups, late50, late100, worst * 1000, worst_at);
  return 0;
}
