// Linear elastic-plastic contact of the seeds (YADE FrictMat + Cundall-Strack):
//   kn = 2 Y R1 R2 / (R1 + R2),  kt = P kn,  |Ft| <= Fn tan(phi),  Fn >= 0,
// with an optional linear dashpot c = 2 beta sqrt(m* kn) set from a restitution coefficient.
#pragma once
#include <cmath>

#include "common.hpp"

namespace wetdem::contact {

struct Linear {
  double young = 0;            // Y [Pa]
  double stiffness_ratio = 0;  // P = kt / kn [-]
  double tan_phi = 0;          // Coulomb friction coefficient [-]
  double beta = 0;             // viscous damping ratio [-] (0: none)

  static double kn_of(double young, double r1, double r2) {
    return 2.0 * young * r1 * r2 / (r1 + r2);
  }

  // overlap > 0 [m]; rate = d(overlap)/dt [m/s]; meff = m1 m2 / (m1 + m2) [kg].
  inline NormalResponse normal(double overlap, double rate, double r1, double r2,
                               double meff) const {
    const double kn = kn_of(young, r1, r2);
    const double fe = kn * overlap;
    double f = fe;
    if (beta > 0) f += dashpot(overlap, r1, r2, meff) * rate;
    return {f > 0 ? f : 0.0, fe, kn};
  }
  // Dashpot coefficient c [N s/m] (force c x overlap rate, before the clamp at 0).
  inline double dashpot(double overlap, double r1, double r2, double meff) const {
    (void)overlap;
    return beta > 0 ? 2.0 * beta * std::sqrt(meff * kn_of(young, r1, r2)) : 0.0;
  }
  inline double kt(double overlap, double r1, double r2) const {
    (void)overlap;
    return stiffness_ratio * kn_of(young, r1, r2);
  }
  // Elastic normal energy stored at this overlap [J].
  inline double normal_energy(double overlap, double r1, double r2) const {
    return 0.5 * kn_of(young, r1, r2) * overlap * overlap;
  }
  // Stiffness for stability estimates at a given overlap (independent of it here).
  inline double kn_at(double overlap, double r1, double r2) const {
    (void)overlap;
    return kn_of(young, r1, r2);
  }
};

}  // namespace wetdem::contact
