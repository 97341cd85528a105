// Regression tests on the shared multi-region models: both forms (.msh and multi.json) give
// the region facts of ../shared/data/README.md and the same triangles; binary MSH = ASCII.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "io_model/io_model_test_util.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/io.hpp"

namespace tetpress {
namespace {

struct RegionRow {
  int32_t id;
  const char* name;
  std::size_t triangles;
  double volume;
};

struct SharedModel {
  const char* folder;
  std::size_t triangles;
  std::size_t patches;
  std::vector<RegionRow> regions;
};

// The tables of ../shared/data/README.md ("boundary triangles", "enclosed volume").
const std::vector<SharedModel>& shared_models() {
  static const std::vector<SharedModel> models = {
      {"cgal_complex",
       3310,
       6,
       {{0, "exterior", 2676, -999969.0},
        {1, "subdomain_1", 1862, 575465.0},
        {2, "subdomain_2", 1040, 212291.0},
        {3, "subdomain_3", 1042, 212213.0}}},
      {"saltdome",
       23366,
       27,
       {{0, "exterior", 8400, -400.0},
        {1, "salt", 7382, 22.8475},
        {2, "layer1", 7060, 80.7256},
        {3, "layer2", 8068, 97.9725},
        {4, "layer3", 8460, 86.3512},
        {5, "layer4", 7362, 112.103}}},
      {"nested_spheres",
       3988,
       3,
       {{0, "exterior", 2274, -4.16826},
        {1, "core", 704, 0.176733},
        {2, "middle_shell", 1714, 0.960831},
        {3, "outer_shell", 3284, 3.0307}}},
      {"boxes_sphere",
       6574,
       14,
       {{0, "exterior", 5440, -2.0},
        {1, "box_a", 3496, 0.944327},
        {2, "box_b", 3490, 0.944344},
        {3, "sphere", 722, 0.111329}}},
  };
  return models;
}

std::filesystem::path folder_of(const SharedModel& m) {
  return std::filesystem::path(TETPRESS_DATA_DIR) / "multi" / m.folder;
}

void check_facts(const SharedModel& expected, const BoundaryModel& model) {
  EXPECT_EQ(model.triangles.size(), expected.triangles);
  EXPECT_EQ(model.patches.size(), expected.patches);
  ASSERT_EQ(model.triangle_regions.size(), model.triangles.size());
  ASSERT_EQ(model.triangle_patch.size(), model.triangles.size());
  std::map<int32_t, std::string> names;
  for (const RegionRow& r : expected.regions) names[r.id] = r.name;
  EXPECT_EQ(model.region_names, names);
  const auto facts = test::region_facts(model);
  ASSERT_EQ(facts.size(), expected.regions.size());
  for (const RegionRow& r : expected.regions) {
    SCOPED_TRACE(r.name);
    ASSERT_TRUE(facts.contains(r.id));
    EXPECT_EQ(facts.at(r.id).triangles, r.triangles);
    EXPECT_NEAR(facts.at(r.id).volume, r.volume, 1e-3 * std::abs(r.volume));
  }
  for (std::size_t t = 0; t < model.triangles.size(); ++t) {
    ASSERT_EQ(model.triangle_regions[t],
              model.patches[static_cast<std::size_t>(model.triangle_patch[t])].regions);
  }
}

// Index of each vertex of `from` in `to` (positions equal to 1e-9 of the bbox diagonal;
// the MSH files hold 16 significant digits, the OFF files 17), -1 where none.
std::vector<int32_t> match_vertices(const BoundaryModel& from, const BoundaryModel& to) {
  const double tolerance = 1e-9 * bounding_box(to).diagonal();
  const double cell = 1e3 * tolerance;
  auto cell_of = [&](const Vec3& p) {
    return std::array<int64_t, 3>{static_cast<int64_t>(std::floor(p.x / cell)),
                                  static_cast<int64_t>(std::floor(p.y / cell)),
                                  static_cast<int64_t>(std::floor(p.z / cell))};
  };
  std::map<std::array<int64_t, 3>, std::vector<int32_t>> grid;
  for (std::size_t v = 0; v < to.vertices.size(); ++v)
    grid[cell_of(to.vertices[v])].push_back(static_cast<int32_t>(v));
  std::vector<int32_t> match(from.vertices.size(), -1);
  for (std::size_t v = 0; v < from.vertices.size(); ++v) {
    const Vec3& p = from.vertices[v];
    const auto c = cell_of(p);
    double best = tolerance;
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        for (int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == grid.end()) continue;
          for (const int32_t w : it->second) {
            const double d = norm(to.vertices[static_cast<std::size_t>(w)] - p);
            if (d <= best) {
              best = d;
              match[v] = w;
            }
          }
        }
      }
    }
  }
  return match;
}

using TriangleKey = std::tuple<int32_t, int32_t, int32_t, int32_t, int32_t>;

// Triangles as (vertex indices rotated to start at the smallest, from, to), sorted.
std::vector<TriangleKey> triangle_keys(const BoundaryModel& m, const std::vector<int32_t>& vertex_map) {
  std::vector<TriangleKey> keys;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    std::array<int32_t, 3> v{};
    for (std::size_t k = 0; k < 3; ++k) {
      const int32_t i = m.triangles[t][k];
      v[k] = vertex_map.empty() ? i : vertex_map[static_cast<std::size_t>(i)];
    }
    std::rotate(v.begin(), std::min_element(v.begin(), v.end()), v.end());
    keys.emplace_back(v[0], v[1], v[2], m.triangle_regions[t].from, m.triangle_regions[t].to);
  }
  std::sort(keys.begin(), keys.end());
  return keys;
}

class SharedModelTest : public ::testing::TestWithParam<std::size_t> {
 protected:
  const SharedModel& expected() const { return shared_models()[GetParam()]; }
};

TEST_P(SharedModelTest, MshMatchesReadme) {
  const auto path = folder_of(expected()) / (std::string(expected().folder) + ".msh");
  const BoundaryModel model = read_msh_surfaces(path);
  check_facts(expected(), model);
  EXPECT_EQ(model.source, path.string());
  // One patch per Gmsh surface entity 1..N (in the canonical order, not by tag).
  std::set<std::string> names;
  std::set<std::string> expected_names;
  for (const Patch& p : model.patches) names.insert(p.name);
  for (std::size_t s = 1; s <= expected().patches; ++s) expected_names.insert("surface " + std::to_string(s));
  EXPECT_EQ(names, expected_names);
}

TEST_P(SharedModelTest, ManifestMatchesReadme) {
  const auto path = folder_of(expected()) / "multi.json";
  const BoundaryModel model = read_patch_manifest(path);
  check_facts(expected(), model);
  EXPECT_EQ(model.source, path.string());
}

TEST_P(SharedModelTest, BothFormsGiveTheSameTriangles) {
  const BoundaryModel msh =
      read_msh_surfaces(folder_of(expected()) / (std::string(expected().folder) + ".msh"));
  const BoundaryModel json = read_patch_manifest(folder_of(expected()) / "multi.json");
  // The manifest's merged vertices are exactly the MSH's nodes: a one-to-one match.
  ASSERT_EQ(msh.vertices.size(), json.vertices.size());
  const std::vector<int32_t> match = match_vertices(msh, json);
  std::vector<bool> used(json.vertices.size(), false);
  for (const int32_t w : match) {
    ASSERT_GE(w, 0);
    ASSERT_FALSE(used[static_cast<std::size_t>(w)]);
    used[static_cast<std::size_t>(w)] = true;
  }
  EXPECT_EQ(triangle_keys(msh, match), triangle_keys(json, {}));
  std::vector<std::pair<int32_t, int32_t>> msh_pairs;
  std::vector<std::pair<int32_t, int32_t>> json_pairs;
  for (const Patch& p : msh.patches) msh_pairs.emplace_back(p.regions.from, p.regions.to);
  for (const Patch& p : json.patches) json_pairs.emplace_back(p.regions.from, p.regions.to);
  EXPECT_EQ(msh_pairs, json_pairs);
}

TEST_P(SharedModelTest, BinaryMshEqualsAscii) {
  const auto path = folder_of(expected()) / (std::string(expected().folder) + ".msh");
  const BoundaryModel ascii = read_msh_surfaces(path);
  const test::ScratchDir dir("binary");
  const auto binary_path = dir.file("model.msh");
  test::write_file(binary_path, test::MshBinaryWriter::convert(test::read_whole_file(path)));
  const BoundaryModel binary = read_msh_surfaces(binary_path);
  EXPECT_EQ(binary.vertices, ascii.vertices);
  EXPECT_EQ(binary.triangles, ascii.triangles);
  EXPECT_EQ(binary.triangle_regions, ascii.triangle_regions);
  EXPECT_EQ(binary.triangle_patch, ascii.triangle_patch);
  EXPECT_EQ(binary.region_names, ascii.region_names);
  ASSERT_EQ(binary.patches.size(), ascii.patches.size());
  for (std::size_t p = 0; p < ascii.patches.size(); ++p) {
    EXPECT_EQ(binary.patches[p].name, ascii.patches[p].name);
    EXPECT_EQ(binary.patches[p].regions, ascii.patches[p].regions);
  }
}

// Cross-check of the binary layout with Gmsh's own binary writer (skipped without `gmsh`).
TEST_P(SharedModelTest, GmshBinaryEqualsAscii) {
  if (std::system("command -v gmsh > /dev/null 2>&1") != 0) GTEST_SKIP() << "no gmsh on PATH";
  const auto path = folder_of(expected()) / (std::string(expected().folder) + ".msh");
  const test::ScratchDir dir("gmsh-binary");
  const auto binary_path = dir.file("model.msh");
  const std::string command = "gmsh '" + path.string() + "' -save -bin -format msh41 -o '" +
                              binary_path.string() + "' > '" + dir.file("gmsh.log").string() + "' 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  ASSERT_NE(test::read_whole_file(binary_path).find("4.1 1 8"), std::string::npos);
  const BoundaryModel ascii = read_msh_surfaces(path);
  const BoundaryModel binary = read_msh_surfaces(binary_path);
  EXPECT_EQ(binary.vertices, ascii.vertices);
  EXPECT_EQ(binary.triangles, ascii.triangles);
  EXPECT_EQ(binary.triangle_regions, ascii.triangle_regions);
  EXPECT_EQ(binary.region_names, ascii.region_names);
}

TEST_P(SharedModelTest, InputRuleDispatches) {
  const auto msh = folder_of(expected()) / (std::string(expected().folder) + ".msh");
  const auto json = folder_of(expected()) / "multi.json";
  EXPECT_EQ(read_boundary_model({msh}).triangles.size(), expected().triangles);
  EXPECT_EQ(read_boundary_model({json}).triangles.size(), expected().triangles);
  EXPECT_THROW(read_boundary_model({msh, json}), InvalidInput);
  EXPECT_THROW(read_boundary_model({msh, msh}), InvalidInput);
}

INSTANTIATE_TEST_SUITE_P(Multi, SharedModelTest, ::testing::Range<std::size_t>(0, 4),
                         [](const ::testing::TestParamInfo<std::size_t>& param_info) {
                           return std::string(shared_models()[param_info.param].folder);
                         });

}  // namespace
}  // namespace tetpress
