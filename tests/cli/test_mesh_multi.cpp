// Every multi-region shared model meshed end to end from both of its forms (MSH 4.1 and the
// patch manifest, which must give the same file) and judged by ../shared/tools/tetquality,
// Gmsh and meshio: regions, volumes, validity, conformity, per-interface fidelity, angles.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/run_cli.hpp"
#include "support/tetquality_checks.hpp"

namespace tetpress::testing {
namespace {

const std::string data_dir = TETPRESS_DATA_DIR;

struct MultiCase {
  std::string model;
  std::string edge_length;  // -e (when level is 0)
  // Mesh the manifest form too and compare the bytes (CI does it at 2%, MeshMultiForms,
  // to keep its time; the slow cases here).
  bool compare_forms = false;
  int level = 0;  // -l instead of -e when > 0
  // The floors of issue 9 for several regions.
  double min_dihedral = 20.0;
  double max_dihedral = 140.0;
  // Non-empty: not a shared model but a cylinder cut at these angles (degrees) into one region
  // per sector, written by tests/cli/make_sectors.py (its manifest is the input).
  std::string sectors{};
};
std::string resolution(const MultiCase& c) { return c.level > 0 ? "-l " + std::to_string(c.level) : "-e " + c.edge_length; }
void PrintTo(const MultiCase& c, std::ostream* os) { *os << c.model << " " << resolution(c); }

// The MSH form of `model` and its manifest give the same file at `edge_length`.
void expect_same_mesh_from_both_forms(const std::string& model, const std::string& edge_length,
                                      const std::filesystem::path& from_msh) {
  const ScratchDir dir("multi-forms");
  const std::string folder = data_dir + "/multi/" + model + "/";
  std::filesystem::path msh = from_msh;
  if (msh.empty()) {
    msh = dir.file("msh.msh");
    const ProcessResult run = run_tetpress({folder + model + ".msh", "-o", msh.string(), "-e", edge_length, "-q"});
    ASSERT_EQ(run.exit_status, 0) << run.err;
  }
  const auto from_manifest = dir.file("manifest.msh");
  const ProcessResult run = run_tetpress({folder + "multi.json", "-o", from_manifest.string(), "-e", edge_length, "-q"});
  ASSERT_EQ(run.exit_status, 0) << run.err;
  EXPECT_TRUE(slurp(msh) == slurp(from_manifest)) << model << ": the MSH and manifest forms gave different meshes";
}

// The last line of the read-back script's output (Gmsh may print on stdout before it).
nlohmann::json last_json_line(const std::string& out) {
  const std::size_t end = out.find_last_not_of('\n');
  const std::size_t start = out.rfind('\n', end);
  return nlohmann::json::parse(out.substr(start == std::string::npos ? 0 : start + 1));
}

void mesh_and_judge(const MultiCase& c) {
  const ScratchDir dir("multi");
  std::string folder = data_dir + "/multi/" + c.model + "/";
  std::string input = folder + c.model + ".msh";
  if (!c.sectors.empty()) {
    folder = dir.file("sectors").string() + "/";
    const ProcessResult made = run_process(
        "/usr/bin/python3",
        std::vector<std::string>{TETPRESS_SOURCE_DIR "/tests/cli/make_sectors.py", folder, c.sectors});
    ASSERT_EQ(made.exit_status, 0) << made.err;
    input = folder + "multi.json";
  }
  const auto out = dir.file("mesh.msh");
  const auto report_path = dir.file("report.json");
  const ProcessResult run = run_tetpress({input, "-o", out.string(), c.level > 0 ? "-l" : "-e",
                                          c.level > 0 ? std::to_string(c.level) : c.edge_length, "--report",
                                          report_path.string(), "-q"});
  ASSERT_EQ(run.exit_status, 0) << run.err;
  const nlohmann::json report = nlohmann::json::parse(slurp(report_path));
  const double finest_edge = report["options"]["finest_edge_length"].get<double>();

  if (c.compare_forms) expect_same_mesh_from_both_forms(c.model, c.edge_length, out);

  // The evaluator, with the patches as the reference.
  const nlohmann::json manifest = nlohmann::json::parse(slurp(folder + "multi.json"));
  std::vector<std::string> args = {out.string()};
  for (const nlohmann::json& patch : manifest["patches"]) {
    args.push_back("--surface");
    args.push_back(folder + patch["file"].get<std::string>());
  }
  const ProcessResult judged = run_process(TETPRESS_TETQUALITY, args);
  ASSERT_EQ(judged.exit_status, 0) << judged.err;
  const nlohmann::json q = nlohmann::json::parse(judged.out);

  // Valid and conforming (across the interfaces too: a face is shared by at most two tets).
  expect_valid_and_conforming(q);
  // Quality floors (issue 9).
  EXPECT_GE(q["min_dihedral_deg"].get<double>(), c.min_dihedral);
  EXPECT_LE(q["max_dihedral_deg"].get<double>(), c.max_dihedral);
  // Boundary within the finest edge of the input, overall (the evaluator) ...
  EXPECT_LE(q["distance"]["hausdorff"].get<double>(), finest_edge);
  const double hausdorff = q["distance"]["hausdorff"].get<double>();
  EXPECT_NEAR(report["fidelity"]["hausdorff"].get<double>(), hausdorff, 0.05 * hausdorff);
  // ... and per region pair: every pair of the input is in the mesh and the other way round
  // (a face between two regions lies on their interface), each within the finest edge.
  for (const nlohmann::json& pair : report["fidelity"]["interfaces"]) {
    const std::string name = pair["names"][0].get<std::string>() + "|" + pair["names"][1].get<std::string>();
    EXPECT_GT(pair["mesh_faces"].get<int64_t>(), 0) << name;
    EXPECT_GT(pair["input_triangles"].get<int64_t>(), 0) << name;
    ASSERT_FALSE(pair["hausdorff"].is_null()) << name;
    EXPECT_LE(pair["hausdorff"].get<double>(), finest_edge) << name;
  }

  // Every region present, with its volume within 1% of the input's; the report agrees with
  // the evaluator region by region.
  const nlohmann::json& regions = report["quality"]["regions"];
  ASSERT_EQ(regions.size(), manifest["regions"].size() - (manifest["regions"].contains("0") ? 1 : 0));
  double input_total = 0.0;
  for (const nlohmann::json& region : regions) {
    const std::string id = std::to_string(region["id"].get<int>());
    ASSERT_TRUE(manifest["regions"].contains(id)) << id;
    EXPECT_EQ(region["name"], manifest["regions"][id]) << id;
    ASSERT_TRUE(q["regions"].contains(id)) << "region " << id << " missing from the mesh";
    EXPECT_EQ(region["tets"], q["regions"][id]) << id;
    const double volume = q["region_volumes"][id].get<double>();
    const double input_volume = region["input_volume"].get<double>();
    input_total += input_volume;
    EXPECT_NEAR(volume, input_volume, 0.01 * input_volume) << region["name"];
    EXPECT_NEAR(region["volume"].get<double>(), volume, 1e-9 * volume) << id;
    EXPECT_NEAR(region["min_dihedral_deg"].get<double>(), q["region_min_dihedral_deg"][id].get<double>(), 0.01) << id;
  }
  EXPECT_NEAR(q["total_volume"].get<double>(), input_total, 0.01 * input_total);
  EXPECT_NEAR(report["fidelity"]["volume_input"].get<double>(), input_total, 1e-9 * input_total);
  EXPECT_EQ(report["quality"]["tets"], q["n_tets"]);
  EXPECT_NEAR(report["quality"]["min_dihedral_deg"].get<double>(), q["min_dihedral_deg"].get<double>(), 0.01);
  EXPECT_NEAR(report["quality"]["max_dihedral_deg"].get<double>(), q["max_dihedral_deg"].get<double>(), 0.01);
  // How the marked vertices were aimed (fallbacks are counted, not hidden).
  const nlohmann::json& stage = report["regions"];
  ASSERT_TRUE(stage.is_object());
  EXPECT_GT(stage["interface_targets"].get<int64_t>(), 0);
  EXPECT_EQ(stage["interface_targets"].get<int64_t>() + stage["junction_targets"].get<int64_t>() +
                stage["junction_point_targets"].get<int64_t>() + stage["target_fallbacks"].get<int64_t>(),
            stage["interface_vertices"].get<int64_t>() + stage["junction_vertices"].get<int64_t>());

  // Gmsh opens it with one named volume group per region; meshio reads the same labels.
  const ProcessResult read = run_process("/usr/bin/python3", {TETPRESS_SOURCE_DIR "/tests/cli/read_regions.py", out.string()});
  ASSERT_EQ(read.exit_status, 0) << read.err;
  const nlohmann::json back = last_json_line(read.out);
  const nlohmann::json& groups = back["gmsh"]["volume_groups"];
  EXPECT_EQ(groups.size(), regions.size());
  for (const nlohmann::json& region : regions) {
    const std::string id = std::to_string(region["id"].get<int>());
    ASSERT_TRUE(groups.contains(id)) << id;
    EXPECT_EQ(groups[id]["name"], region["name"]) << id;
    EXPECT_EQ(groups[id]["tets"], region["tets"]) << id;
    EXPECT_EQ(back["meshio"][id], region["tets"]) << id;
  }
  std::set<std::string> input_pair_names;
  for (const nlohmann::json& pair : report["fidelity"]["interfaces"])
    input_pair_names.insert(pair["names"][0].get<std::string>() + "|" + pair["names"][1].get<std::string>());
  const std::vector<std::string> surface_names = back["gmsh"]["surface_group_names"];
  EXPECT_EQ(std::set<std::string>(surface_names.begin(), surface_names.end()), input_pair_names);

  std::cout << c.model << " " << resolution(c) << ": " << q["n_tets"] << " tets, dihedral "
            << q["min_dihedral_deg"] << " .. " << q["max_dihedral_deg"] << ", Hausdorff/edge "
            << hausdorff / finest_edge << ", " << report["total_seconds"] << " s\n";
}

class MeshMulti : public ::testing::TestWithParam<MultiCase> {};
TEST_P(MeshMulti, MeetsTheFloorsOfTheProject) { mesh_and_judge(GetParam()); }

const auto case_name = [](const auto& param) { return param.param.model; };

// saltdome at 1% (level 14, 2.5 minutes) runs with the label slow, in AboutAMillionTets below
// with the two input forms compared; in CI it runs at level 13 (LevelSweep) and at 2% (forms).
INSTANTIATE_TEST_SUITE_P(OnePercent, MeshMulti,
                         ::testing::Values(MultiCase{"boxes_sphere", "1%"}, MultiCase{"nested_spheres", "1%"},
                                           MultiCase{"cgal_complex", "1%"}),
                         case_name);

// About a million tets each (cgal_complex and saltdome are there at 1% already, repeated
// here with the forms compared): run with `ctest -L slow`.
class MeshMultiFine : public ::testing::TestWithParam<MultiCase> {};
TEST_P(MeshMultiFine, MeetsTheFloorsOfTheProject) { mesh_and_judge(GetParam()); }

INSTANTIATE_TEST_SUITE_P(AboutAMillionTets, MeshMultiFine,
                         ::testing::Values(MultiCase{"boxes_sphere", "0.75%", true},
                                           MultiCase{"nested_spheres", "0.85%", true},
                                           MultiCase{"cgal_complex", "1%", true}, MultiCase{"saltdome", "1%", true}),
                         case_name);

// The finest levels 12, 13 and 14 (all three residues modulo 3): three cases in CI, the rest
// with the label "slow". saltdome at level 13 is the regression of edge contraction: without it
// two tets stay at 18.5 / 143.0 degrees where the junction of the exterior and two layers turns
// round a vertical edge of the box (a halted vertex off that corner, merged into its neighbour
// on the junction by the contraction). boxes_sphere at level 12 is the regression of the last
// rounds going on after the contractions while they raise the worst quality, with vertex
// insertion: 22.69 / 134.61 degrees without, 24.82 / 130.40 with.
const auto level_case_name = [](const auto& param) { return param.param.model + "_l" + std::to_string(param.param.level); };

class MeshMultiLevels : public ::testing::TestWithParam<MultiCase> {};
TEST_P(MeshMultiLevels, MeetTheFloorsAtEveryLevel) { mesh_and_judge(GetParam()); }

INSTANTIATE_TEST_SUITE_P(LevelSweep, MeshMultiLevels,
                         ::testing::Values(MultiCase{"boxes_sphere", "", false, 12, 24.0},
                                           MultiCase{"boxes_sphere", "", false, 13},
                                           MultiCase{"saltdome", "", false, 13}),
                         level_case_name);

// Models made here: a cylinder cut through its axis into sectors of 30, 150 and 180 degrees
// (three regions on one junction curve, a 30-degree wedge along it: 23.65 / 132.66 degrees
// measured) and into four quarters (four regions on one curve: 25.71 / 128.58).
class MeshMultiSectors : public ::testing::TestWithParam<MultiCase> {};
TEST_P(MeshMultiSectors, MeetTheFloorsOfTheProject) {
  mesh_and_judge(GetParam());
}

INSTANTIATE_TEST_SUITE_P(MadeHere, MeshMultiSectors,
                         ::testing::Values(MultiCase{"sectors_30_150_180", "", false, 11, 22.0, 135.0,
                                                     "0,30,180"},
                                           MultiCase{"quarters", "", false, 12, 24.0, 131.0, "0,90,180,270"}),
                         level_case_name);

class MeshMultiLevelsFine : public ::testing::TestWithParam<MultiCase> {};
TEST_P(MeshMultiLevelsFine, MeetTheFloorsAtEveryLevel) { mesh_and_judge(GetParam()); }

INSTANTIATE_TEST_SUITE_P(LevelSweep, MeshMultiLevelsFine,
                         ::testing::Values(MultiCase{"boxes_sphere", "", false, 14},
                                           MultiCase{"nested_spheres", "", false, 12},
                                           MultiCase{"nested_spheres", "", false, 13},
                                           MultiCase{"nested_spheres", "", false, 14},
                                           MultiCase{"cgal_complex", "", false, 12},
                                           MultiCase{"cgal_complex", "", false, 13},
                                           MultiCase{"cgal_complex", "", false, 14},
                                           MultiCase{"saltdome", "", false, 12},
                                           MultiCase{"saltdome", "", false, 14}),
                         level_case_name);

class MeshMultiForms : public ::testing::TestWithParam<std::string> {};
TEST_P(MeshMultiForms, MshAndManifestGiveTheSameFile) { expect_same_mesh_from_both_forms(GetParam(), "2%", {}); }

INSTANTIATE_TEST_SUITE_P(TwoPercent, MeshMultiForms,
                         ::testing::Values("boxes_sphere", "nested_spheres", "cgal_complex", "saltdome"),
                         [](const auto& param) { return param.param; });

}  // namespace
}  // namespace tetpress::testing
