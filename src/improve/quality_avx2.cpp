// The improvement's tet-quality kernels (q; q with what its gradient needs) four tets at a time
// in AVX2 registers. As compress/kernels_avx2.cpp: this file alone is compiled with -mavx2
// -mno-fma and includes nothing but the kernel body and the four-lane type.
#include <cstddef>
#include <cstdint>

#include "core/four_lanes_avx2.hpp"
#include "improve/quality_body.hpp"

namespace tetpress::improve_detail {

void tet_quality_avx2(const double (*tets)[12], double max_angle, double radius_ratio, double pi,
                      double degrees, double invalid, double* out) {
  QualityKernel<FourLanes, 4, FourLaneOps>::run(tets, max_angle, radius_ratio, pi, degrees, invalid, out);
}

void tet_quality_terms_avx2(const double (*tets)[12], double max_angle, double radius_ratio, double pi,
                            double degrees, double invalid, QualityTerms* out) {
  QualityKernel<FourLanes, 4, FourLaneOps>::terms(tets, max_angle, radius_ratio, pi, degrees, invalid, out);
}

}  // namespace tetpress::improve_detail
