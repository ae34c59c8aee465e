// Small fixed-size vector algebra on top of Eigen, and loads/stores into flat (N, 3) arrays.
#pragma once
#include <Eigen/Dense>
#include <cstddef>

#include "inline.hpp"

namespace wetdem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Index = std::int64_t;

inline Vec3 load3(const double* a, Index i) {
  return Vec3(a[3 * i], a[3 * i + 1], a[3 * i + 2]);
}
inline void store3(double* a, Index i, const Vec3& v) {
  a[3 * i] = v[0];
  a[3 * i + 1] = v[1];
  a[3 * i + 2] = v[2];
}

}  // namespace wetdem
