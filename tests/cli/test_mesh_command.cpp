// The mesh command end to end: the grid stage written in every format and judged by
// ../shared/tools/tetquality, the report agreeing with it, and refusals that leave no file.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <numbers>
#include <sstream>

#include "support/run_cli.hpp"
#include "support/tetquality_checks.hpp"

namespace tetpress::testing {
namespace {

const std::string data_dir = TETPRESS_DATA_DIR;

nlohmann::json tetquality(const std::vector<std::string>& args) {
  const ProcessResult result = run_process(TETPRESS_TETQUALITY, args);
  EXPECT_EQ(result.exit_status, 0) << result.err;
  return nlohmann::json::parse(result.out);
}

TEST(MeshCommand, GridStageOfSpotIsAConformingMaubachGridInEveryFormat) {
  const ScratchDir dir("grid");
  for (const std::string name : {"grid.msh", "grid.mesh", "grid.vtu"}) {
    SCOPED_TRACE(name);
    const auto out = dir.file(name);
    const auto report_path = dir.file(name + ".json");
    const ProcessResult run = run_tetpress({data_dir + "/single/spot.obj", "-o", out.string(), "-l", "9",
                                            "--stop-after", "grid", "--report", report_path.string(), "-q"});
    ASSERT_EQ(run.exit_status, 0) << run.err;
    EXPECT_TRUE(run.err.empty()) << run.err;  // --quiet
    const nlohmann::json q = tetquality({out.string()});
    const nlohmann::json report = nlohmann::json::parse(slurp(report_path));
    expect_valid_and_conforming(q);
    EXPECT_NEAR(q["min_dihedral_deg"].get<double>(), 45.0, 1e-9);
    EXPECT_NEAR(q["max_dihedral_deg"].get<double>(), 120.0, 1e-9);
    // The report agrees with the evaluator.
    EXPECT_EQ(report["quality"]["tets"], q["n_tets"]);
    EXPECT_EQ(report["quality"]["vertices"], q["n_vertices"]);
    EXPECT_NEAR(report["quality"]["min_dihedral_deg"].get<double>(), q["min_dihedral_deg"].get<double>(), 0.01);
    EXPECT_NEAR(report["quality"]["max_dihedral_deg"].get<double>(), q["max_dihedral_deg"].get<double>(), 0.01);
    EXPECT_NEAR(report["quality"]["total_volume"].get<double>(), q["total_volume"].get<double>(),
                1e-9 * q["total_volume"].get<double>());
    EXPECT_EQ(report["options"]["max_level"], 9);
  }
}

TEST(MeshCommand, EdgeLengthChoosesTheLevel) {
  const ScratchDir dir("grid");
  const auto report_path = dir.file("r.json");
  const ProcessResult run = run_tetpress({data_dir + "/single/spot.obj", "-o", dir.file("g.vtu").string(), "-e", "4%",
                                          "--stop-after", "grid", "--report", report_path.string(), "-q"});
  ASSERT_EQ(run.exit_status, 0) << run.err;
  const nlohmann::json report = nlohmann::json::parse(slurp(report_path));
  const double diagonal = report["input"]["bbox"]["diagonal"].get<double>();
  const double finest = report["options"]["finest_edge_length"].get<double>();
  EXPECT_LE(finest, 0.04 * diagonal);
  EXPECT_GT(finest, 0.04 * diagonal / 2.0);  // the coarsest level that is fine enough
}

TEST(MeshCommand, SameBytesForOneAndTwoThreads) {
  const ScratchDir dir("grid");
  const auto one = dir.file("one.msh");
  const auto two = dir.file("two.msh");
  for (const auto& [out, threads] : {std::pair{one, "1"}, std::pair{two, "2"}}) {
    const ProcessResult run = run_tetpress({data_dir + "/multi/boxes_sphere/multi.json", "-o", out.string(), "-l", "10",
                                            "--stop-after", "grid", "-j", threads, "-q"});
    ASSERT_EQ(run.exit_status, 0) << run.err;
  }
  EXPECT_EQ(slurp(one), slurp(two));
}

void expect_refused_without_output(const std::vector<std::string>& args, const std::filesystem::path& output,
                                   const std::string& must_say) {
  const ProcessResult result = run_tetpress(args);
  EXPECT_EQ(result.exit_status, 2) << result.err;
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
  EXPECT_NE(result.err.find(must_say), std::string::npos) << result.err;
  EXPECT_FALSE(std::filesystem::exists(output));
  for (const auto& entry : std::filesystem::directory_iterator(output.parent_path()))
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
}

TEST(MeshCommand, OpenSurfaceIsRefusedNamingTheRegionAndTheOpenEdges) {
  const ScratchDir dir("open");
  // A tetrahedron with one face missing: 3 open edges.
  const auto input = dir.write("open.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\n");
  const auto out = dir.file("out.msh");
  expect_refused_without_output({input.string(), "-o", out.string(), "--stop-after", "grid"}, out, "3 open edge");
  expect_refused_without_output({input.string(), "-o", out.string(), "--stop-after", "grid"}, out, "--allow-open");
}

// The OBJ lines of an octahedron of the given radius centred at (x0, 0, 0), its vertex
// indices counted after `before` vertices of the file.
std::string octahedron_obj(double radius, double x0 = 0.0, int before = 0) {
  std::ostringstream obj;
  for (const auto& [x, y, z] : std::vector<std::array<double, 3>>{
           {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}})
    obj << "v " << x0 + radius * x << " " << radius * y << " " << radius * z << "\n";
  for (const auto& [a, b, c] : std::vector<std::array<int, 3>>{
           {1, 3, 5}, {3, 2, 5}, {2, 4, 5}, {4, 1, 5}, {3, 1, 6}, {2, 3, 6}, {4, 2, 6}, {1, 4, 6}})
    obj << "f " << before + a << " " << before + b << " " << before + c << "\n";
  return obj.str();
}

// A part far smaller than the finest edge gets no tet: said in a warning and in the report.
TEST(MeshCommand, LostPartIsNamedInAWarningAndTheReport) {
  const ScratchDir dir("lost");
  // A unit octahedron, and a tiny one 3 away (its faces index the file's vertices 7..12).
  const std::string obj = octahedron_obj(1.0) + octahedron_obj(0.001, 3.0, 6);
  const auto input = dir.write("two.obj", obj);
  const auto out = dir.file("out.msh");
  const auto report_path = dir.file("report.json");
  const ProcessResult result =
      run_tetpress({input.string(), "-o", out.string(), "-e", "5%", "--report", report_path.string()});
  ASSERT_EQ(result.exit_status, 0) << result.err;
  EXPECT_NE(result.err.find("1 of its 2 connected surfaces (8 triangles"), std::string::npos) << result.err;
  const nlohmann::json report = nlohmann::json::parse(slurp(report_path));
  EXPECT_EQ(report["fidelity"]["input_parts"].get<int>(), 2);
  EXPECT_EQ(report["fidelity"]["lost_parts"]["count"].get<int>(), 1);
  EXPECT_EQ(report["fidelity"]["lost_parts"]["triangles"].get<int>(), 8);
  EXPECT_NEAR(report["fidelity"]["lost_parts"]["largest_extent"].get<double>(), 0.002 * std::sqrt(3.0), 1e-9);
}

// The OBJ lines of a sphere of the given radius centred at (x0, 0, 0) (`rings` rings of
// 2 * rings segments, poles included), its vertex indices counted after `before` vertices.
std::string sphere_obj(double radius, double x0, int before, int rings) {
  std::ostringstream obj;
  const int segments = 2 * rings;
  obj << "v " << x0 << " 0 " << radius << "\n"
      << "v " << x0 << " 0 " << -radius << "\n";
  for (int r = 1; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const double theta = std::numbers::pi * r / rings, phi = 2.0 * std::numbers::pi * s / segments;
      obj << "v " << x0 + radius * std::sin(theta) * std::cos(phi) << " "
          << radius * std::sin(theta) * std::sin(phi) << " " << radius * std::cos(theta) << "\n";
    }
  const auto ring_vertex = [&](int r, int s) { return before + 3 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) {
    obj << "f " << before + 1 << " " << ring_vertex(1, s) << " " << ring_vertex(1, s + 1) << "\n";
    obj << "f " << before + 2 << " " << ring_vertex(rings - 1, s + 1) << " " << ring_vertex(rings - 1, s)
        << "\n";
    for (int r = 1; r + 1 < rings; ++r) {
      obj << "f " << ring_vertex(r, s) << " " << ring_vertex(r + 1, s) << " " << ring_vertex(r + 1, s + 1)
          << "\n";
      obj << "f " << ring_vertex(r, s) << " " << ring_vertex(r + 1, s + 1) << " " << ring_vertex(r, s + 1)
          << "\n";
    }
  }
  return obj.str();
}

// Two overlapping spheres in one file, meshed as their union: the parts of each inside the
// other lie deep inside the solid, so the distance from the whole input to the mesh says little;
// the report and the summary also give it against the input without those triangles. Its input
// -> solid-surface figure is the pipeline's focus check's (nothing far: no focus), the same
// as the report measures itself without that check (--focus-levels 0).
TEST(MeshCommand, SelfIntersectingUnionIsMeasuredAgainstTheSolidsSurface) {
  const ScratchDir dir("union");
  constexpr int kRings = 16;
  const int per_sphere = 2 + (kRings - 1) * 2 * kRings;
  const auto input =
      dir.write("two.obj", sphere_obj(1.0, 0.0, 0, kRings) + sphere_obj(1.0, 1.0, per_sphere, kRings));
  const auto report_path = dir.file("report.json");
  const ProcessResult result = run_tetpress({input.string(), "-o", dir.file("out.msh").string(), "-e", "5%",
                                             "--allow-self-intersections", "--report", report_path.string()});
  ASSERT_EQ(result.exit_status, 0) << result.err;
  EXPECT_NE(result.err.find("to the solid's surface (the input without the"), std::string::npos)
      << result.err;
  const nlohmann::json report = nlohmann::json::parse(slurp(report_path));
  const double edge = report["options"]["finest_edge_length"].get<double>();
  const int64_t internal = report["winding_solid"]["internal_triangles"].get<int64_t>();
  EXPECT_GT(internal, 0);
  const nlohmann::json& solid = report["fidelity"]["solid_surface"];
  ASSERT_TRUE(solid.is_object());
  EXPECT_EQ(solid["internal_triangles_left_out"].get<int64_t>(), internal);
  // The triangles across the circle where the spheres meet are measured point by point.
  EXPECT_GT(solid["crossing_triangles_pointwise"].get<int64_t>(), 0);
  // The inner caps lie up to about 0.5 inside the union; the surface of the solid is followed.
  EXPECT_GT(report["fidelity"]["input_to_mesh"]["max"].get<double>(), 0.3);
  EXPECT_LT(solid["input_to_mesh"]["max"].get<double>(), 2.0 * edge);
  EXPECT_LT(solid["hausdorff_over_finest_edge"].get<double>(), 2.0);
  EXPECT_EQ(report["winding_solid"]["focus_triangles"].get<int64_t>(), 0);
  const auto unfocused_path = dir.file("unfocused.json");
  const ProcessResult unfocused =
      run_tetpress({input.string(), "-o", dir.file("unfocused.msh").string(), "-e", "5%", "--allow-self-intersections",
                    "--focus-levels", "0", "--report", unfocused_path.string()});
  ASSERT_EQ(unfocused.exit_status, 0) << unfocused.err;
  const nlohmann::json again = nlohmann::json::parse(slurp(unfocused_path));
  EXPECT_EQ(again["quality"]["tets"], report["quality"]["tets"]);
  EXPECT_TRUE(report["seconds"].contains("focus check"));
  EXPECT_FALSE(again["seconds"].contains("focus check"));
  for (const char* key : {"max", "mean", "samples"})
    EXPECT_EQ(again["fidelity"]["solid_surface"]["input_to_mesh"][key], solid["input_to_mesh"][key]) << key;
  EXPECT_EQ(again["fidelity"]["solid_surface"]["mesh_to_input"], solid["mesh_to_input"]);
}

// A region far smaller than the finest edge inside another gets no tet: no part is lost
// (the other's tets are around it), but its volume is, and a warning names it.
TEST(MeshCommand, RegionOffInVolumeIsNamedInAWarning) {
  const ScratchDir dir("lost-region");
  const auto outer = dir.write("outer.obj", octahedron_obj(1.0));
  const auto speck = dir.write("speck.obj", octahedron_obj(0.001));
  const ProcessResult result =
      run_tetpress({outer.string(), speck.string(), "-o", dir.file("out.msh").string(), "-e", "5%"});
  ASSERT_EQ(result.exit_status, 0) << result.err;
  EXPECT_NE(result.err.find("region(s) off by more than 1% in volume: speck got no tet"), std::string::npos)
      << result.err;
  EXPECT_EQ(result.err.find("outer got no tet"), std::string::npos) << result.err;
}

// One region: the improvement's polish by default (the rounds again below 28.5 degrees, so a
// max dihedral near 123), without it with --no-polish (spot -l 11: 28.54 / 122.98 and
// 27.50 / 124.99 degrees).
TEST(MeshCommand, NoPolishSkipsTheImprovementsPolish) {
  const ScratchDir dir("polish");
  const std::string spot = data_dir + "/single/spot.obj";
  nlohmann::json reports[2];
  for (const bool polish : {true, false}) {
    std::vector<std::string> args{spot, "-o",       dir.file("m.msh").string(), "-l", "11",
                                  "-q", "--report", dir.file("r.json").string()};
    if (!polish) args.push_back("--no-polish");
    const ProcessResult run = run_tetpress(args);
    ASSERT_EQ(run.exit_status, 0) << run.err;
    reports[polish ? 0 : 1] = nlohmann::json::parse(slurp(dir.file("r.json")));
  }
  const nlohmann::json& polished = reports[0];
  const nlohmann::json& plain = reports[1];
  EXPECT_EQ(polished["improve"]["polish_target_deg"], 28.5);
  EXPECT_EQ(plain["improve"]["polish_target_deg"], 0.0);
  EXPECT_GT(polished["improve"]["rounds"].get<int>(), plain["improve"]["rounds"].get<int>());
  EXPECT_LT(polished["quality"]["max_dihedral_deg"].get<double>(), 123.5);
  EXPECT_GT(plain["quality"]["max_dihedral_deg"].get<double>(), 124.5);
  EXPECT_GE(polished["quality"]["min_dihedral_deg"].get<double>(),
            plain["quality"]["min_dihedral_deg"].get<double>());
}

TEST(MeshCommand, BadInputLeavesNoOutputFile) {
  const ScratchDir dir("bad");
  const auto input = dir.write("bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  const auto out = dir.file("out.msh");
  expect_refused_without_output({input.string(), "-o", out.string(), "--stop-after", "grid"}, out, input.string());
}

TEST(MeshCommand, BadUsageExitsWithTwo) {
  const ScratchDir dir("usage");
  const std::string spot = data_dir + "/single/spot.obj";
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{spot}, {"-o", dir.file("x.msh").string()}, {spot, "-o", dir.file("x.stl").string()},
        {spot, "-o", dir.file("x.msh").string(), "-l", "3", "-e", "1%"},
        {spot, "-o", dir.file("x.msh").string(), "-e", "-1"},
        {spot, "-o", dir.file("x.msh").string(), "--stop-after", "nowhere"},
        {spot, "-o", (dir.path() / "no" / "such" / "x.msh").string()}, {"--no-such-flag"}}) {
    const ProcessResult result = run_tetpress(args);
    EXPECT_EQ(result.exit_status, 2) << args.back() << ": " << result.err;
    EXPECT_FALSE(result.err.empty());
  }
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.msh")));
}

}  // namespace
}  // namespace tetpress::testing
