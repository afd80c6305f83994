// The premium rig as the renderer draws it (avatar/vdfes/scene.hpp through
// avatar::Renderer) and its action shapes: at every key view its ink covers
// the drawn strokes (design 6: >= 90% within a 3 px band), and blink, brow
// raise and jaw open do what they say on their own components.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "avatar/renderer.hpp"
#include "avatar/rig.hpp"
#include "avatar/scene.hpp"
#include "avatar/vdfes/build/key_deformation.hpp"
#include "avatar/vdfes/poser.hpp"
#include "avatar/vdfes/view.hpp"
#include "tests/vdfes/kid_model.hpp"

namespace toonface::vdfes {
namespace {

using testing::vdfes::shipped_model_path;

// Whether (x, y) is inside the closed polyline (crossings of a ray to +x).
bool inside(const std::vector<Point2>& loop, double x, double y) {
  bool in = false;
  for (std::size_t i = 0, j = loop.size() - 1; i < loop.size(); j = i++) {
    const Point2 &a = loop[i], &b = loop[j];
    if ((a.y > y) != (b.y > y) && x < a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x)) in = !in;
  }
  return in;
}

std::vector<std::uint8_t> render(const avatar::Rig& rig, std::array<int, 3> ink, double yaw,
                                 double pitch) {
  avatar::RenderSettings settings;
  settings.ink_rgb = ink;
  auto renderer = avatar::Renderer::create(settings, rig);
  EXPECT_TRUE(renderer.ok()) << renderer.error().message;
  if (!renderer.ok()) return {};
  avatar::RigParams p;
  p.yaw_deg = yaw;
  p.pitch_deg = pitch;
  const ImageView image = renderer.value()->render(p);
  return {image.data, image.data + static_cast<std::size_t>(image.stride_bytes) * image.height_px};
}

TEST(PremiumRender, ItsInkCoversTheDrawnStrokesAtEveryKeyView) {
  auto rig = avatar::load_rig(shipped_model_path().string());
  ASSERT_TRUE(rig.ok()) << rig.error().message;
  ASSERT_NE(rig->premium, nullptr);
  const auto& kid = testing::vdfes::kid_model();
  ASSERT_FALSE(kid.sketches.sets.empty());
  const avatar::FrameLayout layout = avatar::layout_for(640, 480);
  const double band_px = 3.0 * 480 / 480;  // 3 px at a 480 px frame height
  for (const double lat : kid.sketches.character.latitudes_deg)
    for (const double lon : kid.sketches.character.longitudes_deg) {
      // The ink is what changes between two inks (everything else is the same
      // deterministic picture).
      const auto a = render(*rig, {255, 0, 255}, lon, -lat);
      const auto b = render(*rig, {0, 255, 0}, lon, -lat);
      ASSERT_EQ(a.size(), 640u * 480 * 4);
      std::vector<bool> ink(640 * 480);
      for (std::size_t i = 0; i < ink.size(); ++i) {
        int d = 0;
        for (int c = 0; c < 3; ++c) d += std::abs(int(a[4 * i + c]) - int(b[4 * i + c]));
        ink[i] = d > 60;
      }
      const auto strokes = strokes_at(kid.sketches, kid.sketches.sets.front(), {lat, lon});
      // A silhouette is a construction line of the model sheet, not an
      // outline, where a closed component drawn after it (over it, in the
      // sheet's painter's order: the hair's behind the face seen from below)
      // or its closed child (the skull's under the hair) covers it.
      const auto construction_line = [&](std::size_t stroke, double x, double y) {
        if (strokes[stroke].role != "silhouette") return false;
        for (std::size_t other = 0; other < strokes.size(); ++other) {
          if (other == stroke || strokes[other].role != "silhouette") continue;
          const Component* c = kid.sketches.character.find(strokes[other].component);
          const bool over = other > stroke || (c && c->parent == strokes[stroke].component);
          if (over && inside(strokes[other].points, x, y)) return true;
        }
        return false;
      };
      int samples = 0, covered = 0;
      for (std::size_t si = 0; si < strokes.size(); ++si) {
        const Stroke& s = strokes[si];
        const std::size_t n = s.points.size(), edges = s.closed ? n : n - 1;
        for (std::size_t e = 0; e < edges; ++e) {
          const Point2 p = s.points[e], q = s.points[(e + 1) % n];
          const double len_px = std::hypot(q.x - p.x, q.y - p.y) * layout.px_per_unit;
          const int steps = std::max(1, static_cast<int>(len_px));
          for (int k = 0; k < steps; ++k) {
            const double x = p.x + (q.x - p.x) * k / steps, y = p.y + (q.y - p.y) * k / steps;
            if (construction_line(si, x, y)) continue;
            const double px = layout.centre_x_px + x * layout.px_per_unit;
            const double py = layout.centre_y_px - y * layout.px_per_unit;
            bool hit = false;
            for (int dy = -3; dy <= 3 && !hit; ++dy)
              for (int dx = -3; dx <= 3 && !hit; ++dx) {
                if (dx * dx + dy * dy > band_px * band_px) continue;
                const int ix = static_cast<int>(std::lround(px)) + dx;
                const int iy = static_cast<int>(std::lround(py)) + dy;
                hit = ix >= 0 && iy >= 0 && ix < 640 && iy < 480 &&
                      ink[static_cast<std::size_t>(iy) * 640 + static_cast<std::size_t>(ix)];
              }
            ++samples;
            covered += hit;
          }
        }
      }
      ASSERT_GT(samples, 500);
      const double coverage = static_cast<double>(covered) / samples;
      std::printf("[ figures  ] lat %g lon %g: ink covers %.1f%% of %d stroke samples\n", lat, lon,
                  100 * coverage, samples);
      EXPECT_GE(coverage, 0.90) << "lat " << lat << " lon " << lon;
    }
}

// The projected (front view) area of a component's boundary loop.
double area(const Model& m, std::span<const float> v, const std::string& name) {
  for (const ModelComponent& c : m.components) {
    if (c.name != name) continue;
    double a = 0;
    for (std::size_t i = 0; i < c.boundary.size(); ++i) {
      const auto p = static_cast<std::size_t>(c.boundary[i]);
      const auto q = static_cast<std::size_t>(c.boundary[(i + 1) % c.boundary.size()]);
      a += v[3 * p] * v[3 * q + 1] - v[3 * q] * v[3 * p + 1];
    }
    return std::abs(a) / 2;
  }
  ADD_FAILURE() << "no component " << name;
  return 0;
}

// Its boundary's extent in y, and its mean y.
std::pair<double, double> height_and_middle(const Model& m, std::span<const float> v,
                                            const std::string& name) {
  for (const ModelComponent& c : m.components) {
    if (c.name != name) continue;
    double lo = 1e9, hi = -1e9, sum = 0;
    for (int i : c.boundary) {
      const double y = v[3 * static_cast<std::size_t>(i) + 1];
      lo = std::min(lo, y), hi = std::max(hi, y), sum += y;
    }
    return {hi - lo, sum / static_cast<double>(c.boundary.size())};
  }
  ADD_FAILURE() << "no component " << name;
  return {0, 0};
}

TEST(PremiumActions, EachDoesWhatItSaysOnItsOwnComponentsAtEveryLongitude) {
  auto loaded = read_model(shipped_model_path().string());
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  const Model& m = *loaded;
  ASSERT_EQ(m.actions.size(), 5u);
  // Each changes only the vertices of the components it lists.
  for (const ModelAction& a : m.actions) {
    std::set<int> mine;
    for (int c : a.components)
      for (int v = 0; v < m.components[static_cast<std::size_t>(c)].vertex_count; ++v)
        mine.insert(m.components[static_cast<std::size_t>(c)].first_vertex + v);
    for (int v : a.vertices) EXPECT_TRUE(mine.contains(v)) << a.name;
  }
  const auto weights = [&](const std::string& name, double w) {
    std::vector<double> out(m.actions.size(), 0.0);
    out[static_cast<std::size_t>(m.action_index(name))] = w;
    return out;
  };
  Poser poser(m);
  for (const double lon : {0.0, 20.0, 45.0}) {
    const std::vector<float> rest(poser.pose(0, lon).begin(), poser.pose(0, lon).end());
    // The shapes are in head coordinates: measured in the front view's x, y
    // whatever the longitude (the blend of the front and side shapes).
    for (const char* side : {"r", "l"}) {
      const std::string s = side;
      const auto closed = poser.pose(0, lon, weights("blink_" + s, 1));
      EXPECT_GE(area(m, closed, "lid_" + s), 0.85 * area(m, closed, "eye_" + s)) << s << " " << lon;
      EXPECT_LE(area(m, rest, "lid_" + s), 0.5 * area(m, rest, "eye_" + s)) << s << " " << lon;
      const auto raised = poser.pose(0, lon, weights("brow_raise_" + s, 1));
      EXPECT_GT(height_and_middle(m, raised, "brow_" + s).second,
                height_and_middle(m, rest, "brow_" + s).second + 0.02)
          << s << " " << lon;
      const std::string other = s == "r" ? "l" : "r";
      EXPECT_NEAR(height_and_middle(m, raised, "brow_" + other).second,
                  height_and_middle(m, rest, "brow_" + other).second, 1e-6);
    }
    const auto open = poser.pose(0, lon, weights("jaw_open", 1));
    EXPECT_GT(height_and_middle(m, open, "mouth").first,
              2 * height_and_middle(m, rest, "mouth").first)
        << lon;
  }
  // The left blink is the right one's mirror image.
  const auto r = poser.pose(0, 0, weights("blink_r", 1));
  const double right = area(m, r, "lid_r");
  const auto l = poser.pose(0, 0, weights("blink_l", 1));
  EXPECT_NEAR(area(m, l, "lid_l"), right, 0.01 * right);
}

// Its boundary's mean x, y (front view).
std::pair<double, double> middle(const Model& m, std::span<const float> v,
                                 const std::string& name) {
  for (const ModelComponent& c : m.components) {
    if (c.name != name) continue;
    double x = 0, y = 0;
    for (int i : c.boundary)
      x += v[3 * static_cast<std::size_t>(i)], y += v[3 * static_cast<std::size_t>(i) + 1];
    return {x / static_cast<double>(c.boundary.size()), y / static_cast<double>(c.boundary.size())};
  }
  ADD_FAILURE() << "no component " << name;
  return {0, 0};
}

// Whether every boundary point of `inner` lies inside `outer`'s boundary (front view).
bool within(const Model& m, std::span<const float> v, const std::string& inner,
            const std::string& outer) {
  std::vector<Point2> loop;
  const ModelComponent* in = nullptr;
  for (const ModelComponent& c : m.components) {
    if (c.name == outer)
      for (int i : c.boundary)
        loop.push_back(
            {v[3 * static_cast<std::size_t>(i)], v[3 * static_cast<std::size_t>(i) + 1]});
    if (c.name == inner) in = &c;
  }
  if (!in || loop.empty()) return false;
  for (int i : in->boundary)
    if (!inside(loop, v[3 * static_cast<std::size_t>(i)], v[3 * static_cast<std::size_t>(i) + 1]))
      return false;
  return true;
}

TEST(PremiumGaze, ThePupilsLookWhereThePersonLooksAndStayInTheirEyes) {
  auto loaded = read_model(shipped_model_path().string());
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  const Model& m = *loaded;
  Poser poser(m);
  const std::vector<float> rest(poser.pose(0, 0).begin(), poser.pose(0, 0).end());
  for (const char* side : {"l", "r"}) {
    const std::string pupil = std::string("pupil_") + side, eye = std::string("eye_") + side;
    const auto [x0, y0] = middle(m, rest, pupil);
    for (const auto& [gx, gy] :
         {std::pair{1.0, 0.0}, {-1.0, 0.0}, {0.0, 1.0}, {0.0, -1.0}, {1.0, 1.0}}) {
      const auto v = poser.pose(0, 0, {}, gx, gy);
      const auto [x, y] = middle(m, v, pupil);
      EXPECT_GT((x - x0) * gx + (y - y0) * gy, 0.015) << pupil << " gaze " << gx << "," << gy;
      EXPECT_TRUE(within(m, v, pupil, eye)) << pupil << " gaze " << gx << "," << gy;
      // Nothing else moves.
      EXPECT_NEAR(middle(m, v, eye).first, middle(m, rest, eye).first, 1e-9);
    }
  }
}

}  // namespace
}  // namespace toonface::vdfes
