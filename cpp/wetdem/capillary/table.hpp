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
#include <vector>

#include "wetdem/capillary/bridge.hpp"
#include "wetdem/capillary/young_laplace.hpp"

namespace wetdem::capillary {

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
  // Interpolated ln-quantities at (ln u, ln r, eta).
  void lookup(double lu, double lr, double eta, double out[kQ]) const;

 private:
  double theta_, u_min_, u_max_, r_max_, lu0_, hu_, hr_, he_;
  int nu_, nr_, ne_, failures_ = 0;
  std::vector<double> values_;       // [iu][ir][ie][q]
  std::vector<double> log_rupture_;  // [iu][ir]
  void set_steps();
};

// Evaluator: interpolates the table of its contact angle; outside the table's (u, r) domain it
// falls back to the exact solver (slow, but never wrong). Thread-safe, no allocation.
struct YoungLaplaceTable {
  double gamma = 0.0728;
  const YLTableData* table = nullptr;  // not owned; theta = table->theta()

  Bridge eval(double r1, double r2, double gap, double suction) const;
  double rupture_distance(double r1, double r2, double suction) const;
};

}  // namespace wetdem::capillary
