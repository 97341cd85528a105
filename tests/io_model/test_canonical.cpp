// Unit tests of the canonical form of boundary models (canonicalize_boundary_model,
// canonical_coordinate): rounding, welding, orders, orientation kept, bad indices.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "tetpress/errors.hpp"
#include "tetpress/io.hpp"

namespace tetpress {
namespace {

TEST(CanonicalCoordinate, RoundsTo16SignificantDigits) {
  // A coordinate of saltdome/patch-001-r0-r2.off (17 digits) and the same node in
  // saltdome.msh (16 digits): different doubles, the same after rounding.
  EXPECT_NE(0.40000023272166363, 0.4000002327216636);
  EXPECT_EQ(canonical_coordinate(0.40000023272166363), 0.4000002327216636);
  EXPECT_EQ(canonical_coordinate(0.4000002327216636), 0.4000002327216636);
  // One ulp above 1 rounds to 1; a value written with 16 digits or fewer is unchanged.
  EXPECT_EQ(canonical_coordinate(std::nextafter(1.0, 2.0)), 1.0);
  EXPECT_EQ(canonical_coordinate(1.302101963722341), 1.302101963722341);
  EXPECT_EQ(canonical_coordinate(0.1), 0.1);
  EXPECT_EQ(canonical_coordinate(-2.5e-300), -2.5e-300);
  EXPECT_EQ(canonical_coordinate(100.02654917503882), 100.0265491750388);
}

TEST(CanonicalCoordinate, SignedZeroAndNonFinite) {
  EXPECT_FALSE(std::signbit(canonical_coordinate(-0.0)));
  EXPECT_EQ(canonical_coordinate(std::numeric_limits<double>::infinity()),
            std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(canonical_coordinate(std::numeric_limits<double>::quiet_NaN())));
}

const Vec3 kA{0, 0, 0};
const Vec3 kB{1, 0, 0};
const Vec3 kC{0, 1, 0};
const Vec3 kD{0, 0, 1};

// Patch "p": triangle B C D, pair [1, 0]; patch "q": triangles A C B and A B D, pair [0, 1].
// Listed with an unused vertex, A once as (-0, 0, 0) and B once one ulp off.
BoundaryModel first_listing() {
  BoundaryModel m;
  m.vertices = {kB, Vec3{5, 5, 5}, kC, kD, kA, Vec3{-0.0, 0, 0}, Vec3{std::nextafter(1.0, 2.0), 0, 0}};
  m.triangles = {{0, 2, 3}, {5, 2, 0}, {4, 6, 3}};
  m.triangle_regions = {{1, 0}, {0, 1}, {0, 1}};
  m.triangle_patch = {0, 1, 1};
  m.patches = {Patch{"p", {1, 0}}, Patch{"q", {0, 1}}};
  m.region_names = {{0, "exterior"}, {1, "one"}};
  return m;
}

// The same model: other vertex order, triangles rotated and listed in another order,
// patches the other way round.
BoundaryModel second_listing() {
  BoundaryModel m;
  m.vertices = {kD, kC, kB, kA};
  m.triangles = {{2, 0, 3}, {1, 2, 3}, {1, 0, 2}};  // B D A, C B A (q); C D B (p)
  m.triangle_regions = {{0, 1}, {0, 1}, {1, 0}};
  m.triangle_patch = {0, 0, 1};
  m.patches = {Patch{"q", {0, 1}}, Patch{"p", {1, 0}}};
  m.region_names = {{0, "exterior"}, {1, "one"}};
  return m;
}

void expect_same(const BoundaryModel& a, const BoundaryModel& b) {
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.triangle_regions, b.triangle_regions);
  EXPECT_EQ(a.triangle_patch, b.triangle_patch);
  ASSERT_EQ(a.patches.size(), b.patches.size());
  for (std::size_t p = 0; p < a.patches.size(); ++p) {
    EXPECT_EQ(a.patches[p].name, b.patches[p].name);
    EXPECT_EQ(a.patches[p].regions, b.patches[p].regions);
  }
  EXPECT_EQ(a.region_names, b.region_names);
}

TEST(Canonicalize, HandCheckedOrder) {
  BoundaryModel m = first_listing();
  canonicalize_boundary_model(m);
  // Position order A < D < C < B. Triangles as smallest rotations: A C B, A B D (patch q),
  // D B C (patch p); q's smallest triangle comes first; vertices by first use: A C B D.
  const std::vector<Vec3> vertices{kA, kC, kB, kD};
  EXPECT_EQ(m.vertices, vertices);
  EXPECT_FALSE(std::signbit(m.vertices[0].x));
  const std::vector<Triangle> triangles{{0, 1, 2}, {0, 2, 3}, {3, 2, 1}};
  EXPECT_EQ(m.triangles, triangles);
  EXPECT_EQ(m.triangle_regions, (std::vector<RegionPair>{{0, 1}, {0, 1}, {1, 0}}));
  EXPECT_EQ(m.triangle_patch, (std::vector<int32_t>{0, 0, 1}));
  ASSERT_EQ(m.patches.size(), 2u);
  EXPECT_EQ(m.patches[0].name, "q");
  EXPECT_EQ(m.patches[1].name, "p");
  EXPECT_EQ(m.patches[1].regions, (RegionPair{1, 0}));
}

TEST(Canonicalize, ListingDoesNotMatter) {
  BoundaryModel a = first_listing();
  BoundaryModel b = second_listing();
  canonicalize_boundary_model(a);
  canonicalize_boundary_model(b);
  expect_same(a, b);
}

TEST(Canonicalize, OrientationIsKept) {
  BoundaryModel a = first_listing();
  BoundaryModel flipped = first_listing();
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);  // C B D instead of B C D
  canonicalize_boundary_model(a);
  canonicalize_boundary_model(flipped);
  EXPECT_EQ(a.vertices, flipped.vertices);
  EXPECT_NE(a.triangles, flipped.triangles);
  EXPECT_EQ(flipped.triangles[2], (Triangle{3, 1, 2}));  // D C B
}

TEST(Canonicalize, Idempotent) {
  BoundaryModel once = first_listing();
  canonicalize_boundary_model(once);
  BoundaryModel twice = once;
  canonicalize_boundary_model(twice);
  expect_same(once, twice);
  const auto msh = std::filesystem::path(TETPRESS_DATA_DIR) / "multi" / "boxes_sphere" / "boxes_sphere.msh";
  const BoundaryModel read = read_msh_surfaces(msh);
  BoundaryModel again = read;
  canonicalize_boundary_model(again);
  expect_same(read, again);
}

TEST(Canonicalize, WithoutPatches) {
  BoundaryModel m = first_listing();
  m.triangle_patch.clear();
  m.patches.clear();
  canonicalize_boundary_model(m);
  // Sorted over all triangles by position ranks (A 0, D 1, C 2, B 3): A C B (0 2 3),
  // A B D (0 3 1), D B C (1 3 2); vertices by first use A C B D.
  EXPECT_EQ(m.vertices, (std::vector<Vec3>{kA, kC, kB, kD}));
  EXPECT_EQ(m.triangles, (std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}, {3, 2, 1}}));
  EXPECT_EQ(m.triangle_regions, (std::vector<RegionPair>{{0, 1}, {0, 1}, {1, 0}}));
  EXPECT_TRUE(m.triangle_patch.empty());
}

TEST(Canonicalize, TrianglesGroupedByPatch) {
  // A B D moved to patch p: q = {A C B, D B C} comes first (its A C B is the smallest
  // triangle), so A B D is last although a global sort would put it second.
  BoundaryModel m = first_listing();
  m.triangle_patch = {1, 1, 0};
  m.triangle_regions = {{0, 1}, {0, 1}, {1, 0}};
  m.triangles[0] = {0, 3, 2};  // B D C: D B C's orientation flipped, to stay a [0, 1] triangle
  m.patches = {Patch{"p", {1, 0}}, Patch{"q", {0, 1}}};
  canonicalize_boundary_model(m);
  EXPECT_EQ(m.vertices, (std::vector<Vec3>{kA, kC, kB, kD}));
  EXPECT_EQ(m.triangles, (std::vector<Triangle>{{0, 1, 2}, {3, 1, 2}, {0, 2, 3}}));  // A C B, D C B, A B D
  EXPECT_EQ(m.triangle_patch, (std::vector<int32_t>{0, 0, 1}));
  EXPECT_EQ(m.patches[0].name, "q");
  EXPECT_EQ(m.triangle_regions, (std::vector<RegionPair>{{0, 1}, {0, 1}, {1, 0}}));
}

TEST(Canonicalize, EmptyPatchGoesLast) {
  BoundaryModel m = first_listing();
  m.patches.insert(m.patches.begin(), Patch{"empty", {2, 0}});
  for (int32_t& p : m.triangle_patch) ++p;
  canonicalize_boundary_model(m);
  ASSERT_EQ(m.patches.size(), 3u);
  EXPECT_EQ(m.patches[2].name, "empty");
  EXPECT_EQ(m.triangle_patch, (std::vector<int32_t>{0, 0, 1}));
}

TEST(Canonicalize, BadIndicesThrow) {
  BoundaryModel m = first_listing();
  m.triangles[1][2] = 7;
  EXPECT_THROW(canonicalize_boundary_model(m), InvalidInput);
  m = first_listing();
  m.triangle_patch[0] = 2;
  EXPECT_THROW(canonicalize_boundary_model(m), InvalidInput);
  m = first_listing();
  m.triangle_patch.pop_back();
  EXPECT_THROW(canonicalize_boundary_model(m), InvalidInput);
  m = first_listing();
  m.triangle_regions.pop_back();
  EXPECT_THROW(canonicalize_boundary_model(m), InvalidInput);
}

}  // namespace
}  // namespace tetpress
