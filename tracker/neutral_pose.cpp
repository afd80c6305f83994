#include "tracker/neutral_pose.hpp"

#include <algorithm>

namespace toonface::tracker {

HeadPose NeutralPose::apply(HeadPose pose) {
  if (frames_ <= 0) return pose;
  if (static_cast<int>(samples_.size()) < frames_) {
    samples_.push_back(pose);
    if (static_cast<int>(samples_.size()) == frames_) {
      const auto median = [&](double HeadPose::*angle) {
        std::vector<double> v;
        for (const HeadPose& s : samples_) v.push_back(s.*angle);
        std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
        return v[v.size() / 2];
      };
      neutral_ = HeadPose{median(&HeadPose::yaw_deg), median(&HeadPose::pitch_deg),
                          median(&HeadPose::roll_deg)};
    }
  }
  pose.yaw_deg -= neutral_.yaw_deg;
  pose.pitch_deg -= neutral_.pitch_deg;
  pose.roll_deg -= neutral_.roll_deg;
  return pose;
}

}  // namespace toonface::tracker
