// Bad input on the command line: each case exits with status 2, prints exactly one line on
// stderr naming the file, prints nothing on stdout, and never crashes.
#include <gtest/gtest.h>

#include <random>

#include "support/run_cli.hpp"

namespace tetpress::testing {
namespace {

const std::string data_dir = TETPRESS_DATA_DIR;

void expect_refused(const std::vector<std::string>& args, const std::string& must_name,
                    const std::string& must_say = "") {
  const ProcessResult result = run_tetpress(args);
  EXPECT_EQ(result.exit_status, 2) << result.err;
  EXPECT_TRUE(result.out.empty()) << result.out;
  ASSERT_FALSE(result.err.empty());
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
  EXPECT_NE(result.err.find(must_name), std::string::npos) << result.err;
  if (!must_say.empty()) {
    EXPECT_NE(result.err.find(must_say), std::string::npos) << result.err;
  }
}

void expect_info_refuses(const ScratchDir& dir, const std::string& name, const std::string& content,
                         const std::string& must_say = "") {
  const auto path = dir.write(name, content);
  expect_refused({"info", path.string()}, path.string(), must_say);
}

const std::string tetrahedron_off =
    "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
const std::string tetrahedron_obj =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

TEST(BadInput, MissingFile) { expect_refused({"info", "/nonexistent/model.obj"}, "/nonexistent/model.obj"); }

TEST(BadInput, EmptyFileInEachFormat) {
  const ScratchDir dir("bad");
  for (const std::string ext : {"obj", "off", "stl", "ply", "msh", "json"}) {
    SCOPED_TRACE(ext);
    expect_info_refuses(dir, "empty." + ext, "");
  }
}

TEST(BadInput, RandomBytesInEachFormat) {
  const ScratchDir dir("bad");
  std::mt19937 random(7);
  std::string bytes(4096, '\0');
  for (char& c : bytes) c = static_cast<char>(random() & 0xff);
  for (const std::string ext : {"obj", "off", "stl", "ply", "msh", "json"}) {
    SCOPED_TRACE(ext);
    expect_info_refuses(dir, "random." + ext, bytes);
  }
}

TEST(BadInput, TextThatIsNotAMesh) {
  const ScratchDir dir("bad");
  const std::string prose = "This is not a mesh.\nIt is a short note about meshes.\n";
  for (const std::string ext : {"obj", "off", "stl", "ply", "msh", "json"}) {
    SCOPED_TRACE(ext);
    expect_info_refuses(dir, "prose." + ext, prose);
  }
}

TEST(BadInput, UnknownExtension) {
  const ScratchDir dir("bad");
  expect_info_refuses(dir, "model.xyz", tetrahedron_obj);
}

TEST(BadInput, NanAndInfCoordinates) {
  const ScratchDir dir("bad");
  // The readers that know the line name it; the others' vertices are counted from 0.
  expect_info_refuses(dir, "nan.obj",
                      "v 0 0 0\nv nan 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
                      "nan.obj:2: vertex coordinate 'nan' is not finite");
  expect_info_refuses(dir, "inf.off",
                      "OFF\n4 4 0\n0 0 0\n1 0 0\n0 inf 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
                      "inf.off:5: vertex coordinate 'inf' is not finite");
  expect_info_refuses(
      dir, "nan.stl",
      "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\nvertex 0 1 0\nendloop\n"
      "endfacet\nendsolid s\n",
      "vertex 1 (counting from 0) has a non-finite coordinate");
}

TEST(BadInput, FaceIndexOutOfRange) {
  const ScratchDir dir("bad");
  expect_info_refuses(dir, "positive.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  expect_info_refuses(dir, "negative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -9\n");
  expect_info_refuses(dir, "zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  expect_info_refuses(dir, "positive.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  expect_info_refuses(dir, "negative.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n");
}

TEST(BadInput, TruncatedFileInEachFormat) {
  const ScratchDir dir("bad");
  expect_info_refuses(dir, "cut.off", tetrahedron_off.substr(0, tetrahedron_off.size() - 12));
  const std::string spot = slurp(data_dir + "/single/spot.obj");
  // An OBJ cut in the middle of a face line refers to a vertex with a half-written index or
  // leaves a face with fewer than three vertices; cut in the vertex list, faces are missing.
  expect_info_refuses(dir, "cut.obj", spot.substr(0, spot.rfind("\nf ") + 4));
  const std::string msh = slurp(data_dir + "/multi/nested_spheres/nested_spheres.msh");
  expect_info_refuses(dir, "cut.msh", msh.substr(0, msh.size() / 2));
  // Binary STL: header, a count of 4 triangles, but only 2 of them present.
  std::string stl(80, ' ');
  const uint32_t count = 4;
  stl.append(reinterpret_cast<const char*>(&count), 4);
  stl.append(100, '\0');
  expect_info_refuses(dir, "cut.stl", stl);
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n";
  expect_info_refuses(dir, "cut.ply", ply);
}

TEST(BadInput, HeaderCountLargerThanTheFile) {
  const ScratchDir dir("bad");
  expect_info_refuses(dir, "huge.off", "OFF\n1000000000000 1000000000000 0\n0 0 0\n");
  expect_info_refuses(dir, "huge.ply",
                      "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
                      "property float y\nproperty float z\nelement face 4000000000\n"
                      "property list uchar int vertex_indices\nend_header\n");
  std::string stl(80, ' ');
  const uint32_t count = 0xffffffffu;
  stl.append(reinterpret_cast<const char*>(&count), 4);
  expect_info_refuses(dir, "huge.stl", stl);
  expect_info_refuses(dir, "huge.msh",
                      "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 1000000000000 1 1000000000000\n"
                      "2 1 0 1000000000000\n1\n$EndNodes\n");
}

TEST(BadInput, ZeroAreaTrianglesOnly) {
  const ScratchDir dir("bad");
  expect_info_refuses(dir, "flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3\nf 2 3 4\nf 1 3 4\n",
                      "zero area");
}

TEST(BadInput, PatchManifestWithBadJson) {
  const ScratchDir dir("bad");
  expect_info_refuses(dir, "bad.json", "{\"regions\": {\"1\": \"a\"}, \"patches\": [");
}

TEST(BadInput, PatchManifestWithAMissingPatchFile) {
  const ScratchDir dir("bad");
  expect_info_refuses(dir, "missing.json",
                      R"({"regions": {"1": "a"}, "patches": [{"file": "nowhere.off", "regions": [1, 0]}]})",
                      "nowhere.off");
}

TEST(BadInput, PatchManifestWithTheSameRegionOnBothSides) {
  const ScratchDir dir("bad");
  dir.write("tet.off", tetrahedron_off);
  expect_info_refuses(dir, "same.json",
                      R"({"regions": {"1": "a"}, "patches": [{"file": "tet.off", "regions": [1, 1]}]})");
}

// A resolution at which the model is too thin for any grid vertex to be enveloped: a box of
// 12 triangles, 10 x 0.1 x 0.1 (finest edge 0.31 at level 10). A usage error that names the
// file and a level that would do; no output file. (From -l 11 on it is meshed.)
TEST(BadInput, ModelTooThinForTheLevel) {
  const ScratchDir dir("bad");
  const auto path = dir.write("needle.obj",
                              "v 0 0 0\nv 10 0 0\nv 0 0.1 0\nv 10 0.1 0\nv 0 0 0.1\nv 10 0 0.1\nv 0 0.1 0.1\n"
                              "v 10 0.1 0.1\nf 1 3 4\nf 1 4 2\nf 5 6 8\nf 5 8 7\nf 1 2 6\nf 1 6 5\nf 3 7 8\n"
                              "f 3 8 4\nf 1 5 7\nf 1 7 3\nf 2 4 8\nf 2 8 6\n");
  const auto out = dir.file("needle.msh");
  expect_refused({path.string(), "-l", "10", "-q", "-o", out.string()}, path.string(), "-l 11 or finer");
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace tetpress::testing
