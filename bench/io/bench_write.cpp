// Throughput of the tet mesh writers: a jittered Kuhn box of ~1M tets in two regions, written
// as MSH 4.1 (ASCII and binary), Medit .mesh and VTU; reports tets/s of each (file write included).
#include <unistd.h>

#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include "tetpress/writers.hpp"
#include "writers/fixtures.hpp"

namespace tetpress {
namespace {

const TetMesh& mesh() {
  static const TetMesh m = test::kuhn_grid(55, 0.1, 3);  // 998,250 tets in two regions, interior jittered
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
