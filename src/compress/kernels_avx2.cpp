// The compression's kernels four tets or edges at a time in AVX2 registers. This file alone is
// compiled with -mavx2 (no FMA: the same roundings as the two-lane kernels); it includes
// nothing but the kernel bodies and the four-lane type, so no inline function compiled for
// AVX2 can stand in for another file's copy on a processor without it.
#include <cstddef>
#include <cstdint>

#include "compress/kernel_body.hpp"
#include "core/four_lanes_avx2.hpp"

namespace tetpress::compress_detail {

double altitude_range_avx2(std::size_t t0, std::size_t t1, const int32_t* tets, const double* x,
                           const double* h0, double ks, std::size_t first, double* corner_f,
                           double* tet_minh) {
  return altitude_range_body<FourLanes, 4, FourLaneOps>(t0, t1, tets, x, h0, ks, first, corner_f, tet_minh);
}

void below_floor_avx2(std::size_t t0, std::size_t t1, const int32_t* tets, const double* x, const double* h0,
                      double fraction, uint8_t* bad) {
  below_floor_body<FourLanes, 4>(t0, t1, tets, x, h0, fraction, bad);
}

void edge_springs_avx2(std::size_t i0, std::size_t i1, const int64_t* start, const int32_t* items,
                       const int32_t* edges, const double* x, const double* v, const double* rest, double ks,
                       double kd, const uint8_t* fixed, double* force) {
  edge_springs_body<FourLanes, 4, FourLaneOps>(i0, i1, start, items, edges, x, v, rest, ks, kd, fixed, force);
}

}  // namespace tetpress::compress_detail
