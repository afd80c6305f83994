#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "daemon/io/sink.hpp"
#include "daemon/io/source.hpp"
#include "tests/io/io_test_util.hpp"
#include "tests/support/process.hpp"

namespace toonface::io {
namespace {

constexpr int kFrames = 90;
constexpr int kFps = 30;

std::int64_t pts_us(int k) {
  return static_cast<std::int64_t>(k) * 1'000'000 / kFps;
}

// Writes kFrames square frames; returns the median write() time in ms.
double write_square_clip(FrameSink& sink, const testing::SquareFrames& card) {
  std::vector<double> write_ms;
  for (int k = 0; k < kFrames; ++k) {
    const auto pixels = card.render(k);
    const auto start = std::chrono::steady_clock::now();
    Status written = sink.write(card.view(pixels), pts_us(k));
    write_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
    EXPECT_TRUE(written.ok()) << written.error().message;
  }
  std::nth_element(write_ms.begin(), write_ms.begin() + kFrames / 2, write_ms.end());
  return write_ms[kFrames / 2];
}

// The square must be where frame k drew it, after an H.264 round trip.
void expect_squares_in_place(const std::filesystem::path& file, const testing::SquareFrames& card) {
  auto source = open_file_source(file.string(), {});
  ASSERT_TRUE(source.ok()) << source.error().message;
  FramePool pool(2, bgr24_frame_bytes(card.width_px, card.height_px));
  int k = 0;
  while (true) {
    auto next = (*source)->read(pool);
    ASSERT_TRUE(next.ok()) << next.error().message;
    if (!next.value()) break;
    const Frame& frame = *next.value();
    const auto pixel = [&](int x, int y) {
      const std::uint8_t* p = frame.pixels.data() + y * frame.stride_bytes + x * 3;
      return (p[0] + p[1] + p[2]) / 3;
    };
    const int cx = card.square_x(k) + testing::SquareFrames::kSquarePx / 2;
    const int cy = card.square_y(k) + testing::SquareFrames::kSquarePx / 2;
    EXPECT_GT(pixel(cx, cy), 200) << "frame " << k << ": square missing at " << cx << "," << cy;
    // Just outside the square's left edge: background.
    EXPECT_LT(pixel(card.square_x(k) - 8, cy), 100) << "frame " << k;
    EXPECT_NEAR(static_cast<double>(frame.capture_time_us), static_cast<double>(pts_us(k)), 1000.0);
    ++k;
  }
  EXPECT_EQ(k, kFrames);
}

void check_file_sink(const std::string& extension) {
  testing::TempDir dir;
  const auto path = dir.path() / ("squares" + extension);
  auto spec = parse_output_url(path.string());
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  SinkOptions options;
  options.width_px = 640;
  options.height_px = 480;
  options.fps = kFps;
  auto sink = open_sink(*spec, options);
  ASSERT_TRUE(sink.ok()) << sink.error().message;
  testing::SquareFrames card;
  const double median_ms = write_square_clip(**sink, card);
  Status closed = (*sink)->close();
  ASSERT_TRUE(closed.ok()) << closed.error().message;
  EXPECT_TRUE((*sink)->close().ok());  // idempotent
  EXPECT_EQ((*sink)->dropped_frames(), 0u);
  std::printf("[ figures  ] %s: median write() (RGBA->yuv420p->x264->mux) %.2f ms/frame\n",
              extension.c_str(), median_ms);

  const auto probe = testing::ffprobe_video(path);
  ASSERT_FALSE(probe.empty()) << "ffprobe could not read " << path;
  EXPECT_EQ(probe.at("codec_name"), "h264");
  EXPECT_EQ(probe.at("width"), "640");
  EXPECT_EQ(probe.at("height"), "480");
  EXPECT_NEAR(testing::parse_rate(probe.at("avg_frame_rate")), 30.0, 0.01)
      << probe.at("avg_frame_rate");
  EXPECT_NEAR(testing::parse_rate(probe.at("r_frame_rate")), 30.0, 0.01);
  EXPECT_EQ(probe.at("nb_read_frames"), "90");
  EXPECT_NEAR(std::stod(probe.at("duration")), 3.0, 0.05);

  expect_squares_in_place(path, card);
}

TEST(FileSink, Mp4PlaysBackWithRightCountRateAndDuration) {
  check_file_sink(".mp4");
}

TEST(FileSink, MkvPlaysBackWithRightCountRateAndDuration) {
  check_file_sink(".mkv");
}

// Killed before close() (no trailer, no destructor: a child that _exit()s,
// as after a SIGKILL or a crash), a file still plays every whole second
// written: only the unfinished last one is lost.
void check_survives_a_kill(const std::string& extension) {
  testing::TempDir dir;
  const auto path = dir.path() / ("killed" + extension);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    SinkOptions options;
    options.width_px = 640;
    options.height_px = 480;
    options.fps = kFps;
    auto sink = open_sink(OutputSpec{SinkKind::kFile, path.string()}, options);
    if (!sink.ok()) ::_exit(2);
    testing::SquareFrames card;
    for (int k = 0; k < kFrames; ++k) {
      const auto pixels = card.render(k);
      if (!(*sink)->write(card.view(pixels), pts_us(k)).ok()) ::_exit(3);
    }
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "writer ended with " << status;
  const auto probe = testing::ffprobe_video(path);
  ASSERT_FALSE(probe.empty()) << "ffprobe could not read " << path << " after its writer died";
  const int frames = std::stoi(probe.at("nb_read_frames"));
  std::printf("[ figures  ] %s: %d of %d frames playable after the writer died\n",
              extension.c_str(), frames, kFrames);
  EXPECT_GE(frames, kFrames - kFps);
  EXPECT_LE(frames, kFrames);
}

TEST(FileSink, Mp4SurvivesItsWriterBeingKilled) {
  check_survives_a_kill(".mp4");
}

TEST(FileSink, MkvSurvivesItsWriterBeingKilled) {
  check_survives_a_kill(".mkv");
}

TEST(FileSink, FrameInSameOutputSlotIsDroppedNotFatal) {
  testing::TempDir dir;
  const auto path = dir.path() / "dup.mkv";
  SinkOptions options;
  auto sink = open_sink(OutputSpec{SinkKind::kFile, path.string()}, options);
  ASSERT_TRUE(sink.ok()) << sink.error().message;
  testing::SquareFrames card;
  const auto pixels = card.render(0);
  ASSERT_TRUE((*sink)->write(card.view(pixels), 0).ok());
  ASSERT_TRUE((*sink)->write(card.view(pixels), 10'000).ok());  // rounds to pts 0 again
  ASSERT_TRUE((*sink)->write(card.view(pixels), 33'334).ok());
  ASSERT_TRUE((*sink)->close().ok());
  EXPECT_EQ((*sink)->dropped_frames(), 1u);
  EXPECT_EQ(testing::ffprobe_video(path).at("nb_read_frames"), "2");
}

TEST(FileSink, UnwritableDirectoryIsErrorNamingThePath) {
  auto sink = open_sink(OutputSpec{SinkKind::kFile, "/nonexistent/dir/out.mp4"}, SinkOptions{});
  ASSERT_FALSE(sink.ok());
  EXPECT_EQ(sink.error().message.rfind("/nonexistent/dir/out.mp4: ", 0), 0u)
      << sink.error().message;
}

TEST(FileSink, RejectsOddSize) {
  SinkOptions options;
  options.width_px = 641;
  const testing::TempDir dir;
  const std::string path = dir / "never_written.mp4";
  auto sink = open_sink(OutputSpec{SinkKind::kFile, path}, options);
  ASSERT_FALSE(sink.ok());
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace toonface::io
