// Fast path: dimensionless tables of the exact Young-Laplace solution, one per contact angle,
// with local tricubic (4-point Lagrange) interpolation.
//
// Coordinates (L = (R1 + R2)/2, u = s L / gamma, r = R_large / R_small >= 1):
//   x = ln u  in [ln u_min, ln u_max]   (uniform)
//   y = ln r  in [0, ln r_max]          (uniform)
//   eta = sqrt(1 - D / D_rup) in [0, 1] (uniform; eta = 0 is the rupture fold, eta = 1 contact)
// The fold is a square-root singularity in D, so quantities are analytic in eta; D_rup(u, r)
// is tabulated separately on (x, y), so rupture happens exactly at the table's D_rup.
// Stored per node (8 doubles, one cache line): ln f (f = F/(2 pi gamma L)), ln V*, ln delta_small,
// ln delta_large, ln neck*, ln A_lg*, ln nn11*, ln nn33* (lengths in L).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "wetdem/capillary/bridge.hpp"
#include "wetdem/capillary/young_laplace.hpp"
#include "wetdem/fminmax.hpp"
#include "wetdem/inline.hpp"

namespace wetdem::capillary {

// exp(x) for |x| < 700, ~2 ulp, written so that a loop over it vectorises with plain SSE2
// (std::exp does not vectorise without -ffast-math): x = n ln2 + r, |r| <= ln2/2, degree-12
// Taylor polynomial in r, 2^n assembled from the integer bits of the rounding shift.
WETDEM_INLINE inline double exp_poly(double x) {
  constexpr double kLog2e = 1.4426950408889634, kLn2Hi = 6.93147180369123816490e-01,
                   kLn2Lo = 1.90821492927058770002e-10;
  constexpr double kShift = 6755399441055744.0;  // 1.5 * 2^52: t - kShift = round(x log2 e)
  std::int64_t shift_bits;
  std::memcpy(&shift_bits, &kShift, sizeof kShift);
  const double t = x * kLog2e + kShift;
  const double n = t - kShift;
  const double r = (x - n * kLn2Hi) - n * kLn2Lo;
  double p = 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  std::int64_t tb;
  std::memcpy(&tb, &t, sizeof t);
  const std::int64_t sb = (tb - shift_bits + 1023) << 52;
  double scale;
  std::memcpy(&scale, &sb, sizeof scale);
  return p * scale;
}

// out[i] = exp_poly(in[i]), i < N.
template <int N>
inline void exp_fast(const double* in, double* out) {
  for (int i = 0; i < N; ++i) out[i] = exp_poly(in[i]);
}

class YLTableData {
 public:
  static constexpr int kQ = 8;

  // Builds the table (OpenMP over (u, r) nodes). Grid counts >= 4.
  YLTableData(double theta, int nu, int nr, int ne, double u_min, double u_max, double r_max);
  // Wraps previously built values (e.g. from a disk cache); sizes must match.
  YLTableData(double theta, int nu, int nr, int ne, double u_min, double u_max, double r_max,
              std::vector<double> values, std::vector<double> log_rupture);

  double theta() const { return theta_; }
  int nu() const { return nu_; }
  int nr() const { return nr_; }
  int ne() const { return ne_; }
  double u_min() const { return u_min_; }
  double u_max() const { return u_max_; }
  double r_max() const { return r_max_; }
  int failures() const { return failures_; }
  const std::vector<double>& values() const { return values_; }
  const std::vector<double>& log_rupture() const { return log_rupture_; }

  bool in_domain(double u, double r) const {
    return u >= u_min_ && u <= u_max_ && r >= 1.0 && r <= r_max_;
  }
  // Dimensionless rupture gap D_rup / L.
  double rupture(double lu, double lr) const;
  // Interpolated quantities (exp of the interpolated logs) at (ln u, ln r, eta). Accumulates in
  // float from a float copy of the table (4-wide SIMD; ~1e-6 relative, far below the interpolation
  // error).
  void lookup(double lu, double lr, double eta, double out[kQ]) const;

  // Both in one pass sharing the (u, r) stencil: drup = D_rup / L; returns false (out untouched)
  // when the dimensionless gap g exceeds it. M: only the first M quantities are filled in.
  template <int M = kQ>
  bool interpolate(double lu, double lr, double g, double& drup, double out[kQ]) const;

  // The pieces of interpolate(), for callers that keep what depends on (u, r) alone (the DEM's
  // per-pair slots): the (u, r) stencil, the rupture gap from it, the eta stencil, the
  // (u, r)-weighted column of 4 eta nodes x M quantities (float), and its contraction over eta
  // to values. interpolate<M>() is exactly these steps, so both give the same bits.
  void ur_stencil(double lu, double lr, int& i0, int& j0, double wu[4], double wr[4]) const {
    stencil((lu - lu0_) / hu_, nu_, i0, wu);
    stencil(lr / hr_, nr_, j0, wr);
  }
  double rupture_at(int i0, int j0, const double wu[4], const double wr[4]) const;
  void eta_stencil(double eta, int& k0, double we[4]) const { stencil(eta / he_, ne_, k0, we); }
  template <int M>
  void column(int i0, int j0, int k0, const double wu[4], const double wr[4], float col[]) const;
  template <int M>
  static void contract(const float col[], const double we[4], double out[]);
  // contract() before its exponentials: the M interpolated logarithms
  template <int M>
  static void contract_logs(const float col[], const double we[4], double res[]);

  // 4-point Lagrange stencil on a uniform grid of n nodes; x in index units.
  // (kept inline in the DEM loop: GCC put it out of line there, 3.9 % of a wet step in calls)
  WETDEM_INLINE static void stencil(double x, int n, int& i0, double w[4]) {
    int i = static_cast<int>(x) - 1;  // x >= 0 inside the domain; truncation = floor there
    i = i < 0 ? 0 : (i > n - 4 ? n - 4 : i);
    i0 = i;
    const double t = x - i;
    const double t1 = t - 1.0, t2 = t - 2.0, t3 = t - 3.0;
    w[0] = -t1 * t2 * t3 / 6.0;
    w[1] = t * t2 * t3 / 2.0;
    w[2] = -t * t1 * t3 / 2.0;
    w[3] = t * t1 * t2 / 6.0;
  }

 private:
  double theta_, u_min_, u_max_, r_max_, lu0_, hu_, hr_, he_;
  int nu_, nr_, ne_, failures_ = 0;
  std::vector<double> values_;       // [iu][ir][ie][q]
  std::vector<double> log_rupture_;  // [iu][ir]
  std::vector<float> fvalues_;       // float copy of values_ used by lookup()
  void set_steps();
  void finish();
};

// What the DEM keeps per pair slot for the table law: everything that depends only on the two
// radii at this table and suction (the (u, r) stencil's rupture gap, and the (u, r)-weighted
// column of the current eta cell) for the one quantity the step needs, the force. Keyed by the
// radii, so a slot that a rebuild hands to another pair of the same radii stays valid; the
// owner resets all slots when the suction or the law changes. A bridge's volume and filling
// angles are outputs under suction control, not state: the step leaves them out and the owner
// evaluates them when they are read (eval_dem). 64 bytes, aligned: one cache line. (The slot
// held all four quantities in 128 bytes before; the wet10k step was 14-17 % slower.)
struct alignas(64) TableSlot {
  double r1 = std::numeric_limits<double>::quiet_NaN(), r2 = r1;
  // inside the domain, D_rup / L (the rupture distance is drup L); outside, the exact
  // solver's rupture distance [m]
  double drup = 0.0;
  std::int32_t k0 = -1;    // eta stencil origin of col (-1: none yet)
  std::int8_t inside = 0;  // (u, r) inside the table's domain
  std::int8_t touch = 0;   // f is the bridge at g = 0 (a pair in contact: the same every step)
  float col[4] = {};       // column<1>() at k0: ln f at the 4 eta nodes
  double f = 0.0;          // the last bridge found: its force, in units of 2 pi gamma L
  // the rupture distance [m] for these radii (the bits that prepare() returned)
  double rupture(double ra, double rb) const { return inside ? drup * (0.5 * (ra + rb)) : drup; }
};
static_assert(sizeof(TableSlot) == 64, "a table slot fills one cache line");

// The bridges of a chunk of the DEM loop that need the table, evaluated stage by stage
// (YoungLaplaceTable::eval_dem_begin queues one, eval_dem_finish evaluates all queued).
// One bridge alone is a chain of dependent steps (two divisions, a square root, a third
// division and the stencil's, the contraction, four exponentials) that the core waits on;
// a stage over the queued bridges has independent iterations that overlap.
struct TableBatch {
  static constexpr int kMax = 32;
  int m = 0;              // bridges queued
  TableSlot* slot[kMax];  // each one's slot, where its values go
  double r1[kMax], r2[kMax], g[kMax];
};

// Evaluator: interpolates the table of its contact angle; outside the table's (u, r) domain it
// falls back to the exact solver (slow, but never wrong). Thread-safe, no allocation.
struct YoungLaplaceTable {
  double gamma = 0.0728;
  const YLTableData* table = nullptr;  // not owned; theta = table->theta()

  Bridge eval(double r1, double r2, double gap, double suction) const;
  // What the DEM reports (exists, force, volume, filling angles, rupture): the same bits as
  // eval() for these fields, without the neck, areas and fabric terms (half the blend, no sin).
  Bridge eval_dem(double r1, double r2, double gap, double suction) const;
  // The same bits as eval_dem() for exists, force and rupture, reusing what `slot` holds for
  // these radii (on a hit, one square root, the eta stencil, a 4-term contraction and one
  // exponential), in two parts for a batch of bridges (the DEM loop's chunk). eval_dem_begin: true
  // when the bridge is queued in `tb` (after eval_dem_finish(tb, suction), slot_bridge() gives it);
  // false when `br` is final (apart past the rupture gap, the slot's last bridge again, or outside
  // the table's domain). At most TableBatch::kMax bridges between finishes.
  bool eval_dem_begin(double r1, double r2, double gap, double suction, TableSlot& slot, Bridge& br,
                      TableBatch& tb) const;
  void eval_dem_finish(TableBatch& tb, double suction) const;
  // The bridge that a slot holds for these radii (its last one, or the one just finished):
  // exists, force and rupture; the volume and filling angles are eval_dem()'s.
  void slot_bridge(double r1, double r2, const TableSlot& slot, Bridge& br) const {
    br.rupture = slot.rupture(r1, r2);
    set_force(slot.f, 0.5 * (r1 + r2), br);
  }
  // Fills slot for these radii (domain, rupture gap; no column yet) and returns the rupture
  // distance [m] (the bits of rupture_distance() inside the domain, which this then is).
  double prepare(double r1, double r2, double suction, TableSlot& slot) const;
  double rupture_distance(double r1, double r2, double suction) const;

 private:
  // A bridge of dimensionless force f (the slot's) at half the radius sum L.
  void set_force(double f, double L, Bridge& br) const {
    br.exists = true;
    br.force = 2.0 * kPi * gamma * L * f;
  }
  // The bridge from the first four dimensionless values (force, volume, filling angles of the
  // small and the large sphere) at half the radius sum L; swapped: r1 is the larger sphere.
  void set_bridge(const double* v, double L, bool swapped, Bridge& br) const {
    br.exists = true;
    br.force = 2.0 * kPi * gamma * L * v[0];
    br.volume = v[1] * L * L * L;
    br.filling1 = swapped ? v[3] : v[2];
    br.filling2 = swapped ? v[2] : v[3];
  }
  // The first M tabulated quantities into v and the fields of br they give (rupture, exists,
  // force, volume, filling angles). False outside the table's domain: br is then the exact
  // solver's whole bridge.
  template <int M>
  bool lookup_bridge(double r1, double r2, double gap, double suction, Bridge& br, double* v) const;
};

inline double YLTableData::rupture_at(int i0, int j0, const double wu[4],
                                      const double wr[4]) const {
  double acc = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double* row = &log_rupture_[static_cast<size_t>(i0 + i) * nr_ + j0];
    acc += wu[i] * (wr[0] * row[0] + wr[1] * row[1] + wr[2] * row[2] + wr[3] * row[3]);
  }
  double e;
  exp_fast<1>(&acc, &e);
  return e;
}

inline double YLTableData::rupture(double lu, double lr) const {
  int i0, j0;
  double wu[4], wr[4];
  ur_stencil(lu, lr, i0, j0, wu, wr);
  return rupture_at(i0, j0, wu, wr);
}

template <int M>
inline void YLTableData::column(int i0, int j0, int k0, const double wu[4], const double wr[4],
                                float col[]) const {
  static_assert(M >= 1 && M <= kQ, "column: 1 <= M <= kQ");
  // For fixed (i, j) the 4 eta nodes x 8 quantities are 32 contiguous floats: accumulate the
  // (u, r)-weighted blocks (vectorises); col[e M + m] is node k0 + e, quantity m.
  for (int m = 0; m < 4 * M; ++m) col[m] = 0.0f;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const float wij = static_cast<float>(wu[i] * wr[j]);
      const float* base =
          &fvalues_[((static_cast<size_t>(i0 + i) * nr_ + (j0 + j)) * ne_ + k0) * kQ];
      if constexpr (M == kQ) {
        for (int m = 0; m < 4 * kQ; ++m) col[m] += wij * base[m];
      } else {
        for (int e = 0; e < 4; ++e)
          for (int m = 0; m < M; ++m) col[e * M + m] += wij * base[e * kQ + m];
      }
    }
}

template <int M>
inline void YLTableData::contract_logs(const float col[], const double we[4], double res[]) {
  for (int q = 0; q < M; ++q)
    res[q] = we[0] * col[q] + we[1] * col[M + q] + we[2] * col[2 * M + q] + we[3] * col[3 * M + q];
}

template <int M>
inline void YLTableData::contract(const float col[], const double we[4], double out[]) {
  double res[M];
  contract_logs<M>(col, we, res);
  exp_fast<M>(res, out);
}

inline void YLTableData::lookup(double lu, double lr, double eta, double out[kQ]) const {
  int i0, j0, k0;
  double wu[4], wr[4], we[4];
  ur_stencil(lu, lr, i0, j0, wu, wr);
  eta_stencil(eta, k0, we);
  float col[4 * kQ];
  column<kQ>(i0, j0, k0, wu, wr, col);
  contract<kQ>(col, we, out);
}

template <int M>
inline bool YLTableData::interpolate(double lu, double lr, double g, double& drup,
                                     double out[kQ]) const {
  int i0, j0, k0;
  double wu[4], wr[4], we[4];
  ur_stencil(lu, lr, i0, j0, wu, wr);
  drup = rupture_at(i0, j0, wu, wr);
  if (!(g <= drup)) return false;
  const double eta = std::sqrt(fmax_num(0.0, 1.0 - g / drup));
  eta_stencil(eta, k0, we);
  float col[4 * M];
  column<M>(i0, j0, k0, wu, wr, col);
  contract<M>(col, we, out);
  return true;
}

template <int M>
inline bool YoungLaplaceTable::lookup_bridge(double r1, double r2, double gap, double suction,
                                             Bridge& br, double* v) const {
  const double L = 0.5 * (r1 + r2);
  const bool swapped = r1 > r2;
  const double rs = swapped ? r2 : r1, rl = swapped ? r1 : r2;
  const double u = suction * L / gamma, r = rl / rs;
  if (!table->in_domain(u, r)) {
    br = YoungLaplace{gamma, table->theta()}.eval(r1, r2, gap, suction);
    return false;
  }
  double drup;
  const bool ok = table->interpolate<M>(std::log(u), std::log(r), fmax_num(gap, 0.0) / L, drup, v);
  br.rupture = drup * L;
  if (ok) set_bridge(v, L, swapped, br);
  return true;
}

inline Bridge YoungLaplaceTable::eval(double r1, double r2, double gap, double suction) const {
  Bridge br;
  double v[YLTableData::kQ];
  if (!lookup_bridge<YLTableData::kQ>(r1, r2, gap, suction, br, v) || !br.exists) return br;
  const double L = 0.5 * (r1 + r2);
  br.neck = v[4] * L;
  br.area_lg = v[5] * L * L;
  br.nn11 = v[6] * L * L;
  br.nn33 = v[7] * L * L;
  br.wetted1 = cap_area(r1, br.filling1);
  br.wetted2 = cap_area(r2, br.filling2);
  return br;
}

inline Bridge YoungLaplaceTable::eval_dem(double r1, double r2, double gap, double suction) const {
  Bridge br;
  double v[YLTableData::kQ];
  lookup_bridge<4>(r1, r2, gap, suction, br, v);
  return br;
}

inline double YoungLaplaceTable::prepare(double r1, double r2, double suction,
                                         TableSlot& slot) const {
  const double L = 0.5 * (r1 + r2);
  const double rs = r1 > r2 ? r2 : r1, rl = r1 > r2 ? r1 : r2;
  const double u = suction * L / gamma, r = rl / rs;
  slot.r1 = r1;
  slot.r2 = r2;
  slot.k0 = -1;
  slot.touch = 0;
  slot.inside = table->in_domain(u, r);
  if (!slot.inside) {
    slot.drup = YoungLaplace{gamma, table->theta()}.rupture_distance(r1, r2, suction);
    return slot.drup;
  }
  int i0, j0;
  double wu[4], wr[4];
  table->ur_stencil(std::log(u), std::log(r), i0, j0, wu, wr);
  slot.drup = table->rupture_at(i0, j0, wu, wr);
  return slot.drup * L;
}

inline bool YoungLaplaceTable::eval_dem_begin(double r1, double r2, double gap, double suction,
                                              TableSlot& slot, Bridge& br, TableBatch& tb) const {
  if (!(slot.r1 == r1 && slot.r2 == r2)) prepare(r1, r2, suction, slot);
  if (!slot.inside) {
    br = YoungLaplace{gamma, table->theta()}.eval(r1, r2, gap, suction);
    return false;
  }
  const double L = 0.5 * (r1 + r2);
  const double g = fmax_num(gap, 0.0) / L;
  br.rupture = slot.drup * L;
  if (!(g <= slot.drup)) return false;
  if (g == 0.0 && slot.touch) {  // (a contact hits every step)
    set_force(slot.f, L, br);
    return false;
  }
  const int i = tb.m++;
  tb.slot[i] = &slot;
  tb.r1[i] = r1;
  tb.r2[i] = r2;
  tb.g[i] = g;
  return true;
}

inline void YoungLaplaceTable::eval_dem_finish(TableBatch& tb, double suction) const {
  constexpr int kMax = TableBatch::kMax;
  const int m = tb.m;
  int k0[kMax];
  double we[kMax][4], logs[kMax], f[kMax];
  for (int i = 0; i < m; ++i) {
    const double eta = std::sqrt(fmax_num(0.0, 1.0 - tb.g[i] / tb.slot[i]->drup));
    table->eta_stencil(eta, k0[i], we[i]);
  }
  for (int i = 0; i < m; ++i) {
    TableSlot& slot = *tb.slot[i];
    if (k0[i] != slot.k0) {  // entered another eta cell: re-weight its column (rare)
      const double r1 = tb.r1[i], r2 = tb.r2[i], L = 0.5 * (r1 + r2);
      const double rs = r1 > r2 ? r2 : r1, rl = r1 > r2 ? r1 : r2;
      int i0, j0;
      double wu[4], wr[4];
      table->ur_stencil(std::log(suction * L / gamma), std::log(rl / rs), i0, j0, wu, wr);
      table->column<1>(i0, j0, k0[i], wu, wr, slot.col);
      slot.k0 = k0[i];
    }
    YLTableData::contract_logs<1>(slot.col, we[i], &logs[i]);
  }
  for (int i = 0; i < m; ++i) f[i] = exp_poly(logs[i]);
  for (int i = 0; i < m; ++i) {
    TableSlot& slot = *tb.slot[i];
    slot.f = f[i];
    slot.touch = tb.g[i] == 0.0;
  }
  tb.m = 0;
}

inline double YoungLaplaceTable::rupture_distance(double r1, double r2, double suction) const {
  const double L = 0.5 * (r1 + r2);
  const double u = suction * L / gamma, r = fmax_num(r1, r2) / fmin_num(r1, r2);
  if (!table->in_domain(u, r))
    return YoungLaplace{gamma, table->theta()}.rupture_distance(r1, r2, suction);
  return table->rupture(std::log(u), std::log(r)) * L;
}

}  // namespace wetdem::capillary
