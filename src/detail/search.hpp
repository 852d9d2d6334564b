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

// The same i, for a[0] < q < a[n - 1] (n >= 2), with the hint's interval and the next one checked
// here, inline (the i with a[i] <= q < a[i+1] is unique, so the answer does not depend on the hint):
// a scan's next query is almost always there.
inline std::size_t interval_near(const std::vector<double>& a, double q, std::size_t hint) {
  const std::size_t n = a.size();
  if (hint + 2 < n && a[hint] <= q) {
    if (q < a[hint + 1]) return hint;
    if (q < a[hint + 2]) return hint + 1;
  }
  return interval_from(a, q, hint);
}

}  // namespace scanbound::detail
