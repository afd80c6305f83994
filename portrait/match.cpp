#include "portrait/match.hpp"

#include <cmath>
#include <limits>

#include "common/check.hpp"

namespace toonface::portrait {
namespace {

// The variant nearest to `z`, every variant's distance into `choice`;
// `z_of(variant)` is a variant's place in the same space. A coordinate the
// face left unknown (NaN) is left out. Returns whether one was chosen.
template <typename ZOf>
bool choose_nearest(const OrganClass& oc, const std::vector<double>& z, ZOf z_of,
                    OrganChoice& choice) {
  double best = std::numeric_limits<double>::infinity();
  for (const Variant& v : oc.variants) {
    const std::vector<double> zv = z_of(v);
    double d2 = 0;
    for (std::size_t i = 0; i < z.size(); ++i)
      if (std::isfinite(z[i])) d2 += (z[i] - zv[i]) * (z[i] - zv[i]);
    const double d = std::sqrt(d2);
    choice.distances.emplace_back(v.name, d);
    if (d < best) {
      best = d;
      choice.variant = v.name;
    }
  }
  return !choice.variant.empty();
}

}  // namespace

Status check_overrides(const OrganLibrary& library, const OrganOverrides& overrides) {
  for (const auto& [organ_class, variant] : overrides) {
    const OrganClass* found = nullptr;
    for (const OrganClass& c : library.classes)
      if (c.name == organ_class) found = &c;
    if (found == nullptr) {
      std::string all;
      for (const OrganClass& c : library.classes) all += (all.empty() ? "" : ", ") + c.name;
      return Error{"'" + organ_class + "' is not an organ class (" + all + ")"};
    }
    if (variant == "auto" || found->find(variant) != nullptr) continue;
    std::string all = "auto";
    for (const Variant& v : found->variants) all += ", " + v.name;
    return Error{organ_class + " = '" + variant + "': no such variant (" + all + ")"};
  }
  return Status::success();
}

std::vector<OrganChoice> match_organs(const OrganLibrary& library, const FaceStats& stats,
                                      const FacePoints& face, const ImageFeatures* features,
                                      const OrganOverrides& overrides) {
  TOONFACE_CHECK(check_overrides(library, overrides).ok(), "match_organs(): unchecked overrides");
  std::vector<OrganChoice> choices;
  for (const OrganClass& oc : library.classes) {
    OrganChoice choice;
    choice.organ_class = oc.name;
    const auto o = overrides.find(oc.name);
    const bool by_hand = o != overrides.end() && o->second != "auto";
    if (oc.organ) {
      if (auto values = describe(*oc.organ, face)) {
        choice.values = *values;
        choice.z = normalised(stats.of(*oc.organ), *values);
        const auto z_of = [&](const Variant& v) { return normalised(oc.spread, v.descriptor); };
        choice.from_landmarks = choose_nearest(oc, choice.z, z_of, choice) && !by_hand;
      }
    } else if (oc.image && features != nullptr) {
      const DescriptorSpread& real = stats.of(*oc.image);
      choice.values = features->of(*oc.image);
      // Relative to the median real face where the variants are relative to
      // the drawing of "none" (OrganClass::relative).
      bool known = false;
      for (std::size_t i = 0; i < choice.values.size(); ++i) {
        const double v = choice.values[i];
        choice.z.push_back((v - (oc.relative ? real.median[i] : 0.0)) / real.scale[i]);
        known = known || std::isfinite(v);
      }
      const auto z_of = [&](const Variant& v) {
        std::vector<double> zv;
        for (std::size_t i = 0; i < v.descriptor.size(); ++i)
          zv.push_back(v.descriptor[i] / real.scale[i]);
        return zv;
      };
      if (known) choice.from_image = choose_nearest(oc, choice.z, z_of, choice) && !by_hand;
    }
    if (by_hand) {
      choice.variant = o->second;
      choice.by_hand = true;
    } else if (choice.variant.empty()) {
      choice.variant = oc.variants.front().name;
    }
    choices.push_back(std::move(choice));
  }
  return choices;
}

}  // namespace toonface::portrait
