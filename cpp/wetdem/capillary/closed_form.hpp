// Volume-controlled closed-form capillary laws (physics-reference section 3). Header-only,
// inline, no allocation. For every law: control = liquid volume V [m^3]; R = 2 R1 R2 / (R1 + R2)
// (Derjaguin radius) unless stated; overlap (D < 0) uses the D = 0 value; past the rupture
// distance exists = false and force = volume = 0.
//
// Filling angles are not given by these laws; wetdem estimates them with the Derjaguin
// "cylinder" volume balance V = pi x^2 D + pi x^4 / (2 R) for the contact-line radius x
// (the same x = alpha R as Rabinovich et al. 2005, eq. A3), delta_i = asin(min(1, x / R_i)).
// neck, liquid-gas area, nn11, nn33 are NaN (not modelled).
//
// Each law's force(r1, r2, gap, V) is its force formula alone, for a bridge within its rupture
// distance: eval() = volume_bridge(.., force(..), rupture_distance(..)). The DEM loop calls
// force() through capillary::VolumeMemo, and the filling angles only when they are read.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "wetdem/capillary/bridge.hpp"
#include "wetdem/fminmax.hpp"

namespace wetdem::capillary {

inline double derjaguin_radius(double r1, double r2) {
  return 2.0 * r1 * r2 / (r1 + r2);
}

// Lian et al. 1993: D_rup = (1 + theta/2) V^(1/3).
inline double rupture_lian(double theta, double volume) {
  return (1.0 + 0.5 * theta) * std::cbrt(volume);
}

// Willett et al. 2000 eq. 15: D_rup = R (1 + theta/2) (V*^(1/3) + 0.1 V*^(2/3)), V* = V / R^3.
inline double rupture_willett(double r1, double r2, double theta, double volume) {
  const double R = derjaguin_radius(r1, r2), c = std::cbrt(volume / (R * R * R));
  return R * (1.0 + 0.5 * theta) * (c + 0.1 * c * c);
}

// Fill the geometric part of a volume-law bridge (filling angle estimate, wetted areas).
inline Bridge volume_bridge(double r1, double r2, double gap, double volume, double force,
                            double rupture) {
  Bridge br;
  br.rupture = rupture;
  if (!(gap <= rupture) || !(volume > 0.0)) return br;
  const double R = derjaguin_radius(r1, r2), D = fmax_num(gap, 0.0);
  const double x2 = R * (std::sqrt(D * D + 2.0 * volume / (kPi * R)) - D);
  const double x = std::sqrt(x2);
  br.exists = true;
  br.force = force;
  br.volume = volume;
  br.filling1 = std::asin(fmin_num(1.0, x / r1));
  br.filling2 = std::asin(fmin_num(1.0, x / r2));
  br.wetted1 = cap_area(r1, br.filling1);
  br.wetted2 = cap_area(r2, br.filling2);
  br.neck = br.area_lg = br.nn11 = br.nn33 = std::numeric_limits<double>::quiet_NaN();
  return br;
}

// Willett et al. 2000, simple form (their eqs. 12-13):
//   F = 2 pi R gamma cos(theta) / (1 + 2.1 S+ + 10 S+^2),  S+ = (D/2) / sqrt(V / R).
// Rupture: Willett eq. 15.
struct WillettSimple {
  double gamma = 0.0728, theta = 0.0;
  double rupture_distance(double r1, double r2, double volume) const {
    return rupture_willett(r1, r2, theta, volume);
  }
  double force(double r1, double r2, double gap, double volume) const {
    const double R = derjaguin_radius(r1, r2);
    const double sp = 0.5 * fmax_num(gap, 0.0) / std::sqrt(volume / R);
    return 2.0 * kPi * R * gamma * std::cos(theta) / (1.0 + 2.1 * sp + 10.0 * sp * sp);
  }
  Bridge eval(double r1, double r2, double gap, double volume) const {
    return volume_bridge(r1, r2, gap, volume, force(r1, r2, gap, volume),
                         rupture_distance(r1, r2, volume));
  }
};

// Willett et al. 2000, full fit of their appendix (YADE transcription, physics-reference 3.2):
//   ln F* = f1 - f2 exp(f3 ln S+ + f4 ln^2 S+),  F = 2 pi R gamma F*, f_k polynomials in
//   ln V* (V* = V / R^3) and theta [rad]; D <= 0 gives F* = exp(f1). Rupture: Willett eq. 15.
struct Willett {
  double gamma = 0.0728, theta = 0.0;
  double rupture_distance(double r1, double r2, double volume) const {
    return rupture_willett(r1, r2, theta, volume);
  }
  double force(double r1, double r2, double gap, double volume) const {
    const double R = derjaguin_radius(r1, r2);
    const double t = theta, t2 = t * t, L = std::log(volume / (R * R * R));
    const double L2 = L * L, L3 = L2 * L;
    const double f1 = (-0.44507 + 0.050832 * t - 1.1466 * t2) +
                      (-0.1119 - 0.000411 * t - 0.1490 * t2) * L +
                      (-0.012101 - 0.0036456 * t - 0.01255 * t2) * L2 +
                      (-0.0005 - 0.0003505 * t - 0.00029076 * t2) * L3;
    double lnF = f1;
    if (gap > 0.0) {
      const double f2 = (1.9222 - 0.57473 * t - 1.2918 * t2) +
                        (-0.0668 - 0.1201 * t - 0.22574 * t2) * L +
                        (-0.0013375 - 0.0068988 * t - 0.01137 * t2) * L2;
      const double f3 = (1.268 - 0.01396 * t - 0.23566 * t2) +
                        (0.198 + 0.092 * t - 0.06418 * t2) * L +
                        (0.02232 + 0.02238 * t - 0.009853 * t2) * L2 +
                        (0.0008585 + 0.001318 * t - 0.00053 * t2) * L3;
      const double f4 = (-0.010703 + 0.073776 * t - 0.34742 * t2) +
                        (0.03345 + 0.04543 * t - 0.09056 * t2) * L +
                        (0.0018574 + 0.004456 * t - 0.006257 * t2) * L2;
      const double ls = std::log(0.5 * gap / std::sqrt(volume / R));
      lnF = f1 - f2 * std::exp(f3 * ls + f4 * ls * ls);
    }
    return 2.0 * kPi * R * gamma * std::exp(lnF);
  }
  Bridge eval(double r1, double r2, double gap, double volume) const {
    return volume_bridge(r1, r2, gap, volume, force(r1, r2, gap, volume),
                         rupture_distance(r1, r2, volume));
  }
};

// Rabinovich et al. 2005 (their eqs. 19, 20, A3):
//   F = 2 pi R gamma cos(theta) / (1 + D / (2 d_sp)) + 2 pi R gamma sin(alpha) sin(theta + alpha),
//   d_sp = (D/2) (-1 + sqrt(1 + 2 V / (pi R D^2))),  alpha^2 = 2 d_sp / R.
// D <= 0 uses the D -> 0+ limit (alpha^2 -> sqrt(2 V / (pi R^3)), first term -> 2 pi R gamma
// cos theta), so the law is continuous at contact (YADE sets alpha = 0 there instead).
// Rupture: Lian 1993.
struct Rabinovich {
  double gamma = 0.0728, theta = 0.0;
  double rupture_distance(double, double, double volume) const {
    return rupture_lian(theta, volume);
  }
  double force(double r1, double r2, double gap, double volume) const {
    const double R = derjaguin_radius(r1, r2), D = fmax_num(gap, 0.0);
    double first, alpha2;
    if (D > 0.0) {
      const double x = 2.0 * volume / (kPi * R * D * D), sq = std::sqrt(1.0 + x);
      const double dsp = 0.5 * D * x / (1.0 + sq);  // = (D/2)(sq - 1), no cancellation
      first = 1.0 / (1.0 + D / (2.0 * dsp));
      alpha2 = 2.0 * dsp / R;
    } else {
      first = 1.0;
      alpha2 = std::sqrt(2.0 * volume / (kPi * R * R * R));
    }
    const double al = std::sqrt(alpha2);
    return 2.0 * kPi * R * gamma * (std::cos(theta) * first + std::sin(al) * std::sin(theta + al));
  }
  Bridge eval(double r1, double r2, double gap, double volume) const {
    return volume_bridge(r1, r2, gap, volume, force(r1, r2, gap, volume),
                         rupture_distance(r1, r2, volume));
  }
};

// Soulie et al. 2006 (R2 the larger radius, natural logarithm, theta in rad):
//   F = pi gamma sqrt(R1 R2) [c + exp(a D / R2 + b)],  V* = V / R2^3,
//   a = -1.1 V*^-0.53,  b = (-0.148 ln V* - 0.96) theta^2 - 0.0082 ln V* + 0.48,
//   c = 0.0018 ln V* + 0.078.   Rupture: Lian 1993.
struct Soulie {
  double gamma = 0.0728, theta = 0.0;
  double rupture_distance(double, double, double volume) const {
    return rupture_lian(theta, volume);
  }
  double force(double r1, double r2, double gap, double volume) const {
    const double Rb = fmax_num(r1, r2), lv = std::log(volume / (Rb * Rb * Rb));
    const double a = -1.1 * std::pow(volume / (Rb * Rb * Rb), -0.53);
    const double b = (-0.148 * lv - 0.96) * theta * theta - 0.0082 * lv + 0.48;
    const double c = 0.0018 * lv + 0.078;
    // far outside the fit (V/R2^3 < ~1e-19) c turns negative: the force never pushes
    // (a NaN from absurd input stays NaN, for the caller's check)
    const double raw =
        kPi * gamma * std::sqrt(r1 * r2) * (c + std::exp(a * fmax_num(gap, 0.0) / Rb + b));
    return raw < 0.0 ? 0.0 : raw;
  }
  Bridge eval(double r1, double r2, double gap, double volume) const {
    return volume_bridge(r1, r2, gap, volume, force(r1, r2, gap, volume),
                         rupture_distance(r1, r2, volume));
  }
};

// Richefeu et al. 2008 exponential law (as used by seed 002):
//   F = kappa R exp(-D / lambda),  kappa = 2 pi gamma cos(theta),  R = sqrt(R1 R2),
//   lambda = c h(r) sqrt(V / R'),  h(r) = r^(-1/2),  r = R_max / R_min,  R' = 2 R1 R2/(R1+R2).
// c defaults to 0.9 (physics-reference 3.8; unverified against the paper). Rupture: Lian 1993.
struct Richefeu {
  double gamma = 0.0728, theta = 0.0, c = 0.9;
  double rupture_distance(double, double, double volume) const {
    return rupture_lian(theta, volume);
  }
  double force(double r1, double r2, double gap, double volume) const {
    const double r = fmax_num(r1, r2) / fmin_num(r1, r2);
    const double lambda = c / std::sqrt(r) * std::sqrt(volume / derjaguin_radius(r1, r2));
    return 2.0 * kPi * gamma * std::cos(theta) * std::sqrt(r1 * r2) *
           std::exp(-fmax_num(gap, 0.0) / lambda);
  }
  Bridge eval(double r1, double r2, double gap, double volume) const {
    return volume_bridge(r1, r2, gap, volume, force(r1, r2, gap, volume),
                         rupture_distance(r1, r2, volume));
  }
};

// Constant force (seed 002): F = f0 for D <= delta_max (overlap included), 0 beyond.
// control = liquid volume, only passed through (0 allowed); rupture distance = delta_max.
struct ConstantForce {
  double f0 = 0.0, delta_max = 0.0;
  double rupture_distance(double, double, double) const { return delta_max; }
  Bridge eval(double r1, double r2, double gap, double volume) const {
    Bridge br;
    br.rupture = delta_max;
    if (!(gap <= delta_max)) return br;
    if (volume > 0.0) br = volume_bridge(r1, r2, -1.0, volume, f0, delta_max);
    br.exists = true;
    br.force = f0;
    br.volume = fmax_num(volume, 0.0);
    br.rupture = delta_max;
    if (!(volume > 0.0))
      br.neck = br.area_lg = br.nn11 = br.nn33 = std::numeric_limits<double>::quiet_NaN();
    return br;
  }
};

}  // namespace wetdem::capillary
