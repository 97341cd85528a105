// Sizing from the command line (issue 12), judged by ../shared/tools/tetquality: --tolerance
// meets its budget with fewer tets than a uniform run of worse fidelity, --region-edge refines
// one region's interfaces only; both keep the quality floors, and bad values are refused.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/run_cli.hpp"
#include "support/tetquality_checks.hpp"

namespace tetpress::testing {
namespace {

const std::string data_dir = TETPRESS_DATA_DIR;

struct Judged {
  nlohmann::json report;
  nlohmann::json quality;  // tetquality's
};

Judged mesh_and_judge(const ScratchDir& dir, const std::string& name, const std::string& input,
                      const std::vector<std::string>& options, const std::vector<std::string>& surfaces) {
  const auto out = dir.file(name + ".msh");
  const auto report_path = dir.file(name + ".json");
  std::vector<std::string> args{input, "-o", out.string(), "--report", report_path.string(), "-q"};
  args.insert(args.end(), options.begin(), options.end());
  const ProcessResult run = run_tetpress(args);
  EXPECT_EQ(run.exit_status, 0) << run.err;
  std::vector<std::string> judge_args{out.string(), "--max-samples", "400000"};
  for (const std::string& surface : surfaces) {
    judge_args.push_back("--surface");
    judge_args.push_back(surface);
  }
  const ProcessResult judged = run_process(TETPRESS_TETQUALITY, judge_args);
  EXPECT_EQ(judged.exit_status, 0) << judged.err;
  if (run.exit_status != 0 || judged.exit_status != 0) return {};
  return {nlohmann::json::parse(slurp(report_path)), nlohmann::json::parse(judged.out)};
}

// The quality floors of one region (issue 9) and the agreement of the report with tetquality.
void expect_floors(const Judged& j, double min_dihedral, double max_dihedral) {
  expect_valid_and_conforming(j.quality);
  EXPECT_GE(j.quality["min_dihedral_deg"].get<double>(), min_dihedral);
  EXPECT_LE(j.quality["max_dihedral_deg"].get<double>(), max_dihedral);
  EXPECT_EQ(j.report["quality"]["tets"], j.quality["n_tets"]);
  EXPECT_NEAR(j.report["quality"]["min_dihedral_deg"].get<double>(), j.quality["min_dihedral_deg"].get<double>(), 0.01);
}

// --tolerance 0.5% on spot: the Hausdorff distance is within it, with at most half the tets of
// the uniform run at level 13, which is at most 10% closer (measured: 71,811 tets at 0.340% of
// the diagonal against 168,235 at 0.314%; before the grid's diamond flips the uniform run was
// the farther one, at 0.505%).
TEST(MeshSizing, ToleranceMeetsItsBudgetWithHalfTheTets) {
  const ScratchDir dir("sizing");
  const std::string input = data_dir + "/single/spot.obj";
  const Judged tolerance = mesh_and_judge(dir, "tolerance", input, {"--tolerance", "0.5%"}, {input});
  const Judged uniform = mesh_and_judge(dir, "uniform", input, {"-l", "13"}, {input});
  ASSERT_FALSE(tolerance.report.is_null());
  ASSERT_FALSE(uniform.report.is_null());
  const double diagonal = tolerance.report["fidelity"]["bbox_diagonal"].get<double>();
  const double budget = 0.005 * diagonal;
  EXPECT_NEAR(tolerance.report["options"]["tolerance"].get<double>(), budget, 1e-12 * diagonal);
  EXPECT_NEAR(tolerance.report["fidelity"]["tolerance"].get<double>(), budget, 1e-12 * diagonal);
  EXPECT_TRUE(tolerance.report["fidelity"]["within_tolerance"].get<bool>());
  const double hausdorff = tolerance.quality["distance"]["hausdorff"].get<double>();
  EXPECT_LE(hausdorff, budget);
  EXPECT_NEAR(tolerance.report["fidelity"]["hausdorff"].get<double>(), hausdorff, 0.05 * hausdorff);
  EXPECT_GT(uniform.quality["distance"]["hausdorff"].get<double>(), 0.9 * hausdorff);
  EXPECT_LE(2 * tolerance.quality["n_tets"].get<int64_t>(), uniform.quality["n_tets"].get<int64_t>());
  // Volume as the -e runs of the project keep it (within 1%) and the one-region floors.
  const double input_volume = tolerance.report["fidelity"]["volume_input"].get<double>();
  EXPECT_NEAR(tolerance.quality["total_volume"].get<double>(), input_volume, 0.01 * input_volume);
  expect_floors(tolerance, 25.0, 130.0);
  std::cout << "spot --tolerance 0.5%: " << tolerance.quality["n_tets"] << " tets, Hausdorff " << hausdorff / diagonal
            << " of the diagonal, " << tolerance.report["options"]["tolerance_passes"] << " passes; -l 13: "
            << uniform.quality["n_tets"] << " tets, " << uniform.quality["distance"]["hausdorff"].get<double>() / diagonal
            << "\n";
}

// Same bytes for any thread count, passes included (rocker-arm takes a second pass at 0.5%).
TEST(MeshSizing, ToleranceIsDeterministic) {
  const ScratchDir dir("sizing_threads");
  const std::string input = data_dir + "/single/rocker-arm.obj";
  std::vector<std::string> outputs;
  for (const std::string threads : {"1", "2"}) {
    const auto out = dir.file("j" + threads + ".msh");
    const auto report = dir.file("j" + threads + ".json");
    const ProcessResult run =
        run_tetpress({"-j", threads, input, "-o", out.string(), "--tolerance", "0.5%", "--report", report.string(), "-q"});
    ASSERT_EQ(run.exit_status, 0) << run.err;
    outputs.push_back(slurp(out));
    EXPECT_GE(nlohmann::json::parse(slurp(report))["options"]["tolerance_passes"].get<int>(), 2);
  }
  EXPECT_TRUE(outputs[0] == outputs[1]);
}

struct InterfaceEdges {
  double region = 0.0;  // mean edge of the tets on the salt's interfaces
  double other = 0.0;   // ... on the other interfaces
};

InterfaceEdges interface_edges(const std::filesystem::path& mesh, int region) {
  const ProcessResult read = run_process(
      "/usr/bin/python3", {TETPRESS_SOURCE_DIR "/tests/cli/interface_edges.py", mesh.string(), std::to_string(region)});
  EXPECT_EQ(read.exit_status, 0) << read.err;
  if (read.exit_status != 0) return {};
  const nlohmann::json j = nlohmann::json::parse(read.out);
  return {j["region_interface_mean_edge"].get<double>(), j["other_interface_mean_edge"].get<double>()};
}

// MODEL with --region-edge NAME=EDGE -e GLOBAL against plain -e GLOBAL: the region's interface
// tets against the others' (mean edge), as a ratio that falls to max_ratio_of_ratios of its value.
void expect_region_edge_refines(const std::string& model, int region, const std::string& name, const std::string& global,
                                const std::string& edge, double max_ratio_of_ratios, double volume_tolerance) {
  const ScratchDir dir("region_edge");
  const std::string input = data_dir + "/multi/" + model + "/" + model + ".msh";
  const Judged plain = mesh_and_judge(dir, "plain", input, {"-e", global}, {input});
  const Judged sized = mesh_and_judge(dir, "sized", input, {"-e", global, "--region-edge", name + "=" + edge}, {input});
  ASSERT_FALSE(plain.report.is_null());
  ASSERT_FALSE(sized.report.is_null());
  const InterfaceEdges before = interface_edges(dir.file("plain.msh"), region);
  const InterfaceEdges after = interface_edges(dir.file("sized.msh"), region);
  const double ratio_before = before.region / before.other;
  const double ratio_after = after.region / after.other;
  EXPECT_LE(ratio_after, max_ratio_of_ratios * ratio_before);
  EXPECT_EQ(sized.report["options"]["region_edges"][0]["name"], name);
  EXPECT_EQ(sized.report["options"]["region_edges"][0]["region"], region);
  // Every region's volume near the input's, and the multi-region floors (issue 9).
  for (const auto& r : sized.report["quality"]["regions"]) {
    EXPECT_LE(std::abs(r["volume_error_rel"].get<double>()), volume_tolerance) << r["name"];
    EXPECT_GE(r["min_dihedral_deg"].get<double>(), 20.0) << r["name"];
    EXPECT_LE(r["max_dihedral_deg"].get<double>(), 140.0) << r["name"];
  }
  expect_valid_and_conforming(sized.quality);
  std::cout << model << " -e " << global << " --region-edge " << name << "=" << edge << ": " << name << " / other interface edge "
            << ratio_after << " (without: " << ratio_before << "), " << sized.quality["n_tets"] << " tets (without: "
            << plain.quality["n_tets"] << ")\n";
}

// The case: salt=0.5% against plain -e 2% (0.4M and 0.9M tets; label slow, it takes
// minutes). At -e 3% the salt's interfaces are already finer than 1% (its thin parts), so a
// smaller saltdome case shows little; in CI, boxes_sphere's sphere at half the global edge
// (39K and 55K tets; measured 1.07 -> 0.67).
TEST(MeshSizing, RegionEdgeRefinesTheSaltsInterfacesSlow) {
  expect_region_edge_refines("saltdome", 1, "salt", "2%", "0.5%", 0.6, 0.01);
}
TEST(MeshSizing, RegionEdgeRefinesTheSpheresInterfaces) {
  expect_region_edge_refines("boxes_sphere", 3, "sphere", "4%", "2%", 0.75, 0.05);
}

TEST(MeshSizing, BadValuesAreRefusedInOneLine) {
  const ScratchDir dir("sizing_bad");
  const std::string input = data_dir + "/multi/saltdome/saltdome.msh";
  const auto out = dir.file("never.msh");
  struct Bad {
    std::vector<std::string> options;
    std::string says;
  };
  for (const Bad& bad : {Bad{{"--tolerance", "abc"}, "--tolerance abc"}, Bad{{"--tolerance", "-1%"}, "--tolerance -1%"},
                         Bad{{"--region-edge", "salt"}, "expected REGION=LENGTH"},
                         Bad{{"--region-edge", "granite=1%"}, "granite names no region"},
                         Bad{{"--region-edge", "7=1%"}, "7 names no region"},
                         Bad{{"--region-edge", "exterior=1%"}, "names no region"},
                         Bad{{"--region-edge", "salt=0"}, "expected a positive length"}}) {
    std::vector<std::string> args{input, "-o", out.string()};
    args.insert(args.end(), bad.options.begin(), bad.options.end());
    const ProcessResult run = run_tetpress(args);
    EXPECT_EQ(run.exit_status, 2) << bad.says;
    EXPECT_NE(run.err.find(bad.says), std::string::npos) << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

}  // namespace
}  // namespace tetpress::testing
