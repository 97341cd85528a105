// Unit tests of the OBJ, OFF, STL and PLY readers on tiny hand-written files (every variant),
// and of their errors on bad input (each must be InvalidInput naming the file and the problem).
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "surface_test_util.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/io.hpp"

namespace tetpress {
namespace {

using test::append_raw;
using test::expect_mesh;
using test::tetrahedron;
using test::write_file;

using Reader = SurfaceMesh (*)(const std::filesystem::path&);

SurfaceMesh read_text(Reader reader, const std::string& name, std::string_view content) {
  return reader(write_file(name, content));
}

// Expects InvalidInput whose message names the file and contains `needle`.
void expect_invalid(Reader reader, const std::string& name, std::string_view content,
                    std::string_view needle) {
  const std::filesystem::path path = write_file(name, content);
  try {
    reader(path);
    ADD_FAILURE() << name << ": read succeeded, expected InvalidInput with '" << needle << "'";
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << name << ": '" << what << "' lacks '" << needle << "'";
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

const std::vector<Vec3> kQuadVertices{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
const std::vector<Triangle> kQuadTriangles{{0, 1, 2}, {0, 2, 3}};

// ---------------------------------------------------------------- OBJ

TEST(ReadObj, TetrahedronWithIgnoredStatements) {
  const std::string text =
      "# a comment\nmtllib tet.mtl\no tet\ng group\ns 1\n"
      "v 0 0 0 1.0\n"          // optional w
      "v 1 0 0 0.5 0.5 0.5\n"  // vertex colour
      "vt 0.5 0.5\nvn 0 0 1\n"
      "v 0.0 1e0 0\n"
      "  v\t0 0 +1   # trailing comment\n"
      "usemtl red\n"
      "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
      "l 1 2\n";
  expect_mesh(read_text(read_obj, "tet.obj", text), tetrahedron());
}

TEST(ReadObj, SlashFormsAndNegativeIndices) {
  const std::string text =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n"
      "f 1/1 3/3 2/2\n"
      "f 1//1 2//1 4//1\n"
      "f 1/1/1 4/2/1 3/3/1\n"
      "f -3/-1/-1 -2 -1//-1\n";
  expect_mesh(read_text(read_obj, "slash.obj", text), tetrahedron());
}

TEST(ReadObj, NegativeIndicesAreRelativeToTheVerticesSoFar) {
  // The face refers to the three vertices just before it, not to the last ones of the file.
  const std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 5 5 5\n";
  expect_mesh(read_text(read_obj, "relative.obj", text), {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}},
              {{0, 1, 2}});
}

TEST(ReadObj, QuadIsFanTriangulated) {
  const std::string text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
  expect_mesh(read_text(read_obj, "quad.obj", text), kQuadVertices, kQuadTriangles);
}

TEST(ReadObj, PentagonFan) {
  const std::string text = "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\n";
  const SurfaceMesh mesh = read_text(read_obj, "pentagon.obj", text);
  expect_mesh(mesh, mesh.vertices, {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}});
}

TEST(ReadObj, CrlfContinuationsAndForwardReferences) {
  const std::string text = "f 1 2 \\\r\n 3 4\r\nv 0 0 0\r\nv 1 0 0\r\nv 1 1 \\\n 0\r\nv 0 1 0";
  expect_mesh(read_text(read_obj, "crlf.obj", text), kQuadVertices, kQuadTriangles);
}

// OBJ and OFF name the line of a NaN or infinite coordinate (the validator catches those of
// the other formats, by vertex number).
TEST(ReadObj, NanAndInfAreRefusedWithTheirLine) {
  expect_invalid(read_obj, "nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
                 ":2: vertex coordinate 'nan' is not finite");
  expect_invalid(read_obj, "inf.obj", "v 0 0 0\nv 1 0 0\nv 0 1 -inf\nf 1 2 3\n",
                 ":3: vertex coordinate '-inf' is not finite");
  expect_invalid(read_off, "nan.off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 nan 0\n3 0 1 2\n",
                 ":4: vertex coordinate 'nan' is not finite");
}

TEST(ReadObj, BadInput) {
  expect_invalid(read_obj, "empty.obj", "", "empty file");
  expect_invalid(read_obj, "novertexface.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no triangles");
  expect_invalid(read_obj, "text.obj", "hello world\nthis is not a mesh\n", "no triangles");
  expect_invalid(read_obj, "zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", ":4: vertex index 0");
  expect_invalid(read_obj, "range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n",
                 ":5: vertex index 4 out of range (3 vertices)");
  expect_invalid(read_obj, "negrange.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n",
                 ":4: relative vertex index -4 out of range");
  expect_invalid(read_obj, "huge.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n",
                 ":4: vertex index '99999999999999999999' out of range");
  expect_invalid(read_obj, "big.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3000000000\n", "out of range");
  expect_invalid(read_obj, "two.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", ":4: face with 2 vertices");
  expect_invalid(read_obj, "badnum.obj", "v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n",
                 ":2: bad vertex coordinate 'x'");
  expect_invalid(read_obj, "badnum2.obj", "v 0 0 0\nv 1 0.5.5 0\nv 0 1 0\nf 1 2 3\n",
                 ":2: bad vertex coordinate");
  expect_invalid(read_obj, "short.obj", "v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n", ":2: vertex with fewer than 3");
  expect_invalid(read_obj, "overflow.obj", "v 0 0 1e999\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
                 ":1: coordinate '1e999' out of range");
  expect_invalid(read_obj, "badidx.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2a 3\n",
                 ":4: bad vertex index '2a'");
  expect_invalid(read_obj, "truncated.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2", "face with 2 vertices");
  expect_invalid(read_obj, "binary.obj", std::string("\x7f\x45\x4c\x46\x02\x01\x01\0\0\0", 10),
                 "no triangles");
}

// ---------------------------------------------------------------- OFF

const std::string kOffTetBody = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

TEST(ReadOff, TetrahedronWithComments) {
  const std::string text =
      "# leading comment\nOFF\n# counts next\n4 4 6\n0 0 0 # origin\n1 0 0\n\n0 1 0\n0 0 1\n"
      "# faces\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  expect_mesh(read_text(read_off, "tet.off", text), tetrahedron());
}

TEST(ReadOff, CountsOnTheHeaderLineAndCrlf) {
  std::string text = "OFF 4 4 6\n" + kOffTetBody;
  expect_mesh(read_text(read_off, "sameline.off", text), tetrahedron());
  std::string crlf;
  for (const char c : text) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  expect_mesh(read_text(read_off, "crlf.off", crlf), tetrahedron());
  expect_mesh(read_text(read_off, "noedges.off", "OFF\n4 4\n" + kOffTetBody), tetrahedron());
}

TEST(ReadOff, ColoursAndNormalsIgnored) {
  const std::string coff =
      "COFF\n4 4 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n0 0 1 9 9 9 255\n"
      "3 0 2 1 255 0 0\n3 0 1 3 0.5 0.5 0.5 1\n3 0 3 2\n3 1 2 3 1 1 1\n";
  expect_mesh(read_text(read_off, "tet.coff", coff), tetrahedron());
  const std::string noff =
      "NOFF\n4 4 0\n0 0 0 -1 -1 -1\n1 0 0 1 0 0\n0 1 0 0 1 0\n0 0 1 0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 "
      "3\n";
  expect_mesh(read_text(read_off, "tet.noff", noff), tetrahedron());
  const std::string cnoff =
      "CNOFF 4 4 0\n0 0 0 0 0 1 1 1 1\n1 0 0 0 0 1 1 1 1\n0 1 0 0 0 1 1 1 1\n"
      "0 0 1 0 0 1 1 1 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  expect_mesh(read_text(read_off, "tet.cnoff", cnoff), tetrahedron());
}

TEST(ReadOff, QuadIsFanTriangulated) {
  const std::string text = "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
  expect_mesh(read_text(read_off, "quad.off", text), kQuadVertices, kQuadTriangles);
}

TEST(ReadOff, BadInput) {
  expect_invalid(read_off, "empty.off", "", "empty file");
  expect_invalid(read_off, "comments.off", "# nothing\n\n", "no OFF header");
  expect_invalid(read_off, "notoff.off", "PLY\n4 4 0\n", ":1: not an OFF file");
  expect_invalid(read_off, "4off.off", "4OFF\n1 1 0\n0 0 0 0\n", "only 3D");
  expect_invalid(read_off, "huge.off", "OFF\n1000000000000 4 0\n" + kOffTetBody,
                 ":2: vertex count 1000000000000 is too large");
  expect_invalid(read_off, "large.off", "OFF\n2000000000 4 0\n" + kOffTetBody,
                 ":2: header says 2000000000 vertices");
  expect_invalid(read_off, "manyfaces.off", "OFF\n4 1000000 0\n" + kOffTetBody, "needs at least");
  expect_invalid(read_off, "negative.off", "OFF\n-4 4 0\n" + kOffTetBody, "bad vertex count -4");
  expect_invalid(read_off, "nocounts.off", "OFF\n4\n" + kOffTetBody, ":2: expected the vertex, face");
  expect_invalid(read_off, "range.off",
                 "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 4\n3 0 3 2\n3 1 2 3\n",
                 ":8: face index 4 out of range (4 vertices)");
  expect_invalid(read_off, "negindex.off",
                 "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 -1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
                 ":7: face index -1 out of range");
  expect_invalid(read_off, "two.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n2 0 1\n# padding\n",
                 ":7: face 1 has 2 vertices");
  expect_invalid(read_off, "fewidx.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n4 0 1 2\n",
                 "fewer than its 4");
  expect_invalid(read_off, "badnum.off",
                 "OFF\n4 4 0\n0 0 0\n1 0 zero\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
                 ":4: bad vertex coordinate 'zero'");
  expect_invalid(read_off, "truncated.off",
                 "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2",
                 ":2: header says 4 vertices and 4 faces, which needs at least 55 bytes, but only 47 remain");
  expect_invalid(read_off, "truncated2.off",
                 "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2 # a long comment",
                 "unexpected end of file, expected face 4 of 4");
  expect_invalid(read_off, "nofaces.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", "no triangles");
  expect_invalid(read_off, "binary.off", "OFF BINARY\n", "binary OFF");
}

// ---------------------------------------------------------------- STL

const std::string kStlTetAscii =
    "solid tet made by hand\n"
    " facet normal 0 0 -1\n  outer loop\n   vertex 0 0 0\n   vertex 0 1 0\n   vertex 1 0 0\n  endloop\n "
    "endfacet\n"
    " facet normal 0 -1 0\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 0 1\n  endloop\n "
    "endfacet\n"
    " facet normal -1 0 0\n  outer loop\n   vertex 0 0 0\n   vertex 0 0 1\n   vertex 0 1 0\n  endloop\n "
    "endfacet\n"
    " facet normal 1 1 1\n  outer loop\n   vertex 1 0 0\n   vertex 0 1 0\n   vertex 0 0 1\n  endloop\n "
    "endfacet\n"
    "endsolid tet made by hand\n";

// Welding numbers the vertices in order of first appearance: 0, (0,1,0), (1,0,0), (0,0,1).
const std::vector<Vec3> kStlTetVertices{{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}};
const std::vector<Triangle> kStlTetTriangles{{0, 1, 2}, {0, 2, 3}, {0, 3, 1}, {2, 1, 3}};

TEST(ReadStl, AsciiTetrahedronIsWelded) {
  expect_mesh(read_text(read_stl, "tet_ascii.stl", kStlTetAscii), kStlTetVertices, kStlTetTriangles);
}

TEST(ReadStl, AsciiUppercaseAndSeveralSolids) {
  const std::string text =
      "SOLID a\nFACET NORMAL 0 0 -1\nOUTER LOOP\nVERTEX 0 0 0\nVERTEX 0 1 0\nVERTEX 1 0 "
      "0\nENDLOOP\nENDFACET\n"
      "ENDSOLID a\r\nsolid b\r\nfacet normal 0 -1 0\r\nouter loop\r\nvertex 0 0 0\r\nvertex 1e0 0 0\r\n"
      "vertex 0 0 +1\r\nendloop\r\nendfacet\r\nendsolid\r\n";
  expect_mesh(read_text(read_stl, "two_solids.stl", text), {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}},
              {{0, 1, 2}, {0, 2, 3}});
}

TEST(ReadStl, AsciiQuadLoopIsFanTriangulated) {
  const std::string text =
      "solid q\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\n"
      "endloop\nendfacet\nendsolid q\n";
  expect_mesh(read_text(read_stl, "quad.stl", text), kQuadVertices, kQuadTriangles);
}

TEST(ReadStl, BinaryTetrahedron) {
  const std::string bytes = test::write_stl_binary(tetrahedron());
  ASSERT_EQ(bytes.size(), 84u + 4 * 50);
  // Welded in order of first appearance: corners of triangle {0,2,1} then {0,1,3} ...
  expect_mesh(read_text(read_stl, "tet_binary.stl", bytes), kStlTetVertices, kStlTetTriangles);
}

TEST(ReadStl, BinaryWhoseHeaderStartsWithSolid) {
  const std::string bytes =
      test::write_stl_binary(tetrahedron(), "solid tetrahedron exported by a CAD program");
  ASSERT_EQ(bytes.substr(0, 5), "solid");
  expect_mesh(read_text(read_stl, "tet_solid_header.stl", bytes), kStlTetVertices, kStlTetTriangles);
}

TEST(ReadStl, BinaryWeldsOnlyBitIdenticalCorners) {
  SurfaceMesh two{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}, {0, 1, 0}, {-1, 0, 0}},
                  {{0, 1, 2}, {3, 4, 5}}};
  two.vertices[3].x = -0.0;  // -0 and +0 differ in bits: not welded
  const SurfaceMesh mesh = read_text(read_stl, "weld.stl", test::write_stl_binary(two));
  expect_mesh(mesh, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-0.0, 0, 0}, {-1, 0, 0}}, {{0, 1, 2}, {3, 2, 4}});
  EXPECT_TRUE(std::signbit(mesh.vertices[3].x));
}

TEST(ReadStl, BadInput) {
  expect_invalid(read_stl, "empty.stl", "", "empty file");
  expect_invalid(read_stl, "text.stl", "hello, not a mesh\n", "not an STL file");
  // Binary with a count that does not match the size (header not "solid").
  std::string bytes = test::write_stl_binary(tetrahedron());
  std::string wrong = bytes;
  wrong[80] = 5;
  expect_invalid(read_stl, "count.stl", wrong,
                 "byte 80: binary STL header says 5 triangles (334 bytes) but the file has 284");
  std::string huge = bytes;
  huge[80] = huge[81] = huge[82] = huge[83] = '\xff';
  expect_invalid(read_stl, "huge.stl", huge, "header says 4294967295 triangles");
  expect_invalid(read_stl, "truncated_bin.stl", bytes.substr(0, bytes.size() - 1), "header says 4 triangles");
  expect_invalid(read_stl, "short_bin.stl", bytes.substr(0, 60), "not an STL file");
  // A binary file whose header starts with "solid" but whose count is wrong.
  std::string solid = test::write_stl_binary(tetrahedron(), "solid cad");
  expect_invalid(read_stl, "solid_truncated.stl", solid.substr(0, solid.size() - 10),
                 "header says 4 triangles");
  std::string none = test::write_stl_binary(SurfaceMesh{});
  expect_invalid(read_stl, "zero.stl", none, "no triangles");
  expect_invalid(read_stl, "empty_solid.stl", "solid nothing\nendsolid nothing\n", "no triangles");
  // ASCII errors.
  expect_invalid(read_stl, "truncated_ascii.stl", kStlTetAscii.substr(0, kStlTetAscii.rfind("endfacet")),
                 "unexpected end of file, expected 'endfacet'");
  expect_invalid(read_stl, "noendsolid.stl", kStlTetAscii.substr(0, kStlTetAscii.find("endsolid")),
                 "unexpected end of file, expected 'facet' or 'endsolid'");
  std::string bad_number = kStlTetAscii;
  bad_number.replace(bad_number.find("vertex 0 1 0"), 12, "vertex 0 1 q");
  expect_invalid(read_stl, "badnum.stl", bad_number, ":5: expected a vertex coordinate, found 'q'");
  const std::string two_corners =
      "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid x\n";
  expect_invalid(read_stl, "two.stl", two_corners, "facet with 2 vertices");
  expect_invalid(read_stl, "garbage.stl", "solid x\nfacet normal 0 0 1\nouter lop\n",
                 ":3: expected 'loop', found 'lop'");
}

// ---------------------------------------------------------------- PLY

TEST(ReadPly, AsciiWithExtraPropertiesAndElements) {
  const std::string text =
      "ply\nformat ascii 1.0\ncomment hand written\nobj_info nothing\n"
      "element material 2\nproperty list uchar float rgb\nproperty int id\n"
      "element vertex 4\nproperty float nx\nproperty list uchar int junk\nproperty double z\nproperty double "
      "y\n"
      "property float x\nproperty uchar red\n"
      "element face 4\nproperty int flags\nproperty list uint8 uint32 vertex_index\nproperty uchar red\n"
      "element edge 1\nproperty list int int ends\n"
      "end_header\n"
      "3 0.1 0.2 0.3 7\n0 8\n"
      "9 2 5 5 0 0 0 255\n9 0 0 0 1 255\n9 1 7 0 1 0 255\n9 0 1 0 0 255\n"
      "1 3 0 2 1 0\n2 3 0 1 3 0\n3 3 0 3 2 0\n4 3 1 2 3 0\n"
      "2 0 1\n";
  expect_mesh(read_text(read_ply, "tet_ascii.ply", text), tetrahedron());
}

TEST(ReadPly, BinaryBothEndiannessesFloatAndDouble) {
  for (const bool big : {false, true}) {
    for (const bool doubles : {false, true}) {
      for (const bool int_counts : {false, true}) {
        const std::string name = fmt::format("tet_{}_{}_{}.ply", big ? "be" : "le", doubles ? "f64" : "f32",
                                             int_counts ? "int" : "uchar");
        SCOPED_TRACE(name);
        expect_mesh(
            read_text(read_ply, name, test::write_ply_binary(tetrahedron(), big, doubles, int_counts)),
            tetrahedron());
      }
    }
  }
}

TEST(ReadPly, BinaryMixedTypesSkipped) {
  // Big endian; vertex with a list and odd-sized properties; face with ushort count, short indices.
  std::string s =
      "ply\r\nformat binary_big_endian 1.0\r\nelement vertex 4\r\nproperty short tag\r\nproperty double x\r\n"
      "property list ushort char junk\r\nproperty float y\r\nproperty float z\r\nelement face 1\r\n"
      "property list ushort short vertex_indices\r\nproperty double weight\r\nelement tail 2\r\n"
      "property list uint double values\r\nend_header\r\n";
  const std::vector<Vec3> vertices = kQuadVertices;
  for (const Vec3& v : vertices) {
    append_raw<int16_t>(s, -3, true);
    append_raw<double>(s, v.x, true);
    append_raw<uint16_t>(s, 2, true);
    append_raw<int8_t>(s, 1, true);
    append_raw<int8_t>(s, -1, true);
    append_raw<float>(s, static_cast<float>(v.y), true);
    append_raw<float>(s, static_cast<float>(v.z), true);
  }
  append_raw<uint16_t>(s, 4, true);
  for (const int16_t i : {0, 1, 2, 3}) append_raw<int16_t>(s, i, true);
  append_raw<double>(s, 0.5, true);
  append_raw<uint32_t>(s, 1, true);
  append_raw<double>(s, 1.0, true);
  append_raw<uint32_t>(s, 0, true);
  expect_mesh(read_text(read_ply, "quad_be.ply", s), kQuadVertices, kQuadTriangles);
}

TEST(ReadPly, AsciiQuadIsFanTriangulated) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 "
      "2 3\n";
  expect_mesh(read_text(read_ply, "quad.ply", text), kQuadVertices, kQuadTriangles);
}

const std::string kPlyHeader =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 4\nproperty list uchar int vertex_indices\nend_header\n";
const std::string kPlyVertices = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";

TEST(ReadPly, BadInput) {
  expect_invalid(read_ply, "empty.ply", "", "empty file");
  expect_invalid(read_ply, "notply.ply", "OFF\n4 4 0\n", ":1: not a PLY file");
  expect_invalid(read_ply, "noend.ply", "ply\nformat ascii 1.0\nelement vertex 4\n", "no 'end_header'");
  expect_invalid(read_ply, "noformat.ply", "ply\nelement vertex 0\nend_header\n", "without 'format'");
  expect_invalid(read_ply, "badformat.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n",
                 ":2: unknown PLY format");
  expect_invalid(read_ply, "badtype.ply",
                 "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n",
                 ":4: unknown property type 'float128'");
  expect_invalid(read_ply, "badkey.ply", "ply\nformat ascii 1.0\nelemnt vertex 1\nend_header\n",
                 ":3: unknown PLY header keyword 'elemnt'");
  expect_invalid(read_ply, "novertex.ply", "ply\nformat ascii 1.0\nelement face 0\nend_header\n",
                 "no 'vertex' element");
  expect_invalid(
      read_ply, "noz.ply",
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n",
      "lacks x, y or z");
  expect_invalid(
      read_ply, "nolist.ply",
      "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 0\nproperty list uchar int corners\nend_header\n",
      "no list property 'vertex_indices'");
  std::string many = kPlyHeader;
  many.replace(many.find("element face 4"), 14, "element face 1000000000000");
  expect_invalid(read_ply, "hugefaces.ply", many + kPlyVertices, "face count 1000000000000 is too large");
  many = kPlyHeader;
  many.replace(many.find("element face 4"), 14, "element face 1000000");
  expect_invalid(read_ply, "manyfaces.ply", many + kPlyVertices, "need at least");
  std::string other = kPlyHeader + "";
  other.replace(other.find("end_header"), 10, "element junk 1000000000000\nproperty double w\nend_header");
  expect_invalid(read_ply, "hugejunk.ply", other + kPlyVertices + "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
                 "need at least");
  expect_invalid(read_ply, "range.ply", kPlyHeader + kPlyVertices + "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 4\n",
                 ":17: face index 4 out of range (4 vertices)");
  expect_invalid(read_ply, "negative.ply",
                 kPlyHeader + kPlyVertices + "3 0 2 1\n3 0 -1 3\n3 0 3 2\n3 1 2 3\n",
                 ":15: face index -1 out of range");
  expect_invalid(read_ply, "two.ply", kPlyHeader + kPlyVertices + "3 0 2 1\n2 0 1\n3 0 3 2\n3 1 2 3 3\n",
                 ":15: face 1 has 2 vertices");
  expect_invalid(read_ply, "badnum.ply",
                 kPlyHeader + "0 0 0\n1 0 0\n0 one 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
                 ":12: bad PLY value 'one'");
  expect_invalid(read_ply, "countrange.ply",
                 kPlyHeader + kPlyVertices + "3 0 2 1\n300 0 1 3\n3 0 3 2\n3 1 2 3\n",
                 ":15: bad PLY value '300'");
  expect_invalid(read_ply, "truncated.ply", kPlyHeader + kPlyVertices + "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2",
                 "unexpected end of file in the PLY data");
  expect_invalid(
      read_ply, "nofaces.ply",
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
      "end_header\n0 0 0\n",
      "no triangles");
  // Binary: truncated data, index out of range, list count running past the end.
  const std::string binary = test::write_ply_binary(tetrahedron(), false, false, true);
  expect_invalid(read_ply, "truncated_bin.ply", binary.substr(0, binary.size() - 3),
                 fmt::format("byte {}: list of 3 values runs past the end of the file", binary.size() - 16));
  expect_invalid(read_ply, "truncated_bin2.ply", binary.substr(0, binary.size() - 60),
                 "need at least 64 bytes");
  std::string bad_index = binary;
  const std::size_t last_index = bad_index.size() - 4;
  bad_index[last_index] = 9;
  expect_invalid(read_ply, "range_bin.ply", bad_index,
                 fmt::format("byte {}: face index 9 out of range (4 vertices)", last_index));
  std::string long_list = binary;
  const std::size_t last_count = long_list.size() - 16;
  long_list[last_count + 3] = 0x10;  // little endian int: 3 + 2^28
  expect_invalid(read_ply, "longlist_bin.ply", long_list, "runs past the end of the file");
}

// ---------------------------------------------------------------- dispatch

TEST(ReadSurface, DispatchesOnTheExtensionIgnoringCase) {
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  expect_mesh(read_surface(write_file("tet.OBJ", obj)), tetrahedron());
  expect_mesh(read_surface(write_file("tet.Off", "OFF 4 4 0\n" + kOffTetBody)), tetrahedron());
  expect_mesh(read_surface(write_file("tet.STL", test::write_stl_binary(tetrahedron()))), kStlTetVertices,
              kStlTetTriangles);
  expect_mesh(read_surface(write_file("tet.ply", test::write_ply_ascii(tetrahedron()))), tetrahedron());
}

TEST(ReadSurface, UnknownExtensionNamesTheFileAndTheSupportedOnes) {
  expect_invalid(read_surface, "tet.xyz", "v 0 0 0\n",
                 "unsupported surface format '.xyz' (supported: .obj, .off, .stl, .ply)");
  expect_invalid(read_surface, "noextension", "v 0 0 0\n", "supported: .obj");
}

TEST(ReadSurface, MissingFileIsIoError) {
  const std::filesystem::path missing = test::temp_dir() / "does_not_exist.obj";
  EXPECT_THROW(read_surface(missing), IoError);
  EXPECT_THROW(read_off(test::temp_dir()), IoError);  // a directory
}

}  // namespace
}  // namespace tetpress
