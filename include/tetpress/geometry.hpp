// Small value types shared by every stage: a 3D vector of doubles and an axis-aligned box.
// Header-only, constexpr where possible; no dependency beyond the standard library.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace tetpress {

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;

  constexpr double operator[](int axis) const { return axis == 0 ? x : (axis == 1 ? y : z); }
  constexpr double& operator[](int axis) { return axis == 0 ? x : (axis == 1 ? y : z); }
  friend constexpr bool operator==(const Vec3&, const Vec3&) = default;
};

constexpr Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
constexpr Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
constexpr Vec3 operator-(const Vec3& a) { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(double s, const Vec3& a) { return {s * a.x, s * a.y, s * a.z}; }
constexpr Vec3 operator*(const Vec3& a, double s) { return {s * a.x, s * a.y, s * a.z}; }
constexpr Vec3 operator/(const Vec3& a, double s) { return {a.x / s, a.y / s, a.z / s}; }
constexpr Vec3& operator+=(Vec3& a, const Vec3& b) { a = a + b; return a; }
constexpr Vec3& operator-=(Vec3& a, const Vec3& b) { a = a - b; return a; }
constexpr Vec3& operator*=(Vec3& a, double s) { a = a * s; return a; }

constexpr double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
constexpr double squared_norm(const Vec3& a) { return dot(a, a); }
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalized(const Vec3& a) {
  const double n = norm(a);
  return n > 0.0 ? a / n : Vec3{};
}
constexpr Vec3 component_min(const Vec3& a, const Vec3& b) {
  return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)};
}
constexpr Vec3 component_max(const Vec3& a, const Vec3& b) {
  return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)};
}
inline bool is_finite(const Vec3& a) {
  return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}

// Twice the signed area vector of triangle (a, b, c): its direction is the right-hand-rule normal.
constexpr Vec3 triangle_area_vector(const Vec3& a, const Vec3& b, const Vec3& c) {
  return cross(b - a, c - a);
}

// The length of the longest side of triangle (a, b, c).
inline double longest_side(const Vec3& a, const Vec3& b, const Vec3& c) {
  return std::sqrt(std::max({squared_norm(b - a), squared_norm(c - b), squared_norm(a - c)}));
}

// Six times the signed volume of tetrahedron (a, b, c, d); positive when d lies on the side
// of triangle (a, b, c) that its right-hand-rule normal points to: det(b-a, c-a, d-a).
constexpr double signed_volume6(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return dot(cross(b - a, c - a), d - a);
}

// Signed solid angle subtended at p by triangle (a, b, c) (Van Oosterom & Strackee 1983):
// positive when p lies on the side the right-hand-rule normal points away from, so a closed
// outward surface gives a total of 4*pi at interior points. In (-2*pi, 2*pi].
inline double solid_angle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ra = a - p, rb = b - p, rc = c - p;
  const double la = norm(ra), lb = norm(rb), lc = norm(rc);
  const double numerator = dot(ra, cross(rb, rc));
  const double denominator = la * lb * lc + dot(ra, rb) * lc + dot(ra, rc) * lb + dot(rb, rc) * la;
  return 2.0 * std::atan2(numerator, denominator);
}

// The gradient of solid_angle(p, a, b, c) in p (p off the triangle): by Stokes' theorem a sum
// over the three edges of the segment integral of dl x (x - p) / |x - p|^3, which for an edge
// from p + u to p + v is (u x v) / |u x v|^2 times (v - u) . (v / |v| - u / |u|). An edge whose
// line passes through p adds nothing (its integrand is zero there).
inline Vec3 solid_angle_gradient(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 r[3] = {a - p, b - p, c - p};
  const double l[3] = {norm(r[0]), norm(r[1]), norm(r[2])};
  Vec3 g;
  for (int k = 0; k < 3; ++k) {
    const Vec3& u = r[k];
    const Vec3& v = r[(k + 1) % 3];
    const Vec3 n = cross(u, v);
    const double n2 = squared_norm(n);
    if (!(n2 > 1e-30 * l[k] * l[k] * l[(k + 1) % 3] * l[(k + 1) % 3])) continue;
    g += (dot(v - u, v / l[(k + 1) % 3] - u / l[k]) / n2) * n;
  }
  return g;
}

// Axis-aligned box; an empty box has min > max.
struct Box3 {
  Vec3 min{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
           std::numeric_limits<double>::infinity()};
  Vec3 max{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
           -std::numeric_limits<double>::infinity()};

  constexpr bool empty() const { return min.x > max.x || min.y > max.y || min.z > max.z; }
  constexpr void extend(const Vec3& p) {
    min = component_min(min, p);
    max = component_max(max, p);
  }
  constexpr void extend(const Box3& b) {
    min = component_min(min, b.min);
    max = component_max(max, b.max);
  }
  constexpr Vec3 size() const { return max - min; }
  constexpr Vec3 center() const { return 0.5 * (min + max); }
  inline double diagonal() const { return empty() ? 0.0 : norm(max - min); }
  // Squared distance from p to the farthest point of the box.
  inline double farthest_squared_distance(const Vec3& p) const {
    double d2 = 0.0;
    for (int axis = 0; axis < 3; ++axis) {
      const double g = std::max(std::abs(p[axis] - min[axis]), std::abs(p[axis] - max[axis]));
      d2 += g * g;
    }
    return d2;
  }
  // Squared distance from p to the box (0 inside).
  constexpr double squared_distance(const Vec3& p) const {
    double d2 = 0.0;
    for (int axis = 0; axis < 3; ++axis) {
      const double below = min[axis] - p[axis];
      const double above = p[axis] - max[axis];
      const double gap = std::max({below, above, 0.0});
      d2 += gap * gap;
    }
    return d2;
  }
};

}  // namespace tetpress
