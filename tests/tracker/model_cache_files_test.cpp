// The cache's temporary files (tracker/model_cache.hpp): a writer killed
// while writing leaves one, which the next write removes; a live writer's
// is left alone.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "tests/support/process.hpp"
#include "tracker/model_cache.hpp"

namespace toonface::testing {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

std::size_t temporaries_in(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& name : names_in(dir)) n += name.find(".tmp") != std::string::npos;
  return n;
}

TEST(ModelCacheFiles, AWriterKilledMidWriteLeavesATemporaryTheNextWriteRemoves) {
  TempDir dir;
  const fs::path cache = dir.path() / "cache";
  // A writer alive and halfway through its file while the others sweep;
  // it ends when `finish` closes (also should this test fail on the way).
  int halfway[2], finish[2];
  ASSERT_EQ(::pipe(halfway), 0);
  ASSERT_EQ(::pipe(finish), 0);
  const pid_t alive = fork();
  ASSERT_GE(alive, 0);
  if (alive == 0) {
    ::close(halfway[0]);
    ::close(finish[1]);
    const bool ok = tracker::write_cache_file(cache / "pack.tfpack", [&](std::ostream& out) {
      out << "half";
      out.flush();
      char c = 0;
      (void)!::write(halfway[1], "h", 1);
      (void)!::read(finish[0], &c, 1);
      out << " and the rest";
      return static_cast<bool>(out);
    });
    _exit(ok ? 0 : 1);
  }
  ::close(halfway[1]);
  ::close(finish[0]);
  struct Finish {
    int fd;
    pid_t child;
    ~Finish() {
      if (fd >= 0) ::close(fd);
      int ignored = 0;
      if (child > 0) waitpid(child, &ignored, 0);
    }
  } finish_alive{finish[1], alive};
  char c = 0;
  ASSERT_EQ(::read(halfway[0], &c, 1), 1);
  ::close(halfway[0]);
  ASSERT_EQ(temporaries_in(cache), 1u);

  // A first start killed while writing its 4-11 MB cache (here 1 MB).
  const pid_t killed = fork();
  ASSERT_GE(killed, 0);
  if (killed == 0) {
    tracker::write_cache_file(cache / "detector.dat", [](std::ostream& out) {
      out << std::string(1 << 20, 'x');
      out.flush();
      ::kill(::getpid(), SIGKILL);
      return true;
    });
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(killed, &status, 0), killed);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_EQ(temporaries_in(cache), 2u) << "the killed writer left nothing to clean";

  // The next start's write sweeps the dead writer's file, not the live one's.
  EXPECT_TRUE(tracker::write_cache_file(cache / "detector.dat", [](std::ostream& out) {
    out << "whole";
    return true;
  }));
  EXPECT_EQ(temporaries_in(cache), 1u) << "the dead writer's file is still there, or the live "
                                          "writer's went too";
  ::close(finish_alive.fd);
  finish_alive.fd = -1;
  ASSERT_EQ(waitpid(alive, &status, 0), alive);
  finish_alive.child = -1;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the live writer failed";
  EXPECT_EQ(names_in(cache), (std::vector<std::string>{"detector.dat", "pack.tfpack"}));
  EXPECT_EQ(read_file(cache / "pack.tfpack"), "half and the rest");
  EXPECT_EQ(read_file(cache / "detector.dat"), "whole");
}

}  // namespace
}  // namespace toonface::testing
