// The premium model (avatar/vdfes/model.hpp, poser.hpp; built by
// avatar/vdfes/build/model_build.hpp): the shipped file is the kid rebuilt,
// bad files are refused one line each, and the poser is exact at keys,
// continuous across cells, clamped beyond the grid and mirror-symmetric.
#include "avatar/vdfes/model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "avatar/vdfes/build/base_model.hpp"
#include "avatar/vdfes/poser.hpp"
#include "common/file_read.hpp"
#include "tests/vdfes/kid_model.hpp"

namespace toonface::vdfes {
namespace {

using testing::vdfes::kid_built_model;

std::string shipped_bytes() {
  auto bytes = read_regular_file(testing::vdfes::shipped_model_path().string(), 64 << 20, "model");
  EXPECT_TRUE(bytes.ok()) << bytes.error().message;
  return bytes.ok() ? *bytes : std::string();
}

// `bytes` with its checksum made right again after an edit.
std::string rechecksummed(std::string bytes) {
  const std::uint64_t sum = fnv1a64(std::string_view(bytes).substr(0, bytes.size() - 8));
  std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
  return bytes;
}

void expect_refused(const std::string& bytes, const std::string& phrase) {
  auto model = parse_model(bytes, "broken.vdfes");
  ASSERT_FALSE(model.ok()) << "accepted; expected: " << phrase;
  EXPECT_NE(model.error().message.find("broken.vdfes: "), std::string::npos)
      << model.error().message;
  EXPECT_NE(model.error().message.find(phrase), std::string::npos) << model.error().message;
  EXPECT_EQ(model.error().message.find('\n'), std::string::npos);  // one line
}

TEST(ModelFile, TheShippedModelIsTheKidRebuiltByteForByte) {
  const Model& built = kid_built_model();
  ASSERT_FALSE(built.components.empty());
  EXPECT_TRUE(serialize_model(built) == shipped_bytes())
      << "models/rigs/premium_kid.vdfes is not what the sources build: rebuild it with\n"
         "  build/daemon/toonface vdfes build models/vdfes/kid -o models/rigs/premium_kid.vdfes";
  // Provenance: the template and every set's SVG, by hash.
  ASSERT_EQ(built.provenance.size(), 5u);
  EXPECT_EQ(built.provenance.front().first, "template.json");
  EXPECT_EQ(built.provenance.front().second.size(), 16u);
}

TEST(ModelFile, RoundTripsThroughItsBytes) {
  const std::string bytes = shipped_bytes();
  auto model = parse_model(bytes, "premium_kid.vdfes");
  ASSERT_TRUE(model.ok()) << model.error().message;
  EXPECT_EQ(model->character, "kid");
  EXPECT_EQ(model->keys.size(), 15u);
  EXPECT_EQ(model->actions.size(), 5u);  // blink, brow raise (each side), jaw open
  EXPECT_TRUE(serialize_model(*model) == bytes);
}

TEST(ModelFile, ATruncatedFileIsRefused) {
  const std::string bytes = shipped_bytes();
  expect_refused(bytes.substr(0, bytes.size() - 1000), "checksum");
  expect_refused(bytes.substr(0, 12), "truncated");
}

TEST(ModelFile, AnotherVersionIsRefused) {
  std::string bytes = shipped_bytes();
  const std::uint32_t version = kModelVersion + 1;
  std::memcpy(bytes.data() + 8, &version, 4);
  expect_refused(rechecksummed(bytes), "version 2, expected 1");
}

TEST(ModelFile, AnotherKindOfFileIsRefused) {
  expect_refused(std::string(1000, 'x'), "not a VDFES model file");
}

TEST(ModelFile, AChecksumMismatchIsRefused) {
  std::string bytes = shipped_bytes();
  bytes[bytes.size() / 2] ^= 0x10;
  expect_refused(bytes, "checksum mismatch");
}

TEST(ModelFile, CountsThatDisagreeWithTheBytesAreRefused) {
  std::string bytes = shipped_bytes();
  auto model = parse_model(bytes, "premium_kid.vdfes");
  ASSERT_TRUE(model.ok()) << model.error().message;
  const std::string n = std::to_string(model->vertex_count),
                    more = std::to_string(model->vertex_count + 1);
  const std::string from = "\"vertices\":" + n;
  const auto at = bytes.find(from);
  ASSERT_NE(at, std::string::npos);
  bytes.replace(at, from.size(), "\"vertices\":" + more);
  expect_refused(rechecksummed(bytes), "hold " + n + " vertices, not " + more);
}

TEST(ModelFile, AnIndexOutOfRangeIsRefused) {
  std::string bytes = shipped_bytes();
  std::uint32_t header = 0;
  std::memcpy(&header, bytes.data() + 12, 4);
  const std::int32_t bad = 1 << 24;  // the skull's first triangle's first vertex
  std::memcpy(bytes.data() + 16 + header, &bad, 4);
  expect_refused(rechecksummed(bytes), "triangle index 16777216 is not one of its vertices");
}

TEST(ModelFile, AHeaderThatIsNotJsonIsRefused) {
  std::string bytes = shipped_bytes();
  bytes[16] = '[';
  bytes[17] = '[';
  expect_refused(rechecksummed(bytes), "the header is not JSON");
}

// The poser's tests read the shipped model (ModelFile.TheShippedModelIsThe
// KidRebuiltByteForByte ties it to the sources; building it takes 4 s).
const Model& shipped_model() {
  static const Model model = [] {
    auto m = read_model(testing::vdfes::shipped_model_path().string());
    EXPECT_TRUE(m.ok()) << m.error().message;
    return m.ok() ? std::move(m).value() : Model{};
  }();
  return model;
}

TEST(Poser, ExactAtEveryKeyView) {
  const Model& m = shipped_model();
  ASSERT_FALSE(m.keys.empty());
  Poser poser(m);
  for (std::size_t i = 0; i < m.latitudes_deg.size(); ++i)
    for (std::size_t j = 0; j < m.longitudes_deg.size(); ++j) {
      const auto v = poser.pose(m.latitudes_deg[i], m.longitudes_deg[j]);
      const auto& key = m.keys[m.key_index(i, j)];
      ASSERT_EQ(v.size(), key.size());
      EXPECT_TRUE(std::equal(v.begin(), v.end(), key.begin())) << i << " " << j;
    }
}

TEST(Poser, ContinuousAcrossCellsAndClampedBeyondTheGrid) {
  const Model& m = shipped_model();
  ASSERT_FALSE(m.keys.empty());
  Poser poser(m);
  // A sweep of the yaw from -50 to 50 deg in 0.05 deg steps: no vertex moves
  // by more per step than its keys' difference across that cell allows.
  for (const double lat : {0.0, 15.0}) {
    std::vector<float> last;
    double worst_ratio = 0;
    for (int k = 0; k <= 2000; ++k) {
      const double lon = -50 + 0.05 * k;
      const auto v = poser.pose(lat, lon);
      if (!last.empty()) {
        const AxisWeights w = axis_weights(m.longitudes_deg, lon - 0.025);
        const double cell = m.longitudes_deg[w.hi] - m.longitudes_deg[w.lo];
        const AxisWeights la = axis_weights(m.latitudes_deg, lat);
        for (std::size_t i = 0; i < v.size(); i += 5) {  // every fifth coordinate: 0.4 s, not 2
          double allowed = 0;  // the key difference across the cell, at either latitude
          for (const std::size_t row : {la.lo, la.hi})
            allowed = std::max<double>(allowed, std::abs(m.keys[m.key_index(row, w.hi)][i] -
                                                         m.keys[m.key_index(row, w.lo)][i]));
          allowed *= 0.05 / cell;
          // Float keys: a vertex that barely moves is all rounding.
          const double step = std::abs(v[i] - last[i]);
          if (allowed > 1e-5) worst_ratio = std::max(worst_ratio, (step - 1e-6) / allowed);
        }
      }
      last.assign(v.begin(), v.end());
    }
    EXPECT_LE(worst_ratio, 1.0 + 1e-3) << "latitude " << lat;
  }
  // Beyond the grid the edge keys hold.
  const std::vector<float> edge(poser.pose(0, 90).begin(), poser.pose(0, 90).end());
  const auto beyond = poser.pose(0, 130);
  EXPECT_TRUE(std::equal(edge.begin(), edge.end(), beyond.begin()));
  const std::vector<float> top(poser.pose(30, 0).begin(), poser.pose(30, 0).end());
  const auto above = poser.pose(60, 0);
  EXPECT_TRUE(std::equal(top.begin(), top.end(), above.begin()));
}

TEST(Poser, MirrorSymmetricAcrossTheMidPlane) {
  const Model& m = shipped_model();
  ASSERT_FALSE(m.keys.empty());
  const double px = 480.0 / 2.55;  // the measures' 480 px frame height over the box's
  Poser right(m), left(m);
  double worst_px = 0;
  for (const double lat : {-20.0, 0.0, 25.0})
    for (const double lon : {10.0, 30.0, 60.0, 80.0}) {
      const auto a = right.pose(lat, lon);
      const auto b = left.pose(lat, -lon);
      // Each vertex of the view's mirror image against the surface of the
      // same component (its partner's for a pair) at the mirrored view.
      for (const ModelComponent& c : m.components) {
        const ModelComponent* partner = &c;
        for (const ModelComponent& o : m.components) {
          const bool pair =
              (c.name.ends_with("_l") && o.name == c.name.substr(0, c.name.size() - 2) + "_r") ||
              (c.name.ends_with("_r") && o.name == c.name.substr(0, c.name.size() - 2) + "_l");
          if (pair) partner = &o;
        }
        // The partner's posed surface at the mirrored view.
        Mesh surface;
        for (int j = partner->first_vertex; j < partner->first_vertex + partner->vertex_count; ++j)
          surface.vertices.emplace_back(b[3 * j], b[3 * j + 1], b[3 * j + 2]);
        for (const auto& t : partner->triangles)
          surface.triangles.push_back({t[0] - partner->first_vertex, t[1] - partner->first_vertex,
                                       t[2] - partner->first_vertex});
        double component_worst = 0;
        for (int i = c.first_vertex; i < c.first_vertex + c.vertex_count; i += 5)
          component_worst = std::max(component_worst,
                                     attach(surface, {-a[3 * i], a[3 * i + 1], a[3 * i + 2]}).gap);
        if (component_worst * px > 2)
          std::printf("  %s lat %g lon %g: %.2f px\n", c.name.c_str(), lat, lon,
                      component_worst * px);
        worst_px = std::max(worst_px, component_worst * px);
      }
    }
  std::printf("[ figures  ] mirror symmetry: worst vertex %.2f px from its mirror image\n",
              worst_px);
  EXPECT_LT(worst_px, 2.0);
}

}  // namespace
}  // namespace toonface::vdfes
