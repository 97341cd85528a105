// Writers read back by independent readers: every format through meshio, MSH and Medit also
// through gmsh, all through ../shared/tools/tetquality; plus dispatch errors and atomic writes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tetpress/errors.hpp"
#include "tetpress/writers.hpp"
#include "writers/fixtures.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace tetpress {
namespace {

const char* const kPython = "/usr/bin/python3";

// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            (std::string("tetpress_writers_") + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string quote(const std::string& s) {
  return "'" + s + "'";
}

// Runs a command, returns its stdout; fails the test (with stderr) on a nonzero status.
std::string run(const std::string& command, const fs::path& err_file) {
  std::string out;
  FILE* p = ::popen((command + " 2>" + quote(err_file.string())).c_str(), "r");
  if (p == nullptr) {
    ADD_FAILURE() << "cannot run " << command;
    return out;
  }
  char buf[1 << 16];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = ::pclose(p);
  if (status != 0) {
    std::ifstream e(err_file);
    std::stringstream ss;
    ss << e.rdbuf();
    ADD_FAILURE() << "command failed (status " << status << "): " << command << "\n" << ss.str();
  }
  return out;
}

json run_json(const std::string& command, const fs::path& err_file) {
  const std::string out = run(command, err_file);
  try {
    return json::parse(out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not JSON from " << command << ": " << e.what() << "\n" << out.substr(0, 500);
    return json::object();
  }
}

struct FormatCase {
  std::string file;
  WriteOptions options;
  bool gmsh;       // gmsh reads it (MSH, Medit)
  bool triangles;  // carries the boundary/interface triangles readable by meshio
  bool physical;   // MSH: named physical groups
};

std::vector<FormatCase> format_cases() {
  WriteOptions msh41_bin;
  msh41_bin.binary = true;
  WriteOptions msh22;
  msh22.msh_version = "2.2";
  WriteOptions msh22_bin = msh22;
  msh22_bin.binary = true;
  return {{"m41.msh", {}, true, true, true},    {"m41b.msh", msh41_bin, true, true, true},
          {"m22.msh", msh22, true, true, true}, {"m22b.msh", msh22_bin, true, true, true},
          {"m.mesh", {}, true, true, false},    {"m.vtu", {}, false, false, false},
          {"m.node", {}, false, false, false}};
}

TetMesh two_region_mesh(int n, double perturb) {
  TetMesh m = test::kuhn_grid(n, perturb, 11);
  m.region_names[1] = "left";  // region 2 stays unnamed: "region 2"
  std::vector<int32_t> level(m.tets.size());
  for (std::size_t i = 0; i < level.size(); ++i) level[i] = static_cast<int32_t>(i % 7);
  m.int_cell_data.emplace_back("level", std::move(level));
  return m;
}

// Writes every format and checks each file against the mesh with meshio, gmsh, tetquality.
void check_all_formats(const TetMesh& mesh, const fs::path& dir) {
  const QualitySummary q = summarize_quality(mesh);
  ASSERT_EQ(q.n_nonpositive, 0) << "test mesh must be positively oriented";
  const std::vector<FacePatch> patches = boundary_faces(mesh);
  int64_t level_sum = 0;
  for (const int32_t l : mesh.int_cell_data[0].second) level_sum += l;
  std::map<int32_t, int64_t> region_tets;
  for (const auto& r : q.regions) region_tets[r.region] = r.tets;
  std::size_t hull = 0, interface = 0;
  for (const auto& p : patches) (p.b == 0 ? hull : interface) += p.triangles.size();

  std::string files;
  for (const auto& c : format_cases()) {
    write_tet_mesh(dir / c.file, mesh, c.options);
    files += " " + quote((dir / c.file).string());
  }
  const fs::path err = dir / "stderr.txt";
  const json facts = run_json(
      std::string(kPython) + " " + quote(TETPRESS_SOURCE_DIR "/tests/writers/readback.py") + files, err);
  for (const auto& c : format_cases()) {
    SCOPED_TRACE(c.file);
    const std::string path = (dir / c.file).string();
    ASSERT_TRUE(facts.contains(path));
    const json& mi = facts[path]["meshio"];
    EXPECT_EQ(mi["n_points"], mesh.vertices.size());
    EXPECT_EQ(mi["n_tets"], mesh.tets.size());
    EXPECT_GT(mi["min_volume6"].get<double>(), 0.0);
    for (const auto& r : q.regions) {
      const std::string key = std::to_string(r.region);
      EXPECT_EQ(mi["regions"][key], r.tets);
      EXPECT_NEAR(mi["region_volume"][key].get<double>(), r.volume, 1e-9 * q.total_volume);
    }
    EXPECT_EQ(mi["regions"].size(), q.regions.size());
    if (c.file != "m41.msh" && c.file != "m41b.msh") {  // 4.1 groups tets per region
      for (std::size_t t = 0; t < mi["first_labels"].size(); ++t) {
        EXPECT_EQ(mi["first_labels"][t], mesh.tet_region[t]);
      }
    }
    if (c.triangles) {
      const json& tris = mi["triangles"];
      ASSERT_EQ(tris.size(), patches.size());
      for (std::size_t p = 0; p < patches.size(); ++p) {
        const json& t = tris[std::to_string(p + 1)];
        EXPECT_EQ(t["count"], patches[p].triangles.size());
        Vec3 sum{};
        for (const auto& tri : patches[p].triangles) {
          sum +=
              0.5 * triangle_area_vector(mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]]);
        }
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(t["area_sum"][k].get<double>(), sum[k], 1e-9);
      }
    }
    if (c.physical) {
      const json& names = mi["physical_names"];
      EXPECT_EQ(names["left"], json::array({1, 3}));
      EXPECT_EQ(names["region 2"], json::array({2, 3}));
      EXPECT_EQ(names["exterior|left"], json::array({1, 2}));
      EXPECT_EQ(names["exterior|region 2"], json::array({2, 2}));
      EXPECT_EQ(names["left|region 2"], json::array({3, 2}));
    }
    if (c.file == "m.vtu") {
      EXPECT_EQ(mi["cell_data"]["region"], "int32");
      EXPECT_EQ(mi["cell_data"]["min_dihedral"], "float64");
      EXPECT_EQ(mi["cell_data"]["level"], "int32");
      EXPECT_EQ(mi["min_dihedral_min"].get<double>(), q.min_dihedral_deg);
      EXPECT_EQ(mi["level_sum"], level_sum);
    }
    if (c.file == "m.node") {
      const json& face = facts[path]["face"];
      EXPECT_EQ(face["header"], json::array({std::to_string(hull + interface), "1"}));
      EXPECT_EQ(face["first_index"], 1);
      ASSERT_EQ(face["triangles"].size(), patches.size());
      for (std::size_t p = 0; p < patches.size(); ++p) {
        EXPECT_EQ(face["triangles"][std::to_string(p + 1)]["count"], patches[p].triangles.size());
      }
    }
    if (c.gmsh) {
      const json& g = facts[path]["gmsh"];
      EXPECT_EQ(g["n_nodes"], mesh.vertices.size());
      EXPECT_GT(g["min_volume6"].get<double>(), 0.0);
      for (const auto& r : q.regions) {
        EXPECT_EQ(g["tets_per_volume"][std::to_string(r.region)], r.tets);
      }
      if (c.physical) {
        const json& groups = g["groups"];
        EXPECT_EQ(groups.size(), q.regions.size() + patches.size());
        for (const auto& r : q.regions) {
          EXPECT_EQ(groups["3:" + std::to_string(r.region)],
                    json::array({region_name(mesh, r.region), r.tets}));
        }
        for (std::size_t p = 0; p < patches.size(); ++p) {
          EXPECT_EQ(groups["2:" + std::to_string(p + 1)],
                    json::array({patch_name(mesh, patches[p]), patches[p].triangles.size()}));
        }
      }
      if (c.file == "m41.msh" || c.file == "m41b.msh") {
        // Signed bounding surfaces: + where the region is a (normals point out of it).
        for (const auto& r : q.regions) {
          std::vector<int> expected;
          for (std::size_t p = 0; p < patches.size(); ++p) {
            if (patches[p].a == r.region) expected.push_back(static_cast<int>(p + 1));
            if (patches[p].b == r.region) expected.push_back(-static_cast<int>(p + 1));
          }
          std::sort(expected.begin(), expected.end());
          EXPECT_EQ(g["bounding_surfaces"][std::to_string(r.region)], json(expected));
        }
      }
    }

    // The independent evaluator.
    const json tq = run_json(quote(TETPRESS_TETQUALITY) + " --orientation positive " + quote(path), err);
    EXPECT_EQ(tq["n_tets"], mesh.tets.size());
    EXPECT_EQ(tq["n_vertices"], mesh.vertices.size());
    EXPECT_EQ(tq["n_inverted"], 0);
    EXPECT_EQ(tq["n_zero_volume"], 0);
    EXPECT_EQ(tq["n_inverted"], q.n_inverted);
    EXPECT_EQ(tq["n_duplicate_tets"], 0);
    EXPECT_EQ(tq["n_unreferenced_vertices"], 0);
    EXPECT_EQ(tq["n_faces_shared_by_more_than_two_tets"], 0);
    EXPECT_EQ(tq["n_folded_faces"], 0);
    EXPECT_EQ(tq["n_exterior_boundary_edges_not_shared_by_two_faces"], 0);
    EXPECT_EQ(tq["n_boundary_faces"], hull);
    EXPECT_EQ(tq["n_interface_faces"], interface);
    EXPECT_NEAR(tq["min_dihedral_deg"].get<double>(), q.min_dihedral_deg, 0.01);
    EXPECT_NEAR(tq["max_dihedral_deg"].get<double>(), q.max_dihedral_deg, 0.01);
    // Same formulas in double: agreement far tighter than the 0.01 degree required.
    EXPECT_NEAR(tq["min_dihedral_deg"].get<double>(), q.min_dihedral_deg, 1e-9);
    EXPECT_NEAR(tq["max_dihedral_deg"].get<double>(), q.max_dihedral_deg, 1e-9);
    EXPECT_NEAR(tq["min_radius_ratio"].get<double>(), q.min_radius_ratio, 1e-12);
    EXPECT_NEAR(tq["mean_radius_ratio"].get<double>(), q.mean_radius_ratio, 1e-12);
    EXPECT_NEAR(tq["total_volume"].get<double>(), q.total_volume, 1e-9 * q.total_volume);
    EXPECT_NEAR(tq["pct_min_dihedral_below_20"].get<double>(),
                100.0 * static_cast<double>(q.n_min_dihedral_below[3]) / static_cast<double>(q.n_tets), 1e-9);
    for (const auto& r : q.regions) {
      EXPECT_EQ(tq["regions"][std::to_string(r.region)], r.tets);
    }
  }
}

TEST(Writers, SmallTwoRegionGridReadBackByMeshioGmshTetquality) {
  TempDir dir;
  const TetMesh mesh = two_region_mesh(2, 0.0);  // 48 tets, 24 per region
  ASSERT_EQ(mesh.tets.size(), 48u);
  check_all_formats(mesh, dir.path());
}

TEST(Writers, PerturbedGridOf100kTetsReadBack) {
  TempDir dir;
  const TetMesh mesh = two_region_mesh(26, 0.12);  // 105456 tets
  ASSERT_EQ(mesh.tets.size(), 105456u);
  check_all_formats(mesh, dir.path());
}

TEST(Writers, OutputIsDeterministic) {
  TempDir dir;
  const TetMesh mesh = two_region_mesh(5, 0.1);
  for (const auto& c : format_cases()) {
    write_tet_mesh(dir.path() / ("a_" + c.file), mesh, c.options);
    write_tet_mesh(dir.path() / ("b_" + c.file), mesh, c.options);
    std::ifstream a(dir.path() / ("a_" + c.file), std::ios::binary);
    std::ifstream b(dir.path() / ("b_" + c.file), std::ios::binary);
    const std::string sa((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
    const std::string sb((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
    EXPECT_FALSE(sa.empty());
    EXPECT_EQ(sa, sb) << c.file;
  }
}

// The boundary faces a caller found already (WriteOptions::boundary) are what the writer
// would find: the same bytes in every format; and they are what it writes (an emptied patch
// list leaves the MSH with volumes only).
TEST(Writers, GivenBoundaryFacesAreWrittenAsFound) {
  TempDir dir;
  const TetMesh mesh = two_region_mesh(5, 0.1);
  const std::vector<FacePatch> boundary = boundary_faces(mesh);
  const auto read = [](const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  for (const auto& c : format_cases()) {
    WriteOptions given = c.options;
    given.boundary = &boundary;
    write_tet_mesh(dir.path() / ("a_" + c.file), mesh, c.options);
    write_tet_mesh(dir.path() / ("b_" + c.file), mesh, given);
    EXPECT_EQ(read(dir.path() / ("a_" + c.file)), read(dir.path() / ("b_" + c.file))) << c.file;
  }
  const std::vector<FacePatch> none;
  WriteOptions empty;
  empty.boundary = &none;
  write_tet_mesh(dir.path() / "none.msh", mesh, empty);
  WriteOptions volumes;
  volumes.write_boundary = false;
  write_tet_mesh(dir.path() / "volumes.msh", mesh, volumes);
  EXPECT_EQ(read(dir.path() / "none.msh"), read(dir.path() / "volumes.msh"));
}

TEST(Writers, TetgenWritesNodeEleFaceFromTheBaseName) {
  TempDir dir;
  const TetMesh mesh = two_region_mesh(2, 0.0);
  write_tet_mesh(dir.path() / "x.ele", mesh, {});
  EXPECT_TRUE(fs::exists(dir.path() / "x.node"));
  EXPECT_TRUE(fs::exists(dir.path() / "x.ele"));
  EXPECT_TRUE(fs::exists(dir.path() / "x.face"));
  std::ifstream ele(dir.path() / "x.ele");
  std::string header;
  std::getline(ele, header);
  EXPECT_EQ(header, "48  4  1");
  std::string first;
  std::getline(ele, first);
  EXPECT_EQ(first.substr(0, 8), "    1   ");  // TetGen's "%5d   " numbering from 1
  WriteOptions no_faces;
  no_faces.write_boundary = false;
  write_tet_mesh(dir.path() / "y.node", mesh, no_faces);
  EXPECT_TRUE(fs::exists(dir.path() / "y.ele"));
  EXPECT_FALSE(fs::exists(dir.path() / "y.face"));
}

TEST(Writers, WithoutBoundaryTrianglesMshHasOnlyVolumes) {
  TempDir dir;
  const TetMesh mesh = two_region_mesh(2, 0.0);
  WriteOptions opt;
  opt.write_boundary = false;
  write_tet_mesh(dir.path() / "v.msh", mesh, opt);
  std::ifstream f(dir.path() / "v.msh");
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_NE(ss.str().find("$Entities\n0 0 0 2\n"), std::string::npos);
  EXPECT_EQ(ss.str().find("|"), std::string::npos);
}

TEST(Writers, UnknownExtensionAndVersionAreInvalidInput) {
  TempDir dir;
  const TetMesh mesh = two_region_mesh(1, 0.0);
  try {
    write_tet_mesh(dir.path() / "x.stl", mesh, {});
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("x.stl"), std::string::npos) << what;
    for (const char* ext : {".msh", ".mesh", ".vtu", ".node", ".ele"}) {
      EXPECT_NE(what.find(ext), std::string::npos) << what;
    }
  }
  WriteOptions bad;
  bad.msh_version = "3.0";
  EXPECT_THROW(write_tet_mesh(dir.path() / "x.msh", mesh, bad), InvalidInput);
  TetMesh broken = mesh;
  broken.tet_region[0] = 0;
  EXPECT_THROW(write_tet_mesh(dir.path() / "x.msh", broken, {}), InvalidInput);
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(Writers, MissingDirectoryIsIoErrorAndLeavesNothing) {
  TempDir dir;
  const TetMesh mesh = two_region_mesh(1, 0.0);
  const fs::path target = dir.path() / "no_such_dir" / "x.vtu";
  try {
    write_tet_mesh(target, mesh, {});
    FAIL() << "no exception";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_empty(dir.path()));
  EXPECT_THROW(write_tet_mesh(dir.path() / "nope" / "x.node", mesh, {}), IoError);
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(Writers, ExistingFileIsReplacedOnlyOnSuccess) {
  TempDir dir;
  const TetMesh mesh = two_region_mesh(1, 0.0);
  const fs::path target = dir.path() / "x.mesh";
  { std::ofstream(target) << "old contents\n"; }
  TetMesh broken = mesh;
  broken.tets[0][0] = 1000;
  EXPECT_THROW(write_tet_mesh(target, broken, {}), InvalidInput);
  {
    std::ifstream f(target);
    std::string line;
    std::getline(f, line);
    EXPECT_EQ(line, "old contents");
  }
  // A failure while committing (the target is a non-empty directory): IoError, the directory
  // stays, no temporary file is left.
  const fs::path blocked = dir.path() / "blocked.msh";
  fs::create_directories(blocked / "inside");
  EXPECT_THROW(write_tet_mesh(blocked, mesh, {}), IoError);
  EXPECT_TRUE(fs::is_directory(blocked / "inside"));
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 2u);  // x.mesh and blocked.msh
  write_tet_mesh(target, mesh, {});
  std::ifstream f(target);
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "MeshVersionFormatted 2");
}

}  // namespace
}  // namespace tetpress
