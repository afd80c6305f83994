// The acquisition's face search (tracker/face_search.hpp) and the flow's view
// of the face (tracker/face_motion.hpp): small faces on any frame size.
#include "tracker/face_search.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "tests/support/data_dir.hpp"
#include "tracker/face_motion.hpp"
#include "tracker/track_measures.hpp"

namespace toonface::tracker {
namespace {

TEST(FaceSearch, PassesGoCoarseToFineDownToTheSmallestFaceAtAnyFrameSize) {
  // 40 px faces need the frame at 2x (dlib sees 80 px); the first pass is
  // at most 480 wide, each next one an octave finer over 4 levels.
  const std::vector<ScanPass> vga = search_passes({640, 480}, 40);
  EXPECT_EQ(vga, (std::vector<ScanPass>{{0.5, 0}, {1, 4}, {2, 4}}));
  const std::vector<ScanPass> hd = search_passes({1920, 1080}, 40);
  EXPECT_EQ(hd, (std::vector<ScanPass>{{0.25, 0}, {0.5, 4}, {1, 4}, {2, 4}}));
  EXPECT_EQ(search_passes({213, 160}, 40), (std::vector<ScanPass>{{2, 0}}));
  EXPECT_EQ(search_passes({320, 240}, 40), (std::vector<ScanPass>{{1, 0}, {2, 4}}));
  // Bigger faces only: fewer, coarser passes.
  EXPECT_EQ(search_passes({640, 480}, 160), (std::vector<ScanPass>{{0.5, 0}}));
  for (const cv::Size size : {cv::Size(320, 240), cv::Size(1280, 720), cv::Size(1920, 1080)})
    EXPECT_DOUBLE_EQ(smallest_face_px(search_passes(size, 40).back()), 40) << size;
}

TEST(FaceSearch, TheTrackCheckRunsThePassesThatSeeTheFollowedFace) {
  const std::vector<ScanPass> hd = search_passes({1920, 1080}, 40);
  EXPECT_EQ(passes_seeing(hd, 400).size(), 1u);  // 320 px and up
  EXPECT_EQ(passes_seeing(hd, 100).size(), 3u);  // 80 px and up
  EXPECT_EQ(passes_seeing(hd, 45).size(), 4u);
  EXPECT_EQ(passes_seeing(hd, 10).size(), 4u);  // below all: all of them
}

// Empty (and the test failed, naming the file) without the shared data.
cv::Mat video14_frame(int index) {
  const std::string path = testing::data_path("video/webcam/video14.wmv");
  if (path.empty()) return {};
  cv::VideoCapture clip(path);
  cv::Mat bgr, gray;
  for (int i = 0; i <= index; ++i) clip.read(bgr);
  if (bgr.empty()) return {};
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

// video14 at a quarter of its size in a black 1920x1080 frame: a 41 px face
// only the last pass can see, split in two bands on two threads.
TEST(FaceSearch, FindsAFortyPixelFaceInA1080pFrameAndStopsAtTheFirstPassThatDoes) {
  const cv::Mat frame = video14_frame(30);
  ASSERT_FALSE(frame.empty());
  const std::vector<MadeClip> clips = small_face_clips({frame});
  const cv::Mat& hd = clips[2].gray.front();
  ASSERT_EQ(hd.size(), cv::Size(1920, 1080));
  FaceSearch search;
  const std::vector<ScanPass> passes = search_passes(hd.size(), 40);
  const FaceSearch::Result found = search.run(hd, passes, true, 0.0);
  ASSERT_FALSE(found.found_px.empty());
  // Found by a fine pass (dlib boxes this face 63-73 px: the 1x or the 2x
  // one), after the coarse passes found nothing.
  EXPECT_GE(found.passes_run, 3);
  const cv::Rect face = found.found_px.front().box;
  // The face's quarter-size copy sits at (800, 480)-(960, 600).
  EXPECT_TRUE(cv::Rect(800, 480, 160, 120)
                  .contains(cv::Point(face.x + face.width / 2, face.y + face.height / 2)))
      << face;
  EXPECT_GE(face.width, 32);
  EXPECT_LE(face.width, 90);
  // The 2x pass, split in two bands, finds what one scan of the whole 2x
  // frame finds.
  const FaceSearch::Result banded = search.run(hd, std::span(&passes.back(), 1), false, 0.0);
  cv::Mat twice;
  cv::resize(hd, twice, cv::Size(), 2, 2, cv::INTER_LINEAR);
  FaceDetector whole;
  const auto reference = whole.detect_levels(twice, kLevelsPerOctave, 0.0);
  ASSERT_EQ(reference.size(), 1u);
  ASSERT_EQ(banded.found_px.size(), 1u);
  EXPECT_LE(std::abs(reference.front().box.x / 2 - banded.found_px.front().box.x), 1);
  EXPECT_LE(std::abs(reference.front().box.width / 2 - banded.found_px.front().box.width), 1);

  // The same face at full size is found by the first, cheap pass alone.
  const cv::Mat& vga = frame;
  const FaceSearch::Result big = search.run(vga, search_passes(vga.size(), 40), true, 0.0);
  ASSERT_FALSE(big.found_px.empty());
  EXPECT_EQ(big.passes_run, 1);
}

TEST(FlowView, FollowsAFaceAtHalfSizeOrTheOctaveThatKeepsIt32To200PxAndAlignsTheRegion) {
  const cv::Size vga(640, 480);
  FlowView v = flow_view(cv::Rect(250, 150, 166, 166), vga);
  EXPECT_DOUBLE_EQ(v.scale, 0.5);  // 83 px in the flow
  EXPECT_EQ(v.region_px.x % 16, 0);
  EXPECT_EQ(v.region_px.y % 16, 0);
  EXPECT_TRUE((v.region_px & cv::Rect(0, 0, 640, 480)) == v.region_px);
  EXPECT_TRUE(v.region_px.contains(cv::Point(250 - 100, 150 - 100)));
  // A 40 px face in a 1080p frame: full resolution, a small region.
  v = flow_view(cv::Rect(900, 500, 40, 40), cv::Size(1920, 1080));
  EXPECT_DOUBLE_EQ(v.scale, 1.0);
  EXPECT_LE(v.region_px.width, 200);
  // A 500 px face: a quarter, 125 px in the flow.
  v = flow_view(cv::Rect(700, 300, 500, 500), cv::Size(1920, 1080));
  EXPECT_DOUBLE_EQ(v.scale, 0.25);
  // A box half off the frame still gives a region inside it.
  v = flow_view(cv::Rect(-60, -60, 100, 100), vga);
  EXPECT_TRUE((v.region_px & cv::Rect(0, 0, 640, 480)) == v.region_px);
  EXPECT_FALSE(v.region_px.empty());
}

TEST(FlowView, IsKeptWhileTheFaceStaysInsideItsMargin) {
  const cv::Size vga(640, 480);
  const FlowView v = flow_view(cv::Rect(250, 150, 166, 166), vga);
  EXPECT_TRUE(view_keeps(v, cv::Rect(250, 150, 166, 166), vga));
  EXPECT_FALSE(view_keeps(v, cv::Rect(250, 150, 50, 50), vga));    // another scale
  EXPECT_FALSE(view_keeps(v, cv::Rect(420, 150, 166, 166), vga));  // moved off
}

}  // namespace
}  // namespace toonface::tracker
