#include "detail/fft.hpp"

#include <fftw3.h>

#include <map>
#include <mutex>
#include <new>
#include <stdexcept>
#include <string>
#include <tuple>

namespace scanbound::detail {

template <class T>
FftBuffer<T>::FftBuffer(std::size_t n) : n_(n) {
  if (n == 0) return;
  p_ = static_cast<T*>(fftw_malloc(sizeof(T) * n));
  if (!p_) throw std::bad_alloc();
}

template <class T>
FftBuffer<T>& FftBuffer<T>::operator=(FftBuffer&& o) noexcept {
  if (this != &o) {
    if (p_) fftw_free(p_);
    p_ = o.p_;
    n_ = o.n_;
    o.p_ = nullptr;
    o.n_ = 0;
  }
  return *this;
}

template <class T>
FftBuffer<T>::~FftBuffer() {
  if (p_) fftw_free(p_);
}

template class FftBuffer<double>;
template class FftBuffer<std::complex<double>>;

namespace {

// kind: 0 r2c, 1 c2c forward, 2 c2c backward. A plan is reused only for arrays of the same
// alignment class and placement (FFTW's rule for the new-array execute functions).
using PlanKey = std::tuple<int, std::size_t, bool, bool>;  // kind, n, in_place, aligned

// Two locks, always taken in this order when both are held: the planner lock guards FFTW's planner
// (fftw_plan_* and fftw_destroy_plan are not thread-safe), the cache lock guards the map of plans
// only. A thread that finds its plan in the cache takes the cache lock alone, for a lookup: it never
// waits while another thread plans. (With one lock for both, a sweep's thread needing an already
// made plan slept while the other planned a new length, ~3 ms each: a serial part of the threaded
// spectrum sweep.) The planner lock is recursive because a plan evicted from the cache is destroyed
// (its destructor takes the planner lock) by the thread that evicts it, which holds that lock.
std::recursive_mutex& planner_mutex() {
  static std::recursive_mutex m;
  return m;
}

std::mutex& cache_mutex() {
  static std::mutex m;
  return m;
}

struct Plan {
  fftw_plan plan = nullptr;
  ~Plan() {
    std::lock_guard<std::recursive_mutex> lock(planner_mutex());
    if (plan) fftw_destroy_plan(plan);
  }
};
using PlanPtr = std::shared_ptr<Plan>;
using PlanMap = std::map<PlanKey, PlanPtr>;

PlanMap& cache() {
  planner_mutex();  // constructed first, so destroyed after the cache (whose plans lock it)
  cache_mutex();
  static PlanMap c;
  return c;
}

bool aligned(const void* a, const void* b) {
  return fftw_alignment_of(const_cast<double*>(static_cast<const double*>(a))) == 0 &&
         fftw_alignment_of(const_cast<double*>(static_cast<const double*>(b))) == 0;
}

constexpr std::size_t kMaxCachedPlans = 64;

// The cached plan of `key`, or null; the cache lock held for the lookup only.
PlanPtr cached(const PlanKey& key) {
  std::lock_guard<std::mutex> lock(cache_mutex());
  auto& c = cache();
  auto it = c.find(key);
  return it == c.end() ? nullptr : it->second;
}

// Plans the transform of `key` (kind, n, in_place, aligned) and caches it; the caller holds the
// planner lock (and not the cache lock).
PlanPtr make_plan_locked(const PlanKey& key) {
  const auto [kind, n, in_place, al] = key;
  // Plan on scratch arrays of the same shape: FFTW_ESTIMATE never measures, so planning is cheap
  // and deterministic; the plan is then executed on the caller's arrays.
  const unsigned flags = FFTW_ESTIMATE | (al ? 0u : FFTW_UNALIGNED);
  const int ni = static_cast<int>(n);
  fftw_plan plan = nullptr;
  if (kind == 0) {
    double* a = fftw_alloc_real(n);
    fftw_complex* b = in_place ? reinterpret_cast<fftw_complex*>(a) : fftw_alloc_complex(n / 2 + 1);
    plan = fftw_plan_dft_r2c_1d(ni, a, b, flags);
    if (!in_place) fftw_free(b);
    fftw_free(a);
  } else {
    fftw_complex* a = fftw_alloc_complex(n);
    fftw_complex* b = in_place ? a : fftw_alloc_complex(n);
    plan = fftw_plan_dft_1d(ni, a, b, kind == 1 ? FFTW_FORWARD : FFTW_BACKWARD, flags);
    if (!in_place) fftw_free(b);
    fftw_free(a);
  }
  if (!plan) throw std::runtime_error("FFTW could not plan a transform of length " + std::to_string(n));
  auto holder = std::make_shared<Plan>();
  holder->plan = plan;
  PlanMap evicted;  // destroyed after the cache lock is released (still under the planner lock)
  {
    std::lock_guard<std::mutex> lock(cache_mutex());
    auto& c = cache();
    if (c.size() >= kMaxCachedPlans) evicted.swap(c);
    c.emplace(key, holder);
  }
  return holder;
}

// Returns a shared handle: a plan evicted by another thread stays alive while this one executes it.
PlanPtr get_plan(int kind, std::size_t n, const void* in, void* out) {
  const PlanKey key{kind, n, in == out, aligned(in, out)};
  if (PlanPtr p = cached(key)) return p;
  std::lock_guard<std::recursive_mutex> lock(planner_mutex());
  if (PlanPtr p = cached(key)) return p;  // planned by another thread meanwhile
  return make_plan_locked(key);
}

}  // namespace

std::unique_lock<std::recursive_mutex> fftw_planner_lock() { return std::unique_lock<std::recursive_mutex>(planner_mutex()); }

bool plan_rfft_ahead(std::span<const std::size_t> lengths) {
  std::unique_lock<std::recursive_mutex> lock(planner_mutex(), std::try_to_lock);
  if (!lock.owns_lock()) return true;  // another thread is planning: come back later
  for (std::size_t k = 0; k < lengths.size() && k < kMaxCachedPlans / 2; ++k) {
    if (lengths[k] == 0) continue;
    const PlanKey key{0, lengths[k], false, true};
    if (cached(key)) continue;
    make_plan_locked(key);
    return true;
  }
  return false;
}

void rfft(std::size_t n, const double* in, std::complex<double>* out) {
  if (n == 0) return;
  PlanPtr p = get_plan(0, n, in, out);
  // An out-of-place r2c transform preserves its input (FFTW manual 4.3.2), so the cast is safe.
  fftw_execute_dft_r2c(p->plan, const_cast<double*>(in), reinterpret_cast<fftw_complex*>(out));
}

void cfft(std::size_t n, std::complex<double>* in, std::complex<double>* out, int sign) {
  if (n == 0) return;
  PlanPtr p = get_plan(sign < 0 ? 1 : 2, n, in, out);
  fftw_execute_dft(p->plan, reinterpret_cast<fftw_complex*>(in), reinterpret_cast<fftw_complex*>(out));
}

}  // namespace scanbound::detail
