// Edge contraction of the improvement stage: one end of an edge is merged into the other (the
// tets around the edge vanish) where the roles, labels and the link of the kept end allow it.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "improve/tet_topology.hpp"
#include "tetpress/improve.hpp"

namespace tetpress::improve_detail {

// A contraction worked out but not applied.
struct ContractionPlan {
  int32_t gone = -1;  // the end that disappears
  int32_t kept = -1;  // the end that stays where it is
  std::vector<int32_t> removed;  // the star of `gone`
  std::vector<Tet> added;        // its tets without `kept`, `gone` replaced by `kept`
  std::vector<int32_t> labels;   // per added tet: its old tet's label
  std::vector<std::array<int32_t, 3>> new_hull;  // hull faces of `gone` (not of the edge), now of `kept`
  std::vector<std::array<int32_t, 3>> old_hull;  // every hull face of `gone` (to undo the plan)
};

// Plans the contraction of `gone` into `kept` (an edge of the mesh; `gone` not fixed, either
// may be pending: gone vanishes, kept keeps heading for its target). The surfaces through `gone`
// must pass through `kept`: the labels of gone's tets are among kept's, gone on the hull only if
// kept is, and when gone lies on a surface (a hull or interface face) the edge is a surface
// edge, kept (a pending kept: its target point) lies on gone's target within 1e-6 of the edge
// length, and kept is a surface, curve or fixed vertex (curve or fixed when gone is a curve
// vertex). The result must be a mesh: every added tet valid (positive), and the link of
// `kept` afterwards a sphere (interior) or a disk (hull), which is the link condition here.
// Returns false when any of this fails.
bool plan_edge_contraction(const TetTopology& topology, const std::vector<Vec3>& x, const std::vector<VertexRole>& roles,
                           const std::vector<uint8_t>& pending, const ConstraintFn& target, int32_t gone, int32_t kept,
                           ContractionPlan& plan);

// Whether the triangles (vertex triples) form one connected closed surface of Euler
// characteristic 2 (a sphere) or, with boundary edges, one connected surface of characteristic
// 1 (a disk), no edge on more than two triangles: the link of a vertex of a tet mesh.
bool sphere_or_disk(const std::vector<std::array<int32_t, 3>>& triangles);

}  // namespace tetpress::improve_detail
