// The mesh improvement stage (DESIGN §7): topological flips, constrained smoothing and the
// placement of halted vertices, driven by a worklist of the tets below a quality target.
#pragma once

// How it works
// ------------
// Quality of a tet: q = min(theta_min, w (180 - theta_max), rho * radius ratio) in degrees,
// with the dihedral angles and the radius ratio (3 r_in / r_circ) of ../shared/tools/tetquality,
// w = max_angle_weight, rho = radius_ratio_weight (w = 0.5: q >= 25 means theta_min >= 25 and
// theta_max <= 130; rho = 250: radius ratio >= 0.1, which rules out needles, tets whose
// dihedral angles are fine but whose four corners lie near a line). A tet whose 6V <= 1e-12 * longest edge^3
// is invalid (q = -inf); that floor is far above the rounding error of the determinant (< 1e-15 l^3), so
// every tet the stage accepts is positively oriented by exact arithmetic too (checked at the end with the
// exact predicate).
//
// The worklist: the tets with q < target_quality_deg. Each round
//  1. places halted ("pending") vertices on their target where their star stays above
//     min(its quality, pending_floor_deg), so the worst tet never gets worse;
//  2. smooths the vertices of the worklist tets, worst first, in colours of the vertex
//     adjacency (vertices of one colour share no tet: they move in parallel, and the result
//     does not depend on the thread count): each vertex climbs the minimum quality of its star
//     by an active-set ascent (the steepest direction of the worst tets' gradients, a step
//     predicted where the next tet becomes the worst, halved until the minimum rises), then
//     tries the centroid of its neighbours; a surface vertex moves in the tangent plane of its
//     surface and is projected back, a curve vertex moves along its curve, a fixed vertex never;
//  3. flips, in order of quality (sequential, deterministic): for a worklist tet, the best of
//     the removals of its six edges (the ring of n tets around an edge replaced by the
//     2n - 4 tets of the best triangulation of the ring polygon, dynamic programming over the
//     sub-polygons; n = 3 is the 3-2 flip, n = 4 the 4-4 flip) and the 2-3 flips of its four
//     faces, when it raises the minimum quality of the tets it replaces. Only edges whose ring
//     is of one label, and faces between two tets of one label, are flipped: no flip crosses a
//     region interface; a hull edge only where its two hull faces are flat within
//     boundary_flatness of its length. A tet below insertion_below_deg that no flip improves
//     is tried relabelled (when its corners are all constrained) and then split (insertion).
// The first flips_first_rounds rounds do step 3 before step 2: right after compression most
// worklist tets are fixed by a 4-4 flip, which is cheaper than smoothing them (spot -l 19:
// 493K tets below the target; the stage takes 17.6 s instead of 30.6 s).
// New tets below the target join the worklist. The stage ends when a round changes nothing,
// when stall_rounds rounds in a row neither raise the worst quality nor shrink the worklist,
// or after max_rounds. The tets still below contraction_below_deg then get a last resort: edge
// contraction (contraction_rounds), e.g. a flat tet on an interface at a corner of the hull
// where a junction curve turns, whose four corners are all on the interface: no flip, move or
// split helps there, merging a curve vertex into the corner does (saltdome -l 13). With
// polish_target_deg above the target, the rounds and the last resort then run again with the
// worklist of the tets below it, placement keeping every star at its own quality.
//
// Fidelity: a surface vertex stays on its surface (every accepted position is a projection),
// and a smoothing call moves it only where every incident surface edge keeps its midpoint within
// max(its distance when the call began, feature_tolerance * edge length) of the surface (this
// guards sharp features); a pending vertex never moves farther from its target.

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "tetpress/geometry.hpp"
#include "tetpress/tet_mesh.hpp"

namespace tetpress {

// What a vertex may do.
enum class VertexRole : uint8_t {
  free,     // interior: moves anywhere its star allows (kept fixed when on the hull or an interface)
  surface,  // on its target surface: moves within it
  curve,    // on a junction curve: moves along it
  fixed,    // never moves (junction points, hull vertices off the input)
};

// The target of a constrained vertex seen from p: the closest point, and the unit normal of
// the surface there (surface role) or the unit tangent of the curve (curve role); a zero
// direction when unknown.
struct ConstraintPoint {
  Vec3 closest;
  Vec3 direction;
};
// Called concurrently: must be thread-safe and deterministic.
using ConstraintFn = std::function<ConstraintPoint(int32_t vertex, const Vec3& p)>;

struct ImproveConstraints {
  std::vector<VertexRole> role;  // per vertex (empty: every vertex free)
  // Per vertex, 1 when the vertex is not yet on its target (halted in compression): it is
  // placed there when its star allows and then takes its role (empty: none).
  std::vector<uint8_t> pending;
  ConstraintFn target;  // needed when any role is surface or curve, or any vertex pending
  // Per label: the volume its tets should enclose (empty, or 0 for a label: unknown). The
  // last rounds (ImproveParams::last_pending_floor_deg) run only for the pending vertices of
  // labels whose volume is off by more than ImproveParams::volume_tolerance before the round
  // (every pending vertex when this is empty).
  std::vector<double> label_volume;
};

struct ImproveParams {
  double target_quality_deg = 27.5;  // tets below this are worked on (q as above)
  double max_angle_weight = 0.5;     // w in q; 0: theta_min only
  double radius_ratio_weight = 250;  // rho in q, degrees per unit radius ratio; 0: no such term
  int max_rounds = 16;               // rounds of placement, smoothing and flips
  // Called after each round with an estimate of the fraction done; not part of the result.
  std::function<void(double fraction)> progress;
  int stall_rounds = 3;              // stop after this many rounds in a row that neither raise the
  double stall_quality_deg = 0.01;   // worst q by this much nor shrink the worklist
  bool flips = true;                 // edge removal and 2-3 flips
  bool smoothing = true;             // vertex smoothing
  int flips_first_rounds = 1;        // the first rounds flip before they smooth (the others smooth first)
  int max_ring = 10;                 // largest edge ring removed (n, >= 3)
  // The flips are tried one tet at a time in quality order; those of this many worklist tets
  // are worked out ahead in parallel, and one is redone at its turn where an earlier flip
  // changed what it read. Speed only: any value gives the same mesh (0: none ahead). spot -l 16
  // (49K edge removals), 2 threads: flips 2.2 -> 1.6 s.
  int flip_chunk = 256;
  // Hull edges are removed (the 2-2 flip of two hull faces, with the tets beneath) only where
  // the two faces are flat within this fraction of the edge length (0: never); see flips.hpp.
  double boundary_flatness = 0.1;
  // Vertex insertion: a worklist tet below insertion_below_deg that no flip improves has its
  // edges split (longest first) at a new vertex, smoothed with its neighbours; kept only where
  // the worst quality around rises.
  bool insertion = true;
  double insertion_below_deg = 25.0;
  // Edge contraction, the last resort: after the rounds above, up to contraction_rounds
  // rounds try, for each tet still below contraction_below_deg, to merge an end of one of its
  // edges (shortest first) into the other (src/improve/contraction.hpp), smooth the
  // kept end and its neighbours, and keep it only where the worst quality around rises; each
  // such round then smooths and flips, with vertex insertion again after the last rounds. They
  // stop after two rounds in a row that neither contract an edge nor raise the worst quality by
  // stall_quality_deg (after one such round: a thin shell 0.035 -l 9 24.95 -> 24.06 degrees).
  // The merged vertex is in no tet afterwards (ImproveResult::contracted). With 3 rounds that
  // stopped at the first without a contraction, and no insertion after the last rounds:
  // boxes_sphere -l 12 22.69 -> 24.82 degrees, -l 11 21.06 -> 23.11, saltdome -l 14 23.18 -> 24.09.
  bool contraction = true;
  int contraction_rounds = 6;
  // A round stops trying once it has tried contraction_probe_tries tets (worst first) and
  // fewer than contraction_min_success of its tries have contracted an edge. No round of spot,
  // fandisk, homer, cow, beast, ogre (-l 13..15), saltdome, boxes_sphere or cgal_complex comes
  // near (the same meshes); a plate 1 x 1 x 0.01 at -l 10 (polish: 93K tets at 28.0..28.5
  // degrees, 0.5 ms a try): 67K tries -> 768, the stage 50 s -> 4 s, the same 28.49 / 123.86.
  int64_t contraction_probe_tries = 256;
  double contraction_min_success = 0.02;
  double contraction_below_deg = 25.0;  // tetpress: the target for one region (MeshOptions)
  // The polish (when above target_quality_deg): after the last resort, the rounds and the last
  // resort again with this target (and contraction below it), pending vertices placed only
  // where their star keeps its quality. Every edit then keeps or raises the worst quality
  // around it, so the polish cannot lower the mesh's worst q. 0: none; tetpress uses it for one
  // region (MeshOptions::one_region_polish_target_deg).
  double polish_target_deg = 0.0;
  int smoothing_iterations = 6;      // ascent steps per vertex per round
  int line_search_steps = 8;         // step halvings tried per ascent step
  double active_window_deg = 0.5;    // smoothing: tets within this of the worst steer the step
  double feature_tolerance = 0.2;    // surface-edge midpoint distance allowed, times edge length
  double pending_floor_deg = 26.0;   // placement keeps the star above min(its quality, this)
  // After the rounds, up to last_rounds more rounds (placement, smoothing, flips without
  // vertex insertion) place the vertices still pending down to this floor (>= pending_floor_deg:
  // none; tetpress uses them for several regions, see MeshOptions), until every label's
  // volume is within volume_tolerance. With label volumes, only the pending vertices whose
  // whole way to their target takes some off label towards its volume and none away from it
  // are placed, and the rounds stop when one brought the worst off label no closer.
  // A thin shell (spheres of radius 1 and 0.965, -l 9) came out 2.9% short, at 21.0 degrees,
  // when every pending vertex was placed (its interface pushed into it): now 1.7%, 24.8 degrees,
  // and the improvement 66 -> 26 s.
  double last_pending_floor_deg = 26.0;
  int last_rounds = 8;
  double volume_tolerance = 0.005;  // relative, see ImproveConstraints::label_volume
  double min_improvement_deg = 1e-4; // a flip or a move must raise the local minimum this much
};

// What one round did.
struct ImproveRound {
  int64_t worklist = 0;        // tets below the target after the round
  double min_quality = 0.0;    // the lowest q among them (the target when none)
  int64_t placed = 0;          // pending vertices moved (all or part of the way)
  int64_t smoothing_moves = 0;
  int64_t flips = 0;
  double seconds = 0.0;  // wall time of the round
};

struct ImproveStats {
  double min_dihedral_before_deg = 0.0;
  double max_dihedral_before_deg = 0.0;
  double min_quality_before_deg = 0.0;
  int64_t worklist_before = 0;  // tets below the target on input
  double min_dihedral_after_deg = 0.0;
  double max_dihedral_after_deg = 0.0;
  double min_quality_after_deg = 0.0;
  int64_t worklist_after = 0;
  int64_t invalid_after = 0;  // tets that are not positive by the exact predicate (0 unless the input had some)
  int rounds = 0;
  double polish_target_deg = 0.0;     // the polish's target where it ran (above the target), else 0
  std::vector<ImproveRound> history;  // one per round
  // Flips: edge removals by ring size (index n = tets around the edge; [3] = 3-2, [4] = 4-4)
  // and 2-3 face flips.
  std::array<int64_t, 16> edge_removals{};
  std::array<int64_t, 16> hull_edge_removals{};  // the same for hull edges (by tets around them)
  int64_t flips_23 = 0;
  std::array<int64_t, 2> edge_splits{};  // vertices inserted on interior / surface edges
  int64_t edge_contractions = 0;          // vertices merged into a neighbour (contraction)
  int64_t contraction_attempts = 0;       // worklist tets tried for a contraction
  int64_t relabelled = 0;  // tets with constrained corners given a neighbour's label to be flipped
  int64_t flip_attempts = 0;        // worklist tets tried
  int64_t smoothing_moves = 0;      // accepted ascent steps and centroid moves
  int64_t vertices_smoothed = 0;    // smoothing calls that moved their vertex
  int64_t free_vertices_fixed = 0;  // free vertices on the hull or an interface, kept in place
  int64_t pending = 0;              // pending vertices on input
  int64_t pending_placed = 0;       // of them, now on their target
  double max_pending_distance_after = 0.0;  // largest distance left by a pending vertex
  int64_t vertices_moved = 0;       // distinct vertices whose position changed
  int64_t tets_before = 0;
  int64_t tets_after = 0;
  double seconds = 0.0;
  double smoothing_seconds = 0.0;
  double flip_seconds = 0.0;
  double placement_seconds = 0.0;
  double contraction_seconds = 0.0;
};

struct ImproveResult {
  ImproveStats stats;
  std::vector<uint8_t> pending_left;  // per vertex: 1 when still pending after the stage
  std::vector<VertexRole> roles;      // per vertex after the stage (inserted vertices included)
  // Per inserted vertex (mesh.vertices index input count + i): the input vertex whose target
  // it follows, -1 for a free one.
  std::vector<int32_t> inserted_parent;
  // Per vertex (inserted ones included): 1 when an edge contraction merged it into a
  // neighbour; it is then in no tet (the caller may drop it from mesh.vertices).
  std::vector<uint8_t> contracted;
};

// Improves `mesh` in place: positions, tets (new tets take the label of the tets they replace;
// int_cell_data values: the largest of theirs); the number of tets may change, inserted
// vertices are appended to mesh.vertices, and contracted ones stay there in no tet (flagged in
// ImproveResult::contracted; indices never change). Deterministic for any thread count. Throws
// InvalidInput for wrong sizes, out-of-range indices, a constrained vertex without a target
// function, or bad parameters. Never makes the worst quality worse nor inverts a tet; the
// inverted tets of an input (if any) are left as they are.
ImproveResult improve_mesh(TetMesh& mesh, const ImproveConstraints& constraints, const ImproveParams& params = {});

// ------------------------------------------------ diamond flips of the grid
//
// A diamond of the BMT is the set of tets around their common refinement edge (the unique
// longest edge of each). At the levels = 1 mod 3 a diamond has four tets around a face
// diagonal of the lattice cube, each with dihedral angles 45..120 degrees; the compression
// adds a few degrees and puts most of those next to the boundary past the improvement's
// target (125 degrees). A 4-4 flip of the diamond to the edge between the two cube centres
// gives four tets of the body-centred cubic lattice (60..90 degrees), the shape Molino et al.
// start from, and removes the long face diagonals that kept the marked vertices far from the
// boundary. flip_diamonds makes that flip for every diamond of four tets of `level` (the
// "level" cell data; -1: any level) with one label and one value of each cell data array,
// whose apexes form a closed ring and whose better 4-4 flip raises the diamond's worst
// quality q (improve_mesh's, weights from params) by more than params.min_improvement_deg,
// and where new_edge_allowed (when set; called concurrently) accepts the new edge (p, q).
// The tets keep their slots; vertices do not change. The diamonds are disjoint (a tet has at
// most one unique longest edge): the result does not depend on the thread count.
struct DiamondFlipStats {
  int64_t diamonds = 0;  // diamonds of four tets with a closed ring, one label
  int64_t flipped = 0;   // of those, flipped
};
// Throws InvalidInput for wrong sizes, indices out of range, or a level without "level" data.
DiamondFlipStats flip_diamonds(TetMesh& mesh, int level = -1, const ImproveParams& params = {},
                               const std::function<bool(int32_t, int32_t)>& new_edge_allowed = {});

}  // namespace tetpress
