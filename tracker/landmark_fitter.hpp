// dlib's 68-point ensemble-of-regression-trees shape predictor (Kazemi &
// Sullivan 2014), its trees repacked for speed (landmark_fitter.cpp).
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>

#include "common/result.hpp"
#include "tracker/face.hpp"

namespace toonface::tracker {

class LandmarkFitter {
 public:
  // Errors name the file: missing, not a dlib shape predictor, or not a
  // 68-point model.
  // Parsing dlib's 100 MB file takes 0.8 s here and ~30 s in the emulated
  // test guest, so the packed trees are cached: in $CACHE_DIRECTORY (set by
  // systemd's CacheDirectory=), else $XDG_CACHE_HOME/toonface, else
  // ~/.cache/toonface. A cache is used only if it is complete, of this
  // format version, and made from this file at its current size and time;
  // otherwise the model is parsed and the cache rewritten. A cache that cannot
  // be written is not an error. Safe to call from several processes at once
  // (the cache is renamed into place).
  static Result<LandmarkFitter> load(const std::string& model_path);

  ~LandmarkFitter();
  LandmarkFitter(LandmarkFitter&&) noexcept;
  LandmarkFitter& operator=(LandmarkFitter&&) noexcept;

  // Requires gray.type() == CV_8UC1. `box` is a face box as dlib's HOG
  // detector draws it (the predictor was trained on those); it may extend
  // past the image. Thread-safe for concurrent calls (const, no scratch).
  Landmarks fit(const cv::Mat& gray, const cv::Rect& box) const;

  // Whether load() read the cache rather than dlib's file.
  bool loaded_from_cache() const;

 private:
  struct Impl;
  explicit LandmarkFitter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace toonface::tracker
