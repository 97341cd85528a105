// Unit tests of the Gmsh MSH 4.1 reader on tiny hand-written files (ASCII and binary):
// region pairs, sparse node tags, quads, skipped elements, bad input, seeded fuzzing.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <string_view>

#include "io_model/io_model_test_util.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/io.hpp"

namespace tetpress {
namespace {

using test::MshBinaryWriter;
using test::ScratchDir;

// Two unit cubes stacked along z, sharing the face z = 0.
// Upper cube: volume 1, physical tag 5 "upper"; lower cube: volume 2, no physical tag (region 2).
// Surface 1 = shared face (2 triangles, normal +z: from the lower into the upper cube),
// surface 2 = upper cube's 5 other faces (quads, outward), surface 3 = lower cube's 5 other
// faces (10 triangles, inward: listed as -3 by volume 2). Node tags 100 + 7k, with a point
// element, a line element, a tetrahedron (all skipped), a parametric node block and an unknown
// section.
const std::string kTwoCubes = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
2
3 5 "upper"
2 100 "skin"
$EndPhysicalNames
$Comments
hello $End
$EndComments
$Entities
1 1 3 2
1 0 0 0 0
1 0 0 0 1 0 0 0 0
1 0 0 0 1 1 0 0 0
2 0 0 0 1 1 1 1 100 0
3 0 0 -1 1 1 0 0 0
1 0 0 0 1 1 1 1 5 2 -1 2
2 0 0 -1 1 1 0 0 2 1 -3
$EndEntities
$Nodes
3 12 107 184
0 1 0 1
135
0 0 0
2 1 1 3
142
149
156
1 0 0 0.5 0.25
1 1 0 0.75 0.5
0 1 0 0.125 1
3 1 0 8
107
114
121
128
163
170
177
184
0 0 -1
1 0 -1
1 1 -1
0 1 -1
0 0 1
1 0 1
1 1 1
0 1 1
$EndNodes
$Elements
6 20 1 40
0 1 15 1
1 135
1 1 1 1
2 135 142
2 1 2 2
10 135 142 149
11 135 149 156
2 2 3 5
20 163 170 177 184
21 135 142 170 163
22 142 149 177 170
23 149 156 184 177
24 156 135 163 184
2 3 2 10
30 114 121 128
31 114 128 107
32 135 142 114
33 135 114 107
34 142 149 121
35 142 121 114
36 149 156 128
37 149 128 121
38 156 135 107
39 156 107 128
3 1 4 1
40 135 142 149 163
$EndElements
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("test bug: '" + from + "' not in the file");
  return text.replace(at, from.size(), to);
}

BoundaryModel read_text(const ScratchDir& dir, const std::string& name, const std::string& bytes) {
  const auto path = dir.file(name);
  test::write_file(path, bytes);
  return read_msh_surfaces(path);
}

// "FILE:LINE: text", "FILE: byte N: text" or "FILE: text", on one line.
bool has_location_form(const std::string& what, const std::string& file) {
  if (what.rfind(file, 0) != 0 || what.find('\n') != std::string::npos) return false;
  std::string_view rest = std::string_view(what).substr(file.size());
  auto skip_number_then = [&](std::string_view after) {
    std::size_t digits = 0;
    while (digits < rest.size() && rest[digits] >= '0' && rest[digits] <= '9') ++digits;
    if (digits == 0 || rest.substr(digits, after.size()) != after) return false;
    rest.remove_prefix(digits + after.size());
    return true;
  };
  if (rest.starts_with(": byte ")) {
    rest.remove_prefix(7);
    if (!skip_number_then(": ")) return false;
  } else if (rest.starts_with(":") && !rest.starts_with(": ")) {
    rest.remove_prefix(1);
    if (!skip_number_then(": ")) return false;
  } else if (rest.starts_with(": ")) {
    rest.remove_prefix(2);
  } else {
    return false;
  }
  return !rest.empty();
}

// Expects InvalidInput whose message is one line starting with the file name, then ":LINE: "
// (ASCII), ": byte N: " (binary) or ": " (whole-file problems), and containing `needle`.
void expect_invalid(const ScratchDir& dir, const std::string& bytes, const std::string& needle) {
  const auto path = dir.file("bad.msh");
  test::write_file(path, bytes);
  try {
    read_msh_surfaces(path);
    ADD_FAILURE() << "no exception, expected InvalidInput containing '" << needle << "'";
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(needle), std::string::npos) << what;
    EXPECT_TRUE(has_location_form(what, path.string())) << what;
  }
}

void check_two_cubes(const BoundaryModel& m) {
  ASSERT_EQ(m.triangles.size(), 22u);
  ASSERT_EQ(m.triangle_regions.size(), 22u);
  ASSERT_EQ(m.triangle_patch.size(), 22u);
  EXPECT_EQ(m.vertices.size(), 12u);
  ASSERT_EQ(m.patches.size(), 3u);
  const int32_t s1 = test::patch_named(m, "surface 1");
  const int32_t s2 = test::patch_named(m, "surface 2");
  const int32_t s3 = test::patch_named(m, "surface 3");
  ASSERT_GE(s1, 0);
  ASSERT_GE(s2, 0);
  ASSERT_GE(s3, 0);
  EXPECT_EQ(m.patches[static_cast<std::size_t>(s1)].regions, (RegionPair{2, 5}));
  EXPECT_EQ(m.patches[static_cast<std::size_t>(s2)].regions, (RegionPair{5, 0}));
  EXPECT_EQ(m.patches[static_cast<std::size_t>(s3)].regions, (RegionPair{0, 2}));
  const std::map<int32_t, std::string> names{{0, "exterior"}, {2, "region 2"}, {5, "upper"}};
  EXPECT_EQ(m.region_names, names);
  std::map<int32_t, std::size_t> per_patch;
  for (std::size_t t = 0; t < 22; ++t) {
    ++per_patch[m.triangle_patch[t]];
    EXPECT_EQ(m.triangle_regions[t], m.patches[static_cast<std::size_t>(m.triangle_patch[t])].regions) << t;
  }
  EXPECT_EQ(per_patch[s1], 2u);
  EXPECT_EQ(per_patch[s2], 10u);
  EXPECT_EQ(per_patch[s3], 10u);
  // The shared face as written (elements 10, 11); quad 20 split along its 0-2 diagonal;
  // element 30 of the parametric block (only x y z are kept).
  EXPECT_TRUE(test::has_triangle(m, s1, {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{1, 1, 0}}));
  EXPECT_TRUE(test::has_triangle(m, s1, {Vec3{0, 0, 0}, Vec3{1, 1, 0}, Vec3{0, 1, 0}}));
  EXPECT_TRUE(test::has_triangle(m, s2, {Vec3{0, 0, 1}, Vec3{1, 0, 1}, Vec3{1, 1, 1}}));
  EXPECT_TRUE(test::has_triangle(m, s2, {Vec3{0, 0, 1}, Vec3{1, 1, 1}, Vec3{0, 1, 1}}));
  EXPECT_TRUE(test::has_triangle(m, s3, {Vec3{1, 0, -1}, Vec3{1, 1, -1}, Vec3{0, 1, -1}}));
  EXPECT_FALSE(test::has_triangle(m, s1, {Vec3{0, 0, 0}, Vec3{1, 1, 0}, Vec3{1, 0, 0}}));  // flipped
  const auto facts = test::region_facts(m);
  ASSERT_EQ(facts.size(), 3u);
  EXPECT_EQ(facts.at(5).triangles, 12u);
  EXPECT_EQ(facts.at(2).triangles, 12u);
  EXPECT_EQ(facts.at(0).triangles, 20u);
  EXPECT_NEAR(facts.at(5).volume, 1.0, 1e-12);
  EXPECT_NEAR(facts.at(2).volume, 1.0, 1e-12);
  EXPECT_NEAR(facts.at(0).volume, -2.0, 1e-12);
  EXPECT_EQ(bounding_box(m).min, (Vec3{0, 0, -1}));
  EXPECT_EQ(bounding_box(m).max, (Vec3{1, 1, 1}));
}

TEST(MshReader, TwoCubesAscii) {
  const ScratchDir dir("msh");
  const BoundaryModel m = read_text(dir, "cubes.msh", kTwoCubes);
  check_two_cubes(m);
  EXPECT_EQ(m.source, dir.file("cubes.msh").string());
}

TEST(MshReader, TwoCubesBinary) {
  const ScratchDir dir("msh");
  const std::string binary = MshBinaryWriter::convert(kTwoCubes);
  EXPECT_NE(binary.find("4.1 1 8"), std::string::npos);
  check_two_cubes(read_text(dir, "cubes-bin.msh", binary));
}

TEST(MshReader, CrlfLineEndings) {
  const ScratchDir dir("msh");
  std::string crlf;
  for (const char c : kTwoCubes) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  check_two_cubes(read_text(dir, "cubes-crlf.msh", crlf));
}

TEST(MshReader, PhysicalTagIsTheRegion) {
  // Volume 2 gets physical tag 7 (named); volume 1 keeps 5.
  const ScratchDir dir("msh");
  std::string text = replaced(kTwoCubes, "2 0 0 -1 1 1 0 0 2 1 -3", "2 0 0 -1 1 1 0 1 7 2 1 -3");
  text = replaced(text, "2\n3 5 \"upper\"", "3\n3 7 \"lower part\"\n3 5 \"upper\"");
  const BoundaryModel m = read_text(dir, "cubes.msh", text);
  EXPECT_EQ(test::regions_of_patch(m, "surface 1"), (RegionPair{7, 5}));
  EXPECT_EQ(test::regions_of_patch(m, "surface 3"), (RegionPair{0, 7}));
  EXPECT_EQ(m.region_names.at(7), "lower part");
}

TEST(MshReader, SurfaceInsideOneRegionIsDropped) {
  // Both volumes in physical group 5: the shared face separates nothing.
  const ScratchDir dir("msh");
  const std::string text = replaced(kTwoCubes, "2 0 0 -1 1 1 0 0 2 1 -3", "2 0 0 -1 1 1 0 1 5 2 1 -3");
  const BoundaryModel m = read_text(dir, "cubes.msh", text);
  EXPECT_EQ(m.triangles.size(), 20u);
  ASSERT_EQ(m.patches.size(), 2u);
  EXPECT_EQ(test::patch_named(m, "surface 1"), -1);
  EXPECT_EQ(test::regions_of_patch(m, "surface 2"), (RegionPair{5, 0}));
  EXPECT_EQ(test::regions_of_patch(m, "surface 3"), (RegionPair{0, 5}));
  EXPECT_NEAR(test::region_facts(m).at(5).volume, 2.0, 1e-12);
}

// --- bad input, one case each ---

TEST(MshReaderBad, Empty) {
  const ScratchDir dir("msh");
  expect_invalid(dir, "", "empty file");
  expect_invalid(dir, "  \n\n", "empty file");
}

TEST(MshReaderBad, Garbage) {
  const ScratchDir dir("msh");
  expect_invalid(dir, "solid cube\nfacet normal 0 0 1\n", "not a Gmsh MSH file");
  expect_invalid(dir, std::string("\x00\x01\x02garbage", 10), "not a Gmsh MSH file");
}

TEST(MshReaderBad, MissingFile) {
  EXPECT_THROW(read_msh_surfaces("/nonexistent/tetpress/none.msh"), IoError);
}

TEST(MshReaderBad, Version22) {
  const ScratchDir dir("msh");
  expect_invalid(dir, replaced(kTwoCubes, "4.1 0 8", "2.2 0 8"), "MSH version 2.2 not supported (need 4.1)");
  expect_invalid(dir, replaced(kTwoCubes, "4.1 0 8", "4 0 8"), "MSH version 4 not supported (need 4.1)");
}

TEST(MshReaderBad, TruncatedAscii) {
  const ScratchDir dir("msh");
  const std::size_t end = kTwoCubes.rfind("$EndElements") + std::string("$EndElements").size();
  for (const double fraction : {0.01, 0.1, 0.25, 0.4, 0.5, 0.6, 0.75, 0.9, 0.99}) {
    const auto cut = static_cast<std::size_t>(fraction * static_cast<double>(end));
    SCOPED_TRACE(cut);
    expect_invalid(dir, kTwoCubes.substr(0, cut), "");
  }
  expect_invalid(dir, kTwoCubes.substr(0, end - 1), "expected $EndElements");
  expect_invalid(dir, kTwoCubes.substr(0, kTwoCubes.find("$Elements")), "no $Elements section");
  // The line numbers of the problems.
  const std::string before_tet = kTwoCubes.substr(0, kTwoCubes.find("40 135 142"));
  const auto lines = std::count(before_tet.begin(), before_tet.end(), '\n');
  expect_invalid(dir, before_tet,
                 ":" + std::to_string(lines) + ": number of elements in block 1 is larger than the rest");
  expect_invalid(dir, kTwoCubes.substr(0, kTwoCubes.find("163\n$EndElements")),
                 ":" + std::to_string(lines + 1) + ": unexpected end of file in an element block");
}

TEST(MshReaderBad, TruncatedBinary) {
  const ScratchDir dir("msh");
  const std::string binary = MshBinaryWriter::convert(kTwoCubes);
  const std::size_t end = binary.rfind("$EndElements") + std::string("$EndElements").size();
  const std::size_t data_start = binary.find("$EndMeshFormat");
  for (const double fraction : {0.1, 0.25, 0.4, 0.5, 0.6, 0.75, 0.9, 0.99}) {
    const auto cut = static_cast<std::size_t>(fraction * static_cast<double>(end));
    if (cut <= data_start) continue;
    SCOPED_TRACE(cut);
    expect_invalid(dir, binary.substr(0, cut), ": byte ");
  }
  expect_invalid(dir, binary.substr(0, binary.find("$Entities") + 20),
                 "number of points 1 is larger than the rest");
  expect_invalid(dir, binary.substr(0, binary.find("$Nodes") + 11),
                 "unexpected end of file, expected number of node blocks");
}

TEST(MshReaderBad, NodeCountLargerThanFile) {
  const ScratchDir dir("msh");
  const std::string text = replaced(kTwoCubes, "3 12 107 184", "3 1000000000000 107 184");
  expect_invalid(dir, text, "number of nodes 1000000000000 is larger than the rest of the file allows");
  expect_invalid(dir, MshBinaryWriter::convert(text), "number of nodes 1000000000000 is larger");
  expect_invalid(dir, replaced(kTwoCubes, "3 1 0 8\n", "3 1 0 800000\n"), "number of nodes in block 800000");
  expect_invalid(dir, replaced(kTwoCubes, "3 12 107 184", "3 13 107 184"),
                 "node blocks hold 12 nodes, 13 announced");
  expect_invalid(dir, replaced(kTwoCubes, "6 20 1 40", "6 2000000000 1 40"), "number of elements 2000000000");
}

TEST(MshReaderBad, UnknownNodeTag) {
  const ScratchDir dir("msh");
  const std::string text = replaced(kTwoCubes, "11 135 149 156", "11 135 149 999");
  expect_invalid(dir, text, "element 11 uses unknown node tag 999");
  expect_invalid(dir, MshBinaryWriter::convert(text), "element 11 uses unknown node tag 999");
}

TEST(MshReaderBad, SurfaceWithNoVolume) {
  const ScratchDir dir("msh");
  const std::string text = replaced(kTwoCubes, "2 0 0 -1 1 1 0 0 2 1 -3", "2 0 0 -1 1 1 0 0 1 1");
  expect_invalid(dir, text, "surface 3 bounds no volume");
  expect_invalid(dir, MshBinaryWriter::convert(text), "surface 3 bounds no volume");
}

TEST(MshReaderBad, SurfaceListedTwiceWithTheSameSign) {
  const ScratchDir dir("msh");
  expect_invalid(dir, replaced(kTwoCubes, "0 0 2 1 -3", "0 0 2 -1 -3"),
                 "surface 1 is listed with sign - by two volumes");
}

TEST(MshReaderBad, VolumeBoundedByUnknownSurface) {
  const ScratchDir dir("msh");
  expect_invalid(dir, replaced(kTwoCubes, "0 0 2 1 -3", "0 0 2 1 -4"),
                 "volume 2 is bounded by unknown surface 4");
}

TEST(MshReaderBad, UnknownElementType) {
  const ScratchDir dir("msh");
  const std::string text = replaced(kTwoCubes, "3 1 4 1\n", "3 1 99 1\n");
  expect_invalid(dir, text, "unknown element type 99");
  expect_invalid(dir, MshBinaryWriter::convert(text), "unknown element type 99");
}

TEST(MshReaderBad, ElementsOnUnknownSurface) {
  const ScratchDir dir("msh");
  expect_invalid(dir, replaced(kTwoCubes, "2 3 2 10", "2 9 2 10"), "elements on surface 9");
}

TEST(MshReaderBad, NoEntities) {
  const ScratchDir dir("msh");
  const std::size_t a = kTwoCubes.find("$Entities");
  const std::size_t b = kTwoCubes.find("$Nodes");
  std::string text = kTwoCubes;
  text.erase(a, b - a);
  expect_invalid(dir, text, "$Elements before $Entities");
}

TEST(MshReaderBad, BinaryDataSizeAndByteOrder) {
  const ScratchDir dir("msh");
  const std::string binary = MshBinaryWriter::convert(kTwoCubes);
  expect_invalid(dir, replaced(binary, "4.1 1 8", "4.1 1 4"), "data size 4 not supported (need 8)");
  std::string swapped = binary;
  const std::size_t one = swapped.find("4.1 1 8\n") + 8;
  const std::string big_endian_one("\x00\x00\x00\x01", 4);
  swapped.replace(one, 4, big_endian_one);
  expect_invalid(dir, swapped, "big-endian");
  expect_invalid(dir, replaced(kTwoCubes, "4.1 0 8", "4.1 2 8"), "file type 2");
}

TEST(MshReaderBad, UnterminatedUnknownSection) {
  const ScratchDir dir("msh");
  expect_invalid(dir, replaced(kTwoCubes, "$EndComments", "$EndComment"),
                 "section $Comments has no $EndComments");
}

TEST(MshReaderBad, DuplicateNodeTag) {
  const ScratchDir dir("msh");
  expect_invalid(dir, replaced(kTwoCubes, "\n184\n", "\n163\n"), "node tag 163 appears twice");
}

// --- seeded fuzzing: only success, InvalidInput or IoError are allowed ---

std::string mutate(const std::string& base, std::mt19937& rng) {
  std::string s = base;
  auto pick = [&](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n == 0 ? 0 : n - 1)(rng);
  };
  const int edits = 1 + static_cast<int>(pick(3));
  for (int e = 0; e < edits && !s.empty(); ++e) {
    switch (pick(6)) {
      case 0:  // overwrite a byte
        s[pick(s.size())] = static_cast<char>(pick(256));
        break;
      case 1: {  // delete a range
        const std::size_t at = pick(s.size());
        s.erase(at, 1 + pick(16));
        break;
      }
      case 2: {  // duplicate a range
        const std::size_t at = pick(s.size());
        s.insert(at, s.substr(pick(s.size()), 1 + pick(32)));
        break;
      }
      case 3:  // truncate
        s.resize(pick(s.size()));
        break;
      case 4: {  // a digit becomes a long number
        const std::size_t at = s.find_first_of("0123456789", pick(s.size()));
        if (at != std::string::npos) s.insert(at, std::to_string(rng()) + std::to_string(rng()));
        break;
      }
      default: {  // a byte of a binary count gets its high bits set
        const std::size_t at = pick(s.size());
        s[at] = static_cast<char>(static_cast<unsigned char>(s[at]) | 0xF0);
        break;
      }
    }
  }
  return s;
}

void fuzz(const std::string& base, uint32_t seed, int rounds) {
  const ScratchDir dir("fuzz", true);
  const auto path = dir.file("fuzz.msh");
  std::mt19937 rng(seed);
  int accepted = 0;
  int rejected = 0;
  for (int i = 0; i < rounds; ++i) {
    const std::string bytes = mutate(base, rng);
    test::write_file(path, bytes);
    try {
      const BoundaryModel m = read_msh_surfaces(path);
      ++accepted;
      // An accepted model is self-consistent.
      ASSERT_EQ(m.triangle_regions.size(), m.triangles.size());
      ASSERT_EQ(m.triangle_patch.size(), m.triangles.size());
      for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        for (const int32_t v : m.triangles[t])
          ASSERT_TRUE(v >= 0 && static_cast<std::size_t>(v) < m.vertices.size());
        ASSERT_TRUE(m.triangle_patch[t] >= 0 &&
                    static_cast<std::size_t>(m.triangle_patch[t]) < m.patches.size());
        ASSERT_NE(m.triangle_regions[t].from, m.triangle_regions[t].to);
      }
    } catch (const InvalidInput&) {
      ++rejected;
    } catch (const IoError&) {
      ++rejected;
    } catch (const std::exception& e) {
      FAIL() << "round " << i << ": unexpected exception " << e.what();
    }
  }
  EXPECT_GT(rejected, rounds / 2);
  ::testing::Test::RecordProperty("accepted", accepted);
}

TEST(MshReaderFuzz, Ascii) {
  fuzz(kTwoCubes, 20240601u, 3000);
}

TEST(MshReaderFuzz, Binary) {
  fuzz(MshBinaryWriter::convert(kTwoCubes), 4242u, 3000);
}

}  // namespace
}  // namespace tetpress
