// Throughput of the surface readers: writes a ~1M-triangle UV sphere as OBJ, OFF, PLY (binary)
// and STL (binary) to a temporary folder and reports bytes/s of each reader (file read included).
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include "tetpress/io.hpp"

namespace tetpress {
namespace {

// A UV sphere with `slices` x `stacks` cells: 2 * slices * (stacks - 1) triangles.
SurfaceMesh sphere(int slices, int stacks) {
  SurfaceMesh m;
  m.vertices.push_back({0, 0, 1});
  for (int i = 1; i < stacks; ++i) {
    const double theta = std::numbers::pi * i / stacks;
    for (int j = 0; j < slices; ++j) {
      const double phi = 2 * std::numbers::pi * j / slices;
      m.vertices.push_back(
          {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)});
    }
  }
  m.vertices.push_back({0, 0, -1});
  const auto ring = [&](int i, int j) { return 1 + (i - 1) * slices + (j % slices); };
  const int south = static_cast<int>(m.vertices.size()) - 1;
  for (int j = 0; j < slices; ++j) m.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
  for (int i = 1; i + 1 < stacks; ++i) {
    for (int j = 0; j < slices; ++j) {
      m.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  }
  for (int j = 0; j < slices; ++j)
    m.triangles.push_back({south, ring(stacks - 1, j + 1), ring(stacks - 1, j)});
  return m;
}

const SurfaceMesh& big_sphere() {
  static const SurfaceMesh mesh = sphere(1000, 501);  // 1,000,000 triangles, 499,002 vertices
  return mesh;
}

template <class T>
void append_raw(std::string& s, T value) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  s.append(raw, sizeof(T));
}

std::filesystem::path write(const std::string& name, const std::string& bytes) {
  const auto path =
      std::filesystem::temp_directory_path() / fmt::format("tetpress_bench_io_{}_{}", ::getpid(), name);
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

std::filesystem::path sphere_file(const std::string& format) {
  const SurfaceMesh& m = big_sphere();
  std::string s;
  if (format == "obj") {
    s = "# UV sphere\n";
    for (const Vec3& v : m.vertices)
      fmt::format_to(std::back_inserter(s), "v {:.6f} {:.6f} {:.6f}\n", v.x, v.y, v.z);
    for (const Triangle& t : m.triangles)
      fmt::format_to(std::back_inserter(s), "f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
  } else if (format == "off") {
    s = fmt::format("OFF\n{} {} 0\n", m.vertices.size(), m.triangles.size());
    for (const Vec3& v : m.vertices)
      fmt::format_to(std::back_inserter(s), "{:.6f} {:.6f} {:.6f}\n", v.x, v.y, v.z);
    for (const Triangle& t : m.triangles)
      fmt::format_to(std::back_inserter(s), "3 {} {} {}\n", t[0], t[1], t[2]);
  } else if (format == "ply") {
    s = fmt::format(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\n"
        "property float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        m.vertices.size(), m.triangles.size());
    for (const Vec3& v : m.vertices) {
      append_raw(s, static_cast<float>(v.x));
      append_raw(s, static_cast<float>(v.y));
      append_raw(s, static_cast<float>(v.z));
    }
    for (const Triangle& t : m.triangles) {
      append_raw<uint8_t>(s, 3);
      for (const int32_t i : t) append_raw(s, i);
    }
  } else {  // binary stl
    s.assign(80, ' ');
    append_raw(s, static_cast<uint32_t>(m.triangles.size()));
    for (const Triangle& t : m.triangles) {
      for (int k = 0; k < 3; ++k) append_raw(s, 0.0f);
      for (const int32_t i : t) {
        const Vec3& v = m.vertices[static_cast<std::size_t>(i)];
        append_raw(s, static_cast<float>(v.x));
        append_raw(s, static_cast<float>(v.y));
        append_raw(s, static_cast<float>(v.z));
      }
      append_raw<uint16_t>(s, 0);
    }
  }
  return write("sphere." + format, s);
}

void run(benchmark::State& state, const std::string& format) {
  const std::filesystem::path path = sphere_file(format);
  const auto size = static_cast<int64_t>(std::filesystem::file_size(path));
  std::size_t triangles = 0;
  for (auto _ : state) {
    const SurfaceMesh mesh = read_surface(path);
    triangles = mesh.triangles.size();
    benchmark::DoNotOptimize(mesh.vertices.data());
  }
  state.SetBytesProcessed(state.iterations() * size);
  state.counters["file_MB"] = static_cast<double>(size) / 1e6;
  state.counters["triangles"] = static_cast<double>(triangles);
  state.counters["tri_per_s"] = benchmark::Counter(
      static_cast<double>(triangles) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  std::filesystem::remove(path);
}

void BM_read_obj(benchmark::State& state) {
  run(state, "obj");
}
void BM_read_off(benchmark::State& state) {
  run(state, "off");
}
void BM_read_ply_binary(benchmark::State& state) {
  run(state, "ply");
}
void BM_read_stl_binary(benchmark::State& state) {
  run(state, "stl");
}

BENCHMARK(BM_read_obj)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_read_off)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_read_ply_binary)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_read_stl_binary)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
}  // namespace tetpress

BENCHMARK_MAIN();
