#pragma once
// Small order statistics the estimator's robust steps share.
#include <algorithm>
#include <cstddef>
#include <limits>
#include <vector>

namespace livgo {

// The median (the mean of the two middle values for an even count); NaN for no values.
inline double median(std::vector<double> values) {
  const std::size_t n = values.size();
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(values.begin(), mid, values.end());
  if (n % 2) return *mid;
  return 0.5 * (*mid + *std::max_element(values.begin(), mid));
}

}  // namespace livgo
