// Internal interface of the single-surface readers: parsers of bytes already in memory (the
// file readers call them; tests fuzz them without the disk) and the helpers they share.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tetpress/boundary_model.hpp"

namespace tetpress::io {

// Each parser reads one whole file's bytes; `file_name` is used in messages only.
// They throw InvalidInput on any malformed content (never anything else but std::bad_alloc).
SurfaceMesh parse_obj(std::string_view bytes, const std::string& file_name);
SurfaceMesh parse_off(std::string_view bytes, const std::string& file_name);
SurfaceMesh parse_stl(std::string_view bytes, const std::string& file_name);
SurfaceMesh parse_ply(std::string_view bytes, const std::string& file_name);

// Appends the fan triangulation (p0, pi, pi+1) of a polygon of at least 3 vertices.
inline void append_fan(std::vector<Triangle>& triangles, std::span<const int32_t> polygon) {
  for (std::size_t i = 1; i + 1 < polygon.size(); ++i) {
    triangles.push_back({polygon[0], polygon[i], polygon[i + 1]});
  }
}

// Throws InvalidInput "file: byte N: message" (for binary content).
[[noreturn]] void fail_at_byte(const std::string& file_name, std::size_t offset, std::string_view message);
// Throws InvalidInput "file: message".
[[noreturn]] void fail_file(const std::string& file_name, std::string_view message);
// Throws InvalidInput "file: empty file" when there are no bytes.
void require_not_empty(std::string_view bytes, const std::string& file_name);
// Throws InvalidInput "file: no triangles" when the mesh has none.
void require_triangles(const SurfaceMesh& mesh, const std::string& file_name);

// ASCII case-insensitive equality.
bool equals_ignore_case(std::string_view a, std::string_view b);

}  // namespace tetpress::io
