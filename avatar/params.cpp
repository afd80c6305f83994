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

Result<RigParams> apply_param(RigParams params, std::string_view name, double value) {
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
      {"eye_open_right", &params.eye_open_right, nullptr},
      {"eye_open", &params.eye_open_left, &params.eye_open_right},
      {"brow_left", &params.brow_left, nullptr},
      {"brow_right", &params.brow_right, nullptr},
      {"brow", &params.brow_left, &params.brow_right},
      {"mouth_open", &params.mouth_open, nullptr},
      {"smile", &params.smile, nullptr},
  };
  for (const Unit& unit : units) {
    if (unit.name != name) continue;
    if (value < 0 || value > 1) return out_of_range(name, value, "0..1");
    *unit.first = value;
    if (unit.second != nullptr) *unit.second = value;
    return params;
  }
  return Error{"rig parameter '" + std::string(name) +
               "': unknown (expected yaw, pitch, roll, eye_open, eye_open_left, eye_open_right, "
               "brow, brow_left, brow_right, mouth_open or smile)"};
}

}  // namespace toonface::avatar
