// Issue 14: faces of every size are tracked at the default settings. video14
// made small (320x240, 213x160, and a quarter of its size in a black
// 1920x1080 frame) must be tracked on >= 95% of its frames, and on at least
// as many frames as plain dlib (HOG upsampled once, every frame) finds it.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "tests/support/data_dir.hpp"
#include "tests/tracker/tracker_fixture.hpp"
#include "tracker/track_measures.hpp"

namespace toonface::tracker {
namespace {

std::vector<cv::Mat> grey_frames(const std::string& path) {
  std::vector<cv::Mat> frames;
  cv::VideoCapture capture(path);
  cv::Mat bgr;
  while (capture.read(bgr)) {
    cv::Mat gray;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    frames.push_back(gray);
  }
  return frames;
}

int tracked_frames(const std::vector<cv::Mat>& clip) {
  auto tracker = testing::make_tracker();  // the default min_face_px
  if (!tracker) return -1;
  int tracked = 0;
  for (std::size_t i = 0; i < clip.size(); ++i)
    tracked += tracker->track(clip[i], static_cast<std::int64_t>(i) * 66'667, i).tracked;
  return tracked;
}

class SmallFaces : public ::testing::TestWithParam<int> {};

TEST_P(SmallFaces, Video14MadeSmallIsTrackedOnNearlyEveryFrame) {
  TOONFACE_REQUIRE_DATA(video, "video/webcam/video14.wmv");
  const std::vector<cv::Mat> frames = grey_frames(video);
  ASSERT_EQ(frames.size(), 171u);
  const MadeClip clip = small_face_clips(frames)[static_cast<std::size_t>(GetParam())];
  const int ours = tracked_frames(clip.gray);
  const int n = static_cast<int>(clip.gray.size());
  std::printf("video14 at %s: tracked %d of %d frames\n", clip.name.c_str(), ours, n);
  EXPECT_GE(ours, static_cast<int>(0.95 * n)) << clip.name;
  // Plain dlib's per-frame baseline costs 0.1-0.5 s a frame at 1920x1080
  // (3840x2160 scanned): checked on the two small clips, printed for all
  // by `toonface eval -m 6`.
  if (clip.gray.front().cols <= 320) {
    PlainDlib plain;
    int base = 0;
    for (const cv::Mat& g : clip.gray) base += plain.finds_face(g);
    std::printf("video14 at %s: plain dlib finds a face in %d of %d frames\n", clip.name.c_str(),
                base, n);
    EXPECT_GE(ours, base) << clip.name;
  }
}

INSTANTIATE_TEST_SUITE_P(MadeClips, SmallFaces, ::testing::Values(0, 1, 2), [](const auto& info) {
  return std::string(info.param == 0   ? "At320x240"
                     : info.param == 1 ? "At213x160"
                                       : "QuarterSizeIn1080p");
});

}  // namespace
}  // namespace toonface::tracker
