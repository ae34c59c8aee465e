#include "wetdem/capillary/table.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <utility>

namespace wetdem::capillary {
namespace {

// 4-point Lagrange stencil on a uniform grid of n nodes; x in index units.
inline void stencil(double x, int n, int& i0, double w[4]) {
  int i = static_cast<int>(std::floor(x)) - 1;
  i = std::clamp(i, 0, n - 4);
  i0 = i;
  const double t = x - i;
  const double t1 = t - 1.0, t2 = t - 2.0, t3 = t - 3.0;
  w[0] = -t1 * t2 * t3 / 6.0;
  w[1] = t * t2 * t3 / 2.0;
  w[2] = -t * t1 * t3 / 2.0;
  w[3] = t * t1 * t2 / 6.0;
}

}  // namespace

void YLTableData::set_steps() {
  if (nu_ < 4 || nr_ < 4 || ne_ < 4) throw std::invalid_argument("table grid counts must be >= 4");
  lu0_ = std::log(u_min_);
  hu_ = (std::log(u_max_) - lu0_) / (nu_ - 1);
  hr_ = std::log(r_max_) / (nr_ - 1);
  he_ = 1.0 / (ne_ - 1);
}

YLTableData::YLTableData(double theta, int nu, int nr, int ne, double u_min, double u_max,
                         double r_max)
    : theta_(theta), u_min_(u_min), u_max_(u_max), r_max_(r_max), nu_(nu), nr_(nr), ne_(ne) {
  set_steps();
  values_.assign(static_cast<size_t>(nu_) * nr_ * ne_ * kQ,
                 std::numeric_limits<double>::quiet_NaN());
  log_rupture_.assign(static_cast<size_t>(nu_) * nr_, std::numeric_limits<double>::quiet_NaN());
  int failures = 0;
  const std::int64_t npair = static_cast<std::int64_t>(nu_) * nr_;
#pragma omp parallel for schedule(dynamic, 1) reduction(+ : failures)
  for (std::int64_t k = 0; k < npair; ++k) {
    const int iu = static_cast<int>(k / nr_), ir = static_cast<int>(k % nr_);
    const double u = std::exp(lu0_ + iu * hu_), r = std::exp(ir * hr_);
    const double a = 2.0 / (1.0 + r), b = 2.0 * r / (1.0 + r);
    YLFamily fam;
    if (!yl_family(u, a, b, theta_, fam)) {
      failures += ne_;
      continue;
    }
    log_rupture_[k] = std::log(fam.rupture);
    for (int ie = 0; ie < ne_; ++ie) {
      const double eta = ie * he_;
      const double g = fam.rupture * (1.0 - eta * eta);
      const double d = (ie == 0) ? fam.fold_delta : yl_stable_delta(fam, ie == ne_ - 1 ? 0.0 : g);
      const YLProfile p = yl_profile(u, a, b, theta_, d);
      double* v = &values_[(static_cast<size_t>(k) * ne_ + ie) * kQ];
      if (!p.valid) {
        ++failures;
        continue;
      }
      v[0] = std::log(p.force);
      v[1] = std::log(p.volume);
      v[2] = std::log(p.delta1);
      v[3] = std::log(p.delta2);
      v[4] = std::log(p.neck);
      v[5] = std::log(p.area_lg);
      v[6] = std::log(p.nn11);
      v[7] = std::log(p.nn33);
    }
  }
  failures_ = failures;
}

YLTableData::YLTableData(double theta, int nu, int nr, int ne, double u_min, double u_max,
                         double r_max, std::vector<double> values, std::vector<double> log_rupture)
    : theta_(theta),
      u_min_(u_min),
      u_max_(u_max),
      r_max_(r_max),
      nu_(nu),
      nr_(nr),
      ne_(ne),
      values_(std::move(values)),
      log_rupture_(std::move(log_rupture)) {
  set_steps();
  if (values_.size() != static_cast<size_t>(nu_) * nr_ * ne_ * kQ ||
      log_rupture_.size() != static_cast<size_t>(nu_) * nr_)
    throw std::invalid_argument("table data has the wrong size");
  for (double v : values_)
    if (!std::isfinite(v)) ++failures_;
}

double YLTableData::rupture(double lu, double lr) const {
  int i0, j0;
  double wu[4], wr[4];
  stencil((lu - lu0_) / hu_, nu_, i0, wu);
  stencil(lr / hr_, nr_, j0, wr);
  double acc = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double* row = &log_rupture_[static_cast<size_t>(i0 + i) * nr_ + j0];
    acc += wu[i] * (wr[0] * row[0] + wr[1] * row[1] + wr[2] * row[2] + wr[3] * row[3]);
  }
  return std::exp(acc);
}

void YLTableData::lookup(double lu, double lr, double eta, double out[kQ]) const {
  int i0, j0, k0;
  double wu[4], wr[4], we[4];
  stencil((lu - lu0_) / hu_, nu_, i0, wu);
  stencil(lr / hr_, nr_, j0, wr);
  stencil(eta / he_, ne_, k0, we);
  double acc[kQ] = {};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const double wij = wu[i] * wr[j];
      const double* base =
          &values_[((static_cast<size_t>(i0 + i) * nr_ + (j0 + j)) * ne_ + k0) * kQ];
      for (int k = 0; k < 4; ++k) {
        const double w = wij * we[k];
        const double* v = base + k * kQ;
        for (int q = 0; q < kQ; ++q) acc[q] += w * v[q];
      }
    }
  for (int q = 0; q < kQ; ++q) out[q] = acc[q];
}

Bridge YoungLaplaceTable::eval(double r1, double r2, double gap, double suction) const {
  const double L = 0.5 * (r1 + r2);
  const bool swapped = r1 > r2;
  const double rs = swapped ? r2 : r1, rl = swapped ? r1 : r2;
  const double u = suction * L / gamma, r = rl / rs;
  if (!table->in_domain(u, r)) return YoungLaplace{gamma, table->theta()}.eval(r1, r2, gap, suction);
  const double lu = std::log(u), lr = std::log(r);
  Bridge br;
  const double drup = table->rupture(lu, lr);
  br.rupture = drup * L;
  const double g = std::fmax(gap, 0.0) / L;
  if (!(g <= drup)) return br;
  const double eta = std::sqrt(std::fmax(0.0, 1.0 - g / drup));
  double v[YLTableData::kQ];
  table->lookup(lu, lr, eta, v);
  br.exists = true;
  br.force = 2.0 * kPi * gamma * L * std::exp(v[0]);
  br.volume = std::exp(v[1]) * L * L * L;
  const double ds = std::exp(v[2]), dl = std::exp(v[3]);
  br.filling1 = swapped ? dl : ds;
  br.filling2 = swapped ? ds : dl;
  br.neck = std::exp(v[4]) * L;
  br.area_lg = std::exp(v[5]) * L * L;
  br.nn11 = std::exp(v[6]) * L * L;
  br.nn33 = std::exp(v[7]) * L * L;
  br.wetted1 = cap_area(r1, br.filling1);
  br.wetted2 = cap_area(r2, br.filling2);
  return br;
}

double YoungLaplaceTable::rupture_distance(double r1, double r2, double suction) const {
  const double L = 0.5 * (r1 + r2);
  const double u = suction * L / gamma, r = std::max(r1, r2) / std::min(r1, r2);
  if (!table->in_domain(u, r))
    return YoungLaplace{gamma, table->theta()}.rupture_distance(r1, r2, suction);
  return table->rupture(std::log(u), std::log(r)) * L;
}

}  // namespace wetdem::capillary
