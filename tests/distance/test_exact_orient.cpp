// Tests of the exact orientation predicate against integer arithmetic on a dyadic lattice, and
// of the self-intersection count on small hand-made pairs of triangles (coplanar ones included).
#include <gtest/gtest.h>

#include <random>

#include "tetpress/distance.hpp"
#include "tetpress/exact_orient.hpp"

namespace {
using namespace tetpress;

__extension__ typedef __int128 Int128;  // GCC's, exact for the products below

constexpr double kUnit = 1.0 / 68719476736.0;  // 2^-36: lattice coordinates below 2^36 units are exact

struct LatticePoint {
  int64_t x, y, z;
  Vec3 position() const {
    return {static_cast<double>(x) * kUnit, static_cast<double>(y) * kUnit, static_cast<double>(z) * kUnit};
  }
};

// The sign of det[b - a, c - a, d - a] exactly: differences below 2^40, products below 2^120.
int reference_orient(const LatticePoint& a, const LatticePoint& b, const LatticePoint& c, const LatticePoint& d) {
  const Int128 bx = b.x - a.x, by = b.y - a.y, bz = b.z - a.z;
  const Int128 cx = c.x - a.x, cy = c.y - a.y, cz = c.z - a.z;
  const Int128 dx = d.x - a.x, dy = d.y - a.y, dz = d.z - a.z;
  const Int128 det = (by * cz - bz * cy) * dx + (bz * cx - bx * cz) * dy + (bx * cy - by * cx) * dz;
  return det > 0 ? 1 : (det < 0 ? -1 : 0);
}

TEST(ExactOrient, SignsOfHandCheckedTetrahedra) {
  const Vec3 o{0, 0, 0}, x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
  EXPECT_EQ(detail::orient3d(o, x, y, z), 1);
  EXPECT_EQ(detail::orient3d(o, y, x, z), -1);
  EXPECT_EQ(detail::orient3d(o, x, y, Vec3{0.3, 0.7, 0.0}), 0);
  EXPECT_EQ(detail::orient3d_exact(o, x, y, z), 1);
  EXPECT_EQ(detail::orient3d_exact(o, y, x, z), -1);
  EXPECT_EQ(detail::orient3d_exact(o, x, y, Vec3{0.3, 0.7, 0.0}), 0);
}

// Coplanar fourth points (integer combinations of the first three) and the same moved by one
// lattice unit, some of them with the first three nearly collinear: there the filter cannot
// decide the nonzero volumes, the expansion must.
TEST(ExactOrient, NearlyCoplanarLatticePointsAgreeWithIntegerArithmetic) {
  std::mt19937_64 rng(11);
  const int64_t range = int64_t{1} << 33;
  std::uniform_int_distribution<int64_t> coordinate(-range, range), offset(-3, 3);
  std::uniform_int_distribution<int> weight(-2, 2), nudge(-1, 1), axis(0, 2);
  int zeros = 0, exact_needed = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    LatticePoint p[3];
    for (LatticePoint& q : p) q = {coordinate(rng), coordinate(rng), coordinate(rng)};
    if (trial % 4 >= 2) {  // c a few units off the line through a and b
      const int m = weight(rng);
      p[2] = {p[0].x + m * (p[1].x - p[0].x) + offset(rng), p[0].y + m * (p[1].y - p[0].y) + offset(rng),
              p[0].z + m * (p[1].z - p[0].z) + offset(rng)};
    }
    const int i = weight(rng), j = weight(rng);
    LatticePoint d{p[0].x + i * (p[1].x - p[0].x) + j * (p[2].x - p[0].x),
                   p[0].y + i * (p[1].y - p[0].y) + j * (p[2].y - p[0].y),
                   p[0].z + i * (p[1].z - p[0].z) + j * (p[2].z - p[0].z)};
    if (trial % 2 == 1) {
      const int along = axis(rng);
      (along == 0 ? d.x : (along == 1 ? d.y : d.z)) += nudge(rng);
    }
    const int expected = reference_orient(p[0], p[1], p[2], d);
    const Vec3 a = p[0].position(), b = p[1].position(), c = p[2].position(), e = d.position();
    ASSERT_EQ(detail::orient3d_exact(a, b, c, e), expected) << "trial " << trial;
    ASSERT_EQ(detail::orient3d(a, b, c, e), expected) << "trial " << trial;
    ASSERT_EQ(detail::orient3d(b, a, c, e), -expected) << "trial " << trial;
    zeros += expected == 0 ? 1 : 0;
    const Vec3 ba = b - a, ca = c - a, ea = e - a;
    const double scale = norm(ba) * norm(ca) * norm(ea);
    exact_needed += expected != 0 && std::abs(dot(cross(ba, ca), ea)) < 1e-14 * scale ? 1 : 0;
  }
  EXPECT_GT(zeros, 10000);        // the coplanar half (and the nudges by 0)
  EXPECT_GT(exact_needed, 1000);  // nonzero volumes below the filter's reach
}

BoundaryModel two_triangles(const std::array<Vec3, 3>& t, const std::array<Vec3, 3>& u, bool share_first) {
  BoundaryModel m;
  for (const Vec3& p : t) m.vertices.push_back(p);
  for (int k = share_first ? 1 : 0; k < 3; ++k) m.vertices.push_back(u[static_cast<std::size_t>(k)]);
  m.triangles.push_back({0, 1, 2});
  m.triangles.push_back(share_first ? Triangle{0, 3, 4} : Triangle{3, 4, 5});
  m.triangle_regions.assign(2, RegionPair{1, 0});
  return m;
}

TEST(SelfIntersections, HandMadePairs) {
  const auto count = [](const BoundaryModel& m) {
    const SelfIntersectionReport r = count_self_intersections(m);
    return std::pair<int64_t, int64_t>{r.disjoint_pairs, r.vertex_sharing_pairs};
  };
  const std::array<Vec3, 3> base{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}};
  using Pairs = std::pair<int64_t, int64_t>;
  // Crossing in 3D; parallel planes; one plane crossing the other's plane beside the triangle.
  EXPECT_EQ(count(two_triangles(base, {Vec3{0.2, 0.2, -1}, Vec3{0.3, 0.2, 1}, Vec3{0.2, 0.3, 1}}, false)), Pairs(1, 0));
  EXPECT_EQ(count(two_triangles(base, {Vec3{0, 0, 0.5}, Vec3{1, 0, 0.5}, Vec3{0, 1, 0.5}}, false)), Pairs(0, 0));
  EXPECT_EQ(count(two_triangles(base, {Vec3{2, 2, -1}, Vec3{2, 3, 1}, Vec3{3, 2, 1}}, false)), Pairs(0, 0));
  // Coplanar: overlapping, apart, touching at a corner of the other's edge.
  EXPECT_EQ(count(two_triangles(base, {Vec3{0.2, 0.2, 0}, Vec3{1.2, 0.2, 0}, Vec3{0.2, 1.2, 0}}, false)), Pairs(1, 0));
  EXPECT_EQ(count(two_triangles(base, {Vec3{2, 2, 0}, Vec3{3, 2, 0}, Vec3{2, 3, 0}}, false)), Pairs(0, 0));
  EXPECT_EQ(count(two_triangles(base, {Vec3{0.5, 0.5, 0}, Vec3{1, 1, 0}, Vec3{0.5, 1.5, 0}}, false)), Pairs(1, 0));
  // Sharing vertex 0: coplanar and apart (a fan); coplanar and overlapping; folded through.
  EXPECT_EQ(count(two_triangles(base, {Vec3{0, 0, 0}, Vec3{-1, 0, 0}, Vec3{0, -1, 0}}, true)), Pairs(0, 0));
  EXPECT_EQ(count(two_triangles(base, {Vec3{0, 0, 0}, Vec3{1, 1, 0}, Vec3{-0.5, 1, 0}}, true)), Pairs(0, 1));
  EXPECT_EQ(count(two_triangles(base, {Vec3{0, 0, 0}, Vec3{0.3, 0.3, -1}, Vec3{0.3, 0.3, 1}}, true)), Pairs(0, 1));
  EXPECT_EQ(count(two_triangles(base, {Vec3{0, 0, 0}, Vec3{-1, 0, 1}, Vec3{0, -1, 1}}, true)), Pairs(0, 0));
}

}  // namespace
