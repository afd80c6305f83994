#include "tracker/landmark_fitter.hpp"

#include <dlib/image_processing/shape_predictor.h>
#include <dlib/opencv.h>
#include <dlib/serialize.h>

#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>

#include "common/check.hpp"

namespace toonface::tracker {

// dlib::shape_predictor's members, read from its file in its own order
// (dlib keeps them private), so the trees can be repacked (below) and the
// points kept sub-pixel (dlib rounds them to integers, which added a fifth
// of the still-face jitter). The regression is dlib's, step for step.
struct LandmarkFitter::Impl {
  dlib::matrix<float, 0, 1> initial_shape;
  std::vector<std::vector<dlib::impl::regression_tree>> forests;
  std::vector<std::vector<unsigned long>> anchor_idx;
  std::vector<std::vector<dlib::vector<float, 2>>> deltas;

  // The trees repacked flat for the frame loop: dlib keeps every leaf in
  // its own heap block, and the ~7,500 leaves a fit reads (4 MB) are then
  // scattered over the 100 MB model. Packed, a fit takes 1.4-1.6 ms instead
  // of 2.7 ms (`toonface bench`, one core of this AMD EPYC VM).
  struct Split {
    std::uint32_t idx1, idx2;
    float thresh;
  };
  struct Cascade {
    int trees = 0, splits_per_tree = 0;
    std::vector<Split> splits;  // [tree][split]
    std::vector<float> leaves;  // [tree][leaf][2 * kLandmarkCount]
  };
  std::vector<Cascade> packed;

  // Requires every tree of a cascade to be complete and of one depth (as
  // dlib's trainer makes them); false otherwise. Frees dlib's copy.
  bool pack() {
    for (const auto& forest : forests) {
      if (forest.empty()) return false;
      Cascade c;
      c.trees = static_cast<int>(forest.size());
      c.splits_per_tree = static_cast<int>(forest.front().splits.size());
      for (const auto& tree : forest) {
        if (static_cast<int>(tree.splits.size()) != c.splits_per_tree ||
            tree.leaf_values.size() != tree.splits.size() + 1)
          return false;
        for (const auto& leaf : tree.leaf_values)
          if (leaf.size() != 2 * kLandmarkCount) return false;
        for (const auto& sp : tree.splits)
          c.splits.push_back({static_cast<std::uint32_t>(sp.idx1),
                              static_cast<std::uint32_t>(sp.idx2), sp.thresh});
        for (const auto& leaf : tree.leaf_values)
          c.leaves.insert(c.leaves.end(), leaf.begin(), leaf.end());
      }
      packed.push_back(std::move(c));
    }
    forests.clear();
    forests.shrink_to_fit();
    return true;
  }

  Landmarks run(const cv::Mat& gray, const cv::Rect& box, dlib::matrix<float, 0, 1> shape,
                size_t first_cascade) const {
    const dlib::cv_image<unsigned char> image(gray);
    const dlib::rectangle rect(box.x, box.y, box.x + box.width - 1, box.y + box.height - 1);
    std::vector<float> feature_pixel_values;
    constexpr int kDims = 2 * kLandmarkCount;
    float* out = &shape(0);
    for (size_t iter = first_cascade; iter < packed.size(); ++iter) {
      dlib::impl::extract_feature_pixel_values(image, rect, shape, initial_shape, anchor_idx[iter],
                                               deltas[iter], feature_pixel_values);
      const Cascade& c = packed[iter];
      const float* f = feature_pixel_values.data();
      for (int t = 0; t < c.trees; ++t) {
        const Split* sp = &c.splits[static_cast<size_t>(t * c.splits_per_tree)];
        int i = 0;
        while (i < c.splits_per_tree)
          i = f[sp[i].idx1] - f[sp[i].idx2] > sp[i].thresh ? 2 * i + 1 : 2 * i + 2;
        const float* leaf = &c.leaves[(static_cast<size_t>(t) * (c.splits_per_tree + 1) +
                                       static_cast<size_t>(i - c.splits_per_tree)) *
                                      kDims];
        for (int d = 0; d < kDims; ++d) out[d] += leaf[d];
      }
    }
    const dlib::point_transform_affine to_image = dlib::impl::unnormalizing_tform(rect);
    Landmarks landmarks;
    for (int i = 0; i < kLandmarkCount; ++i) {
      const dlib::vector<float, 2> q =
          to_image(dlib::impl::location(shape, static_cast<unsigned long>(i)));
      landmarks.points_px[static_cast<size_t>(i)] = cv::Point2f(q.x(), q.y());
    }
    return landmarks;
  }
};

LandmarkFitter::LandmarkFitter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LandmarkFitter::~LandmarkFitter() = default;
LandmarkFitter::LandmarkFitter(LandmarkFitter&&) noexcept = default;
LandmarkFitter& LandmarkFitter::operator=(LandmarkFitter&&) noexcept = default;

Result<LandmarkFitter> LandmarkFitter::load(const std::string& model_path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(model_path, ec)) {
    return Error{model_path + ": shape predictor model file not found"};
  }
  auto impl = std::make_unique<Impl>();
  try {
    std::ifstream in(model_path, std::ios::binary);
    int version = 0;
    dlib::deserialize(version, in);
    if (version != 1) {
      return Error{model_path + ": shape predictor format version " + std::to_string(version) +
                   ", expected 1"};
    }
    dlib::deserialize(impl->initial_shape, in);
    dlib::deserialize(impl->forests, in);
    dlib::deserialize(impl->anchor_idx, in);
    dlib::deserialize(impl->deltas, in);
  } catch (const std::exception& e) {
    // dlib's messages span several lines; the first one says what broke.
    std::string what = e.what();
    what = what.substr(0, what.find('\n'));
    return Error{model_path + ": not a dlib shape predictor model (" + what + ")"};
  }
  const long parts = impl->initial_shape.size() / 2;
  if (parts != kLandmarkCount) {
    return Error{model_path + ": shape predictor has " + std::to_string(parts) +
                 " points, expected " + std::to_string(kLandmarkCount)};
  }
  if (impl->forests.empty() || impl->anchor_idx.size() != impl->forests.size() ||
      impl->deltas.size() != impl->forests.size()) {
    return Error{model_path + ": shape predictor's cascades are inconsistent"};
  }
  if (!impl->pack()) return Error{model_path + ": shape predictor has incomplete trees"};
  return LandmarkFitter(std::move(impl));
}

Landmarks LandmarkFitter::fit(const cv::Mat& gray, const cv::Rect& box) const {
  TOONFACE_CHECK(gray.type() == CV_8UC1, "LandmarkFitter::fit needs an 8-bit grey image");
  return impl_->run(gray, box, impl_->initial_shape, 0);
}

}  // namespace toonface::tracker
