// Topological flips of the improvement stage: edge removal (the best triangulation of an
// edge's ring by dynamic programming; 3-2 and 4-4 are its small cases) and 2-3 face flips.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "improve/tet_quality.hpp"
#include "improve/tet_topology.hpp"
#include "tetpress/geometry.hpp"

namespace tetpress::improve_detail {

enum class FlipKind : uint8_t { none, edge_removal, face_23 };

// A flip worked out but not applied: the tets it removes and the tets that replace them.
struct FlipPlan {
  FlipKind kind = FlipKind::none;
  std::vector<int32_t> removed;
  std::vector<Tet> added;
  int32_t label = 0;
  double quality_before = kInvalidQuality;  // min q of the removed tets
  double quality_after = kInvalidQuality;   // min q of the added tets
  int ring_size = 0;                        // edge removal: tets around the edge
  bool on_hull = false;                     // edge removal of a hull edge (open ring)
  std::vector<std::array<int32_t, 3>> new_hull;  // its new hull faces (sorted triples)
};

// The plans a caller can use: quality_after must exceed both `quality` and quality_before +
// `gain` (the defaults take any valid plan). Triangulations that cannot do so are not worked
// out: a triangle with a tet at or below the bar counts as invalid, which leaves the best
// triangulation above the bar, its quality and its tets as they are.
struct RemovalBar {
  double quality = kInvalidQuality;
  double gain = -std::numeric_limits<double>::infinity();
};

// Scratch space of the dynamic programme, reused between calls (one per thread).
struct EdgeRemovalScratch {
  EdgeRing ring;
  std::vector<double> best;       // best[i * n + j]: best min q of a triangulation of r_i..r_j
  std::vector<int32_t> split;     // the apex k of that triangulation's triangle on (r_i, r_j)
  std::vector<double> triangle;   // triangle[(i * n + k) * n + j]: min q of its two tets
};

// Plans the removal of edge (a, b) (found in tet t): its ring must be of one label and of at
// most max_ring tets. The plan's added tets are those of the best triangulation of the ring
// polygon r_0..r_(n-1): per triangle (r_i, r_k, r_j), i < k < j, the tets (r_i, r_k, r_j, b)
// and (r_i, r_j, r_k, a). A closed ring keeps the region exactly. An open ring (a hull edge,
// n - 1 >= 2 tets) is removed only when boundary_flatness > 0, the edge (r_0, r_(n-1)) does not
// exist, and the hull faces (a, b, r_0), (a, b, r_(n-1)) are flat: the two diagonals a-b and
// r_0-r_(n-1) of the flip tet lie within boundary_flatness * the shorter of them of each other,
// so the hull (it becomes (a, r_0, r_(n-1)), (b, r_0, r_(n-1))) moves by at most that. Returns
// false when the edge cannot be removed or no triangulation is valid; otherwise the plan
// (which may not improve: compare its qualities). With a bar, false also when no triangulation
// clears it.
bool plan_edge_removal(const TetTopology& topology, const std::vector<Vec3>& x, int32_t a, int32_t b, int32_t t,
                       int max_ring, double boundary_flatness, const QualityWeights& weight,
                       EdgeRemovalScratch& scratch, FlipPlan& plan, const RemovalBar& bar = {});

// Plans the 2-3 flip of the face of t opposite its corner `corner`: the face (p, q, r) between
// t = (p, q, r, d) and its neighbour (p, q, r, e), of one label, becomes the edge d-e with
// the tets (p, q, e, d), (q, r, e, d), (r, p, e, d). Returns false when the face is on the
// hull or an interface, or a new tet is not valid.
bool plan_face_flip(const TetTopology& topology, const std::vector<Vec3>& x, int32_t t, int corner, const QualityWeights& weight,
                    FlipPlan& plan);

// Applies a plan; returns the slots of the new tets.
std::vector<int32_t> apply_flip(TetTopology& topology, const FlipPlan& plan);

}  // namespace tetpress::improve_detail
