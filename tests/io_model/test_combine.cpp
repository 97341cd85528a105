// Unit tests of combine_closed_surfaces (nesting by winding number, orientation, region
// pairs) and of the input rule read_boundary_model on surface files.
#include <gtest/gtest.h>

#include <string>

#include "io_model/io_model_test_util.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/io.hpp"

namespace tetpress {
namespace {

// Axis-aligned cube, 12 outward triangles (or inward when `inside_out`).
SurfaceMesh cube(const Vec3& center, double half, bool inside_out = false) {
  SurfaceMesh s;
  for (int i = 0; i < 8; ++i) {
    s.vertices.push_back(center +
                         half * Vec3{(i & 1) ? 1.0 : -1.0, (i & 2) ? 1.0 : -1.0, (i & 4) ? 1.0 : -1.0});
  }
  // Outward quads (vertex bit 0 = x, 1 = y, 2 = z).
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    s.triangles.push_back({q[0], q[1], q[2]});
    s.triangles.push_back({q[0], q[2], q[3]});
  }
  if (inside_out) {
    for (Triangle& t : s.triangles) std::swap(t[1], t[2]);
  }
  return s;
}

double volume_of(const SurfaceMesh& s) {
  double six = 0.0;
  for (const Triangle& t : s.triangles) {
    six += signed_volume6(Vec3{}, s.vertices[static_cast<std::size_t>(t[0])],
                          s.vertices[static_cast<std::size_t>(t[1])],
                          s.vertices[static_cast<std::size_t>(t[2])]);
  }
  return six / 6.0;
}

std::vector<RegionPair> patch_pairs(const BoundaryModel& m) {
  std::vector<RegionPair> pairs;
  for (const Patch& p : m.patches) pairs.push_back(p.regions);
  return pairs;
}

TEST(CombineSurfaces, TestCubeIsOutward) {
  EXPECT_NEAR(volume_of(cube({1, 2, 3}, 0.5)), 1.0, 1e-12);
}

TEST(CombineSurfaces, NestedCubes) {
  const BoundaryModel m =
      combine_closed_surfaces({cube({0, 0, 0}, 2.0), cube({0.3, 0.1, 0}, 0.5)}, {"outer", "inner"});
  EXPECT_EQ(patch_pairs(m), (std::vector<RegionPair>{{1, 0}, {2, 1}}));
  ASSERT_EQ(m.triangles.size(), 24u);
  EXPECT_EQ(m.vertices.size(), 16u);
  for (std::size_t t = 0; t < 24; ++t) {
    EXPECT_EQ(m.triangle_regions[t], (t < 12 ? RegionPair{1, 0} : RegionPair{2, 1}));
    EXPECT_EQ(m.triangle_patch[t], t < 12 ? 0 : 1);
  }
  const std::map<int32_t, std::string> names{{0, "exterior"}, {1, "outer"}, {2, "inner"}};
  EXPECT_EQ(m.region_names, names);
  const auto facts = test::region_facts(m);
  EXPECT_NEAR(facts.at(1).volume, 64.0 - 1.0, 1e-9);
  EXPECT_NEAR(facts.at(2).volume, 1.0, 1e-12);
  EXPECT_NEAR(facts.at(0).volume, -64.0, 1e-9);
}

TEST(CombineSurfaces, NestedCubesInnerFirst) {
  const BoundaryModel m = combine_closed_surfaces({cube({0, 0, 0}, 0.5), cube({0, 0, 0}, 2.0)}, {"a", "b"});
  EXPECT_EQ(patch_pairs(m), (std::vector<RegionPair>{{1, 2}, {2, 0}}));
}

TEST(CombineSurfaces, ThreeLevelsAndASibling) {
  // 0 outermost; 1 inside 0; 2 inside 1 (innermost parent wins); 3 inside 0 beside 1.
  const BoundaryModel m = combine_closed_surfaces(
      {cube({0, 0, 0}, 10.0), cube({-4, 0, 0}, 4.0), cube({-4, 0, 0}, 1.0), cube({5, 0, 0}, 2.0)}, {});
  EXPECT_EQ(patch_pairs(m), (std::vector<RegionPair>{{1, 0}, {2, 1}, {3, 2}, {4, 1}}));
  EXPECT_EQ(m.region_names.at(3), "region 3");
}

TEST(CombineSurfaces, DisjointCubes) {
  const BoundaryModel m =
      combine_closed_surfaces({cube({0, 0, 0}, 1.0), cube({5, 0, 0}, 1.0)}, {"left", "right"});
  EXPECT_EQ(patch_pairs(m), (std::vector<RegionPair>{{1, 0}, {2, 0}}));
}

TEST(CombineSurfaces, InsideOutCubeIsFlipped) {
  const SurfaceMesh input = cube({0, 0, 0}, 1.0, true);
  ASSERT_LT(volume_of(input), 0.0);
  const BoundaryModel m = combine_closed_surfaces({input}, {"box"});
  ASSERT_EQ(m.triangles.size(), 12u);
  for (std::size_t t = 0; t < 12; ++t) {
    EXPECT_EQ(m.triangles[t],
              (Triangle{input.triangles[t][0], input.triangles[t][2], input.triangles[t][1]}));
    EXPECT_EQ(m.triangle_regions[t], (RegionPair{1, 0}));
  }
  EXPECT_NEAR(test::region_facts(m).at(1).volume, 8.0, 1e-12);
}

TEST(CombineSurfaces, InsideOutInnerCube) {
  // An inside-out outer surface must still contain the inner one.
  const BoundaryModel m =
      combine_closed_surfaces({cube({0, 0, 0}, 2.0, true), cube({0, 0, 0}, 0.5, true)}, {"a", "b"});
  EXPECT_EQ(patch_pairs(m), (std::vector<RegionPair>{{1, 0}, {2, 1}}));
  const auto facts = test::region_facts(m);
  EXPECT_NEAR(facts.at(1).volume, 63.0, 1e-9);
  EXPECT_NEAR(facts.at(2).volume, 1.0, 1e-12);
}

TEST(CombineSurfaces, BadInput) {
  EXPECT_THROW(combine_closed_surfaces({}, {}), InvalidInput);
  EXPECT_THROW(combine_closed_surfaces({cube({0, 0, 0}, 1.0)}, {"a", "b"}), InvalidInput);
  SurfaceMesh broken = cube({0, 0, 0}, 1.0);
  broken.triangles[3][1] = 8;
  EXPECT_THROW(combine_closed_surfaces({broken}, {"a"}), InvalidInput);
  EXPECT_THROW(combine_closed_surfaces({SurfaceMesh{}}, {"a"}), InvalidInput);
}

std::string off_text(const SurfaceMesh& s) {
  std::string text =
      "OFF\n" + std::to_string(s.vertices.size()) + " " + std::to_string(s.triangles.size()) + " 0\n";
  for (const Vec3& p : s.vertices)
    text += std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
  for (const Triangle& t : s.triangles) {
    text += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + "\n";
  }
  return text;
}

TEST(InputRule, SurfaceFilesAreCombined) {
  const test::ScratchDir dir("rule");
  test::write_file(dir.file("shell.off"), off_text(cube({0, 0, 0}, 2.0)));
  test::write_file(dir.file("Core.OFF"), off_text(cube({0, 0, 0}, 0.5)));
  const BoundaryModel m = read_boundary_model({dir.file("shell.off"), dir.file("Core.OFF")});
  EXPECT_EQ(patch_pairs(m), (std::vector<RegionPair>{{1, 0}, {2, 1}}));
  EXPECT_EQ(m.region_names.at(1), "shell");
  EXPECT_EQ(m.region_names.at(2), "Core");
  EXPECT_EQ(m.source, dir.file("shell.off").string() + ", " + dir.file("Core.OFF").string());
}

TEST(InputRule, MixingIsRejected) {
  const test::ScratchDir dir("rule");
  test::write_file(dir.file("a.off"), off_text(cube({0, 0, 0}, 1.0)));
  EXPECT_THROW(read_boundary_model({}), InvalidInput);
  EXPECT_THROW(read_boundary_model({dir.file("m.msh"), dir.file("a.off")}), InvalidInput);
  EXPECT_THROW(read_boundary_model({dir.file("a.off"), dir.file("multi.json")}), InvalidInput);
  EXPECT_THROW(read_boundary_model({dir.file("a.msh"), dir.file("b.msh")}), InvalidInput);
}

}  // namespace
}  // namespace tetpress
