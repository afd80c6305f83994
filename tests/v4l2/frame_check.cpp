// Compares the frames a V4L2 consumer read from the virtual camera with the
// avatar toonface renders (`toonface render`, as raw RGB24: run-qemu.sh
// converts the PNGs on the host). Run by tests/v4l2/guest.sh inside the qemu
// guest; prints one summary line and exits non-zero when the frames are too
// few or are not the avatar. It links OpenCV's core and imgproc only: with
// imgcodecs (and, through Debian's build of it, GDAL) it loaded 140 shared
// libraries, about 10 s of every call under TCG.
//
//   v4l2_frame_check --frames F.rgb --size WxH --reference R.rgb
//                    --min-frames 60 --max-mean-diff 6 [--pixfmt rgb24]
// --pixfmt yuyv422 or yuv420p reads a device's raw frames (v4l2-ctl
// --stream-to) and converts them here (BT.601, limited range, as ffmpeg).
//
// Yaw mode (the whole-path test): does the avatar's yaw follow the face's?
//   v4l2_frame_check --size WxH --yaw-ref 1:-20=R.rgb --yaw-ref 1:0=R0.rgb ...
//                    --segment -14=F1.rgb --segment 1=F2.rgb ... --min-frames 10
//                    [--pixfmt yuyv422]
// Each --segment is what a reader got while the camera showed a face of the
// given (known) yaw; each frame's avatar yaw is that of the nearest of its
// --yaw-ref renders: "N:YAW=RGB" belongs to segment N (1-based), a plain
// "YAW=RGB" to every segment that has none of its own. Segment N's renders
// are the avatar toonface draws for that face with only the yaw changed
// (`toonface render -p ... -p yaw=Y`): its pitch, roll and expression change
// the picture more than a few degrees of yaw do. The
// check is the replay test's (Pearson correlation of our yaw with the
// known yaw, >= 0.8; tests/integration/replay_test.cpp), over every frame
// received, plus what few frames under emulation can still show: the
// segments' median avatar yaws are in the faces' order, and span at least
// --min-span degrees (a frozen or neutral avatar fails both).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <opencv2/core.hpp>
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

// "NUMBER=PATH"
bool split_assignment(const std::string& text, double& number, std::string& path) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) return false;
  char* end = nullptr;
  const std::string head = text.substr(0, eq);
  number = std::strtod(head.c_str(), &end);
  if (end == nullptr || *end != '\0') return false;
  path = text.substr(eq + 1);
  return !path.empty();
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const auto n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= n;
  mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0;  // a constant has no correlation
}

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// One raw RGB24 picture of exactly WxH (a reference); empty when the file is
// missing or of another size.
cv::Mat read_rgb_picture(const std::string& path, int width, int height) {
  cv::Mat rgb(height, width, CV_8UC3);
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in || in.tellg() != static_cast<std::streamoff>(rgb.total() * rgb.elemSize())) return {};
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(rgb.data), static_cast<std::streamsize>(rgb.total() * 3)))
    return {};
  return rgb;
}

// Compared at a quarter of the size: the pose is in the large shapes.
cv::Mat small_rgb(const cv::Mat& rgb) {
  cv::Mat out;
  cv::resize(rgb, out, cv::Size(rgb.cols / 4, rgb.rows / 4), 0, 0, cv::INTER_AREA);
  return out;
}

// Reads raw frames of one layout (rgb24, yuyv422 or yuv420p, as a device
// gives them to v4l2-ctl --stream-to) and hands them out as RGB.
class RawFrames {
 public:
  RawFrames(const std::string& path, const std::string& pixfmt, int width, int height)
      : in_(path, std::ios::binary) {
    if (pixfmt == "yuyv422") {
      raw_.create(height, width, CV_8UC2);
      conversion_ = cv::COLOR_YUV2RGB_YUY2;
    } else if (pixfmt == "yuv420p") {
      raw_.create(height * 3 / 2, width, CV_8UC1);
      conversion_ = cv::COLOR_YUV2RGB_I420;
    } else {
      raw_.create(height, width, CV_8UC3);
    }
  }
  bool is_open() const { return in_.is_open(); }
  // Guarantees: false at the end of the file (a partial last frame is not one).
  bool next(cv::Mat& rgb) {
    const auto bytes = static_cast<std::streamsize>(raw_.total() * raw_.elemSize());
    if (!in_.read(reinterpret_cast<char*>(raw_.data), bytes)) return false;
    if (conversion_ >= 0)
      cv::cvtColor(raw_, rgb, conversion_);
    else
      rgb = raw_;
    return true;
  }

 private:
  std::ifstream in_;
  cv::Mat raw_;
  int conversion_ = -1;
};

using YawRefs = std::vector<std::pair<double, cv::Mat>>;

int yaw_mode(const std::vector<std::string>& ref_args, const std::vector<std::string>& segment_args,
             const std::string& pixfmt, int width, int height, int min_frames, double min_span) {
  YawRefs shared_refs;
  std::vector<YawRefs> segment_refs(segment_args.size());
  for (const auto& arg : ref_args) {
    YawRefs* into = &shared_refs;
    std::string assignment = arg;
    if (const auto colon = arg.find(':'); colon != std::string::npos) {
      const int segment = std::atoi(arg.substr(0, colon).c_str());
      if (segment < 1 || segment > static_cast<int>(segment_args.size())) {
        std::cerr << "frame_check: --yaw-ref " << arg << ": no segment " << arg.substr(0, colon)
                  << "\n";
        return 2;
      }
      into = &segment_refs[static_cast<std::size_t>(segment - 1)];
      assignment = arg.substr(colon + 1);
    }
    double yaw = 0;
    std::string path;
    if (!split_assignment(assignment, yaw, path)) {
      std::cerr << "frame_check: bad --yaw-ref " << arg << " (want [N:]YAW=FILE.rgb)\n";
      return 2;
    }
    const cv::Mat rgb = read_rgb_picture(path, width, height);
    if (rgb.empty()) {
      std::cerr << "frame_check: " << path << ": missing or not raw RGB24 " << width << "x"
                << height << "\n";
      return 2;
    }
    into->emplace_back(yaw, small_rgb(rgb));
  }
  for (auto& refs : segment_refs) {
    if (refs.empty()) refs = shared_refs;
    if (refs.size() < 3) {
      std::cerr << "frame_check: yaw mode needs at least 3 --yaw-ref renders a segment\n";
      return 2;
    }
  }
  std::vector<double> face_yaw, avatar_yaw;
  std::vector<std::pair<double, double>> medians;  // (face yaw, median avatar yaw)
  bool enough = true;
  std::string per_segment;
  for (std::size_t segment = 0; segment < segment_args.size(); ++segment) {
    const std::string& arg = segment_args[segment];
    const YawRefs& refs = segment_refs[segment];
    double yaw = 0;
    std::string path;
    if (!split_assignment(arg, yaw, path)) {
      std::cerr << "frame_check: bad --segment " << arg << " (want YAW=FRAMES.rgb)\n";
      return 2;
    }
    RawFrames frames(path, pixfmt, width, height);
    cv::Mat frame;
    std::vector<double> estimates;
    std::string distances;  // the last frame's, to every render: what a failure shows
    while (frames.next(frame)) {
      const cv::Mat small = small_rgb(frame);
      double best = 1e9, best_yaw = 0;
      distances.clear();
      for (const auto& [ref_yaw, ref] : refs) {
        const double d = mean_abs_diff(small, ref);
        char entry[32];
        std::snprintf(entry, sizeof entry, " %+.0f:%.2f", ref_yaw, d);
        distances += entry;
        if (d < best) {
          best = d;
          best_yaw = ref_yaw;
        }
      }
      estimates.push_back(best_yaw);
      face_yaw.push_back(yaw);
      avatar_yaw.push_back(best_yaw);
    }
    if (static_cast<int>(estimates.size()) < min_frames) enough = false;
    medians.emplace_back(yaw, median_of(estimates));
    char text[96];
    std::snprintf(text, sizeof text, " face %+.0f -> avatar %+.0f (%zu frames);", yaw,
                  medians.back().second, estimates.size());
    per_segment += text;
    std::cerr << "frame_check: segment " << segment + 1 << ", its last frame's mean |difference| "
              << "to the render at each yaw:" << distances << "\n";
  }
  std::sort(medians.begin(), medians.end());
  bool ordered = true;
  for (std::size_t i = 1; i < medians.size(); ++i)
    ordered = ordered && medians[i].second > medians[i - 1].second;
  const double span = medians.empty() ? 0 : medians.back().second - medians.front().second;
  const double r = face_yaw.size() >= 2 ? pearson(face_yaw, avatar_yaw) : 0;
  std::printf(
      "r=%.2f span=%.0f ordered=%s;%s wanted r >= 0.8, medians in the faces' order, "
      "span >= %.0f deg, >= %d frames a segment\n",
      r, span, ordered ? "yes" : "no", per_segment.c_str(), min_span, min_frames);
  return enough && ordered && r >= 0.8 && span >= min_span ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Compare raw frames with a reference avatar (raw RGB24)"};
  std::string frames_path;
  std::string reference_path;
  std::string size;
  int min_frames = 60;
  double max_mean_diff = 6;
  std::vector<std::string> yaw_refs, segments;
  double min_span = 8;
  app.add_option("--frames", frames_path, "Raw RGB24 frames, back to back");
  app.add_option("--reference", reference_path,
                 "The avatar rendered by toonface, raw RGB24 of --size");
  app.add_option("--size", size, "WxH of the frames")->required();
  app.add_option("--min-frames", min_frames, "Fewest frames that must be there (a segment)");
  app.add_option("--max-mean-diff", max_mean_diff, "Largest mean |difference| per frame, 0..255");
  std::string pixfmt = "rgb24";
  app.add_option("--pixfmt", pixfmt,
                 "Format of --frames and --segment files: rgb24, yuyv422 or yuv420p")
      ->check(CLI::IsMember({"rgb24", "yuyv422", "yuv420p"}));
  app.add_option("--yaw-ref", yaw_refs,
                 "Yaw mode: [N:]YAW=RGB, the avatar (of segment N) rendered at that yaw");
  app.add_option("--segment", segments, "Yaw mode: FACE_YAW=FRAMES.rgb, read while showing it");
  app.add_option("--min-span", min_span, "Yaw mode: smallest span of the avatar's yaw, degrees");
  CLI11_PARSE(app, argc, argv);

  int width = 0;
  int height = 0;
  if (std::sscanf(size.c_str(), "%dx%d", &width, &height) != 2 || width <= 0 || height <= 0) {
    std::cerr << "frame_check: bad --size " << size << "\n";
    return 2;
  }
  if (!segments.empty())
    return yaw_mode(yaw_refs, segments, pixfmt, width, height, min_frames, min_span);
  if (frames_path.empty() || reference_path.empty()) {
    std::cerr << "frame_check: give --frames and --reference (or --segment and --yaw-ref)\n";
    return 2;
  }
  const cv::Mat reference = read_rgb_picture(reference_path, width, height);
  if (reference.empty()) {
    std::cerr << "frame_check: " << reference_path << ": missing or not raw RGB24 " << size << "\n";
    return 2;
  }
  // A flat frame of the reference's mean colour must fail the tolerance,
  // or the comparison could not tell the avatar from an empty picture.
  const cv::Mat flat(height, width, CV_8UC3, cv::mean(reference));
  const double flat_diff = mean_abs_diff(reference, flat);
  if (flat_diff < 2 * max_mean_diff) {
    std::cerr << "frame_check: the reference is too uniform to compare with (" << flat_diff
              << ")\n";
    return 2;
  }

  RawFrames frames(frames_path, pixfmt, width, height);
  if (!frames.is_open()) {
    std::cerr << "frame_check: " << frames_path << ": cannot open\n";
    return 2;
  }
  std::vector<double> diffs;
  cv::Mat frame;
  while (frames.next(frame)) diffs.push_back(mean_abs_diff(frame, reference));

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
