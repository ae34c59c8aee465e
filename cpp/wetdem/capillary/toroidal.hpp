// Toroidal (circular-meridian) bridge at imposed suction: Fisher 1926, Lian et al. 1993, as used
// by seed 004 (Wang, Li & Yu 2017, eqs. 1, 3, 4); physics-reference section 2.
//
// The meridian is a circle of radius r_ext (r1 below) meeting both spheres at contact angle theta;
// its closest approach to the axis is the neck radius r_int (r2). Equations (physics-reference
// 2.2, generalising eqs. 8-9 to unequal spheres), with delta1, delta2 the filling angles:
//   r1 = [D + R1 (1 - cos d1) + R2 (1 - cos d2)] / [cos(d1 + theta) + cos(d2 + theta)]
//   R1 sin d1 - R2 sin d2 = r1 [sin(d2 + theta) - sin(d1 + theta)]
//   r2 = R1 sin d1 - r1 [1 - sin(d1 + theta)]
//   s  = gamma (1/r1 - 1/r2)                          (seed 004 eq. 1)
//   F  = 2 pi gamma r2 + pi s r2^2                     (gorge method, seed 004 eq. 3)
//   V  = pi int rho^2 dz - caps                        (seed 004 eq. 4, closed form)
// At fixed suction, given d1 the first and last two equations give r1 in closed form (a
// quadratic), then d2 and D; the family is handled exactly like the exact law (family.hpp):
// rupture = largest D, bridge at D = the large-d1 (stable) root. Header-only, no allocation.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "wetdem/capillary/bridge.hpp"
#include "wetdem/capillary/family.hpp"
#include "wetdem/fminmax.hpp"

namespace wetdem::capillary {

// Dimensionless toroid (lengths / L, u = s L / gamma) for filling angle d1 on sphere a.
struct TorusProfile {
  bool valid = false;
  double gap = 0, volume = 0, force = 0, delta1 = 0, delta2 = 0, neck = 0;
  double r_ext = 0, r_int = 0, area_lg = 0, nn11 = 0, nn33 = 0;
};

inline TorusProfile torus_profile(double u, double a, double b, double theta, double d1) {
  TorusProfile p;
  if (!(u >= 0.0) || !(d1 > 0.0)) return p;
  const double A = a * std::sin(d1), B = 1.0 - std::sin(d1 + theta);
  // u B r1^2 - (u A + 1 + B) r1 + A = 0, smaller root, stable form.
  const double q = u * A + 1.0 + B;
  const double r1 = 2.0 * A / (q + std::sqrt(q * q - 4.0 * u * A * B));
  const double r2 = A - r1 * B;
  if (!(r1 > 0.0) || !(r2 > 0.0)) return p;
  // (b + r1 cos t) sin d2 + r1 sin t cos d2 = A + r1 sin(d1 + t)
  const double K = std::hypot(b + r1 * std::cos(theta), r1 * std::sin(theta));
  const double psi = std::atan2(r1 * std::sin(theta), b + r1 * std::cos(theta));
  const double rhs = (A + r1 * std::sin(d1 + theta)) / K;
  if (!(rhs <= 1.0)) return p;
  const double d2 = std::asin(rhs) - psi;
  if (!(d2 > 0.0)) return p;
  const double ph1 = d1 + theta - 0.5 * kPi, ph2 = 0.5 * kPi - theta - d2;
  if (!(ph2 > ph1)) return p;
  const double c = r1 + r2;
  p.valid = true;
  p.delta1 = d1;
  p.delta2 = d2;
  p.r_ext = r1;
  p.r_int = r2;
  p.gap = r1 * (std::cos(d1 + theta) + std::cos(d2 + theta)) - a * one_minus_cos(d1) -
          b * one_minus_cos(d2);
  // pi int (c - sqrt(r1^2 - w^2))^2 dw over w in [r1 sin ph1, r1 sin ph2]
  auto prim = [&](double ph) {
    const double w = r1 * std::sin(ph), sq = r1 * std::cos(ph);
    return (c * c + r1 * r1) * w - w * w * w / 3.0 - c * (w * sq + r1 * r1 * ph);
  };
  p.volume = kPi * (prim(ph2) - prim(ph1)) - cap_volume(a, d1) - cap_volume(b, d2);
  p.force = r2 + 0.5 * u * r2 * r2;  // F / (2 pi gamma L), gorge method
  const double phn = std::clamp(0.0, ph1, ph2);
  p.neck = c - r1 * std::cos(phn);
  auto s3 = [](double x) { return x * x * x; };
  const double S1 = std::sin(ph1), S2 = std::sin(ph2);
  p.area_lg = 2.0 * kPi * r1 * (c * (ph2 - ph1) - r1 * (S2 - S1));
  p.nn11 = kPi * r1 *
           (c * (0.5 * (ph2 - ph1) + 0.25 * (std::sin(2 * ph2) - std::sin(2 * ph1))) -
            r1 * ((S2 - S1) - (s3(S2) - s3(S1)) / 3.0));
  p.nn33 = 2.0 * kPi * r1 *
           (c * (0.5 * (ph2 - ph1) - 0.25 * (std::sin(2 * ph2) - std::sin(2 * ph1))) -
            r1 * (s3(S2) - s3(S1)) / 3.0);
  return p;
}

struct Toroidal {
  double gamma = 0.0728;  // [N/m]
  double theta = 0.0;     // [rad]

  struct GapOf {
    double u, a, b, theta;
    double operator()(double d) const {
      const TorusProfile p = torus_profile(u, a, b, theta, d);
      return p.valid ? p.gap : -std::numeric_limits<double>::infinity();
    }
  };

  // control = suction s [Pa] >= 0. Overlap uses the D = 0 bridge.
  Bridge eval(double r1, double r2, double gap, double suction) const {
    const double L = 0.5 * (r1 + r2);
    const bool swapped = r1 > r2;
    const double a = (swapped ? r2 : r1) / L, b = (swapped ? r1 : r2) / L;
    const GapOf gof{suction * L / gamma, a, b, theta};
    Family fam;
    Bridge br;
    if (!(suction >= 0.0) || !family_scan(fam, theta, gof)) return br;
    br.rupture = fam.rupture * L;
    const double g = fmax_num(gap, 0.0) / L;
    if (g > fam.rupture) return br;
    const double d = family_stable(fam, g, gof);
    if (!std::isfinite(d)) return br;
    const TorusProfile p = torus_profile(gof.u, a, b, theta, d);
    if (!p.valid) return br;
    br.exists = true;
    br.force = 2.0 * kPi * gamma * L * p.force;
    br.volume = p.volume * L * L * L;
    br.neck = p.neck * L;
    br.area_lg = p.area_lg * L * L;
    br.nn11 = p.nn11 * L * L;
    br.nn33 = p.nn33 * L * L;
    br.filling1 = swapped ? p.delta2 : p.delta1;
    br.filling2 = swapped ? p.delta1 : p.delta2;
    br.wetted1 = cap_area(r1, br.filling1);
    br.wetted2 = cap_area(r2, br.filling2);
    return br;
  }

  double rupture_distance(double r1, double r2, double suction) const {
    const double L = 0.5 * (r1 + r2);
    const GapOf gof{suction * L / gamma, std::min(r1, r2) / L, std::max(r1, r2) / L, theta};
    Family fam;
    if (!(suction >= 0.0) || !family_scan(fam, theta, gof)) return 0.0;
    return fam.rupture * L;
  }
};

}  // namespace wetdem::capillary
