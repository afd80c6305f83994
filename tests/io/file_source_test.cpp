#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <vector>

#include "daemon/io/source.hpp"
#include "tests/io/io_test_util.hpp"
#include "tests/support/data_dir.hpp"
#include "tests/support/process.hpp"

namespace toonface::io {
namespace {

struct ReadSummary {
  int frames = 0;
  std::vector<std::int64_t> times_us;
  std::vector<std::uint64_t> sequences;
  double first_mean = 0;  // mean BGR value of the first frame
  int width_px = 0;
  int height_px = 0;
  std::optional<std::string> error;
};

double mean_value(const Frame& frame) {
  double sum = 0;
  for (int y = 0; y < frame.height_px; ++y) {
    const std::uint8_t* row =
        frame.pixels.data() + static_cast<std::ptrdiff_t>(y) * frame.stride_bytes;
    for (int x = 0; x < frame.width_px * 3; ++x) sum += row[x];
  }
  return sum / (static_cast<double>(frame.width_px) * frame.height_px * 3);
}

// Reads to the end (or the first error); gives up after max_reads so a
// source that never ends fails the test instead of hanging it.
ReadSummary read_all(FrameSource& source, int max_reads = 5000) {
  ReadSummary summary;
  FramePool pool(3, bgr24_frame_bytes(source.info().width_px, source.info().height_px));
  for (int i = 0; i < max_reads; ++i) {
    auto next = source.read(pool);
    if (!next.ok()) {
      summary.error = next.error().message;
      return summary;
    }
    if (!next.value()) return summary;
    const Frame& frame = *next.value();
    if (summary.frames == 0) {
      summary.first_mean = mean_value(frame);
      summary.width_px = frame.width_px;
      summary.height_px = frame.height_px;
    }
    EXPECT_EQ(frame.format, PixelFormat::kBgr24);
    EXPECT_EQ(frame.stride_bytes, bgr24_stride_bytes(frame.width_px));
    summary.times_us.push_back(frame.capture_time_us);
    summary.sequences.push_back(frame.sequence);
    ++summary.frames;
  }
  ADD_FAILURE() << "source did not end after " << max_reads << " reads";
  return summary;
}

void expect_strictly_increasing(const std::vector<std::int64_t>& times) {
  for (std::size_t i = 1; i < times.size(); ++i) {
    ASSERT_GT(times[i], times[i - 1]) << "frame " << i;
  }
}

TEST(FileSource, ReadsWebcamWmv) {
  TOONFACE_REQUIRE_DATA(path, "video/webcam/video14.wmv");
  auto source = open_file_source(path, {});
  ASSERT_TRUE(source.ok()) << source.error().message;
  const SourceInfo& info = (*source)->info();
  EXPECT_EQ(info.width_px, 640);
  EXPECT_EQ(info.height_px, 480);
  EXPECT_NEAR(info.fps, 15.0, 0.01);
  EXPECT_NEAR(info.duration_s, 11.4, 0.1);
  EXPECT_NE(info.description.find("video14.wmv"), std::string::npos) << info.description;
  EXPECT_NE(info.description.find("wmv2"), std::string::npos) << info.description;

  const ReadSummary summary = read_all(**source);
  ASSERT_FALSE(summary.error) << *summary.error;
  EXPECT_EQ(summary.frames, 171);
  EXPECT_EQ(summary.width_px, 640);
  EXPECT_EQ(summary.height_px, 480);
  // A real picture: neither black nor saturated.
  EXPECT_GT(summary.first_mean, 20.0);
  EXPECT_LT(summary.first_mean, 235.0);
  ASSERT_FALSE(summary.times_us.empty());
  EXPECT_LT(summary.times_us.front(), 100'000);
  expect_strictly_increasing(summary.times_us);
  // 170 intervals at 15 fps: about 11.33 s from the first to the last frame.
  EXPECT_NEAR(static_cast<double>(summary.times_us.back()) / 1e6, 170.0 / 15.0, 0.3);
  for (std::size_t i = 0; i < summary.sequences.size(); ++i) EXPECT_EQ(summary.sequences[i], i);
  EXPECT_EQ((*source)->dropped_no_buffer(), 0u);
}

TEST(FileSource, ReadsYtfAvi) {
  TOONFACE_REQUIRE_DATA(path, "video/ytf/0294_02_004_angelina_jolie.avi");
  auto source = open_file_source(path, {});
  ASSERT_TRUE(source.ok()) << source.error().message;
  const SourceInfo& info = (*source)->info();
  EXPECT_EQ(info.width_px, 320);
  EXPECT_EQ(info.height_px, 240);
  EXPECT_NEAR(info.fps, 25.0, 0.01);
  EXPECT_NEAR(info.duration_s, 11.16, 0.1);
  const ReadSummary summary = read_all(**source);
  ASSERT_FALSE(summary.error) << *summary.error;
  EXPECT_EQ(summary.frames, 279);
  expect_strictly_increasing(summary.times_us);
  EXPECT_NEAR(static_cast<double>(summary.times_us.back()) / 1e6, 278.0 / 25.0, 0.1);
  EXPECT_GT(summary.first_mean, 10.0);
}

TEST(FileSource, OddHeightAvi) {
  TOONFACE_REQUIRE_DATA(path, "video/ytf/0490_03_007_bill_gates.avi");
  auto source = open_file_source(path, {});
  ASSERT_TRUE(source.ok()) << source.error().message;
  EXPECT_EQ((*source)->info().height_px, 239);
  const ReadSummary summary = read_all(**source);
  ASSERT_FALSE(summary.error) << *summary.error;
  EXPECT_EQ(summary.frames, 231);
}

// A stream that changes size midway: two MPEG-TS pieces of video14, at
// 640x480 then 320x240, joined byte for byte (as a spliced recording is).
// Its frames come at the size it opened with, the second piece scaled up,
// with the picture still in place.
TEST(FileSource, AStreamThatChangesSizeMidwayKeepsItsFirstSize) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/video14.wmv");
  const testing::TempDir scratch;
  const std::filesystem::path dir = scratch.path();
  const auto piece = [&](const char* name, const char* start_s, const char* size) {
    const auto r = toonface::testing::run(
        "ffmpeg -nostdin -hide_banner -loglevel error -y -ss " + std::string(start_s) + " -i " +
            toonface::testing::shell_quote(clip) + " -t 1 -an -vf scale=" + size +
            " -c:v mpeg2video -q:v 2 " + toonface::testing::shell_quote((dir / name).string()),
        dir, name);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  };
  piece("big.ts", "0", "640:480");
  piece("small.ts", "1", "320:240");
  {
    std::ofstream joined(dir / "joined.ts", std::ios::binary);
    joined << toonface::testing::read_file(dir / "big.ts")
           << toonface::testing::read_file(dir / "small.ts");
  }
  // The second piece on its own, at its own size: the reference.
  std::vector<std::vector<std::uint8_t>> reference;
  {
    auto small = open_file_source((dir / "small.ts").string(), {});
    ASSERT_TRUE(small.ok()) << small.error().message;
    ASSERT_EQ((*small)->info().width_px, 320);
    FramePool small_pool(2, 320 * 240 * 3);
    while (true) {
      auto ref = (*small)->read(small_pool);
      ASSERT_TRUE(ref.ok()) << ref.error().message;
      if (!ref.value()) break;
      ASSERT_EQ(ref.value()->stride_bytes, 320 * 3);
      const std::uint8_t* p = ref.value()->pixels.data();
      reference.emplace_back(p, p + 320 * 240 * 3);
    }
  }
  ASSERT_GE(reference.size(), 14u);
  auto source = open_file_source((dir / "joined.ts").string(), {});
  ASSERT_TRUE(source.ok()) << source.error().message;
  ASSERT_EQ((*source)->info().width_px, 640);
  FramePool pool(3, 640 * 480 * 3);
  int frames = 0;
  for (int i = 0; i < 100; ++i) {
    auto next = (*source)->read(pool);
    ASSERT_TRUE(next.ok()) << next.error().message;
    if (!next.value()) break;
    const Frame& f = *next.value();
    ASSERT_EQ(f.width_px, 640);
    ASSERT_EQ(f.height_px, 480);
    if (++frames <= 16) continue;  // the first piece, and the frame at the joint
    // Mean difference from the nearest reference frame doubled (each of its
    // pixels 2x2): a few levels for the same picture scaled, tens for
    // another picture or a garbled one.
    double best = 1e9;
    for (const auto& ref : reference) {
      double diff = 0;
      for (int y = 0; y < 480; ++y)
        for (int x = 0; x < 640 * 3; ++x)
          diff += std::abs(f.pixels.data()[y * f.stride_bytes + x] -
                           ref[static_cast<std::size_t>((y / 2) * 320 * 3 + (x / 6) * 3 + x % 3)]);
      best = std::min(best, diff / (640 * 480 * 3));
    }
    EXPECT_LT(best, 6.0) << "frame " << frames - 1;
  }
  EXPECT_GE(frames, 28);  // 15 fps, 1 s a piece
}

TEST(FileSource, ExhaustedPoolDropsAndCountsWithoutStalling) {
  TOONFACE_REQUIRE_DATA(path, "video/webcam/video14.wmv");
  auto source = open_file_source(path, {});
  ASSERT_TRUE(source.ok()) << source.error().message;
  FramePool pool(2, 640 * 480 * 3);
  auto first = (*source)->read(pool);
  auto second = (*source)->read(pool);
  ASSERT_TRUE(first.ok() && first.value());
  ASSERT_TRUE(second.ok() && second.value());
  EXPECT_EQ(first.value()->sequence, 0u);
  EXPECT_EQ(second.value()->sequence, 1u);
  // Both buffers held: the source consumes the rest of the file, counting drops.
  auto rest = (*source)->read(pool);
  ASSERT_TRUE(rest.ok()) << rest.error().message;
  EXPECT_FALSE(rest.value().has_value());
  EXPECT_EQ((*source)->dropped_no_buffer(), 169u);
}

TEST(FileSource, RealtimeDeliversTheSameFrames) {
  TOONFACE_REQUIRE_DATA(path, "video/webcam/video14.wmv");
  auto paced = open_file_source(path, FileSourceOptions{.realtime = true});
  auto plain = open_file_source(path, {});
  ASSERT_TRUE(paced.ok() && plain.ok());
  FramePool pool(4, 640 * 480 * 3);
  for (int i = 0; i < 8; ++i) {  // about half a second of pacing
    auto a = (*paced)->read(pool);
    auto b = (*plain)->read(pool);
    ASSERT_TRUE(a.ok() && a.value() && b.ok() && b.value());
    EXPECT_EQ(a.value()->capture_time_us, b.value()->capture_time_us);
    EXPECT_EQ(0, std::memcmp(a.value()->pixels.data(), b.value()->pixels.data(), 640 * 480 * 3));
  }
}

TEST(FileSource, MissingFileIsOneLineError) {
  auto source = open_file_source("/nonexistent/clip.mp4", {});
  ASSERT_FALSE(source.ok());
  EXPECT_EQ(source.error().message, "/nonexistent/clip.mp4: No such file or directory");
}

TEST(FileSource, GarbageFileIsErrorNamingIt) {
  testing::TempDir dir;
  const auto path = dir.path() / "garbage.mp4";
  {
    std::ofstream out(path, std::ios::binary);
    for (int i = 0; i < 100000; ++i) out.put(static_cast<char>((i * 7919) % 251));
  }
  auto source = open_file_source(path.string(), {});
  if (source.ok()) {
    const ReadSummary summary = read_all(**source);
    ASSERT_TRUE(summary.error.has_value()) << "garbage decoded as " << summary.frames << " frames";
    EXPECT_EQ(summary.error->rfind(path.string() + ":", 0), 0u) << *summary.error;
  } else {
    EXPECT_EQ(source.error().message.rfind(path.string() + ":", 0), 0u) << source.error().message;
    EXPECT_EQ(source.error().message.find('\n'), std::string::npos);
  }
}

// Damage of every kind a recording can suffer: cut at several points, or
// bytes overwritten in the middle. Each must end (cleanly or with an Error
// naming the file) without crashing or hanging.
void expect_damaged_copy_ends(const std::string& original, const std::filesystem::path& copy,
                              double keep_fraction, bool scramble_middle) {
  std::ifstream in(original, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  bytes.resize(static_cast<std::size_t>(static_cast<double>(bytes.size()) * keep_fraction));
  if (scramble_middle) {
    const std::size_t begin = bytes.size() * 4 / 10;
    for (std::size_t i = begin; i < begin + bytes.size() / 50; ++i) {
      bytes[i] = static_cast<char>((i * 2654435761u) >> 13);
    }
  }
  {
    std::ofstream out(copy, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  auto source = open_file_source(copy.string(), {});
  if (!source.ok()) {
    EXPECT_EQ(source.error().message.rfind(copy.string() + ":", 0), 0u) << source.error().message;
    return;
  }
  const ReadSummary summary = read_all(**source);
  std::printf("[ figures  ] %s kept %.0f%%%s: %d frames, then %s\n",
              std::filesystem::path(original).filename().c_str(), keep_fraction * 100,
              scramble_middle ? " scrambled" : "", summary.frames,
              summary.error ? summary.error->c_str() : "clean end");
  if (summary.error) {
    EXPECT_EQ(summary.error->rfind(copy.string() + ":", 0), 0u) << *summary.error;
    EXPECT_EQ(summary.error->find('\n'), std::string::npos);
  }
  expect_strictly_increasing(summary.times_us);
}

TEST(FileSource, DamagedCopiesEndWithoutCrashOrHang) {
  for (const std::string clip : {"video/webcam/video14.wmv", "video/webcam/multi_face.avi"}) {
    TOONFACE_REQUIRE_DATA(original, clip);
    testing::TempDir dir;
    int n = 0;
    for (double keep : {0.02, 0.1, 0.25, 0.6, 0.9}) {
      expect_damaged_copy_ends(original, dir.path() / ("cut" + std::to_string(n++)), keep, false);
    }
    expect_damaged_copy_ends(original, dir.path() / "scrambled", 1.0, true);
  }
}

TEST(FileSource, TruncatedClipYieldsFramesThenEndsCleanlyOrWithError) {
  TOONFACE_REQUIRE_DATA(original, "video/webcam/video14.wmv");
  testing::TempDir dir;
  const auto path = dir.path() / "video14_truncated.wmv";
  {
    std::ifstream in(original, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_GT(bytes.size(), 1000u);
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() * 4 / 10));
  }
  // The header and the first 40% are intact: it must open.
  auto source = open_file_source(path.string(), {});
  ASSERT_TRUE(source.ok()) << source.error().message;
  const ReadSummary summary = read_all(**source);
  std::printf("[ figures  ] truncated copy: %d frames, then %s\n", summary.frames,
              summary.error ? summary.error->c_str() : "clean end");
  if (summary.error) {
    EXPECT_EQ(summary.error->rfind(path.string() + ":", 0), 0u) << *summary.error;
  }
  // 40% of the bytes hold roughly 40% of the frames, all decodable.
  EXPECT_GT(summary.frames, 30);
  EXPECT_LT(summary.frames, 171);
  expect_strictly_increasing(summary.times_us);
}

}  // namespace
}  // namespace toonface::io
