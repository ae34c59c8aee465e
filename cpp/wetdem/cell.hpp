// The domain: a periodic parallelepiped cell (h matrix, velocity gradient) or a box of six
// rigid, frictionless, axis-aligned walls.
#pragma once
#include <Eigen/LU>
#include <array>
#include <cmath>

#include "vec.hpp"

namespace wetdem {

// Periodic cell: columns of h are the cell vectors; the homogeneous velocity field is
// v_affine(x) = L x, so h evolves as dh/dt = L h.
struct PeriodicCell {
  Mat3 h = Mat3::Identity();
  Mat3 L = Mat3::Zero();  // velocity gradient [1/s] (tension-positive kinematics)

  double volume() const { return std::abs(h.determinant()); }
  Mat3 inverse() const { return h.inverse(); }
  // Distance between opposite faces along each cell vector's reciprocal direction.
  Vec3 widths() const {
    const Vec3 a = h.col(0), b = h.col(1), c = h.col(2);
    const double v = volume();
    return Vec3(v / b.cross(c).norm(), v / c.cross(a).norm(), v / a.cross(b).norm());
  }
};

// Six walls: wall 2k is the lower wall normal to axis k (at lo[k]), wall 2k+1 the upper one.
struct WallBox {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Ones();
  Vec3 vlo = Vec3::Zero(), vhi = Vec3::Zero();  // wall velocities [m/s]
  std::array<double, 6> force{};                // normal force on each wall, >0 pushing it out

  double volume() const { return (hi - lo).prod(); }
  double area(int axis) const {
    const Vec3 w = hi - lo;
    return w[(axis + 1) % 3] * w[(axis + 2) % 3];
  }
};

}  // namespace wetdem
