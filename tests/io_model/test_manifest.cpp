// Unit tests of the patch-complex manifest reader on tiny hand-written manifests and OFF
// patches: orientation convention, vertex merging across patches, bad manifests.
#include <gtest/gtest.h>

#include <string>

#include "io_model/io_model_test_util.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/io.hpp"

namespace tetpress {
namespace {

using test::ScratchDir;

// Two tetrahedra sharing the face (0,0,0) (1,0,0) (0,1,0): "upper" (apex z = 1, region 1)
// and "lower" (apex z = -1, region 2). The lower patch is written inward ([0, 2]) and with
// its vertices in another order, in a subfolder.
void write_two_tets(const ScratchDir& dir) {
  test::write_file(dir.file("up.off"), "OFF\n4 3 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 3\n3 1 2 3\n3 2 0 3\n");
  test::write_file(dir.file("shared.off"), "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  std::filesystem::create_directories(dir.file("sub"));
  test::write_file(dir.file("sub/low.off"),
                   "OFF\n4 3 0\n0 0 -1\n0 0 0\n1 0 0\n0 1 0\n3 1 2 0\n3 3 1 0\n3 2 3 0\n");
}

const std::string kTwoTets = R"({"regions": {"1": "upper", "2": "lower"},
 "patches": [{"file": "up.off", "regions": [1, 0]},
             {"file": "shared.off", "regions": [2, 1]},
             {"file": "sub/low.off", "regions": [0, 2]}]})";

BoundaryModel read_manifest_text(const ScratchDir& dir, const std::string& json) {
  const auto path = dir.file("multi.json");
  test::write_file(path, json);
  return read_patch_manifest(path);
}

void expect_invalid(const ScratchDir& dir, const std::string& json, const std::string& needle) {
  const auto path = dir.file("multi.json");
  test::write_file(path, json);
  try {
    read_patch_manifest(path);
    ADD_FAILURE() << "no exception, expected InvalidInput containing '" << needle << "'";
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(needle), std::string::npos) << what;
    EXPECT_EQ(what.rfind(path.string() + ": ", 0), 0u) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(Manifest, TwoTetrahedra) {
  const ScratchDir dir("manifest");
  write_two_tets(dir);
  const BoundaryModel m = read_manifest_text(dir, kTwoTets);
  EXPECT_EQ(m.vertices.size(), 5u);  // shared vertices merged
  ASSERT_EQ(m.triangles.size(), 7u);
  ASSERT_EQ(m.patches.size(), 3u);
  EXPECT_EQ(test::regions_of_patch(m, "up.off"), (RegionPair{1, 0}));
  EXPECT_EQ(test::regions_of_patch(m, "shared.off"), (RegionPair{2, 1}));
  EXPECT_EQ(test::regions_of_patch(m, "sub/low.off"), (RegionPair{0, 2}));
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    EXPECT_EQ(m.triangle_regions[t], m.patches[static_cast<std::size_t>(m.triangle_patch[t])].regions) << t;
  }
  const std::map<int32_t, std::string> names{{0, "exterior"}, {1, "upper"}, {2, "lower"}};
  EXPECT_EQ(m.region_names, names);
  // The shared face uses the same vertices as the patches around it: 5 vertices in all, and
  // its triangle as written (orientation kept).
  const int32_t shared = test::patch_named(m, "shared.off");
  ASSERT_GE(shared, 0);
  EXPECT_TRUE(test::has_triangle(m, shared, {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}}));
  EXPECT_TRUE(test::has_triangle(m, test::patch_named(m, "sub/low.off"),
                                 {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 0, -1}}));
  const auto facts = test::region_facts(m);
  EXPECT_NEAR(facts.at(1).volume, 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(facts.at(2).volume, 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(facts.at(0).volume, -1.0 / 3.0, 1e-15);
  EXPECT_EQ(facts.at(1).triangles, 4u);
  EXPECT_EQ(facts.at(2).triangles, 4u);
  EXPECT_EQ(facts.at(0).triangles, 6u);
}

TEST(Manifest, UnnamedRegionIsAccepted) {
  const ScratchDir dir("manifest");
  write_two_tets(dir);
  const BoundaryModel m = read_manifest_text(dir, R"({"regions": {"1": "upper"},
   "patches": [{"file": "up.off", "regions": [1, 0]}, {"file": "shared.off", "regions": [3, 1]},
               {"file": "sub/low.off", "regions": [0, 3]}]})");
  EXPECT_EQ(m.region_names.at(3), "region 3");
  EXPECT_EQ(m.region_names.size(), 3u);
}

TEST(ManifestBad, BadJson) {
  const ScratchDir dir("manifest");
  expect_invalid(dir, "{\"regions\": {\"1\": \"a\"},\n \"patches\": [", "bad JSON: ");
  expect_invalid(dir, "", "bad JSON: ");
  expect_invalid(dir, "[1, 2]", "not a JSON object");
}

TEST(ManifestBad, MissingPatchFile) {
  const ScratchDir dir("manifest");
  write_two_tets(dir);
  expect_invalid(dir, R"({"regions": {"1": "a"}, "patches": [{"file": "nothere.off", "regions": [1, 0]}]})",
                 "nothere.off not found");
}

TEST(ManifestBad, SameRegionBothSides) {
  const ScratchDir dir("manifest");
  write_two_tets(dir);
  expect_invalid(dir, R"({"regions": {"1": "a"}, "patches": [{"file": "up.off", "regions": [1, 1]}]})",
                 "region 1 on both sides");
}

TEST(ManifestBad, NegativeRegion) {
  const ScratchDir dir("manifest");
  write_two_tets(dir);
  expect_invalid(dir, R"({"regions": {"1": "a"}, "patches": [{"file": "up.off", "regions": [1, -2]}]})",
                 "negative region id -2");
  expect_invalid(dir, R"({"regions": {"-1": "a"}, "patches": [{"file": "up.off", "regions": [1, 0]}]})",
                 "region id '-1' is not a non-negative integer");
}

TEST(ManifestBad, MissingKeysAndWrongTypes) {
  const ScratchDir dir("manifest");
  write_two_tets(dir);
  expect_invalid(dir, R"({"patches": [{"file": "up.off", "regions": [1, 0]}]})", "missing key \"regions\"");
  expect_invalid(dir, R"({"regions": {"1": "a"}})", "missing key \"patches\"");
  expect_invalid(dir, R"({"regions": {"1": "a"}, "patches": []})", "no patches");
  expect_invalid(dir, R"({"regions": {"1": "a"}, "patches": {}})", "\"patches\" must be an array");
  expect_invalid(dir, R"({"regions": [1], "patches": []})", "\"regions\" must be an object");
  expect_invalid(dir, R"({"regions": {"1": 7}, "patches": []})", "name of region 1 is not a string");
  expect_invalid(dir, R"({"regions": {"1": "a"}, "patches": [{"regions": [1, 0]}]})",
                 "patch 0: missing string key \"file\"");
  expect_invalid(dir, R"({"regions": {"1": "a"}, "patches": [{"file": "up.off"}]})",
                 "patch 0: \"regions\" must be an array [a, b]");
  expect_invalid(dir, R"({"regions": {"1": "a"}, "patches": [{"file": "up.off", "regions": [1]}]})",
                 "must be an array [a, b]");
  expect_invalid(dir, R"({"regions": {"1": "a"}, "patches": [{"file": "up.off", "regions": ["1", 0]}]})",
                 "region ids must be integers");
  expect_invalid(dir, R"({"regions": {"1": "a"}, "patches": [3]})", "patch 0 is not an object");
}

TEST(ManifestBad, MissingManifest) {
  EXPECT_THROW(read_patch_manifest("/nonexistent/tetpress/multi.json"), IoError);
}

}  // namespace
}  // namespace tetpress
