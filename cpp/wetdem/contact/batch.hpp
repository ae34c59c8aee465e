// A batch of sphere-sphere contacts evaluated lane by lane (structure of arrays): the contact
// mechanics of the interaction loop (normal law, tangential spring carried into the new
// tangent plane and twisted, Coulomb slip) for up to kBatch contacts at once, with no branch
// that depends on the contact, so that the compiler vectorises it across contacts. Each lane
// performs exactly the operations, in the same order, of one contact evaluated alone: the
// results are the same bits as the loop that evaluated one contact at a time (state hashes in
// benchmarks/RESULTS.md); tests/test_contact_update.py checks it against NumPy.
#pragma once
#include <cmath>

#include "../vec.hpp"

namespace wetdem::contact {

constexpr int kBatch = 32;

struct Batch {
  int m = 0;  // contacts in the batch
  // inputs, lane j
  double n[3][kBatch];     // unit normal a -> b
  double overlap[kBatch];  // > 0 [m]
  double ra[kBatch], rb[kBatch];
  double meff[kBatch];                  // m_a m_b / (m_a + m_b) [kg]
  double fcap[kBatch];                  // capillary attraction [N] (0 dry)
  double dv[3][kBatch];                 // v_b - v_a [m/s]
  double wa[3][kBatch], wb[3][kBatch];  // spins [rad/s]
  double ld[3][kBatch];  // L d, the affine velocity of b relative to a (periodic cell)
  double fs[3][kBatch];  // spring carried over (0 for a new contact); out: the new spring
  // outputs, lane j
  double f[3][kBatch];   // total force on b [N]
  double cp[3][kBatch];  // n x spring
  double fn[kBatch];     // normal contact force [N]
  double arm_a[kBatch], arm_b[kBatch];
  double viscous[kBatch];  // work of the viscous normal part this step [J]
  double slip[kBatch];     // work of sliding this step [J] (0 without slip)
};

// per: periodic cell (add L d); rot: rotations on (twist the spring). Template parameters, so
// that the loop has no branch left (GCC does not vectorise a loop-invariant one here).
template <bool per, bool rot, class Law>
WETDEM_INLINE inline void evaluate(const Law& law, Batch& B, double step) {
  const int m = B.m;
#pragma omp simd
  for (int j = 0; j < m; ++j) {
    const double n0 = B.n[0][j], n1 = B.n[1][j], n2 = B.n[2][j];
    const double overlap = B.overlap[j], ra = B.ra[j], rb = B.rb[j];
    const double arm_a = ra - 0.5 * overlap, arm_b = rb - 0.5 * overlap;
    const double wa0 = B.wa[0][j], wa1 = B.wa[1][j], wa2 = B.wa[2][j];
    const double wb0 = B.wb[0][j], wb1 = B.wb[1][j], wb2 = B.wb[2][j];
    // vc = (v_b - v_a) - wb x (arm_b n) - wa x (arm_a n) [+ L d]
    const double pb0 = arm_b * n0, pb1 = arm_b * n1, pb2 = arm_b * n2;
    const double pa0 = arm_a * n0, pa1 = arm_a * n1, pa2 = arm_a * n2;
    double vc0 = B.dv[0][j] - (wb1 * pb2 - wb2 * pb1) - (wa1 * pa2 - wa2 * pa1);
    double vc1 = B.dv[1][j] - (wb2 * pb0 - wb0 * pb2) - (wa2 * pa0 - wa0 * pa2);
    double vc2 = B.dv[2][j] - (wb0 * pb1 - wb1 * pb0) - (wa0 * pa1 - wa1 * pa0);
    vc0 = per ? vc0 + B.ld[0][j] : vc0;
    vc1 = per ? vc1 + B.ld[1][j] : vc1;
    vc2 = per ? vc2 + B.ld[2][j] : vc2;
    const double vn = (vc0 * n0 + vc1 * n1) + vc2 * n2;
    const NormalResponse nr = law.normal(overlap, -vn, ra, rb, B.meff[j]);

    // Carry the spring into the new tangent plane (keeping its length), then twist it with
    // the pair's mean spin about the normal (only where it has a length).
    double fs0 = B.fs[0][j], fs1 = B.fs[1][j], fs2 = B.fs[2][j];
    const double len = std::sqrt((fs0 * fs0 + fs1 * fs1) + fs2 * fs2);
    const double fd = (fs0 * n0 + fs1 * n1) + fs2 * n2;
    double q0 = fs0 - fd * n0, q1 = fs1 - fd * n1, q2 = fs2 - fd * n2;
    const double l2 = std::sqrt((q0 * q0 + q1 * q1) + q2 * q2);
    const double sc = len / l2;
    const bool scale = l2 > 0;
    q0 = scale ? q0 * sc : q0;
    q1 = scale ? q1 * sc : q1;
    q2 = scale ? q2 * sc : q2;
    const double tw = step * 0.5 * (((wa0 + wb0) * n0 + (wa1 + wb1) * n1) + (wa2 + wb2) * n2);
    const double r0 = q0 + tw * (n1 * q2 - n2 * q1);
    const double r1 = q1 + tw * (n2 * q0 - n0 * q2);
    const double r2 = q2 + tw * (n0 * q1 - n1 * q0);
    const bool carry = len > 0;
    fs0 = carry ? (rot ? r0 : q0) : fs0;
    fs1 = carry ? (rot ? r1 : q1) : fs1;
    fs2 = carry ? (rot ? r2 : q2) : fs2;

    const double vt0 = vc0 - vn * n0, vt1 = vc1 - vn * n1, vt2 = vc2 - vn * n2;
    const double kt = law.kt(overlap, ra, rb);
    const double ks = kt * step;
    fs0 -= ks * vt0;
    fs1 -= ks * vt1;
    fs2 -= ks * vt2;
    const double fmax = law.tan_phi * nr.force;
    B.viscous[j] = (nr.force - nr.elastic) * (-vn) * step;
    const double f2 = (fs0 * fs0 + fs1 * fs1) + fs2 * fs2;
    // slip: work of the sliding force over the slip displacement (|F_trial| - F_max) / kt
    const bool slides = f2 > fmax * fmax;
    const double ft = std::sqrt(f2);
    const double work = fmax * (ft - fmax) / kt;
    B.slip[j] = (slides && kt > 0) ? work : 0.0;
    const double cut = fmax / ft;
    fs0 = slides ? fs0 * cut : fs0;
    fs1 = slides ? fs1 * cut : fs1;
    fs2 = slides ? fs2 * cut : fs2;
    const double fnet = nr.force - B.fcap[j];
    B.f[0][j] = fnet * n0 + fs0;
    B.f[1][j] = fnet * n1 + fs1;
    B.f[2][j] = fnet * n2 + fs2;
    B.fs[0][j] = fs0;
    B.fs[1][j] = fs1;
    B.fs[2][j] = fs2;
    B.cp[0][j] = n1 * fs2 - n2 * fs1;
    B.cp[1][j] = n2 * fs0 - n0 * fs2;
    B.cp[2][j] = n0 * fs1 - n1 * fs0;
    B.fn[j] = nr.force;
    B.arm_a[j] = arm_a;
    B.arm_b[j] = arm_b;
  }
}

// The batch loop compiled for AVX2 and the baseline (WETDEM_CLONES, inline.hpp).
template <bool per, bool rot, class Law>
WETDEM_CLONES void evaluate_batch(const Law& law, Batch& B, double step) {
  evaluate<per, rot>(law, B, step);
}

}  // namespace wetdem::contact
