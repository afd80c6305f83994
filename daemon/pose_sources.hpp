// Every head-pose source of the shared data as PoseSamples (tracker/
// pose_reference.hpp), for `toonface eval -m 10` and `toonface train pose`.
#pragma once

#include <string>
#include <vector>

#include "common/result.hpp"
#include "tracker/face_tracker.hpp"
#include "tracker/pose_reference.hpp"

namespace toonface::daemon {

// GENKI-4K (genki_dir = smile/genki4k): every usable crop with its label
// and split (tracker/genki.hpp). Blocks for ~10 s.
Result<std::vector<tracker::PoseSample>> genki_pose_samples(
    const std::string& genki_dir, const tracker::TrackerSettings& settings);

// The ten clips of video_dir/webcam and video_dir/ytf, each tracked from
// its first frame by a fresh tracker made from `settings`, on the frames
// trusted_clm_frames keeps (multi_face from frame 388, where its reference
// starts following the person in front). focal_px: PnP's camera,
// settings.focal_width_ratio x the image width. Blocks for ~1 min.
Result<std::vector<tracker::PoseSample>> clm_pose_samples(const std::string& video_dir,
                                                          const tracker::TrackerSettings& settings);

}  // namespace toonface::daemon
