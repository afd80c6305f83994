#include "tracker/pose_model.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace toonface::tracker {
namespace {

using nlohmann::json;

json coefficients_json(const PoseFeatures& c) {
  json out = json::object();
  for (int i = 0; i < kPoseFeatureCount; ++i) out[kPoseFeatureNames[i]] = c[i];
  return out;
}

// Throws json exceptions on missing or mistyped keys; the caller turns them
// into an Error naming the file.
PoseFeatures coefficients_from(const json& j) {
  PoseFeatures c{};
  for (int i = 0; i < kPoseFeatureCount; ++i) c[i] = j.at(kPoseFeatureNames[i]).get<double>();
  return c;
}

}  // namespace

Result<PoseModel> load_pose_model(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{path + ": cannot open pose model file"};
  json doc;
  try {
    doc = json::parse(in);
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
    model.mapping.yaw_deg = coefficients_from(doc.at("yaw_deg"));
    model.mapping.pitch_deg = coefficients_from(doc.at("pitch_deg"));
    model.mapping.roll_gain = doc.at("roll").at("gain").get<double>();
    model.mapping.roll_offset_deg = doc.at("roll").at("offset_deg").get<double>();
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
      "Geometric head pose (Yu et al. 2015, III.B): angle = sum of coefficient * feature of the "
      "ratios Ry (nose tip offset across the eye-mouth line / eye distance) and Rp (nose tip "
      "position along it / its length); roll = gain * eye-line angle + offset. Degrees; yaw > 0 "
      "face turns to the image's left, pitch > 0 chin up, roll > 0 clockwise in the image.";
  doc["yaw_deg"] = coefficients_json(model.mapping.yaw_deg);
  doc["pitch_deg"] = coefficients_json(model.mapping.pitch_deg);
  doc["roll"] = {{"gain", model.mapping.roll_gain}, {"offset_deg", model.mapping.roll_offset_deg}};
  doc["fit"] = {{"data", model.fit.data_description},
                {"train_count", model.fit.train_count},
                {"held_out_count", model.fit.held_out_count},
                {"held_out_mae_deg",
                 {{"yaw", model.fit.held_out_mae_yaw_deg},
                  {"pitch", model.fit.held_out_mae_pitch_deg},
                  {"roll", model.fit.held_out_mae_roll_deg}}}};
  std::ofstream out(path, std::ios::trunc);
  if (!out) return Error{path + ": cannot write pose model file"};
  out << doc.dump(2) << '\n';
  out.close();
  if (!out) return Error{path + ": write failed"};
  return Status::success();
}

}  // namespace toonface::tracker
