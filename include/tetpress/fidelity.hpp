// How far a tet mesh's boundary lies from the input boundary: sampled two-sided distances
// (Hausdorff and mean), measured the way ../shared/tools/tetquality measures them, globally and per region pair.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "tetpress/boundary_model.hpp"
#include "tetpress/quality.hpp"
#include "tetpress/tet_mesh.hpp"

namespace tetpress {

class WindingSolid;  // winding_solid.hpp

struct FidelityParams {
  // Sample spacing on each triangle (barycentric grid, sub-edge <= spacing), as a fraction of
  // the reference bbox diagonal; every triangle contributes at least its corners.
  double spacing_fraction = 2e-3;
  // Triangles whose samples could hide a distance larger than the maximum found by more
  // than this (fraction of the diagonal) are sampled again, finer (as tetquality does).
  double tolerance_fraction = 1e-4;
  // The resampling (largest excess first) adds at most this many times the initial samples
  // per direction for the overall maximum, and as many again for the per-pair maxima: where
  // the boundary coincides with the input (distance ~0 everywhere, as on a fitted interface)
  // certifying the tolerance would otherwise cost ~250x the samples.
  double refinement_budget = 2.0;
  // The samples of a block of a triangle (a few grid cells) share one search for the target
  // triangles near them, then each tests those few; false: every sample searches the whole
  // target. The same distances either way (the tests compare them), the first sooner.
  bool shared_searches = true;
  // The fraction measured, now and then, from the calling thread (empty: not told).
  std::function<void(double fraction)> progress = {};
  // Input samples left out of input_to_mesh: on the input triangles flagged here (indexed like
  // the input's triangles; empty: none), a sample counts only where
  // input_sample_counts(triangle, point) says so (called concurrently). For the solid's surface
  // of a self-intersecting model: the points of a crossing triangle that lie inside the solid.
  std::vector<uint8_t> filtered_input = {};
  std::function<bool(std::size_t triangle, const Vec3& point)> input_sample_counts = {};
  // The input triangles with a (counted) sample farther than this from the mesh boundary are
  // listed in Fidelity::far_input_triangles (infinity: none listed).
  double far_input_distance = std::numeric_limits<double>::infinity();
  // false: only input -> mesh is measured (mesh_to_input stays zero), for a caller that asks
  // about the input's coverage alone.
  bool measure_mesh_to_input = true;
  // false: only mesh -> input (input_to_mesh stays zero, none listed far), for a caller that
  // has measured the other direction with the same parameters already.
  bool measure_input_to_mesh = true;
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
  // Increasing indices of the input triangles with a sample farther than
  // FidelityParams::far_input_distance from the mesh boundary.
  std::vector<int32_t> far_input_triangles;
  double hausdorff() const { return mesh_to_input.max > input_to_mesh.max ? mesh_to_input.max : input_to_mesh.max; }
  double mean_symmetric() const { return 0.5 * (mesh_to_input.mean + input_to_mesh.mean); }
};

// The mesh boundary is every hull face and every face between two labels (as tetquality).
// As a BoundaryModel on the mesh's vertices: each face with its region pair {a, b} (the faces'
// normals point from the larger label a into the smaller b; boundary_faces()).
BoundaryModel mesh_boundary(const TetMesh& mesh);
// The same from the mesh's boundary_faces(), where the caller has them.
BoundaryModel mesh_boundary(const TetMesh& mesh, const std::vector<FacePatch>& faces);
Fidelity measure_fidelity(const BoundaryModel& input, const TetMesh& mesh, const FidelityParams& params = {});
// The same against a mesh boundary from mesh_boundary() (one boundary for several measures).
Fidelity measure_fidelity(const BoundaryModel& input, const BoundaryModel& surface,
                          const FidelityParams& params = {});

// The fidelity of one interface: the mesh faces between regions a and b (a hull face is
// {0, its tet's label}) against the input triangles whose unordered region pair is {a, b}.
// Sample spacing and tolerance are fractions of the whole input's bbox diagonal, as above.
// When one side is empty (a pair only the mesh or only the input has), there is nothing to
// measure against: both directions have max = mean = +infinity and 0 samples, so
// hausdorff() and mean_symmetric() are +infinity (the report writes null).
struct PairFidelity {
  int32_t a = 0;  // a < b; 0 = exterior
  int32_t b = 0;
  int64_t mesh_faces = 0;
  int64_t input_triangles = 0;
  OneSidedDistance mesh_to_input;
  OneSidedDistance input_to_mesh;
  bool measured() const { return mesh_faces > 0 && input_triangles > 0; }
  double hausdorff() const { return mesh_to_input.max > input_to_mesh.max ? mesh_to_input.max : input_to_mesh.max; }
  double mean_symmetric() const { return 0.5 * (mesh_to_input.mean + input_to_mesh.mean); }
};

// Every unordered pair {a, b} occurring among the input triangles or the mesh's boundary
// faces, sorted by (a, b). For a model with one region and the exterior this is the single
// pair {0, 1}, equal to measure_fidelity(). Throws InvalidInput as boundary_faces() does.
std::vector<PairFidelity> measure_interface_fidelity(const BoundaryModel& input, const TetMesh& mesh,
                                                     const FidelityParams& params = {});

// Both at once (what the report uses; the two functions above return its parts): one pass
// of samples per direction, each sample's distance to the whole other side and to its own
// pair's triangles there (the same query when the nearest triangle is of that pair); a
// triangle is resampled when it could hide a larger distance for either maximum.
struct FidelityReport {
  Fidelity global;                // zero when either side has no triangle
  std::vector<PairFidelity> pairs;
};
FidelityReport measure_fidelity_report(const BoundaryModel& input, const TetMesh& mesh,
                                       const FidelityParams& params = {});
FidelityReport measure_fidelity_report(const BoundaryModel& input, const BoundaryModel& surface,
                                       const FidelityParams& params = {});

// The fidelity against the surface of the solid a winding-number run meshed: the input without
// its triangles `internal` (1: inside the solid; indexed like the input's triangles), point by
// point on those `crossing` others (their role may change along them: a sample counts where the
// solid lies on one side of it only, WindingSolid::separates, 1e-4 of the triangle's longest edge
// off along its normal). Without a solid, crossing triangles that are internal are left out
// whole. far_input_triangles are the input's indices; `pointwise` (if given) gets how many
// triangles were measured point by point. params.filtered_input / input_sample_counts are set here.
Fidelity measure_solid_surface_fidelity(const BoundaryModel& input, const std::vector<uint8_t>& internal,
                                        const std::vector<uint8_t>& crossing, const WindingSolid* solid,
                                        const BoundaryModel& surface, FidelityParams params,
                                        int64_t* pointwise = nullptr);

}  // namespace tetpress
