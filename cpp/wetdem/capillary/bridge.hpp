// Common result type and small numerical helpers shared by the capillary bridge laws.
//
// Conventions (see docs/physics.md): SI units, angles in radians, gap D = |x2 - x1| - R1 - R2
// (negative = overlap), force attractive and >= 0, suction s = u_a - u_w [Pa].
#pragma once

#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

#include "wetdem/fminmax.hpp"

namespace wetdem::capillary {

inline constexpr double kPi = 3.14159265358979323846;

// Result of one bridge evaluation. Lengths [m], areas [m^2], volume [m^3], force [N],
// angles [rad]. nn11 / nn33 are the liquid-gas integrals int n1 n1 dS and int n3 n3 dS in the
// bridge frame (e3 along the centre line), physics-reference section 1.4 / 7. Fields a law does
// not model are NaN (documented per law); past rupture exists = false and force = volume = 0.
struct Bridge {
  double force = 0.0;
  double volume = 0.0;
  double filling1 = 0.0;
  double filling2 = 0.0;
  double neck = 0.0;
  double wetted1 = 0.0;
  double wetted2 = 0.0;
  double area_lg = 0.0;
  double nn11 = 0.0;
  double nn33 = 0.0;
  double rupture = 0.0;
  bool exists = false;
};

// The DEM loop's memo of a pair's last bridge, for the suction-controlled laws other than the
// table (volume control has VolumeMemo, below). Every law is a function of (R1, R2, control,
// max(D, 0)) alone (control: suction or liquid volume), so when these four repeat (a contact
// keeps D = 0 step after step) the last result is the answer, to the bit. Keyed by the four,
// so a rebuild that hands the slot to another pair needs no reset; the owner resets the memos
// when the law or its parameters change.
struct BridgeMemo {
  double r1 = std::numeric_limits<double>::quiet_NaN(), r2 = r1, control = r1, d = r1;
  double force = 0.0, volume = 0.0, filling1 = 0.0, filling2 = 0.0;
  bool exists = false;
};

// cap.eval(r1, r2, gap, control) through the memo. Only the fields the DEM keeps (exists,
// force, volume, filling angles) are set, hit or miss.
template <class Cap>
inline Bridge eval_memo(const Cap& cap, double r1, double r2, double gap, double control,
                        BridgeMemo& m) {
  const double d = fmax_num(gap, 0.0);
  if (!(m.r1 == r1 && m.r2 == r2 && m.control == control && m.d == d)) {
    const Bridge full = cap.eval(r1, r2, gap, control);
    m = BridgeMemo{
        r1, r2, control, d, full.force, full.volume, full.filling1, full.filling2, full.exists};
  }
  Bridge br;
  br.exists = m.exists;
  br.force = m.force;
  br.volume = m.volume;
  br.filling1 = m.filling1;
  br.filling2 = m.filling2;
  return br;
}

// Volume-controlled laws (closed_form.hpp) have a force formula of their own,
// force(r1, r2, gap, V), apart from their full eval().
template <class Cap, class = void>
struct has_volume_force : std::false_type {};
template <class Cap>
struct has_volume_force<Cap,
                        std::void_t<decltype(std::declval<const Cap&>().force(0.0, 0.0, 0.0, 0.0))>>
    : std::true_type {};

// The DEM loop's memo of a volume-controlled bridge. There the volume is state and the filling
// angles are outputs, evaluated when read (Scene::settle_bridge_shapes): the step needs only
// whether the bridge holds and its force. Two keys, as the two depend on different things: the
// rupture distance on (R1, R2, V), which a bridge keeps from its formation to its rupture, and
// the force on these and max(D, 0). Keyed, like BridgeMemo, so a rebuild needs no reset.
struct VolumeMemo {
  double r1 = std::numeric_limits<double>::quiet_NaN(), r2 = r1, volume = r1, rupture = 0.0;
  double d = r1, force = 0.0;
  bool exists = false;
};

// Whether the bridge of volume V holds at this gap, and its force (0 when it does not): the
// exists and force of cap.eval(r1, r2, gap, V), to the bit.
template <class Cap>
inline bool eval_volume_memo(const Cap& cap, double r1, double r2, double gap, double volume,
                             VolumeMemo& m, double& force) {
  if (!(m.r1 == r1 && m.r2 == r2 && m.volume == volume)) {
    m.r1 = r1;
    m.r2 = r2;
    m.volume = volume;
    m.rupture = cap.rupture_distance(r1, r2, volume);
    m.d = std::numeric_limits<double>::quiet_NaN();
  }
  const double d = fmax_num(gap, 0.0);
  if (!(m.d == d)) {
    m.d = d;
    // volume_bridge's test (on max(D, 0): the same answer, as the rupture distance is > 0)
    m.exists = d <= m.rupture && volume > 0.0;
    m.force = m.exists ? cap.force(r1, r2, gap, volume) : 0.0;
  }
  force = m.force;
  return m.exists;
}

// 1 - cos(x) without cancellation.
inline double one_minus_cos(double x) {
  const double h = std::sin(0.5 * x);
  return 2.0 * h * h;
}

// Wetted area of a spherical cap of filling angle d on a sphere of radius r.
inline double cap_area(double r, double d) {
  return 2.0 * kPi * r * r * one_minus_cos(d);
}

// Volume of the spherical cap of filling angle d: (pi/3) r^3 (1 - cos d)^2 (2 + cos d).
inline double cap_volume(double r, double d) {
  const double omc = one_minus_cos(d);
  return kPi / 3.0 * r * r * r * omc * omc * (2.0 + std::cos(d));
}

// Brent's root finder (Brent 1973, "zeroin"); f(a), f(b) must bracket a root. No allocation.
template <class F>
double brent_root(F&& f, double a, double b, double fa, double fb, double xtol, int maxit = 200) {
  if (fa == 0.0) return a;
  if (fb == 0.0) return b;
  double c = a, fc = fa, d = b - a, e = d;
  for (int it = 0; it < maxit; ++it) {
    if ((fb > 0.0) == (fc > 0.0)) {
      c = a;
      fc = fa;
      d = e = b - a;
    }
    if (std::fabs(fc) < std::fabs(fb)) {
      a = b;
      b = c;
      c = a;
      fa = fb;
      fb = fc;
      fc = fa;
    }
    const double tol = 2.0 * std::numeric_limits<double>::epsilon() * std::fabs(b) + 0.5 * xtol;
    const double m = 0.5 * (c - b);
    if (std::fabs(m) <= tol || fb == 0.0) return b;
    if (std::fabs(e) >= tol && std::fabs(fa) > std::fabs(fb)) {
      double p, q, r;
      const double s = fb / fa;
      if (a == c) {
        p = 2.0 * m * s;
        q = 1.0 - s;
      } else {
        q = fa / fc;
        r = fb / fc;
        p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0));
        q = (q - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0.0)
        q = -q;
      else
        p = -p;
      if (2.0 * p < fmin_num(3.0 * m * q - std::fabs(tol * q), std::fabs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = m;
        e = d;
      }
    } else {
      d = m;
      e = d;
    }
    a = b;
    fa = fb;
    b += (std::fabs(d) > tol) ? d : (m > 0.0 ? tol : -tol);
    fb = f(b);
  }
  return b;
}

}  // namespace wetdem::capillary
