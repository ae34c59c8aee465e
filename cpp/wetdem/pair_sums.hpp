// Each particle's force and torque from its pair slots, for a block of particles: m g, minus
// the records of the pairs it found (a side, contiguous), plus those that found it (b side,
// scattered, through b_list), plus its walls' forces. The sums are those of the per-particle
// code of Scene::particle_pass, component by component in the same order, so the same bits;
// here the three components of a sum are the lanes of one 4-wide vector (the fourth lane
// carries whatever the record holds next, and is dropped), so that a record costs two loads
// and three vector operations instead of nine scalar ones (benchmarks/RESULTS.md, stop 29).
#pragma once
#include <cstdint>
#include <cstring>

#include "inline.hpp"
#include "interactions.hpp"
#include "vec.hpp"

namespace wetdem::pair_sums {

using V4 = double __attribute__((vector_size(32)));

// (through a reference: a 32-byte vector passed or returned by value has another ABI with AVX
// than without, which GCC warns about in the baseline clone)
WETDEM_INLINE inline void load4(V4& v, const double* d) {
  std::memcpy(&v, d, sizeof v);
}

// The pair table and walls a block's sums read (raw pointers, shared by all blocks).
struct Sources {
  const double* mass;  // (N,)
  double gravity[3];
  const Index* a_start;  // (N+1,)
  const Index* b_start;  // (N+1,)
  const std::int32_t* b_list;
  Index nb_list;
  const PairOut* out;
  // walls (a walled box; null in a periodic cell): CSR by particle
  const Index* wall_start;
  const std::int8_t* wall;
  const double* wall_fn;
};

// Writes force and torque of particles [i0, i1) (flat (N, 3) arrays).
WETDEM_CLONES inline void sum_block(const Sources& s, Index i0, Index i1, double* force,
                                    double* torque) {
  // (the b-side slots are scattered: fetch the one kPrefetch entries ahead, about two particles
  // on, while this one is summed)
  constexpr Index kPrefetch = 16;
  for (Index i = i0; i < i1; ++i) {
    const double m = s.mass[i];
    V4 f = {m * s.gravity[0], m * s.gravity[1], m * s.gravity[2], 0.0};
    V4 t = {0.0, 0.0, 0.0, 0.0};
    for (Index e = s.a_start[i]; e < s.a_start[i + 1]; ++e) {
      const double* d = s.out[e].force;  // force[3], couple[3], arm[2]
      V4 rf, rc;
      load4(rf, d);
      load4(rc, d + 3);
      f -= rf;
      t -= d[6] * rc;
    }
    for (Index q = s.b_start[i]; q < s.b_start[i + 1]; ++q) {
      if (q + kPrefetch < s.nb_list) __builtin_prefetch(&s.out[s.b_list[q + kPrefetch]]);
      const double* d = s.out[s.b_list[q]].force;
      V4 rf, rc;
      load4(rf, d);
      load4(rc, d + 3);
      f += rf;
      t -= d[7] * rc;
    }
    if (s.wall_start) {
      for (Index q = s.wall_start[i]; q < s.wall_start[i + 1]; ++q) {
        // (the unit normal's three components, zeros included: the per-particle code's
        // fn n product)
        const int w = s.wall[q], ax = w / 2;
        const double sign = (w % 2 == 0) ? 1.0 : -1.0;
        const V4 n = {ax == 0 ? sign : 0.0, ax == 1 ? sign : 0.0, ax == 2 ? sign : 0.0, 0.0};
        f += s.wall_fn[q] * n;
      }
    }
    for (int c = 0; c < 3; ++c) {
      force[3 * i + c] = f[c];
      torque[3 * i + c] = t[c];
    }
  }
}

}  // namespace wetdem::pair_sums
