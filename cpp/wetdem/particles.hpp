// Sphere state as a structure of arrays: each vector quantity is a flat (N, 3) array.
#pragma once
#include <vector>

#include "vec.hpp"

namespace wetdem {

struct Particles {
  Index n = 0;
  std::vector<double> pos, vel, omega;  // (N,3) position [m], velocity [m/s], angular velocity
  std::vector<double> force, torque;    // (N,3) resultant force [N] and torque [N m] (damped)
  std::vector<double> radius, mass, inertia, inv_mass, inv_inertia;  // (N,)

  void resize(Index n_) {
    n = n_;
    const size_t n3 = static_cast<size_t>(3 * n), n1 = static_cast<size_t>(n);
    pos.assign(n3, 0.0);
    vel.assign(n3, 0.0);
    omega.assign(n3, 0.0);
    force.assign(n3, 0.0);
    torque.assign(n3, 0.0);
    radius.assign(n1, 0.0);
    mass.assign(n1, 0.0);
    inertia.assign(n1, 0.0);
    inv_mass.assign(n1, 0.0);
    inv_inertia.assign(n1, 0.0);
  }

  // Homogeneous spheres: m = rho 4/3 pi R^3, I = 2/5 m R^2.
  void set_density(double density) {
    for (Index i = 0; i < n; ++i) {
      const double r = radius[i];
      mass[i] = density * 4.0 / 3.0 * 3.14159265358979323846 * r * r * r;
      inertia[i] = 0.4 * mass[i] * r * r;
      inv_mass[i] = 1.0 / mass[i];
      inv_inertia[i] = 1.0 / inertia[i];
    }
  }
};

}  // namespace wetdem
