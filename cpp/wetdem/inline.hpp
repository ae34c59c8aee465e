// WETDEM_INLINE forces a hot function or lambda inline into the loop that calls it (GCC and
// Clang; a no-op elsewhere). Functions also need `inline` (or to be lambdas or members).
#pragma once

#if defined(__GNUC__) || defined(__clang__)
#define WETDEM_INLINE __attribute__((always_inline))
#else
#define WETDEM_INLINE
#endif

// WETDEM_CLONES compiles a vectorised lane loop twice on x86-64 Linux with GCC, for AVX2 (4
// lanes) and the baseline (SSE2, 2 lanes), the one to run picked once at load time by the CPU
// (an ifunc). With -ffp-contract=off (CMakeLists.txt) neither uses fused multiply-adds: both
// give the bits of one lane at a time, on any x86-64 machine.
#if defined(__x86_64__) && defined(__linux__) && defined(__GNUC__) && !defined(__clang__)
#define WETDEM_CLONES __attribute__((target_clones("avx2", "default"), noinline))
#else
#define WETDEM_CLONES
#endif
