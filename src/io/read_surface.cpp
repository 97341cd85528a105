// The single-surface file readers (read the file, hand the bytes to the format's parser),
// dispatch on the extension, and the helpers the parsers share.
#include <algorithm>
#include <cctype>

#include <fmt/format.h>

#include "io/surface_readers.hpp"
#include "io/text_reader.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/io.hpp"

namespace tetpress {

namespace io {

void fail_at_byte(const std::string& file_name, std::size_t offset, std::string_view message) {
  throw InvalidInput(fmt::format("{}: byte {}: {}", file_name, offset, message));
}

void fail_file(const std::string& file_name, std::string_view message) {
  throw InvalidInput(fmt::format("{}: {}", file_name, message));
}

void require_not_empty(std::string_view bytes, const std::string& file_name) {
  if (bytes.empty()) fail_file(file_name, "empty file");
}

void require_triangles(const SurfaceMesh& mesh, const std::string& file_name) {
  if (mesh.triangles.empty()) fail_file(file_name, "no triangles");
}

bool equals_ignore_case(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

}  // namespace io

namespace {

using Parser = SurfaceMesh (*)(std::string_view, const std::string&);

SurfaceMesh read_with(const std::filesystem::path& path, Parser parser) {
  const std::string bytes = io::read_file_bytes(path);
  return parser(bytes, path.string());
}

}  // namespace

SurfaceMesh read_obj(const std::filesystem::path& path) {
  return read_with(path, io::parse_obj);
}
SurfaceMesh read_off(const std::filesystem::path& path) {
  return read_with(path, io::parse_off);
}
SurfaceMesh read_stl(const std::filesystem::path& path) {
  return read_with(path, io::parse_stl);
}
SurfaceMesh read_ply(const std::filesystem::path& path) {
  return read_with(path, io::parse_ply);
}

SurfaceMesh read_surface(const std::filesystem::path& path) {
  const std::string extension = path.extension().string();
  if (io::equals_ignore_case(extension, ".obj")) return read_obj(path);
  if (io::equals_ignore_case(extension, ".off")) return read_off(path);
  if (io::equals_ignore_case(extension, ".stl")) return read_stl(path);
  if (io::equals_ignore_case(extension, ".ply")) return read_ply(path);
  throw InvalidInput(fmt::format("{}: unsupported surface format '{}' (supported: .obj, .off, .stl, .ply)",
                                 path.string(), extension));
}

}  // namespace tetpress
