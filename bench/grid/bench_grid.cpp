// bench_grid: BMT refinement + extraction on spot.obj (bucket-grid distance criterion) and on
// an analytic sphere; prints leaf tets, times, tets per second, peak bytes per tet, and the
// time of face_pairs on the extracted mesh.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include <tbb/global_control.h>

#include "bmt/bmt_support.hpp"
#include "tetpress/bmt.hpp"
#include "tetpress/face_pairs.hpp"

namespace {

using Clock = std::chrono::steady_clock;

long max_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss * 1024L;
}

void run(const std::string& model, int level, int threads, const std::string& data_dir) {
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));
  tetpress::bmt_test::Triangles tris;
  tetpress::BmtCriterion criterion;
  tetpress::Box3 box;
  std::unique_ptr<tetpress::bmt_test::BucketGrid> buckets;
  if (model == "spot") {
    tris = tetpress::bmt_test::read_obj_triangles(data_dir + "/single/spot.obj");
    buckets = std::make_unique<tetpress::bmt_test::BucketGrid>(tris, 48);
    box = tris.box();
    criterion = [&](const tetpress::Vec3& p, double r) { return buckets->within(p, r); };
  } else {
    box.extend(tetpress::Vec3{-1, -1, -1});
    box.extend(tetpress::Vec3{1, 1, 1});
    criterion = [](const tetpress::Vec3& p, double r) { return std::abs(norm(p) - 0.8) <= r; };
  }
  // Criterion calls, counted (the real criterion is a BVH query: fewer calls is faster).
  std::atomic<std::size_t> calls{0};
  const tetpress::BmtCriterion counted = [&](const tetpress::Vec3& p, double r) {
    calls.fetch_add(1, std::memory_order_relaxed);
    return criterion(p, r);
  };
  const long rss0 = max_rss_bytes();
  const auto t0 = Clock::now();
  const tetpress::BmtGrid grid = build_bmt(box, tetpress::BmtParams{0.0, level, 0}, counted);
  const auto t1 = Clock::now();
  const tetpress::TetMesh mesh = extract_bmt_mesh(grid);
  const auto t2 = Clock::now();
  const long rss1 = max_rss_bytes();
  // The face adjacency of the extracted mesh (face_pairs), as the later stages find it.
  const auto t3 = Clock::now();
  const tetpress::FacePairs faces = tetpress::face_pairs(mesh.tets, mesh.vertices.size());
  const double pairs = std::chrono::duration<double>(Clock::now() - t3).count();
  const auto shared =
      std::count_if(faces.partner.begin(), faces.partner.end(), [](int32_t s) { return s >= 0; });
  const double refine = std::chrono::duration<double>(t1 - t0).count();
  const double extract = std::chrono::duration<double>(t2 - t1).count();
  const double n = static_cast<double>(mesh.tets.size());
  const double held = static_cast<double>(grid.table().size() * 8 + mesh.tets.size() * 24 +
                                          mesh.vertices.size() * 24);
  std::printf(
      "| %-6s | %5d | %7d | %11zu | %10zu | %8.3f | %8.3f | %10.2f | %9.1f | %9.1f | %10zu | %7.3f | %11ld "
      "|\n",
      model.c_str(), level, threads, mesh.tets.size(), mesh.vertices.size(), refine, extract,
      n / (refine + extract) / 1e6, static_cast<double>(rss1 - rss0) / n, held / n, calls.load(), pairs,
      static_cast<long>(shared));
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string data_dir = argc > 1 ? argv[1] : TETPRESS_BENCH_DATA_DIR;
  // model, level, threads; default: spot at ~1M and ~10M leaf tets, and a sphere.
  std::vector<std::tuple<std::string, int, int>> runs = {
      {"spot", 15, 1}, {"spot", 15, 2}, {"spot", 20, 2}, {"sphere", 17, 1}, {"sphere", 17, 2}};
  if (argc > 4) runs = {{argv[2], std::atoi(argv[3]), std::atoi(argv[4])}};
  std::printf(
      "| model  | level | threads | leaf tets   | vertices   | refine s | extract s | Mtets/s    | peak "
      "B/tet | held B/tet | criterion calls | pairs s | shared slots |\n");
  std::printf(
      "|--------|-------|---------|-------------|------------|----------|----------|------------|-----------|"
      "-----------|------------|---------|-------------|\n");
  std::fflush(stdout);
  for (const auto& [model, level, threads] : runs) {
    const pid_t pid = fork();  // one process per run: max RSS is per run
    if (pid == 0) {
      run(model, level, threads, data_dir);
      std::_Exit(0);
    }
    int status = 0;
    waitpid(pid, &status, 0);
  }
  return 0;
}
