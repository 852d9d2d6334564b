#pragma once
// Interval search in a sorted array, starting from a hint.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace scanbound::detail {

// The i in [0, a.size() - 2] with a[i] <= q < a[i+1] (q clamped to the array's span), found by
// galloping from `hint` (the previous answer: a scan asks for increasing q, so the answer is near it)
// and then bisecting the bracket: O(log d) for an answer d places away, O(1) for the common case.
inline std::size_t interval_from(const std::vector<double>& a, double q, std::size_t hint) {
  const std::size_t n = a.size();
  if (n < 2 || q <= a[0]) return 0;
  if (q >= a[n - 1]) return n - 2;
  std::size_t lo = std::min(hint, n - 2), hi;  // invariant sought: a[lo] <= q < a[hi]
  // The common cases first: the hint's interval or the next one.
  if (a[lo] <= q) {
    if (q < a[lo + 1]) return lo;
    if (lo + 2 < n && q < a[lo + 2]) return lo + 1;
  }
  if (a[lo] <= q) {
    std::size_t step = 1;
    hi = lo + 1;
    while (hi < n - 1 && a[hi] <= q) {
      lo = hi;
      step *= 2;
      hi = std::min(n - 1, lo + step);
    }
  } else {
    std::size_t step = 1;
    hi = lo;
    lo = hi > step ? hi - step : 0;
    while (lo > 0 && a[lo] > q) {
      hi = lo;
      step *= 2;
      lo = hi > step ? hi - step : 0;
    }
  }
  // a[lo] <= q < a[hi]: bisect
  const auto it = std::upper_bound(a.begin() + static_cast<std::ptrdiff_t>(lo), a.begin() + static_cast<std::ptrdiff_t>(hi) + 1, q);
  return static_cast<std::size_t>(it - a.begin()) - 1;
}

}  // namespace scanbound::detail
