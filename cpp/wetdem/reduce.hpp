// Deterministic parallel reductions: fixed-size blocks summed in block order, so the result
// does not depend on the number of threads (only on the data).
#pragma once
#include <algorithm>
#include <array>
#include <vector>

#include "vec.hpp"

namespace wetdem {

constexpr Index kReduceBlock = 2048;
// A sum over fewer blocks than this runs on one thread. The main job's 1000 spheres (3 blocks
// of pairs) took 15.1 s on one thread and 14.7-17.5 s on two; with another process busy on
// one of the two cores, 15.1 s and 60 s: OpenMP's waiting thread spins on the core that the
// working one needs. From 4 blocks on, each of two threads gets at least two.
constexpr Index kMinParallelBlocks = 4;

inline Index n_blocks(Index n) {
  return (n + kReduceBlock - 1) / kReduceBlock;
}

// Sum of K components produced by f(i0, i1, out) over the fixed blocks [i0, i1) of [0, n);
// f adds the block's items into out[0..K) in increasing order.
template <int K, class F>
std::array<double, K> block_sum_ranges(Index n, F&& f) {
  const Index nb = n_blocks(n);
  std::vector<std::array<double, K>> part(static_cast<size_t>(nb));
  // small loops stay serial: a parallel region costs more than it saves (and much more on a
  // loaded machine); the result does not depend on it. The blocks go to whichever thread is
  // free (dynamic): on a shared VM one vCPU can run at half the speed of the other for minutes
  // (its host core's sibling busy), and a static half for each waits for the slower one. On
  // two threads, interleaved A/Bs (benchmarks/RESULTS.md, stop 27): dry10k x1.26 (minima and
  // medians; one vCPU at 1.1, the other at 2.3 G dependent adds per second) and x1.18
  // (medians, vCPUs varying), dry100k x1.08, wet10k x1.15; on one thread the same within 3 %.
  // The partial sums stay those of the fixed blocks, summed in block order: the same bits.
#pragma omp parallel for schedule(dynamic, 1) if (nb >= kMinParallelBlocks)
  for (Index b = 0; b < nb; ++b) {
    std::array<double, K> acc{};
    f(b * kReduceBlock, std::min(n, (b + 1) * kReduceBlock), acc);
    part[static_cast<size_t>(b)] = acc;
  }
  std::array<double, K> tot{};
  for (const auto& p : part)
    for (int k = 0; k < K; ++k) tot[k] += p[k];
  return tot;
}

// Sum of K components produced by f(i, out) for i in [0, n); f adds into out[0..K).
template <int K, class F>
std::array<double, K> block_sum(Index n, F&& f) {
  return block_sum_ranges<K>(n, [&](Index i0, Index i1, std::array<double, K>& acc) {
    for (Index i = i0; i < i1; ++i) f(i, acc);
  });
}

// Largest value of f(i) (exact whatever the order).
template <class F>
double block_max(Index n, F&& f) {
  double m = 0.0;
#pragma omp parallel for schedule(static) reduction(max : m) if (n > kReduceBlock)
  for (Index i = 0; i < n; ++i) m = std::max(m, f(i));
  return m;
}

}  // namespace wetdem
