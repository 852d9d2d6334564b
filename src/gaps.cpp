#include "scanbound/gaps.hpp"

#include <fmt/format.h>

#include <cmath>

#include "scanbound/error.hpp"

namespace scanbound {

std::string GapReport::summary() const {
  std::string s;
  auto add = [&](const std::string& part) { s += (s.empty() ? "" : ", ") + part; };
  if (trimmed_start > 0 || trimmed_end > 0)
    add(fmt::format("{} missing point{} trimmed at the start, {} at the end", trimmed_start,
                    trimmed_start == 1 ? "" : "s", trimmed_end));
  if (bridged_gaps > 0)
    add(fmt::format("{} interior gap{} ({} point{}, longest {:.6g} mm) bridged linearly", bridged_gaps,
                    bridged_gaps == 1 ? "" : "s", bridged_points, bridged_points == 1 ? "" : "s",
                    longest_bridge_m * 1e3));
  return s;
}

namespace {
bool valid(double v) { return std::isfinite(v); }

// The first and one past the last valid index; InputError when fewer than 2 points are valid.
std::pair<std::size_t, std::size_t> valid_span(const std::vector<double>& z, const std::string& origin) {
  std::size_t first = 0, last = z.size();
  while (first < z.size() && !valid(z[first])) ++first;
  while (last > first && !valid(z[last - 1])) --last;
  std::size_t n_valid = 0;
  for (std::size_t i = first; i < last; ++i) n_valid += valid(z[i]) ? 1 : 0;
  if (n_valid < 2)
    throw InputError(origin, fmt::format("{} valid of {} points", n_valid, z.size()),
                     "must have at least 2 valid points (the others are missing: empty, invalid, NaN or inf)");
  return {first, last};
}
}  // namespace

GapResult close_gaps(const std::vector<double>& x, const std::vector<double>& z, const GapOptions& opt,
                     const std::string& origin) {
  if (x.size() != z.size())
    throw InputError(origin, fmt::format("{} positions, {} heights", x.size(), z.size()),
                     "must have one height per position");
  if (opt.max_gap_m && (!(*opt.max_gap_m > 0) || !std::isfinite(*opt.max_gap_m)))
    throw InputError("GapOptions.max_gap_m", format_value(*opt.max_gap_m), "must be a finite length > 0");
  const auto [first, last] = valid_span(z, origin);
  GapResult r;
  r.report.trimmed_start = first;
  r.report.trimmed_end = z.size() - last;
  r.x.assign(x.begin() + static_cast<std::ptrdiff_t>(first), x.begin() + static_cast<std::ptrdiff_t>(last));
  r.z.assign(z.begin() + static_cast<std::ptrdiff_t>(first), z.begin() + static_cast<std::ptrdiff_t>(last));
  // Interior gaps: runs [a+1, b) of missing points between the valid points a and b.
  for (std::size_t a = 0; a + 1 < r.z.size();) {
    if (valid(r.z[a + 1])) {
      ++a;
      continue;
    }
    std::size_t b = a + 1;
    while (!valid(r.z[b])) ++b;  // the span ends valid, so b stops inside it
    const std::size_t count = b - a - 1;
    const double length = r.x[b] - r.x[a];
    const std::string where = fmt::format("{} missing point{} from index {} (x = {:.9g} mm), a gap of {:.6g} mm",
                                          count, count == 1 ? "" : "s", first + a + 1, r.x[a + 1] * 1e3, length * 1e3);
    if (opt.fill == GapFill::none)
      throw InputError(origin, where,
                       "is an interior gap: set GapOptions.fill to linear to bridge it (or take another profile)");
    if (opt.max_gap_m && length > *opt.max_gap_m)
      throw InputError(origin, where,
                       fmt::format("is longer than GapOptions.max_gap_m ({:.6g} mm): it is not bridged",
                                   *opt.max_gap_m * 1e3));
    // z = z_a + (z_b - z_a) (x - x_a) / (x_b - x_a)
    for (std::size_t i = a + 1; i < b; ++i)
      r.z[i] = r.z[a] + (r.z[b] - r.z[a]) * (r.x[i] - r.x[a]) / (r.x[b] - r.x[a]);
    ++r.report.bridged_gaps;
    r.report.bridged_points += count;
    r.report.longest_bridge_m = std::max(r.report.longest_bridge_m, length);
    a = b;
  }
  return r;
}

}  // namespace scanbound
