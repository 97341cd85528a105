// improve_mesh: checks its inputs, measures the mesh before and after, and runs the worklist
// schedule; the result is verified with the exact orientation predicate.
#include "tetpress/improve.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "improve/schedule.hpp"
#include "improve/tet_quality.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/exact_orient.hpp"

namespace tetpress {
namespace {

std::size_t at(int32_t v) { return static_cast<std::size_t>(v); }

struct MeshFigures {
  double min_dihedral = 180.0;
  double max_dihedral = 0.0;
  double min_quality = std::numeric_limits<double>::infinity();
  int64_t below_target = 0;
  int64_t not_positive = 0;  // exact predicate
};

// Dihedral range, minimum q, tets below the target, exactly non-positive tets.
MeshFigures measure(const TetMesh& mesh, const ImproveParams& params) {
  const improve_detail::QualityWeights weights{params.max_angle_weight, params.radius_ratio_weight};
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, mesh.tets.size(), 4096), MeshFigures{},
      [&](const tbb::blocked_range<std::size_t>& r, MeshFigures f) {
        const auto& x = mesh.vertices;
        for (std::size_t t = r.begin(); t != r.end(); ++t) {
          const Tet& k = mesh.tets[t];
          const std::array<Vec3, 4> p{x[at(k[0])], x[at(k[1])], x[at(k[2])], x[at(k[3])]};
          const improve_detail::TetMeasures m = improve_detail::measure_tet(p, weights);
          f.min_dihedral = std::min(f.min_dihedral, m.min_dihedral_deg);
          f.max_dihedral = std::max(f.max_dihedral, m.max_dihedral_deg);
          f.min_quality = std::min(f.min_quality, m.quality);
          if (m.quality < params.target_quality_deg) ++f.below_target;
          if (detail::orient3d(p[0], p[1], p[2], p[3]) <= 0) ++f.not_positive;
        }
        return f;
      },
      [](MeshFigures a, const MeshFigures& b) {
        a.min_dihedral = std::min(a.min_dihedral, b.min_dihedral);
        a.max_dihedral = std::max(a.max_dihedral, b.max_dihedral);
        a.min_quality = std::min(a.min_quality, b.min_quality);
        a.below_target += b.below_target;
        a.not_positive += b.not_positive;
        return a;
      });
}

void check_inputs(const TetMesh& mesh, const ImproveConstraints& c, const ImproveParams& p) {
  const std::size_t n = mesh.vertices.size();
  for (std::size_t t = 0; t < mesh.tets.size(); ++t)
    for (const int32_t v : mesh.tets[t])
      if (v < 0 || static_cast<std::size_t>(v) >= n)
        throw InvalidInput(fmt::format("improve: tet {} has vertex index {} (the mesh has {} vertices)", t, v, n));
  if (!c.role.empty() && c.role.size() != n)
    throw InvalidInput(fmt::format("improve: {} vertex roles for {} vertices", c.role.size(), n));
  if (!c.pending.empty() && c.pending.size() != n)
    throw InvalidInput(fmt::format("improve: {} pending flags for {} vertices", c.pending.size(), n));
  bool constrained = std::any_of(c.pending.begin(), c.pending.end(), [](uint8_t f) { return f != 0; });
  for (const VertexRole r : c.role) constrained = constrained || r == VertexRole::surface || r == VertexRole::curve;
  if (constrained && !c.target)
    throw InvalidInput("improve: surface, curve or pending vertices given without a target function");
  if (!(p.max_angle_weight >= 0.0) || !(p.radius_ratio_weight >= 0.0) ||
      !std::isfinite(p.target_quality_deg) || !(p.feature_tolerance >= 0.0) ||
      !(p.boundary_flatness >= 0.0) || !(p.min_improvement_deg > 0.0) ||
      !std::isfinite(p.pending_floor_deg) || !std::isfinite(p.last_pending_floor_deg) ||
      !std::isfinite(p.polish_target_deg))
    throw InvalidInput(
        "improve: max_angle_weight, radius_ratio_weight and feature_tolerance must be >= 0, "
        "min_improvement_deg > 0, "
        "target_quality_deg, polish_target_deg, pending_floor_deg and last_pending_floor_deg finite");
  if (p.max_rounds < 0 || p.stall_rounds < 1 || !(p.stall_quality_deg >= 0.0) || p.smoothing_iterations < 0 || p.line_search_steps < 0 || p.max_ring < 3 || p.max_ring > 15 ||
      p.last_rounds < 0 || p.flips_first_rounds < 0 || p.flip_chunk < 0)
    throw InvalidInput("improve: rounds, iterations, steps and flip_chunk must be >= 0 and max_ring in [3, 15]");
  if (p.contraction_probe_tries < 0 || !(p.contraction_min_success >= 0.0 && p.contraction_min_success <= 1.0))
    throw InvalidInput("improve: contraction_probe_tries must be >= 0 and contraction_min_success in [0, 1]");
}

}  // namespace

ImproveResult improve_mesh(TetMesh& mesh, const ImproveConstraints& constraints, const ImproveParams& params) {
  const auto start = std::chrono::steady_clock::now();
  check_inputs(mesh, constraints, params);
  ImproveResult result;
  ImproveStats& stats = result.stats;
  const MeshFigures before = measure(mesh, params);
  stats.tets_before = static_cast<int64_t>(mesh.tets.size());
  stats.min_dihedral_before_deg = mesh.tets.empty() ? 0.0 : before.min_dihedral;
  stats.max_dihedral_before_deg = mesh.tets.empty() ? 0.0 : before.max_dihedral;
  stats.min_quality_before_deg = mesh.tets.empty() ? 0.0 : before.min_quality;
  stats.worklist_before = before.below_target;
  for (const uint8_t f : constraints.pending) stats.pending += f != 0 ? 1 : 0;

  const std::vector<Vec3> original = mesh.vertices;
  improve_detail::Schedule schedule(mesh, constraints, params, stats);
  stats.rounds = schedule.run();
  schedule.write_to(mesh);
  result.pending_left = schedule.pending();
  result.roles = schedule.roles();
  result.inserted_parent = schedule.parents();
  result.contracted = schedule.contracted();

  const MeshFigures after = measure(mesh, params);
  stats.tets_after = static_cast<int64_t>(mesh.tets.size());
  stats.min_dihedral_after_deg = mesh.tets.empty() ? 0.0 : after.min_dihedral;
  stats.max_dihedral_after_deg = mesh.tets.empty() ? 0.0 : after.max_dihedral;
  stats.min_quality_after_deg = mesh.tets.empty() ? 0.0 : after.min_quality;
  stats.worklist_after = after.below_target;
  stats.invalid_after = after.not_positive;
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (result.contracted[v] != 0) continue;
    if (v >= original.size() || mesh.vertices[v] != original[v]) ++stats.vertices_moved;
    if (result.pending_left[v] != 0 && constraints.target) {
      const Vec3 goal = constraints.target(static_cast<int32_t>(v), mesh.vertices[v]).closest;
      stats.max_pending_distance_after = std::max(stats.max_pending_distance_after, norm(goal - mesh.vertices[v]));
    }
  }
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace tetpress
