#include "avatar/params.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace toonface::avatar {
namespace {

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

struct Range {
  double min;
  double max;
};

// One name of kParamNames, or a name for both sides (eye_open, brow).
struct Named {
  std::string_view name;
  double RigParams::*field;
  int index;
  double RigParams::*other_field = nullptr;
  int other_index = -1;
};

constexpr Named kNamed[] = {
    {"yaw", &RigParams::yaw_deg, kYaw},
    {"pitch", &RigParams::pitch_deg, kPitch},
    {"roll", &RigParams::roll_deg, kRoll},
    {"eye_open_left", &RigParams::eye_open_left, kEyeOpenL},
    {"eye_open_right", &RigParams::eye_open_right, kEyeOpenR},
    {"eye_open", &RigParams::eye_open_left, kEyeOpenL, &RigParams::eye_open_right, kEyeOpenR},
    {"brow_left", &RigParams::brow_left, kBrowL},
    {"brow_right", &RigParams::brow_right, kBrowR},
    {"brow", &RigParams::brow_left, kBrowL, &RigParams::brow_right, kBrowR},
    {"mouth_open", &RigParams::mouth_open, kMouthOpen},
    {"mouth_wide", &RigParams::mouth_wide, kMouthWide},
    {"smile", &RigParams::smile, kSmile},
    {"gaze_x", &RigParams::gaze_x, kGazeX},
    {"gaze_y", &RigParams::gaze_y, kGazeY},
    {"breath", &RigParams::breath, kBreath},
};

bool is_angle(int index) {
  return index == kYaw || index == kPitch || index == kRoll;
}

// What RigParams can hold, for a parameter without a rig.
Range unbound_range(int index) {
  if (is_angle(index)) return {-90, 90};
  if (index == kMouthWide || index == kGazeX || index == kGazeY) return {-1, 1};
  return {0, 1};
}

// What `rig` draws: beyond it, the renderer clamps.
Range rig_range(const Rig& rig, int index) {
  Range r{rig.params[static_cast<std::size_t>(index)].min,
          rig.params[static_cast<std::size_t>(index)].max};
  const double head = index == kYaw ? rig.max_yaw_deg : index == kPitch ? rig.max_pitch_deg : 0;
  if (head > 0) r = {std::max(r.min, -head), std::min(r.max, head)};
  return r;
}

}  // namespace

Result<RigParams> apply_param(RigParams params, std::string_view name, double value,
                              const Rig* rig) {
  const std::string quoted = "rig parameter '" + std::string(name) + "'";
  if (!std::isfinite(value)) return Error{quoted + ": value is not a finite number"};
  const auto check = [&](Range r, const char* unit) -> std::optional<Error> {
    if (value >= r.min && value <= r.max) return std::nullopt;
    std::string where = rig != nullptr ? " (what rig '" + rig->name + "' draws)" : "";
    return Error{quoted + ": " + number(value) + " is outside " + number(r.min) + ".." +
                 number(r.max) + unit + where};
  };
  for (const Named& n : kNamed) {
    if (n.name != name) continue;
    Range r = rig != nullptr ? rig_range(*rig, n.index) : unbound_range(n.index);
    if (n.other_index >= 0) {
      const Range o =
          rig != nullptr ? rig_range(*rig, n.other_index) : unbound_range(n.other_index);
      r = {std::max(r.min, o.min), std::min(r.max, o.max)};
    }
    if (auto bad = check(r, is_angle(n.index) ? " degrees" : "")) return *bad;
    params.*n.field = value;
    if (n.other_field != nullptr) params.*n.other_field = value;
    return params;
  }
  if (rig != nullptr) {
    const int index = rig->param_index(name);
    if (index >= kStandardParamCount) {
      const ParamRange& range = rig->params[static_cast<std::size_t>(index)];
      if (auto bad = check({range.min, range.max}, "")) return *bad;
      params.extra.emplace_back(std::string(name), value);
      return params;
    }
  }
  for (int i = 0; i < kStandardParamCount; ++i) {
    if (kStandardParamNames[static_cast<std::size_t>(i)] == name)
      return Error{quoted + ": that is a rig file's key; the parameter is " +
                   std::string(kParamNames[static_cast<std::size_t>(i)])};
  }
  return Error{quoted +
               ": unknown (expected yaw, pitch, roll, eye_open, eye_open_left, eye_open_right, "
               "brow, brow_left, brow_right, mouth_open, mouth_wide, smile, gaze_x, gaze_y, "
               "breath or one of the rig's free parameters)"};
}

}  // namespace toonface::avatar
