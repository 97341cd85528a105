// Throughput of the tet mesh writers: a jittered Kuhn box of ~1M tets in two regions, written
// as MSH 4.1 (ASCII and binary), Medit .mesh and VTU; reports tets/s of each (file write included).
#include <unistd.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include "tetpress/geometry.hpp"
#include "tetpress/writers.hpp"

namespace tetpress {
namespace {

// n^3 cubes of six Kuhn tets each; x < n/2 is region 1, the rest region 2; interior vertices
// moved by up to a tenth of a cell (random digits, as a real mesh's coordinates have).
TetMesh kuhn_box(int n) {
  TetMesh m;
  const auto id = [n](int i, int j, int k) { return static_cast<int32_t>((k * (n + 1) + j) * (n + 1) + i); };
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.1, 0.1);
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const bool interior = i > 0 && i < n && j > 0 && j < n && k > 0 && k < n;
        Vec3 p{double(i), double(j), double(k)};
        if (interior) p += Vec3{jitter(rng), jitter(rng), jitter(rng)};
        m.vertices.push_back((1.0 / n) * p);
      }
  const std::array<std::array<int, 3>, 6> orders{{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        for (const auto& order : orders) {
          std::array<int, 3> c{i, j, k};
          Tet t{};
          t[0] = id(c[0], c[1], c[2]);
          for (std::size_t s = 0; s < 3; ++s) {
            ++c[static_cast<std::size_t>(order[s])];
            t[s + 1] = id(c[0], c[1], c[2]);
          }
          const auto& v = m.vertices;
          if (signed_volume6(v[static_cast<std::size_t>(t[0])], v[static_cast<std::size_t>(t[1])],
                             v[static_cast<std::size_t>(t[2])], v[static_cast<std::size_t>(t[3])]) < 0)
            std::swap(t[2], t[3]);
          m.tets.push_back(t);
          m.tet_region.push_back(2 * i < n ? 1 : 2);
        }
  return m;
}

const TetMesh& mesh() {
  static const TetMesh m = kuhn_box(55);  // 998,250 tets
  return m;
}

void run(benchmark::State& state, const std::string& ext, bool binary) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / fmt::format("tetpress_bench_write_{}.{}", getpid(), ext);
  WriteOptions options;
  options.binary = binary;
  for (auto _ : state) write_tet_mesh(path, mesh(), options);
  const auto tets = static_cast<double>(mesh().tets.size());
  state.counters["tets_per_s"] = benchmark::Counter(tets * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["file_MB"] = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
  std::filesystem::remove(path);
}

void BM_write_msh41_ascii(benchmark::State& state) { run(state, "msh", false); }
void BM_write_msh41_binary(benchmark::State& state) { run(state, "msh", true); }
void BM_write_medit(benchmark::State& state) { run(state, "mesh", false); }
void BM_write_vtu(benchmark::State& state) { run(state, "vtu", false); }

BENCHMARK(BM_write_msh41_ascii)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_write_msh41_binary)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_write_medit)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_write_vtu)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

}  // namespace
}  // namespace tetpress

BENCHMARK_MAIN();
