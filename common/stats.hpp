// Order statistics of a sample, the one definition every measure and
// report uses (medians of timings, of colour samples, of descriptors).
#pragma once

#include <vector>

namespace toonface {

// The middle value; for an even count, the mean of the two middle ones.
// NaN for an empty sample. Any thread.
double median(std::vector<double> values);

// The nearest-rank quantile, `q` in [0, 1] (0.5 is the upper middle value,
// not median()'s mean): the value a report can quote as measured. NaN for an
// empty sample. Any thread.
double percentile(std::vector<double> values, double q);

}  // namespace toonface
