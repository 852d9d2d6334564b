#pragma once
// The FOH recurrence with its dependency chain broken into chunks, so that it runs near the memory
// stream (docs/stream.md has the derivation).
//
// The recurrence x_{k+1} = phi x_k + gamma0 u_k + gamma1 (u_{k+1} - u_k), z_m,k = x_k[0] needs
// u_{k+1} to advance. In the shifted state x'_k = x_k - g u_k (g = gamma1) it needs u_k only:
//   x'_{k+1} = phi x_k + (gamma0 - gamma1) u_k = phi x'_k + d u_k,   d = phi gamma1 + gamma0 - gamma1,
//   z_m,k   = x'_k[0] + g[0] u_k,
// from x'_0 = [u_0, 0] - g u_0 (the equilibrium x_0 = [u_0, 0]).
//
// Chunks. Samples are taken in groups of `lanes` chunks of L samples. Within chunk c starting at s
// the state is the sum of its zero-input and zero-state responses:
//   x'_{s+j} = phi^j x'_s + r_{c,j},   r_{c,0} = 0,  r_{c,j+1} = phi r_{c,j} + d u_{s+j},
// so the zero-state responses r of the group's chunks run independently, side by side in SIMD lanes
// (structure of arrays: lane = chunk). The chunk-start states then follow sequentially, one 2x2
// product per chunk,
//   x'_{s+L} = phi^L x'_s + r_{c,L},
// and the outputs are z_m,s+j = [phi^j]_{0,:} x'_s + r_{c,j}[0] + g[0] u_{s+j} with the first rows
// of phi^j (j < L) precomputed once in long double. A group's result depends only on its inputs and
// its start state, so the outputs do not depend on how the caller splits the samples into groups'
// worth of work; the samples after the last whole group run the plain recursion. Against the plain
// recursion the result differs by rounding only (each output is a sum of two terms instead of one
// chained sum; the tests hold it within 1e-12 of the peak).
#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <vector>

#include "scanbound/simulate.hpp"

namespace scanbound::detail {

class ChunkedFoh {
 public:
  static constexpr std::size_t lanes = 8;          // chunks per group (two AVX2 vectors, four SSE2)
  static constexpr std::size_t default_chunk = 256;  // L: a group of 8 x 256 samples is 16 kB a column

  // State x_0 = [u_0, 0]; chunk length L >= 1.
  ChunkedFoh(const DiscreteSystem& sys, double u0, std::size_t chunk = default_chunk);

  std::size_t chunk_length() const { return L_; }
  std::size_t group_size() const { return lanes * L_; }

  // z_m for the next group_size() samples from their inputs u (y may alias u).
  void run_group(const double* u, double* y);
  // z_m for the next `count` samples by the plain recursion (the tail after the last whole group).
  void run_sequential(const double* u, double* y, std::size_t count);
  // Either: whole groups while they fit, the rest sequentially; count arbitrary (y may alias u).
  void run(const double* u, double* y, std::size_t count);

  // The shifted state x' at the next sample.
  struct State {
    double s0, s1;
  };
  State state() const { return {s0_, s1_}; }
  void set_state(State s) {
    s0_ = s.s0;
    s1_ = s.s1;
  }

  // Split form of run_group for threads: the zero-state responses of one group (any thread; ends
  // receives the lanes' r_{c,L}, 2 per lane, and the scratch zs the lanes' r_{c,j}[0] + g[0] u);
  // then, in group order, advance() takes the ends and the group's start state s, writes the lanes'
  // start states (2 per lane) and leaves s at the next group's start (any thread, once the previous
  // group's end state is known); then finish() writes the outputs (any thread). run_group is these
  // three steps, so a group's outputs are the same to the bit whichever way it is run.
  void zero_state(const double* u, double* zs, double* ends) const;
  void advance(const double* ends, double* starts, State& s) const;
  void finish(const double* zs, const double* starts, double* y) const;
  // finish() with non-temporal stores (x86-64: SSE2 movntpd, which every x86-64 CPU has; elsewhere
  // finish itself): the same values to the bit, written around the caches, so that an output larger
  // than the caches is not read for ownership first (2 memory streams per sample instead of 3). The
  // stores are weakly ordered: the writing thread calls store_fence() before any other thread (or a
  // later normal load) relies on them.
  void finish_streaming(const double* zs, const double* starts, double* y) const;
  // run() with finish_streaming for the whole groups, then store_fence().
  void run_streaming(const double* u, double* y, std::size_t count);

 private:
  double p00_, p01_, p10_, p11_;  // phi
  double d0_, d1_, g0_;           // d and g[0]
  double L00_, L01_, L10_, L11_;  // phi^L
  std::size_t L_;
  std::vector<double> pw0_, pw1_;  // [phi^j]_{0,0}, [phi^j]_{0,1}, j = 0 .. L - 1
  std::vector<double> zs_;         // scratch of run_group: lanes x L
  double s0_, s1_;                 // x' at the next sample
};

// Orders this thread's earlier non-temporal stores before its later stores (x86: sfence).
void store_fence();

// How chunked_filter writes its outputs: `automatic` streams them (ChunkedFoh::finish_streaming)
// when the output is larger than the caches (at least `streaming_min_samples`), and writes them
// through the caches otherwise (a caller reads a short output right away, from cache).
enum class OutputStores { automatic, cached, streaming };
inline constexpr std::size_t streaming_min_samples = std::size_t{1} << 22;  // 32 MiB of output

// z_m of the whole input from equilibrium (filter_foh), with `threads` threads (0 = hardware) on
// inputs long enough to pay for them; the result does not depend on the thread count.
void chunked_filter(const DiscreteSystem& sys, std::span<const double> u, std::span<double> y,
                    std::size_t chunk = ChunkedFoh::default_chunk, unsigned threads = 1,
                    OutputStores stores = OutputStores::automatic);

// The threaded path of chunked_filter whatever the length (for the tests): tiles of `tile_groups`
// groups, handed out in order from a shared counter, chained by decoupled look-back
// (foh_chunked.cpp); threads < 2 runs ChunkedFoh::run. The same result to the bit as one thread.
void chunked_filter_tiled(const DiscreteSystem& sys, std::span<const double> u, std::span<double> y,
                          std::size_t chunk, unsigned threads, std::size_t tile_groups,
                          OutputStores stores = OutputStores::automatic);

}  // namespace scanbound::detail
