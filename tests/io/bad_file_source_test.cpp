// Files a source must refuse or survive, each made here with the real
// ffmpeg: frames too small or too large, a FIFO or a device for a file,
// timestamps that jump, a file with no frames or cut short.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "daemon/io/source.hpp"
#include "tests/io/io_test_util.hpp"
#include "tests/support/process.hpp"

namespace toonface::io {
namespace {

namespace fs = std::filesystem;
using toonface::testing::read_file;
using toonface::testing::shell_quote;

// `frames` frames of ffmpeg's test pattern at `size` ("WxH") and 10 fps.
std::string make_clip(const testing::TempDir& dir, const std::string& name, const std::string& size,
                      int frames, const std::string& codec_args) {
  const std::string path = dir / name;
  const auto r = toonface::testing::run(
      "ffmpeg -nostdin -hide_banner -loglevel error -y -f lavfi -i testsrc=size=" + size +
          ":rate=10 -frames:v " + std::to_string(frames) + " " + codec_args + " " +
          shell_quote(path),
      dir.path(), name);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return path;
}

struct Read {
  std::vector<std::int64_t> times_us;
  std::vector<std::vector<std::uint8_t>> pixels;  // packed BGR24 rows, when kept
  std::optional<std::string> error;
};

Read read_all(FrameSource& source, bool keep_pixels = false) {
  Read read;
  FramePool pool(3, bgr24_frame_bytes(source.info().width_px, source.info().height_px));
  for (int i = 0; i < 2000; ++i) {
    auto next = source.read(pool);
    if (!next.ok()) {
      read.error = next.error().message;
      return read;
    }
    if (!next.value()) return read;
    const Frame& f = *next.value();
    read.times_us.push_back(f.capture_time_us);
    if (keep_pixels) {
      std::vector<std::uint8_t>& packed = read.pixels.emplace_back();
      for (int y = 0; y < f.height_px; ++y) {
        const std::uint8_t* row = f.pixels.data() + static_cast<std::ptrdiff_t>(y) * f.stride_bytes;
        packed.insert(packed.end(), row, row + f.width_px * 3);
      }
    }
  }
  ADD_FAILURE() << "the source did not end";
  return read;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// libswscale overran a 2x2 frame's 12-byte buffer by 42 bytes ("free():
// invalid next size"); below 16x16 there is no face anyway.
TEST(BadFileSource, FramesBelow16x16AreRefused) {
  testing::TempDir dir;
  for (const char* size : {"2x2", "4x4", "12x12", "16x12"}) {
    const std::string clip =
        make_clip(dir, std::string("tiny") + size + ".mkv", size, 5, "-c:v ffv1 -pix_fmt yuv420p");
    auto source = open_file_source(clip, {});
    ASSERT_FALSE(source.ok()) << size << " opened";
    EXPECT_EQ(source.error().message, clip + ": frame size " + size + " is below 16x16");
  }
}

// Just above the limit, at widths libswscale's vector code does not fill
// evenly: it writes whole blocks of 16 pixels, which with packed rows
// overwrote the start of the next row (a mean difference of 12-14 here) and
// ran past the last (which AddressSanitizer cannot see: libswscale is not
// instrumented). The pixels must be ffmpeg's own conversion of the same
// frames.
TEST(BadFileSource, SmallOddFramesDecodeIntoTheirBuffers) {
  testing::TempDir dir;
  for (const char* size : {"16x16", "18x18", "24x24", "34x22"}) {
    const std::string clip =
        make_clip(dir, std::string("small") + size + ".mkv", size, 5, "-c:v ffv1 -pix_fmt yuv420p");
    auto source = open_file_source(clip, {});
    ASSERT_TRUE(source.ok()) << source.error().message;
    const Read read = read_all(**source, true);
    ASSERT_FALSE(read.error) << *read.error;
    ASSERT_EQ(read.pixels.size(), 5u) << size;
    const auto ffmpeg = toonface::testing::run(
        "ffmpeg -nostdin -hide_banner -loglevel error -i " + shell_quote(clip) +
            " -sws_flags bilinear -f rawvideo -pix_fmt bgr24 -",
        dir.path(), "raw");
    ASSERT_EQ(ffmpeg.exit_code, 0) << ffmpeg.err;
    ASSERT_EQ(ffmpeg.out.size(), read.pixels.size() * read.pixels[0].size()) << size;
    double diff = 0;
    for (std::size_t f = 0; f < read.pixels.size(); ++f)
      for (std::size_t i = 0; i < read.pixels[f].size(); ++i)
        diff += std::abs(read.pixels[f][i] -
                         static_cast<std::uint8_t>(ffmpeg.out[f * read.pixels[f].size() + i]));
    EXPECT_LT(diff / static_cast<double>(ffmpeg.out.size()), 1.0) << size;
  }
}

// A 123 kB file of 16000x16000 frames took 3.98 GB and 78 s.
TEST(BadFileSource, HugeFramesAreRefusedAtOnce) {
  testing::TempDir dir;
  const std::string path = dir / "huge.y4m";
  std::ofstream(path, std::ios::binary) << "YUV4MPEG2 W16000 H16000 F30:1 Ip A1:1 C420jpeg\nFRAME\n"
                                        << std::string(1000, '\x80');
  const auto start = std::chrono::steady_clock::now();
  auto source = open_file_source(path, {});
  ASSERT_FALSE(source.ok());
  EXPECT_EQ(source.error().message, path + ": frame size 16000x16000 is beyond 8192x4320");
  EXPECT_LT(seconds_since(start), 2.0);
}

// An MJPEG AVI of 16x16 frames, with `width`x`height` written into the
// JPEG's frame header and, when `in_container`, into the AVI's headers too.
std::string mjpeg_avi_claiming(const testing::TempDir& dir, int width, int height,
                               bool in_container) {
  const std::string small = make_clip(dir, "small.avi", "16x16", 3, "-c:v mjpeg -q:v 3");
  std::string bytes = read_file(small);
  auto be16 = [&](std::size_t at, int v) {
    bytes[at] = static_cast<char>(v >> 8);
    bytes[at + 1] = static_cast<char>(v & 0xff);
  };
  auto le32 = [&](std::size_t at, int v) {
    for (int k = 0; k < 4; ++k) bytes[at + k] = static_cast<char>((v >> (8 * k)) & 0xff);
  };
  int patched = 0;
  // Every baseline JPEG frame header: FF C0, length, precision, height, width.
  for (std::size_t at = bytes.find("\xff\xc0"); at != std::string::npos;
       at = bytes.find("\xff\xc0", at + 2)) {
    be16(at + 5, height);
    be16(at + 7, width);
    ++patched;
  }
  EXPECT_EQ(patched, 3);
  if (in_container) {
    const std::size_t avih = bytes.find("avih");  // then its size, ..., dwWidth at +32
    const std::size_t strf = bytes.find("strf");  // then its size, biSize, biWidth, biHeight
    EXPECT_NE(avih, std::string::npos);
    EXPECT_NE(strf, std::string::npos);
    le32(avih + 8 + 32, width);
    le32(avih + 8 + 36, height);
    le32(strf + 8 + 4, width);
    le32(strf + 8 + 8, height);
  }
  const std::string path = dir / (in_container ? "huge.avi" : "lying.avi");
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

TEST(BadFileSource, HugeMjpegAviIsRefusedAtOnce) {
  testing::TempDir dir;
  const std::string path = mjpeg_avi_claiming(dir, 16000, 16000, true);
  const auto start = std::chrono::steady_clock::now();
  auto source = open_file_source(path, {});
  ASSERT_FALSE(source.ok());
  EXPECT_EQ(source.error().message, path + ": frame size 16000x16000 is beyond 8192x4320");
  EXPECT_LT(seconds_since(start), 2.0);
}

// The container says 16x16, each JPEG 16000x16000: the decoder is held to
// the limit too, so the frames are errors, never 768 MB pictures.
TEST(BadFileSource, FramesLargerThanTheirHeaderSaysAreNotDecoded) {
  testing::TempDir dir;
  const std::string path = mjpeg_avi_claiming(dir, 16000, 16000, false);
  const auto start = std::chrono::steady_clock::now();
  auto source = open_file_source(path, {});
  if (source.ok()) {
    const Read read = read_all(**source);
    EXPECT_TRUE(read.times_us.empty()) << read.times_us.size() << " frames decoded";
    ASSERT_TRUE(read.error.has_value());
    EXPECT_EQ(read.error->rfind(path + ": ", 0), 0u) << *read.error;
  } else {
    EXPECT_EQ(source.error().message.rfind(path + ": ", 0), 0u) << source.error().message;
  }
  EXPECT_LT(seconds_since(start), 2.0);
}

// Opening a FIFO waits for a writer (for ever, and not interruptibly);
// a device such as /dev/zero never ends.
TEST(BadFileSource, FifoIsRefusedWithoutWaiting) {
  testing::TempDir dir;
  const std::string fifo = dir / "clip.mp4";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const auto start = std::chrono::steady_clock::now();
  auto source = open_file_source(fifo, {});
  ASSERT_FALSE(source.ok());
  EXPECT_EQ(source.error().message, fifo + ": is a FIFO, not a video file");
  EXPECT_LT(seconds_since(start), 1.0);
}

TEST(BadFileSource, DeviceOrFolderIsRefused) {
  auto device = open_file_source("/dev/zero", {});
  ASSERT_FALSE(device.ok());
  EXPECT_EQ(device.error().message,
            "/dev/zero: is a character device, not a video file (a camera is v4l2:/dev/zero)");
  testing::TempDir dir;
  auto folder = open_file_source(dir.path().string(), {});
  ASSERT_FALSE(folder.ok());
  EXPECT_EQ(folder.error().message, dir.path().string() + ": is a folder, not a video file");
}

TEST(BadFileSource, OnlyFilesNotOtherProtocols) {
  for (const char* url : {"pipe:0", "http://127.0.0.1:9/clip.mp4", "tcp://127.0.0.1:9"}) {
    auto source = open_file_source(url, {});
    ASSERT_FALSE(source.ok()) << url;
    EXPECT_NE(source.error().message.find(": URL; the input is a video file"), std::string::npos)
        << source.error().message;
  }
}

// 30 frames at 10 fps, frame 5's pts 9300 s ahead (a replay rendered every
// tick up to it: 41 MB in 60 s). The clock goes on as if it had not jumped.
TEST(BadFileSource, OneTimestampFarAheadIsADiscontinuity) {
  testing::TempDir dir;
  const std::string clip =
      make_clip(dir, "flip.mkv", "64x48", 30,
                "-c:v mpeg4 -bsf:v 'setts=pts=if(eq(N\\,5)\\,PTS+9300000\\,PTS)'");
  auto source = open_file_source(clip, {});
  ASSERT_TRUE(source.ok()) << source.error().message;
  ASSERT_GT((*source)->info().duration_s, 9000.0);  // the header took the jump in
  const Read read = read_all(**source);
  ASSERT_FALSE(read.error) << *read.error;
  ASSERT_EQ(read.times_us.size(), 30u);
  for (std::size_t i = 1; i < read.times_us.size(); ++i) {
    const std::int64_t step = read.times_us[i] - read.times_us[i - 1];
    EXPECT_GT(step, 0) << "frame " << i;
    EXPECT_LE(step, 100'000) << "frame " << i;
  }
  EXPECT_NEAR(static_cast<double>(read.times_us.back()) / 1e6, 2.9, 0.15);
}

// A clock that jumps for good (a spliced recording) goes on from where it was.
TEST(BadFileSource, AClockThatJumpsForGoodStaysContinuous) {
  testing::TempDir dir;
  const std::string clip =
      make_clip(dir, "jump.mkv", "64x48", 30,
                "-c:v mpeg4 -bsf:v 'setts=pts=if(gte(N\\,15)\\,PTS+600000\\,PTS)'");
  auto source = open_file_source(clip, {});
  ASSERT_TRUE(source.ok()) << source.error().message;
  const Read read = read_all(**source);
  ASSERT_FALSE(read.error) << *read.error;
  ASSERT_EQ(read.times_us.size(), 30u);
  EXPECT_NEAR(static_cast<double>(read.times_us.back()) / 1e6, 2.9, 0.15);
  // A jump within the bound is time that passed, and kept.
  const std::string gap =
      make_clip(dir, "gap.mkv", "64x48", 30,
                "-c:v mpeg4 -bsf:v 'setts=pts=if(gte(N\\,15)\\,PTS+3000\\,PTS)'");
  auto gapped = open_file_source(gap, {});
  ASSERT_TRUE(gapped.ok()) << gapped.error().message;
  const Read with_gap = read_all(**gapped);
  ASSERT_FALSE(with_gap.error) << *with_gap.error;
  EXPECT_NEAR(static_cast<double>(with_gap.times_us.back()) / 1e6, 5.9, 0.15);
}

// The moov promises 20 frames over 2 s; the mdat holds none.
std::string mp4_without_frames(const testing::TempDir& dir) {
  const std::string whole =
      make_clip(dir, "whole.mp4", "64x48", 20, "-c:v mjpeg -movflags +faststart");
  std::string bytes = read_file(whole);
  const std::size_t mdat = bytes.find("mdat");
  EXPECT_NE(mdat, std::string::npos);
  const std::string path = dir / "noframes.mp4";
  std::ofstream(path, std::ios::binary) << bytes.substr(0, mdat + 4);
  return path;
}

TEST(BadFileSource, NoFramesIsAnErrorAtTheEnd) {
  testing::TempDir dir;
  const std::string path = mp4_without_frames(dir);
  auto source = open_file_source(path, {});
  ASSERT_TRUE(source.ok()) << source.error().message;
  const Read read = read_all(**source);
  ASSERT_TRUE(read.error.has_value()) << "a clean end without a frame";
  EXPECT_EQ(*read.error, path + ": no video frames (its header announces 2.00 s)");
  // The daemon's own input (which may loop) just ends.
  auto lenient = open_file_source(path, FileSourceOptions{.require_complete = false});
  ASSERT_TRUE(lenient.ok());
  EXPECT_FALSE(read_all(**lenient).error.has_value());
}

TEST(BadFileSource, ACutFileIsAnErrorAtTheEnd) {
  testing::TempDir dir;
  const std::string whole = make_clip(dir, "whole.mkv", "64x48", 50, "-c:v mpeg4");
  const std::string bytes = read_file(whole);
  const std::string path = dir / "cut.mkv";
  std::ofstream(path, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  auto source = open_file_source(path, {});
  ASSERT_TRUE(source.ok()) << source.error().message;
  const Read read = read_all(**source);
  ASSERT_TRUE(read.error.has_value()) << read.times_us.size() << " frames, then a clean end";
  EXPECT_GT(read.times_us.size(), 10u);
  EXPECT_EQ(read.error->rfind(path + ": stream ends at ", 0), 0u) << *read.error;
  EXPECT_NE(read.error->find("of the 5.00 s its header announces"), std::string::npos)
      << *read.error;
  auto whole_source = open_file_source(whole, {});
  ASSERT_TRUE(whole_source.ok());
  const Read complete = read_all(**whole_source);
  EXPECT_FALSE(complete.error) << *complete.error;
  EXPECT_EQ(complete.times_us.size(), 50u);
}

}  // namespace
}  // namespace toonface::io
