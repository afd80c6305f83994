// Compares the frames a V4L2 consumer read from the virtual camera with the
// avatar toonface renders (a PNG from `toonface render`). Run by
// tests/v4l2/guest.sh inside the qemu guest; prints one summary line and
// exits non-zero when the frames are too few or are not the avatar.
//
//   v4l2_frame_check --frames F.rgb --size WxH --reference R.png
//                    --min-frames 60 --max-mean-diff 6
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace {

// Mean absolute difference over all channels, 0..255.
double mean_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  const cv::Scalar mean = cv::mean(diff);
  return (mean[0] + mean[1] + mean[2]) / 3.0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Compare raw RGB24 frames with a reference avatar PNG"};
  std::string frames_path;
  std::string reference_path;
  std::string size;
  int min_frames = 60;
  double max_mean_diff = 6;
  app.add_option("--frames", frames_path, "Raw RGB24 frames, back to back")->required();
  app.add_option("--reference", reference_path, "The avatar rendered by toonface")->required();
  app.add_option("--size", size, "WxH of the frames")->required();
  app.add_option("--min-frames", min_frames, "Fewest frames that must be there");
  app.add_option("--max-mean-diff", max_mean_diff, "Largest mean |difference| per frame, 0..255");
  CLI11_PARSE(app, argc, argv);

  int width = 0;
  int height = 0;
  if (std::sscanf(size.c_str(), "%dx%d", &width, &height) != 2 || width <= 0 || height <= 0) {
    std::cerr << "frame_check: bad --size " << size << "\n";
    return 2;
  }
  cv::Mat reference_bgr = cv::imread(reference_path, cv::IMREAD_COLOR);
  if (reference_bgr.empty()) {
    std::cerr << "frame_check: " << reference_path << ": cannot read the reference PNG\n";
    return 2;
  }
  if (reference_bgr.cols != width || reference_bgr.rows != height) {
    std::cerr << "frame_check: " << reference_path << ": is " << reference_bgr.cols << "x"
              << reference_bgr.rows << ", frames are " << size << "\n";
    return 2;
  }
  cv::Mat reference;
  cv::cvtColor(reference_bgr, reference, cv::COLOR_BGR2RGB);

  // A flat frame of the reference's mean colour must fail the tolerance,
  // or the comparison could not tell the avatar from an empty picture.
  const cv::Mat flat(height, width, CV_8UC3, cv::mean(reference));
  const double flat_diff = mean_abs_diff(reference, flat);
  if (flat_diff < 2 * max_mean_diff) {
    std::cerr << "frame_check: the reference is too uniform to compare with (" << flat_diff
              << ")\n";
    return 2;
  }

  std::ifstream in(frames_path, std::ios::binary);
  if (!in) {
    std::cerr << "frame_check: " << frames_path << ": cannot open\n";
    return 2;
  }
  const std::size_t frame_bytes = static_cast<std::size_t>(width) * height * 3;
  std::vector<double> diffs;
  cv::Mat frame(height, width, CV_8UC3);
  while (in.read(reinterpret_cast<char*>(frame.data), static_cast<std::streamsize>(frame_bytes)))
    diffs.push_back(mean_abs_diff(frame, reference));

  std::vector<double> sorted = diffs;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted.empty() ? 0 : sorted[sorted.size() / 2];
  const double worst = sorted.empty() ? 0 : sorted.back();
  const auto bad =
      std::count_if(diffs.begin(), diffs.end(), [&](double d) { return d > max_mean_diff; });
  std::cout << "frames=" << diffs.size() << " median_diff=" << median << " max_diff=" << worst
            << " over_tolerance=" << bad << " flat_diff=" << flat_diff << "\n";
  if (static_cast<int>(diffs.size()) < min_frames) {
    std::cerr << "frame_check: " << frames_path << ": " << diffs.size()
              << " frames, wanted >= " << min_frames << "\n";
    return 1;
  }
  return bad == 0 ? 0 : 1;
}
