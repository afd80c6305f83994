// The portrait's descriptors, organ library, match model and composition
// (portrait/), on the real 300-W faces of ../shared/data/landmarks.
#include "portrait/portrait.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>

#include "avatar/rig.hpp"
#include "portrait/colours.hpp"
#include "portrait/compose.hpp"
#include "portrait/descriptors.hpp"
#include "portrait/face_stats.hpp"
#include "portrait/match.hpp"
#include "portrait/organ_library.hpp"
#include "tests/portrait/shipped_models.hpp"
#include "tests/support/data_dir.hpp"
#include "tracker/shape_model.hpp"

namespace toonface::portrait {
namespace {

namespace fs = std::filesystem;

FacePoints points_of(const tracker::Landmarks& l) {
  FacePoints p;
  for (int i = 0; i < kFacePointCount; ++i) p[i] = {l.points_px[i].x, l.points_px[i].y};
  return p;
}

// The frontal annotated faces of landmarks/afw: the faces a portrait takes.
std::vector<FacePoints> frontal_afw() {
  std::vector<FacePoints> out;
  const std::string dir = testing::data_path("landmarks/afw");
  if (dir.empty()) return out;
  auto shapes = tracker::read_pts_folders({dir});
  EXPECT_TRUE(shapes.ok()) << shapes.error().message;
  if (!shapes.ok()) return out;
  for (const auto& l : *shapes) {
    const FacePoints p = points_of(l);
    if (!why_not_portrait(p)) out.push_back(p);
  }
  return out;
}

FacePoints transformed(const FacePoints& f, double scale, double angle_deg, Point shift) {
  const double a = angle_deg * std::numbers::pi / 180, c = std::cos(a), s = std::sin(a);
  FacePoints out;
  for (int i = 0; i < kFacePointCount; ++i)
    out[i] = {scale * (c * f[i].x - s * f[i].y) + shift.x,
              scale * (s * f[i].x + c * f[i].y) + shift.y};
  return out;
}

// The points scaled about their own centre by (sx, sy) (callers pass a face
// in its own frame: x along the eye line).
FacePoints scaled_organ(const FacePoints& f, std::vector<int> indices, double sx, double sy) {
  Point c;
  for (int i : indices) c.x += f[i].x / indices.size(), c.y += f[i].y / indices.size();
  FacePoints out = f;
  for (int i : indices) out[i] = {c.x + sx * (f[i].x - c.x), c.y + sy * (f[i].y - c.y)};
  return out;
}

std::vector<int> range(int first, int last) {
  std::vector<int> v;
  for (int i = first; i <= last; ++i) v.push_back(i);
  return v;
}

std::map<std::string, std::string> chosen(const FacePoints& f) {
  std::map<std::string, std::string> out;
  for (const OrganChoice& c : match_organs(library(), stats(), f, nullptr, {}))
    out[c.organ_class] = c.variant;
  return out;
}

double variant_value(const std::string& organ_class, const std::string& variant, int descriptor) {
  return library().of(organ_class).find(variant)->descriptor[descriptor];
}

TEST(Descriptors, DoNotChangeWithTheFacesSizePlaceRollOrMirrorImage) {
  const auto faces = frontal_afw();
  ASSERT_GE(faces.size(), 50u);
  for (std::size_t k = 0; k < faces.size(); k += 17) {
    const FacePoints& f = faces[k];
    const FacePoints moved = transformed(f, 0.37, 23, {500, -80});
    const FacePoints mirror = mirrored(f);
    for (Organ organ : kOrgans) {
      const auto a = describe(organ, f), b = describe(organ, moved), m = describe(organ, mirror);
      ASSERT_TRUE(a && b && m);
      for (std::size_t i = 0; i < a->size(); ++i) {
        EXPECT_NEAR((*a)[i], (*b)[i], 1e-6 * std::max(1.0, std::abs((*a)[i])))
            << organ_name(organ) << "." << descriptor_names(organ)[i];
        EXPECT_NEAR((*a)[i], (*m)[i], 1e-6 * std::max(1.0, std::abs((*a)[i])))
            << organ_name(organ) << "." << descriptor_names(organ)[i] << " (mirrored)";
      }
    }
  }
}

TEST(Descriptors, DegenerateOrNonFinitePointsAreRefused) {
  FacePoints f{};
  EXPECT_FALSE(describe(Organ::kEyes, f).has_value());  // every point at the origin
  const auto faces = frontal_afw();
  ASSERT_FALSE(faces.empty());
  FacePoints bad = faces.front();
  bad[50].x = std::nan("");
  EXPECT_FALSE(describe(Organ::kMouth, bad).has_value());
}

TEST(OrganLibrary, HasTheIssuesVariantsAndEveryOneComposesIntoARigThatLoads) {
  const OrganLibrary& lib = library();
  ASSERT_EQ(lib.classes.size(), kOrganClasses.size());
  const std::map<std::string, std::size_t> at_least = {{"face", 6},  {"eyes", 8},   {"brows", 6},
                                                       {"nose", 6},  {"mouth", 6},  {"hair", 10},
                                                       {"beard", 4}, {"glasses", 3}};
  for (const OrganClass& oc : lib.classes)
    EXPECT_GE(oc.variants.size(), at_least.at(oc.name)) << oc.name;
  // Each variant once, in a portrait otherwise of every class's first.
  for (std::size_t k = 0; k < lib.classes.size(); ++k) {
    for (const Variant& v : lib.classes[k].variants) {
      std::vector<OrganChoice> choices;
      for (const OrganClass& oc : lib.classes) {
        OrganChoice c;
        c.organ_class = oc.name;
        c.variant = oc.variants.front().name;
        choices.push_back(c);
      }
      choices[k].variant = v.name;
      const std::string text = compose_rig(lib, choices, {}, "test").dump();
      auto rig = avatar::parse_rig(text, lib.classes[k].name + "." + v.name);
      EXPECT_TRUE(rig.ok()) << rig.error().message;
    }
  }
}

TEST(OrganLibrary, AVariantsDescriptorComesFromItsDrawnPoints) {
  // The wide mouth is drawn wider than the small one, the long face longer
  // than the round one: the loader measured that from their points.
  EXPECT_GT(variant_value("mouth", "wide", 0), variant_value("mouth", "small", 0) * 1.5);
  EXPECT_GT(variant_value("face", "long", 0), variant_value("face", "round", 0) * 1.3);
  EXPECT_GT(variant_value("eyes", "upturned", 2), 5.0);
  EXPECT_LT(variant_value("eyes", "downturned", 2), -5.0);
  EXPECT_GT(variant_value("eyes", "wide_set", 3), variant_value("eyes", "close_set", 3));
}

TEST(OrganLibrary, ABrokenLibraryIsOneLineNamingTheVariant) {
  std::ifstream in(models("organs.json"));
  nlohmann::json j = nlohmann::json::parse(in);
  {
    nlohmann::json bad = j;
    bad["version"] = 2;
    auto r = parse_organ_library(bad.dump(), "lib.json");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().message, "lib.json: version 2, this toonface reads version 1");
  }
  {
    nlohmann::json bad = j;
    bad["classes"]["eyes"][2]["points"].erase(0);
    auto r = parse_organ_library(bad.dump(), "lib.json");
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("lib.json: classes.eyes[2] 'small': points: expected the 12"),
              std::string::npos)
        << r.error().message;
  }
  {
    nlohmann::json bad = j;
    bad["classes"]["mouth"][0]["parts"][0]["fill"] = "$no_such_colour";
    auto r = parse_organ_library(bad.dump(), "lib.json");
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("colour $no_such_colour is not in the palette"),
              std::string::npos)
        << r.error().message;
  }
}

TEST(FaceStats, TheCommittedModelLoadsAndAWrongVersionIsRefused) {
  EXPECT_GE(stats().faces, 100);
  std::ifstream in(models("face_stats.json"));
  nlohmann::json j = nlohmann::json::parse(in);
  j["version"] = 7;
  auto r = parse_face_stats(j.dump(), "stats.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "stats.json: version 7, this toonface reads version 2");
  j["version"] = 2;
  j["organs"]["eyes"]["scale"][0] = 0;
  r = parse_face_stats(j.dump(), "stats.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "stats.json: organs.eyes.scale: every scale must be > 0");
  j["organs"]["eyes"]["scale"][0] = 0.1;
  j["image"]["glasses"]["names"] = {"bridge"};
  r = parse_face_stats(j.dump(), "stats.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "stats.json: image.glasses.names: expected [\"bridge\",\"rims\"]");
  j["image"].erase("glasses");
  r = parse_face_stats(j.dump(), "stats.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "stats.json: image.glasses: missing");
}

// Measure 2 of issue 16 on the landmark classes: over the frontal AFW faces
// every variant is chosen at least once, none for more than 35% of them,
// and two different people differ in >= 3 organ classes on average.
TEST(OrganMatch, DifferentPeopleGetDifferentPortraits) {
  const auto faces = frontal_afw();
  ASSERT_GE(faces.size(), 100u);
  std::map<std::string, std::map<std::string, int>> counts;
  std::vector<std::map<std::string, std::string>> all;
  for (const FacePoints& f : faces) {
    all.push_back(chosen(f));
    for (const auto& [organ_class, variant] : all.back()) ++counts[organ_class][variant];
  }
  for (const OrganClass& oc : library().classes) {
    if (!oc.organ) continue;
    for (const Variant& v : oc.variants) {
      const int n = counts[oc.name][v.name];
      EXPECT_GE(n, 1) << oc.name << "=" << v.name << " is never chosen";
      EXPECT_LE(n, 0.35 * static_cast<double>(faces.size()))
          << oc.name << "=" << v.name << " chosen for " << n << " of " << faces.size();
    }
  }
  double differing = 0;
  int pairs = 0;
  for (std::size_t i = 0; i < all.size(); ++i)
    for (std::size_t j = i + 1; j < all.size(); ++j, ++pairs)
      for (const auto& [organ_class, variant] : all[i])
        differing += all[j].at(organ_class) != variant;
  const double mean = differing / pairs;
  std::printf(
      "[ figures  ] %zu frontal AFW faces; mean differing organ classes between two: %.2f of 5\n",
      faces.size(), mean);
  for (const auto& [organ_class, by_variant] : counts) {
    std::printf("[ figures  ] %s:", organ_class.c_str());
    for (const auto& [variant, n] : by_variant) std::printf(" %s %d", variant.c_str(), n);
    std::printf("\n");
  }
  EXPECT_GE(mean, 3.0);
}

// Measure 3: moving the landmarks (mouth widened, eyes enlarged, jaw
// squared) moves the choice the right way and leaves the other organs alone.
TEST(OrganMatch, TheMatchFollowsTheFace) {
  const auto faces = frontal_afw();
  ASSERT_GE(faces.size(), 50u);
  int checked = 0, moved_mouth = 0, moved_eyes = 0, moved_jaw = 0;
  for (std::size_t k = 0; k < faces.size(); k += 3, ++checked) {
    const FacePoints f = *in_face_frame(faces[k]);
    const auto before = chosen(f);
    // Mouth widened 20% (in the eye line's direction; the face is frontal).
    const auto wide = chosen(scaled_organ(f, range(48, 67), 1.2, 1.0));
    EXPECT_GE(variant_value("mouth", wide.at("mouth"), 0),
              variant_value("mouth", before.at("mouth"), 0) - 1e-9)
        << "face " << k << ": " << before.at("mouth") << " -> " << wide.at("mouth");
    moved_mouth += wide.at("mouth") != before.at("mouth");
    for (const auto& [organ_class, variant] : before)
      if (organ_class != "mouth") {
        EXPECT_EQ(wide.at(organ_class), variant) << "face " << k << " " << organ_class;
      }
    // Both eyes enlarged 25% about their own centres.
    const auto big =
        chosen(scaled_organ(scaled_organ(f, range(36, 41), 1.25, 1.25), range(42, 47), 1.25, 1.25));
    EXPECT_GE(variant_value("eyes", big.at("eyes"), 0),
              variant_value("eyes", before.at("eyes"), 0) - 1e-9)
        << "face " << k << ": " << before.at("eyes") << " -> " << big.at("eyes");
    moved_eyes += big.at("eyes") != before.at("eyes");
    for (const auto& [organ_class, variant] : before)
      if (organ_class != "eyes") {
        EXPECT_EQ(big.at(organ_class), variant) << "face " << k << " " << organ_class;
      }
    // The jaw squared: its lower half (4-6, 10-12) pushed out 12%.
    FacePoints square = f;
    for (int i : {4, 5, 6, 10, 11, 12}) square[i].x *= 1.12;
    const auto squared = chosen(square);
    EXPECT_GE(variant_value("face", squared.at("face"), 1),
              variant_value("face", before.at("face"), 1) - 1e-9)
        << "face " << k << ": " << before.at("face") << " -> " << squared.at("face");
    moved_jaw += squared.at("face") != before.at("face");
    for (const auto& [organ_class, variant] : before)
      if (organ_class != "face") {
        EXPECT_EQ(squared.at(organ_class), variant) << "face " << k << " " << organ_class;
      }
  }
  // The changes are big enough to move most faces to another variant.
  EXPECT_GT(moved_jaw, checked / 3) << moved_jaw << " of " << checked;
  EXPECT_GT(moved_mouth, checked / 3) << moved_mouth << " of " << checked;
  EXPECT_GT(moved_eyes, checked / 3) << moved_eyes << " of " << checked;
}

TEST(OrganMatch, AHandsChoiceWinsAndABadOneIsRefusedWithTheVariants) {
  const auto faces = frontal_afw();
  ASSERT_FALSE(faces.empty());
  const auto choices = match_organs(library(), stats(), faces.front(), nullptr,
                                    {{"hair", "curly"}, {"eyes", "almond"}});
  for (const auto& c : choices) {
    if (c.organ_class == "hair") {
      EXPECT_TRUE(c.by_hand && c.variant == "curly");
    }
    if (c.organ_class == "eyes") {
      EXPECT_TRUE(c.by_hand && c.variant == "almond");
    }
  }
  const Status bad = check_overrides(library(), {{"hair", "mohawk"}});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("hair = 'mohawk': no such variant (auto, bob_fringe, bob,"),
            std::string::npos)
      << bad.error().message;
}

// Sharma, Wu and Dalal's test pairs 1, 7, 13, 17, 25 and 34.
TEST(Colours, Ciede2000MatchesThePublishedTestData) {
  struct Pair {
    Lab x, y;
    double expected;
  };
  const Pair pairs[] = {{{50, 2.6772, -79.7751}, {50, 0, -82.7485}, 2.0425},
                        {{50, 0, 0}, {50, -1, 2}, 2.3669},
                        {{50, 2.5, 0}, {56, -27, -3}, 31.9030},
                        {{50, 2.5, 0}, {73, 25, -18}, 27.1492},
                        {{60.2574, -34.0099, 36.2677}, {60.4626, -34.1751, 39.4387}, 1.2644},
                        {{2.0776, 0.0795, -1.1350}, {0.9033, -0.0636, -0.5514}, 0.9082}};
  for (const Pair& p : pairs) EXPECT_NEAR(ciede2000(p.x, p.y), p.expected, 1e-4);
}

TEST(Colours, HexAndLabRoundTrip) {
  for (const char* hex : {"#ffddbd", "#683e28", "#000000", "#ffffff", "#4a84c4"})
    EXPECT_EQ(hex_from_lab(lab_from_hex(hex)), hex);
}

}  // namespace
}  // namespace toonface::portrait
