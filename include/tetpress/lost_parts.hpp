// The connected parts of the input surface that a mesh lost: parts with no mesh vertex within
// a margin of their box (a part thinner or smaller than the finest edge leaves no tet).
#pragma once

#include <cstdint>

#include "tetpress/boundary_model.hpp"
#include "tetpress/tet_mesh.hpp"

namespace tetpress {

struct LostParts {
  int64_t parts = 0;  // the input's connected surfaces (sharing a vertex)
  int64_t lost = 0;   // of those, with no mesh vertex within the margin of their box
  int64_t lost_triangles = 0;
  double largest_lost_extent = 0.0;  // the largest box diagonal among the lost ones
};

// Parts of `input` (its triangles joined through shared vertices) whose box grown by `margin`
// on every side holds no vertex of a tet of `mesh`: certainly not meshed. (A part inside the
// mesh always has vertices near it, so a lost cavity is not seen.)
LostParts find_lost_parts(const BoundaryModel& input, const TetMesh& mesh, double margin);

}  // namespace tetpress
