// Four doubles in one AVX2 register and their square root and absolute value, for the kernel
// files compiled with -mavx2 (only those may include this; see tetpress_avx2_source).
#pragma once

#include <immintrin.h>

namespace tetpress {
namespace {  // each AVX2 file its own copy: nothing here can reach a file built without AVX2

typedef double FourLanes __attribute__((vector_size(4 * sizeof(double))));

struct FourLaneOps {
  static FourLanes sqrt(FourLanes a) {
    return reinterpret_cast<FourLanes>(_mm256_sqrt_pd(reinterpret_cast<__m256d>(a)));
  }
  static FourLanes abs(FourLanes a) {
    return reinterpret_cast<FourLanes>(_mm256_andnot_pd(_mm256_set1_pd(-0.0), reinterpret_cast<__m256d>(a)));
  }
};

}  // namespace
}  // namespace tetpress
