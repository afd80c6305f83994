#include "tracker/landmark_fitter.hpp"

#include <dlib/image_processing/shape_predictor.h>
#include <dlib/opencv.h>
#include <dlib/serialize.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <type_traits>

#include "common/check.hpp"
#include "common/file_read.hpp"
#include "tracker/model_cache.hpp"

namespace toonface::tracker {
namespace {

namespace fs = std::filesystem;

// The packed model, cached (see the header): "TFLMPACK", the format version,
// then the source file's identity, then the arrays in native byte order (a
// cache belongs to one machine).
constexpr char kPackMagic[8] = {'T', 'F', 'L', 'M', 'P', 'A', 'C', 'K'};
constexpr std::uint32_t kPackVersion = 1;

// The dlib file a cache was made from: a cache of another file, or of an
// older copy of this one, is not used.
struct SourceStamp {
  std::string path;  // canonical
  std::uint64_t size = 0;
  std::int64_t mtime_ns = 0;
  bool operator==(const SourceStamp&) const = default;
};

std::optional<SourceStamp> stamp_of(const std::string& model_path) {
  std::error_code ec;
  SourceStamp st;
  st.path = fs::canonical(model_path, ec).string();
  if (ec) return std::nullopt;
  st.size = fs::file_size(st.path, ec);
  if (ec) return std::nullopt;
  const auto t = fs::last_write_time(st.path, ec);
  if (ec) return std::nullopt;
  st.mtime_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  return st;
}

fs::path cache_file(const fs::path& dir, const SourceStamp& st) {
  return dir / (fs::path(st.path).filename().string() + "." +
                std::to_string(std::hash<std::string>{}(st.path) % 1000000007u) + ".tfpack");
}

template <typename T>
void put(std::ostream& out, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  out.write(reinterpret_cast<const char*>(&v), sizeof v);
}
template <typename T>
void put_vector(std::ostream& out, const std::vector<T>& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  put(out, static_cast<std::uint64_t>(v.size()));
  out.write(reinterpret_cast<const char*>(v.data()),
            static_cast<std::streamsize>(v.size() * sizeof(T)));
}
template <typename T>
bool get(std::istream& in, T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  return static_cast<bool>(in.read(reinterpret_cast<char*>(&v), sizeof v));
}
// `limit` guards against a corrupt length asking for gigabytes.
template <typename T>
bool get_vector(std::istream& in, std::vector<T>& v, std::uint64_t limit) {
  std::uint64_t n = 0;
  if (!get(in, n) || n > limit) return false;
  v.resize(n);
  return static_cast<bool>(
      in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T))));
}

// dlib's deserialize of a vector or a matrix resizes it to the count the
// file gives before it reads a single element, so a damaged model file of a
// few hundred bytes made it allocate and zero gigabytes before failing
// (fuzz/crashes/shape_predictor/). Every element takes at least one byte of
// the file, so a count above what is left of it is refused before anything
// is allocated. The format is dlib's: the containers are read level by level
// here, their elements (numbers, splits, points) by dlib. Throws
// dlib::serialization_error, as dlib's own reader does.
class BoundedReader {
 public:
  explicit BoundedReader(std::istream& in) : in_(in) {
    const std::streampos start = in.tellg();
    in.seekg(0, std::ios::end);
    end_ = in.tellg();
    in.seekg(start);
  }

  template <typename T, typename ReadOne>
  void vector(std::vector<T>& v, ReadOne read_one) {
    unsigned long n = 0;
    dlib::deserialize(n, in_);
    v.resize(bounded(n));
    for (T& item : v) read_one(item);
  }

  void column(dlib::matrix<float, 0, 1>& m) {
    long rows = 0, cols = 0;
    dlib::deserialize(rows, in_);
    dlib::deserialize(cols, in_);
    // dlib's newer format writes the sizes negated.
    if (rows < -std::numeric_limits<long>::max() || cols < -std::numeric_limits<long>::max() ||
        std::abs(cols) != 1)
      throw dlib::serialization_error("a column vector's sizes are wrong");
    m.set_size(static_cast<long>(bounded(static_cast<unsigned long>(std::abs(rows)))));
    for (long i = 0; i < m.size(); ++i) dlib::deserialize(m(i), in_);
  }

 private:
  unsigned long bounded(unsigned long n) {
    const std::streamoff at = in_.tellg();
    if (at < 0 || at > end_ || n > static_cast<unsigned long>(end_ - at))
      throw dlib::serialization_error("a count of " + std::to_string(n) +
                                      " is more than the file holds");
    return n;
  }

  std::istream& in_;
  std::streamoff end_ = 0;
};

}  // namespace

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
  bool from_cache = false;

  // False on any I/O failure.
  bool save_pack(std::ostream& out, const SourceStamp& st) const {
    out.write(kPackMagic, sizeof kPackMagic);
    put(out, kPackVersion);
    put_vector(out, std::vector<char>(st.path.begin(), st.path.end()));
    put(out, st.size);
    put(out, st.mtime_ns);
    put_vector(out, std::vector<float>(initial_shape.begin(), initial_shape.end()));
    put(out, static_cast<std::uint64_t>(packed.size()));
    for (size_t k = 0; k < packed.size(); ++k) {
      const Cascade& c = packed[k];
      put(out, c.trees);
      put(out, c.splits_per_tree);
      put_vector(out, std::vector<std::uint64_t>(anchor_idx[k].begin(), anchor_idx[k].end()));
      std::vector<float> d;
      for (const auto& v : deltas[k]) d.insert(d.end(), {v.x(), v.y()});
      put_vector(out, d);
      put_vector(out, c.splits);
      put_vector(out, c.leaf_scale);
      put_vector(out, c.leaves);
    }
    return static_cast<bool>(out);
  }

  // True when `file` is a complete, consistent pack of exactly `st`.
  bool load_pack(const fs::path& file, const SourceStamp& st) {
    // Anything but a regular file (a FIFO would block) is no cache.
    if (!check_regular_file(file.string(), kMaxDlibModelBytes, "cache file").ok()) return false;
    std::ifstream in(file, std::ios::binary);
    char magic[sizeof kPackMagic] = {};
    std::uint32_t version = 0;
    if (!in.read(magic, sizeof magic) || std::memcmp(magic, kPackMagic, sizeof magic) != 0 ||
        !get(in, version) || version != kPackVersion)
      return false;
    std::vector<char> path;
    SourceStamp found;
    if (!get_vector(in, path, 1 << 16) || !get(in, found.size) || !get(in, found.mtime_ns))
      return false;
    found.path.assign(path.begin(), path.end());
    if (!(found == st)) return false;
    std::vector<float> shape;
    std::uint64_t cascades = 0;
    if (!get_vector(in, shape, kDims) || shape.size() != kDims || !get(in, cascades) ||
        cascades == 0 || cascades > 100)
      return false;
    initial_shape.set_size(kDims);
    std::copy(shape.begin(), shape.end(), initial_shape.begin());
    constexpr std::uint64_t kLimit = 1u << 26;
    for (std::uint64_t k = 0; k < cascades; ++k) {
      Cascade c;
      std::vector<std::uint64_t> anchors;
      std::vector<float> d;
      if (!get(in, c.trees) || !get(in, c.splits_per_tree) || c.trees <= 0 || c.trees > kMaxTrees ||
          c.splits_per_tree <= 0 || c.splits_per_tree > 1023 || !get_vector(in, anchors, kLimit) ||
          !get_vector(in, d, kLimit) || d.size() != 2 * anchors.size() ||
          !get_vector(in, c.splits, kLimit) || !get_vector(in, c.leaf_scale, kLimit) ||
          !get_vector(in, c.leaves, kLimit))
        return false;
      const auto trees = static_cast<size_t>(c.trees);
      const auto leaves_per_tree = static_cast<size_t>(c.splits_per_tree) + 1;
      if (c.splits.size() != trees * (leaves_per_tree - 1) ||
          c.leaf_scale.size() != trees * leaves_per_tree ||
          c.leaves.size() != trees * leaves_per_tree * kDims)
        return false;
      for (const Split& sp : c.splits)
        if (sp.idx1 >= anchors.size() || sp.idx2 >= anchors.size()) return false;
      for (const std::uint64_t a : anchors)
        if (a >= kLandmarkCount) return false;
      anchor_idx.emplace_back(anchors.begin(), anchors.end());
      std::vector<dlib::vector<float, 2>> dv;
      for (size_t i = 0; i < anchors.size(); ++i) dv.emplace_back(d[2 * i], d[2 * i + 1]);
      deltas.push_back(std::move(dv));
      packed.push_back(std::move(c));
    }
    char extra = 0;
    return !in.read(&extra, 1);  // nothing after the last cascade
  }

  // Requires every tree of a cascade to be complete and of one depth (as
  // dlib's trainer makes them), and every index in range (a damaged file
  // must not make run() read out of bounds); false otherwise. Frees dlib's
  // copy.
  bool pack() {
    for (size_t k = 0; k < forests.size(); ++k) {
      const auto& forest = forests[k];
      if (forest.empty() || deltas[k].size() != anchor_idx[k].size()) return false;
      for (const unsigned long a : anchor_idx[k])
        if (a >= static_cast<unsigned long>(kLandmarkCount)) return false;
      Cascade c;
      c.trees = static_cast<int>(forest.size());
      c.splits_per_tree = static_cast<int>(forest.front().splits.size());
      if (c.trees > kMaxTrees) return false;
      for (const auto& tree : forest) {
        if (static_cast<int>(tree.splits.size()) != c.splits_per_tree ||
            tree.leaf_values.size() != tree.splits.size() + 1)
          return false;
        for (const auto& sp : tree.splits) {
          if (sp.idx1 >= anchor_idx[k].size() || sp.idx2 >= anchor_idx[k].size()) return false;
          c.splits.push_back({static_cast<std::uint32_t>(sp.idx1),
                              static_cast<std::uint32_t>(sp.idx2), sp.thresh});
        }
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
  if (Status file =
          check_regular_file(model_path, kMaxDlibModelBytes, "shape predictor model file");
      !file.ok())
    return file.error();
  const std::optional<SourceStamp> stamp = stamp_of(model_path);
  const std::optional<fs::path> dir = model_cache_dir();
  const std::optional<fs::path> cached =
      stamp && dir ? std::optional(cache_file(*dir, *stamp)) : std::nullopt;
  if (cached) {
    auto impl = std::make_unique<Impl>();
    if (impl->load_pack(*cached, *stamp)) {
      impl->from_cache = true;
      return LandmarkFitter(std::move(impl));
    }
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
    BoundedReader read(in);
    read.column(impl->initial_shape);
    read.vector(impl->forests, [&](std::vector<dlib::impl::regression_tree>& forest) {
      read.vector(forest, [&](dlib::impl::regression_tree& tree) {
        read.vector(tree.splits, [&](dlib::impl::split_feature& split) {
          deserialize(split, in);  // dlib's, found by argument-dependent lookup
        });
        read.vector(tree.leaf_values, [&](dlib::matrix<float, 0, 1>& leaf) { read.column(leaf); });
      });
    });
    read.vector(impl->anchor_idx, [&](std::vector<unsigned long>& anchors) {
      read.vector(anchors, [&](unsigned long& a) { dlib::deserialize(a, in); });
    });
    read.vector(impl->deltas, [&](std::vector<dlib::vector<float, 2>>& deltas) {
      read.vector(deltas, [&](dlib::vector<float, 2>& d) { dlib::deserialize(d, in); });
    });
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
  if (!impl->pack())
    return Error{model_path + ": shape predictor has incomplete trees or indices out of range"};
  // A cache that cannot be written only costs the next start its time.
  if (cached)
    write_cache_file(*cached, [&](std::ostream& out) { return impl->save_pack(out, *stamp); });
  return LandmarkFitter(std::move(impl));
}

Landmarks LandmarkFitter::fit(const cv::Mat& gray, const cv::Rect& box) const {
  TOONFACE_CHECK(gray.type() == CV_8UC1, "LandmarkFitter::fit needs an 8-bit grey image");
  return impl_->run(gray, box, impl_->initial_shape, 0);
}

bool LandmarkFitter::loaded_from_cache() const {
  return impl_->from_cache;
}

}  // namespace toonface::tracker
