#include "tracker/model_cache.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>

namespace toonface::tracker {

namespace fs = std::filesystem;

namespace {

// A writer holds an exclusive flock on its temporary file until it is
// renamed or removed, and the kernel drops the lock when the writer dies
// however it dies: a temporary file nobody holds is a dead writer's.
// (Files of earlier versions, "NAME.tmpPID-N", had no lock; none is held,
// so they go too.)
void remove_dead_writers_files(const fs::path& dir) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.find(".tmp") == std::string::npos) continue;
    const int fd = ::open(it->path().c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      std::error_code ignored;
      fs::remove(it->path(), ignored);
    }
    ::close(fd);
  }
}

}  // namespace

std::optional<fs::path> model_cache_dir() {
  if (const char* d = std::getenv("CACHE_DIRECTORY"); d && *d) return fs::path(d);
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d) return fs::path(d) / "toonface";
  if (const char* d = std::getenv("HOME"); d && *d) return fs::path(d) / ".cache" / "toonface";
  return std::nullopt;
}

bool write_cache_file(const fs::path& file, const std::function<bool(std::ostream&)>& write) {
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  remove_dead_writers_files(file.parent_path());
  // Unique per call (mkstemp: O_EXCL, never through a symlink): two loads
  // may write the same cache. Locked before anything is written, so that
  // another process's sweep above takes it for a live writer's.
  std::string tmp = file.string() + ".tmp-XXXXXX";
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) return false;
  bool ok = ::flock(fd, LOCK_EX) == 0;
  // A sweep between mkstemp and flock may have taken it already.
  struct stat held {
  }, named{};
  ok = ok && ::fstat(fd, &held) == 0 && ::stat(tmp.c_str(), &named) == 0 &&
       held.st_ino == named.st_ino && held.st_dev == named.st_dev;
  if (ok) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    ok = out && write(out) && out.flush();
  }
  if (ok) {
    fs::rename(tmp, file, ec);
    ok = !ec;
  }
  if (!ok) fs::remove(tmp, ec);
  ::close(fd);  // the lock goes with it, after the name
  return ok;
}

}  // namespace toonface::tracker
