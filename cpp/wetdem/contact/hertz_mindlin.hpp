// Hertz-Mindlin contact (no-slip Mindlin tangential stiffness, Coulomb limit):
//   Fn = 4/3 E* sqrt(R*) d^(3/2),  1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2,  R* = R1 R2/(R1+R2),
//   kt = 8 G* sqrt(R* d),  1/G* = (2-nu1)/G1 + (2-nu2)/G2,
// optional damping Fd = 2 sqrt(5/6) beta sqrt(Sn m*) d_dot with Sn = 2 E* sqrt(R* d)
// (Tsuji et al. 1992 form, as in LIGGGHTS), beta from the restitution coefficient.
#pragma once
#include <cmath>

#include "common.hpp"

namespace wetdem::contact {

struct HertzMindlin {
  double e_star = 0;  // effective modulus E* [Pa] (same material: E / (2 (1 - nu^2)))
  double g_star = 0;  // effective shear modulus G* [Pa] (same material: G / (2 (2 - nu)))
  double tan_phi = 0;
  double beta = 0;

  inline NormalResponse normal(double overlap, double rate, double r1, double r2,
                               double meff) const {
    const double rs = r1 * r2 / (r1 + r2);
    const double a = std::sqrt(rs * overlap);  // contact radius
    const double fe = 4.0 / 3.0 * e_star * a * overlap;
    const double sn = 2.0 * e_star * a;
    double f = fe;
    if (beta > 0) f += dashpot(overlap, r1, r2, meff) * rate;
    return {f > 0 ? f : 0.0, fe, sn};
  }
  // Dashpot coefficient c [N s/m] (force c x overlap rate, before the clamp at 0).
  inline double dashpot(double overlap, double r1, double r2, double meff) const {
    if (!(beta > 0)) return 0.0;
    const double sn = 2.0 * e_star * std::sqrt(r1 * r2 / (r1 + r2) * overlap);
    return 1.8257418583505538 * beta * std::sqrt(sn * meff);
  }
  inline double kt(double overlap, double r1, double r2) const {
    return 8.0 * g_star * std::sqrt(r1 * r2 / (r1 + r2) * overlap);
  }
  inline double normal_energy(double overlap, double r1, double r2) const {
    const double rs = r1 * r2 / (r1 + r2);
    return 8.0 / 15.0 * e_star * std::sqrt(rs) * std::pow(overlap, 2.5);
  }
  inline double kn_at(double overlap, double r1, double r2) const {
    return 2.0 * e_star * std::sqrt(r1 * r2 / (r1 + r2) * overlap);
  }
};

}  // namespace wetdem::contact
