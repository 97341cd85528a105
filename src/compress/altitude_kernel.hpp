// The vectorized tet kernels of the compression step loop, two or four tets at a time in vector
// registers: altitude-spring forces and heights, and the height-floor test.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "tetpress/geometry.hpp"
#include "tetpress/tet_mesh.hpp"

namespace tetpress::compress_detail {

// Four lanes (AVX2) where the processor has them and the build has the kernels (x86-64), else
// two (SSE2); `two` asks for two lanes (the tests compare both). Every width gives the same bits.
enum class KernelWidth { widest, two };
bool wide_kernels_available();

// Altitude springs (4 per tet, reaction on the face) of tets [t0, t1) at positions x with
// initial heights h0: the force on corner k of tet t goes to corner_f[4 (t - first) + k] (first
// <= t0: the buffer holds tets from `first` on), the tet's smallest current height to
// tet_minh[t - first]; returns the min over the range of height / initial height. The
// arithmetic is that of tet_geometry + altitude_forces and of the height loops, operation by
// operation in the same order, so the results are bitwise the same as theirs.
double altitude_range(std::size_t t0, std::size_t t1, const std::vector<Tet>& tets,
                      const std::vector<Vec3>& x, const std::vector<std::array<double, 4>>& h0, double ks,
                      std::size_t first, Vec3* corner_f, double* tet_minh,
                      KernelWidth width = KernelWidth::widest);

// bad[t] = 1 for the tets of [t0, t1) that are not positive at positions x or have a height
// below fraction times its initial height h0 (vol6^2 < (fraction h0)^2 |n|^2), else 0: the
// comparisons of the step loop's scalar test on the same values, so the same flags.
void below_floor_range(std::size_t t0, std::size_t t1, const std::vector<Tet>& tets,
                       const std::vector<Vec3>& x, const std::vector<std::array<double, 4>>& h0,
                       double fraction, std::vector<uint8_t>& bad, KernelWidth width = KernelWidth::widest);

}  // namespace tetpress::compress_detail
