#include "tracker/genki.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "tracker/genki_files.hpp"

namespace toonface::tracker {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

}  // namespace

Result<std::vector<GenkiFace>> load_genki_faces(const std::string& genki_dir, FaceTracker& tracker,
                                                int work_size_px, int held_out_every) {
  namespace fs = std::filesystem;
  const fs::path dir(genki_dir);
  Result<std::vector<GenkiLabel>> read = read_genki_labels((dir / "labels.txt").string());
  if (!read) return read.error();
  // Signs as `train pose` reads them off the data (docs/pose.md): GENKI's
  // yaw is positive toward the image's right, so it is negated.
  std::vector<HeadPose> labels;
  for (const GenkiLabel& l : read.value())
    labels.push_back({-l.yaw_rad * kDegPerRad, l.pitch_rad * kDegPerRad, l.roll_rad * kDegPerRad});
  Result<std::set<std::string>> carryovers =
      read_genki_carryovers((dir / "carryover_duplicates.txt").string());
  if (!carryovers) return carryovers.error();
  const std::set<std::string>& dropped = carryovers.value();
  std::map<std::string, int> first_with_bytes;
  std::vector<GenkiFace> faces;
  for (int i = 1; i <= static_cast<int>(labels.size()); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "file%04d.jpg", i);
    if (dropped.count(name) != 0) continue;
    const std::string path = (dir / name).string();
    const std::string bytes = read_file_bytes(path);
    if (bytes.empty()) continue;
    const int group = first_with_bytes.emplace(bytes, i).first->second;
    const cv::Mat gray = cv::imdecode(
        cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data())),
        cv::IMREAD_GRAYSCALE);
    if (gray.empty()) return Error{path + ": cannot decode image"};
    cv::Mat work;
    cv::resize(gray, work, cv::Size(work_size_px, work_size_px), 0, 0, cv::INTER_CUBIC);
    const std::vector<Face> found = tracker.find_faces(work, StillFraming::kGenkiCrop);
    if (found.empty()) continue;
    faces.push_back({i, found.front().landmarks, labels[static_cast<size_t>(i - 1)],
                     group % held_out_every == 0});
  }
  if (faces.size() < 100)
    return Error{genki_dir + ": only " + std::to_string(faces.size()) + " usable pictures"};
  return faces;
}

}  // namespace toonface::tracker
