// Deterministic fuzz test of the surface parsers: seeded mutations of small valid files (byte
// flips, every truncation, inserted garbage, huge numbers); each read succeeds or throws InvalidInput.
#include <algorithm>
#include <cstring>
#include <iterator>
#include <memory>
#include <random>
#include <string>
#include <typeinfo>
#include <vector>

#include <gtest/gtest.h>

#include "io/surface_readers.hpp"
#include "surface_test_util.hpp"
#include "tetpress/errors.hpp"

namespace tetpress {
namespace {

using Parser = SurfaceMesh (*)(std::string_view, const std::string&);

struct FuzzStats {
  int ok = 0;
  int invalid = 0;
};

// Parses `bytes` from a heap buffer of exactly their size (so ASan sees any read past the end).
void parse_one(Parser parser, const std::string& bytes, const std::string& what, FuzzStats& stats) {
  const std::unique_ptr<char[]> buffer(new char[bytes.size() + (bytes.empty() ? 1 : 0)]);
  std::memcpy(buffer.get(), bytes.data(), bytes.size());
  try {
    const SurfaceMesh mesh = parser(std::string_view(buffer.get(), bytes.size()), "fuzz");
    ++stats.ok;
    ASSERT_FALSE(mesh.triangles.empty()) << what;
    for (const Triangle& t : mesh.triangles) {
      for (const int32_t i : t) {
        ASSERT_TRUE(i >= 0 && static_cast<std::size_t>(i) < mesh.vertices.size()) << what << ": index " << i;
      }
    }
  } catch (const InvalidInput& e) {
    ++stats.invalid;
    ASSERT_EQ(std::string(e.what()).rfind("fuzz", 0), 0u)
        << what << ": message does not name the file: " << e.what();
  } catch (const std::exception& e) {
    FAIL() << what << ": unexpected exception " << typeid(e).name() << ": " << e.what();
  }
}

const char* const kHugeNumbers[] = {"99999999999999999999",
                                    "-99999999999999999999",
                                    "1e400",
                                    "-1e400",
                                    "4294967295",
                                    "2147483648",
                                    "-2147483649",
                                    "-1",
                                    "0",
                                    "nan",
                                    "inf",
                                    "1e-400",
                                    "3000000000",
                                    "18446744073709551616",
                                    "0x10",
                                    "+",
                                    "-",
                                    ".",
                                    "1e",
                                    "9223372036854775807"};

void fuzz(Parser parser, const std::vector<std::string>& seeds, uint32_t seed, FuzzStats& stats) {
  std::mt19937 random(seed);
  const auto below = [&](std::size_t n) {
    return static_cast<std::size_t>(random() % std::max<std::size_t>(n, 1));
  };
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    const std::string& original = seeds[s];
    const std::string tag = "seed file " + std::to_string(s);
    const int invalid_before = stats.invalid;
    parse_one(parser, original, tag, stats);
    ASSERT_EQ(stats.invalid, invalid_before) << tag << " must be valid";
    // Every truncation.
    for (std::size_t length = 0; length < original.size(); ++length) {
      parse_one(parser, original.substr(0, length), tag + " truncated to " + std::to_string(length), stats);
    }
    // Byte flips.
    for (int i = 0; i < 1500; ++i) {
      std::string bytes = original;
      const std::size_t flips = 1 + below(4);
      for (std::size_t k = 0; k < flips; ++k) bytes[below(bytes.size())] = static_cast<char>(random() & 0xFF);
      parse_one(parser, bytes, tag + " flip " + std::to_string(i), stats);
    }
    // Inserted garbage (random bytes or whitespace-separated tokens).
    for (int i = 0; i < 400; ++i) {
      std::string bytes = original;
      std::string garbage;
      const std::size_t size = 1 + below(12);
      for (std::size_t k = 0; k < size; ++k)
        garbage += static_cast<char>(i % 2 == 0 ? random() & 0xFF : " \n0123-./#"[below(10)]);
      bytes.insert(below(bytes.size() + 1), garbage);
      parse_one(parser, bytes, tag + " insert " + std::to_string(i), stats);
    }
    // Huge or odd numbers written over a position, and 32-bit fields overwritten (binary).
    for (int i = 0; i < 200; ++i) {
      std::string bytes = original;
      const std::string number = kHugeNumbers[below(std::size(kHugeNumbers))];
      const std::size_t at = below(bytes.size());
      bytes.replace(at, std::min<std::size_t>(below(4), bytes.size() - at), number);
      parse_one(parser, bytes, tag + " number " + std::to_string(i), stats);
    }
    for (int i = 0; i < 100 && original.size() >= 4; ++i) {
      std::string bytes = original;
      const uint32_t values[] = {0xFFFFFFFFu, 0x7FFFFFFFu, 0x80000000u, 0x00010000u, 0u, 3u};
      const uint32_t value = values[below(std::size(values))];
      const std::size_t at = below(bytes.size() - 3);
      std::memcpy(bytes.data() + at, &value, 4);
      parse_one(parser, bytes, tag + " field " + std::to_string(i), stats);
    }
  }
}

const std::string kObjSeeds[] = {
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    "# c\nv 0 0 0 1\nv 1 0 0\nvt 0 0\nv 1 1 0\nv 0 1 0\nf 1/1 2/1 3/1 -1/1\nf -4//1 \\\n -2//1 -1//1\n"};

TEST(FuzzSurfaceReaders, Obj) {
  FuzzStats stats;
  fuzz(io::parse_obj, {std::begin(kObjSeeds), std::end(kObjSeeds)}, 1, stats);
  EXPECT_GT(stats.ok, 0);
  EXPECT_GT(stats.invalid, 0);
}

TEST(FuzzSurfaceReaders, Off) {
  FuzzStats stats;
  fuzz(io::parse_off,
       {test::write_off_text(test::tetrahedron()),
        "COFF 4 1 0 # c\n0 0 0 1 1 1\n1 0 0 1 1 1\n1 1 0 1 1 1\n0 1 0 1 1 1\n4 0 1 2 3 255 0 0\n"},
       2, stats);
  EXPECT_GT(stats.ok, 0);
  EXPECT_GT(stats.invalid, 0);
}

TEST(FuzzSurfaceReaders, Stl) {
  FuzzStats stats;
  const SurfaceMesh two{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 2, 1}, {0, 1, 3}}};
  fuzz(io::parse_stl, {test::write_stl_ascii(two), test::write_stl_binary(two, "solid binary")}, 3, stats);
  EXPECT_GT(stats.ok, 0);
  EXPECT_GT(stats.invalid, 0);
}

TEST(FuzzSurfaceReaders, Ply) {
  FuzzStats stats;
  const SurfaceMesh two{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 2, 1}, {0, 1, 3}}};
  const std::string skipped =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty list uchar short junk\nproperty float "
      "x\n"
      "property float y\nproperty float z\nelement face 1\nproperty list ushort uint "
      "vertex_indices\nend_header\n";
  std::string with_lists = skipped;
  for (int v = 0; v < 3; ++v) {
    test::append_raw<uint8_t>(with_lists, 1, true);
    test::append_raw<int16_t>(with_lists, 7, true);
    for (int axis = 0; axis < 3; ++axis) test::append_raw<float>(with_lists, axis == v ? 1.0f : 0.0f, true);
  }
  test::append_raw<uint16_t>(with_lists, 3, true);
  for (const uint32_t i : {0u, 1u, 2u}) test::append_raw<uint32_t>(with_lists, i, true);
  fuzz(io::parse_ply,
       {test::write_ply_ascii(two), test::write_ply_binary(two, false, false, false),
        test::write_ply_binary(two, true, true, true), with_lists},
       4, stats);
  EXPECT_GT(stats.ok, 0);
  EXPECT_GT(stats.invalid, 0);
}

// Random bytes are never a mesh: every parser must reject them (deterministic seed).
TEST(FuzzSurfaceReaders, RandomBytesAreRejected) {
  std::mt19937 random(5);
  for (const Parser parser : {io::parse_obj, io::parse_off, io::parse_stl, io::parse_ply}) {
    for (int i = 0; i < 50; ++i) {
      std::string bytes(1 + random() % 2000, '\0');
      for (char& c : bytes) c = static_cast<char>(random() & 0xFF);
      EXPECT_THROW(parser(bytes, "random"), InvalidInput) << "buffer " << i;
    }
  }
}

}  // namespace
}  // namespace tetpress
