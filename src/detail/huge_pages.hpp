#pragma once
// Transparent huge pages for large result buffers.
//
// A fresh buffer of many MB (1e6 curve points are 56 MB, 1e7 samples 80 MB) is mapped by malloc
// untouched; its first touch then faults once per 4 KiB page, and on a virtual machine a fault costs
// microseconds: 56 MB = 13700 faults, more than computing the values. advise_huge_pages asks Linux
// (THP mode "madvise", Debian's default) to back the buffer with 2 MiB pages, so that it faults 512
// times less often. numpy does the same for its arrays (madvise(MADV_HUGEPAGE) for >= 4 MiB).
// A hint only: nothing changes in the values, errors are ignored, other systems skip it.
// Call it on the storage of a std::vector after reserve() and before writing the elements.
#include <cstddef>
#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace scanbound::detail {

inline void advise_huge_pages([[maybe_unused]] const void* data, [[maybe_unused]] std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (data == nullptr || bytes < (std::size_t{4} << 20)) return;
  const long page = sysconf(_SC_PAGESIZE);
  if (page <= 0) return;
  const auto ps = static_cast<std::uintptr_t>(page);
  const auto a = reinterpret_cast<std::uintptr_t>(data);
  // Whole pages inside the buffer only (madvise needs a page-aligned start).
  const std::uintptr_t lo = (a + ps - 1) / ps * ps, hi = (a + bytes) / ps * ps;
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#endif
}

}  // namespace scanbound::detail

namespace scanbound::detail {

// v.resize(n) for an empty vector, with the storage advised for huge pages before the first touch.
template <class Vector>
void resize_with_huge_pages(Vector& v, std::size_t n) {
  v.reserve(n);
  advise_huge_pages(v.data(), n * sizeof(typename Vector::value_type));
  v.resize(n);
}

}  // namespace scanbound::detail
