// Constant-suction bridge families parametrised by the filling angle delta1 on sphere 1:
// grid scan, fold (rupture = largest gap) and the two roots of gap(delta1) = g. Shared by the
// exact Young-Laplace solver and the toroidal approximation. No allocation.
#pragma once

#include <cmath>
#include <limits>

#include "wetdem/capillary/bridge.hpp"
#include "wetdem/fminmax.hpp"

namespace wetdem::capillary {

struct Family {
  static constexpr int kGrid = 64;
  double delta[kGrid] = {};
  double gap[kGrid] = {};  // -inf where no profile exists
  int fold_index = -1;
  double fold_delta = 0.0;
  double rupture = 0.0;  // largest gap with a solution (dimensionless)
  bool ok = false;
};

// gap_of(delta1) returns the dimensionless gap, or -inf when there is no profile.
// Grid: kGrid geometric points on [1e-5, pi - 2 theta); golden-section refinement of the max.
template <class GapOf>
bool family_scan(Family& fam, double theta, GapOf&& gap_of) {
  fam = Family{};
  constexpr int N = Family::kGrid;
  const double dmin = 1e-5, dmax = kPi - 2.0 * theta - 1e-9;
  if (!(dmax > dmin)) return false;
  double best = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < N; ++i) {
    fam.delta[i] = dmin * std::pow(dmax / dmin, double(i) / (N - 1));
    fam.gap[i] = gap_of(fam.delta[i]);
    if (fam.gap[i] > best) {
      best = fam.gap[i];
      fam.fold_index = i;
    }
  }
  const int i = fam.fold_index;
  if (i <= 0 || i >= N - 1 || !std::isfinite(fam.gap[i - 1]) || !std::isfinite(fam.gap[i + 1]))
    return false;
  const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = fam.delta[i - 1], hi = fam.delta[i + 1];
  double x1 = hi - gr * (hi - lo), x2 = lo + gr * (hi - lo);
  double f1 = gap_of(x1), f2 = gap_of(x2);
  for (int it = 0; it < 200 && (hi - lo) > 1e-14 * hi; ++it) {
    if (f1 < f2) {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + gr * (hi - lo);
      f2 = gap_of(x2);
    } else {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - gr * (hi - lo);
      f1 = gap_of(x1);
    }
  }
  fam.fold_delta = (f1 > f2) ? x1 : x2;
  fam.rupture = fmax_num(fmax_num(f1, f2), fam.gap[i]);
  if (fam.gap[i] > fmax_num(f1, f2)) fam.fold_delta = fam.delta[i];
  fam.ok = std::isfinite(fam.rupture) && fam.rupture > 0.0;
  return fam.ok;
}

// delta1 of the stable (large-delta1, large-volume) root of gap = g, g <= rupture; NaN if none.
template <class GapOf>
double family_stable(const Family& fam, double g, GapOf&& gap_of) {
  if (!fam.ok || !(g <= fam.rupture)) return std::numeric_limits<double>::quiet_NaN();
  if (g == fam.rupture) return fam.fold_delta;
  auto fn = [&](double d) { return gap_of(d) - g; };
  double lo = fam.fold_delta, flo = fam.rupture - g;
  for (int j = fam.fold_index + 1; j < Family::kGrid; ++j) {
    if (!std::isfinite(fam.gap[j])) break;
    if (fam.delta[j] <= lo) continue;
    if (fam.gap[j] < g) return brent_root(fn, lo, fam.delta[j], flo, fam.gap[j] - g, 0.0);
    lo = fam.delta[j];
    flo = fam.gap[j] - g;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

// delta1 of the unstable (small-volume) root of gap = g, 0 < g <= rupture; NaN if none.
template <class GapOf>
double family_unstable(const Family& fam, double g, GapOf&& gap_of) {
  if (!fam.ok || !(g <= fam.rupture) || !(g > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  if (g == fam.rupture) return fam.fold_delta;
  auto fn = [&](double d) { return gap_of(d) - g; };
  double hi = fam.fold_delta, fhi = fam.rupture - g;
  for (int j = fam.fold_index; j >= 0; --j) {
    if (!std::isfinite(fam.gap[j])) break;
    if (fam.delta[j] >= hi) continue;
    if (fam.gap[j] < g) return brent_root(fn, fam.delta[j], hi, fam.gap[j] - g, fhi, 0.0);
    hi = fam.delta[j];
    fhi = fam.gap[j] - g;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace wetdem::capillary
