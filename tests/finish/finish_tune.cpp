// Measuring tool for the finishing stage (not a ctest): runs the pipeline up to compression on
// a model (cached in a binary file), then finish_mesh, and prints the figures before and after.
// finish_tune MODEL [edge_fraction=0.01] [cache_dir=/tmp] [key=value ...]  (FinishParams fields)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>

#include "tetpress/distance.hpp"
#include "tetpress/finish.hpp"
#include "tetpress/io.hpp"
#include "tetpress/model_check.hpp"
#include "tetpress/pipeline.hpp"
#include "tetpress/quality.hpp"

using namespace tetpress;

namespace {

struct Cached {
  TetMesh mesh;
  std::vector<uint8_t> on_surface, pending;
  double compress_seconds = 0.0;
};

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

// Max distance to the surface of the midpoints of the mesh hull edges (a fidelity proxy).
double hull_edge_gap(const TetMesh& mesh, const BoundaryDistance& distance) {
  double worst = 0.0;
  for (const FacePatch& patch : boundary_faces(mesh))
    for (const auto& tri : patch.triangles)
      for (int k = 0; k < 3; ++k) {
        const Vec3 m = 0.5 * (mesh.vertices[static_cast<std::size_t>(tri[static_cast<std::size_t>(k)])] +
                              mesh.vertices[static_cast<std::size_t>(tri[static_cast<std::size_t>((k + 1) % 3)])]);
        worst = std::max(worst, distance.nearest(m).distance);
      }
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: finish_tune MODEL [edge_fraction] [cache_dir] [key=value ...]\n");
    return 2;
  }
  const std::filesystem::path path = argv[1];
  const double fraction = argc > 2 ? std::atof(argv[2]) : 0.01;
  const std::filesystem::path cache_dir = argc > 3 ? argv[3] : "/tmp";
  FinishParams params;
  for (int i = 4; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto eq = arg.find('=');
    const std::string key = arg.substr(0, eq);
    const double value = std::atof(arg.substr(eq + 1).c_str());
    if (key == "passes") params.max_passes = static_cast<int>(value);
    else if (key == "target") params.target_dihedral_deg = value;
    else if (key == "weight") params.max_angle_weight = value;
    else if (key == "iterations") params.vertex_iterations = static_cast<int>(value);
    else if (key == "step") params.initial_step = value;
    else if (key == "steps") params.line_search_steps = static_cast<int>(value);
    else if (key == "surface") params.move_surface_vertices = value != 0.0;
    else if (key == "feature") params.feature_tolerance = value;
    else if (key == "pending") params.place_pending = value != 0.0;
    else if (key == "pending_min") params.pending_min_dihedral_deg = value;
    else {
      std::fprintf(stderr, "unknown key %s\n", key.c_str());
      return 2;
    }
  }

  BoundaryModel model = read_boundary_model({path});
  check_model(model);
  const double diagonal = bounding_box(model).diagonal();
  const BoundaryDistance distance(model);

  const std::filesystem::path cache =
      cache_dir / fmt::format("finish_cache_{}_{}.bin", path.stem().string(), fraction);
  Cached c;
  if (std::filesystem::exists(cache)) {
    std::ifstream in(cache, std::ios::binary);
    read_vector(in, c.mesh.vertices);
    read_vector(in, c.mesh.tets);
    read_vector(in, c.on_surface);
    read_vector(in, c.pending);
    in.read(reinterpret_cast<char*>(&c.compress_seconds), sizeof c.compress_seconds);
  } else {
    MeshOptions options;
    options.edge_length = fraction * diagonal;
    options.stop_after = PipelineStage::compress;
    const auto start = std::chrono::steady_clock::now();
    PipelineResult r = run_pipeline(model, options);
    c.compress_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    c.mesh = std::move(r.mesh);
    c.on_surface = r.arrived;
    c.pending.assign(c.on_surface.size(), 0);
    for (std::size_t v = 0; v < c.pending.size(); ++v) c.pending[v] = r.marked[v] != 0 && r.arrived[v] == 0;
    std::ofstream out(cache, std::ios::binary);
    write_vector(out, c.mesh.vertices);
    write_vector(out, c.mesh.tets);
    write_vector(out, c.on_surface);
    write_vector(out, c.pending);
    out.write(reinterpret_cast<const char*>(&c.compress_seconds), sizeof c.compress_seconds);
  }
  c.mesh.tet_region.assign(c.mesh.tets.size(), 1);

  const double gap_before = hull_edge_gap(c.mesh, distance);
  const ProjectionFn project = [&](int32_t, const Vec3& p) { return distance.nearest(p).closest; };
  const FinishResult f = finish_mesh(c.mesh, c.on_surface, c.pending, project, params);
  const QualitySummary q = summarize_quality(c.mesh);
  const double gap_after = hull_edge_gap(c.mesh, distance);
  fmt::print(
      "{:<14} tets {:>7}  min {:6.2f} -> {:6.2f}  max {:6.2f} -> {:6.2f}  (summary {:.2f}/{:.2f}, "
      "inverted {}, zero {})  pending {} placed {} (left max {:.2e} diag)  moved {}  passes {}  "
      "surface dev {:.1e}  hull-edge gap {:.2e} -> {:.2e} diag  finish {:.2f} s (pipeline {:.1f} s)\n",
      path.stem().string(), c.mesh.tets.size(), f.min_dihedral_before_deg, f.min_dihedral_after_deg,
      f.max_dihedral_before_deg, f.max_dihedral_after_deg, q.min_dihedral_deg, q.max_dihedral_deg,
      q.n_inverted, q.n_zero_volume, f.pending, f.pending_placed, f.max_pending_distance_after / diagonal,
      f.vertices_moved, f.passes, f.max_surface_deviation / diagonal, gap_before / diagonal,
      gap_after / diagonal, f.seconds, c.compress_seconds);
  fmt::print("  per-tet min dihedral < 5/10/15/20: {} {} {} {}; max > 160: {}\n", q.n_min_dihedral_below[0],
             q.n_min_dihedral_below[1], q.n_min_dihedral_below[2], q.n_min_dihedral_below[3],
             q.n_max_dihedral_above_160);
  // The worst tets after: per-tet min dihedral and the kinds of their vertices
  // (S surface, P pending, F free or hull-fixed).
  const std::vector<double> per_tet = min_dihedral_per_tet(c.mesh);
  std::vector<std::size_t> idx(per_tet.size());
  for (std::size_t t = 0; t < idx.size(); ++t) idx[t] = t;
  const std::size_t shown = std::min<std::size_t>(8, idx.size());
  std::partial_sort(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(shown), idx.end(),
                    [&](std::size_t a, std::size_t b) { return per_tet[a] < per_tet[b]; });
  fmt::print("  worst:");
  for (std::size_t i = 0; i < shown; ++i) {
    std::string kinds;
    for (const int32_t v : c.mesh.tets[idx[i]]) {
      const auto u = static_cast<std::size_t>(v);
      kinds += f.on_surface[u] ? 'S' : (c.pending[u] ? 'P' : 'F');
    }
    fmt::print(" {:.1f}{}", per_tet[idx[i]], kinds);
  }
  fmt::print("\n");
  return 0;
}
