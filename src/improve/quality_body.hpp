// The body of the improvement's tet-quality kernel for a vector width W (V: W doubles, a GCC
// vector type; Ops: its square root and absolute value), for the files that instantiate it.
#pragma once

// Built-in types only, as compress/kernel_body.hpp: a kernel file may be compiled for another
// instruction set, and its functions have internal linkage. A tet is 12 doubles (its corners).
#include <cstddef>
#include <cstdint>

namespace tetpress::improve_detail {

#if defined(TETPRESS_AVX2_KERNELS)
// The four-tet kernel (quality_avx2.cpp); call it only where the processor has AVX2.
void tet_quality_avx2(const double (*tets)[12], double max_angle, double radius_ratio, double pi,
                      double degrees, double invalid, double* out);
#endif

// The wing corners (k, l) of the six edges: tet_quality.hpp's kEdgeWings[e][2], [3].
constexpr int kQualityWings[6][2] = {{2, 3}, {1, 3}, {1, 2}, {0, 3}, {0, 2}, {0, 1}};

template <class V, std::size_t W, class Ops>
struct QualityKernel {
  struct LaneVec {
    V x, y, z;
  };
  static V lanes(const double (*tets)[12], std::size_t at) {
    static_assert(W == 2 || W == 4);
    if constexpr (W == 2) {
      return V{tets[0][at], tets[1][at]};
    } else {
      return V{tets[0][at], tets[1][at], tets[2][at], tets[3][at]};
    }
  }
  static LaneVec corner(const double (*tets)[12], std::size_t c) {
    return {lanes(tets, 3 * c), lanes(tets, 3 * c + 1), lanes(tets, 3 * c + 2)};
  }
  static LaneVec sub(const LaneVec& a, const LaneVec& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
  static LaneVec add(const LaneVec& a, const LaneVec& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
  static LaneVec scaled(V s, const LaneVec& a) { return {s * a.x, s * a.y, s * a.z}; }
  static V dot(const LaneVec& a, const LaneVec& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
  static LaneVec cross(const LaneVec& a, const LaneVec& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
  }
  static V max(V a, V b) { return a < b ? b : a; }  // std::max per lane
  static V min(V a, V b) { return b < a ? b : a; }  // std::min per lane

  // fast_acos of tet_quality.cpp per lane.
  static V fast_acos(V x, double pi) {
    const V one = V{} + 1.0;
    const V a = min(Ops::abs(x), one);
    // clang-format off
    const V p = ((((((-0.0012624911 * a + 0.0066700901) * a - 0.0170881256) * a + 0.0308918810) * a -
                   0.0501743046) * a + 0.0889789874) * a - 0.2145988016) * a + 1.5707963050;
    // clang-format on
    const V r = Ops::sqrt(1.0 - a) * p;
    const V zero{};
    return x < zero ? pi - r : r;
  }

  // tet_quality of W tets, operation by operation in the order of its scalar code.
  static void run(const double (*tets)[12], double max_angle, double radius_ratio, double pi, double degrees,
                  double invalid, double* out) {
    const LaneVec p0 = corner(tets, 0), p1 = corner(tets, 1), p2 = corner(tets, 2), p3 = corner(tets, 3);
    const LaneVec b = sub(p1, p0), c = sub(p2, p0), d = sub(p3, p0);
    const V bb = dot(b, b), cc = dot(c, c), dd = dot(d, d);
    const LaneVec e12 = sub(p2, p1), e13 = sub(p3, p1), e23 = sub(p3, p2);
    V longest2 = bb;  // std::max of the list: the first largest, left to right
    const V others[5] = {cc, dd, dot(e12, e12), dot(e13, e13), dot(e23, e23)};
    for (const V& e : others) longest2 = max(longest2, e);
    const LaneVec n1 = cross(d, c), n2 = cross(b, d), n3 = cross(c, b);
    const V volume6 = -dot(n3, d);
    const V longest = Ops::sqrt(longest2);
    const auto valid = volume6 > 1e-12 * longest * longest2;
    const LaneVec sum = add(add(n1, n2), n3);
    const LaneVec normal[4] = {LaneVec{-sum.x, -sum.y, -sum.z}, n1, n2, n3};
    V inverse_length[4];
    V area_sum = V{};
    for (std::size_t m = 0; m < 4; ++m) {
      const V length = Ops::sqrt(dot(normal[m], normal[m]));
      area_sum += length;
      inverse_length[m] = 1.0 / length;
    }
    V hi = V{} - 2.0, lo = V{} + 2.0;
    for (const auto& wing : kQualityWings) {
      const auto k = static_cast<std::size_t>(wing[0]), l = static_cast<std::size_t>(wing[1]);
      const V cosine = -dot(normal[k], normal[l]) * inverse_length[k] * inverse_length[l];
      hi = cosine > hi ? cosine : hi;
      lo = cosine < lo ? cosine : lo;
    }
    V quality = fast_acos(hi, pi) * degrees;
    if (max_angle > 0.0) quality = min(quality, max_angle * (180.0 - fast_acos(lo, pi) * degrees));
    if (radius_ratio > 0.0) {
      const LaneVec offset = add(add(scaled(bb, n1), scaled(cc, n2)), scaled(dd, n3));
      const V inradius = volume6 / area_sum;
      const V circumradius = Ops::sqrt(dot(offset, offset)) / (2.0 * volume6);
      quality = min(quality, radius_ratio * (3.0 * inradius / circumradius));
    }
    for (std::size_t l = 0; l < W; ++l) out[l] = valid[l] ? quality[l] : invalid;
  }
};

}  // namespace tetpress::improve_detail
