#include "detail/foh_chunked.hpp"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <system_error>
#include <thread>

#include "scanbound/error.hpp"

#if defined(__x86_64__)
#include <emmintrin.h>  // SSE2: _mm_stream_pd, _mm_sfence
#endif

namespace scanbound::detail {

namespace {

using v4d = double __attribute__((vector_size(32)));

// Waits until `flag` is non-zero. The wait is normally short (the predecessor tile's zero-state
// pass runs beside this thread's, and its chaining step is a few hundred ns), so it spins first, up
// to ~50 us of pause instructions; past that (a loaded machine, where the other thread is not
// running) it sleeps on the atomic (futex), so that it does not burn the core the other one needs.
void wait_for(const std::atomic<std::uint32_t>& flag) {
  for (int spin = 0; spin < 2000; ++spin) {
    if (flag.load(std::memory_order_acquire) != 0) return;
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  while (flag.load(std::memory_order_acquire) == 0) flag.wait(0, std::memory_order_acquire);
}

struct Coeffs {
  double p00, p01, p10, p11, d0, d1, g0;
};

// The zero-state responses of the 8 chunks of a group, 4 chunks per vector: lane l reads its input
// u[l L + j] and writes r_{l,j}[0] + g0 u_{l L + j} to zs[8 j + l]; ends gets r_{l,L}.
// Written with GCC vector types, so that the same source is compiled once for SSE2 (every x86-64
// CPU; a 4-wide vector becomes two 2-wide ones) and once for AVX2, chosen at run time.
__attribute__((always_inline)) inline void zero_state_core(const Coeffs& c, const double* u, std::size_t L,
                                                           double* zs, double* ends) {
  v4d a0[2] = {}, a1[2] = {};
  for (std::size_t j = 0; j < L; ++j) {
    for (std::size_t h = 0; h < 2; ++h) {
      const double* b = u + 4 * h * L + j;
      const v4d uu = {b[0], b[L], b[2 * L], b[3 * L]};
      const v4d out = a0[h] + c.g0 * uu;
      std::memcpy(zs + 8 * j + 4 * h, &out, sizeof out);
      const v4d n0 = (c.d0 * uu + c.p00 * a0[h]) + c.p01 * a1[h];
      const v4d n1 = (c.d1 * uu + c.p10 * a0[h]) + c.p11 * a1[h];
      a0[h] = n0;
      a1[h] = n1;
    }
  }
  for (std::size_t l = 0; l < 8; ++l) {
    ends[2 * l] = a0[l / 4][l % 4];
    ends[2 * l + 1] = a1[l / 4][l % 4];
  }
}

void zero_state_sse2(const Coeffs& c, const double* u, std::size_t L, double* zs, double* ends) {
  zero_state_core(c, u, L, zs, ends);
}
#if defined(__x86_64__)
__attribute__((target("avx2"))) void zero_state_avx2(const Coeffs& c, const double* u, std::size_t L, double* zs,
                                                     double* ends) {
  zero_state_core(c, u, L, zs, ends);
}
bool cpu_has_avx2() {
  static const bool yes = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return yes;
}
#endif

using ZeroState = void (*)(const Coeffs&, const double*, std::size_t, double*, double*);
ZeroState zero_state_kernel() {
#if defined(__x86_64__)
  static const ZeroState k = cpu_has_avx2() ? &zero_state_avx2 : &zero_state_sse2;
  return k;
#else
  return &zero_state_sse2;
#endif
}

}  // namespace

ChunkedFoh::ChunkedFoh(const DiscreteSystem& sys, double u0, std::size_t chunk) : L_(chunk) {
  if (chunk == 0) throw InputError("chunk", "0", "must be at least 1 sample");
  using M2 = Eigen::Matrix<long double, 2, 2>;
  using V2 = Eigen::Matrix<long double, 2, 1>;
  const M2 phi = sys.phi.cast<long double>();
  const V2 g = sys.gamma1.cast<long double>();
  const V2 d = phi * g + sys.gamma0.cast<long double>() - g;
  p00_ = sys.phi(0, 0);
  p01_ = sys.phi(0, 1);
  p10_ = sys.phi(1, 0);
  p11_ = sys.phi(1, 1);
  d0_ = static_cast<double>(d(0));
  d1_ = static_cast<double>(d(1));
  g0_ = sys.gamma1(0);
  // The first rows of phi^j, j < L, and phi^L by repeated products in long double (64-bit
  // mantissa: the L products' rounding stays below double's).
  pw0_.resize(L_);
  pw1_.resize(L_);
  M2 P = M2::Identity();
  for (std::size_t j = 0; j < L_; ++j) {
    pw0_[j] = static_cast<double>(P(0, 0));
    pw1_[j] = static_cast<double>(P(0, 1));
    P = (P * phi).eval();
  }
  L00_ = static_cast<double>(P(0, 0));
  L01_ = static_cast<double>(P(0, 1));
  L10_ = static_cast<double>(P(1, 0));
  L11_ = static_cast<double>(P(1, 1));
  zs_.resize(lanes * L_);
  // x'_0 = [u_0, 0] - g u_0
  s0_ = u0 - sys.gamma1(0) * u0;
  s1_ = -sys.gamma1(1) * u0;
}

void ChunkedFoh::zero_state(const double* u, double* zs, double* ends) const {
  const Coeffs c{p00_, p01_, p10_, p11_, d0_, d1_, g0_};
  zero_state_kernel()(c, u, L_, zs, ends);
}

void ChunkedFoh::advance(const double* ends, double* starts, State& s) const {
  double s0 = s.s0, s1 = s.s1;
  for (std::size_t l = 0; l < lanes; ++l) {
    starts[2 * l] = s0;
    starts[2 * l + 1] = s1;
    const double n0 = (L00_ * s0 + L01_ * s1) + ends[2 * l];
    const double n1 = (L10_ * s0 + L11_ * s1) + ends[2 * l + 1];
    s0 = n0;
    s1 = n1;
  }
  s = {s0, s1};
}

void ChunkedFoh::finish(const double* zs, const double* starts, double* y) const {
  const double* w0 = pw0_.data();
  const double* w1 = pw1_.data();
  for (std::size_t l = 0; l < lanes; ++l) {
    const double a = starts[2 * l], b = starts[2 * l + 1];
    double* out = y + l * L_;
    const double* r = zs + l;
    for (std::size_t j = 0; j < L_; ++j) out[j] = r[lanes * j] + (w0[j] * a + w1[j] * b);
  }
}

// The same sums as finish(), two outputs at a time, each written by a non-temporal store (movntpd:
// the line is filled in a write-combining buffer and written to memory whole, without being read
// into the cache first). movntpd needs a 16-byte aligned address: an output that starts off it has
// its first sample stored normally; a chunk of odd length leaves its last one for a normal store.
// The same operands in the same order as finish(), and no FMA (SSE2 has none): the same bits.
void ChunkedFoh::finish_streaming(const double* zs, const double* starts, double* y) const {
#if defined(__x86_64__)
  const double* w0 = pw0_.data();
  const double* w1 = pw1_.data();
  for (std::size_t l = 0; l < lanes; ++l) {
    const double a = starts[2 * l], b = starts[2 * l + 1];
    double* out = y + l * L_;
    const double* r = zs + l;
    std::size_t j = 0;
    if ((reinterpret_cast<std::uintptr_t>(out) & 15) != 0) {
      out[0] = r[0] + (w0[0] * a + w1[0] * b);
      j = 1;
    }
    const __m128d av = _mm_set1_pd(a), bv = _mm_set1_pd(b);
    for (; j + 2 <= L_; j += 2) {
      const __m128d rr = _mm_set_pd(r[lanes * (j + 1)], r[lanes * j]);
      const __m128d hom = _mm_add_pd(_mm_mul_pd(_mm_loadu_pd(w0 + j), av), _mm_mul_pd(_mm_loadu_pd(w1 + j), bv));
      _mm_stream_pd(out + j, _mm_add_pd(rr, hom));
    }
    for (; j < L_; ++j) out[j] = r[lanes * j] + (w0[j] * a + w1[j] * b);
  }
#else
  finish(zs, starts, y);
#endif
}

void store_fence() {
#if defined(__x86_64__)
  _mm_sfence();
#else
  std::atomic_thread_fence(std::memory_order_seq_cst);
#endif
}

void ChunkedFoh::run_streaming(const double* u, double* y, std::size_t count) {
  const std::size_t G = group_size();
  double ends[2 * lanes], starts[2 * lanes];
  std::size_t i = 0;
  for (; i + G <= count; i += G) {  // run_group's three steps, the outputs streamed
    zero_state(u + i, zs_.data(), ends);
    State s = state();
    advance(ends, starts, s);
    set_state(s);
    finish_streaming(zs_.data(), starts, y + i);
  }
  store_fence();
  run_sequential(u + i, y + i, count - i);
}

void ChunkedFoh::run_group(const double* u, double* y) {
  double ends[2 * lanes], starts[2 * lanes];
  zero_state(u, zs_.data(), ends);
  State s = state();
  advance(ends, starts, s);
  set_state(s);
  finish(zs_.data(), starts, y);
}

void ChunkedFoh::run_sequential(const double* u, double* y, std::size_t count) {
  double s0 = s0_, s1 = s1_;
  for (std::size_t i = 0; i < count; ++i) {
    const double uk = u[i];
    y[i] = s0 + g0_ * uk;
    const double n0 = (d0_ * uk + p00_ * s0) + p01_ * s1;
    const double n1 = (d1_ * uk + p10_ * s0) + p11_ * s1;
    s0 = n0;
    s1 = n1;
  }
  s0_ = s0;
  s1_ = s1;
}

void ChunkedFoh::run(const double* u, double* y, std::size_t count) {
  const std::size_t G = group_size();
  std::size_t i = 0;
  for (; i + G <= count; i += G) run_group(u + i, y + i);
  run_sequential(u + i, y + i, count - i);
}

namespace {
bool stream_outputs(OutputStores stores, std::size_t n) {
  return stores == OutputStores::streaming || (stores == OutputStores::automatic && n >= streaming_min_samples);
}
}  // namespace

void chunked_filter(const DiscreteSystem& sys, std::span<const double> u, std::span<double> y, std::size_t chunk,
                    unsigned threads, OutputStores stores) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  // Tiles of 16 groups (32768 samples, ~50 us of work): 256 kB of zero-state scratch, in L2 between
  // the two passes over a tile, and ~3000 hand-overs for 1e8 samples. (Under load, 8 groups: 6100
  // hand-overs, each a wait when the predecessor's thread is not running.) bench_engine's
  // recurrence/two_threads_over_one/T measures other tile sizes.
  constexpr std::size_t tile_groups = 16;
  // Below 8 tiles a thread (5e5 samples on 2 threads, ~0.7 ms of work on one) starting the
  // threads (~50-100 us each) costs about what they save.
  const std::size_t G = ChunkedFoh::lanes * std::max<std::size_t>(chunk, 1);
  if (threads >= 2 && u.size() / G >= 8 * tile_groups * threads) {
    chunked_filter_tiled(sys, u, y, chunk, threads, tile_groups, stores);
    return;
  }
  if (u.empty()) return;
  ChunkedFoh k(sys, u[0], chunk);
  if (stream_outputs(stores, u.size()))
    k.run_streaming(u.data(), y.data(), u.size());
  else
    k.run(u.data(), y.data(), u.size());
}

// Single-pass scan with decoupled look-back. The whole groups are cut into tiles of tile_groups
// consecutive groups. A thread takes the next tile from a shared counter (so tiles start in order)
// and, for its tile i:
//   1. computes the zero-state responses of its groups into its scratch (r_{c,j}[0] + g0 u and the
//      chunk ends r_{c,L}), independently of everything before the tile;
//   2. waits until tile i-1 has published its end state (tile 0 starts from the equilibrium), chains
//      the chunk-start states through its groups (advance, the one serial step: 8 2x2 products a
//      group), and publishes its own end state (release; the flag of tile i);
//   3. writes its outputs from the true start states, its scratch still in cache.
// No barrier: a thread waits only for its predecessor's chaining, which runs while this thread does
// step 1. Each group goes through zero_state, advance and finish with the same operands as in
// run_group, so the result is the single thread's to the bit. The groups after the last whole tile
// and the samples after the last whole group run on this thread from the last tile's end state.
// Per sample: u read once (step 1), y written once (step 3), the scratch stays in L2.
void chunked_filter_tiled(const DiscreteSystem& sys, std::span<const double> u, std::span<double> y,
                          std::size_t chunk, unsigned threads, std::size_t tile_groups, OutputStores stores) {
  const std::size_t n = u.size();
  if (n == 0) return;
  if (tile_groups == 0) throw InputError("tile_groups", "0", "must be at least 1 group");
  ChunkedFoh k(sys, u[0], chunk);
  const std::size_t G = k.group_size(), tiles = n / G / tile_groups;
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, tiles));
  const bool stream = stream_outputs(stores, n);
  if (threads < 2) {
    if (stream)
      k.run_streaming(u.data(), y.data(), n);
    else
      k.run(u.data(), y.data(), n);
    return;
  }
  constexpr std::size_t per_group = 2 * ChunkedFoh::lanes;  // ends / starts of one group
  struct alignas(64) Published {  // a tile's end state, one cache line per tile
    std::atomic<std::uint32_t> ready{0};
    ChunkedFoh::State end{};
  };
  std::vector<Published> published(tiles);
  std::atomic<std::size_t> next{0};
  const ChunkedFoh::State initial = k.state();
  struct Scratch {
    std::vector<double> zs, ends, starts;
  };
  std::vector<Scratch> scratches(threads);
  for (Scratch& sc : scratches) {
    sc.zs.resize(tile_groups * G);
    sc.ends.resize(tile_groups * per_group);
    sc.starts.resize(tile_groups * per_group);
  }
  auto work = [&](unsigned t) {
    double* const scratch = scratches[t].zs.data();
    double* const ends = scratches[t].ends.data();
    double* const starts = scratches[t].starts.data();
    for (;;) {
      const std::size_t i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= tiles) {
        // The streamed outputs before the join (whose release orders only normal stores). A tile's
        // hand-over needs no fence: the successor reads the published state, not these outputs.
        if (stream) store_fence();
        return;
      }
      const std::size_t first = i * tile_groups * G;  // the tile's first sample
      for (std::size_t q = 0; q < tile_groups; ++q)
        k.zero_state(u.data() + first + q * G, scratch + q * G, ends + q * per_group);
      ChunkedFoh::State s = initial;
      if (i > 0) {
        wait_for(published[i - 1].ready);
        s = published[i - 1].end;
      }
      for (std::size_t q = 0; q < tile_groups; ++q) k.advance(ends + q * per_group, starts + q * per_group, s);
      published[i].end = s;
      published[i].ready.store(1, std::memory_order_release);
      published[i].ready.notify_all();
      for (std::size_t q = 0; q < tile_groups; ++q) {
        if (stream)
          k.finish_streaming(scratch + q * G, starts + q * per_group, y.data() + first + q * G);
        else
          k.finish(scratch + q * G, starts + q * per_group, y.data() + first + q * G);
      }
    }
  };
  {
    std::vector<std::jthread> pool;
    try {
      for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work, t);
    } catch (const std::system_error&) {  // no more threads: the ones started and this one share the tiles
    }
    work(0);
  }  // joins
  k.set_state(published[tiles - 1].end);
  const std::size_t done = tiles * tile_groups * G;
  k.run(u.data() + done, y.data() + done, n - done);
}

}  // namespace scanbound::detail
