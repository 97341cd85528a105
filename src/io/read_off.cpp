// Object File Format (OFF) parser: [ST][C][N]OFF header, counts on the header line or the
// next, '#' comments, one vertex / face per line, extra values (colours, normals) ignored.
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "io/surface_readers.hpp"
#include "io/text_reader.hpp"
#include "tetpress/errors.hpp"

namespace tetpress::io {

namespace {

// Splits a line into whitespace-separated tokens, one at a time.
class LineTokens {
 public:
  explicit LineTokens(std::string_view line) : line_(line) {}
  std::string_view next() {
    while (pos_ < line_.size() && TextReader::is_space(line_[pos_])) ++pos_;
    const std::size_t start = pos_;
    while (pos_ < line_.size() && !TextReader::is_space(line_[pos_])) ++pos_;
    return line_.substr(start, pos_ - start);
  }
  std::string_view rest() const { return line_.substr(pos_); }

 private:
  std::string_view line_;
  std::size_t pos_ = 0;
};

// True for the header keywords [ST][C][N]OFF; `dimension_keyword` is set for 4OFF / nOFF.
bool is_off_keyword(std::string_view token, bool& dimension_keyword) {
  dimension_keyword = false;
  if (token.size() < 3 || token.substr(token.size() - 3) != "OFF") return false;
  std::string_view prefix = token.substr(0, token.size() - 3);
  if (prefix.starts_with("ST")) prefix.remove_prefix(2);
  if (prefix.starts_with("C")) prefix.remove_prefix(1);
  if (prefix.starts_with("N")) prefix.remove_prefix(1);
  if (prefix.starts_with("4")) {
    dimension_keyword = true;
    prefix.remove_prefix(1);
  }
  if (prefix.starts_with("n")) {
    dimension_keyword = true;
    prefix.remove_prefix(1);
  }
  return prefix.empty();
}

class OffParser {
 public:
  OffParser(std::string_view bytes, const std::string& file_name)
      : bytes_(bytes), reader_(bytes, file_name) {}

  SurfaceMesh parse() {
    const auto [vertex_count, face_count] = parse_header();
    SurfaceMesh mesh;
    mesh.vertices.reserve(static_cast<std::size_t>(vertex_count));
    mesh.triangles.reserve(static_cast<std::size_t>(face_count));
    for (int64_t i = 0; i < vertex_count; ++i) {
      const std::string_view line = content_line(fmt::format("vertex {} of {}", i + 1, vertex_count));
      LineTokens tokens(line);
      Vec3 v;
      for (int axis = 0; axis < 3; ++axis) {
        const std::string_view token = tokens.next();
        if (token.empty()) fail(line, fmt::format("vertex {} has fewer than 3 coordinates", i + 1));
        bool ok = false;
        v[axis] = TextReader::parse_double(token, ok);
        if (!ok) fail(line, fmt::format("bad vertex coordinate '{}'", token.substr(0, 40)));
        if (!std::isfinite(v[axis]))
          fail(line, fmt::format("vertex coordinate '{}' is not finite", token.substr(0, 40)));
      }
      mesh.vertices.push_back(v);
    }
    std::vector<int32_t> polygon;
    for (int64_t i = 0; i < face_count; ++i) {
      const std::string_view line = content_line(fmt::format("face {} of {}", i + 1, face_count));
      LineTokens tokens(line);
      const int64_t size = parse_int(line, tokens.next(), "face vertex count");
      if (size < 3) fail(line, fmt::format("face {} has {} vertices (at least 3 needed)", i + 1, size));
      polygon.clear();
      for (int64_t k = 0; k < size; ++k) {
        const std::string_view token = tokens.next();
        if (token.empty())
          fail(line, fmt::format("face {} lists fewer than its {} vertex indices", i + 1, size));
        const int64_t index = parse_int(line, token, "vertex index");
        if (index < 0 || index >= vertex_count) {
          fail(line, fmt::format("face index {} out of range ({} vertices)", index, vertex_count));
        }
        polygon.push_back(static_cast<int32_t>(index));
      }
      append_fan(mesh.triangles, polygon);  // values after the indices (colours) are ignored
    }
    require_triangles(mesh, reader_.file_name());
    return mesh;
  }

 private:
  [[noreturn]] void fail(std::string_view line, std::string_view message) const {
    reader_.fail_at(static_cast<std::size_t>(line.data() - bytes_.data()), message);
  }

  std::string_view content_line(std::string_view what) {
    const std::string_view line = reader_.next_content_line('#');
    if (line.empty()) reader_.fail(fmt::format("unexpected end of file, expected {}", what));
    return line;
  }

  int64_t parse_int(std::string_view line, std::string_view token, std::string_view what) const {
    bool ok = false;
    const int64_t value = TextReader::parse_int(token, ok);
    if (!ok) fail(line, fmt::format("bad {} '{}'", what, token.substr(0, 40)));
    return value;
  }

  std::pair<int64_t, int64_t> parse_header() {
    const std::string_view first = reader_.next_content_line('#');
    if (first.empty()) reader_.fail("no OFF header (file holds only blanks or comments)");
    LineTokens tokens(first);
    const std::string_view keyword = tokens.next();
    bool dimension_keyword = false;
    if (!is_off_keyword(keyword, dimension_keyword)) {
      fail(first, fmt::format("not an OFF file (header '{}', expected OFF)", keyword.substr(0, 40)));
    }
    if (dimension_keyword) fail(first, fmt::format("'{}': only 3D OFF files are supported", keyword));
    std::string_view counts = tokens.rest();
    while (!counts.empty() && TextReader::is_space(counts.front())) counts.remove_prefix(1);
    if (counts.starts_with("BINARY")) fail(first, "binary OFF is not supported");
    if (counts.empty()) counts = content_line("the vertex and face counts");
    LineTokens count_tokens(counts);
    const std::string_view vertex_token = count_tokens.next();
    const std::string_view face_token = count_tokens.next();
    const std::string_view edge_token = count_tokens.next();
    if (face_token.empty()) fail(counts, "expected the vertex, face (and edge) counts");
    const int64_t vertex_count = parse_int(counts, vertex_token, "vertex count");
    const int64_t face_count = parse_int(counts, face_token, "face count");
    if (!edge_token.empty()) parse_int(counts, edge_token, "edge count");
    if (!count_tokens.next().empty()) fail(counts, "expected the vertex, face and edge counts only");
    constexpr int64_t max_count = std::numeric_limits<int32_t>::max();
    if (vertex_count < 0) fail(counts, fmt::format("bad vertex count {}", vertex_count));
    if (face_count < 0) fail(counts, fmt::format("bad face count {}", face_count));
    if (vertex_count > max_count) fail(counts, fmt::format("vertex count {} is too large", vertex_count));
    if (face_count > max_count) fail(counts, fmt::format("face count {} is too large", face_count));
    // Every vertex line holds at least "0 0 0", every face line "3 0 1 2", lines separated.
    const int64_t needed = 6 * vertex_count + 8 * face_count - 1;
    const auto left = static_cast<int64_t>(bytes_.size() - reader_.position());
    if (needed > left) {
      fail(counts,
           fmt::format(
               "header says {} vertices and {} faces, which needs at least {} bytes, but only {} remain",
               vertex_count, face_count, needed, left));
    }
    return {vertex_count, face_count};
  }

  std::string_view bytes_;
  TextReader reader_;
};

}  // namespace

SurfaceMesh parse_off(std::string_view bytes, const std::string& file_name) {
  require_not_empty(bytes, file_name);
  return OffParser(bytes, file_name).parse();
}

}  // namespace tetpress::io
