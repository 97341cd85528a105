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

// The quality floors every case is held to (DESIGN §10, issue 9): one region, at every level.
constexpr double kMinDihedral = 25.0;
constexpr double kMaxDihedral = 130.0;

struct MeshCase {
  std::string model;
  std::string edge_length;  // "-e" value, or empty for a level
  int level = -1;           // "-l" value when edge_length is empty
  double min_dihedral = kMinDihedral;
  double max_dihedral = kMaxDihedral;
};

void mesh_and_judge(const MeshCase& c) {
  const ScratchDir dir("models");
  const std::string input = data_dir + "/single/" + c.model + ".obj";
  const auto out = dir.file("mesh.msh");
  const auto report_path = dir.file("report.json");
  const std::vector<std::string> resolution =
      c.edge_length.empty() ? std::vector<std::string>{"-l", std::to_string(c.level)} : std::vector<std::string>{"-e", c.edge_length};
  std::vector<std::string> args{input, "-o", out.string(), "--report", report_path.string(), "-q"};
  args.insert(args.end(), resolution.begin(), resolution.end());
  const ProcessResult run = run_tetpress(args);
  ASSERT_EQ(run.exit_status, 0) << run.err;
  const nlohmann::json report = nlohmann::json::parse(slurp(report_path));
  const ProcessResult judged = run_process(TETPRESS_TETQUALITY, {out.string(), "--surface", input});
  ASSERT_EQ(judged.exit_status, 0) << judged.err;
  const nlohmann::json q = nlohmann::json::parse(judged.out);

  // Valid and conforming.
  expect_valid_and_conforming(q);
  // Fidelity: volume within 0.5% of the input's, Hausdorff distance within the finest edge.
  const double input_volume = report["fidelity"]["volume_input"].get<double>();
  EXPECT_NEAR(q["total_volume"].get<double>(), input_volume, 0.005 * input_volume);
  const double finest_edge = report["options"]["finest_edge_length"].get<double>();
  EXPECT_LE(q["distance"]["hausdorff"].get<double>(), finest_edge);
  // Quality floors.
  EXPECT_GE(q["min_dihedral_deg"].get<double>(), c.min_dihedral);
  EXPECT_LE(q["max_dihedral_deg"].get<double>(), c.max_dihedral);
  // The improvement stage reports what it did, and never lowered the worst angle.
  ASSERT_TRUE(report["improve"]["run"].get<bool>());
  EXPECT_GE(report["improve"]["min_dihedral_after_deg"].get<double>(), report["improve"]["min_dihedral_before_deg"].get<double>());
  EXPECT_NEAR(report["improve"]["min_dihedral_after_deg"].get<double>(), q["min_dihedral_deg"].get<double>(), 0.01);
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
 std::cout << c.model << " " << resolution[0] << " " << resolution[1] << ": " << q["n_tets"] << " tets, dihedral "
            << q["min_dihedral_deg"] << " .. " << q["max_dihedral_deg"] << ", Hausdorff/edge "
            << hausdorff / finest_edge << ", volume error " << q["total_volume"].get<double>() / input_volume - 1.0
            << ", " << report["total_seconds"] << " s\n";
}

class MeshModels : public ::testing::TestWithParam<MeshCase> {};
TEST_P(MeshModels, MeetTheFloorsOfTheProject) { mesh_and_judge(GetParam()); }

const auto case_name = [](const auto& param) {
  std::string name = param.param.model + (param.param.edge_length.empty() ? "_l" + std::to_string(param.param.level) : "");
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

// spot at finest levels of all three residues mod 3 (the three Maubach shapes at the finest
// level): 12, 13, 14 in CI; 15 to 19 (up to 3.7M tets) with `ctest -L slow`.
class MeshLevels : public ::testing::TestWithParam<MeshCase> {};
TEST_P(MeshLevels, MeetTheFloorsAtEveryLevel) { mesh_and_judge(GetParam()); }

INSTANTIATE_TEST_SUITE_P(LevelSweep, MeshLevels,
                         ::testing::Values(MeshCase{"spot", "", 12}, MeshCase{"spot", "", 13}, MeshCase{"spot", "", 14}),
                         case_name);

class MeshLevelsFine : public ::testing::TestWithParam<MeshCase> {};
TEST_P(MeshLevelsFine, MeetTheFloorsAtEveryLevel) { mesh_and_judge(GetParam()); }

INSTANTIATE_TEST_SUITE_P(LevelSweepFine, MeshLevelsFine,
                         ::testing::Values(MeshCase{"spot", "", 15}, MeshCase{"spot", "", 16}, MeshCase{"spot", "", 17},
                                           MeshCase{"spot", "", 18}, MeshCase{"spot", "", 19}),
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
