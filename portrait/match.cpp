#include "portrait/match.hpp"

#include <cmath>
#include <limits>

#include "common/check.hpp"

namespace toonface::portrait {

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
        double best = std::numeric_limits<double>::infinity();
        for (const Variant& v : oc.variants) {
          const std::vector<double> zv = normalised(oc.spread, v.descriptor);
          double d2 = 0;
          for (std::size_t i = 0; i < zv.size(); ++i)
            d2 += (choice.z[i] - zv[i]) * (choice.z[i] - zv[i]);
          const double d = std::sqrt(d2);
          choice.distances.emplace_back(v.name, d);
          if (d < best) {
            best = d;
            choice.variant = v.name;
          }
        }
        choice.from_landmarks = !by_hand;
      }
    } else if (oc.image && features != nullptr) {
      const DescriptorSpread& real = stats.of(*oc.image);
      choice.values = features->of(*oc.image);
      // Relative to the median real face where the class's default is
      // "none" (OrganClass::reference), as the variants are to theirs.
      const bool relative = oc.variants.front().name == "none";
      bool known = false;
      for (std::size_t i = 0; i < choice.values.size(); ++i) {
        const double v = choice.values[i];
        choice.z.push_back((v - (relative ? real.median[i] : 0.0)) / real.scale[i]);
        known = known || std::isfinite(v);
      }
      if (known) {
        double best = std::numeric_limits<double>::infinity();
        for (const Variant& v : oc.variants) {
          double d2 = 0;
          for (std::size_t i = 0; i < choice.z.size(); ++i) {
            if (!std::isfinite(choice.z[i])) continue;
            const double dz = choice.z[i] - v.descriptor[i] / real.scale[i];
            d2 += dz * dz;
          }
          const double d = std::sqrt(d2);
          choice.distances.emplace_back(v.name, d);
          if (d < best) {
            best = d;
            choice.variant = v.name;
          }
        }
        choice.from_image = !by_hand;
      }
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
