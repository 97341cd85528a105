// Helpers of the multi-region reader tests: a scratch folder, file writing, an ASCII to
// binary MSH 4.1 converter (independent of the reader) and region facts of a model.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "tetpress/boundary_model.hpp"

namespace tetpress::test {

// A fresh folder under the system temp folder (or /dev/shm when `in_memory` and it exists:
// rewriting a file thousands of times is slow on some disk file systems), removed with the object.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag, bool in_memory = false) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "tetpress-io-model-" + tag;
    if (info) name += std::string("-") + info->test_suite_name() + "-" + info->name();
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    std::error_code ec;
    const bool shm = in_memory && std::filesystem::is_directory("/dev/shm", ec);
    path_ = (shm ? std::filesystem::path("/dev/shm") : std::filesystem::temp_directory_path()) / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path file(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline void write_file(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

inline std::string read_whole_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Converts an ASCII MSH 4.1 file (one entity / node tag / coordinate row / element per line,
// as Gmsh writes it) to binary MSH 4.1 (data size 8, native byte order). Sections other
// than $Entities, $Nodes and $Elements are copied as they are.
class MshBinaryWriter {
 public:
  static std::string convert(const std::string& ascii) {
    MshBinaryWriter w(ascii);
    return w.run();
  }

 private:
  explicit MshBinaryWriter(const std::string& ascii) {
    std::istringstream in(ascii);
    std::string line;
    while (std::getline(in, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      lines_.push_back(line);
    }
  }

  std::vector<std::string> tokens(const std::string& line) const {
    std::istringstream in(line);
    std::vector<std::string> out;
    std::string t;
    while (in >> t) out.push_back(t);
    return out;
  }
  std::vector<std::string> next_tokens() { return tokens(lines_.at(at_++)); }

  template <typename T>
  void put(T value) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    out_.append(bytes, sizeof(T));
  }
  void put_int(const std::string& t) { put<int32_t>(static_cast<int32_t>(std::stoll(t))); }
  void put_size(const std::string& t) { put<uint64_t>(static_cast<uint64_t>(std::stoull(t))); }
  void put_double(const std::string& t) { put<double>(std::strtod(t.c_str(), nullptr)); }

  void entities() {
    const auto counts = next_tokens();
    for (const auto& c : counts) put_size(c);
    for (int dim = 0; dim < 4; ++dim) {
      const auto n = std::stoull(counts.at(static_cast<std::size_t>(dim)));
      for (uint64_t i = 0; i < n; ++i) {
        const auto t = next_tokens();
        std::size_t k = 0;
        put_int(t.at(k++));
        for (int c = 0; c < (dim == 0 ? 3 : 6); ++c) put_double(t.at(k++));
        const auto n_phys = std::stoull(t.at(k));
        put_size(t.at(k++));
        for (uint64_t p = 0; p < n_phys; ++p) put_int(t.at(k++));
        if (dim == 0) continue;
        const auto n_bound = std::stoull(t.at(k));
        put_size(t.at(k++));
        for (uint64_t b = 0; b < n_bound; ++b) put_int(t.at(k++));
      }
    }
  }
  void nodes() {
    const auto header = next_tokens();
    for (const auto& h : header) put_size(h);
    const auto blocks = std::stoull(header.at(0));
    for (uint64_t b = 0; b < blocks; ++b) {
      const auto t = next_tokens();
      put_int(t.at(0));
      put_int(t.at(1));
      put_int(t.at(2));
      put_size(t.at(3));
      const auto n = std::stoull(t.at(3));
      for (uint64_t i = 0; i < n; ++i) put_size(next_tokens().at(0));
      for (uint64_t i = 0; i < n; ++i) {
        for (const auto& c : next_tokens()) put_double(c);
      }
    }
  }
  void elements() {
    const auto header = next_tokens();
    for (const auto& h : header) put_size(h);
    const auto blocks = std::stoull(header.at(0));
    for (uint64_t b = 0; b < blocks; ++b) {
      const auto t = next_tokens();
      put_int(t.at(0));
      put_int(t.at(1));
      put_int(t.at(2));
      put_size(t.at(3));
      const auto n = std::stoull(t.at(3));
      for (uint64_t i = 0; i < n; ++i) {
        for (const auto& v : next_tokens()) put_size(v);
      }
    }
  }

  std::string run() {
    while (at_ < lines_.size()) {
      const std::string line = lines_[at_++];
      if (line.empty()) continue;
      if (line == "$MeshFormat") {
        out_ += "$MeshFormat\n4.1 1 8\n";
        put<int32_t>(1);
        out_ += "\n$EndMeshFormat\n";
        while (at_ < lines_.size() && lines_[at_] != "$EndMeshFormat") ++at_;
        ++at_;
        continue;
      }
      const bool binary_section = line == "$Entities" || line == "$Nodes" || line == "$Elements";
      if (!binary_section) {
        out_ += line + "\n";
        continue;
      }
      out_ += line + "\n";
      if (line == "$Entities") entities();
      if (line == "$Nodes") nodes();
      if (line == "$Elements") elements();
      out_ += "\n";
      out_ += lines_.at(at_++) + "\n";  // the $End line
    }
    return out_;
  }

  std::vector<std::string> lines_;
  std::size_t at_ = 0;
  std::string out_;
};

// Six times the signed volume enclosed by region r's outward boundary (triangles with
// from == r as they are, with to == r flipped), and its triangle count.
struct RegionFacts {
  std::size_t triangles = 0;
  double volume = 0.0;
};

// Index of the patch named `name`, -1 when none (the readers order patches canonically,
// not as the file lists them).
inline int32_t patch_named(const BoundaryModel& m, const std::string& name) {
  for (std::size_t p = 0; p < m.patches.size(); ++p) {
    if (m.patches[p].name == name) return static_cast<int32_t>(p);
  }
  return -1;
}

// The region pair of the patch named `name` ({-1, -1} and a test failure when none).
inline RegionPair regions_of_patch(const BoundaryModel& m, const std::string& name) {
  const int32_t p = patch_named(m, name);
  if (p < 0) {
    ADD_FAILURE() << "no patch named " << name;
    return RegionPair{-1, -1};
  }
  return m.patches[static_cast<std::size_t>(p)].regions;
}

// A triangle by its corner positions, rotated (orientation kept) to start at the
// lexicographically smallest corner.
using PositionTriangle = std::array<std::array<double, 3>, 3>;

inline PositionTriangle position_triangle(const std::array<Vec3, 3>& corners) {
  PositionTriangle t{};
  for (std::size_t k = 0; k < 3; ++k) t[k] = {corners[k].x, corners[k].y, corners[k].z};
  std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  return t;
}

// The triangles of patch `p` (all triangles when p < 0) as sorted position triangles.
inline std::vector<PositionTriangle> patch_triangles(const BoundaryModel& m, int32_t p) {
  std::vector<PositionTriangle> out;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    if (p >= 0 && m.triangle_patch[t] != p) continue;
    std::array<Vec3, 3> corners;
    for (std::size_t k = 0; k < 3; ++k) corners[k] = m.vertices[static_cast<std::size_t>(m.triangles[t][k])];
    out.push_back(position_triangle(corners));
  }
  std::sort(out.begin(), out.end());
  return out;
}

inline bool has_triangle(const BoundaryModel& m, int32_t p, const std::array<Vec3, 3>& corners) {
  const auto all = patch_triangles(m, p);
  return std::binary_search(all.begin(), all.end(), position_triangle(corners));
}

inline std::map<int32_t, RegionFacts> region_facts(const BoundaryModel& m) {
  std::map<int32_t, RegionFacts> facts;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const Triangle& tri = m.triangles[t];
    const Vec3& a = m.vertices[static_cast<std::size_t>(tri[0])];
    const Vec3& b = m.vertices[static_cast<std::size_t>(tri[1])];
    const Vec3& c = m.vertices[static_cast<std::size_t>(tri[2])];
    const double v = signed_volume6(Vec3{}, a, b, c) / 6.0;
    const RegionPair p = m.triangle_regions[t];
    facts[p.from].triangles += 1;
    facts[p.from].volume += v;
    facts[p.to].triangles += 1;
    facts[p.to].volume -= v;
  }
  return facts;
}

}  // namespace tetpress::test
