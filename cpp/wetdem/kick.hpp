// The velocity update between two force evaluations for a block of particles, lane by lane
// over the flat (3 n) force, torque, velocity and spin arrays: Cundall's local damping, the
// second half kick of this step and the first half kick of the next. The particle pass
// (Scene::particle_pass) runs it on blocks of kKickBlock particles whose force and torque sums
// it has just stored, when both half kicks are half a step and no energy is tracked; each lane
// performs exactly the operations, in the same order, of the per-particle code it replaces
// (the same bits; tests/test_lane_kicks.py). Done per particle, the six damping terms were
// about a third of the pass's time without the pair sums (110 of 300 us per dry10k step on one
// thread, benchmarks/RESULTS.md stop 29): a sign select and a copysign per component, through
// the integer unit. Across particles they are a few vector bit operations.
#pragma once
#include <cmath>

#include "inline.hpp"
#include "vec.hpp"

namespace wetdem::kick {

constexpr Index kKickBlock = 256;  // particles a block: its coefficients stay in the L1 cache

// -alpha |f| sign(v), +0 where v = +-0, as copysign(mag, -v) and a select (mag = alpha |f| >=
// 0): bit for bit the integer form of the per-particle code (scene.cpp, damping_term),
// NaN v included (v != 0 is true for it, and -v flips its sign bit as the integer form does).
WETDEM_INLINE inline double damping_lane(double mag, double v) {
  const double s = std::copysign(mag, -v);
  return v != 0.0 ? s : 0.0;
}

// m = 3 x (particles in the block). cm and ci: half dt / mass and half dt / inertia, per lane.
// f, t: the pair sums in, the damped force and torque out; v, w: advanced by both half kicks,
// each through the damped force as the per-particle code does: v + c f, then + c f again.
template <bool damp, bool rot>
WETDEM_INLINE inline void damp_and_kick(Index m, double alpha, const double* cm, const double* ci,
                                        double* f, double* t, double* v, double* w) {
#pragma omp simd
  for (Index e = 0; e < m; ++e) {
    double fe = f[e], te = t[e];
    const double ve = v[e], we = w[e];
    if (damp) {
      fe = fe + damping_lane(alpha * std::abs(fe), ve);
      // (without rotations the per-particle code adds +0, which turns a -0 torque into +0)
      te = te + (rot ? damping_lane(alpha * std::abs(te), we) : 0.0);
    }
    f[e] = fe;
    t[e] = te;
    const double vh = ve + cm[e] * fe;  // second half kick of this step
    v[e] = vh + cm[e] * fe;             // first half kick of the next
    if (rot) {
      const double wh = we + ci[e] * te;
      w[e] = wh + ci[e] * te;
    }
  }
}

// The kernel compiled for AVX2 (4 lanes) and the baseline (2 lanes), picked at load time
// (WETDEM_CLONES, inline.hpp); -ffp-contract=off keeps every product and sum rounded alone.
template <bool damp, bool rot>
WETDEM_CLONES void damp_and_kick_block(Index m, double alpha, const double* cm, const double* ci,
                                       double* f, double* t, double* v, double* w) {
  damp_and_kick<damp, rot>(m, alpha, cm, ci, f, t, v, w);
}

}  // namespace wetdem::kick
