// Tuning and timing tool for the compression stage (not a test): compresses graded grids around
// analytic shapes for several parameter settings and prints quality, arrival and speed figures.
// Usage: compress_tune [shape=sphere|box|torus] [max_level=6] [mode=table|time] [threads=0]
#include <fmt/format.h>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>

#include <tbb/global_control.h>

#include "compress_support.hpp"

using namespace tetpress;

namespace {

struct Setting {
  const char* name;
  CompressParams params;
};

void run(const compress_test::DMeshCase& c, const compress_test::ShapeFn& shape, const Setting& s) {
  const auto t0 = std::chrono::steady_clock::now();
  const CompressResult r = compress_to_boundary(c.mesh, c.marked, c.max_level, compress_test::per_vertex(shape), s.params);
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!r.history.empty()) {
    const auto& last = r.history.back();
    std::printf("  last step: halted %d, marked halted by step rule %d, by floor %d, failed placements %d\n",
                last.halted, last.marked_halted_by_step, last.marked_halted_by_floor, last.failed_placements);
  }
  {  // Diagnostic: stuck vertices with a marked edge neighbour on the other side of the surface.
    std::vector<uint8_t> across(c.mesh.vertices.size(), 0);
    for (const Tet& t : c.mesh.tets) {
      for (int32_t a : t) {
        for (int32_t b : t) {
          const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
          if (c.marked[ua] && c.marked[ub] &&
              shape(c.mesh.vertices[ua]).signed_distance * shape(c.mesh.vertices[ub]).signed_distance < 0) {
            across[ua] = 1;
          }
        }
      }
    }
    int stuck = 0, stuck_across = 0, all_across = 0;
    for (std::size_t i = 0; i < across.size(); ++i) {
      all_across += across[i];
      if (c.marked[i] && !r.arrived[i]) ++stuck, stuck_across += across[i];
    }
    std::printf("  marked with a marked neighbour across the surface: %d; of the %d not arrived: %d\n",
                all_across, stuck, stuck_across);
    // For each stuck vertex: its incident tet of smallest height ratio: marked / arrived counts,
    // and whether the stuck vertex itself has the low height.
    std::map<std::string, int> hist;
    std::vector<std::vector<std::size_t>> star(across.size());
    for (std::size_t t = 0; t < c.mesh.tets.size(); ++t)
      for (int32_t v : c.mesh.tets[t]) star[static_cast<std::size_t>(v)].push_back(t);
    for (std::size_t i = 0; i < across.size(); ++i) {
      if (!c.marked[i] || r.arrived[i]) continue;
      double best = 1e9;
      std::size_t bt = 0;
      int bk = 0;
      for (std::size_t t : star[i]) {
        const Tet& tt = c.mesh.tets[t];
        const auto h1 = tet_heights(
            {c.mesh.vertices[tt[0]], c.mesh.vertices[tt[1]], c.mesh.vertices[tt[2]], c.mesh.vertices[tt[3]]});
        const auto h2 =
            tet_heights({r.positions[tt[0]], r.positions[tt[1]], r.positions[tt[2]], r.positions[tt[3]]});
        for (int k = 0; k < 4; ++k)
          if (h2[k] / h1[k] < best) best = h2[k] / h1[k], bt = t, bk = k;
      }
      const Tet& tt = c.mesh.tets[bt];
      int nm = 0, na = 0;
      bool self = static_cast<std::size_t>(tt[bk]) == i;
      for (int32_t v : tt) nm += c.marked[v], na += r.arrived[v];
      hist[fmt::format("marked {} arrived {} low-height vertex is {} (its marked {})", nm, na,
                       self ? "self" : "other", (int)c.marked[tt[bk]])]++;
    }
    for (auto& [k, v] : hist) std::printf("    %s: %d\n", k.c_str(), v);
  }
  const auto d = compress_test::dihedral_range(r.positions, c.mesh.tets);
  const double vmin = compress_test::min_signed_volume6(r.positions, c.mesh.tets);
  std::printf("%-28s %8zu %6d %6.1f%% %5d %6d %9.3g %6.1f %6.1f %6.3f %8.3f %9.1f %10.3g %s\n", s.name,
              c.mesh.tets.size(), r.marked_count, 100.0 * r.arrived_count / std::max(1, r.marked_count),
              r.steps, r.stuck_count, r.max_distance_left / c.finest_edge, d.min, d.max, r.min_height_ratio,
              sec, r.steps / sec, static_cast<double>(c.mesh.tets.size()) * r.steps / sec,
              vmin > 0 ? "ok" : "INVERTED");
}

}  // namespace

int main(int argc, char** argv) {
  const std::string shape_name = argc > 1 ? argv[1] : "sphere";
  const int max_level = argc > 2 ? std::atoi(argv[2]) : 6;
  const std::string mode = argc > 3 ? argv[3] : "table";
  const int threads = argc > 4 ? std::atoi(argv[4]) : 0;
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0) {
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  }
  const Vec3 centre{0.5, 0.5, 0.5};
  Box3 box;
  box.extend(Vec3{0.21, 0.27, 0.3});
  box.extend(Vec3{0.78, 0.74, 0.71});
  compress_test::ShapeFn shape;
  if (shape_name == "box") {
    shape = [&](const Vec3& p) { return compress_test::box_target(p, box); };
  } else if (shape_name == "torus") {
    shape = [&](const Vec3& p) { return compress_test::torus_target(p, centre, 0.28, 0.12); };
  } else {
    shape = [&](const Vec3& p) { return compress_test::sphere_target(p, centre, 0.3); };
  }
  const auto t0 = std::chrono::steady_clock::now();
  const auto c = compress_test::make_case(shape, 0.25, max_level);
  const double build = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto d0 = compress_test::dihedral_range(c.mesh.vertices, c.mesh.tets);
  std::printf("%s max_level %d: %zu tets, %zu vertices, input dihedral %.1f..%.1f, grid+dmesh %.2f s\n",
              shape_name.c_str(), max_level, c.mesh.tets.size(), c.mesh.vertices.size(), d0.min, d0.max,
              build);
  std::printf("%-28s %8s %6s %7s %5s %6s %9s %6s %6s %6s %8s %9s %10s\n", "setting", "tets", "marked",
              "arrived", "steps", "stuck", "left/edge", "dmin", "dmax", "hmin", "seconds", "steps/s",
              "tet*steps/s");
  std::vector<Setting> settings;
  CompressParams base;
  base.record_history = std::getenv("HISTORY") != nullptr;
  settings.push_back({"default", base});
  if (mode == "table") {
    auto with = [&](const char* name, auto&& change) {
      CompressParams p = base;
      change(p);
      settings.push_back({name, p});
    };
    with("3 altitude springs", [](CompressParams& p) { p.altitude_springs_per_tet = 3; });
    with("one-sided reaction", [](CompressParams& p) { p.reaction_to_face = false; });
    with("3 springs one-sided",
         [](CompressParams& p) { p.altitude_springs_per_tet = 3, p.reaction_to_face = false; });
    with("explicit euler", [](CompressParams& p) { p.integrator = CompressIntegrator::explicit_euler; });
    with("clamp long steps", [](CompressParams& p) { p.clamp_steps = true; });
    with("ks 0.85 kd 0.35", [](CompressParams& p) { p.ks = 0.85, p.kd = 0.35; });
    with("ks 2.3 kd 1.3", [](CompressParams& p) { p.ks = 2.3, p.kd = 1.3; });
    with("ks 1.5 kd 0.35", [](CompressParams& p) { p.kd = 0.35; });
    with("ks 1.5 kd 1.3", [](CompressParams& p) { p.kd = 1.3; });
    with("speed 0.1", [](CompressParams& p) { p.speed = 0.1; });
    with("speed 0.5", [](CompressParams& p) { p.speed = 0.5; });
    with("speed 1.0", [](CompressParams& p) { p.speed = 1.0; });
    with("dt 0.05", [](CompressParams& p) { p.dt = 0.05; });
    with("dt 0.2", [](CompressParams& p) { p.dt = 0.2; });
    with("dt 0.4", [](CompressParams& p) { p.dt = 0.4; });
    with("patience 10", [](CompressParams& p) { p.halt_patience = 10; });
    with("patience 20", [](CompressParams& p) { p.halt_patience = 20; });
    with("patience 200", [](CompressParams& p) { p.halt_patience = 200; });
  }
  for (const Setting& s : settings) run(c, shape, s);
  return 0;
}
