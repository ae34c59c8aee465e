// Small fixed-size vector algebra on top of Eigen, and loads/stores into flat (N, 3) arrays.
#pragma once
#include <Eigen/Dense>
#include <cstddef>

namespace wetdem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Index = std::int64_t;

// Forces inlining of a hot lambda into the loop that calls it (GCC and Clang).
#if defined(__GNUC__) || defined(__clang__)
#define WETDEM_INLINE __attribute__((always_inline))
#else
#define WETDEM_INLINE
#endif

// a x b with Eigen's formula (the same bits), always inlined: in the wet interaction loop GCC
// kept Eigen's cross() out of line (3.8 % of a wet step in calls).
WETDEM_INLINE inline Vec3 cross3(const Vec3& a, const Vec3& b) {
  return Vec3(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
}

inline Vec3 load3(const double* a, Index i) {
  return Vec3(a[3 * i], a[3 * i + 1], a[3 * i + 2]);
}
inline void store3(double* a, Index i, const Vec3& v) {
  a[3 * i] = v[0];
  a[3 * i + 1] = v[1];
  a[3 * i + 2] = v[2];
}

}  // namespace wetdem
