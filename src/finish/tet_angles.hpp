// The six dihedral angles of a tetrahedron as ../shared/tools/tetquality defines them, reduced
// to their minimum and maximum, with the finishing stage's validity rule (positive volume).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "tetpress/geometry.hpp"

namespace tetpress {

struct TetAngles {
  double min_deg = 0.0;
  double max_deg = 180.0;
  bool valid = false;  // signed_volume6 > 1e-12 * longest_edge^3
};

// Dihedral angle at edge (i, j), other vertices k, l: atan2(|e| |6V|, (e x (pk-pi)).(e x (pl-pi))).
inline TetAngles tet_angles(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const std::array<Vec3, 4> p{a, b, c, d};
  constexpr std::array<std::array<int, 4>, 6> kEdges{{{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                                      {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}}};
  const double volume6 = signed_volume6(a, b, c, d);
  TetAngles angles;
  angles.min_deg = 180.0;
  angles.max_deg = 0.0;
  double longest2 = 0.0;
  for (const auto& [i, j, k, l] : kEdges) {
    const Vec3 e = p[static_cast<std::size_t>(j)] - p[static_cast<std::size_t>(i)];
    const double length2 = squared_norm(e);
    longest2 = std::max(longest2, length2);
    const Vec3 u = cross(e, p[static_cast<std::size_t>(k)] - p[static_cast<std::size_t>(i)]);
    const Vec3 w = cross(e, p[static_cast<std::size_t>(l)] - p[static_cast<std::size_t>(i)]);
    const double angle = std::atan2(std::sqrt(length2) * std::abs(volume6), dot(u, w)) * (180.0 / std::numbers::pi);
    angles.min_deg = std::min(angles.min_deg, angle);
    angles.max_deg = std::max(angles.max_deg, angle);
  }
  const double longest = std::sqrt(longest2);
  angles.valid = volume6 > 1e-12 * longest * longest * longest;
  return angles;
}

// The same minimum and maximum from the outward unit face normals, cos(theta_ij) = -n_k . n_l
// (two acos instead of six atan2; agrees with tet_angles to ~1e-6 degrees above 0.01 degrees).
// Only meaningful for valid tets (the angles of an invalid one are left at 0 / 180).
inline TetAngles tet_angles_fast(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  TetAngles angles;
  const double volume6 = signed_volume6(a, b, c, d);
  const double longest2 = std::max({squared_norm(b - a), squared_norm(c - a), squared_norm(d - a),
                                    squared_norm(c - b), squared_norm(d - b), squared_norm(d - c)});
  const double longest = std::sqrt(longest2);
  if (!(volume6 > 1e-12 * longest * longest2)) return angles;
  // Outward normals of the faces opposite a, b, c, d.
  std::array<Vec3, 4> n{cross(c - b, d - b), cross(d - a, c - a), cross(b - a, d - a), cross(c - a, b - a)};
  for (Vec3& m : n) m = m / norm(m);
  double lo = 1.0, hi = -1.0;  // cosines: the smallest angle has the largest cosine
  for (std::size_t k = 0; k < 4; ++k)
    for (std::size_t l = k + 1; l < 4; ++l) {
      const double cosine = -dot(n[k], n[l]);
      lo = std::min(lo, cosine);
      hi = std::max(hi, cosine);
    }
  constexpr double kDeg = 180.0 / std::numbers::pi;
  angles.min_deg = std::acos(std::clamp(hi, -1.0, 1.0)) * kDeg;
  angles.max_deg = std::acos(std::clamp(lo, -1.0, 1.0)) * kDeg;
  angles.valid = true;
  return angles;
}

}  // namespace tetpress
