// Two-sided sampled distances between a tet mesh's boundary faces and the input triangles,
// each direction a parallel loop of exact nearest-point queries over barycentric samples.
#include "tetpress/fidelity.hpp"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>
#include <vector>

#include "tetpress/distance.hpp"
#include "tetpress/quality.hpp"

namespace tetpress {
namespace {

// Distances from the samples of one triangle on an n-division barycentric grid.
struct TriangleSamples {
  double max = 0.0;
  double mean = 0.0;
  int64_t count = 0;
};

TriangleSamples sample_triangle(const Vec3& a, const Vec3& b, const Vec3& c, int n, const BoundaryDistance& target) {
  TriangleSamples samples;
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; i + j <= n; ++j) {
      const Vec3 p = a + (static_cast<double>(i) / n) * (b - a) + (static_cast<double>(j) / n) * (c - a);
      const double d = target.nearest(p).distance;
      samples.max = std::max(samples.max, d);
      sum += d;
      ++samples.count;
    }
  }
  samples.mean = sum / static_cast<double>(samples.count);
  return samples;
}

// Samples every triangle of `source` on a barycentric grid (sub-edge <= spacing) and measures
// the distances to `target`. Then, as tetquality does, triangles whose samples could hide a
// larger distance (their max + sub-edge / sqrt 3 exceeds the global max by more than
// `tolerance`: the distance is 1-Lipschitz) are sampled again twice as finely, a few rounds.
OneSidedDistance sample_distances(const BoundaryModel& source, const BoundaryDistance& target, double spacing,
                                  double tolerance) {
  const std::size_t count = source.triangles.size();
  std::vector<int> divisions(count);
  std::vector<double> sub_edge(count);
  std::vector<TriangleSamples> samples(count);
  std::vector<double> area(count);
  const auto corner = [&](std::size_t t, int k) { return source.vertices[static_cast<std::size_t>(source.triangles[t][static_cast<std::size_t>(k)])]; };
  tbb::parallel_for(std::size_t{0}, count, [&](std::size_t t) {
    const Vec3 a = corner(t, 0), b = corner(t, 1), c = corner(t, 2);
    const double longest = std::max({norm(b - a), norm(c - b), norm(a - c)});
    divisions[t] = std::max(1, static_cast<int>(std::ceil(longest / spacing)));
    sub_edge[t] = longest / divisions[t];
    area[t] = 0.5 * norm(triangle_area_vector(a, b, c));
    samples[t] = sample_triangle(a, b, c, divisions[t], target);
  });
  double global_max = 0.0;
  for (const TriangleSamples& s : samples) global_max = std::max(global_max, s.max);
  constexpr int kRefinementRounds = 4;
  for (int round = 0; round < kRefinementRounds; ++round) {
    std::vector<std::size_t> suspects;
    for (std::size_t t = 0; t < count; ++t)
      if (samples[t].max + sub_edge[t] / std::sqrt(3.0) > global_max + tolerance) suspects.push_back(t);
    if (suspects.empty()) break;
    tbb::parallel_for(std::size_t{0}, suspects.size(), [&](std::size_t i) {
      const std::size_t t = suspects[i];
      divisions[t] *= 2;
      sub_edge[t] *= 0.5;
      samples[t] = sample_triangle(corner(t, 0), corner(t, 1), corner(t, 2), divisions[t], target);
    });
    for (const std::size_t t : suspects) global_max = std::max(global_max, samples[t].max);
  }
  OneSidedDistance result;
  double weighted = 0.0;
  double total_area = 0.0;
  for (std::size_t t = 0; t < count; ++t) {
    result.samples += samples[t].count;
    weighted += area[t] * samples[t].mean;
    total_area += area[t];
  }
  result.max = global_max;
  result.mean = total_area > 0.0 ? weighted / total_area : 0.0;
  return result;
}

BoundaryModel boundary_of(const TetMesh& mesh) {
  BoundaryModel surface;
  surface.vertices = mesh.vertices;
  surface.source = "mesh boundary";
  for (const FacePatch& patch : boundary_faces(mesh)) {
    for (const auto& triangle : patch.triangles) {
      surface.triangles.push_back(triangle);
      surface.triangle_regions.push_back({patch.a, patch.b});
    }
  }
  return surface;
}

}  // namespace

Fidelity measure_fidelity(const BoundaryModel& input, const TetMesh& mesh, const FidelityParams& params) {
  Fidelity fidelity;
  fidelity.diagonal = bounding_box(input).diagonal();
  const double spacing = params.spacing_fraction * fidelity.diagonal;
  const BoundaryModel surface = boundary_of(mesh);
  if (surface.triangles.empty() || input.triangles.empty()) return fidelity;
  const BoundaryDistance to_input(input);
  const BoundaryDistance to_mesh(surface);
  const double tolerance = params.tolerance_fraction * fidelity.diagonal;
  fidelity.mesh_to_input = sample_distances(surface, to_input, spacing, tolerance);
  fidelity.input_to_mesh = sample_distances(input, to_mesh, spacing, tolerance);
  return fidelity;
}

}  // namespace tetpress
