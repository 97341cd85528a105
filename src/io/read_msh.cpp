// Gmsh MSH 4.1 reader (ASCII and binary) for multi-region surface meshes: triangles of the
// surface entities, each with the region pair given by the signed surface lists of the volumes.
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>

#include "io/text_reader.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/io.hpp"

// Region ids: a volume's region is its first physical tag when it has one, else its own tag.
// The physical tag is the one that matters: in the shared nested_spheres.msh volume 2 is in
// physical group 3 ("outer_shell"); the dimension-3 physical names are the region names.
// A surface whose two sides are the same region (two volumes of one physical group, or a
// surface embedded in one volume) separates nothing: its triangles are dropped.
// The model is returned in canonical form (canonicalize_boundary_model): patches are not in
// surface-tag order, their names ("surface 7") say which entity they came from.

namespace tetpress::io {

namespace {

// Number of nodes of the Gmsh element types (0 = unknown type).
int element_node_count(int64_t type) {
  static constexpr std::array<int, 32> kNodes = {0, 2,  3,  4,  4, 8,  6,  5,  3,  6,  9, 10, 27, 18, 14, 1,
                                                 8, 20, 15, 13, 9, 10, 12, 15, 15, 21, 4, 5,  6,  20, 35, 56};
  if (type >= 0 && type < static_cast<int64_t>(kNodes.size())) return kNodes[static_cast<std::size_t>(type)];
  if (type == 92) return 64;   // 64-node hexahedron
  if (type == 93) return 125;  // 125-node hexahedron
  return 0;
}

// A cursor over the whole file that reads ASCII tokens or raw little/native-endian values.
class MshCursor {
 public:
  MshCursor(std::string_view data, std::string file) : data_(data), file_(std::move(file)) {}

  bool binary() const { return binary_; }
  void set_binary(bool binary) { binary_ = binary; }
  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return data_.size() - pos_; }
  bool at_end() {
    skip_whitespace();
    return pos_ >= data_.size();
  }

  [[noreturn]] void fail(std::string_view message) const { fail_at(pos_, message); }
  [[noreturn]] void fail_at(std::size_t offset, std::string_view message) const {
    if (binary_) throw InvalidInput(fmt::format("{}: byte {}: {}", file_, offset, message));
    const std::size_t end = std::min(offset, data_.size());
    const auto line = 1 + std::count(data_.begin(), data_.begin() + static_cast<std::ptrdiff_t>(end), '\n');
    throw InvalidInput(fmt::format("{}:{}: {}", file_, line, message));
  }

  void skip_whitespace() {
    while (pos_ < data_.size() && TextReader::is_space(data_[pos_])) ++pos_;
  }
  std::string_view token() {
    skip_whitespace();
    const std::size_t start = pos_;
    while (pos_ < data_.size() && !TextReader::is_space(data_[pos_])) ++pos_;
    return data_.substr(start, pos_ - start);
  }
  // After a header line of a binary section: blanks, then exactly one newline.
  void end_header_line() {
    while (pos_ < data_.size() && (data_[pos_] == ' ' || data_[pos_] == '\t' || data_[pos_] == '\r')) ++pos_;
    if (pos_ >= data_.size() || data_[pos_] != '\n') fail("expected the end of the line");
    ++pos_;
  }
  // Skips a whole section body up to and including its "$End<name>" line.
  void skip_section(std::string_view name) {
    const std::string end = fmt::format("$End{}", name);
    std::size_t at = pos_;
    while (true) {
      at = data_.find(end, at);
      if (at == std::string_view::npos) fail(fmt::format("section ${} has no {}", name, end));
      if (at == 0 || data_[at - 1] == '\n' || data_[at - 1] == '\r') break;
      ++at;
    }
    pos_ = at + end.size();
  }
  void expect_end(std::string_view name) {
    skip_whitespace();
    const std::size_t at = pos_;
    const std::string_view found = token();
    if (found.empty()) fail_at(at, fmt::format("unexpected end of file, expected $End{}", name));
    if (found.size() != name.size() + 4 || found.substr(0, 4) != "$End" || found.substr(4) != name) {
      fail_at(at, fmt::format("expected $End{}, found '{}'", name, found.substr(0, 40)));
    }
  }

  // An ASCII integer token.
  int64_t ascii_int(std::string_view what) {
    skip_whitespace();
    const std::size_t at = pos_;
    const std::string_view t = token();
    if (t.empty()) fail_at(at, fmt::format("unexpected end of file, expected {}", what));
    bool ok = false;
    const int64_t value = TextReader::parse_int(t, ok);
    if (!ok) fail_at(at, fmt::format("expected {}, found '{}'", what, t.substr(0, 40)));
    return value;
  }
  double ascii_double(std::string_view what) {
    skip_whitespace();
    const std::size_t at = pos_;
    const std::string_view t = token();
    if (t.empty()) fail_at(at, fmt::format("unexpected end of file, expected {}", what));
    bool ok = false;
    const double value = TextReader::parse_double(t, ok);
    if (!ok) fail_at(at, fmt::format("expected {}, found '{}'", what, t.substr(0, 40)));
    return value;
  }

  template <typename T>
  T raw(std::string_view what) {
    if (remaining() < sizeof(T)) fail(fmt::format("unexpected end of file, expected {}", what));
    T value;
    std::memcpy(&value, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }

  // An entity or physical tag: ASCII integer or binary int.
  int64_t tag(std::string_view what) {
    if (binary_) return raw<int32_t>(what);
    skip_whitespace();
    const std::size_t at = pos_;
    const int64_t value = ascii_int(what);
    if (value < std::numeric_limits<int32_t>::min() || value > std::numeric_limits<int32_t>::max()) {
      fail_at(at, fmt::format("{} {} out of range", what, value));
    }
    return value;
  }
  // A node or element tag: ASCII integer or binary size_t (values beyond int64 clamp to -1).
  int64_t big_tag(std::string_view what) {
    if (!binary_) return ascii_int(what);
    const uint64_t value = raw<uint64_t>(what);
    return value > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()) ? -1
                                                                              : static_cast<int64_t>(value);
  }
  double real(std::string_view what) { return binary_ ? raw<double>(what) : ascii_double(what); }
  // A count of items that each take at least `ascii_tokens` tokens in ASCII or exactly
  // `binary_bytes` bytes in binary: checked against what is left of the file.
  std::size_t count(std::string_view what, std::size_t ascii_tokens, std::size_t binary_bytes) {
    if (!binary_) skip_whitespace();
    const std::size_t at = pos_;
    uint64_t value = 0;
    if (binary_) {
      value = raw<uint64_t>(what);
    } else {
      const int64_t v = ascii_int(what);
      if (v < 0) fail_at(at, fmt::format("negative {} {}", what, v));
      value = static_cast<uint64_t>(v);
    }
    // ASCII: k tokens need at least 2k - 1 bytes (one character and one separator each).
    const std::size_t per_item = binary_ ? binary_bytes : 2 * ascii_tokens;
    const std::size_t left = remaining() + (binary_ ? 0 : 1);
    if (per_item > 0 && value > left / per_item) {
      fail_at(at, fmt::format("{} {} is larger than the rest of the file allows", what, value));
    }
    return static_cast<std::size_t>(value);
  }
  // Skips `tokens` ASCII tokens or `bytes` binary bytes.
  void skip_items(std::size_t tokens, std::size_t bytes, std::string_view what) {
    if (binary_) {
      if (remaining() < bytes) fail(fmt::format("unexpected end of file in {}", what));
      pos_ += bytes;
      return;
    }
    for (std::size_t i = 0; i < tokens; ++i) {
      if (token().empty()) fail(fmt::format("unexpected end of file in {}", what));
    }
  }
  // A double-quoted name on the current line (ASCII even in binary files).
  std::string quoted_name() {
    while (pos_ < data_.size() && (data_[pos_] == ' ' || data_[pos_] == '\t')) ++pos_;
    if (pos_ >= data_.size() || data_[pos_] != '"') fail("expected a quoted physical name");
    const std::size_t close = data_.find('"', pos_ + 1);
    const std::size_t newline = data_.find('\n', pos_ + 1);
    if (close == std::string_view::npos || (newline != std::string_view::npos && newline < close)) {
      fail("unterminated physical name");
    }
    std::string name(data_.substr(pos_ + 1, close - pos_ - 1));
    pos_ = close + 1;
    return name;
  }

 private:
  std::string_view data_;
  std::string file_;
  std::size_t pos_ = 0;
  bool binary_ = false;
};

struct Volume {
  int64_t tag = 0;
  int64_t region = 0;
  std::vector<int64_t> surfaces;  // signed
};

struct SurfaceSides {
  int64_t plus = -1;   // region of the volume listing +s (the normal points out of it)
  int64_t minus = -1;  // region of the volume listing -s
};

struct MshParser {
  MshParser(std::string_view bytes, std::string file_name)
      : cur(bytes, file_name), file(std::move(file_name)) {}

  MshCursor cur;
  std::string file;
  std::map<int64_t, std::string> volume_names;  // dimension-3 physical names
  std::map<int64_t, SurfaceSides> surfaces;     // every surface entity
  bool have_entities = false;
  bool have_nodes = false;
  bool have_elements = false;
  std::unordered_map<int64_t, int32_t> node_index;
  std::vector<Vec3> nodes;
  std::map<int64_t, int32_t> surface_patch;  // surface tag -> patch index (or -1: dropped)
  BoundaryModel model;

  void parse_mesh_format() {
    cur.skip_whitespace();
    const std::size_t at = cur.position();
    const std::string_view version = cur.token();
    if (version.empty()) cur.fail("unexpected end of file in $MeshFormat");
    if (version != "4.1") {
      cur.fail_at(at, fmt::format("MSH version {} not supported (need 4.1)", version.substr(0, 20)));
    }
    const int64_t file_type = cur.ascii_int("file type");
    const int64_t data_size = cur.ascii_int("data size");
    if (file_type != 0 && file_type != 1)
      cur.fail(fmt::format("file type {} is neither 0 (ASCII) nor 1 (binary)", file_type));
    if (file_type == 1) {
      if (data_size != 8)
        cur.fail(fmt::format("binary MSH with data size {} not supported (need 8)", data_size));
      cur.end_header_line();
      cur.set_binary(true);
      const int32_t one = cur.raw<int32_t>("the endianness check");
      if (one != 1) {
        int32_t swapped = 0;
        const auto* bytes = reinterpret_cast<const unsigned char*>(&one);
        for (int i = 0; i < 4; ++i)
          swapped = static_cast<int32_t>((static_cast<uint32_t>(swapped) << 8) | bytes[i]);
        if (swapped == 1) cur.fail("binary MSH in the other byte order (big-endian) not supported");
        cur.fail(fmt::format("bad endianness check {} (expected 1)", one));
      }
    }
    cur.expect_end("MeshFormat");
  }

  void parse_physical_names_body() {
    const bool was_binary = cur.binary();
    cur.set_binary(false);  // $PhysicalNames is ASCII in binary files too
    const std::size_t count = cur.count("number of physical names", 3, 0);
    for (std::size_t i = 0; i < count; ++i) {
      const int64_t dim = cur.ascii_int("physical dimension");
      const int64_t tag = cur.ascii_int("physical tag");
      std::string name = cur.quoted_name();
      if (dim == 3) volume_names[tag] = std::move(name);
    }
    cur.set_binary(was_binary);
    cur.expect_end("PhysicalNames");
  }

  // Physical tags of an entity; returns the first (or nullopt).
  std::optional<int64_t> physical_tags() {
    const std::size_t n = cur.count("number of physical tags", 1, 4);
    std::optional<int64_t> first;
    for (std::size_t i = 0; i < n; ++i) {
      const int64_t t = cur.tag("physical tag");
      if (!first) first = t;
    }
    return first;
  }

  void parse_entities() {
    if (have_entities) cur.fail("second $Entities section");
    have_entities = true;
    if (cur.binary()) cur.end_header_line();
    // Smallest sizes: point = tag x y z nphys (5 tokens, 4+24+8 bytes); others
    // tag + 6 doubles + nphys + nbound (9 tokens, 4+48+16 bytes).
    const std::size_t n_points = cur.count("number of points", 5, 36);
    const std::size_t n_curves = cur.count("number of curves", 9, 68);
    const std::size_t n_surfaces = cur.count("number of surfaces", 9, 68);
    const std::size_t n_volumes = cur.count("number of volumes", 9, 68);
    for (std::size_t i = 0; i < n_points; ++i) {
      cur.tag("point tag");
      for (int k = 0; k < 3; ++k) cur.real("point coordinate");
      physical_tags();
    }
    auto bounded_entity = [&](std::string_view kind, std::vector<int64_t>* bounds) {
      const int64_t tag = cur.tag(fmt::format("{} tag", kind));
      for (int k = 0; k < 6; ++k) cur.real("bounding box coordinate");
      const std::optional<int64_t> physical = physical_tags();
      const std::size_t n = cur.count("number of bounding entities", 1, 4);
      for (std::size_t k = 0; k < n; ++k) {
        const int64_t b = cur.tag("bounding entity tag");
        if (bounds) bounds->push_back(b);
      }
      return std::make_pair(tag, physical);
    };
    for (std::size_t i = 0; i < n_curves; ++i) bounded_entity("curve", nullptr);
    for (std::size_t i = 0; i < n_surfaces; ++i) {
      const std::size_t at = cur.position();
      const int64_t tag = bounded_entity("surface", nullptr).first;
      if (!surfaces.emplace(tag, SurfaceSides{}).second)
        cur.fail_at(at, fmt::format("surface {} listed twice", tag));
    }
    for (std::size_t i = 0; i < n_volumes; ++i) {
      const std::size_t at = cur.position();
      Volume v;
      const auto [tag, physical] = bounded_entity("volume", &v.surfaces);
      v.tag = tag;
      v.region = physical ? *physical : tag;
      if (v.region <= 0 || v.region > std::numeric_limits<int32_t>::max()) {
        cur.fail_at(at, fmt::format("volume {} has region id {} (must be a positive int)", tag, v.region));
      }
      for (const int64_t s : v.surfaces) {
        if (s == 0) cur.fail_at(at, fmt::format("volume {} is bounded by surface 0", tag));
        const int64_t abs_s = s < 0 ? -s : s;
        const auto it = surfaces.find(abs_s);
        if (it == surfaces.end())
          cur.fail_at(at, fmt::format("volume {} is bounded by unknown surface {}", tag, abs_s));
        int64_t& side = s > 0 ? it->second.plus : it->second.minus;
        if (side >= 0) {
          cur.fail_at(
              at, fmt::format("surface {} is listed with sign {} by two volumes", abs_s, s > 0 ? '+' : '-'));
        }
        side = v.region;
      }
    }
    cur.expect_end("Entities");
  }

  void parse_nodes() {
    if (have_nodes) cur.fail("second $Nodes section");
    have_nodes = true;
    if (cur.binary()) cur.end_header_line();
    const std::size_t n_blocks = cur.count("number of node blocks", 4, 20);
    const std::size_t n_nodes = cur.count("number of nodes", 4, 32);
    cur.big_tag("minimum node tag");
    cur.big_tag("maximum node tag");
    if (n_nodes > static_cast<std::size_t>(std::numeric_limits<int32_t>::max())) cur.fail("too many nodes");
    nodes.reserve(n_nodes);
    node_index.reserve(n_nodes);
    for (std::size_t b = 0; b < n_blocks; ++b) {
      const int64_t dim = cur.tag("entity dimension");
      cur.tag("entity tag");
      const int64_t parametric = cur.tag("parametric flag");
      if (dim < 0 || dim > 3) cur.fail(fmt::format("node block of dimension {}", dim));
      if (parametric != 0 && parametric != 1)
        cur.fail(fmt::format("parametric flag {} is neither 0 nor 1", parametric));
      const std::size_t values = 3 + static_cast<std::size_t>(parametric != 0 ? dim : 0);
      const std::size_t n = cur.count("number of nodes in block", 1 + values, 8 * (1 + values));
      if (nodes.size() + n > n_nodes)
        cur.fail(fmt::format("node blocks hold more than the {} nodes announced", n_nodes));
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t at = cur.position();
        const int64_t t = cur.big_tag("node tag");
        if (t <= 0) cur.fail_at(at, fmt::format("node tag {} is not positive", t));
        if (!node_index.emplace(t, static_cast<int32_t>(nodes.size() + i)).second) {
          cur.fail_at(at, fmt::format("node tag {} appears twice", t));
        }
      }
      for (std::size_t i = 0; i < n; ++i) {
        Vec3 p;
        p.x = cur.real("node x");
        p.y = cur.real("node y");
        p.z = cur.real("node z");
        for (std::size_t k = 3; k < values; ++k) cur.real("node parametric coordinate");
        nodes.push_back(p);
      }
    }
    if (nodes.size() != n_nodes)
      cur.fail(fmt::format("node blocks hold {} nodes, {} announced", nodes.size(), n_nodes));
    cur.expect_end("Nodes");
  }

  // Patch index for the triangles of surface `tag` (-1: dropped, both sides one region).
  int32_t patch_of_surface(int64_t tag, std::size_t at) {
    const auto known = surface_patch.find(tag);
    if (known != surface_patch.end()) return known->second;
    const auto it = surfaces.find(tag);
    if (it == surfaces.end())
      cur.fail_at(at, fmt::format("elements on surface {}, which $Entities does not list", tag));
    const SurfaceSides& sides = it->second;
    if (sides.plus < 0 && sides.minus < 0) {
      cur.fail_at(at, fmt::format("surface {} bounds no volume (its region pair is unknown)", tag));
    }
    const RegionPair pair{static_cast<int32_t>(sides.plus < 0 ? 0 : sides.plus),
                          static_cast<int32_t>(sides.minus < 0 ? 0 : sides.minus)};
    int32_t patch = -1;
    if (pair.from != pair.to) {
      patch = static_cast<int32_t>(model.patches.size());
      model.patches.push_back(Patch{fmt::format("surface {}", tag), pair});
    }
    surface_patch.emplace(tag, patch);
    return patch;
  }

  int32_t node(int64_t tag, int64_t element, std::size_t at) {
    const auto it = node_index.find(tag);
    if (it == node_index.end())
      cur.fail_at(at, fmt::format("element {} uses unknown node tag {}", element, tag));
    return it->second;
  }

  void parse_elements() {
    if (have_elements) cur.fail("second $Elements section");
    if (!have_entities) cur.fail("$Elements before $Entities (region pairs unknown)");
    if (!have_nodes) cur.fail("$Elements before $Nodes");
    have_elements = true;
    if (cur.binary()) cur.end_header_line();
    const std::size_t n_blocks = cur.count("number of element blocks", 4, 20);
    const std::size_t n_elements = cur.count("number of elements", 2, 16);
    cur.big_tag("minimum element tag");
    cur.big_tag("maximum element tag");
    std::size_t seen = 0;
    for (std::size_t b = 0; b < n_blocks; ++b) {
      const std::size_t block_at = cur.position();
      const int64_t dim = cur.tag("entity dimension");
      const int64_t entity = cur.tag("entity tag");
      const int64_t type = cur.tag("element type");
      const int per = element_node_count(type);
      if (per == 0) cur.fail_at(block_at, fmt::format("unknown element type {}", type));
      const std::size_t per_element = 1 + static_cast<std::size_t>(per);
      const std::size_t n = cur.count("number of elements in block", per_element, 8 * per_element);
      seen += n;
      if (seen > n_elements)
        cur.fail(fmt::format("element blocks hold more than the {} elements announced", n_elements));
      if (dim != 2 || (type != 2 && type != 3)) {
        cur.skip_items(n * per_element, n * per_element * 8, "an element block");
        continue;
      }
      const int32_t patch = patch_of_surface(entity, block_at);
      for (std::size_t i = 0; i < n; ++i) {
        const int64_t element = cur.big_tag("element tag");
        std::array<int32_t, 4> v{};
        for (int k = 0; k < per; ++k) {
          const std::size_t at = cur.position();
          v[static_cast<std::size_t>(k)] = node(cur.big_tag("node tag"), element, at);
        }
        if (patch < 0) continue;
        if (model.triangles.size() + 2 > static_cast<std::size_t>(std::numeric_limits<int32_t>::max())) {
          cur.fail("too many triangles");
        }
        const RegionPair pair = model.patches[static_cast<std::size_t>(patch)].regions;
        model.triangles.push_back({v[0], v[1], v[2]});
        model.triangle_regions.push_back(pair);
        model.triangle_patch.push_back(patch);
        if (type == 3) {  // quadrangle: split along its 0-2 diagonal
          model.triangles.push_back({v[0], v[2], v[3]});
          model.triangle_regions.push_back(pair);
          model.triangle_patch.push_back(patch);
        }
      }
    }
    if (seen != n_elements)
      cur.fail(fmt::format("element blocks hold {} elements, {} announced", seen, n_elements));
    cur.expect_end("Elements");
  }

  void parse() {
    if (cur.at_end()) throw InvalidInput(fmt::format("{}: empty file", file));
    bool first = true;
    while (!cur.at_end()) {
      const std::size_t at = cur.position();
      const std::string_view header = cur.token();
      if (header.size() < 2 || header.front() != '$') {
        if (first) cur.fail_at(at, "not a Gmsh MSH file (it does not start with $MeshFormat)");
        cur.fail_at(at, fmt::format("expected a section header, found '{}'", header.substr(0, 40)));
      }
      const std::string_view name = header.substr(1);
      if (first && name != "MeshFormat")
        cur.fail_at(at, "not a Gmsh MSH file (it does not start with $MeshFormat)");
      if (name.starts_with("End")) cur.fail_at(at, fmt::format("unexpected {}", header.substr(0, 40)));
      if (name == "MeshFormat") {
        if (!first) cur.fail_at(at, "second $MeshFormat section");
        parse_mesh_format();
      } else if (name == "PhysicalNames") {
        parse_physical_names_body();
      } else if (name == "Entities") {
        parse_entities();
      } else if (name == "Nodes") {
        parse_nodes();
      } else if (name == "Elements") {
        parse_elements();
      } else {
        cur.skip_section(name);
      }
      first = false;
    }
    if (!have_entities)
      throw InvalidInput(fmt::format("{}: no $Entities section (region pairs unknown)", file));
    if (!have_nodes) throw InvalidInput(fmt::format("{}: no $Nodes section", file));
    if (!have_elements) throw InvalidInput(fmt::format("{}: no $Elements section", file));
    if (model.triangles.empty())
      throw InvalidInput(fmt::format("{}: no triangles on surface entities", file));
  }

  // Takes the nodes (canonicalize_boundary_model drops the unreferenced ones) and names the
  // regions in use.
  void finish() {
    model.vertices = std::move(nodes);
    model.region_names[0] = "exterior";
    for (const Patch& p : model.patches) {
      for (const int32_t r : {p.regions.from, p.regions.to}) {
        if (r == 0 || model.region_names.contains(r)) continue;
        const auto named = volume_names.find(r);
        model.region_names[r] = named != volume_names.end() ? named->second : fmt::format("region {}", r);
      }
    }
    model.source = file;
  }
};

}  // namespace
}  // namespace tetpress::io

namespace tetpress {

BoundaryModel read_msh_surfaces(const std::filesystem::path& path) {
  const std::string bytes = io::read_file_bytes(path);
  io::MshParser parser(bytes, path.string());
  parser.parse();
  parser.finish();
  canonicalize_boundary_model(parser.model);
  return std::move(parser.model);
}

}  // namespace tetpress
