// Exact axisymmetric Young-Laplace bridge between two spheres at imposed suction.
//
// Method (wetdem's own; physics-reference sections 1.1-1.6). With tangent angle phi of the
// meridian measured from the centre line, the arc-length equations (eq. 2)
//   dz/dt = cos phi, drho/dt = sin phi, dphi/dt = cos phi / rho + u      (u = s L / gamma)
// have the force first integral (eq. 4) f = rho cos phi + u rho^2 / 2 (f = F / (2 pi gamma L)).
// For u >= 0, dphi/dt > 0 on (-pi/2, pi/2), so phi is a monotone parameter of the whole
// meridian and the first integral gives rho(phi) in closed form:
//   rho(phi) = 2 f / (cos phi + S),  S = sqrt(cos^2 phi + 2 u f),  dt/dphi = rho / S.
// The profile from contact line 1 (phi0 = delta1 + theta - pi/2) to contact line 2
// (phi2 = pi/2 - theta - delta2, delta2 from the force equality on sphere 2) is therefore a set
// of smooth one-dimensional integrals (axial length, volume, liquid-gas area, nn11, nn33),
// evaluated with an adaptive Gauss-Kronrod (7, 15) rule to ~1e-13 relative. D(delta1) follows
// from eq. 5; the rupture distance is its maximum over delta1 (the saddle-node fold), found by
// a geometric grid scan then golden-section search; the bridge at a given gap is the root of
// D(delta1) = gap on the large-delta1 (stable, least grand potential) branch, by Brent's method.
//
// Branch choice: at fixed suction, dOmega/dD = F along each branch, both branches meet at the
// fold, and F(stable) > F(unstable) below it, so Omega(stable) < Omega(unstable) for every
// D < D_rup: the large-volume branch is the least-grand-potential one (checked in the tests).
#pragma once

#include "wetdem/capillary/bridge.hpp"
#include "wetdem/capillary/family.hpp"

namespace wetdem::capillary {

// One member of the constant-suction family, dimensionless: lengths in units of the reference
// length L, u = s L / gamma, force f = F / (2 pi gamma L), areas / L^2, volume / L^3,
// omega = Omega / (gamma L^2) with Omega = gamma A_lg - gamma cos(theta) (A_sl1 + A_sl2) + s V.
struct YLProfile {
  bool valid = false;
  double gap = 0.0, volume = 0.0, force = 0.0, delta1 = 0.0, delta2 = 0.0, neck = 0.0;
  double area_lg = 0.0, nn11 = 0.0, nn33 = 0.0, omega = 0.0;
};

// Profile for sphere radii a (contact line 1) and b, contact angle theta, filling angle delta1.
// valid = false when no meridian meets sphere 2 consistently (delta2 does not exist, or
// phi would have to decrease).
YLProfile yl_profile(double u, double a, double b, double theta, double delta1);

// The family at fixed (u, a, b, theta): a geometric grid of delta1 and the fold (rupture).
struct YLFamily : Family {
  double u = 0.0, a = 0.0, b = 0.0, theta = 0.0;
};

// Fills fam (no allocation). Returns fam.ok.
bool yl_family(double u, double a, double b, double theta, YLFamily& fam);

// delta1 of the stable (large-volume) bridge at dimensionless gap g in [0, rupture]; NaN if none.
double yl_stable_delta(const YLFamily& fam, double g);
// delta1 of the unstable (small-volume) companion at gap g in (0, rupture]; NaN if none.
double yl_unstable_delta(const YLFamily& fam, double g);

// Evaluator for the exact law. control = suction s [Pa] (s >= 0). Overlap (gap < 0) uses the
// gap = 0 bridge. Cost: a few hundred profile quadratures per call (tens to hundreds of us).
struct YoungLaplace {
  double gamma = 0.0728;  // surface tension [N/m]
  double theta = 0.0;     // contact angle [rad], [0, pi/2)

  Bridge eval(double r1, double r2, double gap, double suction) const;
  double rupture_distance(double r1, double r2, double suction) const;
};

// Dimensional bridge from a dimensionless profile (reference length L, radii r1 <= r2 order as
// given, swapped = true when the profile's sphere 1 is the caller's sphere 2).
Bridge yl_to_bridge(const YLProfile& p, double L, double gamma, double ra, double rb, bool swapped,
                    double rupture_dimless);

}  // namespace wetdem::capillary
