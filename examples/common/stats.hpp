// Example-only helper: the median of a sample, for the tables the examples print. Not part
// of the library.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace heatpose_examples {

/// The upper median (element n / 2 in sorted order); NaN for an empty sample.
inline double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace heatpose_examples
