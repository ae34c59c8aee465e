// WETDEM_INLINE forces a hot function or lambda inline into the loop that calls it (GCC and
// Clang; a no-op elsewhere). Functions also need `inline` (or to be lambdas or members).
#pragma once

#if defined(__GNUC__) || defined(__clang__)
#define WETDEM_INLINE __attribute__((always_inline))
#else
#define WETDEM_INLINE
#endif
