// What a contact law hands back to the interaction loop for one contact.
#pragma once
#include <cmath>

namespace wetdem::contact {

struct NormalResponse {
  double force;      // total normal force [N], >= 0 (no tension)
  double elastic;    // elastic part [N]
  double stiffness;  // tangent normal stiffness dFn/d(overlap) [N/m]
};

// Viscous damping ratio beta from a coefficient of restitution e in (0, 1]:
// beta = -ln e / sqrt(ln^2 e + pi^2)  (linear spring-dashpot, exact for the linear law).
inline double damping_ratio(double restitution) {
  if (restitution >= 1.0) return 0.0;
  const double le = std::log(restitution);
  return -le / std::sqrt(le * le + 9.869604401089358);
}

}  // namespace wetdem::contact
