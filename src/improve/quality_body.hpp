// The body of the improvement's tet-quality kernels (q; q with what its gradient needs) for a
// vector width W (V: W doubles, a GCC vector type; Ops: its square root and absolute value).
#pragma once

// Built-in types only, as compress/kernel_body.hpp: a kernel file may be compiled for another
// instruction set, and its functions have internal linkage. A tet is 12 doubles (its corners).
#include <cstddef>
#include <cstdint>

namespace tetpress::improve_detail {

// Per tet, what tet_quality_gradient (tet_quality.cpp) decides with: q (or `invalid`), the
// extreme dihedral angles and their edges (kEdgeWings indices, the first of equal ones), the
// radius-ratio term (+infinity without it) and the outward face normals (lengths twice the
// face areas), each as that file's scalar code computes it.
struct QualityTerms {
  double quality;
  double min_deg, max_deg;
  double rr_term;
  int min_edge, max_edge;
  double normal[4][3];
};

#if defined(TETPRESS_AVX2_KERNELS)
// The four-tet kernels (quality_avx2.cpp); call them only where the processor has AVX2.
void tet_quality_avx2(const double (*tets)[12], double max_angle, double radius_ratio, double pi,
                      double degrees, double invalid, double* out);
void tet_quality_terms_avx2(const double (*tets)[12], double max_angle, double radius_ratio, double pi,
                            double degrees, double invalid, QualityTerms* out);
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

  using Mask = decltype(V{} < V{});

  // analyse of tet_quality.cpp: the outward face normals N0..N3 of the faces opposite each
  // corner, their inverse lengths and sum of lengths, 6V, the squared lengths of the edges
  // out of corner 0 and whether 6V > 1e-12 * longest edge^3.
  struct Shape {
    LaneVec normal[4];
    V inverse_length[4];
    V area_sum, volume6, bb, cc, dd;
    Mask valid;
  };
  static Shape shape(const double (*tets)[12]) {
    Shape s;
    const LaneVec p0 = corner(tets, 0), p1 = corner(tets, 1), p2 = corner(tets, 2), p3 = corner(tets, 3);
    const LaneVec b = sub(p1, p0), c = sub(p2, p0), d = sub(p3, p0);
    s.bb = dot(b, b);
    s.cc = dot(c, c);
    s.dd = dot(d, d);
    const LaneVec e12 = sub(p2, p1), e13 = sub(p3, p1), e23 = sub(p3, p2);
    V longest2 = s.bb;  // std::max of the list: the first largest, left to right
    const V others[5] = {s.cc, s.dd, dot(e12, e12), dot(e13, e13), dot(e23, e23)};
    for (const V& e : others) longest2 = max(longest2, e);
    const LaneVec n1 = cross(d, c), n2 = cross(b, d), n3 = cross(c, b);
    s.volume6 = -dot(n3, d);
    const V longest = Ops::sqrt(longest2);
    s.valid = s.volume6 > 1e-12 * longest * longest2;
    const LaneVec sum = add(add(n1, n2), n3);
    s.normal[0] = LaneVec{-sum.x, -sum.y, -sum.z};
    s.normal[1] = n1;
    s.normal[2] = n2;
    s.normal[3] = n3;
    s.area_sum = V{};
    for (std::size_t m = 0; m < 4; ++m) {
      const V length = Ops::sqrt(dot(s.normal[m], s.normal[m]));
      s.area_sum += length;
      s.inverse_length[m] = 1.0 / length;
    }
    return s;
  }

  // extreme_angles: the largest and smallest cosine (smallest and largest angle) and their
  // edges (as doubles), the first of equal ones.
  struct Extremes {
    V hi, lo, min_edge, max_edge;
  };
  static Extremes extremes(const Shape& s) {
    Extremes x{V{} - 2.0, V{} + 2.0, V{}, V{}};
    for (std::size_t e = 0; e < 6; ++e) {
      const auto k = static_cast<std::size_t>(kQualityWings[e][0]),
                 l = static_cast<std::size_t>(kQualityWings[e][1]);
      const V cosine = -dot(s.normal[k], s.normal[l]) * s.inverse_length[k] * s.inverse_length[l];
      const V index = V{} + static_cast<double>(e);
      const Mask above = cosine > x.hi, below = cosine < x.lo;
      x.hi = above ? cosine : x.hi;
      x.min_edge = above ? index : x.min_edge;
      x.lo = below ? cosine : x.lo;
      x.max_edge = below ? index : x.max_edge;
    }
    return x;
  }

  // radius_ratio * the radius ratio 3 r_in / r_circ (the circumcentre from p0 at
  // -(|b|^2 N1 + |c|^2 N2 + |d|^2 N3) / (2 6V)).
  static V radius_ratio_term(const Shape& s, double radius_ratio) {
    const LaneVec offset =
        add(add(scaled(s.bb, s.normal[1]), scaled(s.cc, s.normal[2])), scaled(s.dd, s.normal[3]));
    const V inradius = s.volume6 / s.area_sum;
    const V circumradius = Ops::sqrt(dot(offset, offset)) / (2.0 * s.volume6);
    return radius_ratio * (3.0 * inradius / circumradius);
  }

  // tet_quality of W tets, operation by operation in the order of its scalar code.
  static void run(const double (*tets)[12], double max_angle, double radius_ratio, double pi, double degrees,
                  double invalid, double* out) {
    const Shape s = shape(tets);
    const Extremes x = extremes(s);
    V quality = fast_acos(x.hi, pi) * degrees;
    if (max_angle > 0.0) quality = min(quality, max_angle * (180.0 - fast_acos(x.lo, pi) * degrees));
    if (radius_ratio > 0.0) quality = min(quality, radius_ratio_term(s, radius_ratio));
    for (std::size_t l = 0; l < W; ++l) out[l] = s.valid[l] ? quality[l] : invalid;
  }

  // The QualityTerms of W tets (those of an invalid tet: quality `invalid`, the rest unset).
  static void terms(const double (*tets)[12], double max_angle, double radius_ratio, double pi,
                    double degrees, double invalid, QualityTerms* out) {
    const Shape s = shape(tets);
    const Extremes x = extremes(s);
    const V min_deg = fast_acos(x.hi, pi) * degrees, max_deg = fast_acos(x.lo, pi) * degrees;
    V quality = min_deg;
    if (max_angle > 0.0) quality = min(quality, max_angle * (180.0 - max_deg));
    V rr = V{} + __builtin_inf();
    if (radius_ratio > 0.0) {
      rr = radius_ratio_term(s, radius_ratio);
      quality = min(quality, rr);
    }
    for (std::size_t l = 0; l < W; ++l) {
      QualityTerms& t = out[l];
      t.quality = s.valid[l] ? quality[l] : invalid;
      if (!s.valid[l]) continue;
      t.min_deg = min_deg[l];
      t.max_deg = max_deg[l];
      t.rr_term = rr[l];
      t.min_edge = static_cast<int>(x.min_edge[l]);
      t.max_edge = static_cast<int>(x.max_edge[l]);
      for (std::size_t m = 0; m < 4; ++m) {
        t.normal[m][0] = s.normal[m].x[l];
        t.normal[m][1] = s.normal[m].y[l];
        t.normal[m][2] = s.normal[m].z[l];
      }
    }
  }
};

}  // namespace tetpress::improve_detail
