// Regression tests of the surface readers on the shared models (counts of data/README.md), and
// round trips: spot.obj written as OFF, STL (ASCII, binary) and PLY (ascii, LE, BE) and read back.
#include <algorithm>
#include <string>

#include <gtest/gtest.h>

#include "surface_test_util.hpp"
#include "tetpress/io.hpp"

namespace tetpress {
namespace {

struct ModelFacts {
  const char* file;
  std::size_t vertices;
  std::size_t triangles;
};

class SharedModel : public ::testing::TestWithParam<ModelFacts> {};

TEST_P(SharedModel, LoadsWithTheCountsOfTheDataReadme) {
  const ModelFacts facts = GetParam();
  const SurfaceMesh mesh = read_surface(std::filesystem::path(TETPRESS_DATA_DIR) / "single" / facts.file);
  EXPECT_EQ(mesh.vertices.size(), facts.vertices);
  EXPECT_EQ(mesh.triangles.size(), facts.triangles);
  std::vector<bool> used(mesh.vertices.size(), false);
  for (const Triangle& t : mesh.triangles) {
    for (const int32_t i : t) {
      ASSERT_GE(i, 0);
      ASSERT_LT(static_cast<std::size_t>(i), mesh.vertices.size());
      used[static_cast<std::size_t>(i)] = true;
    }
  }
  EXPECT_EQ(std::count(used.begin(), used.end(), false), 0) << "unreferenced vertices (README: none)";
}

INSTANTIATE_TEST_SUITE_P(
    Single, SharedModel,
    ::testing::Values(ModelFacts{"cheburashka.obj", 6669, 13334}, ModelFacts{"cow.obj", 2903, 5804},
                      ModelFacts{"fandisk.obj", 6475, 12946}, ModelFacts{"homer.obj", 6002, 12000},
                      ModelFacts{"rocker-arm.obj", 10044, 20088}, ModelFacts{"spot.obj", 2930, 5856}),
    [](const auto& param_info) {
      std::string name = param_info.param.file;
      name = name.substr(0, name.find('.'));
      std::erase(name, '-');
      return name;
    });

SurfaceMesh spot() {
  return read_obj(std::filesystem::path(TETPRESS_DATA_DIR) / "single" / "spot.obj");
}

TEST(SpotModel, BoundingBoxOfTheDataReadme) {
  const SurfaceMesh mesh = spot();
  Box3 box;
  for (const Vec3& v : mesh.vertices) box.extend(v);
  EXPECT_NEAR(box.min.x, -0.471552, 1e-6);
  EXPECT_NEAR(box.min.y, -0.736784, 1e-6);
  EXPECT_NEAR(box.min.z, -0.668909, 1e-6);
  EXPECT_NEAR(box.max.x, 0.471552, 1e-6);
  EXPECT_NEAR(box.max.y, 0.953646, 1e-6);
  EXPECT_NEAR(box.max.z, 1.049, 1e-6);
}

TEST(RoundTrip, OffIsIdentical) {
  const SurfaceMesh original = spot();
  test::expect_mesh(read_off(test::write_file("spot.off", test::write_off_text(original))), original);
}

TEST(RoundTrip, PlyAsciiIsIdentical) {
  const SurfaceMesh original = spot();
  test::expect_mesh(read_ply(test::write_file("spot_ascii.ply", test::write_ply_ascii(original))), original);
}

TEST(RoundTrip, PlyBinaryIsIdentical) {
  const SurfaceMesh original = spot();
  for (const bool big : {false, true}) {
    SCOPED_TRACE(big ? "big endian" : "little endian");
    const std::string suffix = big ? "be" : "le";
    test::expect_mesh(read_ply(test::write_file("spot_f64_" + suffix + ".ply",
                                                test::write_ply_binary(original, big, true, false))),
                      original);
    test::expect_mesh(read_ply(test::write_file("spot_f32_" + suffix + ".ply",
                                                test::write_ply_binary(original, big, false, true))),
                      test::rounded_to_float(original));
  }
}

// STL stores corners, not shared vertices: after welding the vertex numbering is the order of
// first appearance, so compare corner positions, and the count (spot has no duplicate positions).
TEST(RoundTrip, StlAsciiWeldsBackToTheSameSurface) {
  const SurfaceMesh original = spot();
  const SurfaceMesh mesh = read_stl(test::write_file("spot_ascii.stl", test::write_stl_ascii(original)));
  EXPECT_EQ(mesh.vertices.size(), original.vertices.size());
  ASSERT_EQ(mesh.triangles.size(), original.triangles.size());
  EXPECT_EQ(test::corners(mesh), test::corners(original));
}

TEST(RoundTrip, StlBinaryWeldsBackToTheSameSurface) {
  const SurfaceMesh original = spot();
  const SurfaceMesh mesh =
      read_stl(test::write_file("spot_binary.stl", test::write_stl_binary(original, "solid spot")));
  EXPECT_EQ(mesh.vertices.size(), original.vertices.size());
  ASSERT_EQ(mesh.triangles.size(), original.triangles.size());
  EXPECT_EQ(test::corners(mesh), test::corners(test::rounded_to_float(original)));
  // Connected like the original: the same triangles up to a renumbering of the vertices.
  std::vector<int32_t> renumber(original.vertices.size(), -1);
  for (std::size_t t = 0; t < original.triangles.size(); ++t) {
    for (std::size_t k = 0; k < 3; ++k) {
      int32_t& slot = renumber[static_cast<std::size_t>(original.triangles[t][k])];
      if (slot < 0) slot = mesh.triangles[t][k];
      ASSERT_EQ(slot, mesh.triangles[t][k]) << "triangle " << t;
    }
  }
}

}  // namespace
}  // namespace tetpress
