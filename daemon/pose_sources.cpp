#include "daemon/pose_sources.hpp"

#include <algorithm>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "daemon/clip_frames.hpp"
#include "tracker/genki.hpp"

namespace toonface::daemon {
namespace {

namespace fs = std::filesystem;

// GENKI's crops are cut from photos taken with ordinary lenses: relative to
// a 64 px face crop the focal length is several crop widths (the choice of
// `toonface eval -m 5`, kept so its PnP figures stay comparable).
constexpr double kGenkiFocalCropWidths = 4.0;
constexpr int kGenkiWorkPx = 256;

// multi_face_pose.txt follows a man in the background until frame 388
// (1-based); our tracker follows the largest face, the person in front.
int first_reference_frame(const std::string& stem) {
  return stem == "multi_face" ? 387 : 0;
}

}  // namespace

Result<std::vector<tracker::PoseSample>> genki_pose_samples(
    const std::string& genki_dir, const tracker::TrackerSettings& settings) {
  auto t = tracker::FaceTracker::create(settings);
  if (!t) return t.error();
  auto faces = tracker::load_genki_faces(genki_dir, **t, kGenkiWorkPx);
  if (!faces) return faces.error();
  std::vector<tracker::PoseSample> out;
  for (const auto& f : *faces) {
    tracker::PoseSample s;
    s.source = "genki";
    s.clip = "genki4k";
    s.frame = f.file_number;
    s.landmarks = f.landmarks;
    s.image_size = cv::Size(kGenkiWorkPx, kGenkiWorkPx);
    s.focal_px = kGenkiFocalCropWidths * kGenkiWorkPx;
    s.reference = f.label;
    s.reference_camera = f.label;
    s.held_out = f.held_out;
    out.push_back(s);
  }
  return out;
}

Result<std::vector<tracker::PoseSample>> clm_pose_samples(
    const std::string& video_dir, const tracker::TrackerSettings& settings) {
  std::vector<tracker::PoseSample> out;
  for (const auto& [folder, source] :
       {std::pair{"webcam", "clm-webcam"}, std::pair{"ytf", "clm-ytf"}}) {
    const fs::path dir = fs::path(video_dir) / folder;
    std::vector<fs::path> clips;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const auto ext = e.path().extension();
      if (e.is_regular_file() && (ext == ".wmv" || ext == ".avi")) clips.push_back(e.path());
    }
    if (ec || clips.empty()) return Error{dir.string() + ": no clips"};
    std::sort(clips.begin(), clips.end());
    for (const fs::path& clip : clips) {
      const std::string stem = clip.stem().string();
      const fs::path ref = dir / "clm_reference";
      const fs::path fp = ref / (stem + "_fp.txt");
      auto track = tracker::load_clm_track((ref / (stem + "_pose.txt")).string(),
                                           fs::exists(fp) ? fp.string() : std::string());
      if (!track) return track.error();
      auto frames = read_clip(clip.string());
      if (!frames) return frames.error();
      auto t = tracker::FaceTracker::create(settings);
      if (!t) return t.error();
      std::vector<std::optional<tracker::Landmarks>> ours;
      cv::Size size;
      for (std::size_t n = 0; n < frames->gray.size(); ++n) {
        size = frames->gray[n].size();
        const auto state = (*t)->track(frames->gray[n], frames->time_us[n], n);
        ours.push_back(state.tracked ? std::optional(state.face.landmarks) : std::nullopt);
      }
      const std::vector<bool> trusted =
          tracker::trusted_clm_frames(*track, ours, size, first_reference_frame(stem));
      for (size_t i = 0; i < trusted.size(); ++i) {
        if (!trusted[i]) continue;
        tracker::PoseSample s;
        s.source = source;
        s.clip = stem;
        s.frame = static_cast<int>(i);
        s.landmarks = *ours[i];
        s.image_size = size;
        s.focal_px = settings.focal_width_ratio * size.width;
        s.reference = (*track)[i].view_relative;
        s.reference_camera = (*track)[i].camera_relative;
        out.push_back(s);
      }
    }
  }
  return out;
}

}  // namespace toonface::daemon
