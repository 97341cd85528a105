// The report's per-region quality and per-interface fidelity on a meshed multi-region model:
// structure, internal consistency, and agreement with ../shared/tools/tetquality per region.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/run_cli.hpp"

namespace tetpress::testing {
namespace {

const std::string data_dir = TETPRESS_DATA_DIR;

TEST(ReportRegions, NestedSpheresAgreeWithTetqualityPerRegion) {
  const ScratchDir dir("report-regions");
  const std::string model = data_dir + "/multi/nested_spheres/";
  const auto out = dir.file("out.msh");
  const auto report_path = dir.file("r.json");
  const ProcessResult run =
      run_tetpress({model + "nested_spheres.msh", "-e", "3%", "--report", report_path.string(), "-o", out.string()});
  ASSERT_EQ(run.exit_status, 0) << run.err;
  const nlohmann::json report = nlohmann::json::parse(slurp(report_path));
  // The evaluator, with the three patches as the reference (coarser samples than its default,
  // to keep the test short; the maximum is found at a sampled corner either way).
  const ProcessResult judged = run_process(
      TETPRESS_TETQUALITY, {out.string(), "--sample-spacing", "6e-3", "--hausdorff-tol", "1e-3", "--surface",
                            model + "patch-001-r1-r2.off", "--surface", model + "patch-002-r0-r3.off", "--surface",
                            model + "patch-003-r2-r3.off"});
  ASSERT_EQ(judged.exit_status, 0) << judged.err;
  const nlohmann::json q = nlohmann::json::parse(judged.out);

  // Per region: every region of the input, with the evaluator's tets, volume and min angle.
  const nlohmann::json& regions = report["quality"]["regions"];
  ASSERT_EQ(regions.size(), 3u);
  const std::map<int, std::string> names = {{1, "core"}, {2, "middle_shell"}, {3, "outer_shell"}};
  int64_t tets = 0;
  double volume = 0.0;
  double input_volume = 0.0;
  for (const nlohmann::json& r : regions) {
    const int id = r["id"].get<int>();
    const std::string key = std::to_string(id);
    EXPECT_EQ(r["region"], id);
    EXPECT_EQ(r["name"], names.at(id));
    EXPECT_EQ(r["tets"], q["regions"][key]);
    EXPECT_NEAR(r["volume"].get<double>(), q["region_volumes"][key].get<double>(),
                1e-9 * q["region_volumes"][key].get<double>());
    EXPECT_NEAR(r["min_dihedral_deg"].get<double>(), q["region_min_dihedral_deg"][key].get<double>(), 1e-9);
    EXPECT_LE(r["min_dihedral_deg"].get<double>(), r["max_dihedral_deg"].get<double>());
    EXPECT_LE(r["max_dihedral_deg"].get<double>(), report["quality"]["max_dihedral_deg"].get<double>());
    EXPECT_GE(r["min_radius_ratio"].get<double>(), report["quality"]["min_radius_ratio"].get<double>());
    EXPECT_GT(r["min_radius_ratio"].get<double>(), 0.0);
    const double in = r["input_volume"].get<double>();
    EXPECT_GT(in, 0.0);
    EXPECT_NEAR(r["volume_error_rel"].get<double>(), r["volume"].get<double>() / in - 1.0, 1e-12);
    tets += r["tets"].get<int64_t>();
    volume += r["volume"].get<double>();
    input_volume += in;
  }
  EXPECT_EQ(tets, report["quality"]["tets"].get<int64_t>());
  EXPECT_EQ(tets, q["n_tets"].get<int64_t>());
  EXPECT_NEAR(volume, report["quality"]["total_volume"].get<double>(), 1e-12 * volume);
  EXPECT_NEAR(input_volume, report["fidelity"]["volume_input"].get<double>(), 1e-12 * input_volume);
  // The sphere volumes: 4/3 pi (r1^3, r2^3 - r1^3, r3^3 - r2^3) for the faceted input.
  const double pi = std::acos(-1.0);
  EXPECT_NEAR(input_volume, 4.0 / 3.0 * pi, 0.01 * 4.0 / 3.0 * pi);

  // Per interface: the three pairs of the model (the mesh may have others), counts adding up.
  const nlohmann::json& fidelity = report["fidelity"];
  const nlohmann::json& interfaces = fidelity["interfaces"];
  std::set<std::vector<int>> seen;
  int64_t mesh_faces = 0;
  int64_t input_triangles = 0;
  int64_t mesh_samples = 0;
  double worst_mesh_to_input = 0.0;
  double worst_input_to_mesh = 0.0;
  bool all_measured = true;
  for (const nlohmann::json& pair : interfaces) {
    const std::vector<int> ab = pair["regions"].get<std::vector<int>>();
    ASSERT_EQ(ab.size(), 2u);
    EXPECT_LT(ab[0], ab[1]);
    EXPECT_TRUE(seen.insert(ab).second);
    EXPECT_EQ(pair["names"][0], ab[0] == 0 ? "exterior" : names.at(ab[0]));
    EXPECT_EQ(pair["names"][1], names.at(ab[1]));
    mesh_faces += pair["mesh_faces"].get<int64_t>();
    input_triangles += pair["input_triangles"].get<int64_t>();
    if (pair["input_triangles"] == 0 || pair["mesh_faces"] == 0) {
      EXPECT_TRUE(pair["hausdorff"].is_null());
      all_measured = false;
      continue;
    }
    const double h = pair["hausdorff"].get<double>();
    EXPECT_EQ(h, std::max(pair["mesh_to_input"]["max"].get<double>(), pair["input_to_mesh"]["max"].get<double>()));
    EXPECT_NEAR(pair["hausdorff_over_finest_edge"].get<double>(), h / report["options"]["finest_edge_length"].get<double>(),
                1e-12);
    EXPECT_GE(pair["mean_symmetric"].get<double>(), 0.0);
    EXPECT_LE(pair["mean_symmetric"].get<double>(), h);
    mesh_samples += pair["mesh_to_input"]["samples"].get<int64_t>();
    worst_mesh_to_input = std::max(worst_mesh_to_input, pair["mesh_to_input"]["max"].get<double>());
    worst_input_to_mesh = std::max(worst_input_to_mesh, pair["input_to_mesh"]["max"].get<double>());
  }
  for (const std::vector<int>& expected : {std::vector<int>{0, 3}, {1, 2}, {2, 3}}) EXPECT_TRUE(seen.count(expected));
  EXPECT_EQ(mesh_faces, q["n_boundary_faces"].get<int64_t>() + q["n_interface_faces"].get<int64_t>());
  EXPECT_EQ(input_triangles, 704 + 2274 + 1010);
  // Same samples as the global figures, each no farther than from its own pair's triangles.
  if (all_measured) {
    EXPECT_EQ(mesh_samples, fidelity["mesh_to_input"]["samples"].get<int64_t>());
  }
  EXPECT_LE(fidelity["mesh_to_input"]["max"].get<double>(), worst_mesh_to_input);
  EXPECT_LE(fidelity["input_to_mesh"]["max"].get<double>(), worst_input_to_mesh);

  // The global figures agree with the evaluator.
  const nlohmann::json& d = q["distance"];
  EXPECT_EQ(d["boundary_triangles"].get<int64_t>(), mesh_faces);
  const double hausdorff = d["hausdorff"].get<double>();
  EXPECT_NEAR(fidelity["hausdorff"].get<double>(), hausdorff, 0.05 * hausdorff);
  EXPECT_LE(fidelity["hausdorff"].get<double>(), d["hausdorff_upper_bound"].get<double>() * (1.0 + 1e-9));
  EXPECT_NEAR(fidelity["mean_symmetric"].get<double>(), d["mean_symmetric"].get<double>(),
              0.05 * d["mean_symmetric"].get<double>());

  // The summary: one line per region and the worst interface.
  for (const auto& [id, name] : names)
    EXPECT_NE(run.err.find("tetpress: region " + std::to_string(id) + " " + name + ": "), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("tetpress: worst interface "), std::string::npos) << run.err;
}

TEST(ReportRegions, SingleRegionHasOnePairEqualToTheGlobalFigures) {
  const ScratchDir dir("report-single");
  const auto report_path = dir.file("r.json");
  const ProcessResult run = run_tetpress({data_dir + "/single/spot.obj", "-e", "5%", "--report", report_path.string(),
                                          "-o", dir.file("out.msh").string()});
  ASSERT_EQ(run.exit_status, 0) << run.err;
  const nlohmann::json report = nlohmann::json::parse(slurp(report_path));
  const nlohmann::json& fidelity = report["fidelity"];
  ASSERT_EQ(fidelity["interfaces"].size(), 1u);
  const nlohmann::json& pair = fidelity["interfaces"][0];
  EXPECT_EQ(pair["regions"], nlohmann::json::array({0, 1}));
  EXPECT_EQ(pair["input_triangles"], report["input"]["triangles"]);
  EXPECT_GT(fidelity["hausdorff"].get<double>(), 0.0);
  for (const char* key : {"hausdorff", "hausdorff_over_finest_edge", "mean_symmetric", "mesh_to_input", "input_to_mesh"})
    EXPECT_EQ(pair[key], fidelity[key]) << key;
  ASSERT_EQ(report["quality"]["regions"].size(), 1u);
  const nlohmann::json& region = report["quality"]["regions"][0];
  EXPECT_EQ(region["tets"], report["quality"]["tets"]);
  EXPECT_EQ(region["min_dihedral_deg"], report["quality"]["min_dihedral_deg"]);
  EXPECT_EQ(region["max_dihedral_deg"], report["quality"]["max_dihedral_deg"]);
  EXPECT_EQ(region["min_radius_ratio"], report["quality"]["min_radius_ratio"]);
  EXPECT_EQ(region["input_volume"], fidelity["volume_input"]);
  EXPECT_NEAR(region["volume_error_rel"].get<double>(), fidelity["volume_error_rel"].get<double>(), 1e-12);
  // One region: no per-region lines in the summary.
  EXPECT_EQ(run.err.find("tetpress: region "), std::string::npos) << run.err;
}

}  // namespace
}  // namespace tetpress::testing
