// Vertex insertion of the improvement stage: an edge is split at a new vertex (on the surface
// for a surface edge), every tet around it cut in two; the schedule smooths and keeps or undoes it.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "improve/tet_topology.hpp"
#include "tetpress/improve.hpp"

namespace tetpress::improve_detail {

// A split worked out but not applied.
struct SplitPlan {
  int32_t a = -1, b = -1;  // the edge
  std::vector<int32_t> removed;               // the tets around it
  std::vector<Tet> added;                     // each cut in two at the new vertex
  std::vector<int32_t> labels;                // per added tet: its old tet's label
  std::vector<std::array<int32_t, 3>> new_hull;  // hull edge: the two halves of each hull face
  Vec3 point;                                 // the new vertex
  VertexRole role = VertexRole::free;         // interior edge: free; surface edge: surface (or curve)
  int32_t parent = -1;                        // the end whose target the new vertex follows (-1: free)
};

// Plans the split of edge (a, b) of tet t at new vertex `new_vertex` (an index not yet in any
// tet). An edge with a closed ring of one label is interior: the new vertex is its midpoint,
// free. An edge on the hull or on an interface is a surface edge: its ends must be surface,
// curve or fixed vertices on targets (not pending); the new vertex is the midpoint moved onto
// the target of an end with role surface (else curve: a curve edge), with that end's role. A
// surface edge between ends of different surfaces (different targets) is not split.
// Returns false when the edge cannot be split or a new tet would not be valid.
bool plan_edge_split(const TetTopology& topology, const std::vector<Vec3>& x, const std::vector<VertexRole>& roles,
                     const std::vector<uint8_t>& pending, const ConstraintFn& target, int32_t a, int32_t b, int32_t t,
                     int32_t new_vertex, EdgeRing& scratch, SplitPlan& plan);

}  // namespace tetpress::improve_detail
