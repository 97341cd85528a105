// Every clean single-region shared model meshed end to end and judged by the independent
// evaluator ../shared/tools/tetquality: validity, conformity, volume, boundary distance,
// dihedral angles, and agreement of tetpress's own report with the evaluator.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/run_cli.hpp"
#include "support/tetquality_checks.hpp"

namespace tetpress::testing {
namespace {

const std::string data_dir = TETPRESS_DATA_DIR;

struct MeshCase {
  std::string model;
  std::string edge_length;
};

void mesh_and_judge(const MeshCase& c) {
  const ScratchDir dir("models");
  const std::string input = data_dir + "/single/" + c.model + ".obj";
  const auto out = dir.file("mesh.msh");
  const auto report_path = dir.file("report.json");
  const ProcessResult run =
      run_tetpress({input, "-o", out.string(), "-e", c.edge_length, "--report", report_path.string(), "-q"});
  ASSERT_EQ(run.exit_status, 0) << run.err;
  const nlohmann::json report = nlohmann::json::parse(slurp(report_path));
  const ProcessResult judged = run_process(TETPRESS_TETQUALITY, {out.string(), "--surface", input});
  ASSERT_EQ(judged.exit_status, 0) << judged.err;
  const nlohmann::json q = nlohmann::json::parse(judged.out);

  // Valid and conforming.
  expect_valid_and_conforming(q);
  // Fidelity: volume within 1% of the input's, Hausdorff distance within the finest edge.
  const double input_volume = report["fidelity"]["volume_input"].get<double>();
  EXPECT_NEAR(q["total_volume"].get<double>(), input_volume, 0.01 * input_volume);
  const double finest_edge = report["options"]["finest_edge_length"].get<double>();
  EXPECT_LE(q["distance"]["hausdorff"].get<double>(), finest_edge);
  // Quality floor of the project (DESIGN §10).
  EXPECT_GE(q["min_dihedral_deg"].get<double>(), 10.0);
  EXPECT_LE(q["max_dihedral_deg"].get<double>(), 160.0);
  // tetpress's report agrees with the evaluator.
  EXPECT_EQ(report["quality"]["tets"], q["n_tets"]);
  EXPECT_EQ(report["quality"]["vertices"], q["n_vertices"]);
  EXPECT_EQ(report["quality"]["inverted"], q["n_inverted"]);
  EXPECT_NEAR(report["quality"]["min_dihedral_deg"].get<double>(), q["min_dihedral_deg"].get<double>(), 0.01);
  EXPECT_NEAR(report["quality"]["max_dihedral_deg"].get<double>(), q["max_dihedral_deg"].get<double>(), 0.01);
  EXPECT_NEAR(report["quality"]["total_volume"].get<double>(), q["total_volume"].get<double>(),
              1e-9 * q["total_volume"].get<double>());
  const double hausdorff = q["distance"]["hausdorff"].get<double>();
  EXPECT_NEAR(report["fidelity"]["hausdorff"].get<double>(), hausdorff, 0.05 * hausdorff);
  std::cout << c.model << " -e " << c.edge_length << ": " << q["n_tets"] << " tets, dihedral "
            << q["min_dihedral_deg"] << " .. " << q["max_dihedral_deg"] << ", Hausdorff/edge "
            << hausdorff / finest_edge << ", volume error " << q["total_volume"].get<double>() / input_volume - 1.0
            << ", " << report["total_seconds"] << " s\n";
}

class MeshModels : public ::testing::TestWithParam<MeshCase> {};
TEST_P(MeshModels, MeetTheFloorsOfTheProject) { mesh_and_judge(GetParam()); }

const auto case_name = [](const auto& param) {
  std::string name = param.param.model;
  for (char& ch : name)
    if (ch == '-') ch = '_';
  return name;
};

INSTANTIATE_TEST_SUITE_P(OnePercent, MeshModels,
                         ::testing::Values(MeshCase{"spot", "1%"}, MeshCase{"cheburashka", "1%"},
                                           MeshCase{"fandisk", "1%"}, MeshCase{"homer", "1%"},
                                           MeshCase{"rocker-arm", "1%"}),
                         case_name);

// About a million tets each: run with `ctest -L slow`.
class MeshModelsFine : public ::testing::TestWithParam<MeshCase> {};
TEST_P(MeshModelsFine, MeetTheFloorsOfTheProject) { mesh_and_judge(GetParam()); }

INSTANTIATE_TEST_SUITE_P(AboutAMillionTets, MeshModelsFine,
                         ::testing::Values(MeshCase{"spot", "0.5%"}, MeshCase{"cheburashka", "0.5%"},
                                           MeshCase{"fandisk", "0.5%"}, MeshCase{"homer", "0.5%"},
                                           MeshCase{"rocker-arm", "0.5%"}),
                         case_name);

TEST(MeshDirtyInput, CowIsRefusedWithAClearMessage) {
  const ScratchDir dir("cow");
  const auto out = dir.file("cow.msh");
  const ProcessResult run = run_tetpress({data_dir + "/single/cow.obj", "-o", out.string()});
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(run.err.find("intersects itself"), std::string::npos) << run.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace tetpress::testing
