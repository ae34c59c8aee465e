#include "wetdem/capillary/table.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <utility>

namespace wetdem::capillary {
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
#ifdef WETDEM_HAVE_OPENMP
#pragma omp parallel for schedule(dynamic, 1) reduction(+ : failures)
#endif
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
  finish();
}

void YLTableData::finish() {
  fvalues_.assign(values_.begin(), values_.end());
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
  finish();
}

}  // namespace wetdem::capillary
