// PLY parser (ascii, binary_little_endian, binary_big_endian): vertex x, y, z and the face
// list vertex_indices / vertex_index of any types; every other property and element skipped.
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include <fmt/format.h>

#include "io/surface_readers.hpp"
#include "io/text_reader.hpp"
#include "tetpress/errors.hpp"

namespace tetpress::io {

namespace {

enum class PlyType { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

std::optional<PlyType> ply_type(std::string_view name) {
  if (name == "char" || name == "int8") return PlyType::int8;
  if (name == "uchar" || name == "uint8") return PlyType::uint8;
  if (name == "short" || name == "int16") return PlyType::int16;
  if (name == "ushort" || name == "uint16") return PlyType::uint16;
  if (name == "int" || name == "int32") return PlyType::int32;
  if (name == "uint" || name == "uint32") return PlyType::uint32;
  if (name == "float" || name == "float32") return PlyType::float32;
  if (name == "double" || name == "float64") return PlyType::float64;
  return std::nullopt;
}

constexpr std::size_t type_size(PlyType type) {
  switch (type) {
    case PlyType::int8:
    case PlyType::uint8:
      return 1;
    case PlyType::int16:
    case PlyType::uint16:
      return 2;
    case PlyType::int32:
    case PlyType::uint32:
    case PlyType::float32:
      return 4;
    case PlyType::float64:
      return 8;
  }
  return 1;
}

constexpr bool is_float_type(PlyType type) {
  return type == PlyType::float32 || type == PlyType::float64;
}

struct PlyProperty {
  std::string name;
  bool is_list = false;
  PlyType count_type = PlyType::uint8;  // lists only
  PlyType type = PlyType::float32;      // the value type (of the items, for lists)
};

struct PlyElement {
  std::string name;
  int64_t count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { ascii, little_endian, big_endian };

// One value as it was stored: an integer type keeps its exact value, a float type its double.
struct PlyValue {
  int64_t integer = 0;
  double real = 0.0;
  bool is_real = false;
};

int64_t saturating_mul(int64_t a, int64_t b) {
  if (a == 0 || b == 0) return 0;
  if (a > std::numeric_limits<int64_t>::max() / b) return std::numeric_limits<int64_t>::max();
  return a * b;
}

int64_t saturating_add(int64_t a, int64_t b) {
  return a > std::numeric_limits<int64_t>::max() - b ? std::numeric_limits<int64_t>::max() : a + b;
}

class PlyParser {
 public:
  PlyParser(std::string_view bytes, const std::string& file_name)
      : bytes_(bytes), file_(file_name), reader_(bytes, file_name) {}

  SurfaceMesh parse() {
    parse_header();
    locate_mesh_properties();
    check_size();
    mesh_.vertices.resize(static_cast<std::size_t>(vertex_count_));
    if (face_element_ >= 0)
      mesh_.triangles.reserve(
          static_cast<std::size_t>(elements_[static_cast<std::size_t>(face_element_)].count));
    pos_ = reader_.position();
    for (std::size_t e = 0; e < elements_.size(); ++e) read_element(e);
    require_triangles(mesh_, file_);
    return std::move(mesh_);
  }

 private:
  // ---- header ----
  void parse_header() {
    const std::string_view magic = trim(reader_.next_line());
    if (magic != "ply") reader_.fail_at(0, "not a PLY file (first line is not 'ply')");
    bool have_format = false;
    for (;;) {
      if (reader_.at_end()) reader_.fail("unexpected end of file in the PLY header (no 'end_header')");
      const std::size_t line_start = reader_.position();
      const std::string_view line = reader_.next_line();
      std::vector<std::string_view> words = split(line);
      if (words.empty()) continue;
      const std::string_view keyword = words[0];
      const auto fail_here = [&](std::string_view message) { reader_.fail_at(line_start, message); };
      if (keyword == "end_header") {
        break;
      } else if (keyword == "comment" || keyword == "obj_info") {
        continue;
      } else if (keyword == "format") {
        if (words.size() < 2) fail_here("'format' without a format");
        if (words[1] == "ascii") {
          format_ = PlyFormat::ascii;
        } else if (words[1] == "binary_little_endian") {
          format_ = PlyFormat::little_endian;
        } else if (words[1] == "binary_big_endian") {
          format_ = PlyFormat::big_endian;
        } else {
          fail_here(fmt::format("unknown PLY format '{}'", words[1].substr(0, 40)));
        }
        have_format = true;
      } else if (keyword == "element") {
        if (words.size() != 3) fail_here("expected 'element NAME COUNT'");
        bool ok = false;
        const int64_t count = TextReader::parse_int(words[2], ok);
        if (!ok || count < 0) fail_here(fmt::format("bad element count '{}'", words[2].substr(0, 40)));
        elements_.push_back({std::string(words[1]), count, {}});
      } else if (keyword == "property") {
        if (elements_.empty()) fail_here("'property' before any 'element'");
        PlyProperty property;
        if (words.size() == 5 && words[1] == "list") {
          const auto count_type = ply_type(words[2]);
          const auto item_type = ply_type(words[3]);
          if (!count_type || is_float_type(*count_type))
            fail_here(fmt::format("bad list count type '{}'", words[2].substr(0, 40)));
          if (!item_type) fail_here(fmt::format("unknown property type '{}'", words[3].substr(0, 40)));
          property = {std::string(words[4]), true, *count_type, *item_type};
        } else if (words.size() == 3) {
          const auto type = ply_type(words[1]);
          if (!type) fail_here(fmt::format("unknown property type '{}'", words[1].substr(0, 40)));
          property = {std::string(words[2]), false, PlyType::uint8, *type};
        } else {
          fail_here("expected 'property TYPE NAME' or 'property list COUNT_TYPE ITEM_TYPE NAME'");
        }
        elements_.back().properties.push_back(std::move(property));
      } else {
        fail_here(fmt::format("unknown PLY header keyword '{}'", keyword.substr(0, 40)));
      }
    }
    if (!have_format) reader_.fail("PLY header without 'format'");
  }

  void locate_mesh_properties() {
    for (std::size_t e = 0; e < elements_.size(); ++e) {
      const PlyElement& element = elements_[e];
      if (element.name == "vertex" && vertex_element_ < 0) {
        vertex_element_ = static_cast<int>(e);
        for (std::size_t p = 0; p < element.properties.size(); ++p) {
          const PlyProperty& property = element.properties[p];
          if (property.is_list) continue;
          if (property.name == "x") xyz_[0] = static_cast<int>(p);
          if (property.name == "y") xyz_[1] = static_cast<int>(p);
          if (property.name == "z") xyz_[2] = static_cast<int>(p);
        }
      } else if (element.name == "face" && face_element_ < 0) {
        face_element_ = static_cast<int>(e);
        for (std::size_t p = 0; p < element.properties.size(); ++p) {
          const PlyProperty& property = element.properties[p];
          if (property.is_list && (property.name == "vertex_indices" || property.name == "vertex_index")) {
            face_list_ = static_cast<int>(p);
            break;
          }
        }
      }
    }
    if (vertex_element_ < 0) fail_file(file_, "PLY header has no 'vertex' element");
    if (xyz_[0] < 0 || xyz_[1] < 0 || xyz_[2] < 0) fail_file(file_, "PLY 'vertex' element lacks x, y or z");
    if (face_element_ >= 0 && face_list_ < 0) {
      fail_file(file_, "PLY 'face' element has no list property 'vertex_indices' or 'vertex_index'");
    }
    vertex_count_ = elements_[static_cast<std::size_t>(vertex_element_)].count;
    constexpr int64_t max_count = std::numeric_limits<int32_t>::max();
    if (vertex_count_ > max_count)
      fail_file(file_, fmt::format("PLY vertex count {} is too large", vertex_count_));
    if (face_element_ >= 0 && elements_[static_cast<std::size_t>(face_element_)].count > max_count) {
      fail_file(file_, fmt::format("PLY face count {} is too large",
                                   elements_[static_cast<std::size_t>(face_element_)].count));
    }
  }

  // Fails when the element counts need more bytes than the data can hold (before allocating).
  void check_size() const {
    int64_t needed = 0;  // ascii: values; binary: bytes
    for (const PlyElement& element : elements_) {
      int64_t per_instance = 0;
      for (const PlyProperty& property : element.properties) {
        if (format_ == PlyFormat::ascii) {
          per_instance += 1;
        } else {
          per_instance +=
              static_cast<int64_t>(type_size(property.is_list ? property.count_type : property.type));
        }
      }
      needed = saturating_add(needed, saturating_mul(per_instance, element.count));
    }
    // In ascii every value takes at least one character and one separator (but the last).
    const int64_t bytes_needed = format_ == PlyFormat::ascii ? saturating_mul(needed, 2) - 1 : needed;
    const auto left = static_cast<int64_t>(bytes_.size() - reader_.position());
    if (bytes_needed > left) {
      fail_file(file_, fmt::format(
                           "PLY header counts need at least {} bytes of data, but the file has only {} after "
                           "the header",
                           bytes_needed, left));
    }
  }

  // ---- data ----
  void read_element(std::size_t e) {
    const PlyElement& element = elements_[e];
    const bool is_vertex = static_cast<int>(e) == vertex_element_;
    const bool is_face = static_cast<int>(e) == face_element_;
    if (element.properties.empty()) return;
    for (int64_t i = 0; i < element.count; ++i) {
      for (std::size_t p = 0; p < element.properties.size(); ++p) {
        const PlyProperty& property = element.properties[p];
        if (is_face && static_cast<int>(p) == face_list_) {
          read_face(property, i);
        } else if (property.is_list) {
          const std::size_t at = value_start();
          const int64_t count = read_list_count(property, at);
          for (int64_t k = 0; k < count; ++k) read_value(property.type);
        } else {
          const PlyValue value = read_value(property.type);
          if (is_vertex) {
            for (int axis = 0; axis < 3; ++axis) {
              if (static_cast<int>(p) == xyz_[axis]) {
                mesh_.vertices[static_cast<std::size_t>(i)][axis] =
                    value.is_real ? value.real : static_cast<double>(value.integer);
              }
            }
          }
        }
      }
    }
  }

  int64_t read_list_count(const PlyProperty& property, std::size_t at) {
    const PlyValue value = read_value(property.count_type);
    if (value.integer < 0) fail_here(at, fmt::format("negative list count {}", value.integer));
    if (format_ != PlyFormat::ascii) {
      const auto need = saturating_mul(value.integer, static_cast<int64_t>(type_size(property.type)));
      if (need > static_cast<int64_t>(bytes_.size() - pos_)) {
        fail_here(at, fmt::format("list of {} values runs past the end of the file", value.integer));
      }
    }
    return value.integer;
  }

  void read_face(const PlyProperty& property, int64_t face) {
    const std::size_t at = value_start();
    const int64_t count = read_list_count(property, at);
    if (count < 3) fail_here(at, fmt::format("face {} has {} vertices (at least 3 needed)", face, count));
    polygon_.clear();
    for (int64_t k = 0; k < count; ++k) {
      const std::size_t index_at = value_start();
      const PlyValue value = read_value(property.type);
      int64_t index = value.integer;
      if (value.is_real) {
        if (!(value.real >= 0.0 && value.real < static_cast<double>(vertex_count_)) ||
            std::floor(value.real) != value.real) {
          fail_here(index_at, fmt::format("face index {} is not a vertex index ({} vertices)", value.real,
                                          vertex_count_));
        }
        index = static_cast<int64_t>(value.real);
      }
      if (index < 0 || index >= vertex_count_) {
        fail_here(index_at, fmt::format("face index {} out of range ({} vertices)", index, vertex_count_));
      }
      polygon_.push_back(static_cast<int32_t>(index));
    }
    append_fan(mesh_.triangles, polygon_);
  }

  // Where the next value starts (after the separators in ascii), for messages.
  std::size_t value_start() {
    if (format_ == PlyFormat::ascii) {
      reader_.set_position(pos_);
      reader_.skip_whitespace();
      pos_ = reader_.position();
    }
    return pos_;
  }

  PlyValue read_value(PlyType type) {
    if (format_ == PlyFormat::ascii) return read_ascii_value(type);
    const std::size_t size = type_size(type);
    if (bytes_.size() - pos_ < size) fail_here(pos_, "unexpected end of file in the PLY data");
    std::array<unsigned char, 8> raw{};
    std::memcpy(raw.data(), bytes_.data() + pos_, size);
    pos_ += size;
    const bool file_little = format_ == PlyFormat::little_endian;
    if (file_little != (std::endian::native == std::endian::little)) {
      for (std::size_t i = 0; i < size / 2; ++i) std::swap(raw[i], raw[size - 1 - i]);
    }
    PlyValue value;
    switch (type) {
      case PlyType::int8:
        value.integer = load<int8_t>(raw);
        break;
      case PlyType::uint8:
        value.integer = load<uint8_t>(raw);
        break;
      case PlyType::int16:
        value.integer = load<int16_t>(raw);
        break;
      case PlyType::uint16:
        value.integer = load<uint16_t>(raw);
        break;
      case PlyType::int32:
        value.integer = load<int32_t>(raw);
        break;
      case PlyType::uint32:
        value.integer = load<uint32_t>(raw);
        break;
      case PlyType::float32:
        value.real = load<float>(raw);
        value.is_real = true;
        break;
      case PlyType::float64:
        value.real = load<double>(raw);
        value.is_real = true;
        break;
    }
    return value;
  }

  template <class T>
  static T load(const std::array<unsigned char, 8>& raw) {
    T value;
    std::memcpy(&value, raw.data(), sizeof(T));
    return value;
  }

  PlyValue read_ascii_value(PlyType type) {
    reader_.set_position(pos_);
    reader_.skip_whitespace();
    const std::size_t at = reader_.position();
    const std::string_view token = reader_.next_token();
    pos_ = reader_.position();
    if (token.empty()) reader_.fail_at(at, "unexpected end of file in the PLY data");
    bool ok = false;
    PlyValue value;
    if (is_float_type(type)) {
      value.real = TextReader::parse_double(token, ok);
      value.is_real = true;
    } else {
      value.integer = TextReader::parse_int(token, ok);
      if (ok && !fits(type, value.integer)) ok = false;
    }
    if (!ok) reader_.fail_at(at, fmt::format("bad PLY value '{}'", token.substr(0, 40)));
    return value;
  }

  static bool fits(PlyType type, int64_t v) {
    switch (type) {
      case PlyType::int8:
        return v >= -128 && v <= 127;
      case PlyType::uint8:
        return v >= 0 && v <= 255;
      case PlyType::int16:
        return v >= -32768 && v <= 32767;
      case PlyType::uint16:
        return v >= 0 && v <= 65535;
      case PlyType::int32:
        return v >= std::numeric_limits<int32_t>::min() && v <= std::numeric_limits<int32_t>::max();
      case PlyType::uint32:
        return v >= 0 && v <= std::numeric_limits<uint32_t>::max();
      default:
        return true;
    }
  }

  [[noreturn]] void fail_here(std::size_t at, std::string_view message) const {
    if (format_ == PlyFormat::ascii) reader_.fail_at(at, message);
    fail_at_byte(file_, at, message);
  }

  static std::string_view trim(std::string_view s) {
    while (!s.empty() && TextReader::is_space(s.front())) s.remove_prefix(1);
    while (!s.empty() && TextReader::is_space(s.back())) s.remove_suffix(1);
    return s;
  }

  static std::vector<std::string_view> split(std::string_view line) {
    std::vector<std::string_view> words;
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && TextReader::is_space(line[i])) ++i;
      const std::size_t start = i;
      while (i < line.size() && !TextReader::is_space(line[i])) ++i;
      if (i > start) words.push_back(line.substr(start, i - start));
    }
    return words;
  }

  std::string_view bytes_;
  const std::string& file_;
  TextReader reader_;
  PlyFormat format_ = PlyFormat::ascii;
  std::vector<PlyElement> elements_;
  int vertex_element_ = -1;
  int face_element_ = -1;
  int face_list_ = -1;
  std::array<int, 3> xyz_{-1, -1, -1};
  int64_t vertex_count_ = 0;
  std::size_t pos_ = 0;
  SurfaceMesh mesh_;
  std::vector<int32_t> polygon_;
};

}  // namespace

SurfaceMesh parse_ply(std::string_view bytes, const std::string& file_name) {
  require_not_empty(bytes, file_name);
  return PlyParser(bytes, file_name).parse();
}

}  // namespace tetpress::io
