// How far a tet mesh's boundary lies from the input boundary: sampled two-sided distances
// (Hausdorff and mean), measured the way ../shared/tools/tetquality measures them.
#pragma once

#include "tetpress/boundary_model.hpp"
#include "tetpress/tet_mesh.hpp"

namespace tetpress {

struct FidelityParams {
  // Sample spacing on each triangle (barycentric grid, sub-edge <= spacing), as a fraction of
  // the reference bbox diagonal; every triangle contributes at least its corners.
  double spacing_fraction = 2e-3;
  // Triangles whose samples could hide a distance larger than the maximum found by more
  // than this (fraction of the diagonal) are sampled again, finer (as tetquality does).
  double tolerance_fraction = 1e-4;
};

struct OneSidedDistance {
  double max = 0.0;   // largest sampled distance (a lower bound of the one-sided Hausdorff)
  double mean = 0.0;  // area-weighted mean of the sampled distances
  int64_t samples = 0;
};

struct Fidelity {
  double diagonal = 0.0;       // reference bbox diagonal
  OneSidedDistance mesh_to_input;
  OneSidedDistance input_to_mesh;
  double hausdorff() const { return mesh_to_input.max > input_to_mesh.max ? mesh_to_input.max : input_to_mesh.max; }
  double mean_symmetric() const { return 0.5 * (mesh_to_input.mean + input_to_mesh.mean); }
};

// The mesh boundary is every hull face and every face between two labels (as tetquality).
Fidelity measure_fidelity(const BoundaryModel& input, const TetMesh& mesh, const FidelityParams& params = {});

}  // namespace tetpress
