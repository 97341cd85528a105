// The finishing stage (DESIGN §7): quality-driven vertex relocation after the compression,
// and placement of the halted ("pending") marked vertices onto the boundary.
#pragma once

// How it works
// ------------
// Quality of a tet: q = min(theta_min, max_angle_weight * (180 - theta_max)) in degrees, with
// the dihedral angles of ../shared/tools/tetquality; a tet whose |6V| <= 1e-12 * longest edge^3
// or whose volume is negative is invalid (q = -inf). The local quality Q(v) of a vertex is
// the minimum q over its incident tets.
//
// Each pass:
//  1. Pending vertices: each moves toward project(x) by the largest fraction in
//     {1, 1/2, 1/4, ...} (pending_fractions of them) that keeps Q(v) >= min(Q(v) before,
//     max(pending_min_dihedral_deg, the global minimum quality)), so the worst tet never gets
//     worse; one that lands exactly on project(x) becomes a surface vertex.
//  2. Relocation of the vertices of the tets with q < target_dihedral_deg, worst first: try
//     the centroid of the neighbours, then a line search along the gradient of the soft
//     minimum of the incident qualities (steps initial_step * min incident altitude, shrunk
//     by `shrink`), then a pattern search along +-x, +-y, +-z; a move is accepted only when Q(v)
//     strictly improves. Surface vertices move only to projected points, and only when every
//     incident surface edge (to another surface vertex) keeps its midpoint within
//     max(its previous distance, feature_tolerance * edge length) of the surface (guards
//     sharp features); pending vertices never move farther from the surface; vertices on the
//     mesh hull that are in neither set never move.
// Vertices are processed in colours of a greedy colouring of the vertex adjacency taken in
// priority order (worst Q first, then index): the vertices of one colour share no tet, so
// they move in parallel, and the result does not depend on the thread count.
// Stops after max_passes or when a pass moves nothing.

#include <cstdint>
#include <functional>
#include <vector>

#include "tetpress/geometry.hpp"
#include "tetpress/tet_mesh.hpp"

namespace tetpress {

// The closest point to p of the surface that mesh vertex `vertex` must stay on (or, for a
// pending vertex, reach); for a surface edge check, the surface of the moving vertex. Called
// concurrently: must be thread-safe and deterministic.
using ProjectionFn = std::function<Vec3(int32_t vertex, const Vec3& p)>;

struct FinishParams {
  int max_passes = 8;                   // relocation passes (each: pending placement + relocation)
  double target_dihedral_deg = 25.0;    // vertices of tets with quality below this are worked on
  double max_angle_weight = 0.5;        // quality = min(theta_min, w (180 - theta_max)); 0: theta_min only
  int vertex_iterations = 4;            // improvement steps per vertex per pass
  double initial_step = 0.1;            // line search start, times the smallest incident altitude
  double shrink = 0.45;                 // step shrink factor on failure, in (0, 1)
  int line_search_steps = 5;            // steps tried per direction
  bool move_surface_vertices = true;    // relocate surface vertices along the surface
  double feature_tolerance = 0.2;       // surface-edge midpoint distance allowed, times edge length
  bool place_pending = true;            // move pending vertices onto the boundary
  double pending_min_dihedral_deg = 10; // pending placement floor (see above), degrees
  int pending_fractions = 6;            // fractions 1, 1/2, ..., 1/2^(n-1) tried
};

struct FinishResult {
  double min_dihedral_before_deg = 0.0;  // over all tets
  double max_dihedral_before_deg = 0.0;
  double min_dihedral_after_deg = 0.0;
  double max_dihedral_after_deg = 0.0;
  int64_t inverted_after = 0;            // tets with |6V| <= 1e-12 l^3 or negative volume (0 unless the input had some)
  int64_t vertices_moved = 0;            // distinct vertices whose position changed
  int64_t moves = 0;                     // accepted moves, all passes
  int64_t pending = 0;                   // pending vertices on input
  int64_t pending_placed = 0;            // of them, now exactly on the boundary
  double max_pending_distance_after = 0; // largest distance left to the boundary by a pending vertex
  double max_surface_deviation = 0.0;    // max |project(x) - x| over the surface vertices after
  int passes = 0;
  double seconds = 0.0;
  std::vector<uint8_t> on_surface;       // per vertex after the stage: input on_surface + placed
};

// Improves `mesh.vertices` in place (topology and labels unchanged). on_surface and pending
// have one flag per vertex (empty: all 0); a vertex may not be in both. Throws InvalidInput
// for wrong sizes, out-of-range indices or bad parameters. Never makes the worst quality
// worse nor inverts a tet; a mesh with inverted tets on input is left to the caller (its
// inverted tets are not repaired, the others are still improved).
FinishResult finish_mesh(TetMesh& mesh, const std::vector<uint8_t>& on_surface,
                         const std::vector<uint8_t>& pending, const ProjectionFn& project,
                         const FinishParams& params = {});

}  // namespace tetpress
