// Unit tests of boundary_faces(): hull triangles of a Kuhn cube point out of the mesh,
// interface triangles of a 2-region grid point from the larger label into the smaller.
#include <gtest/gtest.h>

#include <map>

#include "tetpress/errors.hpp"
#include "tetpress/quality.hpp"
#include "writers/fixtures.hpp"

namespace tetpress {
namespace {

Vec3 centroid(const TetMesh& m, const std::array<int32_t, 3>& t) {
  return (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3.0;
}
Vec3 area_vector(const TetMesh& m, const std::array<int32_t, 3>& t) {
  return 0.5 * triangle_area_vector(m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]);
}

TEST(BoundaryFaces, CubeOfSixKuhnTets) {
  const TetMesh cube = test::kuhn_grid(1);
  const auto patches = boundary_faces(cube);
  ASSERT_EQ(patches.size(), 1u);
  EXPECT_EQ(patches[0].a, 1);
  EXPECT_EQ(patches[0].b, 0);
  ASSERT_EQ(patches[0].triangles.size(), 12u);
  const Vec3 center{0.5, 0.5, 0.5};
  Vec3 sum{};
  std::map<std::pair<int, int>, int> per_side;  // (axis, side) -> triangles
  for (std::size_t i = 0; i < 12; ++i) {
    const auto& tri = patches[0].triangles[i];
    const Vec3 n = area_vector(cube, tri);
    EXPECT_NEAR(norm(n), 0.5, 1e-15);
    const Vec3 c = centroid(cube, tri);
    EXPECT_GT(dot(n, c - center), 0.0) << "triangle " << i << " points into the cube";
    // Axis-aligned outward normal on the side the triangle lies on.
    int axis = 0;
    for (int k = 1; k < 3; ++k) {
      if (std::abs(n[k]) > std::abs(n[axis])) axis = k;
    }
    EXPECT_NEAR(std::abs(n[axis]), 0.5, 1e-15);
    const int side = n[axis] > 0 ? 1 : 0;
    for (const int32_t v : tri) EXPECT_EQ(cube.vertices[v][axis], double(side));
    ++per_side[{axis, side}];
    sum += n;
    // The triangle is a face of its tet, whose fourth vertex lies behind it.
    const Tet& t = cube.tets[patches[0].tets[i]];
    int shared = 0;
    for (const int32_t v : tri) shared += (v == t[0]) + (v == t[1]) + (v == t[2]) + (v == t[3]);
    EXPECT_EQ(shared, 3);
  }
  EXPECT_NEAR(norm(sum), 0.0, 1e-15);  // closed surface
  EXPECT_EQ(per_side.size(), 6u);
  for (const auto& [key, count] : per_side) EXPECT_EQ(count, 2);
}

TEST(BoundaryFaces, TwoRegionsSharingFaces) {
  const TetMesh m = test::kuhn_grid(2);  // region 1: x < 1, region 2: x > 1
  ASSERT_EQ(m.tets.size(), 48u);
  const auto patches = boundary_faces(m);
  ASSERT_EQ(patches.size(), 3u);
  // Sorted by (b, a): (1,0), (2,0), (2,1).
  EXPECT_EQ(patches[0].a, 1);
  EXPECT_EQ(patches[0].b, 0);
  EXPECT_EQ(patches[1].a, 2);
  EXPECT_EQ(patches[1].b, 0);
  EXPECT_EQ(patches[2].a, 2);
  EXPECT_EQ(patches[2].b, 1);
  EXPECT_EQ(patches[0].triangles.size(), 24u);
  EXPECT_EQ(patches[1].triangles.size(), 24u);
  ASSERT_EQ(patches[2].triangles.size(), 8u);
  const Vec3 center{1, 1, 1};
  for (int p = 0; p < 2; ++p) {
    Vec3 sum{};
    for (std::size_t i = 0; i < patches[p].triangles.size(); ++i) {
      const auto& tri = patches[p].triangles[i];
      EXPECT_GT(dot(area_vector(m, tri), centroid(m, tri) - center), 0.0);
      EXPECT_EQ(m.tet_region[patches[p].tets[i]], patches[p].a);
      sum += area_vector(m, tri);
    }
    // The hull part of region 1 misses its +x side (area 4), region 2's its -x side.
    EXPECT_NEAR(sum.x, p == 0 ? -4.0 : 4.0, 1e-12);
    EXPECT_NEAR(sum.y, 0.0, 1e-12);
    EXPECT_NEAR(sum.z, 0.0, 1e-12);
  }
  Vec3 sum{};
  for (std::size_t i = 0; i < 8; ++i) {
    const auto& tri = patches[2].triangles[i];
    for (const int32_t v : tri) EXPECT_EQ(m.vertices[v].x, 1.0);
    const Vec3 n = area_vector(m, tri);
    EXPECT_NEAR(n.x, -0.5, 1e-15);  // from region 2 (x > 1) into region 1
    EXPECT_EQ(m.tet_region[patches[2].tets[i]], 2);
    sum += n;
  }
  EXPECT_NEAR(sum.x, -4.0, 1e-12);
  // Deterministic order: by owning tet index.
  for (const auto& p : patches) {
    for (std::size_t i = 1; i < p.tets.size(); ++i) EXPECT_LE(p.tets[i - 1], p.tets[i]);
  }
}

TEST(BoundaryFaces, ThreeTetsOnOneFaceIsRejected) {
  TetMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}, {0.2, 0.2, 2}};
  m.tets = {{0, 1, 2, 3}, {0, 2, 1, 4}, {0, 1, 2, 5}};
  m.tet_region = {1, 1, 1};
  EXPECT_THROW(boundary_faces(m), InvalidInput);
}

}  // namespace
}  // namespace tetpress
