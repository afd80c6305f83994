#include "daemon/portrait_command.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "avatar/rig.hpp"
#include "avatar/sheet.hpp"
#include "common/file_write.hpp"
#include "common/stats.hpp"
#include "daemon/command_support.hpp"
#include "daemon/commands.hpp"
#include "daemon/config.hpp"
#include "daemon/io/source.hpp"
#include "daemon/logging.hpp"
#include "daemon/portrait_builder.hpp"
#include "daemon/signals.hpp"
#include "portrait/face_stats.hpp"
#include "portrait/frame_picker.hpp"
#include "portrait/portrait.hpp"
#include "portrait/train/measure_stats.hpp"
#include "tracker/shape_model.hpp"

namespace toonface::daemon {
namespace {

namespace fs = std::filesystem;

// What --set says: organ classes' variants and palette colours.
struct HandChoices {
  portrait::OrganOverrides organs;
  portrait::Colours colours;
};

Result<HandChoices> parse_sets(const std::vector<std::string>& sets,
                               const portrait::OrganLibrary& library) {
  HandChoices hand;
  for (const std::string& set : sets) {
    const auto eq = set.find('=');
    if (eq == std::string::npos || eq == 0)
      return Error{"--set " + set + ": expected CLASS=VARIANT or KEY_colour=#rrggbb"};
    const std::string key = set.substr(0, eq), value = set.substr(eq + 1);
    constexpr std::string_view kColour = "_colour";
    if (key.size() > kColour.size() && key.ends_with(kColour))
      hand.colours[key.substr(0, key.size() - kColour.size())] = value;
    else
      hand.organs[key] = value;
  }
  if (auto s = portrait::check_overrides(library, hand.organs); !s.ok())
    return Error{"--set " + s.error().message};
  if (auto s = portrait::check_colours(library, hand.colours); !s.ok())
    return Error{"--set " + s.error().message};
  return hand;
}

// The face a portrait is made of: its shape (one photo's landmarks, or a
// clip's best frames averaged) and where its colours are sampled.
struct PortraitFace {
  portrait::FacePoints shape;
  cv::Mat bgr;
  portrait::FacePoints colour_face;
  std::string note;  // said once: "3 faces; the largest is used", "10 frames averaged"
};

bool is_image(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  for (const char* e : {".jpg", ".jpeg", ".png", ".bmp", ".webp", ".tif", ".tiff", ".ppm", ".pgm"})
    if (ext == e) return true;
  return false;
}

Result<PortraitFace> face_from_photo(const std::string& path, tracker::FaceTracker& tracker) {
  auto bgr = read_image(path, cv::IMREAD_COLOR);
  if (!bgr.ok()) return bgr.error();
  cv::Mat gray;
  cv::cvtColor(bgr.value(), gray, cv::COLOR_BGR2GRAY);
  const auto faces = tracker.find_faces(gray, tracker::StillFraming::kFindFaces);
  if (faces.empty()) return Error{path + ": no face found"};
  PortraitFace face;
  face.bgr = bgr.value();
  face.shape = portrait_points(faces.front().landmarks);  // largest first
  face.colour_face = face.shape;
  if (faces.size() > 1) face.note = std::to_string(faces.size()) + " faces; the largest is used";
  if (auto why = portrait::why_not_portrait(face.shape)) return Error{path + ": " + *why};
  return face;
}

// A clip's usable frames (tracked with confidence, frontal, eyes open), in
// `segments` equal spans of its duration, each span's picked apart.
struct ClipMoments {
  std::vector<portrait::FramePicker> spans;
  std::uint64_t frames = 0;
  std::string why_last;  // why the last unusable frame was not used
};

Result<ClipMoments> scan_clip(const std::string& path, tracker::FaceTracker& tracker,
                              int segments) {
  auto source = io::open_file_source(path, io::FileSourceOptions{.require_complete = false});
  if (!source.ok()) return source.error();
  const io::SourceInfo& info = source.value()->info();
  io::FramePool pool(2, io::bgr24_frame_bytes(info.width_px, info.height_px));
  ClipMoments m;
  m.spans.resize(static_cast<std::size_t>(segments));
  cv::Mat gray;
  std::optional<std::int64_t> first_us;
  for (;;) {
    if (stop_requested()) return Error{path + ": stopped"};
    auto read = source.value()->read(pool);
    if (!read.ok()) return read.error();
    if (!read.value()) break;
    const io::Frame& frame = *read.value();
    const cv::Mat bgr(frame.height_px, frame.width_px, CV_8UC3, frame.pixels.data(),
                      static_cast<std::size_t>(frame.stride_bytes));
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    const auto state = tracker.track(gray, frame.capture_time_us, frame.sequence);
    ++m.frames;
    if (!first_us) first_us = frame.capture_time_us;
    if (!state.tracked || state.confidence < kPortraitMinConfidence) continue;
    const double t_s = static_cast<double>(frame.capture_time_us - *first_us) * 1e-6;
    const double duration = info.duration_s > 0 ? info.duration_s : 1.0;
    const int span = std::clamp(static_cast<int>(t_s / duration * segments), 0, segments - 1);
    if (auto why = m.spans[static_cast<std::size_t>(span)].offer(
            portrait_points(state.face.landmarks), bgr))
      m.why_last = *why;
  }
  return m;
}

// The clip's best ten frames (frontal, eyes open, mouth shut) averaged, the
// colours from the best one.
Result<PortraitFace> face_from_clip(const std::string& path, tracker::FaceTracker& tracker) {
  auto scanned = scan_clip(path, tracker, 1);
  if (!scanned.ok()) return scanned.error();
  const auto picked = scanned->spans.front().pick(10);
  if (!picked)
    return Error{path + ": no frame of " + std::to_string(scanned->frames) +
                 " shows a usable face" +
                 (scanned->why_last.empty() ? "" : " (" + scanned->why_last + ")")};
  PortraitFace face;
  face.shape = picked->shape;
  face.bgr = picked->bgr;
  face.colour_face = picked->colour_face;
  face.note = std::to_string(picked->averaged) + " frontal frames of " +
              std::to_string(scanned->frames) + " averaged";
  return face;
}

int list_library(const portrait::OrganLibrary& library) {
  for (const portrait::OrganClass& oc : library.classes) {
    std::cout << oc.name << " (" << oc.variants.size() << "; "
              << (oc.organ ? "matched on the landmarks"
                           : "matched on the photo; default " + oc.variants.front().name)
              << ")\n";
    for (const portrait::Variant& v : oc.variants) {
      std::cout << "  " << v.name;
      if (v.label != v.name) std::cout << ": " << v.label;
      if (!v.descriptor.empty()) {
        std::cout << " [";
        const auto names = oc.organ ? portrait::descriptor_names(*oc.organ)
                                    : portrait::image_feature_names(*oc.image);
        for (std::size_t i = 0; i < v.descriptor.size(); ++i) {
          char text[64];
          std::snprintf(text, sizeof text, "%s%s %.3f", i ? ", " : "",
                        std::string(names[i]).c_str(), v.descriptor[i]);
          std::cout << text;
        }
        std::cout << "]";
      }
      std::cout << "\n";
    }
  }
  std::cout << "colours (--set KEY_colour=#rrggbb):";
  for (const auto& [key, value] : library.palette) std::cout << " " << key << "=" << value;
  std::cout << "\n";
  return kExitOk;
}

// The photo (or the clip's best frame) beside the portrait's contact sheet.
Status write_sheet(const std::string& path, const std::string& rig_path, const cv::Mat& photo) {
  avatar::RenderSettings cell;
  cell.width_px = 240;
  cell.height_px = 180;
  cell.rig_path = rig_path;
  auto sheet = avatar::render_sheet(cell);
  if (!sheet.ok()) return sheet.error();
  avatar::SheetImage& s = sheet.value();
  cv::Mat rgba(s.height_px, s.width_px, CV_8UC4, s.rgba.data());
  label_sheet(rgba, s.cells, cell.width_px, cell.height_px);
  cv::Mat bgr;
  cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
  cv::Mat left;
  // Three cells high, whatever the photo's size.
  const double scale =
      std::min(3.0 * cell.height_px, static_cast<double>(s.height_px)) / photo.rows;
  cv::resize(photo, left, cv::Size(), scale, scale, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  cv::Mat out(s.height_px, left.cols + s.width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  left.copyTo(out(cv::Rect(0, 0, left.cols, left.rows)));
  bgr.copyTo(out(cv::Rect(left.cols, 0, s.width_px, s.height_px)));
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", out, png)) return Error{path + ": cannot encode the sheet as PNG"};
  return write_file_replacing(
      path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()), "the sheet");
}

}  // namespace

int run_portrait(const PortraitArgs& args) {
  const std::string models = default_models_dir();
  auto library =
      portrait::load_organ_library((fs::path(models) / "portrait" / "organs.json").string());
  if (!library.ok()) {
    print_error(library.error().message);
    return kExitFailure;
  }
  if (args.list) return list_library(*library);
  if (args.input.empty() || args.out_path.empty()) {
    print_error("portrait: give a PHOTO_OR_CLIP and --out FILE.json (or --list)");
    return kExitUsage;
  }
  auto hand = parse_sets(args.sets, *library);
  if (!hand.ok()) {
    print_error(hand.error().message);
    return kExitUsage;
  }
  auto stats =
      portrait::load_face_stats((fs::path(models) / "portrait" / "face_stats.json").string());
  if (!stats.ok()) {
    print_error(stats.error().message);
    return kExitFailure;
  }
  const std::optional<Config> config = config_or_report(args.config_path);
  if (!config) return kExitUsage;
  auto tracker = create_tracker_or_report(*config);
  if (!tracker) return kExitFailure;
  auto face = is_image(args.input) ? face_from_photo(args.input, *tracker)
                                   : face_from_clip(args.input, *tracker);
  if (!face.ok()) {
    print_error(face.error().message);
    return kExitFailure;
  }
  if (!face->note.empty()) print_warning(args.input + ": " + face->note);
  const std::string name = fs::path(args.out_path).stem().string();
  const portrait::Portrait made =
      portrait::make_portrait(*library, *stats, face->shape, face->bgr, face->colour_face,
                              hand->organs, hand->colours, name);
  const std::string rig_text = made.rig.dump(1) + "\n";
  // Checked as the renderer will load it: a library part that is not a
  // rig part shows here, before anything is written.
  if (auto loaded = avatar::parse_rig(rig_text, args.out_path); !loaded.ok()) {
    print_error("the composed portrait is not a valid rig: " + loaded.error().message);
    return kExitFailure;
  }
  std::vector<std::string> written;
  auto undo = [&] {
    std::error_code ec;
    for (const auto& w : written) fs::remove(w, ec);
  };
  if (auto s = write_file_replacing(args.out_path, rig_text, "the portrait"); !s.ok()) {
    print_error(s.error().message);
    return kExitFailure;
  }
  written.push_back(args.out_path);
  if (!args.report_path.empty()) {
    auto report = portrait::portrait_report(*library, made);
    // Which face it was (the photo's, or the clip's best frame's pixels).
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const portrait::Point& p : face->colour_face)
      x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x),
      y1 = std::max(y1, p.y);
    report["face_landmarks_box_px"] = {std::lround(x0), std::lround(y0), std::lround(x1 - x0),
                                       std::lround(y1 - y0)};
    if (auto s = write_file_replacing(args.report_path, report.dump(1) + "\n", "the report");
        !s.ok()) {
      print_error(s.error().message);
      undo();
      return kExitFailure;
    }
    written.push_back(args.report_path);
  }
  if (!args.sheet_path.empty()) {
    if (auto s = write_sheet(args.sheet_path, args.out_path, face->bgr); !s.ok()) {
      print_error(s.error().message);
      undo();
      return kExitFailure;
    }
  }
  std::string summary;
  for (const auto& c : made.choices)
    summary += (summary.empty() ? "" : ", ") + c.organ_class + "=" + c.variant;
  std::fprintf(stderr, "portrait: %s -> %s (%s)\n", args.input.c_str(), args.out_path.c_str(),
               summary.c_str());
  return kExitOk;
}

int run_eval_portrait(const EvalPortraitArgs& args) {
  const std::string models = default_models_dir();
  auto library =
      portrait::load_organ_library((fs::path(models) / "portrait" / "organs.json").string());
  auto stats =
      portrait::load_face_stats((fs::path(models) / "portrait" / "face_stats.json").string());
  if (!library.ok() || !stats.ok()) {
    print_error(!library.ok() ? library.error().message : stats.error().message);
    return kExitFailure;
  }
  const std::string data = args.data_dir.empty() ? default_data_dir() : args.data_dir;
  if (data.empty() || !fs::is_directory(data)) {
    print_error("eval-portrait: no data folder (give --data DIR or set TOONFACE_DATA)");
    return kExitFailure;
  }
  const std::optional<Config> config = config_or_report(args.config_path);
  if (!config) return kExitUsage;

  // Measure 1: one person's clip, ten moments (a tenth of the clip each:
  // its best five frames averaged), ten portraits.
  std::vector<std::string> clips;
  for (const char* folder : {"video/webcam", "video/ytf"}) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(fs::path(data) / folder, ec)) {
      const std::string name = e.path().filename().string();
      // multi_face has several people in turn: not "one person".
      if (e.is_regular_file() && name.find("multi_face") == std::string::npos &&
          (name.ends_with(".wmv") || name.ends_with(".avi")))
        clips.push_back(e.path().string());
    }
  }
  std::sort(clips.begin(), clips.end());
  std::printf(
      "measure 1 (same person, same portrait: per class the same variant in >= 90%% of the "
      "moments;\n"
      "           skin and hair within CIEDE2000 5 of their median)\n");
  double worst_agreement = 1, worst_image_agreement = 1;
  int clips_measured = 0, colour_total = 0, colour_within = 0, cells = 0, cells_agreeing = 0;
  // What limits the agreement: per class and descriptor, the spread of one
  // person's z over their moments (pooled over the clips; the real faces'
  // spread is 1), and how far the nearest variant leads the second.
  std::vector<std::vector<double>> within_ss(library->classes.size());
  std::vector<int> within_dof(library->classes.size(), 0);
  std::vector<std::vector<double>> leads(library->classes.size());
  for (const std::string& clip : clips) {
    auto tracker = create_tracker_or_report(*config);
    if (!tracker) return kExitFailure;
    auto scanned = scan_clip(clip, *tracker, 10);
    if (!scanned.ok()) {
      print_error(scanned.error().message);
      return kExitFailure;
    }
    std::vector<portrait::Portrait> made;
    for (const auto& span : scanned->spans) {
      const auto picked = span.pick(5);
      if (!picked) continue;
      made.push_back(portrait::make_portrait(*library, *stats, picked->shape, picked->bgr,
                                             picked->colour_face, {}, {}, "eval"));
    }
    std::printf("  %-40s %2zu moments of 10 with a frontal face",
                fs::path(clip).filename().string().c_str(), made.size());
    if (made.size() < 5) {
      std::printf(" (too few to judge)\n");
      continue;
    }
    ++clips_measured;
    for (std::size_t k = 0; k < library->classes.size(); ++k) {
      std::vector<double> mean, ss;
      int n = 0;
      for (const auto& p : made) {
        const std::vector<double>& z = p.choices[k].z;
        if (z.empty()) continue;
        if (mean.empty()) mean.assign(z.size(), 0.0), ss.assign(z.size(), 0.0);
        ++n;
        for (std::size_t i = 0; i < z.size(); ++i) {  // Welford's running variance
          const double v = std::isfinite(z[i]) ? z[i] : 0.0;
          const double d = v - mean[i];
          mean[i] += d / n;
          ss[i] += d * (v - mean[i]);
        }
        std::vector<double> d;
        for (const auto& [name, distance] : p.choices[k].distances) d.push_back(distance);
        if (d.size() >= 2) {
          std::partial_sort(d.begin(), d.begin() + 2, d.end());
          leads[k].push_back(d[1] - d[0]);
        }
      }
      if (n >= 2) {
        if (within_ss[k].empty()) within_ss[k].assign(ss.size(), 0.0);
        for (std::size_t i = 0; i < ss.size(); ++i) within_ss[k][i] += ss[i];
        within_dof[k] += n - 1;
      }
      std::map<std::string, int> votes;
      for (const auto& p : made) ++votes[p.choices[k].variant];
      int top = 0;
      std::string mode;
      for (const auto& [v, n] : votes)
        if (n > top) top = n, mode = v;
      const double agreement = static_cast<double>(top) / static_cast<double>(made.size());
      ++cells;
      cells_agreeing += agreement >= 0.9;
      double& worst = library->classes[k].organ ? worst_agreement : worst_image_agreement;
      worst = std::min(worst, agreement);
      std::printf("; %s %s %.0f%%", library->classes[k].name.c_str(), mode.c_str(),
                  100 * agreement);
    }
    for (const char* key : {"skin", "hair"}) {
      std::vector<portrait::Lab> labs;
      for (const auto& p : made)
        if (const auto it = p.sampled.sampled.find(key); it != p.sampled.sampled.end())
          labs.push_back(it->second.lab);
      if (labs.empty()) {
        std::printf("; %s not sampled", key);
        continue;
      }
      std::vector<double> l, a, b;
      for (const auto& x : labs) l.push_back(x.l), a.push_back(x.a), b.push_back(x.b);
      const portrait::Lab mid{median(l), median(a), median(b)};
      double worst = 0;
      int within = 0;
      for (const auto& x : labs) {
        const double d = portrait::ciede2000(x, mid);
        worst = std::max(worst, d);
        within += d <= 5;
      }
      colour_total += static_cast<int>(labs.size());
      colour_within += within;
      std::printf("; %s %s, %d/%zu within 5 (worst %.1f)", key, portrait::hex_from_lab(mid).c_str(),
                  within, labs.size(), worst);
    }
    std::printf("\n");
  }
  std::printf(
      "  worst agreement over %d clips: landmark classes %.0f%%, hair/beard/glasses %.0f%% (goal "
      ">= 90%%), %d of %d classes x clips at >= 90%%; colours within 5: %d of %d\n",
      clips_measured, 100 * worst_agreement, 100 * worst_image_agreement, cells_agreeing, cells,
      colour_within, colour_total);
  std::printf(
      "  one person's spread over their moments (z; real faces 1) and the nearest variant's "
      "median lead over the second (z):\n");
  for (std::size_t k = 0; k < library->classes.size(); ++k) {
    const portrait::OrganClass& oc = library->classes[k];
    if (within_dof[k] == 0) continue;
    const auto names =
        oc.organ ? portrait::descriptor_names(*oc.organ) : portrait::image_feature_names(*oc.image);
    std::printf("    %-8s lead %.2f;", oc.name.c_str(), median(leads[k]));
    for (std::size_t i = 0; i < within_ss[k].size() && i < names.size(); ++i)
      std::printf(" %.*s %.2f", static_cast<int>(names[i].size()), names[i].data(),
                  std::sqrt(within_ss[k][i] / within_dof[k]));
    std::printf("\n");
  }

  // Measure 5: the cost of one portrait from a photo once the models are
  // loaded (finding the face, matching, sampling, composing, checking the
  // rig), on AFW's photos.
  auto tracker = create_tracker_or_report(*config);
  if (!tracker) return kExitFailure;
  std::vector<double> ms;
  std::error_code ec;
  std::vector<std::string> photos;
  for (const auto& e : fs::directory_iterator(fs::path(data) / "landmarks" / "afw", ec))
    if (e.path().extension() == ".jpg") photos.push_back(e.path().string());
  std::sort(photos.begin(), photos.end());
  for (std::size_t i = 0; i < photos.size() && ms.size() < 30; i += 7) {
    auto bgr = read_image(photos[i], cv::IMREAD_COLOR);
    if (!bgr.ok()) continue;
    const auto t0 = std::chrono::steady_clock::now();
    cv::Mat gray;
    cv::cvtColor(bgr.value(), gray, cv::COLOR_BGR2GRAY);
    const auto faces = tracker->find_faces(gray, tracker::StillFraming::kFindFaces);
    if (faces.empty()) continue;
    const auto points = portrait_points(faces.front().landmarks);
    const auto made =
        portrait::make_portrait(*library, *stats, points, bgr.value(), points, {}, {}, "eval");
    const bool loads = avatar::parse_rig(made.rig.dump(), "eval").ok();
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (!loads) {
      print_error(photos[i] + ": the composed portrait does not load as a rig");
      return kExitFailure;
    }
  }
  std::sort(ms.begin(), ms.end());
  if (!ms.empty())
    std::printf(
        "measure 5 (cost of one portrait from a photo, models loaded; goal <= 300 ms): median %.0f "
        "ms, p90 %.0f ms, max %.0f ms over %zu AFW photos\n",
        median(ms), percentile(ms, 0.9), ms.back(), ms.size());
  return kExitOk;
}

int run_train_portrait_stats(const TrainPortraitStatsArgs& args) {
  // Every face's .pts, and its photo beside it (same name, .jpg or .png)
  // for the image features.
  std::vector<std::string> pts;
  for (const std::string& folder : args.data_dirs) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) {
      print_error(folder + ": not a folder");
      return kExitFailure;
    }
    for (const auto& e : fs::directory_iterator(folder, ec))
      if (e.path().extension() == ".pts") pts.push_back(e.path().string());
  }
  std::sort(pts.begin(), pts.end());
  std::vector<portrait::FacePoints> faces;
  std::vector<std::optional<portrait::ImageFeatures>> features;
  for (const std::string& path : pts) {
    auto l = tracker::read_pts(path);
    if (!l.ok()) {
      print_error(l.error().message);
      return kExitFailure;
    }
    faces.push_back(portrait_points(*l));
    features.emplace_back();
    const auto turn = portrait::turn_measure(faces.back());
    if (!turn || *turn > portrait::kMaxFrontalTurn) continue;  // not kept: no need to read it
    for (const char* ext : {".jpg", ".png"}) {
      const fs::path photo = fs::path(path).replace_extension(ext);
      std::error_code ec;
      if (!fs::is_regular_file(photo, ec)) continue;
      auto bgr = read_image(photo.string(), cv::IMREAD_COLOR);
      if (!bgr.ok()) break;
      if (const auto fc = portrait::feature_colours(portrait::sample_colours(*bgr, faces.back())))
        features.back() = portrait::measure_image_features(*bgr, faces.back(), *fc);
      break;
    }
  }
  std::vector<std::string> sources;
  for (const auto& d : args.data_dirs)
    sources.push_back("300-W " + fs::path(d).lexically_normal().filename().string() +
                      " annotations and photos");
  auto stats = portrait::measure_face_stats(faces, features, std::move(sources));
  if (!stats.ok()) {
    print_error(stats.error().message);
    return kExitFailure;
  }
  if (auto s =
          write_file_replacing(args.out_path, portrait::face_stats_json(*stats), "the face stats");
      !s.ok()) {
    print_error(s.error().message);
    return kExitFailure;
  }
  std::fprintf(stderr, "train portrait-stats: %d of %zu faces frontal and measured -> %s\n",
               stats->faces, faces.size(), args.out_path.c_str());
  for (portrait::Organ organ : portrait::kOrgans) {
    const auto& s = stats->of(organ);
    std::fprintf(stderr, "  %-6s", std::string(portrait::organ_name(organ)).c_str());
    for (std::size_t i = 0; i < s.median.size(); ++i)
      std::fprintf(stderr, " %s %.3f +- %.3f",
                   std::string(portrait::descriptor_names(organ)[i]).c_str(), s.median[i],
                   s.scale[i]);
    std::fprintf(stderr, "\n");
  }
  std::fprintf(stderr, "  image features of %d of them:\n", stats->image_faces);
  for (portrait::ImageClass c : portrait::kImageClasses) {
    const auto& s = stats->of(c);
    std::fprintf(stderr, "  %-7s", std::string(portrait::image_class_name(c)).c_str());
    for (std::size_t i = 0; i < s.median.size(); ++i)
      std::fprintf(stderr, " %s %.3f (sd %.3f)",
                   std::string(portrait::image_feature_names(c)[i]).c_str(), s.median[i],
                   s.scale[i]);
    std::fprintf(stderr, "\n");
  }
  return kExitOk;
}

}  // namespace toonface::daemon
