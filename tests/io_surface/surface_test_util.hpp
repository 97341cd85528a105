// Helpers of the single-surface reader tests: a per-process temporary folder, writing files,
// and small writers of OFF, STL (ASCII, binary) and PLY (ascii, binary LE/BE) used as oracles.
#pragma once

#include <unistd.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "tetpress/boundary_model.hpp"

namespace tetpress::test {

inline std::filesystem::path temp_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / fmt::format("tetpress_io_surface_{}", ::getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::filesystem::path write_file(const std::string& name, std::string_view bytes) {
  const std::filesystem::path path = temp_dir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  EXPECT_TRUE(out.good()) << path;
  return path;
}

// The regular tetrahedron of the tests, outward oriented.
inline SurfaceMesh tetrahedron() {
  return {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}};
}

inline void expect_mesh(const SurfaceMesh& mesh, const std::vector<Vec3>& vertices,
                        const std::vector<Triangle>& triangles) {
  ASSERT_EQ(mesh.vertices.size(), vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    EXPECT_EQ(mesh.vertices[i], vertices[i]) << "vertex " << i;
  }
  ASSERT_EQ(mesh.triangles.size(), triangles.size());
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    EXPECT_EQ(mesh.triangles[i], triangles[i]) << "triangle " << i;
  }
}

inline void expect_mesh(const SurfaceMesh& mesh, const SurfaceMesh& expected) {
  expect_mesh(mesh, expected.vertices, expected.triangles);
}

// Shortest round-trip decimal of a double.
inline std::string num(double x) {
  return fmt::format("{}", x);
}

inline std::string write_off_text(const SurfaceMesh& m) {
  std::string s = fmt::format("OFF\n{} {} 0\n", m.vertices.size(), m.triangles.size());
  for (const Vec3& v : m.vertices) s += fmt::format("{} {} {}\n", num(v.x), num(v.y), num(v.z));
  for (const Triangle& t : m.triangles) s += fmt::format("3 {} {} {}\n", t[0], t[1], t[2]);
  return s;
}

inline std::string write_stl_ascii(const SurfaceMesh& m) {
  std::string s = "solid test\n";
  for (const Triangle& t : m.triangles) {
    s += "  facet normal 0 0 0\n    outer loop\n";
    for (const int32_t i : t) {
      const Vec3& v = m.vertices[static_cast<std::size_t>(i)];
      s += fmt::format("      vertex {} {} {}\n", num(v.x), num(v.y), num(v.z));
    }
    s += "    endloop\n  endfacet\n";
  }
  s += "endsolid test\n";
  return s;
}

template <class T>
void append_raw(std::string& s, T value, bool big_endian = false) {
  unsigned char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(raw[i], raw[sizeof(T) - 1 - i]);
  }
  s.append(reinterpret_cast<const char*>(raw), sizeof(T));
}

inline std::string write_stl_binary(const SurfaceMesh& m, std::string header = "binary stl") {
  header.resize(80, ' ');
  std::string s = header;
  append_raw<uint32_t>(s, static_cast<uint32_t>(m.triangles.size()));
  for (const Triangle& t : m.triangles) {
    for (int k = 0; k < 3; ++k) append_raw<float>(s, 0.0f);
    for (const int32_t i : t) {
      const Vec3& v = m.vertices[static_cast<std::size_t>(i)];
      append_raw<float>(s, static_cast<float>(v.x));
      append_raw<float>(s, static_cast<float>(v.y));
      append_raw<float>(s, static_cast<float>(v.z));
    }
    append_raw<uint16_t>(s, 0);
  }
  return s;
}

inline std::string write_ply_ascii(const SurfaceMesh& m) {
  std::string s = fmt::format(
      "ply\nformat ascii 1.0\ncomment written by the test\nelement vertex {}\nproperty double x\n"
      "property double y\nproperty double z\nelement face {}\nproperty list uchar int "
      "vertex_indices\nend_header\n",
      m.vertices.size(), m.triangles.size());
  for (const Vec3& v : m.vertices) s += fmt::format("{} {} {}\n", num(v.x), num(v.y), num(v.z));
  for (const Triangle& t : m.triangles) s += fmt::format("3 {} {} {}\n", t[0], t[1], t[2]);
  return s;
}

// Binary PLY: coordinates as float or double, list count as uchar (1) or int (4), indices int.
inline std::string write_ply_binary(const SurfaceMesh& m, bool big_endian, bool doubles, bool int_counts) {
  std::string s = fmt::format(
      "ply\nformat {} 1.0\nelement vertex {}\nproperty {} x\nproperty {} y\nproperty {} z\nelement face {}\n"
      "property list {} int vertex_indices\nend_header\n",
      big_endian ? "binary_big_endian" : "binary_little_endian", m.vertices.size(),
      doubles ? "double" : "float", doubles ? "double" : "float", doubles ? "double" : "float",
      m.triangles.size(), int_counts ? "int" : "uchar");
  for (const Vec3& v : m.vertices) {
    for (int axis = 0; axis < 3; ++axis) {
      if (doubles) {
        append_raw<double>(s, v[axis], big_endian);
      } else {
        append_raw<float>(s, static_cast<float>(v[axis]), big_endian);
      }
    }
  }
  for (const Triangle& t : m.triangles) {
    if (int_counts) {
      append_raw<int32_t>(s, 3, big_endian);
    } else {
      append_raw<uint8_t>(s, 3, big_endian);
    }
    for (const int32_t i : t) append_raw<int32_t>(s, i, big_endian);
  }
  return s;
}

// The corner positions of every triangle, in order (compares meshes up to vertex numbering).
inline std::vector<Vec3> corners(const SurfaceMesh& m) {
  std::vector<Vec3> result;
  for (const Triangle& t : m.triangles) {
    for (const int32_t i : t) result.push_back(m.vertices.at(static_cast<std::size_t>(i)));
  }
  return result;
}

// A double rounded to float. Through a volatile: GCC 12.2 at -O2 (SLP vectorizer) folds
// away the rounding in Vec3{float(v.x), float(v.y), float(v.z)} for x and y.
inline double round_to_float(double x) {
  volatile float f = static_cast<float>(x);
  return f;
}

// The mesh with its coordinates rounded to float (what binary STL and float PLY store).
inline SurfaceMesh rounded_to_float(SurfaceMesh m) {
  for (Vec3& v : m.vertices) {
    for (int axis = 0; axis < 3; ++axis) v[axis] = round_to_float(v[axis]);
  }
  return m;
}

}  // namespace tetpress::test
