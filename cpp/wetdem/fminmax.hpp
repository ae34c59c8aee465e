// fmax and fmin as inline selects. GCC calls the C library for std::fmax and std::fmin unless
// told that no NaN occurs (-ffinite-math-only, which this build does not use), and in the
// bridge stage of the interaction loop each such call spilled the registers around it (two
// per table-law bridge). These return what glibc's x86-64 fmax and fmin return for every
// input (tests/test_fminmax.py): the larger (smaller) of two numbers, y where they compare
// equal (fmax(-0.0, 0.0) is 0.0 and fmax(0.0, -0.0) is -0.0, as maxsd and minsd give), and
// the number where one of the two is a NaN. (C leaves the sign of fmax(-0, +0) open, and GCC
// may swap the arguments of a std::fmax call; the selects fix the order. The state hashes of
// the dry and wet scenes did not change with the switch.)
#pragma once

#include "inline.hpp"

namespace wetdem {

WETDEM_INLINE inline double fmax_num(double x, double y) {
  return x > y ? x : (y != y ? x : y);
}
WETDEM_INLINE inline double fmin_num(double x, double y) {
  return x < y ? x : (y != y ? x : y);
}

}  // namespace wetdem
