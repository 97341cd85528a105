// The improvement's tet-quality kernel four tets at a time in AVX2 registers. As
// compress/kernels_avx2.cpp: this file alone is compiled with -mavx2 -mno-fma and includes
// nothing but the kernel body.
#include <immintrin.h>

#include <cstddef>
#include <cstdint>

#include "improve/quality_body.hpp"

namespace tetpress::improve_detail {
namespace {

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

void tet_quality_avx2(const double (*tets)[12], double max_angle, double radius_ratio, double pi,
                      double degrees, double invalid, double* out) {
  QualityKernel<FourLanes, 4, FourLaneOps>::run(tets, max_angle, radius_ratio, pi, degrees, invalid, out);
}

}  // namespace tetpress::improve_detail
