#include "wetdem/capillary/young_laplace.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "wetdem/fminmax.hpp"

namespace wetdem::capillary {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Gauss-Kronrod (7, 15) nodes and weights (QUADPACK qk15).
constexpr double kXgk[8] = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.0};
constexpr double kWgk[8] = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr double kWg[4] = {0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                           0.381830050505118944950369775488975,
                           0.417959183673469387755102040816327};

constexpr int kNq = 5;  // z, pi int rho^2 dz, 2 pi int rho dt, nn11, nn33

// Integrands in x = ln tan((phi + pi/2) / 2): cos phi = sech x, sin phi = tanh x,
// dphi = sech x dx. The map resolves the thin layers near phi = -pi/2 (tiny filling angles)
// and phi = pi/2 on a logarithmic scale, so the Kronrod rule sees smooth functions.
struct Integrand {
  double u, f;
  void operator()(double x, double out[kNq]) const {
    const double c = 1.0 / std::cosh(x), s = std::tanh(x);
    const double S = std::sqrt(c * c + 2.0 * u * f);
    const double rho = 2.0 * f / (c + S);
    const double w = rho / S * c;  // dt / dx
    out[0] = c * w;
    out[1] = kPi * rho * rho * c * w;
    out[2] = 2.0 * kPi * rho * w;
    out[3] = kPi * rho * c * c * w;
    out[4] = 2.0 * kPi * rho * s * s * w;
  }
};

struct Segment {
  double lo, hi, val[kNq], err[kNq];
};

void gk15(const Integrand& fn, double lo, double hi, Segment& seg) {
  const double h = 0.5 * (hi - lo), m = 0.5 * (hi + lo);
  double k[kNq] = {}, g[kNq] = {}, v1[kNq], v2[kNq];
  fn(m, v1);
  for (int q = 0; q < kNq; ++q) {
    k[q] = kWgk[7] * v1[q];
    g[q] = kWg[3] * v1[q];
  }
  for (int j = 0; j < 7; ++j) {
    fn(m - h * kXgk[j], v1);
    fn(m + h * kXgk[j], v2);
    for (int q = 0; q < kNq; ++q) {
      k[q] += kWgk[j] * (v1[q] + v2[q]);
      if (j % 2 == 1) g[q] += kWg[j / 2] * (v1[q] + v2[q]);
    }
  }
  seg.lo = lo;
  seg.hi = hi;
  for (int q = 0; q < kNq; ++q) {
    seg.val[q] = k[q] * h;
    // QUADPACK's estimate: the Kronrod result is far more accurate than |K - G|.
    const double e = std::fabs((k[q] - g[q]) * h), r = std::fabs(seg.val[q]) + 1e-300;
    seg.err[q] = r * fmin_num(1.0, std::pow(200.0 * e / r, 1.5));
  }
}

// Globally adaptive vector quadrature on [lo, hi]; fixed storage, no allocation.
void integrate(const Integrand& fn, double lo, double hi, double out[kNq]) {
  constexpr int kMax = 96;
  constexpr double kRel = 1e-12;
  Segment seg[kMax];
  int n = 1;
  gk15(fn, lo, hi, seg[0]);
  for (;;) {
    double tot[kNq] = {}, err[kNq] = {};
    for (int i = 0; i < n; ++i)
      for (int q = 0; q < kNq; ++q) {
        tot[q] += seg[i].val[q];
        err[q] += seg[i].err[q];
      }
    bool done = true;
    for (int q = 0; q < kNq; ++q)
      if (err[q] > kRel * std::fabs(tot[q]) + 1e-300) done = false;
    if (done || n >= kMax) {
      for (int q = 0; q < kNq; ++q) out[q] = tot[q];
      return;
    }
    int worst = 0;
    double wmax = -1.0;
    for (int i = 0; i < n; ++i) {
      double e = 0.0;
      for (int q = 0; q < kNq; ++q) e = std::max(e, seg[i].err[q] / (std::fabs(tot[q]) + 1e-300));
      if (e > wmax) {
        wmax = e;
        worst = i;
      }
    }
    const double lo2 = seg[worst].lo, hi2 = seg[worst].hi, mid = 0.5 * (lo2 + hi2);
    gk15(fn, lo2, mid, seg[worst]);
    gk15(fn, mid, hi2, seg[n]);
    ++n;
  }
}

// Force equality on sphere 2: b sin d sin(d + theta) + u b^2 sin^2 d / 2 = f, increasing on
// [0, (pi - theta)/2]. Returns NaN if f is out of reach.
double solve_delta2(double u, double b, double theta, double f) {
  auto g = [&](double d) {
    const double sd = std::sin(d);
    return b * sd * std::sin(d + theta) + 0.5 * u * b * b * sd * sd - f;
  };
  const double hi = 0.5 * (kPi - theta);
  const double ghi = g(hi);
  if (!(ghi >= 0.0)) return kNaN;
  return brent_root(g, 0.0, hi, -f, ghi, 0.0);
}

struct GapOf {
  double u, a, b, theta;
  double operator()(double d) const {
    const YLProfile p = yl_profile(u, a, b, theta, d);
    return p.valid ? p.gap : -std::numeric_limits<double>::infinity();
  }
};

}  // namespace

YLProfile yl_profile(double u, double a, double b, double theta, double delta1) {
  YLProfile p;
  if (!(u >= 0.0) || !(delta1 > 0.0) || !(delta1 + theta < kPi)) return p;
  const double sd1 = std::sin(delta1);
  const double f = a * sd1 * std::sin(delta1 + theta) + 0.5 * u * a * a * sd1 * sd1;
  if (!(f > 0.0)) return p;
  const double delta2 = solve_delta2(u, b, theta, f);
  if (!(delta2 > 0.0)) return p;
  const double phi0 = delta1 + theta - 0.5 * kPi;
  const double phi2 = 0.5 * kPi - theta - delta2;
  if (!(phi2 > phi0)) return p;
  double I[kNq];
  // x = ln tan(phi'/2) with phi' = phi + pi/2 = delta1 + theta at contact line 1.
  integrate(Integrand{u, f}, std::log(std::tan(0.5 * (delta1 + theta))),
            std::log(std::tan(0.5 * (kPi - theta - delta2))), I);
  p.valid = true;
  p.delta1 = delta1;
  p.delta2 = delta2;
  p.force = f;
  p.gap = I[0] - a * one_minus_cos(delta1) - b * one_minus_cos(delta2);
  p.volume = I[1] - cap_volume(a, delta1) - cap_volume(b, delta2);
  p.area_lg = I[2];
  p.nn11 = I[3];
  p.nn33 = I[4];
  // Neck: smallest rho, at the phi closest to 0 (rho decreases with cos phi).
  const double phin = (phi0 > 0.0) ? phi0 : (phi2 < 0.0 ? phi2 : 0.0);
  const double cn = std::cos(phin);
  p.neck = 2.0 * f / (cn + std::sqrt(cn * cn + 2.0 * u * f));
  p.omega =
      p.area_lg - std::cos(theta) * (cap_area(a, delta1) + cap_area(b, delta2)) + u * p.volume;
  return p;
}

bool yl_family(double u, double a, double b, double theta, YLFamily& fam) {
  fam = YLFamily{};
  fam.u = u;
  fam.a = a;
  fam.b = b;
  fam.theta = theta;
  if (!(u >= 0.0) || !(a > 0.0) || !(b > 0.0) || !(theta >= 0.0) || !(theta < 0.5 * kPi))
    return false;
  return family_scan(fam, theta, GapOf{u, a, b, theta});
}

double yl_stable_delta(const YLFamily& fam, double g) {
  return family_stable(fam, g, GapOf{fam.u, fam.a, fam.b, fam.theta});
}

double yl_unstable_delta(const YLFamily& fam, double g) {
  return family_unstable(fam, g, GapOf{fam.u, fam.a, fam.b, fam.theta});
}

Bridge yl_to_bridge(const YLProfile& p, double L, double gamma, double ra, double rb, bool swapped,
                    double rupture_dimless) {
  Bridge br;
  br.rupture = rupture_dimless * L;
  if (!p.valid) return br;
  br.exists = true;
  br.force = 2.0 * kPi * gamma * L * p.force;
  br.volume = p.volume * L * L * L;
  br.neck = p.neck * L;
  br.area_lg = p.area_lg * L * L;
  br.nn11 = p.nn11 * L * L;
  br.nn33 = p.nn33 * L * L;
  const double d1 = swapped ? p.delta2 : p.delta1;
  const double d2 = swapped ? p.delta1 : p.delta2;
  br.filling1 = d1;
  br.filling2 = d2;
  br.wetted1 = cap_area(ra, d1);
  br.wetted2 = cap_area(rb, d2);
  return br;
}

Bridge YoungLaplace::eval(double r1, double r2, double gap, double suction) const {
  const double L = 0.5 * (r1 + r2);
  const bool swapped = r1 > r2;
  const double a = (swapped ? r2 : r1) / L, b = (swapped ? r1 : r2) / L;
  const double u = suction * L / gamma;
  YLFamily fam;
  if (!yl_family(u, a, b, theta, fam)) return Bridge{};
  const double g = std::max(gap, 0.0) / L;
  Bridge none;
  none.rupture = fam.rupture * L;
  if (g > fam.rupture) return none;
  const double d = yl_stable_delta(fam, g);
  if (!std::isfinite(d)) return none;
  return yl_to_bridge(yl_profile(u, a, b, theta, d), L, gamma, r1, r2, swapped, fam.rupture);
}

double YoungLaplace::rupture_distance(double r1, double r2, double suction) const {
  const double L = 0.5 * (r1 + r2);
  const double a = std::min(r1, r2) / L, b = std::max(r1, r2) / L;
  YLFamily fam;
  if (!yl_family(suction * L / gamma, a, b, theta, fam)) return 0.0;
  return fam.rupture * L;
}

}  // namespace wetdem::capillary
