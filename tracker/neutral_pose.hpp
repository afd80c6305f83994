// The user's neutral head pose: how they sit when they look at the screen,
// which is rarely straight into the camera.
#pragma once

#include <vector>

#include "tracker/face.hpp"

namespace toonface::tracker {

// Not thread-safe (the track thread owns it).
class NeutralPose {
 public:
  // frames <= 0: off, poses pass unchanged.
  explicit NeutralPose(int frames) : frames_(frames) {}

  // Takes the median yaw, pitch and roll of the first `frames` poses it is
  // given as the neutral pose, and returns each pose minus it (minus zero
  // until then: the first frames pass unchanged).
  HeadPose apply(HeadPose pose);

 private:
  int frames_;
  std::vector<HeadPose> samples_;
  HeadPose neutral_;
};

}  // namespace toonface::tracker
