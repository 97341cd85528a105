// Checks shared by the quality measures and the writers: a TetMesh's arrays are consistent
// (tet indices in range, one region label >= 1 per tet, cell data sized to the tets).
#pragma once

#include <string_view>

#include "tetpress/tet_mesh.hpp"

namespace tetpress::detail {

// Throws InvalidInput "<what>: <problem>" on the first inconsistency found.
void check_tet_mesh(const TetMesh& mesh, std::string_view what);

}  // namespace tetpress::detail
