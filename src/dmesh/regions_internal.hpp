// Internals of the labelling of several regions: the label sets and marks of a labelled mesh
// and its internal edges with both ends marked.
#pragma once

#include <cstdint>
#include <vector>

#include "dmesh/dmesh_internal.hpp"

namespace tetpress::dmesh_detail {

// Label sets, marks and the internal edges with both ends marked, for the current labels.
struct Marks {
  std::vector<uint64_t> labels;  // per vertex: bit r for an incident tet labelled r (bit 0: hull or d-mesh mark)
  std::vector<uint8_t> marked;   // per vertex: two or more labels
  std::vector<uint64_t> internal_marked_edges;  // sorted: both ends marked, on no surface face
};

// mesh.region holds the labels; dmesh_marked (per vertex, may be shorter) the d-mesh's marks.
Marks evaluate_marks(const WorkMesh& mesh, const std::vector<uint8_t>& dmesh_marked);

}  // namespace tetpress::dmesh_detail
