// Exact closest point of a triangle to a point (Voronoi regions of the triangle's plane),
// robust for needle and zero-area triangles (nearest edge).
#include <cmath>

#include "tetpress/distance.hpp"

namespace tetpress {
namespace {

// Closest point of segment [a, b] (edge k of its triangle) to p.
PointTriangleResult closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b, int k) {
  const Vec3 ab = b - a;
  const double len2 = squared_norm(ab);
  double t = len2 > 0.0 ? dot(p - a, ab) / len2 : 0.0;
  PointTriangleResult r;
  if (t <= 0.0) {
    r.closest = a;
    r.feature = {FeatureKind::vertex, static_cast<int8_t>(k)};
  } else if (t >= 1.0) {
    r.closest = b;
    r.feature = {FeatureKind::vertex, static_cast<int8_t>((k + 1) % 3)};
  } else {
    r.closest = a + t * ab;
    r.feature = {FeatureKind::edge, static_cast<int8_t>(k)};
  }
  r.squared_distance = squared_norm(p - r.closest);
  return r;
}

PointTriangleResult make(const Vec3& p, const Vec3& q, FeatureKind kind, int index) {
  return {squared_norm(p - q), q, {kind, static_cast<int8_t>(index)}};
}

}  // namespace

PointTriangleResult closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                              const Vec3& c) {
  const Vec3 ab = b - a;
  const Vec3 ac = c - a;
  const Vec3 n = cross(ab, ac);
  const double n2 = squared_norm(n);
  // Needle or zero-area triangle: the plane is meaningless, take the nearest edge.
  if (!(n2 > 1e-24 * squared_norm(ab) * squared_norm(ac))) {
    PointTriangleResult best = closest_on_segment(p, a, b, 0);
    const PointTriangleResult e1 = closest_on_segment(p, b, c, 1);
    if (e1.squared_distance < best.squared_distance) best = e1;
    const PointTriangleResult e2 = closest_on_segment(p, c, a, 2);
    if (e2.squared_distance < best.squared_distance) best = e2;
    return best;
  }
  const Vec3 ap = p - a;
  const double d1 = dot(ab, ap);
  const double d2 = dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return make(p, a, FeatureKind::vertex, 0);
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp);
  const double d4 = dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return make(p, b, FeatureKind::vertex, 1);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    return make(p, a + v * ab, FeatureKind::edge, 0);
  }
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp);
  const double d6 = dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return make(p, c, FeatureKind::vertex, 2);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    return make(p, a + w * ac, FeatureKind::edge, 2);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return make(p, b + w * (c - b), FeatureKind::edge, 1);
  }
  // Face interior: orthogonal projection onto the plane.
  const Vec3 q = p - (dot(ap, n) / n2) * n;
  return make(p, q, FeatureKind::face, 0);
}

}  // namespace tetpress
