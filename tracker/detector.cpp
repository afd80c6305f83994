#include "tracker/detector.hpp"

#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv.h>
#include <dlib/revision.h>

#include <algorithm>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>

#include "common/check.hpp"
#include "common/file_read.hpp"
#include "tracker/model_cache.hpp"

namespace toonface::tracker {

namespace {

// dlib decodes its compressed detector on every get_frontal_face_detector()
// call: 0.25-0.3 s here, and the tracker holds two detectors, the evaluation
// more. So it is decoded once per process, and its plain serialization is
// cached across starts (reading that takes 3 ms). The cache is of one dlib
// version: the detector ships inside the library.
#define TOONFACE_STR2(x) #x
#define TOONFACE_STR(x) TOONFACE_STR2(x)
constexpr char kCacheHeader[] = "toonface frontal face detector cache 1, dlib " TOONFACE_STR(
    DLIB_MAJOR_VERSION) "." TOONFACE_STR(DLIB_MINOR_VERSION) "." TOONFACE_STR(DLIB_PATCH_VERSION);
#undef TOONFACE_STR
#undef TOONFACE_STR2

dlib::frontal_face_detector decode_or_read_cache() {
  const std::optional<std::filesystem::path> dir = model_cache_dir();
  const std::optional<std::filesystem::path> file =
      dir ? std::optional(*dir / "dlib_frontal_face_detector.dat") : std::nullopt;
  // Anything but a regular file (a FIFO would block) is no cache.
  if (file && check_regular_file(file->string(), kMaxDlibModelBytes, "cache file").ok()) {
    std::ifstream in(*file, std::ios::binary);
    std::string header(sizeof kCacheHeader, '\0');
    if (in.read(header.data(), static_cast<std::streamsize>(header.size())) &&
        std::memcmp(header.data(), kCacheHeader, sizeof kCacheHeader) == 0) {
      try {
        dlib::frontal_face_detector detector;
        dlib::deserialize(detector, in);
        if (detector.num_detectors() > 0) return detector;
      } catch (const std::exception&) {
        // A damaged cache: decode again and rewrite it.
      }
    }
  }
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  if (file)
    write_cache_file(*file, [&](std::ostream& out) {
      out.write(kCacheHeader, sizeof kCacheHeader);
      dlib::serialize(detector, out);
      return static_cast<bool>(out);
    });
  return detector;
}

const dlib::frontal_face_detector& decoded_detector() {
  static const dlib::frontal_face_detector detector = decode_or_read_cache();
  return detector;
}

}  // namespace

struct FaceDetector::Impl {
  dlib::frontal_face_detector detector = decoded_detector();
  // Copies of `detector` whose pyramid stops after N levels, made on first
  // use (a copy shares nothing, so each FaceDetector stays single-threaded).
  std::map<int, dlib::frontal_face_detector> limited;

  dlib::frontal_face_detector& with_levels(int max_levels) {
    if (max_levels == 0) return detector;
    auto it = limited.find(max_levels);
    if (it != limited.end()) return it->second;
    dlib::frontal_face_detector::image_scanner_type scanner;
    scanner.copy_configuration(detector.get_scanner());
    scanner.set_max_pyramid_levels(static_cast<unsigned long>(max_levels));
    std::vector<dlib::frontal_face_detector::feature_vector_type> w;
    for (unsigned long i = 0; i < detector.num_detectors(); ++i) w.push_back(detector.get_w(i));
    return limited
        .emplace(max_levels, dlib::frontal_face_detector(scanner, detector.get_overlap_tester(), w))
        .first->second;
  }
};

FaceDetector::FaceDetector() : impl_(std::make_unique<Impl>()) {}
FaceDetector::~FaceDetector() = default;
FaceDetector::FaceDetector(FaceDetector&&) noexcept = default;
FaceDetector& FaceDetector::operator=(FaceDetector&&) noexcept = default;

std::vector<cv::Rect> FaceDetector::detect(const cv::Mat& gray, int upsample_times) {
  std::vector<cv::Rect> boxes;
  for (const Scored& s : detect_scored(gray, upsample_times, 0.0)) boxes.push_back(s.box);
  return boxes;
}

std::vector<FaceDetector::Scored> FaceDetector::detect_scored(const cv::Mat& gray,
                                                              int upsample_times,
                                                              double adjust_threshold) {
  TOONFACE_CHECK(gray.type() == CV_8UC1, "FaceDetector::detect needs an 8-bit grey image");
  TOONFACE_CHECK(upsample_times >= 0, "upsample_times must be >= 0");
  cv::Mat work = gray;
  const int factor = 1 << upsample_times;
  if (factor > 1) cv::resize(gray, work, cv::Size(), factor, factor, cv::INTER_LINEAR);
  // The dlib detector only allocates and reads pixels; the library's own
  // exceptions (bad_alloc) are left to abort like any allocation failure.
  std::vector<Scored> out = detect_levels(work, 0, adjust_threshold);
  if (factor == 1) return out;
  for (Scored& s : out)
    s.box =
        cv::Rect(s.box.x / factor, s.box.y / factor, s.box.width / factor, s.box.height / factor);
  std::stable_sort(out.begin(), out.end(),
                   [](const Scored& a, const Scored& b) { return a.box.area() > b.box.area(); });
  return out;
}

std::vector<FaceDetector::Scored> FaceDetector::detect_levels(const cv::Mat& gray, int max_levels,
                                                              double adjust_threshold) {
  TOONFACE_CHECK(gray.type() == CV_8UC1, "FaceDetector::detect needs an 8-bit grey image");
  TOONFACE_CHECK(max_levels >= 0, "max_levels must be >= 0");
  const dlib::cv_image<unsigned char> image(gray);
  std::vector<dlib::rect_detection> found;
  // On a copy, dropped after the scan: dlib's scanner keeps the image's
  // feature pyramid until its next image, and never shrinks it. A full pass
  // over a 640x480 frame left ~4 MB that no later scan reads, held for the
  // tracker's life from the first time the face was searched that way (the
  // soak's one-time step of bench/soak.sh, found with heaptrack). The copy
  // costs the detector's weights, ~0.1 MB, against the scan's milliseconds.
  dlib::frontal_face_detector scan = impl_->with_levels(max_levels);
  scan(image, found, adjust_threshold);
  std::vector<Scored> out;
  for (const auto& d : found) {
    const auto& r = d.rect;
    out.push_back({cv::Rect(static_cast<int>(r.left()), static_cast<int>(r.top()),
                            static_cast<int>(r.width()), static_cast<int>(r.height())),
                   d.detection_confidence});
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Scored& a, const Scored& b) { return a.box.area() > b.box.area(); });
  return out;
}

}  // namespace toonface::tracker
