// Internal: separating-axis test of a triangle against an axis-aligned box (Akenine-Möller),
// conservative: the box is inflated by a relative 1e-7 so touching triangles count.
#pragma once

#include <algorithm>
#include <cmath>

#include "tetpress/geometry.hpp"

namespace tetpress::detail {

inline bool triangle_box_overlap(const Vec3& center, double half, const Vec3& a, const Vec3& b,
                                 const Vec3& c) {
  const double h = half * (1.0 + 1e-7);
  const Vec3 v0 = a - center;
  const Vec3 v1 = b - center;
  const Vec3 v2 = c - center;
  for (int axis = 0; axis < 3; ++axis) {  // the box's face normals
    if (std::min({v0[axis], v1[axis], v2[axis]}) > h) return false;
    if (std::max({v0[axis], v1[axis], v2[axis]}) < -h) return false;
  }
  const Vec3 e[3] = {v1 - v0, v2 - v1, v0 - v2};
  const Vec3 n = cross(e[0], e[1]);  // the triangle's plane
  const double rn = h * (std::abs(n.x) + std::abs(n.y) + std::abs(n.z));
  if (std::abs(dot(n, v0)) > rn) return false;
  for (int i = 0; i < 3; ++i) {  // box axis x triangle edge
    for (int axis = 0; axis < 3; ++axis) {
      Vec3 unit;
      unit[axis] = 1.0;
      const Vec3 l = cross(unit, e[i]);
      const double p0 = dot(l, v0);
      const double p1 = dot(l, v1);
      const double p2 = dot(l, v2);
      const double r = h * (std::abs(l.x) + std::abs(l.y) + std::abs(l.z));
      if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
    }
  }
  return true;
}

}  // namespace tetpress::detail
