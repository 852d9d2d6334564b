#include "detail/foh_chunked.hpp"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <thread>

#include "scanbound/error.hpp"

namespace scanbound::detail {

namespace {

using v4d = double __attribute__((vector_size(32)));

// A barrier for the rounds of chunked_filter that spins before it sleeps. A round is ~50-100 us of
// work per thread, and std::barrier put the waiting thread to sleep on a futex at every one of the
// three phases: on this VM the wake-up took as long as the work (1e8 samples on 2 threads: 137 ms
// real for 116 ms of CPU, 1.10x the single thread). Spinning up to ~50 us covers a phase's imbalance;
// past that (a loaded machine, where the other thread is not running) the thread waits on the atomic
// (futex), so it does not burn the core the other one needs.
class SpinBarrier {
 public:
  explicit SpinBarrier(unsigned count) : count_(count) {}
  void arrive_and_wait() {
    const unsigned gen = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == count_) {
      arrived_.store(0, std::memory_order_relaxed);
      generation_.store(gen + 1, std::memory_order_release);
      generation_.notify_all();
      return;
    }
    for (int spin = 0; spin < 2000; ++spin) {  // ~50 us of pause instructions
      if (generation_.load(std::memory_order_acquire) != gen) return;
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    }
    while (generation_.load(std::memory_order_acquire) == gen) generation_.wait(gen, std::memory_order_acquire);
  }

 private:
  const unsigned count_;
  std::atomic<unsigned> arrived_{0};
  std::atomic<unsigned> generation_{0};
};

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

void ChunkedFoh::advance(const double* ends, double* starts) {
  double s0 = s0_, s1 = s1_;
  for (std::size_t l = 0; l < lanes; ++l) {
    starts[2 * l] = s0;
    starts[2 * l + 1] = s1;
    const double n0 = (L00_ * s0 + L01_ * s1) + ends[2 * l];
    const double n1 = (L10_ * s0 + L11_ * s1) + ends[2 * l + 1];
    s0 = n0;
    s1 = n1;
  }
  s0_ = s0;
  s1_ = s1;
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

void ChunkedFoh::run_group(const double* u, double* y) {
  double ends[2 * lanes], starts[2 * lanes];
  zero_state(u, zs_.data(), ends);
  advance(ends, starts);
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

void chunked_filter(const DiscreteSystem& sys, std::span<const double> u, std::span<double> y, std::size_t chunk,
                    unsigned threads) {
  const std::size_t n = u.size();
  if (n == 0) return;
  ChunkedFoh k(sys, u[0], chunk);
  const std::size_t G = k.group_size(), groups = n / G;
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  // Below a few rounds' worth of groups per thread the threads cost more than they save.
  constexpr std::size_t round_groups = 32;  // groups per thread and round: 32 x 16 kB x 2 columns, about L2
  if (threads < 2 || groups < 4 * round_groups * threads) {
    k.run(u.data(), y.data(), n);
    return;
  }
  // Rounds: in each, thread t takes round_groups consecutive groups; (1) their zero-state responses,
  // in parallel, into the thread's scratch; (2) the chunk-start states, on thread 0 in group order;
  // (3) the outputs, in parallel. The arithmetic is that of run_group per group, in the same order
  // for the serial step (2), so the result is the one thread's to the bit.
  const std::size_t per_round = round_groups * threads, rounds = groups / per_round;
  std::vector<std::vector<double>> scratch(threads, std::vector<double>(round_groups * G));
  std::vector<double> ends(per_round * 2 * ChunkedFoh::lanes), starts(ends.size());
  SpinBarrier sync(threads);
  auto work = [&](unsigned t) {
    for (std::size_t r = 0; r < rounds; ++r) {
      const std::size_t first = r * per_round + t * round_groups;  // this thread's first group
      for (std::size_t q = 0; q < round_groups; ++q)
        k.zero_state(u.data() + (first + q) * G, scratch[t].data() + q * G,
                     ends.data() + (t * round_groups + q) * 2 * ChunkedFoh::lanes);
      sync.arrive_and_wait();
      if (t == 0) {
        for (std::size_t q = 0; q < per_round; ++q)
          k.advance(ends.data() + q * 2 * ChunkedFoh::lanes, starts.data() + q * 2 * ChunkedFoh::lanes);
      }
      sync.arrive_and_wait();
      for (std::size_t q = 0; q < round_groups; ++q)
        k.finish(scratch[t].data() + q * G, starts.data() + (t * round_groups + q) * 2 * ChunkedFoh::lanes,
                 y.data() + (first + q) * G);
      // The next round's zero_state writes ends and the scratch only after every thread is done
      // reading them.
      sync.arrive_and_wait();
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (auto& th : pool) th.join();
  const std::size_t done = rounds * per_round * G;
  k.run(u.data() + done, y.data() + done, n - done);
}

}  // namespace scanbound::detail
