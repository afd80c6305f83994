#include "fuzz/targets.hpp"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "avatar/rig.hpp"
#include "avatar/scene.hpp"
#include "avatar/vdfes/build/sketch.hpp"
#include "avatar/vdfes/model.hpp"
#include "avatar/vdfes/poser.hpp"
#include "daemon/config.hpp"
#include "daemon/io/sink.hpp"
#include "portrait/compose.hpp"
#include "portrait/face_stats.hpp"
#include "portrait/match.hpp"
#include "portrait/organ_library.hpp"
#include "tracker/emotion_model.hpp"
#include "tracker/expression_features.hpp"
#include "tracker/landmark_fitter.hpp"
#include "tracker/pnp_pose.hpp"
#include "tracker/pose_model.hpp"
#include "tracker/shape_model.hpp"
#include "tracker/smile_model.hpp"
#include "tracker/still_detector.hpp"
#include "tracker/svm_model.hpp"

namespace toonface::fuzz {
namespace {

using Outcome = std::optional<std::string>;

template <typename T>
Outcome outcome_of(const Result<T>& result) {
  if (result.ok()) return std::nullopt;
  return result.error().message;
}

Outcome config(std::string_view bytes) {
  // Relative paths resolve against the shipped config's folder, as for a
  // config installed beside the checkout, so "../models/..." names real files
  // and validation goes on past the model keys.
  return outcome_of(
      daemon::parse_config(std::string(bytes), "fuzz.toml", TOONFACE_SOURCE_DIR "/config"));
}

Outcome rig(std::string_view bytes) {
  Result<avatar::Rig> rig = avatar::parse_rig(bytes, "fuzz-rig.json");
  if (!rig) return rig.error().message;
  // What the renderer does with every frame, at rest and at the extremes
  // (the values are clamped to the rig's ranges).
  avatar::SceneBuilder scene(std::move(rig).value(), 64, 48, true);
  scene.build(avatar::RigParams{});
  avatar::RigParams extreme;
  extreme.yaw_deg = 90;
  extreme.pitch_deg = -90;
  extreme.roll_deg = 45;
  extreme.eye_open_left = extreme.eye_open_right = 0;
  extreme.brow_left = extreme.brow_right = extreme.mouth_open = extreme.mouth_wide = 1;
  extreme.smile = extreme.gaze_x = extreme.gaze_y = extreme.breath = 1;
  scene.build(extreme);
  return std::nullopt;
}

Outcome output_url(std::string_view bytes) {
  return outcome_of(io::parse_output_url(std::string(bytes)));
}

Outcome pose_model(std::string_view bytes) {
  return outcome_of(tracker::parse_pose_model(bytes, "fuzz-pose.json"));
}

Outcome pdm(std::string_view bytes) {
  return outcome_of(tracker::parse_pdm(bytes, "fuzz-pdm.json"));
}

Outcome face3d(std::string_view bytes) {
  return outcome_of(tracker::parse_face_model_3d(bytes, "fuzz-face3d.json"));
}

Outcome box_mapping(std::string_view bytes) {
  return outcome_of(tracker::parse_box_mappings(bytes, "fuzz-box-mapping.json"));
}

std::vector<float> zeros(const std::vector<tracker::FeatureBlock>& layout) {
  return std::vector<float>(static_cast<size_t>(tracker::feature_count(layout)), 0.0f);
}

Outcome smile_model(std::string_view bytes) {
  Result<tracker::SmileModel> model = tracker::SmileModel::parse(bytes, "fuzz-smile.json");
  if (!model) return model.error().message;
  model->score(zeros(tracker::smile_feature_layout()));
  return std::nullopt;
}

Outcome emotion_model(std::string_view bytes) {
  Result<tracker::EmotionModel> model = tracker::EmotionModel::parse(bytes, "fuzz-emotion.json");
  if (!model) return model.error().message;
  model->probabilities(zeros(tracker::emotion_feature_layout()));
  return std::nullopt;
}

// The libsvm text the two model files embed, on its own: the fuzzer reaches
// libsvm's reader without having to keep a JSON document valid around it.
Outcome libsvm_text(std::string_view bytes) {
  Result<tracker::SvmModel> model = tracker::SvmModel::from_text(std::string(bytes), "fuzz.svm");
  if (!model) return model.error().message;
  // Both shipped models take a few hundred features; libsvm reads the ones
  // a support vector names.
  const std::vector<float> x(1024, 0.0f);
  model->predict(x);
  if (model->class_count() == 2) model->decision_value(x);
  if (model->has_probability()) model->probabilities(x);
  return std::nullopt;
}

// dlib's 68-point shape predictor (tracker.shape_model). LandmarkFitter only
// loads from a path, so the bytes go into a memory file; its /proc/self/fd
// path has no canonical name, so the model cache is neither read nor
// written.
Outcome shape_predictor(std::string_view bytes) {
  const int fd = memfd_create("fuzz-shape-predictor", MFD_CLOEXEC);
  if (fd < 0) return "memfd_create failed";
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  Outcome outcome = "write to the memory file failed";
  if (done == bytes.size())
    outcome = outcome_of(tracker::LandmarkFitter::load("/proc/self/fd/" + std::to_string(fd)));
  ::close(fd);
  return outcome;
}

// What the portrait targets match against: the shipped organ library and
// face statistics, and the shape model's mean face (a frontal face). Read
// once per process; a missing shipped file is a broken checkout, not input.
struct ShippedPortrait {
  portrait::OrganLibrary library;
  portrait::FaceStats stats;
  portrait::FacePoints face{};
};

const ShippedPortrait& shipped_portrait() {
  static const ShippedPortrait shipped = [] {
    ShippedPortrait s;
    auto library = portrait::load_organ_library(TOONFACE_SOURCE_DIR "/models/portrait/organs.json");
    auto stats = portrait::load_face_stats(TOONFACE_SOURCE_DIR "/models/portrait/face_stats.json");
    auto pdm = tracker::load_pdm(TOONFACE_SOURCE_DIR "/models/pdm_68.json");
    if (!library || !stats || !pdm) {
      std::fprintf(stderr, "fuzz: the shipped portrait files or pdm_68.json do not load\n");
      std::abort();
    }
    s.library = std::move(library).value();
    s.stats = std::move(stats).value();
    for (int i = 0; i < portrait::kFacePointCount; ++i)
      s.face[static_cast<size_t>(i)] = {pdm->mean[static_cast<size_t>(2 * i)],
                                        pdm->mean[static_cast<size_t>(2 * i + 1)]};
    return s;
  }();
  return shipped;
}

// What `toonface portrait` does with a library and statistics: match a face,
// compose the rig and load it as render would.
Outcome compose_portrait(const portrait::OrganLibrary& library, const portrait::FaceStats& stats) {
  const std::vector<portrait::OrganChoice> choices =
      portrait::match_organs(library, stats, shipped_portrait().face, nullptr, {});
  const std::string rig = portrait::compose_rig(library, choices, {}, "fuzz").dump();
  return outcome_of(avatar::parse_rig(rig, "fuzz-portrait.json"));
}

Outcome organ_library(std::string_view bytes) {
  Result<portrait::OrganLibrary> library = portrait::parse_organ_library(bytes, "fuzz-organs.json");
  if (!library) return library.error().message;
  // A library that loads may still compose a rig that does not (the rig
  // loader says so); only a crash or a hang is a finding.
  compose_portrait(*library, shipped_portrait().stats);
  return std::nullopt;
}

Outcome face_stats(std::string_view bytes) {
  Result<portrait::FaceStats> stats = portrait::parse_face_stats(bytes, "fuzz-face-stats.json");
  if (!stats) return stats.error().message;
  compose_portrait(shipped_portrait().library, *stats);
  return std::nullopt;
}

// A premium character's template, and one SVG checked against the shipped
// kid's template as `toonface vdfes sketches` does.
Outcome vdfes_template(std::string_view bytes) {
  return outcome_of(vdfes::parse_template(std::string(bytes), "fuzz-template.json"));
}

Outcome vdfes_svg(std::string_view bytes) {
  static const vdfes::CharacterTemplate kid = [] {
    auto t = vdfes::read_template(TOONFACE_SOURCE_DIR "/models/vdfes/kid/template.json");
    if (!t) {
      std::fprintf(stderr, "fuzz: the shipped models/vdfes/kid/template.json does not load\n");
      std::abort();
    }
    return std::move(t).value();
  }();
  auto svg = vdfes::parse_svg(std::string(bytes), "fuzz.svg");
  if (!svg) return svg.error().message;
  Outcome first;  // accepted when it is one of the sets' sketches
  for (const vdfes::ExpressionSet& set : kid.sets) {
    auto checked = vdfes::check_sketch_set(kid, set, *svg, "fuzz.svg");
    if (checked) return std::nullopt;
    if (!first) first = checked.error().message;
  }
  return first;
}

// A premium rig's built model (avatar/vdfes/model.hpp), posed once as the
// renderer's first frame would: every action half on, at the grid's middle.
Outcome vdfes_model(std::string_view bytes) {
  auto model = vdfes::parse_model(bytes, "fuzz-model.vdfes");
  if (!model) return model.error().message;
  vdfes::Poser poser(*model);
  const std::vector<double> half(model->actions.size(), 0.5);
  const auto& lat = model->latitudes_deg;
  const auto& lon = model->longitudes_deg;
  poser.pose((lat.front() + lat.back()) / 2, (lon.front() + lon.back()) / 2, half);
  return std::nullopt;
}

constexpr std::array kTargets = {
    Target{"config", config},
    Target{"rig", rig},
    Target{"output_url", output_url},
    Target{"pose_model", pose_model},
    Target{"pdm", pdm},
    Target{"face3d", face3d},
    Target{"box_mapping", box_mapping},
    Target{"smile_model", smile_model},
    Target{"emotion_model", emotion_model},
    Target{"libsvm_text", libsvm_text},
    Target{"shape_predictor", shape_predictor},
    Target{"organ_library", organ_library},
    Target{"face_stats", face_stats},
    Target{"vdfes_template", vdfes_template},
    Target{"vdfes_svg", vdfes_svg},
    Target{"vdfes_model", vdfes_model},
};

}  // namespace

std::span<const Target> all_targets() {
  return kTargets;
}

const Target* find_target(std::string_view name) {
  const auto it = std::find_if(kTargets.begin(), kTargets.end(),
                               [&](const Target& t) { return t.name == name; });
  return it == kTargets.end() ? nullptr : &*it;
}

}  // namespace toonface::fuzz
