// Two doubles in one vector register (GCC/Clang vector extension, IEEE arithmetic per lane):
// what the vectorized kernels (compression step, tet quality) compute with, bitwise as scalar
// code would.
#pragma once

#include <cmath>
#include <cstddef>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tetpress {

constexpr std::size_t kLanes = 2;
typedef double Lanes __attribute__((vector_size(kLanes * sizeof(double))));

// Whether the processor has AVX2 (asked once; false off x86-64): the kernels built for it
// (tetpress_avx2_source) may run.
inline bool cpu_has_avx2() {
#if defined(__x86_64__) && defined(__GNUC__)
  static const bool has = __builtin_cpu_supports("avx2") != 0;
  return has;
#else
  return false;
#endif
}

// std::max and std::min per lane.
inline Lanes lane_max(Lanes a, Lanes b) { return a < b ? b : a; }
inline Lanes lane_min(Lanes a, Lanes b) { return b < a ? b : a; }

// The correctly rounded square root per lane (one instruction where the target has it).
inline Lanes lane_sqrt(Lanes a) {
#if defined(__SSE2__)
  return reinterpret_cast<Lanes>(_mm_sqrt_pd(reinterpret_cast<__m128d>(a)));
#else
  return Lanes{std::sqrt(a[0]), std::sqrt(a[1])};
#endif
}

// |a| per lane (the sign bit cleared, as std::abs).
inline Lanes lane_abs(Lanes a) {
#if defined(__SSE2__)
  return reinterpret_cast<Lanes>(_mm_andnot_pd(_mm_set1_pd(-0.0), reinterpret_cast<__m128d>(a)));
#else
  return Lanes{std::abs(a[0]), std::abs(a[1])};
#endif
}

}  // namespace tetpress
