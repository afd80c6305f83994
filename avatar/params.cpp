#include "avatar/params.hpp"

#include <cmath>
#include <string>

namespace toonface::avatar {
namespace {

Error out_of_range(std::string_view name, double value, const char* range) {
  return Error{"rig parameter '" + std::string(name) + "': " + std::to_string(value) +
               " is outside " + range};
}

}  // namespace

Result<RigParams> apply_param(RigParams params, std::string_view name, double value,
                              const Rig* rig) {
  const bool is_angle = name == "yaw" || name == "pitch" || name == "roll";
  if (!std::isfinite(value)) {
    return Error{"rig parameter '" + std::string(name) + "': value is not a finite number"};
  }
  if (is_angle) {
    if (std::abs(value) > 90) return out_of_range(name, value, "-90..90 degrees");
    if (name == "yaw") params.yaw_deg = value;
    if (name == "pitch") params.pitch_deg = value;
    if (name == "roll") params.roll_deg = value;
    return params;
  }
  struct Unit {
    std::string_view name;
    double* first;
    double* second;
  };
  const Unit units[] = {
      {"eye_open_left", &params.eye_open_left, nullptr},
      {"eye_open_l", &params.eye_open_left, nullptr},
      {"eye_open_r", &params.eye_open_right, nullptr},
      {"brow_l", &params.brow_left, nullptr},
      {"brow_r", &params.brow_right, nullptr},
      {"breath", &params.breath, nullptr},
      {"eye_open_right", &params.eye_open_right, nullptr},
      {"eye_open", &params.eye_open_left, &params.eye_open_right},
      {"brow_left", &params.brow_left, nullptr},
      {"brow_right", &params.brow_right, nullptr},
      {"brow", &params.brow_left, &params.brow_right},
      {"mouth_open", &params.mouth_open, nullptr},
      {"smile", &params.smile, nullptr},
  };
  const Unit signed_units[] = {
      {"mouth_wide", &params.mouth_wide, nullptr},
      {"gaze_x", &params.gaze_x, nullptr},
      {"gaze_y", &params.gaze_y, nullptr},
  };
  for (const Unit& unit : signed_units) {
    if (unit.name != name) continue;
    if (value < -1 || value > 1) return out_of_range(name, value, "-1..1");
    *unit.first = value;
    return params;
  }
  if (rig != nullptr) {
    const int index = rig->param_index(name);
    if (index >= kStandardParamCount) {
      const ParamRange& range = rig->params[index];
      if (value < range.min || value > range.max) {
        const std::string text = std::to_string(range.min) + ".." + std::to_string(range.max);
        return out_of_range(name, value, text.c_str());
      }
      params.extra.emplace_back(std::string(name), value);
      return params;
    }
  }
  for (const Unit& unit : units) {
    if (unit.name != name) continue;
    if (value < 0 || value > 1) return out_of_range(name, value, "0..1");
    *unit.first = value;
    if (unit.second != nullptr) *unit.second = value;
    return params;
  }
  return Error{
      "rig parameter '" + std::string(name) +
      "': unknown (expected yaw, pitch, roll, eye_open, eye_open_left, eye_open_right, "
      "brow, brow_left, brow_right, mouth_open, mouth_wide, smile, gaze_x, gaze_y, breath or "
      "one of the rig's free parameters)"};
}

}  // namespace toonface::avatar
