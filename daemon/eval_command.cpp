// The tracker's measures (issue 3), each printed beside its baseline measured
// in the same run, and the trainers of the tracker's models.
#include "daemon/eval_command.hpp"

#include <sched.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "common/stats.hpp"
#include "daemon/assemble.hpp"
#include "daemon/clip_frames.hpp"
#include "daemon/commands.hpp"
#include "daemon/config.hpp"
#include "daemon/logging.hpp"
#include "daemon/pose_sources.hpp"
#include "daemon/signals.hpp"
#include "tracker/detector.hpp"
#include "tracker/face_tracker.hpp"
#include "tracker/genki.hpp"
#include "tracker/landmark_fitter.hpp"
#include "tracker/pnp_pose.hpp"
#include "tracker/pose_model.hpp"
#include "tracker/pose_reference.hpp"
#include "tracker/pose_training.hpp"
#include "tracker/shape_model.hpp"
#include "tracker/still_detector.hpp"
#include "tracker/still_finder.hpp"
#include "tracker/tight_crops.hpp"
#include "tracker/track_measures.hpp"

namespace toonface::daemon {
namespace {

namespace fs = std::filesystem;
using tracker::Face;
using tracker::FaceState;
using tracker::Landmarks;

void fail(const std::string& message) {
  print_error(message);
}

double mean(const std::vector<double>& v) {
  return v.empty() ? NAN : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
}

cv::Point2f centroid(const Landmarks& l) {
  cv::Point2f s(0, 0);
  for (const auto& p : l.points_px) s += p;
  return s / static_cast<float>(tracker::kLandmarkCount);
}
cv::Rect2d bounds(const Landmarks& l) {
  float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
  for (const auto& p : l.points_px) {
    x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
  }
  return {x0, y0, x1 - x0, y1 - y0};
}
double nme(const Landmarks& fit, const Landmarks& truth) {
  double e = 0;
  for (int i = 0; i < tracker::kLandmarkCount; ++i)
    e += cv::norm(fit.points_px[i] - truth.points_px[i]);
  return e / tracker::kLandmarkCount / cv::norm(truth.points_px[36] - truth.points_px[45]);
}
// The NME left after the similarity (shift, turn, scale) that best takes the
// fit onto the truth: the fit's shape error alone, a lower bound for any
// change that only places the fit better (boxes, detector choice, re-fitting).
// The mean point distance is convex in the similarity's four numbers, so
// reweighted least squares (weights 1 / distance) reaches its minimum.
double nme_after_best_similarity(const Landmarks& fit, const Landmarks& truth) {
  std::array<double, tracker::kLandmarkCount> w;
  w.fill(1.0);
  Landmarks moved = fit;
  for (int round = 0; round < 50; ++round) {
    cv::Point2d cf(0, 0), ct(0, 0);
    double sum_w = 0;
    for (int i = 0; i < tracker::kLandmarkCount; ++i) {
      cf += w[i] * cv::Point2d(fit.points_px[i]), ct += w[i] * cv::Point2d(truth.points_px[i]);
      sum_w += w[i];
    }
    cf /= sum_w, ct /= sum_w;
    double a = 0, b = 0, norm2 = 0;  // a + ib = sum w conj(f) t / sum w |f|^2
    for (int i = 0; i < tracker::kLandmarkCount; ++i) {
      const cv::Point2d f = cv::Point2d(fit.points_px[i]) - cf,
                        t = cv::Point2d(truth.points_px[i]) - ct;
      a += w[i] * (f.x * t.x + f.y * t.y);
      b += w[i] * (f.x * t.y - f.y * t.x);
      norm2 += w[i] * f.dot(f);
    }
    a /= norm2, b /= norm2;
    for (int i = 0; i < tracker::kLandmarkCount; ++i) {
      const cv::Point2d f = cv::Point2d(fit.points_px[i]) - cf;
      moved.points_px[i] = cv::Point2f(cv::Point2d(a * f.x - b * f.y, b * f.x + a * f.y) + ct);
      w[i] = 1.0 / std::max(1e-3, cv::norm(moved.points_px[i] - truth.points_px[i]));
    }
  }
  return nme(moved, truth);
}
// The returned face that is the annotated one: its centroid within 20% of
// the annotation's larger side of the annotation's centroid.
const Landmarks* matching(const std::vector<Landmarks>& found, const Landmarks& truth) {
  const Landmarks* best = nullptr;
  const cv::Rect2d b = bounds(truth);
  double best_d = 0.2 * std::max(b.width, b.height);
  for (const Landmarks& f : found) {
    const double d = cv::norm(centroid(f) - centroid(truth));
    if (d < best_d) best_d = d, best = &f;
  }
  return best;
}

// The tracker settings under test: the defaults, or --config's [tracker].
TrackerConfig g_tracker_config = default_config().tracker;

tracker::TrackerSettings default_settings() {
  return tracker_settings(g_tracker_config);
}

std::unique_ptr<tracker::FaceTracker> make(const tracker::TrackerSettings& s) {
  auto t = tracker::FaceTracker::create(s);
  if (!t.ok()) {
    fail(t.error().message);
    return nullptr;
  }
  return std::move(t).value();
}

std::vector<FaceState> track_all(tracker::FaceTracker& t, const ClipFrames& frames) {
  std::vector<FaceState> out;
  for (size_t i = 0; i < frames.gray.size(); ++i)
    out.push_back(t.track(frames.gray[i], frames.time_us[i], i));
  return out;
}

// The naive loop at the tracker's old fixed detection scale.
constexpr double kNaiveScale = 0.5;

// The naive loop: detect (frame at kNaiveScale) and predict on
// every frame, nothing carried over. scale 1: dlib's own webcam example
// (webcam_face_pose_ex: the HOG detector on the full frame, then the
// predictor).
struct Naive {
  tracker::FaceDetector detector;
  tracker::LandmarkFitter fitter;
  double scale;
  std::optional<Landmarks> run(const cv::Mat& gray) {
    // The tracker's own rule: never below 320 px wide (dlib's 80 px window
    // would miss the faces of a 320x240 clip at half size).
    const double scale = std::max(this->scale, std::min(1.0, 320.0 / gray.cols));
    cv::Mat small = gray;
    if (scale < 1.0) cv::resize(gray, small, cv::Size(), scale, scale, cv::INTER_AREA);
    const auto boxes = detector.detect(small, 0);
    if (boxes.empty()) return std::nullopt;
    const cv::Rect& b = boxes.front();
    const double s = 1.0 / scale;
    return fitter.fit(gray,
                      cv::Rect(static_cast<int>(b.x * s), static_cast<int>(b.y * s),
                               static_cast<int>(b.width * s), static_cast<int>(b.height * s)));
  }
};
std::optional<Naive> make_naive() {
  auto fitter = tracker::LandmarkFitter::load(default_settings().shape_model_path);
  if (!fitter.ok()) {
    fail(fitter.error().message);
    return std::nullopt;
  }
  return Naive{tracker::FaceDetector(), std::move(fitter).value(), kNaiveScale};
}

struct Annotated {
  std::string name;
  cv::Mat gray;
  Landmarks truth;
};
std::vector<Annotated> read_annotated(const fs::path& dir, int every) {
  std::vector<fs::path> pts;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".pts") pts.push_back(e.path());
  std::sort(pts.begin(), pts.end());
  std::vector<Annotated> out;
  for (size_t i = 0; i < pts.size(); i += static_cast<size_t>(every)) {
    auto truth = tracker::read_pts(pts[i].string());
    if (!truth.ok()) continue;
    for (const char* ext : {".jpg", ".png", ".ppm"}) {
      fs::path image = pts[i];
      image.replace_extension(ext);
      if (!fs::exists(image)) continue;
      out.push_back(
          {pts[i].stem().string(), cv::imread(image.string(), cv::IMREAD_GRAYSCALE), *truth});
      break;
    }
  }
  return out;
}

// Measures 1 (coverage) and 2 (NME), each printed only when asked for.
void still_measures(const std::string& root, int every, const std::string& per_face_path,
                    bool coverage, bool accuracy) {
  auto naive = make_naive();
  auto ours = make(default_settings());
  if (!naive || !ours) return;
  std::ofstream per_face;
  std::optional<PartialOutput> unfinished;  // removed should a signal end eval meanwhile
  if (!per_face_path.empty()) {
    per_face.open(per_face_path);
    if (!per_face) {
      fail(per_face_path + ": cannot write the per-face CSV");
      return;
    }
    unfinished.emplace(per_face_path);
    per_face << "set,face,nme_ours,nme_baseline,nme_ours_shape\n";
  }
  const auto cell = [](const Landmarks* m, const Landmarks& truth) {
    return m ? std::to_string(nme(*m, truth)) : std::string();
  };
  for (const char* set : {"afw", "menpo"}) {
    const auto images = read_annotated(fs::path(root) / "landmarks" / set, every);
    int found_base = 0, found_ours = 0;
    std::vector<double> nme_base, nme_ours, nme_ours_on_base, nme_ours_shape;
    for (const Annotated& a : images) {
      // Plain dlib: HOG upsampled once (as the baseline), predictor.
      std::vector<Landmarks> base;
      for (const cv::Rect& b : naive->detector.detect(a.gray, 1))
        base.push_back(naive->fitter.fit(a.gray, b));
      const Landmarks* mb = matching(base, a.truth);
      std::vector<Landmarks> mine;
      for (const Face& f : ours->find_faces(a.gray, tracker::StillFraming::kFindFaces))
        mine.push_back(f.landmarks);
      const Landmarks* mo = matching(mine, a.truth);
      if (mb) ++found_base, nme_base.push_back(nme(*mb, a.truth));
      if (mo) {
        ++found_ours;
        nme_ours.push_back(nme(*mo, a.truth));
        nme_ours_shape.push_back(nme_after_best_similarity(*mo, a.truth));
      }
      if (mb && mo) nme_ours_on_base.push_back(nme(*mo, a.truth));
      if (per_face)
        per_face << set << ',' << a.name << ',' << cell(mo, a.truth) << ',' << cell(mb, a.truth)
                 << ',' << (mo ? std::to_string(nme_after_best_similarity(*mo, a.truth)) : "")
                 << '\n';
    }
    const double n = static_cast<double>(images.size());
    if (coverage)
      std::printf(
          "[1] coverage %-5s: ours %d/%zu (%.1f%%)  | baseline plain dlib %d/%zu (%.1f%%)  goal >= "
          "95%%\n",
          set, found_ours, images.size(), 100 * found_ours / n, found_base, images.size(),
          100 * found_base / n);
    if (accuracy)
      std::printf(
          "[2] NME %-5s: ours %.2f%% mean (median %.2f%%) on %d found; on the baseline's %zu faces "
          "%.2f%%"
          "  | baseline %.2f%% mean (median %.2f%%)  goal <= 2.5%%\n",
          set, 100 * mean(nme_ours), 100 * median(nme_ours), found_ours, nme_ours_on_base.size(),
          100 * mean(nme_ours_on_base), 100 * mean(nme_base), 100 * median(nme_base));
    if (accuracy)
      std::printf(
          "[2] NME %-5s: ours after the similarity that best fits it to the truth (shape error "
          "alone) %.2f%%\n",
          set, 100 * mean(nme_ours_shape));
    std::fflush(stdout);
  }
}

// Measure 11: tight crops (issue 14). Each AFW and Menpo face cut to a
// square of `margin` x its annotation's larger side, shrunk to 64 px and
// enlarged to 256 px, fitted as the face (kCropIsTheFace: the box searched)
// and by the detectors where they find it; the baseline is what
// --assume-face did before, GENKI's fixed framing (kGenkiCrop).
void tight_crop_measure(const std::string& root, int every) {
  auto ours = make(default_settings());
  if (!ours) return;
  std::vector<Annotated> images;
  for (const char* set : {"afw", "menpo"}) {
    auto more = read_annotated(fs::path(root) / "landmarks" / set, every);
    images.insert(images.end(), more.begin(), more.end());
  }
  const auto share_over = [](const std::vector<double>& v, double limit) {
    return 100.0 * std::count_if(v.begin(), v.end(), [&](double x) { return x > limit; }) /
           std::max<size_t>(1, v.size());
  };
  for (double margin : {1.0, 1.2, 1.4}) {
    std::vector<double> fixed, searched, detected, searched_on_detected, fixed_on_detected;
    for (const Annotated& a : images) {
      const tracker::TightCrop crop = tracker::make_tight_crop(a.gray, a.truth, margin);
      using tracker::StillFraming;
      fixed.push_back(
          nme(ours->find_faces(crop.gray, StillFraming::kGenkiCrop).front().landmarks, crop.truth));
      searched.push_back(nme(
          ours->find_faces(crop.gray, StillFraming::kCropIsTheFace).front().landmarks, crop.truth));
      std::vector<Landmarks> found;
      for (const Face& f : ours->find_faces(crop.gray, StillFraming::kFindFaces))
        found.push_back(f.landmarks);
      if (const Landmarks* m = matching(found, crop.truth)) {
        detected.push_back(nme(*m, crop.truth));
        searched_on_detected.push_back(searched.back());
        fixed_on_detected.push_back(fixed.back());
      }
    }
    std::printf(
        "[11] tight crops, margin %.1f (%zu AFW+Menpo faces, 64 px enlarged to 256 px), NME "
        "mean (median, share > 10%%): as the face, box searched %.2f%% (%.2f%%, %.1f%%) | "
        "baseline GENKI's framing %.2f%% (%.2f%%, %.1f%%); on the %zu the detectors find: "
        "searched %.2f%%, GENKI's framing %.2f%%, detector's box %.2f%%\n",
        margin, images.size(), 100 * mean(searched), 100 * median(searched),
        share_over(searched, 0.1), 100 * mean(fixed), 100 * median(fixed), share_over(fixed, 0.1),
        detected.size(), 100 * mean(searched_on_detected), 100 * mean(fixed_on_detected),
        100 * mean(detected));
    std::fflush(stdout);
  }
}

std::vector<std::optional<Landmarks>> shapes_of(const std::vector<FaceState>& states) {
  std::vector<std::optional<Landmarks>> out;
  for (const auto& s : states)
    out.push_back(s.tracked ? std::optional(s.face.landmarks) : std::nullopt);
  return out;
}

void stability_measure(const std::string& root) {
  const std::string clip = root + "/video/webcam/default.wmv";
  auto frames = read_clip(clip);
  if (!frames.ok()) return fail(frames.error().message);
  auto naive = make_naive();
  auto ours = make(default_settings());
  if (!naive || !ours) return;
  std::vector<std::optional<Landmarks>> raw;
  for (const cv::Mat& g : frames->gray) raw.push_back(naive->run(g));
  const auto tracked = shapes_of(track_all(*ours, *frames));
  tracker::TrackerSettings unsmoothed = default_settings();
  unsmoothed.rigid_filter.min_cutoff_hz = 0;
  auto plain = make(unsmoothed);
  const auto unfiltered = shapes_of(track_all(*plain, *frames));
  const auto found = tracker::still_frames(root + "/video/webcam/clm_reference/default_pose.txt",
                                           frames->gray.size());
  if (!found) return fail(found.error().message);
  const std::vector<bool>& still = found.value();
  const long n_still = std::count(still.begin(), still.end(), true);
  const double j_raw = tracker::still_face_jitter(raw, still),
               j_ours = tracker::still_face_jitter(tracked, still),
               j_unf = tracker::still_face_jitter(unfiltered, still);
  std::printf(
      "[3] stability default.wmv (%ld still frames): ours %.4f  (tracking without the filter %.4f)"
      "  | baseline raw per-frame dlib %.4f  -> ratio %.2f, goal <= 0.5\n",
      n_still, j_ours, j_unf, j_raw, j_ours / j_raw);
  std::fflush(stdout);
}

void lag_measure(const std::string& root) {
  auto frames = read_clip(root + "/video/webcam/video14.wmv");
  if (!frames.ok()) return fail(frames.error().message);
  tracker::TrackerSettings unsmoothed = default_settings();
  unsmoothed.rigid_filter.min_cutoff_hz = 0;
  auto raw_t = make(unsmoothed);
  auto ours = make(default_settings());
  if (!raw_t || !ours) return;
  std::vector<double> raw, smooth;
  for (const auto& s : track_all(*raw_t, *frames))
    raw.push_back(s.tracked ? s.face.pose.yaw_deg : NAN);
  for (const auto& s : track_all(*ours, *frames))
    smooth.push_back(s.tracked ? s.face.pose.yaw_deg : NAN);
  // How each yaw track follows the CLM reference's Ry (another tracker, a
  // loose reference): Pearson r over frames where both exist.
  {
    std::vector<double> ref;
    std::ifstream in(root + "/video/webcam/clm_reference/video14_pose.txt");
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream f(line);
      double a, b, c, tx, ty, tz, rx, ry;
      if (f >> a >> b >> c >> tx >> ty >> tz >> rx >> ry) ref.push_back(ry * 180 / M_PI);
    }
    auto naive = make_naive();
    tracker::PoseMapping mapping;
    if (auto m = tracker::load_pose_model(default_settings().pose_model_path); m.ok())
      mapping = m->mapping;
    std::vector<double> nv;
    for (const cv::Mat& g : frames->gray) {
      auto l = naive->run(g);
      nv.push_back(l ? tracker::estimate_pose(*l, mapping).yaw_deg : NAN);
    }
    // Where CLM trusts its own fit: success 1 in video14_fp.txt, one frame
    // clear of each failure (the flag lags a frame), as docs/pose.md and the
    // tests compare.
    std::vector<bool> trusted(ref.size(), true);
    {
      std::ifstream fp(root + "/video/webcam/clm_reference/video14_fp.txt");
      for (std::string l; std::getline(fp, l);) {
        std::istringstream f(l);
        long frame = 0, success = 1;  // frames count from 1
        if (!(f >> frame >> success) || success != 0) continue;
        for (long k = frame - 2; k <= frame; ++k)
          if (k >= 0 && k < static_cast<long>(trusted.size())) trusted[k] = false;
      }
    }
    auto r_with = [&](const std::vector<double>& v, bool trusted_only, size_t* count) {
      std::vector<double> a, b;
      for (size_t i = 0; i < v.size() && i < ref.size(); ++i)
        if (!std::isnan(v[i]) && (trusted[i] || !trusted_only))
          a.push_back(v[i]), b.push_back(ref[i]);
      if (count != nullptr) *count = a.size();
      const double ma = mean(a), mb = mean(b);
      double sab = 0, saa = 0, sbb = 0;
      for (size_t i = 0; i < a.size(); ++i)
        sab += (a[i] - ma) * (b[i] - mb), saa += (a[i] - ma) * (a[i] - ma),
            sbb += (b[i] - mb) * (b[i] - mb);
      return sab / std::sqrt(saa * sbb);
    };
    size_t n_trusted = 0, n_all = 0;
    const double r_trusted = r_with(smooth, true, &n_trusted);
    const double r_all = r_with(smooth, false, &n_all);
    std::printf(
        "[4] yaw vs CLM Ry on video14, Pearson r (smoothed, unsmoothed | naive loop): %.3f, %.3f"
        " | %.3f over the %zu tracked frames where CLM's success flag holds (one frame clear of"
        " its failures); %.3f, %.3f | %.3f over all %zu tracked frames\n",
        r_trusted, r_with(raw, true, nullptr), r_with(nv, true, nullptr), n_trusted, r_all,
        r_with(raw, false, nullptr), r_with(nv, false, nullptr), n_all);
  }
  const int d = tracker::trailing_frames(raw, smooth);
  std::printf(
      "[4] lag video14 yaw: smoothed trails the unsmoothed track by %d frame(s)  | baseline 0 (no "
      "filter)  goal <= 1\n",
      d);
  std::fflush(stdout);
}

void pose_measure(const std::string& root) {
  auto t = make(default_settings());
  if (!t) return;
  auto loaded = tracker::load_genki_faces(root + "/smile/genki4k", *t);
  if (!loaded.ok()) return fail(loaded.error().message);
  auto pose_model = tracker::load_pose_model(default_settings().pose_model_path);
  auto face3d = tracker::load_face_model_3d(default_settings().face3d_path);
  if (!pose_model.ok()) return fail(pose_model.error().message);
  if (!face3d.ok()) return fail(face3d.error().message);
  std::vector<double> g[3], p[3], z[3];
  int n = 0;
  for (const auto& f : *loaded) {
    if (!f.held_out || std::abs(f.label.yaw_deg) > 45) continue;
    ++n;
    const auto geo = tracker::estimate_pose(f.landmarks, pose_model->mapping);
    const auto pnp =
        tracker::estimate_pose_pnp(*face3d, f.landmarks, cv::Size(256, 256), 4.0 * 256);
    const double L[3] = {f.label.yaw_deg, f.label.pitch_deg, f.label.roll_deg};
    const double G[3] = {geo.yaw_deg, geo.pitch_deg, geo.roll_deg};
    const double P[3] = {pnp.yaw_deg, pnp.pitch_deg, pnp.roll_deg};
    for (int k = 0; k < 3; ++k) {
      g[k].push_back(std::abs(G[k] - L[k]));
      p[k].push_back(std::abs(P[k] - L[k]));
      z[k].push_back(L[k]);
    }
  }
  std::vector<double> zero[3];
  for (int k = 0; k < 3; ++k) {
    const double m = mean(z[k]);
    for (double v : z[k]) zero[k].push_back(std::abs(v - m));
  }
  std::printf(
      "[5] pose MAE GENKI held-out (%d faces, |yaw| <= 45): geometric yaw %.2f pitch %.2f roll "
      "%.2f deg;"
      " PnP yaw %.2f pitch %.2f roll %.2f deg  | baseline predicting the mean %.2f %.2f %.2f  goal "
      "<= 5, 5, 3\n",
      n, mean(g[0]), mean(g[1]), mean(g[2]), mean(p[0]), mean(p[1]), mean(p[2]), mean(zero[0]),
      mean(zero[1]), mean(zero[2]));
  std::fflush(stdout);
}

// CLM's share of frames with success = 1, when an _fp.txt exists.
std::optional<double> clm_success(const fs::path& fp) {
  std::ifstream in(fp);
  if (!in) return std::nullopt;
  std::string line;
  int n = 0, ok = 0;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    int frame = 0, success = 0;
    if (f >> frame >> success) ++n, ok += success;
  }
  return n ? std::optional(static_cast<double>(ok) / n) : std::nullopt;
}

// Issue 14: every shared clip and the small-face clips made from video14,
// against plain dlib's per-frame detection (its HOG on the whole frame
// upsampled once, as dlib's own examples run it).
void coverage_measure(const std::string& root) {
  std::vector<fs::path> clips;
  for (const char* dir : {"video/webcam", "video/ytf"}) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(fs::path(root) / dir, ec))
      if (e.is_regular_file() && (e.path().extension() == ".wmv" || e.path().extension() == ".avi"))
        clips.push_back(e.path());
  }
  std::sort(clips.begin(), clips.end());
  tracker::PlainDlib plain;
  long total = 0, total_ours = 0, total_plain = 0;
  int below = 0;
  auto score = [&](const std::string& name, const std::vector<cv::Mat>& gray,
                   const std::vector<std::int64_t>& time_us, const std::string& clm, bool made) {
    auto t = make(default_settings());
    if (!t) return;
    int ours = 0, base = 0;
    std::string missed;  // frames plain dlib finds a face on and we do not track
    for (size_t i = 0; i < gray.size(); ++i) {
      const bool tracked = t->track(gray[i], time_us[i], i).tracked;
      const bool found = plain.finds_face(gray[i]);
      ours += tracked, base += found;
      if (found && !tracked && missed.size() < 40) missed += " " + std::to_string(i);
    }
    const size_t n = gray.size();
    total += static_cast<long>(n), total_ours += ours, total_plain += base;
    const bool ok = ours >= base && (!made || ours >= 0.95 * static_cast<double>(n));
    below += !ok;
    std::printf("[6] coverage %-44s ours %5.1f%%  | plain dlib %5.1f%%  CLM success %-6s %s%s%s\n",
                name.c_str(), 100.0 * ours / n, 100.0 * base / n, clm.c_str(),
                ok ? "ok" : (made ? "below goal (>= plain dlib, >= 95%)" : "below plain dlib"),
                missed.empty() ? "" : "; frames plain dlib finds and we miss:", missed.c_str());
    std::fflush(stdout);
  };
  for (const fs::path& clip : clips) {
    auto frames = read_clip(clip.string());
    if (!frames.ok()) {
      fail(frames.error().message);
      continue;
    }
    const auto clm =
        clm_success(clip.parent_path() / "clm_reference" / (clip.stem().string() + "_fp.txt"));
    score(clip.filename().string(), frames->gray, frames->time_us,
          clm ? (std::to_string(100 * *clm).substr(0, 5) + "%") : "n/a", false);
    if (clip.filename() == "video14.wmv") {
      for (const tracker::MadeClip& made : tracker::small_face_clips(frames->gray))
        score("video14 at " + made.name, made.gray, frames->time_us, "n/a", true);
    }
  }
  std::printf(
      "[6] coverage all %ld frames: ours %.1f%%  | plain dlib %.1f%%; %d clip(s) below "
      "the goal (>= plain dlib on every clip, >= 95%% on the made ones)\n",
      total, 100.0 * total_ours / total, 100.0 * total_plain / total, below);
  std::fflush(stdout);
}

// Issue 14: how long a live tracker takes to find a face that is there from
// the first frame (frames paced like a camera, the detector in its worker),
// on each small-face clip made from video14.
void first_track_measure(const std::string& root) {
  auto frames = read_clip(root + "/video/webcam/video14.wmv");
  if (!frames.ok()) return fail(frames.error().message);
  tracker::TrackerSettings live = default_settings();
  live.deterministic_acquisition = false;
  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::microseconds(static_cast<long>(1e6 / frames->fps));
  for (const tracker::MadeClip& made : tracker::small_face_clips(frames->gray)) {
    std::vector<double> after_ms;
    for (int run = 0; run < 3; ++run) {
      auto t = make(live);
      if (!t) return;
      const auto start = Clock::now();
      auto next = start;
      std::optional<double> found_ms;
      for (size_t i = 0; i < made.gray.size() && !found_ms; ++i) {
        std::this_thread::sleep_until(next);
        next += period;
        if (t->track(made.gray[i], frames->time_us[i], i).tracked)
          found_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
      }
      after_ms.push_back(found_ms.value_or(-1));
    }
    std::printf(
        "[9] first tracked frame, live, video14 at %-24s %.0f ms after the first frame "
        "(3 runs: %.0f, %.0f, %.0f)  goal <= 500 ms on 1920x1080\n",
        made.name.c_str(), median(after_ms), after_ms[0], after_ms[1], after_ms[2]);
    std::fflush(stdout);
  }
}

}  // namespace

// 1 s of black frames replaces frames [cut, cut + fps) of video14.
struct LossRecovery {
  int lost_after = -1;   // frames from the cut to the first tracked:false
  int found_after = -1;  // frames from the face's return to tracked again
  double fps = 0;
};

namespace {

LossRecovery loss_recovery(const std::string& root, tracker::FaceTracker& t) {
  LossRecovery r;
  auto frames = read_clip(root + "/video/webcam/video14.wmv");
  if (!frames.ok()) {
    fail(frames.error().message);
    return r;
  }
  r.fps = frames->fps;
  const int cut = 80, black = static_cast<int>(std::lround(frames->fps));
  for (int i = cut; i < cut + black && i < static_cast<int>(frames->gray.size()); ++i)
    frames->gray[i] = cv::Mat::zeros(frames->gray[i].size(), CV_8UC1);
  const auto states = track_all(t, *frames);
  for (int i = cut; i < static_cast<int>(states.size()); ++i)
    if (!states[i].tracked) {
      r.lost_after = i - cut;
      break;
    }
  for (int i = cut + black; i < static_cast<int>(states.size()); ++i)
    if (states[i].tracked) {
      r.found_after = i - (cut + black);
      break;
    }
  return r;
}

void loss_measure(const std::string& root) {
  auto t = make(default_settings());
  if (!t) return;
  const LossRecovery r = loss_recovery(root, *t);
  auto naive = make_naive();
  std::printf(
      "[7] loss/recovery video14 + 1 s black at frame 80: tracked:false %d frame(s) after the cut,"
      " tracked again %d frame(s) (%.2f s) after the face returns  | baseline naive loop 0 and 0"
      " (detects every frame)  goal <= 2 frames, <= 0.5 s\n",
      r.lost_after, r.found_after, r.found_after / r.fps);
  std::fflush(stdout);
}

void speed_measure(const std::string& root) {
  auto frames = read_clip(root + "/video/webcam/video14.wmv");
  if (!frames.ok()) return fail(frames.error().message);
  cpu_set_t previous, one;
  sched_getaffinity(0, sizeof previous, &previous);
  CPU_ZERO(&one);
  CPU_SET(0, &one);
  sched_setaffinity(0, sizeof one, &one);
  auto naive = make_naive();
  tracker::TrackerSettings live = default_settings();
  live.deterministic_acquisition = false;
  auto t = make(live);
  if (!naive || !t) return;
  using Clock = std::chrono::steady_clock;
  // Every loop is paced like the camera (a frame every 1/fps s), so each
  // meets the caches as it would live, and the worker gets its time.
  const auto period = std::chrono::microseconds(static_cast<long>(1e6 / frames->fps));
  auto paced = [&](auto&& step) {
    std::vector<double> ms;
    auto next = Clock::now();
    for (size_t i = 0; i < frames->gray.size(); ++i) {
      std::this_thread::sleep_until(next);
      next += period;
      const auto start = Clock::now();
      step(i);
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    }
    return ms;
  };
  const std::vector<double> base = paced([&](size_t i) { (void)naive->run(frames->gray[i]); });
  Naive full{tracker::FaceDetector(), std::move(naive->fitter), 1.0};
  const std::vector<double> example = paced([&](size_t i) { (void)full.run(frames->gray[i]); });
  int tracked = 0;
  std::vector<double> fit_ms, flow_ms, estimate_ms;
  // Every 40th frame is black for 5 frames so re-acquisition is included.
  const std::vector<double> ours = paced([&](size_t i) {
    const cv::Mat g =
        (i % 40 >= 35) ? cv::Mat::zeros(frames->gray[i].size(), CV_8UC1) : frames->gray[i];
    tracked += t->track(g, frames->time_us[i], i).tracked;
    const tracker::TrackTiming timing = t->last_timing();
    if (timing.flow_ms > 0) {
      fit_ms.push_back(timing.landmarks_ms);
      flow_ms.push_back(timing.flow_ms);
      estimate_ms.push_back(timing.estimate_ms);
    }
  });
  sched_setaffinity(0, sizeof previous, &previous);
  std::printf(
      "[8] speed video14 on one core: ours median %.2f ms, p99 %.2f ms (tracked %d/%zu, with "
      "5-frame black gaps every 40 frames)\n"
      "[8]   | naive loop at detect scale %.2f: median %.2f ms, p99 %.2f ms -> %.1fx\n"
      "[8]   | dlib's webcam example loop (full frame): median %.2f ms, p99 %.2f ms -> %.1fx"
      "  goal >= 10x, p99 < 33 ms\n",
      median(ours), percentile(ours, 0.99), tracked, frames->gray.size(), kNaiveScale, median(base),
      percentile(base, 0.99), median(base) / median(ours), median(example),
      percentile(example, 0.99), median(example) / median(ours));
  std::printf("[8] tracked frames' stages (median ms): fit %.2f, flow %.2f, pose+expression %.2f\n",
              median(fit_ms), median(flow_ms), median(estimate_ms));
  std::fflush(stdout);
}

// Issue 14: every pose estimator against every pose source, MAE and slope
// per axis. A fitted estimator never scores a frame it was fitted on: GENKI
// is split as in `train pose`, and each clip is scored by a fit without it.
struct PoseEstimatorUnderTest {
  std::string name;
  // The estimator fitted on `train` (never the frames it will score).
  std::function<std::function<tracker::HeadPose(const tracker::PoseSample&)>(
      const std::vector<tracker::PoseSample>& train)>
      fit;
};

void pose_range_measure(const std::string& root, const std::string& samples_path) {
  // Landmarks only: every estimator is fitted here, on the frames it does not score.
  tracker::TrackerSettings settings = default_settings();
  settings.pose_model_path.clear();
  auto genki = genki_pose_samples(root + "/smile/genki4k", settings);
  if (!genki) return fail(genki.error().message);
  auto clips = clm_pose_samples(root + "/video", settings);
  if (!clips) return fail(clips.error().message);
  std::vector<tracker::PoseSample> all = *genki;
  all.insert(all.end(), clips->begin(), clips->end());
  auto face3d = tracker::load_face_model_3d(settings.face3d_path);
  if (!face3d) return fail(face3d.error().message);
  using Estimate = std::function<tracker::HeadPose(const tracker::PoseSample&)>;
  using Train = std::vector<tracker::PoseSample>;
  std::vector<PoseEstimatorUnderTest> estimators;
  estimators.push_back({"geometric quadratic, v1", [](const Train& train) -> Estimate {
                          Train genki_only;
                          for (const auto& s : train)
                            if (s.source == "genki") genki_only.push_back(s);
                          const auto m = tracker::fit_quadratic_pose_mapping(genki_only);
                          return [m](const tracker::PoseSample& s) {
                            return tracker::estimate_pose(s.landmarks, m);
                          };
                        }});
  estimators.push_back(
      {"PnP camera-relative (before)", [&](const Train&) -> Estimate {
         const tracker::FaceModel3d model = *face3d;
         return [model](const tracker::PoseSample& s) {
           // The line of sight put back in: what PnP reported before.
           cv::Point2d c(0, 0);
           for (const auto& p : s.landmarks.points_px) c += cv::Point2d(p);
           const auto sight =
               tracker::line_of_sight(c / tracker::kLandmarkCount, s.image_size, s.focal_px);
           const auto view =
               tracker::estimate_pose_pnp(model, s.landmarks, s.image_size, s.focal_px);
           const auto back = tracker::view_relative_pose(tracker::HeadPose{}, sight);
           return tracker::pose_from_rotation(tracker::rotation_from_pose(back).t() *
                                              tracker::rotation_from_pose(view));
         };
       }});
  estimators.push_back({"geometric arctan, GENKI only", [](const Train& train) -> Estimate {
                          Train genki_only;
                          for (const auto& s : train)
                            if (s.source == "genki") genki_only.push_back(s);
                          const auto m = tracker::fit_pose_mapping(genki_only);
                          return [m](const tracker::PoseSample& s) {
                            return tracker::estimate_pose(s.landmarks, m);
                          };
                        }});
  estimators.push_back({"geometric arctan, all, v2", [](const Train& train) -> Estimate {
                          const auto m = tracker::fit_pose_mapping(train);
                          return [m](const tracker::PoseSample& s) {
                            return tracker::estimate_pose(s.landmarks, m);
                          };
                        }});
  estimators.push_back({"PnP view-relative (default)", [&](const Train&) -> Estimate {
                          const tracker::FaceModel3d model = *face3d;
                          return [model](const tracker::PoseSample& s) {
                            return tracker::estimate_pose_pnp(model, s.landmarks, s.image_size,
                                                              s.focal_px);
                          };
                        }});
  std::set<std::string> clip_names;
  for (const auto& s : *clips) clip_names.insert(s.clip);
  std::printf(
      "[10] pose range, view-relative (%zu GENKI crops, %zu CLM frames from %zu clips); MAE deg / "
      "slope of estimated on reference; goal slope 0.9-1.1, MAE <= 5 / 5 / 3 deg\n",
      genki->size(), clips->size(), clip_names.size());
  std::printf("  %-30s %-13s %5s  %12s  %12s  %12s  %-7s  %s\n", "estimator", "source", "n", "yaw",
              "pitch", "roll", "goal", "MAE w/o each clip's median offset");
  // estimates[e][i]: estimator e on sample i of `all` (nullopt: not scored).
  std::vector<std::vector<std::optional<tracker::HeadPose>>> estimates(estimators.size());
  Train train;
  for (const auto& s : all)
    if (!s.held_out) train.push_back(s);
  for (size_t e = 0; e < estimators.size(); ++e) {
    estimates[e].resize(all.size());
    // GENKI held out: one fit on GENKI's training split and every clip.
    const Estimate on_genki = estimators[e].fit(train);
    for (size_t i = 0; i < genki->size(); ++i)
      if (all[i].held_out) estimates[e][i] = on_genki(all[i]);
    // Each clip: a fit on GENKI's training split and the other clips.
    for (const std::string& clip : clip_names) {
      Train others;
      for (const auto& s : train)
        if (s.clip != clip) others.push_back(s);
      const Estimate f = estimators[e].fit(others);
      for (size_t i = genki->size(); i < all.size(); ++i)
        if (all[i].clip == clip) estimates[e][i] = f(all[i]);
    }
    for (const char* source : {"genki", "clm-webcam", "clm-ytf"}) {
      std::vector<tracker::HeadPose> est, ref;
      std::vector<double> axis_est[3], axis_ref[3];
      std::vector<std::string> clip_of;
      for (size_t i = 0; i < all.size(); ++i) {
        if (all[i].source != source || !estimates[e][i]) continue;
        est.push_back(*estimates[e][i]);
        ref.push_back(all[i].reference);
        clip_of.push_back(all[i].clip);
        const tracker::HeadPose& p = *estimates[e][i];
        const tracker::HeadPose& r = all[i].reference;
        axis_est[0].push_back(p.yaw_deg), axis_ref[0].push_back(r.yaw_deg);
        axis_est[1].push_back(p.pitch_deg), axis_ref[1].push_back(r.pitch_deg);
        axis_est[2].push_back(p.roll_deg), axis_ref[2].push_back(r.roll_deg);
      }
      const auto a = tracker::pose_agreement(est, ref);
      double offset_free[3];
      for (int k = 0; k < 3; ++k)
        offset_free[k] = tracker::mae_without_group_offsets_deg(axis_est[k], axis_ref[k], clip_of);
      std::printf(
          "  %-30s %-13s %5d  %5.2f / %4.2f  %5.2f / %4.2f  %5.2f / %4.2f  %-7s  %4.2f %4.2f "
          "%4.2f\n",
          estimators[e].name.c_str(), std::string(source) == "genki" ? "genki-heldout" : source,
          a.yaw.frames, a.yaw.mae_deg, a.yaw.slope, a.pitch.mae_deg, a.pitch.slope, a.roll.mae_deg,
          a.roll.slope, tracker::meets_pose_goal(a) ? "met" : "not met", offset_free[0],
          offset_free[1], offset_free[2]);
    }
  }
  if (!samples_path.empty()) {
    std::ofstream dump(samples_path);
    if (!dump) return fail(samples_path + ": cannot write");
    const PartialOutput unfinished(samples_path);  // should a signal end eval meanwhile
    dump << "source\tclip\tframe\theld_out\twidth\theight\tref_yaw\tref_pitch\tref_roll\tcam_"
            "yaw\tcam_pitch\tcam_roll";
    for (size_t e = 0; e < estimators.size(); ++e)
      dump << "\te" << e << "_yaw\te" << e << "_pitch\te" << e << "_roll";
    for (int k = 0; k < tracker::kLandmarkCount; ++k) dump << "\tx" << k << "\ty" << k;
    dump << "\n";
    for (size_t i = 0; i < all.size(); ++i) {
      const auto& s = all[i];
      dump << s.source << '\t' << s.clip << '\t' << s.frame << '\t' << s.held_out << '\t'
           << s.image_size.width << '\t' << s.image_size.height << '\t' << s.reference.yaw_deg
           << '\t' << s.reference.pitch_deg << '\t' << s.reference.roll_deg << '\t'
           << s.reference_camera.yaw_deg << '\t' << s.reference_camera.pitch_deg << '\t'
           << s.reference_camera.roll_deg;
      for (size_t e = 0; e < estimators.size(); ++e) {
        const auto& p = estimates[e][i];
        if (p)
          dump << '\t' << p->yaw_deg << '\t' << p->pitch_deg << '\t' << p->roll_deg;
        else
          dump << "\tnan\tnan\tnan";
      }
      for (const auto& pt : s.landmarks.points_px) dump << '\t' << pt.x << '\t' << pt.y;
      dump << '\n';
    }
  }
  std::fflush(stdout);
}

}  // namespace

int run_eval(const EvalArgs& args) {
  const std::string root = args.data_dir.empty() ? default_data_dir() : args.data_dir;
  if (root.empty()) {
    fail("eval: no data folder (give --data DIR or set TOONFACE_DATA)");
    return kExitUsage;
  }
  if (!fs::is_directory(root)) {
    fail(root + ": data folder not found (give --data or set TOONFACE_DATA)");
    return kExitFailure;
  }
  if (!args.config_path.empty()) {
    Result<LoadedConfig> loaded = load_config(args.config_path);
    if (!loaded) {
      fail(loaded.error().message);
      return kExitUsage;
    }
    g_tracker_config = loaded->config.tracker;
  }
  std::set<int> want(args.measures.begin(), args.measures.end());
  auto on = [&](int m) { return want.empty() || want.count(m) != 0; };
  std::printf("toonface eval on %s (each figure with its baseline from this run)\n", root.c_str());
  if (on(1) || on(2))
    still_measures(root, std::max(1, args.afw_every), args.per_face_path, on(1), on(2));
  if (on(3)) stability_measure(root);
  if (on(4)) lag_measure(root);
  if (on(5)) pose_measure(root);
  if (on(6)) coverage_measure(root);
  if (on(7)) loss_measure(root);
  if (on(8)) speed_measure(root);
  if (on(9)) first_track_measure(root);
  if (on(10)) pose_range_measure(root, args.pose_tsv_path);
  if (on(11)) tight_crop_measure(root, std::max(1, args.afw_every));
  return kExitOk;
}

int run_train_pdm(const TrainPdmArgs& args) {
  auto shapes = tracker::read_pts_folders(args.data_dirs);
  if (!shapes.ok()) {
    fail(shapes.error().message);
    return kExitFailure;
  }
  std::string description = "300-W annotations:";
  // Two appends, not `" " + name`: GCC 12 at -O3 takes the insert into that
  // temporary for an overlapping memcpy (a false -Wrestrict, GCC bug 105329).
  for (const auto& d : args.data_dirs)
    description.append(" ").append(fs::path(d).filename().string());
  description += " (" + std::to_string(shapes->size()) + " shapes, mirrored copies added)";
  auto model = tracker::train_pdm(*shapes, description);
  if (!model.ok()) {
    fail(model.error().message);
    return kExitFailure;
  }
  if (auto s = tracker::save_pdm(args.out_path, *model); !s.ok()) {
    fail(s.error().message);
    return kExitFailure;
  }
  double total = 0;
  for (double v : model->variances) total += v;
  std::fprintf(stderr,
               "train pdm: %zu shapes -> %zu modes (first: %.4f, %.4f, %.4f), residual p99 %.4f, "
               "mahalanobis^2 p99 %.1f -> %s\n",
               shapes->size(), model->modes.size(), model->variances[0], model->variances[1],
               model->variances[2], model->residual_rms_p99, model->mahalanobis2_p99,
               args.out_path.c_str());
  return kExitOk;
}

int run_train_boxes(const TrainBoxesArgs& args) {
  const auto images = read_annotated(args.data_dir, 1);
  if (images.empty()) {
    fail(args.data_dir + ": no annotated images");
    return kExitFailure;
  }
  auto still = tracker::StillDetector::create("");
  if (!still.ok()) {
    fail(still.error().message);
    return kExitFailure;
  }
  // Stage A: where dlib's HOG box sits relative to the annotated points.
  std::vector<double> cdx, cdy, ws;
  auto matches = [](const cv::Rect& box, const Landmarks& truth) {
    const cv::Point2f c = centroid(truth);
    const cv::Rect2d b = bounds(truth);
    return box.contains(cv::Point(c)) && box.width > 0.5 * b.width && box.width < 2.0 * b.width;
  };
  for (const auto& a : images) {
    for (const auto& cand : still->detect(a.gray, 0)) {
      if (!matches(cand.box_px, a.truth)) continue;
      const cv::Rect2d b = bounds(a.truth);
      const cv::Rect& box = cand.box_px;
      cdx.push_back((box.x + box.width / 2.0 - (b.x + b.width / 2)) / b.width);
      cdy.push_back((box.y + box.height / 2.0 - (b.y + b.height / 2)) / b.height);
      ws.push_back(box.width / b.width);
      break;
    }
  }
  const double mdx = median(cdx), mdy = median(cdy), mw = median(ws);
  std::fprintf(
      stderr,
      "train boxes: HOG box vs points on %zu faces: centre %+.3f %+.3f, side %.3f x bounds width\n",
      ws.size(), mdx, mdy, mw);
  // Stage B: each cascade's box -> the HOG-like box of the annotated points.
  tracker::BoxMappings out;
  for (int kind = 0; kind <= 1; ++kind) {
    std::vector<double> dx, dy, sc;
    for (const auto& a : images) {
      const cv::Rect2d b = bounds(a.truth);
      const double tcx = b.x + b.width / 2 + mdx * b.width,
                   tcy = b.y + b.height / 2 + mdy * b.height;
      const double tside = mw * b.width;
      for (int k : kind == 0 ? std::vector<int>{0} : std::vector<int>{1, 2}) {
        for (const cv::Rect& box : still->cascade_boxes(a.gray, k)) {
          if (!matches(box, a.truth)) continue;
          const double sign = k == 2 ? -1 : 1;  // mirrored: offsets point the other way
          dx.push_back(sign * (tcx - (box.x + box.width / 2.0)) / box.width);
          dy.push_back((tcy - (box.y + box.height / 2.0)) / box.width);
          sc.push_back(tside / box.width);
          break;
        }
      }
    }
    tracker::BoxMap m{median(dx), median(dy), median(sc), static_cast<int>(sc.size())};
    (kind == 0 ? out.frontal_cascade : out.profile_cascade) = m;
    std::fprintf(stderr, "train boxes: %s cascade on %zu faces: dx %+.3f dy %+.3f scale %.3f\n",
                 kind == 0 ? "frontal" : "profile", sc.size(), m.dx, m.dy, m.scale);
  }
  out.data_description =
      "medians over " + args.data_dir + " (" + std::to_string(images.size()) + " faces)";
  if (auto s = tracker::save_box_mappings(args.out_path, out); !s.ok()) {
    fail(s.error().message);
    return kExitFailure;
  }
  return kExitOk;
}

int run_train_face3d(const TrainFace3dArgs& args) {
  auto pdm = tracker::load_pdm(args.pdm_path);
  if (!pdm.ok()) {
    fail(pdm.error().message);
    return kExitFailure;
  }
  tracker::TrackerSettings settings = default_settings();
  settings.pdm_path = args.pdm_path;
  settings.face3d_path.clear();
  settings.box_mapping_path.clear();
  auto t = make(settings);
  if (!t) return kExitFailure;
  auto faces = tracker::load_genki_faces(args.data_dir, *t);
  if (!faces.ok()) {
    fail(faces.error().message);
    return kExitFailure;
  }
  // One number is fitted: the depth scale, on the training split only.
  double best_scale = 0, best_error = 1e9;
  for (double scale = 0.1; scale <= 2.0001; scale += 0.05) {
    const auto model = tracker::derive_face_model_3d(*pdm, scale);
    std::vector<double> e;
    for (const auto& f : *faces) {
      if (f.held_out) continue;
      const auto p = tracker::estimate_pose_pnp(model, f.landmarks, cv::Size(256, 256), 4.0 * 256);
      e.push_back(std::abs(p.yaw_deg - f.label.yaw_deg) +
                  std::abs(p.pitch_deg - f.label.pitch_deg));
    }
    const double err = mean(e);
    if (err < best_error) best_error = err, best_scale = scale;
  }
  auto model = tracker::derive_face_model_3d(*pdm, best_scale);
  model.data_description = "x, y: mean of " + args.pdm_path + "; z: its yaw mode (" +
                           std::to_string(model.yaw_mode) +
                           "), depth scale fitted on the GENKI-4K training split";
  std::fprintf(stderr,
               "train face3d: yaw mode %d, depth scale %.2f (train MAE yaw+pitch %.2f deg)\n",
               model.yaw_mode, best_scale, best_error);
  if (auto s = tracker::save_face_model_3d(args.out_path, model); !s.ok()) {
    fail(s.error().message);
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace toonface::daemon
