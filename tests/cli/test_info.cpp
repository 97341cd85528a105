// `tetpress info` on every shared model: the regions, patches, closedness and defects that
// ../shared/data/README.md states, read from the program's JSON output.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/run_cli.hpp"

namespace tetpress::testing {
namespace {

const std::string data_dir = TETPRESS_DATA_DIR;

nlohmann::json info_of(const std::vector<std::string>& inputs) {
  std::vector<std::string> args{"info"};
  args.insert(args.end(), inputs.begin(), inputs.end());
  const ProcessResult result = run_tetpress(args);
  EXPECT_EQ(result.exit_status, 0) << result.err;
  return nlohmann::json::parse(result.out);
}

const nlohmann::json& region(const nlohmann::json& info, int id) {
  for (const auto& r : info["regions"])
    if (r["id"] == id) return r;
  throw std::runtime_error("no region " + std::to_string(id));
}

struct SingleFacts {
  std::string file;
  int vertices;
  int triangles;
  int pinched;
  int crossings;  // intersecting triangle pairs that share no vertex
};

class InfoSingle : public ::testing::TestWithParam<SingleFacts> {};

TEST_P(InfoSingle, ReportsTheDataReadmeFacts) {
  const SingleFacts& facts = GetParam();
  const nlohmann::json info = info_of({data_dir + "/single/" + facts.file});
  EXPECT_EQ(info["vertices"], facts.vertices);
  EXPECT_EQ(info["triangles"], facts.triangles);
  EXPECT_TRUE(info["closed"].get<bool>());
  ASSERT_EQ(info["regions"].size(), 2u);
  const auto& inside = region(info, 1);
  EXPECT_EQ(inside["boundary_triangles"], facts.triangles);
  EXPECT_EQ(inside["open_edges"], 0);
  EXPECT_TRUE(inside["oriented"].get<bool>());
  EXPECT_GT(inside["enclosed_volume"].get<double>(), 0.0);  // all six are outward oriented
  EXPECT_EQ(info["defects"]["pinched_vertices"], facts.pinched);
  EXPECT_EQ(info["defects"]["boundary_edges"], 0);
  EXPECT_EQ(info["defects"]["non_manifold_edges"], 0);
  EXPECT_EQ(info["defects"]["zero_area_triangles"], 0);
  EXPECT_EQ(info["defects"]["duplicate_triangles"], 0);
  EXPECT_EQ(info["defects"]["unreferenced_vertices"], 0);
  EXPECT_EQ(info["defects"]["flipped_surfaces"], 0);
  EXPECT_EQ(info["defects"]["self_intersecting_pairs"], facts.crossings);
  EXPECT_EQ(info["holes"]["count"], 0);
  // Only a model that crosses itself has a winding solid, close to its signed volume.
  EXPECT_EQ(info.contains("winding_solid"), facts.crossings > 0);
  if (facts.crossings > 0) {
    const double volume = inside["enclosed_volume"].get<double>();
    EXPECT_NEAR(info["winding_solid"]["volume_estimate"].get<double>(), volume, 0.01 * volume);
    EXPECT_GT(info["winding_solid"]["internal_triangles"].get<int>(), 0);
  }
}

// The dirty models (../shared/data/README.md): the holes of the open ones, and the winding
// solid of each (woody is a flat sheet: all its triangles are sheet, its solid empty).
TEST(InfoDirty, ReportsHolesAndTheWindingSolid) {
  const nlohmann::json woody = info_of({data_dir + "/dirty/woody.obj"});
  EXPECT_EQ(woody["defects"]["boundary_edges"], 119);
  EXPECT_GE(woody["holes"]["count"].get<int>(), 1);
  EXPECT_GT(woody["holes"]["longest_perimeter"].get<double>(), 1000.0);  // the outline of a 348 x 404 figure
  EXPECT_EQ(woody["winding_solid"]["sheet_triangles"], woody["triangles"]);
  EXPECT_EQ(woody["winding_solid"]["volume_estimate"].get<double>(), 0.0);
  const nlohmann::json beast = info_of({data_dir + "/dirty/beast.obj"});
  EXPECT_EQ(beast["holes"]["count"], 0);
  EXPECT_GT(beast["winding_solid"]["internal_triangles"].get<int>(), 0);
  const double volume = region(beast, 1)["enclosed_volume"].get<double>();
  EXPECT_NEAR(beast["winding_solid"]["volume_estimate"].get<double>(), volume, 0.01 * volume);
}

INSTANTIATE_TEST_SUITE_P(SharedModels, InfoSingle,
                         ::testing::Values(SingleFacts{"cheburashka.obj", 6669, 13334, 0, 0},
                                           SingleFacts{"cow.obj", 2903, 5804, 1, 71},
                                           SingleFacts{"fandisk.obj", 6475, 12946, 0, 0},
                                           SingleFacts{"homer.obj", 6002, 12000, 0, 0},
                                           SingleFacts{"rocker-arm.obj", 10044, 20088, 0, 0},
                                           SingleFacts{"spot.obj", 2930, 5856, 0, 0}),
                         [](const auto& param) {
                           std::string name = param.param.file.substr(0, param.param.file.find('.'));
                           for (char& c : name)
                             if (c == '-') c = '_';
                           return name;
                         });

struct RegionFact {
  int id;
  std::string name;
  int triangles;
  int patches;
  double volume;
};

struct MultiFacts {
  std::string model;
  int triangles;
  int patches;
  int junction_edges;
  std::vector<RegionFact> regions;
};

class InfoMulti : public ::testing::TestWithParam<MultiFacts> {};

void expect_multi_facts(const nlohmann::json& info, const MultiFacts& facts) {
  EXPECT_EQ(info["triangles"], facts.triangles);
  EXPECT_EQ(info["patches"].size(), static_cast<std::size_t>(facts.patches));
  EXPECT_TRUE(info["closed"].get<bool>());
  EXPECT_EQ(info["defects"]["non_manifold_edges"], facts.junction_edges);
  EXPECT_EQ(info["defects"]["pinched_vertices"], 0);
  EXPECT_EQ(info["defects"]["self_intersecting_pairs"], 0);
  EXPECT_EQ(info["defects"]["self_intersecting_pairs_sharing_a_vertex"], 0);
  ASSERT_EQ(info["regions"].size(), facts.regions.size());
  for (const RegionFact& expected : facts.regions) {
    const auto& r = region(info, expected.id);
    EXPECT_EQ(r["name"], expected.name);
    EXPECT_EQ(r["boundary_triangles"], expected.triangles) << expected.name;
    EXPECT_EQ(r["patches"], expected.patches) << expected.name;
    EXPECT_TRUE(r["closed"].get<bool>()) << expected.name;
    EXPECT_TRUE(r["oriented"].get<bool>()) << expected.name;
    EXPECT_NEAR(r["enclosed_volume"].get<double>(), expected.volume, 1e-5 * std::abs(expected.volume) + 1e-3)
        << expected.name;
  }
}

TEST_P(InfoMulti, MshFormReportsTheDataReadmeFacts) {
  const MultiFacts& facts = GetParam();
  expect_multi_facts(info_of({data_dir + "/multi/" + facts.model + "/" + facts.model + ".msh"}), facts);
}

TEST_P(InfoMulti, PatchManifestReportsTheDataReadmeFacts) {
  const MultiFacts& facts = GetParam();
  expect_multi_facts(info_of({data_dir + "/multi/" + facts.model + "/multi.json"}), facts);
}

INSTANTIATE_TEST_SUITE_P(
    SharedModels, InfoMulti,
    ::testing::Values(
        MultiFacts{"cgal_complex", 3310, 6, 120,
                   {{0, "exterior", 2676, 3, -999969.0},
                    {1, "subdomain_1", 1862, 3, 575465.0},
                    {2, "subdomain_2", 1040, 3, 212291.0},
                    {3, "subdomain_3", 1042, 3, 212213.0}}},
        MultiFacts{"saltdome", 23366, 27, 554,
                   {{0, "exterior", 8400, 19, -400.0},
                    {1, "salt", 7382, 6, 22.8475},
                    {2, "layer1", 7060, 7, 80.7256},
                    {3, "layer2", 8068, 8, 97.9725},
                    {4, "layer3", 8460, 7, 86.3512},
                    {5, "layer4", 7362, 7, 112.103}}},
        MultiFacts{"nested_spheres", 3988, 3, 0,
                   {{0, "exterior", 2274, 1, -4.16826},
                    {1, "core", 704, 1, 0.176733},
                    {2, "middle_shell", 1714, 2, 0.960831},
                    {3, "outer_shell", 3284, 2, 3.0307}}},
        MultiFacts{"boxes_sphere", 6574, 14, 90,
                   {{0, "exterior", 5440, 10, -2.0},
                    {1, "box_a", 3496, 7, 0.944327},
                    {2, "box_b", 3490, 8, 0.944344},
                    {3, "sphere", 722, 3, 0.111329}}}),
    [](const auto& param) { return param.param.model; });

TEST(InfoNested, TwoClosedSurfacesGiveTwoNestedRegions) {
  // nested_spheres' core patch (region 1 inside region 2) and outer patch given as two surfaces.
  const nlohmann::json info = info_of({data_dir + "/multi/nested_spheres/patch-002-r0-r3.off",
                                       data_dir + "/multi/nested_spheres/patch-001-r1-r2.off"});
  ASSERT_EQ(info["regions"].size(), 3u);
  // The outer sphere is region 1, the core (second file) region 2 inside it: its triangles [2, 1].
  bool found_inner_pair = false;
  for (const auto& pair : info["region_pairs"]) {
    if (pair["regions"] == nlohmann::json::array({2, 1})) {
      found_inner_pair = true;
      EXPECT_EQ(pair["triangles"], 704);
    }
  }
  EXPECT_TRUE(found_inner_pair) << info["region_pairs"].dump();
  EXPECT_NEAR(region(info, 2)["enclosed_volume"].get<double>(), 0.176733, 1e-4);
  EXPECT_NEAR(region(info, 1)["enclosed_volume"].get<double>(), 4.16826 - 0.176733, 1e-4);
}

// A closed surface with one face flipped is reported, not refused, and a warning says why the
// mesher would refuse it (and that its winding numbers take the faces as they are).
TEST(InfoDefects, FlippedFaceIsNamedInAWarning) {
  const ScratchDir dir("flipped");
  // An octahedron, outward but for its last face.
  const auto input = dir.write("flipped.obj",
                               "v 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\n"
                               "f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 6 4\n");
  const nlohmann::json info = info_of({input.string()});
  EXPECT_FALSE(region(info, 1)["oriented"].get<bool>());
  ASSERT_EQ(info["warnings"].size(), 1u) << info["warnings"].dump();
  const std::string warning = info["warnings"][0].get<std::string>();
  EXPECT_NE(warning.find("is not consistently oriented: 3 edge(s) used twice in one direction"),
            std::string::npos)
      << warning;
  // The clean octahedron: no warning.
  const auto clean = dir.write("clean.obj",
                               "v 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\n"
                               "f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6\n");
  EXPECT_TRUE(info_of({clean.string()})["warnings"].empty());
}

}  // namespace
}  // namespace tetpress::testing
