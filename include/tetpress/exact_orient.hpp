// The sign of orient3d (det[b-a, c-a, d-a]), exact: a floating-point filter, then
// exact expansion arithmetic (error-free products and sums, Shewchuk 1997) when it is unsure.
#pragma once

#include <cmath>

#include "tetpress/geometry.hpp"

namespace tetpress::detail {

// a + b = x + y exactly.
inline void two_sum(double a, double b, double& x, double& y) {
  x = a + b;
  const double bv = x - a;
  y = (a - (x - bv)) + (b - bv);
}

// A nonoverlapping expansion (increasing magnitude, no zeros) of at most kCapacity components
// on the stack: orient3d_exact's 96 error-free terms fit even if none ever cancelled.
struct Expansion {
  static constexpr int kCapacity = 96;
  double component[kCapacity];
  int size = 0;
};

// Adds a double to the expansion, dropping zeros (Grow-Expansion with zero elimination), in
// place: the i-th kept component is written at or before the i-th read.
inline void grow(Expansion& e, double b) {
  double q = b;
  int kept = 0;
  for (int i = 0; i < e.size; ++i) {
    double s = 0.0, t = 0.0;
    two_sum(q, e.component[i], s, t);
    q = s;
    if (t != 0.0) e.component[kept++] = t;
  }
  if (q != 0.0) e.component[kept++] = q;
  e.size = kept;
}

inline int orient3d_exact(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  // det of rows (p, 1) for p = a, b, c, d: sum over permutations of +-p0_x p1_y p2_z.
  const Vec3* p[4] = {&a, &b, &c, &d};
  Expansion e;
  // Leibniz expansion of the 4x4 determinant over ordered triples of distinct rows (i, j, k).
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      for (int k = 0; k < 4; ++k) {
        if (i == j || j == k || i == k) continue;
        const int l = 6 - i - j - k;
        // sign of permutation (i, j, k, l) of (0, 1, 2, 3)
        const int q[4] = {i, j, k, l};
        int inv = 0;
        for (int u = 0; u < 4; ++u) {
          for (int v = u + 1; v < 4; ++v) inv += q[u] > q[v] ? 1 : 0;
        }
        const double s = (inv % 2) ? -1.0 : 1.0;
        // term: s * x_i * y_j * z_k (column 4 = 1 at row l)
        const double xy = p[i]->x * p[j]->y;
        const double xy_err = std::fma(p[i]->x, p[j]->y, -xy);
        const double z = p[k]->z;
        const double t1 = xy * z, t1e = std::fma(xy, z, -t1);
        const double t2 = xy_err * z, t2e = std::fma(xy_err, z, -t2);
        grow(e, s * t1e);
        grow(e, s * t2e);
        grow(e, s * t2);
        grow(e, s * t1);
      }
    }
  }
  // The 4x4 determinant det[[a,1],[b,1],[c,1],[d,1]] equals -det[b-a, c-a, d-a]; the
  // largest component of a nonoverlapping expansion gives its sign.
  if (e.size == 0) return 0;
  return e.component[e.size - 1] > 0.0 ? -1 : 1;
}

// Sign of det[b-a, c-a, d-a] (the sign of signed_volume6).
inline int orient3d(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 ba = b - a, ca = c - a, da = d - a;
  const double det = dot(cross(ba, ca), da);
  const double perm =
      (std::abs(ba.y * ca.z) + std::abs(ba.z * ca.y)) * std::abs(da.x) +
      (std::abs(ba.z * ca.x) + std::abs(ba.x * ca.z)) * std::abs(da.y) +
      (std::abs(ba.x * ca.y) + std::abs(ba.y * ca.x)) * std::abs(da.z);
  // Generous bound: rounding of the differences and of the products (about 1e-15 relative).
  const double bound = 1e-14 * perm;
  if (det > bound) return 1;
  if (det < -bound) return -1;
  return orient3d_exact(a, b, c, d);
}

}  // namespace tetpress::detail
