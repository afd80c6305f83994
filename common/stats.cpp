#include "common/stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "common/check.hpp"

namespace toonface {

double median(std::vector<double> values) {
  if (values.empty()) return NAN;
  const std::size_t mid = values.size() / 2;
  const auto at = values.begin() + static_cast<std::ptrdiff_t>(mid);
  std::nth_element(values.begin(), at, values.end());
  if (values.size() % 2 == 1) return *at;
  // nth_element leaves the lower half before `at`: its largest is the other middle.
  return (*std::max_element(values.begin(), at) + *at) / 2;
}

double percentile(std::vector<double> values, double q) {
  TOONFACE_CHECK(q >= 0 && q <= 1, "percentile(): q must be in [0, 1]");
  if (values.empty()) return NAN;
  const auto k =
      std::min(values.size() - 1,
               static_cast<std::size_t>(q * static_cast<double>(values.size() - 1) + 0.5));
  const auto at = values.begin() + static_cast<std::ptrdiff_t>(k);
  std::nth_element(values.begin(), at, values.end());
  return *at;
}

}  // namespace toonface
