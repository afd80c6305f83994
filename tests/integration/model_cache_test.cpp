// Starting reads dlib's face detector from the cache it wrote the first time
// (tracker/detector.cpp); a damaged cache is decoded again and rewritten.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "tests/integration/helpers.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::testing {
namespace {

namespace fs = std::filesystem;

// A file's identity: a cache written again is renamed into place (new inode).
ino_t inode_of(const fs::path& path) {
  struct stat st {};
  EXPECT_EQ(::stat(path.c_str(), &st), 0) << path;
  return st.st_ino;
}

TEST(ModelCache, TrackImageWritesTheCachesAndGivesTheSameAnswerWithThemOrWithADamagedOne) {
  TOONFACE_REQUIRE_DATA(image, "landmarks/afw/1051618982_1.jpg");
  TempDir dir;
  const std::string cmd = "env XDG_CACHE_HOME=" + shell_quote(dir / "cache") +
                          " CACHE_DIRECTORY= " + toonface_exe() + " track-image " +
                          shell_quote(image);
  const auto first = run(cmd, dir.path(), "first");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const fs::path detector = dir.path() / "cache" / "toonface" / "dlib_frontal_face_detector.dat";
  ASSERT_TRUE(fs::exists(detector));
  const std::string written = read_file(detector);
  EXPECT_EQ(written.rfind("toonface frontal face detector cache 1, dlib ", 0), 0u);
  fs::path pack;
  for (const auto& e : fs::directory_iterator(detector.parent_path()))
    if (e.path().extension() == ".tfpack") {
      EXPECT_TRUE(pack.empty()) << "two packed shape models: " << pack << ", " << e.path();
      pack = e.path();
    }
  ASSERT_FALSE(pack.empty()) << "no packed shape model in " << detector.parent_path();
  const ino_t detector_inode = inode_of(detector), pack_inode = inode_of(pack);

  // The second start reads both caches and writes neither.
  const auto second = run(cmd, dir.path(), "second");
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_EQ(second.out, first.out);
  EXPECT_EQ(inode_of(detector), detector_inode) << "a valid detector cache was written again";
  EXPECT_EQ(inode_of(pack), pack_inode) << "a valid shape model cache was written again";

  {
    std::fstream f(detector, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(200);
    f << std::string(500, 'x');
  }
  const auto damaged = run(cmd, dir.path(), "damaged");
  ASSERT_EQ(damaged.exit_code, 0) << damaged.err;
  EXPECT_EQ(damaged.out, first.out);
  EXPECT_EQ(read_file(detector), written) << "the damaged cache was not rewritten";
}

}  // namespace
}  // namespace toonface::testing
