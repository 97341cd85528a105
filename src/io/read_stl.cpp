// STL parser, ASCII and binary (binary when 84 + 50 * count == file size, even if the header
// starts with "solid"); corners with bit-identical coordinates are welded into one vertex.
#include <bit>
#include <cstring>
#include <limits>
#include <unordered_map>

#include <fmt/format.h>

#include "io/surface_readers.hpp"
#include "io/text_reader.hpp"
#include "tetpress/errors.hpp"

namespace tetpress::io {

namespace {

struct CornerKey {
  uint64_t x, y, z;
  friend bool operator==(const CornerKey&, const CornerKey&) = default;
};

struct CornerHash {
  std::size_t operator()(const CornerKey& k) const {
    uint64_t h = k.x * 0x9E3779B97F4A7C15ULL;
    h ^= (k.y + 0x632BE59BD9B4E019ULL) * 0xC2B2AE3D27D4EB4FULL;
    h ^= (k.z + 0x85EBCA77C2B2AE63ULL) * 0x165667B19E3779F9ULL;
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

// Builds the welded vertex array: one vertex per distinct bit pattern of (x, y, z).
class Welder {
 public:
  explicit Welder(std::size_t expected_corners) { map_.reserve(expected_corners / 4 + 16); }

  int32_t add(const Vec3& p, SurfaceMesh& mesh) {
    const CornerKey key{std::bit_cast<uint64_t>(p.x), std::bit_cast<uint64_t>(p.y),
                        std::bit_cast<uint64_t>(p.z)};
    const auto [it, inserted] = map_.try_emplace(key, static_cast<int32_t>(mesh.vertices.size()));
    if (inserted) mesh.vertices.push_back(p);
    return it->second;
  }

 private:
  std::unordered_map<CornerKey, int32_t, CornerHash> map_;
};

float read_float_le(const char* p) {
  uint32_t bits = 0;
  std::memcpy(&bits, p, 4);
  if constexpr (std::endian::native == std::endian::big) {
    bits = (bits >> 24) | ((bits >> 8) & 0xFF00U) | ((bits << 8) & 0xFF0000U) | (bits << 24);
  }
  return std::bit_cast<float>(bits);
}

uint32_t read_u32_le(const char* p) {
  const auto* b = reinterpret_cast<const unsigned char*>(p);
  return static_cast<uint32_t>(b[0]) | (static_cast<uint32_t>(b[1]) << 8) |
         (static_cast<uint32_t>(b[2]) << 16) | (static_cast<uint32_t>(b[3]) << 24);
}

SurfaceMesh parse_binary(std::string_view bytes, uint32_t count, const std::string& file_name) {
  if (count > static_cast<uint32_t>(std::numeric_limits<int32_t>::max() / 3)) {
    fail_at_byte(file_name, 80, fmt::format("binary STL with {} triangles is too large", count));
  }
  SurfaceMesh mesh;
  mesh.triangles.reserve(count);
  mesh.vertices.reserve(count / 2 + 3);
  Welder welder(3 * static_cast<std::size_t>(count));
  for (std::size_t t = 0; t < count; ++t) {
    const char* record = bytes.data() + 84 + 50 * t;
    Triangle triangle{};
    for (int corner = 0; corner < 3; ++corner) {
      const char* c = record + 12 + 12 * corner;
      const Vec3 p{read_float_le(c), read_float_le(c + 4), read_float_le(c + 8)};
      triangle[static_cast<std::size_t>(corner)] = welder.add(p, mesh);
    }
    mesh.triangles.push_back(triangle);
  }
  require_triangles(mesh, file_name);
  return mesh;
}

class AsciiStlParser {
 public:
  AsciiStlParser(std::string_view bytes, const std::string& file_name)
      : reader_(bytes, file_name), welder_(bytes.size() / 64) {}

  SurfaceMesh parse() {
    expect("solid");
    reader_.next_line();  // the solid's name
    std::vector<int32_t> polygon;
    for (;;) {
      const std::string_view token = reader_.next_token();
      if (token.empty()) reader_.fail("unexpected end of file, expected 'facet' or 'endsolid'");
      if (equals_ignore_case(token, "endsolid")) {
        reader_.next_line();
        reader_.skip_whitespace();
        if (reader_.at_end()) break;
        expect("solid");  // several solids in one file
        reader_.next_line();
        continue;
      }
      if (!equals_ignore_case(token, "facet")) {
        reader_.fail(fmt::format("expected 'facet' or 'endsolid', found '{}'", token.substr(0, 40)));
      }
      expect("normal");
      for (int axis = 0; axis < 3; ++axis) number("a normal component");
      expect("outer");
      expect("loop");
      polygon.clear();
      for (;;) {
        const std::string_view word = reader_.next_token();
        if (equals_ignore_case(word, "endloop")) break;
        if (!equals_ignore_case(word, "vertex")) {
          if (word.empty()) reader_.fail("unexpected end of file, expected 'vertex' or 'endloop'");
          reader_.fail(fmt::format("expected 'vertex' or 'endloop', found '{}'", word.substr(0, 40)));
        }
        Vec3 p;
        for (int axis = 0; axis < 3; ++axis) p[axis] = number("a vertex coordinate");
        if (mesh_.vertices.size() >= static_cast<std::size_t>(std::numeric_limits<int32_t>::max())) {
          reader_.fail("too many vertices");
        }
        polygon.push_back(welder_.add(p, mesh_));
      }
      if (polygon.size() < 3)
        reader_.fail(fmt::format("facet with {} vertices (at least 3 needed)", polygon.size()));
      append_fan(mesh_.triangles, polygon);
      expect("endfacet");
    }
    require_triangles(mesh_, reader_.file_name());
    return std::move(mesh_);
  }

 private:
  void expect(std::string_view keyword) {
    const std::string_view token = reader_.next_token();
    if (token.empty()) reader_.fail(fmt::format("unexpected end of file, expected '{}'", keyword));
    if (!equals_ignore_case(token, keyword)) {
      reader_.fail(fmt::format("expected '{}', found '{}'", keyword, token.substr(0, 40)));
    }
  }

  double number(std::string_view what) { return reader_.next_double(what); }

  TextReader reader_;
  Welder welder_;
  SurfaceMesh mesh_;
};

bool starts_with_solid(std::string_view bytes) {
  std::size_t i = 0;
  while (i < bytes.size() && TextReader::is_space(bytes[i])) ++i;
  return equals_ignore_case(bytes.substr(i, 5), "solid");
}

// Binary data almost always holds control bytes; ASCII STL never does.
bool looks_binary(std::string_view bytes) {
  const std::string_view head = bytes.substr(0, 1024);
  for (const char c : head) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 && !TextReader::is_space(c)) return true;
  }
  return false;
}

}  // namespace

SurfaceMesh parse_stl(std::string_view bytes, const std::string& file_name) {
  require_not_empty(bytes, file_name);
  if (bytes.size() >= 84) {
    const uint32_t count = read_u32_le(bytes.data() + 80);
    const uint64_t expected = 84 + 50 * static_cast<uint64_t>(count);
    if (expected == bytes.size()) return parse_binary(bytes, count, file_name);
    if (!starts_with_solid(bytes) || looks_binary(bytes)) {
      fail_at_byte(file_name, 80,
                   fmt::format("binary STL header says {} triangles ({} bytes) but the file has {} bytes",
                               count, expected, bytes.size()));
    }
  } else if (!starts_with_solid(bytes)) {
    fail_file(file_name,
              fmt::format("not an STL file (no 'solid' keyword, and {} bytes is too short for binary STL)",
                          bytes.size()));
  }
  return AsciiStlParser(bytes, file_name).parse();
}

}  // namespace tetpress::io
