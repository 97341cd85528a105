// Wavefront OBJ parser: "v" positions and "f" faces (v, v/vt, v//vn, v/vt/vn, negative
// indices, fan-triangulated polygons); every other statement is skipped. One pass, no copies.
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include <fmt/format.h>

#include "io/surface_readers.hpp"
#include "io/text_reader.hpp"
#include "tetpress/errors.hpp"

namespace tetpress::io {

namespace {

constexpr bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

class ObjParser {
 public:
  ObjParser(std::string_view bytes, const std::string& file_name)
      : begin_(bytes.data()), end_(bytes.data() + bytes.size()), bytes_(bytes), file_(file_name) {}

  SurfaceMesh parse() {
    reserve();
    const char* p = begin_;
    while (p < end_) {
      while (p < end_ && (is_blank(*p) || *p == '\n')) ++p;
      if (p >= end_) break;
      const bool statement_of_one_letter = p + 1 < end_ && (is_blank(p[1]) || p[1] == '\\');
      if (*p == 'v' && statement_of_one_letter) {
        p = parse_vertex(p + 1);
      } else if (*p == 'f' && statement_of_one_letter) {
        p = parse_face(p + 1);
      } else {
        p = skip_statement(p);
      }
    }
    if (max_index_ > static_cast<int64_t>(mesh_.vertices.size())) {
      fail(max_index_at_,
           fmt::format("vertex index {} out of range ({} vertices)", max_index_, mesh_.vertices.size()));
    }
    require_triangles(mesh_, file_);
    return std::move(mesh_);
  }

 private:
  [[noreturn]] void fail(const char* at, std::string_view message) const {
    throw InvalidInput(fmt::format(
        "{}:{}: {}", file_, TextReader::line_of(bytes_, static_cast<std::size_t>(at - begin_)), message));
  }

  // Reserves the arrays from a quick count of the lines starting with "v " and "f ".
  void reserve() {
    std::size_t vertex_lines = 0;
    std::size_t face_lines = 0;
    const char* p = begin_;
    while (p + 1 < end_) {
      if (p[1] == ' ') {
        vertex_lines += p[0] == 'v' ? 1 : 0;
        face_lines += p[0] == 'f' ? 1 : 0;
      }
      const void* found = std::memchr(p, '\n', static_cast<std::size_t>(end_ - p));
      if (found == nullptr) break;
      p = static_cast<const char*>(found) + 1;
    }
    mesh_.vertices.reserve(vertex_lines);
    mesh_.triangles.reserve(face_lines);
  }

  // Skips blanks and backslash-newline continuations; stops at a newline or anything else.
  const char* skip_blanks(const char* p) const {
    for (;;) {
      while (p < end_ && is_blank(*p)) ++p;
      if (p < end_ && *p == '\\') {
        const char* q = p + 1;
        while (q < end_ && *q == '\r') ++q;
        if (q == end_) return q;
        if (*q == '\n') {
          p = q + 1;
          continue;
        }
      }
      return p;
    }
  }

  // Moves past the end of the current statement (its newline, following continuations).
  const char* skip_statement(const char* p) const {
    for (;;) {
      const void* found = std::memchr(p, '\n', static_cast<std::size_t>(end_ - p));
      if (found == nullptr) return end_;
      const char* newline = static_cast<const char*>(found);
      const char* q = newline;
      while (q > p && q[-1] == '\r') --q;
      if (q > p && q[-1] == '\\') {
        p = newline + 1;
        continue;
      }
      return newline + 1;
    }
  }

  bool is_delimiter(const char* p) const {
    return p == end_ || is_blank(*p) || *p == '\n' || *p == '\\' || *p == '#';
  }

  const char* parse_vertex(const char* p) {
    Vec3 v;
    for (int axis = 0; axis < 3; ++axis) {
      p = skip_blanks(p);
      if (p == end_ || *p == '\n' || *p == '#') fail(p, "vertex with fewer than 3 coordinates");
      const char* start = p;
      if (*p == '+') ++p;
      double value = 0.0;
      const auto [next, ec] = std::from_chars(p, end_, value);
      if (ec == std::errc::result_out_of_range)
        fail(start, fmt::format("coordinate '{}' out of range", token_at(start)));
      if (ec != std::errc() || !is_delimiter(next))
        fail(start, fmt::format("bad vertex coordinate '{}'", token_at(start)));
      if (!std::isfinite(value))
        fail(start, fmt::format("vertex coordinate '{}' is not finite", token_at(start)));
      v[axis] = value;
      p = next;
    }
    if (mesh_.vertices.size() >= static_cast<std::size_t>(std::numeric_limits<int32_t>::max())) {
      fail(p, "too many vertices");
    }
    mesh_.vertices.push_back(v);
    return skip_statement(p);  // optional w or vertex colours
  }

  const char* parse_face(const char* p) {
    const char* const face_start = p;
    polygon_.clear();
    for (;;) {
      p = skip_blanks(p);
      if (p == end_) break;
      if (*p == '\n') {
        ++p;
        break;
      }
      if (*p == '#') {
        p = skip_statement(p);
        break;
      }
      const char* start = p;
      if (*p == '+') ++p;
      int64_t index = 0;
      const auto [next, ec] = std::from_chars(p, end_, index);
      if (ec == std::errc::result_out_of_range)
        fail(start, fmt::format("vertex index '{}' out of range", token_at(start)));
      if (ec != std::errc()) fail(start, fmt::format("bad vertex index '{}'", token_at(start)));
      p = next;
      if (p < end_ && *p == '/') {  // texture and normal indices: skipped
        while (p < end_ && !is_blank(*p) && *p != '\n' && *p != '\\') ++p;
      } else if (!is_delimiter(p)) {
        fail(start, fmt::format("bad vertex index '{}'", token_at(start)));
      }
      const auto count = static_cast<int64_t>(mesh_.vertices.size());
      int64_t resolved = 0;
      if (index > 0) {
        if (index > std::numeric_limits<int32_t>::max()) {
          fail(start, fmt::format("vertex index {} out of range ({} vertices)", index, count));
        }
        if (index > max_index_) {  // forward references are checked once all vertices are known
          max_index_ = index;
          max_index_at_ = start;
        }
        resolved = index - 1;
      } else if (index < 0) {
        resolved = count + index;
        if (resolved < 0) {
          fail(start,
               fmt::format("relative vertex index {} out of range ({} vertices so far)", index, count));
        }
      } else {
        fail(start, "vertex index 0 (OBJ indices start at 1)");
      }
      polygon_.push_back(static_cast<int32_t>(resolved));
    }
    if (polygon_.size() < 3)
      fail(face_start, fmt::format("face with {} vertices (at least 3 needed)", polygon_.size()));
    append_fan(mesh_.triangles, polygon_);
    return p;
  }

  std::string_view token_at(const char* p) const {
    const char* q = p;
    while (q < end_ && q - p < 40 && !is_blank(*q) && *q != '\n') ++q;
    return {p, static_cast<std::size_t>(q - p)};
  }

  const char* begin_;
  const char* end_;
  std::string_view bytes_;
  const std::string& file_;
  SurfaceMesh mesh_;
  std::vector<int32_t> polygon_;
  int64_t max_index_ = 0;
  const char* max_index_at_ = nullptr;
};

}  // namespace

SurfaceMesh parse_obj(std::string_view bytes, const std::string& file_name) {
  require_not_empty(bytes, file_name);
  return ObjParser(bytes, file_name).parse();
}

}  // namespace tetpress::io
