// Measuring tool for the improvement stage (not a ctest): runs the pipeline up to compression
// on a one-region model (cached in a binary file), then improve_mesh, and prints the figures.
// improve_tune MODEL LEVEL [cache_dir=/tmp] [key=value ...]  (ImproveParams fields, see below)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>

#include <fmt/format.h>

#include "tetpress/distance.hpp"
#include "tetpress/improve.hpp"
#include "tetpress/io.hpp"
#include "tetpress/model_check.hpp"
#include "tetpress/pipeline.hpp"
#include "tetpress/quality.hpp"
#include "tetpress/writers.hpp"

using namespace tetpress;

namespace {

template <class T>
void write_vector(std::ofstream& out, const std::vector<T>& v) {
  const uint64_t n = v.size();
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
template <class T>
void read_vector(std::ifstream& in, std::vector<T>& v) {
  uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  v.resize(n);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}

struct Cached {
  TetMesh mesh;
  std::vector<uint8_t> marked, arrived;
  double pipeline_seconds = 0.0;
};

Cached load_or_compress(const BoundaryModel& model, const std::filesystem::path& path, int level,
                        const std::filesystem::path& cache_dir) {
  const std::filesystem::path cache = cache_dir / fmt::format("improve_cache_{}_l{}.bin", path.stem().string(), level);
  Cached c;
  if (std::filesystem::exists(cache)) {
    std::ifstream in(cache, std::ios::binary);
    read_vector(in, c.mesh.vertices);
    read_vector(in, c.mesh.tets);
    read_vector(in, c.marked);
    read_vector(in, c.arrived);
    in.read(reinterpret_cast<char*>(&c.pipeline_seconds), sizeof c.pipeline_seconds);
    return c;
  }
  MeshOptions options;
  options.max_level = level;
  options.stop_after = PipelineStage::compress;
  const auto start = std::chrono::steady_clock::now();
  PipelineResult r = run_pipeline(model, options);
  c.pipeline_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  c.mesh = std::move(r.mesh);
  c.marked = r.marked;
  c.arrived = r.arrived;
  std::ofstream out(cache, std::ios::binary);
  write_vector(out, c.mesh.vertices);
  write_vector(out, c.mesh.tets);
  write_vector(out, c.marked);
  write_vector(out, c.arrived);
  out.write(reinterpret_cast<const char*>(&c.pipeline_seconds), sizeof c.pipeline_seconds);
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: improve_tune MODEL LEVEL [cache_dir] [key=value ...]\n");
    return 2;
  }
  const std::filesystem::path path = argv[1];
  const int level = std::atoi(argv[2]);
  const std::filesystem::path cache_dir = argc > 3 ? argv[3] : "/tmp";
  ImproveParams params;
  std::string output;
  for (int i = 4; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto eq = arg.find('=');
    const std::string key = arg.substr(0, eq);
    const std::string text = arg.substr(eq + 1);
    const double value = std::atof(text.c_str());
    if (key == "target") params.target_quality_deg = value;
    else if (key == "weight") params.max_angle_weight = value;
    else if (key == "rounds") params.max_rounds = static_cast<int>(value);
    else if (key == "flips") params.flips = value != 0.0;
    else if (key == "smoothing") params.smoothing = value != 0.0;
    else if (key == "flips_first") params.flips_first_rounds = static_cast<int>(value);
    else if (key == "ring") params.max_ring = static_cast<int>(value);
    else if (key == "iterations") params.smoothing_iterations = static_cast<int>(value);
    else if (key == "steps") params.line_search_steps = static_cast<int>(value);
    else if (key == "feature") params.feature_tolerance = value;
    else if (key == "floor") params.pending_floor_deg = value;
    else if (key == "flat") params.boundary_flatness = value;
    else if (key == "stall") params.stall_rounds = static_cast<int>(value);
    else if (key == "window") params.active_window_deg = value;
    else if (key == "insertion") params.insertion = value != 0.0;
    else if (key == "insert_below") params.insertion_below_deg = value;
    else if (key == "improvement") params.min_improvement_deg = value;
    else if (key == "out") output = text;
    else {
      std::fprintf(stderr, "unknown key %s\n", key.c_str());
      return 2;
    }
  }

  BoundaryModel model = read_boundary_model({path});
  check_model(model);
  const BoundaryDistance distance(model);
  Cached c = load_or_compress(model, path, level, cache_dir);
  c.mesh.tet_region.assign(c.mesh.tets.size(), 1);

  ImproveConstraints constraints;
  const std::size_t n = c.mesh.vertices.size();
  constraints.role.assign(n, VertexRole::free);
  constraints.pending.assign(n, 0);
  for (std::size_t v = 0; v < n; ++v)
    if (c.marked[v]) {
      constraints.role[v] = VertexRole::surface;
      constraints.pending[v] = c.arrived[v] ? 0 : 1;
    }
  constraints.target = [&](int32_t, const Vec3& p) {
    const NearestResult r = distance.closest(p);
    const Triangle& t = model.triangles[static_cast<std::size_t>(r.triangle)];
    const auto& x = model.vertices;
    return ConstraintPoint{r.closest, normalized(triangle_area_vector(x[static_cast<std::size_t>(t[0])],
                                                                      x[static_cast<std::size_t>(t[1])],
                                                                      x[static_cast<std::size_t>(t[2])]))};
  };
  const ImproveResult result = improve_mesh(c.mesh, constraints, params);
  const ImproveStats& s = result.stats;
  const QualitySummary q = summarize_quality(c.mesh);
  int64_t removals = 0;
  std::string by_ring;
  for (std::size_t k = 3; k < s.edge_removals.size(); ++k)
    if (s.edge_removals[k] > 0) {
      removals += s.edge_removals[k];
      by_ring += fmt::format(" {}:{}", k, s.edge_removals[k]);
    }
  for (std::size_t k = 1; k < s.hull_edge_removals.size(); ++k)
    if (s.hull_edge_removals[k] > 0) {
      removals += s.hull_edge_removals[k];
      by_ring += fmt::format(" hull{}:{}", k, s.hull_edge_removals[k]);
    }
  fmt::print("{} l{} tets {} -> {}  dihedral {:.2f}/{:.2f} -> {:.2f}/{:.2f}  q {:.2f} -> {:.2f}  below target {} -> {}  "
             "rr min {:.4f}  inverted {}\n",
             path.stem().string(), level, s.tets_before, s.tets_after, s.min_dihedral_before_deg,
             s.max_dihedral_before_deg, s.min_dihedral_after_deg, s.max_dihedral_after_deg, s.min_quality_before_deg,
             s.min_quality_after_deg, s.worklist_before, s.worklist_after, q.min_radius_ratio, s.invalid_after);
  fmt::print("  {:.2f} s (placement {:.2f}, smoothing {:.2f}, flips {:.2f}), {} rounds; removals {} ({}), 2-3 {}, "
             "attempts {}; smoothing moves {} in {} calls; halted {} placed {} (left max {:.2e}); pipeline {:.1f} s\n",
             s.seconds, s.placement_seconds, s.smoothing_seconds, s.flip_seconds, s.rounds, removals, by_ring, s.flips_23,
             s.flip_attempts, s.smoothing_moves, s.vertices_smoothed, s.pending, s.pending_placed,
             s.max_pending_distance_after, c.pipeline_seconds);
  fmt::print("  inserted: {} interior, {} surface\n", s.edge_splits[0], s.edge_splits[1]);
  fmt::print("  rounds (worklist/min q/placed/moves/flips):");
  for (const ImproveRound& r : s.history)
    fmt::print(" {}/{:.2f}/{}/{}/{}", r.worklist, r.min_quality, r.placed, r.smoothing_moves, r.flips);
  fmt::print("\n");
  fmt::print("  per-tet min dihedral < 5/10/15/20: {} {} {} {}; max > 160: {}\n", q.n_min_dihedral_below[0],
             q.n_min_dihedral_below[1], q.n_min_dihedral_below[2], q.n_min_dihedral_below[3], q.n_max_dihedral_above_160);
  // The worst tets: min dihedral / max dihedral / radius ratio and the roles of their corners
  // (F free, S surface, P still pending, X fixed).
  std::vector<std::size_t> order(c.mesh.tets.size());
  std::iota(order.begin(), order.end(), 0);
  std::vector<double> qt(order.size());
  for (std::size_t t = 0; t < order.size(); ++t) {
    const Tet& k = c.mesh.tets[t];
    const auto& x = c.mesh.vertices;
    const TetQuality m = tet_quality(x[static_cast<std::size_t>(k[0])], x[static_cast<std::size_t>(k[1])],
                                     x[static_cast<std::size_t>(k[2])], x[static_cast<std::size_t>(k[3])]);
    qt[t] = std::min({m.min_dihedral_deg, 0.5 * (180.0 - m.max_dihedral_deg), 250.0 * m.radius_ratio});
  }
  const std::size_t shown = std::min<std::size_t>(12, order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(shown), order.end(),
                    [&](std::size_t a, std::size_t b) { return qt[a] < qt[b]; });
  fmt::print("  worst:");
  for (std::size_t i = 0; i < shown; ++i) {
    const Tet& k = c.mesh.tets[order[i]];
    const auto& x = c.mesh.vertices;
    const TetQuality m = tet_quality(x[static_cast<std::size_t>(k[0])], x[static_cast<std::size_t>(k[1])],
                                     x[static_cast<std::size_t>(k[2])], x[static_cast<std::size_t>(k[3])]);
    std::string roles;
    for (const int32_t v : k) {
      const auto u = static_cast<std::size_t>(v);
      if (u >= n) {
        roles += result.roles[u] == VertexRole::free ? 'f' : 'n';
        continue;
      }
      roles += result.pending_left[u] ? 'P' : (constraints.role[u] == VertexRole::surface ? (c.arrived[u] ? 'S' : 's') : 'F');
    }
    fmt::print(" {:.1f}/{:.1f}/{:.3f}{}", m.min_dihedral_deg, m.max_dihedral_deg, m.radius_ratio, roles);
  }
  fmt::print("\n");
  if (!output.empty()) write_tet_mesh(output, c.mesh, {});
  return 0;
}
