// The two forms of each shared multi-region model (<model>.msh and multi.json + patch OFFs)
// must give identical BoundaryModels, field by field (only the labels `source` and patch names differ).
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "tetpress/io.hpp"

namespace tetpress {
namespace {

const char* const kModels[] = {"cgal_complex", "saltdome", "nested_spheres", "boxes_sphere"};

std::filesystem::path folder_of(const std::string& model) {
  return std::filesystem::path(TETPRESS_DATA_DIR) / "multi" / model;
}

// Index of the first element where two arrays differ (or the shorter size), -1 when equal.
template <typename T>
int64_t first_difference(const std::vector<T>& a, const std::vector<T>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!(a[i] == b[i])) return static_cast<int64_t>(i);
  }
  return a.size() == b.size() ? -1 : static_cast<int64_t>(n);
}

std::vector<RegionPair> patch_regions(const BoundaryModel& m) {
  std::vector<RegionPair> pairs;
  for (const Patch& p : m.patches) pairs.push_back(p.regions);
  return pairs;
}

class FormsAgreeTest : public ::testing::TestWithParam<const char*> {};

TEST_P(FormsAgreeTest, MshAndManifestGiveTheSameModel) {
  const std::string model = GetParam();
  const BoundaryModel msh = read_msh_surfaces(folder_of(model) / (model + ".msh"));
  const BoundaryModel json = read_patch_manifest(folder_of(model) / "multi.json");
  EXPECT_EQ(msh.vertices.size(), json.vertices.size());
  EXPECT_EQ(first_difference(msh.vertices, json.vertices), -1) << "vertex coordinates or order";
  EXPECT_EQ(msh.triangles.size(), json.triangles.size());
  EXPECT_EQ(first_difference(msh.triangles, json.triangles), -1) << "triangles (indices, order)";
  EXPECT_EQ(first_difference(msh.triangle_regions, json.triangle_regions), -1) << "triangle_regions";
  EXPECT_EQ(first_difference(msh.triangle_patch, json.triangle_patch), -1) << "triangle_patch";
  EXPECT_EQ(first_difference(patch_regions(msh), patch_regions(json)), -1) << "patch region pairs";
  EXPECT_EQ(msh.region_names, json.region_names);
}

// Through the command-line input rule too (what `tetpress mesh` and `info` read).
TEST_P(FormsAgreeTest, InputRuleGivesTheSameModel) {
  const std::string model = GetParam();
  const BoundaryModel msh = read_boundary_model({folder_of(model) / (model + ".msh")});
  const BoundaryModel json = read_boundary_model({folder_of(model) / "multi.json"});
  EXPECT_TRUE(msh.vertices == json.vertices);
  EXPECT_TRUE(msh.triangles == json.triangles);
  EXPECT_TRUE(msh.triangle_regions == json.triangle_regions);
  EXPECT_TRUE(msh.triangle_patch == json.triangle_patch);
  EXPECT_TRUE(patch_regions(msh) == patch_regions(json));
  EXPECT_EQ(msh.region_names, json.region_names);
}

INSTANTIATE_TEST_SUITE_P(Multi, FormsAgreeTest, ::testing::ValuesIn(kModels),
                         [](const ::testing::TestParamInfo<const char*>& param_info) {
                           return std::string(param_info.param);
                         });

}  // namespace
}  // namespace tetpress
