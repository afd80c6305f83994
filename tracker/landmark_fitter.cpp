#include "tracker/landmark_fitter.hpp"

#include <dlib/image_processing/shape_predictor.h>
#include <dlib/opencv.h>
#include <dlib/serialize.h>

#include <algorithm>
#include <array>
#include <cmath>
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
  static constexpr int kDims = 2 * kLandmarkCount;
  static constexpr int kMaxTrees = 1024;  // dlib's 68-point model has 500 per cascade

  dlib::matrix<float, 0, 1> initial_shape;
  std::vector<std::vector<dlib::impl::regression_tree>> forests;
  std::vector<std::vector<unsigned long>> anchor_idx;
  std::vector<std::vector<dlib::vector<float, 2>>> deltas;

  // The trees repacked flat for the frame loop. dlib keeps every leaf in its
  // own heap block; a fit reads ~7,500 of the 120,000 leaves, and between two
  // fits the renderer and encoder have pushed them out of the caches, so a
  // fit is bound by fetching leaves from memory. Three changes, measured cold
  // (caches flushed between fits, one core of this AMD EPYC VM): flat float
  // leaves 2.9 ms (dlib's own 2.7 ms warm); fetched ahead, in a first pass
  // over the trees that only finds the leaves, 1.2-1.6 ms; as 16-bit
  // integers, 0.8 ms.
  struct Split {
    std::uint32_t idx1, idx2;
    float thresh;
  };
  struct Cascade {
    int trees = 0, splits_per_tree = 0;
    std::vector<Split> splits;  // [tree][split]
    // [tree][leaf][2 * kLandmarkCount] = leaf_scale[tree][leaf] * value.
    // One scale per leaf: one per cascade (its largest value / 32767) moved
    // the fitted points by 0.19 px on a 190 px face; per leaf, by 0.0004 px,
    // as much as summing the floats in another order does.
    std::vector<std::int16_t> leaves;
    std::vector<float> leaf_scale;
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
      if (c.trees > kMaxTrees) return false;
      for (const auto& tree : forest) {
        if (static_cast<int>(tree.splits.size()) != c.splits_per_tree ||
            tree.leaf_values.size() != tree.splits.size() + 1)
          return false;
        for (const auto& sp : tree.splits)
          c.splits.push_back({static_cast<std::uint32_t>(sp.idx1),
                              static_cast<std::uint32_t>(sp.idx2), sp.thresh});
        for (const auto& leaf : tree.leaf_values) {
          if (leaf.size() != kDims) return false;
          float largest = 0;
          for (const float v : leaf) largest = std::max(largest, std::abs(v));
          const float scale = largest > 0 ? largest / 32767.0f : 1.0f;
          c.leaf_scale.push_back(scale);
          for (const float v : leaf)
            c.leaves.push_back(static_cast<std::int16_t>(std::lround(v / scale)));
        }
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
    float* out = &shape(0);
    for (size_t iter = first_cascade; iter < packed.size(); ++iter) {
      dlib::impl::extract_feature_pixel_values(image, rect, shape, initial_shape, anchor_idx[iter],
                                               deltas[iter], feature_pixel_values);
      const Cascade& c = packed[iter];
      const float* f = feature_pixel_values.data();
      // First pass: find every tree's leaf and start fetching it; the leaves
      // do not depend on each other, only on this cascade's pixel values.
      std::array<size_t, kMaxTrees> leaf_index;
      for (int t = 0; t < c.trees; ++t) {
        const Split* sp = &c.splits[static_cast<size_t>(t * c.splits_per_tree)];
        int i = 0;
        while (i < c.splits_per_tree)
          i = 2 * i + 2 - (f[sp[i].idx1] - f[sp[i].idx2] > sp[i].thresh ? 1 : 0);
        const size_t leaf = static_cast<size_t>(t) * static_cast<size_t>(c.splits_per_tree + 1) +
                            static_cast<size_t>(i - c.splits_per_tree);
        leaf_index[static_cast<size_t>(t)] = leaf;
        const auto* bytes = reinterpret_cast<const char*>(&c.leaves[leaf * kDims]);
        for (size_t b = 0; b < kDims * sizeof(std::int16_t); b += 64) __builtin_prefetch(bytes + b);
      }
      std::array<float, kDims> sum{};
      for (int t = 0; t < c.trees; ++t) {
        const size_t leaf = leaf_index[static_cast<size_t>(t)];
        const std::int16_t* values = &c.leaves[leaf * kDims];
        const float scale = c.leaf_scale[leaf];
        for (int d = 0; d < kDims; ++d)
          sum[static_cast<size_t>(d)] += scale * static_cast<float>(values[d]);
      }
      for (int d = 0; d < kDims; ++d) out[d] += sum[static_cast<size_t>(d)];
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
