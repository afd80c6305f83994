#include "daemon/face_json.hpp"

#include <array>
#include <cmath>

namespace toonface::daemon {
namespace {

// Two decimals in pixels and degrees are far below the tracker's noise and
// keep lines short.
double round2(double v) {
  return std::round(v * 100.0) / 100.0;
}
double round3(double v) {
  return std::round(v * 1000.0) / 1000.0;
}

// The order of tracker::Emotions (tracker/emotion_model.hpp: kEmotionNames).
constexpr std::array<const char*, tracker::kEmotionCount> kEmotionJsonNames = {
    "anger", "disgust", "fear", "joy", "sadness", "surprise"};

}  // namespace

nlohmann::json face_json(const tracker::Face& face) {
  nlohmann::json landmarks = nlohmann::json::array();
  for (const auto& p : face.landmarks.points_px) landmarks.push_back({round2(p.x), round2(p.y)});
  const auto& e = face.expression;
  nlohmann::json emotions = nlohmann::json::object();
  for (int i = 0; i < tracker::kEmotionCount; ++i)
    emotions[kEmotionJsonNames[static_cast<size_t>(i)]] =
        round3(e.emotions.p[static_cast<size_t>(i)]);
  return {
      {"box_px", {face.box_px.x, face.box_px.y, face.box_px.width, face.box_px.height}},
      {"confidence", round3(face.confidence)},
      {"landmarks_px", std::move(landmarks)},
      {"pose_deg",
       {{"yaw", round2(face.pose.yaw_deg)},
        {"pitch", round2(face.pose.pitch_deg)},
        {"roll", round2(face.pose.roll_deg)}}},
      {"expression",
       {{"smile", round2(e.smile_pct)},
        {"eye_open_left", round3(e.eye_open_left)},
        {"eye_open_right", round3(e.eye_open_right)},
        {"mouth_open", round3(e.mouth_open)},
        {"mouth_wide", round3(e.mouth_wide)},
        {"brow_raise_left", round3(e.brow_raise_left)},
        {"brow_raise_right", round3(e.brow_raise_right)},
        {"blink_left", e.blink_left},
        {"blink_right", e.blink_right},
        {"emotions", std::move(emotions)}}},
  };
}

nlohmann::json frame_json(const tracker::FaceState& state) {
  nlohmann::json line = {
      {"frame", state.frame_sequence},
      {"t_ms", round2(static_cast<double>(state.capture_time_us) / 1000.0)},
      {"tracked", state.tracked},
      {"confidence", round3(state.confidence)},
  };
  if (state.tracked) line.update(face_json(state.face));
  return line;
}

nlohmann::json rig_params_json(const avatar::RigParams& params) {
  // Three decimals: a frame drawn again from the log differs from the
  // original by less than a pixel's rounding.
  nlohmann::json out = {
      {"yaw", round3(params.yaw_deg)},
      {"pitch", round3(params.pitch_deg)},
      {"roll", round3(params.roll_deg)},
      {"eye_open_left", round3(params.eye_open_left)},
      {"eye_open_right", round3(params.eye_open_right)},
      {"brow_left", round3(params.brow_left)},
      {"brow_right", round3(params.brow_right)},
      {"mouth_open", round3(params.mouth_open)},
      {"mouth_wide", round3(params.mouth_wide)},
      {"smile", round3(params.smile)},
      {"gaze_x", round3(params.gaze_x)},
      {"gaze_y", round3(params.gaze_y)},
      {"breath", round3(params.breath)},
  };
  for (const auto& [name, value] : params.extra) out[name] = round3(value);
  return out;
}

}  // namespace toonface::daemon
