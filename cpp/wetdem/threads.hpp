// Thread-count control for the OpenMP kernels.
#pragma once
#ifdef WETDEM_HAVE_OPENMP
#include <omp.h>
#endif

namespace wetdem {

inline int max_threads() {
#ifdef WETDEM_HAVE_OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

inline void set_threads(int n) {
#ifdef WETDEM_HAVE_OPENMP
  omp_set_num_threads(n < 1 ? 1 : n);
#else
  (void)n;
#endif
}

inline bool have_openmp() {
#ifdef WETDEM_HAVE_OPENMP
  return true;
#else
  return false;
#endif
}

}  // namespace wetdem
