#include "tracker/pose_model.hpp"

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>

namespace toonface::tracker {
namespace {

using nlohmann::json;

}  // namespace

Result<PoseModel> load_pose_model(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{path + ": cannot open pose model file"};
  return parse_pose_model_text(std::string(std::istreambuf_iterator<char>(in), {}), path);
}

Result<PoseModel> parse_pose_model_text(std::string_view text, const std::string& path) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    return Error{path + ": not a JSON pose model (" + e.what() + ")"};
  }
  try {
    if (!doc.is_object() || !doc.contains("format")) {
      return Error{path + std::string(": not a pose model (no \"format\" key)")};
    }
    const std::string format = doc.at("format").get<std::string>();
    if (format != kPoseModelFormat) {
      return Error{path + ": wrong format \"" + format + "\", expected \"" + kPoseModelFormat +
                   "\""};
    }
    const int version = doc.at("version").get<int>();
    if (version != kPoseModelVersion) {
      return Error{path + ": wrong format version " + std::to_string(version) + ", expected " +
                   std::to_string(kPoseModelVersion)};
    }
    PoseModel model;
    PoseMapping& m = model.mapping;
    m.ry_at_zero = doc.at("yaw").at("ry_at_zero").get<double>();
    m.ry_per_tan_yaw = doc.at("yaw").at("ry_per_tan_yaw").get<double>();
    m.ry_per_tan_yaw_sin_pitch = doc.at("yaw").at("ry_per_tan_yaw_sin_pitch").get<double>();
    m.rp_at_zero = doc.at("pitch").at("rp_at_zero").get<double>();
    m.rp_per_tan_pitch = doc.at("pitch").at("rp_per_tan_pitch").get<double>();
    m.eye_line_at_zero_deg = doc.at("roll").at("eye_line_at_zero_deg").get<double>();
    m.eye_line_per_roll = doc.at("roll").at("eye_line_per_roll").get<double>();
    if (m.ry_per_tan_yaw == 0 || m.rp_per_tan_pitch == 0 || m.eye_line_per_roll == 0)
      return Error{path + ": bad pose model (a zero slope cannot be inverted)"};
    if (doc.contains("fit")) {
      const json& fit = doc.at("fit");
      model.fit.data_description = fit.value("data", "");
      model.fit.train_count = fit.value("train_count", 0);
      model.fit.held_out_count = fit.value("held_out_count", 0);
      if (fit.contains("held_out_mae_deg")) {
        const json& mae = fit.at("held_out_mae_deg");
        model.fit.held_out_mae_yaw_deg = mae.value("yaw", 0.0);
        model.fit.held_out_mae_pitch_deg = mae.value("pitch", 0.0);
        model.fit.held_out_mae_roll_deg = mae.value("roll", 0.0);
      }
      if (fit.contains("held_out_slope")) {
        const json& slope = fit.at("held_out_slope");
        model.fit.held_out_slope_yaw = slope.value("yaw", 0.0);
        model.fit.held_out_slope_pitch = slope.value("pitch", 0.0);
        model.fit.held_out_slope_roll = slope.value("roll", 0.0);
      }
    }
    return model;
  } catch (const json::exception& e) {
    return Error{path + ": bad pose model (" + e.what() + ")"};
  }
}

Status save_pose_model(const std::string& path, const PoseModel& model) {
  json doc;
  doc["format"] = kPoseModelFormat;
  doc["version"] = kPoseModelVersion;
  doc["description"] =
      "Geometric head pose (Yu et al. 2015, III.B) with each ratio's forward model inverted, the "
      "ratios taken in the frame of the eye line: Ry (nose tip offset from the eye midpoint along "
      "the eye line / eye distance) = ry_at_zero + tan(yaw) * (ry_per_tan_yaw * cos(pitch) + "
      "ry_per_tan_yaw_sin_pitch * sin(pitch)); Rp (its offset perpendicular to the eye line / "
      "the mouth midpoint's) = rp_at_zero + rp_per_tan_pitch * tan(pitch); eye-line angle = "
      "eye_line_at_zero_deg + eye_line_per_roll * roll. Degrees, relative to the line of sight; "
      "yaw > 0 face turns to the image's left, pitch > 0 chin up, roll > 0 clockwise in the "
      "image.";
  const PoseMapping& m = model.mapping;
  doc["yaw"] = {{"ry_at_zero", m.ry_at_zero},
                {"ry_per_tan_yaw", m.ry_per_tan_yaw},
                {"ry_per_tan_yaw_sin_pitch", m.ry_per_tan_yaw_sin_pitch}};
  doc["pitch"] = {{"rp_at_zero", m.rp_at_zero}, {"rp_per_tan_pitch", m.rp_per_tan_pitch}};
  doc["roll"] = {{"eye_line_at_zero_deg", m.eye_line_at_zero_deg},
                 {"eye_line_per_roll", m.eye_line_per_roll}};
  doc["fit"] = {{"data", model.fit.data_description},
                {"train_count", model.fit.train_count},
                {"held_out_count", model.fit.held_out_count},
                {"held_out_mae_deg",
                 {{"yaw", model.fit.held_out_mae_yaw_deg},
                  {"pitch", model.fit.held_out_mae_pitch_deg},
                  {"roll", model.fit.held_out_mae_roll_deg}}},
                {"held_out_slope",
                 {{"yaw", model.fit.held_out_slope_yaw},
                  {"pitch", model.fit.held_out_slope_pitch},
                  {"roll", model.fit.held_out_slope_roll}}}};
  std::ofstream out(path, std::ios::trunc);
  if (!out) return Error{path + ": cannot write pose model file"};
  out << doc.dump(2) << '\n';
  out.close();
  if (!out) return Error{path + ": write failed"};
  return Status::success();
}

}  // namespace toonface::tracker
