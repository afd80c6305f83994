#include "tracker/model_cache.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <string>

namespace toonface::tracker {

namespace fs = std::filesystem;

std::optional<fs::path> model_cache_dir() {
  if (const char* d = std::getenv("CACHE_DIRECTORY"); d && *d) return fs::path(d);
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d) return fs::path(d) / "toonface";
  if (const char* d = std::getenv("HOME"); d && *d) return fs::path(d) / ".cache" / "toonface";
  return std::nullopt;
}

bool write_cache_file(const fs::path& file, const std::function<bool(std::ostream&)>& write) {
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  // Unique per process and per call: two loads may write the same cache.
  static std::atomic<unsigned> calls{0};
  const fs::path tmp =
      file.string() + ".tmp" + std::to_string(::getpid()) + "-" + std::to_string(calls++);
  bool ok = false;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    ok = out && write(out) && out.flush();
  }
  if (ok) {
    fs::rename(tmp, file, ec);
    ok = !ec;
  }
  if (!ok) fs::remove(tmp, ec);
  return ok;
}

}  // namespace toonface::tracker
