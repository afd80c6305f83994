// The landmark model's cache (tracker/model_cache.hpp): used when it is
// exactly of the dlib file it came from, never trusted otherwise.
#include <dlib/image_processing/shape_predictor.h>
#include <dlib/serialize.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "tests/support/data_dir.hpp"
#include "tests/support/process.hpp"
#include "tracker/face_tracker.hpp"
#include "tracker/landmark_fitter.hpp"

namespace toonface::testing {
namespace {

namespace fs = std::filesystem;
using tracker::kLandmarkCount;
using tracker::LandmarkFitter;
using tracker::Landmarks;

// Each test gets its own cache folder and its own copy of dlib's model
// (whose time stamp it may change). ctest runs every test in its own
// process, so the environment does not leak.
class FitterCache : public ::testing::Test {
 protected:
  void SetUp() override {
    ::setenv("XDG_CACHE_HOME", (dir_ / "cache").c_str(), 1);
    ::unsetenv("CACHE_DIRECTORY");
    fs::copy_file(tracker::TrackerSettings{}.shape_model_path, model_);
    image_ = data_path("landmarks/afw/1051618982_1.jpg");
  }
  std::vector<fs::path> cache_files() const {
    std::vector<fs::path> out;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir_.path() / "cache" / "toonface", ec))
      if (e.path().extension() == ".tfpack") out.push_back(e.path());
    return out;
  }
  LandmarkFitter load() const {
    auto f = LandmarkFitter::load(model_);
    EXPECT_TRUE(f.ok()) << (f.ok() ? "" : f.error().message);
    return std::move(f).value();
  }
  Landmarks fit(const LandmarkFitter& f) const {
    return f.fit(cv::imread(image_, cv::IMREAD_GRAYSCALE), cv::Rect(98, 98, 186, 186));
  }
  static void expect_same(const Landmarks& a, const Landmarks& b) {
    for (int i = 0; i < kLandmarkCount; ++i) {
      EXPECT_EQ(a.points_px[i].x, b.points_px[i].x) << "point " << i;
      EXPECT_EQ(a.points_px[i].y, b.points_px[i].y) << "point " << i;
    }
  }
  // Overwrites `n` bytes at `offset` of the one cache file.
  void patch_cache(std::streamoff offset, const std::string& bytes) const {
    const auto files = cache_files();
    ASSERT_EQ(files.size(), 1u);
    std::fstream f(files[0], std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(offset);
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }

  TempDir dir_;
  std::string model_ = dir_ / "model.dat";
  std::string image_;
};

TEST_F(FitterCache, FirstLoadWritesTheCacheAndTheNextReadsItWithIdenticalFits) {
  if (image_.empty()) return;
  const LandmarkFitter parsed = load();
  EXPECT_FALSE(parsed.loaded_from_cache());
  ASSERT_EQ(cache_files().size(), 1u);
  const LandmarkFitter cached = load();
  EXPECT_TRUE(cached.loaded_from_cache());
  expect_same(fit(parsed), fit(cached));
}

TEST_F(FitterCache, ACacheOfAnotherFormatVersionIsParsedAgainAndRewritten) {
  if (image_.empty()) return;
  const Landmarks reference = fit(load());
  patch_cache(8, std::string("\x63\x00\x00\x00", 4));  // version 99, after the 8-byte magic
  const LandmarkFitter again = load();
  EXPECT_FALSE(again.loaded_from_cache());
  expect_same(reference, fit(again));
  EXPECT_TRUE(load().loaded_from_cache()) << "the cache was not rewritten";
}

TEST_F(FitterCache, ATruncatedOrGarbledCacheIsNotUsed) {
  if (image_.empty()) return;
  const Landmarks reference = fit(load());
  const fs::path file = cache_files().at(0);
  fs::resize_file(file, fs::file_size(file) / 2);
  const LandmarkFitter after_truncation = load();
  EXPECT_FALSE(after_truncation.loaded_from_cache());
  expect_same(reference, fit(after_truncation));
  load();  // rewritten whole
  // Split indices far past the feature count: the first cascade's splits
  // start about 7 KB into the file (after the header, 400 anchors and their
  // offsets) and fill the next 90 KB.
  patch_cache(20000, std::string(64, '\xff'));
  const LandmarkFitter after_garbage = load();
  EXPECT_FALSE(after_garbage.loaded_from_cache());
  expect_same(reference, fit(after_garbage));
}

TEST_F(FitterCache, AModelFileChangedSinceIsNotServedFromTheOldCache) {
  if (image_.empty()) return;
  load();
  fs::last_write_time(model_, fs::last_write_time(model_) + std::chrono::seconds(10));
  EXPECT_FALSE(load().loaded_from_cache());
  EXPECT_TRUE(load().loaded_from_cache());
}

TEST_F(FitterCache, AnUnwritableCacheFolderIsNotAnError) {
  if (image_.empty()) return;
  std::ofstream(dir_ / "cache") << "a file where the folder should be";
  const LandmarkFitter f = load();
  EXPECT_FALSE(f.loaded_from_cache());
  EXPECT_FALSE(load().loaded_from_cache());
  EXPECT_GT(fit(f).points_px[8].y, fit(f).points_px[30].y) << "chin below the nose";
}

// A readable dlib model whose split points at a feature pixel that does not
// exist: refused on load, where run() would read out of bounds.
TEST_F(FitterCache, AModelWithAnIndexOutOfRangeIsRefusedNamingTheFile) {
  int version = 0;
  dlib::matrix<float, 0, 1> initial_shape;
  std::vector<std::vector<dlib::impl::regression_tree>> forests;
  std::vector<std::vector<unsigned long>> anchor_idx;
  std::vector<std::vector<dlib::vector<float, 2>>> deltas;
  {
    std::ifstream in(model_, std::ios::binary);
    dlib::deserialize(version, in);
    dlib::deserialize(initial_shape, in);
    dlib::deserialize(forests, in);
    dlib::deserialize(anchor_idx, in);
    dlib::deserialize(deltas, in);
  }
  ASSERT_GT(forests.size(), 3u);
  forests[3][10].splits[2].idx1 = anchor_idx[3].size();  // one past the last
  {
    std::ofstream out(model_, std::ios::binary | std::ios::trunc);
    dlib::serialize(version, out);
    dlib::serialize(initial_shape, out);
    dlib::serialize(forests, out);
    dlib::serialize(anchor_idx, out);
    dlib::serialize(deltas, out);
  }
  auto f = LandmarkFitter::load(model_);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().message,
            model_ + ": shape predictor has incomplete trees or indices out of range");
  EXPECT_TRUE(cache_files().empty());
}

}  // namespace
}  // namespace toonface::testing
