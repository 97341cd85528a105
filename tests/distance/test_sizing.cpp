// Tests of BoundarySizing: the height range of a triangle cut by a ball (hand-checked cases),
// the deviation from a plane of a flat square, a fold and a cylinder, the per-triangle finest
// and required edges, and the tolerance's split rule.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tetpress/errors.hpp"
#include "tetpress/sizing.hpp"

namespace tetpress {
namespace {

// A grid of n x n quads in the plane z = 0 over [0, 1]^2 (two triangles each), or folded along
// x = 1/2 by `fold_degrees` (the half x > 1/2 rises with slope tan(fold)).
BoundaryModel square(int n, double fold_degrees = 0.0) {
  BoundaryModel m;
  const double slope = std::tan(fold_degrees * std::numbers::pi / 180.0);
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const double x = static_cast<double>(i) / n;
      const double y = static_cast<double>(j) / n;
      m.vertices.push_back({x, y, x > 0.5 ? slope * (x - 0.5) : 0.0});
    }
  }
  const auto at = [&](int i, int j) { return static_cast<int32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  m.triangle_regions.assign(m.triangles.size(), RegionPair{1, 0});
  m.region_names = {{0, "exterior"}, {1, "square"}};
  return m;
}

// An open cylinder of radius r about the z axis, z in [-1, 1], `segments` around.
BoundaryModel cylinder(double r, int segments) {
  BoundaryModel m;
  for (int k = 0; k < 2; ++k) {
    for (int j = 0; j < segments; ++j) {
      const double phi = 2.0 * std::numbers::pi * j / segments;
      m.vertices.push_back({r * std::cos(phi), r * std::sin(phi), k == 0 ? -1.0 : 1.0});
    }
  }
  for (int j = 0; j < segments; ++j) {
    const int32_t a = j;
    const int32_t b = (j + 1) % segments;
    m.triangles.push_back({a, b, b + segments});
    m.triangles.push_back({a, b + segments, a + segments});
  }
  m.triangle_regions.assign(m.triangles.size(), RegionPair{1, 0});
  return m;
}

TEST(HeightRangeInBall, TriangleInsideTheBallGivesItsCorners) {
  // Corners at heights 0, 1 and 2 along z, all inside a ball of radius 10.
  const auto [lo, hi] = height_range_in_ball({0, 0, 0}, {1, 0, 1}, {0, 1, 2}, {0, 0, 0}, 10.0, {0, 0, 1});
  EXPECT_DOUBLE_EQ(lo, 0.0);
  EXPECT_DOUBLE_EQ(hi, 2.0);
}

TEST(HeightRangeInBall, EdgeLeavingTheBall) {
  // A large triangle in the plane y = 0 rising along x (height = x); a unit ball at the origin
  // cuts it to a half disk of radius 1 (z >= 0): heights from -1 to 1 along x.
  const auto [lo, hi] = height_range_in_ball({-10, 0, 0}, {10, 0, 0}, {0, 0, 10}, {0, 0, 0}, 1.0, {1, 0, 0});
  EXPECT_NEAR(lo, -1.0, 1e-12);
  EXPECT_NEAR(hi, 1.0, 1e-12);
  // Along z: from the edge (0) to the top of the half disk (1).
  const auto [zlo, zhi] = height_range_in_ball({-10, 0, 0}, {10, 0, 0}, {0, 0, 10}, {0, 0, 0}, 1.0, {0, 0, 1});
  EXPECT_NEAR(zlo, 0.0, 1e-12);
  EXPECT_NEAR(zhi, 1.0, 1e-12);
}

TEST(HeightRangeInBall, BallCentreOffThePlane) {
  // The plane z = 0 seen from (0, 0, 0.6) with radius 1: a disk of radius 0.8; heights along
  // (1, 0, 1)/sqrt(2) relative to the centre: (x - 0.6) / sqrt(2) for x in [-0.8, 0.8].
  const Vec3 n = normalized(Vec3{1, 0, 1});
  const auto [lo, hi] = height_range_in_ball({-10, -10, 0}, {10, -10, 0}, {0, 10, 0}, {0, 0, 0.6}, 1.0, n);
  EXPECT_NEAR(lo, (-0.8 - 0.6) / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(hi, (0.8 - 0.6) / std::sqrt(2.0), 1e-12);
}

TEST(BoundarySizing, FlatSquareHasNoDeviation) {
  const BoundaryModel m = square(8);
  const BoundarySizing sizing(m, std::vector<double>(m.triangles.size(), 0.1));
  EXPECT_NEAR(sizing.deviation_from_plane({0.5, 0.5, 0.05}, 0.3), 0.0, 1e-15);
  EXPECT_EQ(sizing.deviation_from_plane({0.5, 0.5, 5.0}, 0.3), 0.0);  // nothing in the ball
}

TEST(BoundarySizing, FoldDeviationGrowsWithTheBall) {
  // A 30-degree fold at x = 1/2; a ball of radius r at (1/2, 1/2, 0) holds both halves to r.
  const BoundaryModel m = square(16, 30.0);
  const BoundarySizing sizing(m, std::vector<double>(m.triangles.size(), 0.1));
  const double small = sizing.deviation_from_plane({0.5, 0.5, 0.0}, 0.1);
  const double large = sizing.deviation_from_plane({0.5, 0.5, 0.0}, 0.2);
  EXPECT_GT(small, 0.0);
  EXPECT_NEAR(large / small, 2.0, 0.05);  // a crease: the spread is linear in the radius
  // Were the mean normal the bisector (15 degrees from each half), the rim would lie r sin 15
  // below the crease on both halves: half spread r sin(15) / 2. The weights are the areas of
  // the triangles meeting the ball, larger on the tilted half, so the normal leans a little.
  EXPECT_NEAR(small, 0.1 * std::sin(15.0 * std::numbers::pi / 180.0) / 2.0, 0.1 * small);
  // No fold, no spread: the same ball on the flat square.
  const BoundaryModel flat = square(16);
  const BoundarySizing flat_sizing(flat, std::vector<double>(flat.triangles.size(), 0.1));
  EXPECT_NEAR(flat_sizing.deviation_from_plane({0.5, 0.5, 0.0}, 0.1), 0.0, 1e-15);
}

TEST(BoundarySizing, CylinderDeviationIsQuadraticAndThinPartsCancel) {
  // Radius 1, finely faceted: in a ball of radius r centred on the surface the half spread is
  // about r^2 / (4 * 1) (heights 0 .. r^2 / 2 along the normal).
  const BoundaryModel m = cylinder(1.0, 720);
  const BoundarySizing sizing(m, std::vector<double>(m.triangles.size(), 0.1));
  for (const double r : {0.1, 0.2}) EXPECT_NEAR(sizing.deviation_from_plane({1, 0, 0}, r), r * r / 4.0, 0.02 * r * r);
  // A ball holding both sides: the normals cancel, so it is no plane at all.
  EXPECT_TRUE(std::isinf(sizing.deviation_from_plane({0, 0, 0}, 1.5)));
}

TEST(BoundarySizing, FinestAndRequiredEdgesPerTriangle) {
  BoundaryModel m = square(4);
  std::vector<double> finest(m.triangles.size(), 0.2);
  finest[0] = 0.05;  // the triangle at the corner (0, 0)
  BoundarySizing sizing(m, finest, SizingParams{});
  // Near the corner some triangle allows (and, without a tolerance, requires) 0.05.
  EXPECT_TRUE(sizing.finer_within({0.05, 0.02, 0.0}, 0.1, 0.1));
  EXPECT_TRUE(sizing.required_within({0.05, 0.02, 0.0}, 0.1, 0.1));
  // Far from it only 0.2.
  EXPECT_FALSE(sizing.finer_within({0.9, 0.9, 0.0}, 0.1, 0.1));
  EXPECT_TRUE(sizing.finer_within({0.9, 0.9, 0.0}, 0.1, 0.3));
  EXPECT_FALSE(sizing.finer_within({0.9, 0.9, 3.0}, 0.1, 0.3));  // out of reach
  // With a tolerance nothing is required until require() says so, never below the finest.
  SizingParams with_tolerance;
  with_tolerance.tolerance = 0.01;
  BoundarySizing budget(m, finest, with_tolerance);
  EXPECT_FALSE(budget.required_within({0.9, 0.9, 0.0}, 0.1, 1e9));
  const std::vector<Vec3> points{{0.9, 0.9, 0.0}};
  const std::vector<double> radii{0.05};
  const std::vector<double> edges{0.01};
  EXPECT_GT(budget.require(points, radii, edges), 0);
  EXPECT_TRUE(budget.required_within({0.9, 0.9, 0.0}, 0.1, 0.25));
  EXPECT_FALSE(budget.required_within({0.9, 0.9, 0.0}, 0.1, 0.2));  // clamped to the finest 0.2
  EXPECT_FALSE(budget.required_within({0.1, 0.1, 0.0}, 0.05, 0.25));  // elsewhere still free
  EXPECT_EQ(budget.require(points, radii, edges), 0);  // nothing left to lower there
}

TEST(BoundarySizing, ToleranceSplitsCurvedNotFlat) {
  SizingParams params;
  params.tolerance = 0.001;
  const BoundaryModel flat = square(8);
  const BoundarySizing flat_sizing(flat, std::vector<double>(flat.triangles.size(), 0.01), params);
  EXPECT_FALSE(flat_sizing.wants_split({0.5, 0.5, 0.01}, 0.1));
  const BoundaryModel round = cylinder(1.0, 720);
  const BoundarySizing round_sizing(round, std::vector<double>(round.triangles.size(), 0.01), params);
  // Ball radius 2 x 0.1: half spread ~ 0.01 > 1.5 x 0.001, so split; at 0.02 it is ~4e-4: keep.
  EXPECT_TRUE(round_sizing.wants_split({1.0, 0.0, 0.0}, 0.1));
  EXPECT_FALSE(round_sizing.wants_split({1.0, 0.0, 0.0}, 0.02));
}

TEST(BoundarySizing, RejectsBadSizes) {
  const BoundaryModel m = square(2);
  EXPECT_THROW(BoundarySizing(m, std::vector<double>(3, 0.1)), InvalidInput);
  EXPECT_THROW(BoundarySizing(m, std::vector<double>(m.triangles.size(), 0.0)), InvalidInput);
  SizingParams bad;
  bad.tolerance = -1.0;
  EXPECT_THROW(BoundarySizing(m, std::vector<double>(m.triangles.size(), 0.1), bad), InvalidInput);
}

}  // namespace
}  // namespace tetpress
