// Two-sided sampled distances between a tet mesh's boundary faces and the input triangles,
// each direction a parallel loop of exact nearest-point queries over barycentric samples.
#include "tetpress/fidelity.hpp"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "tetpress/distance.hpp"
#include "tetpress/quality.hpp"

namespace tetpress {
namespace {

struct Accumulator {
  double max = 0.0;
  double weighted_sum = 0.0;
  double area = 0.0;
  int64_t samples = 0;
};

// Samples every triangle of `source` on a barycentric grid and measures distances to `target`.
OneSidedDistance sample_distances(const BoundaryModel& source, const BoundaryDistance& target, double spacing) {
  const auto combine = [](Accumulator a, const Accumulator& b) {
    a.max = std::max(a.max, b.max);
    a.weighted_sum += b.weighted_sum;
    a.area += b.area;
    a.samples += b.samples;
    return a;
  };
  const Accumulator total = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, source.triangles.size(), 256), Accumulator{},
      [&](const tbb::blocked_range<std::size_t>& range, Accumulator acc) {
        for (std::size_t t = range.begin(); t != range.end(); ++t) {
          const Triangle& tri = source.triangles[t];
          const Vec3& a = source.vertices[static_cast<std::size_t>(tri[0])];
          const Vec3& b = source.vertices[static_cast<std::size_t>(tri[1])];
          const Vec3& c = source.vertices[static_cast<std::size_t>(tri[2])];
          const double longest = std::max({norm(b - a), norm(c - b), norm(a - c)});
          const int n = std::max(1, static_cast<int>(std::ceil(longest / spacing)));
          double sum = 0.0;
          int count = 0;
          for (int i = 0; i <= n; ++i) {
            for (int j = 0; i + j <= n; ++j) {
              const double u = static_cast<double>(i) / n;
              const double v = static_cast<double>(j) / n;
              const Vec3 p = a + u * (b - a) + v * (c - a);
              const double d = target.nearest(p).distance;
              acc.max = std::max(acc.max, d);
              sum += d;
              ++count;
            }
          }
          const double area = 0.5 * norm(triangle_area_vector(a, b, c));
          acc.weighted_sum += area * sum / count;
          acc.area += area;
          acc.samples += count;
        }
        return acc;
      },
      combine);
  return {total.max, total.area > 0.0 ? total.weighted_sum / total.area : 0.0, total.samples};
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
  fidelity.mesh_to_input = sample_distances(surface, to_input, spacing);
  fidelity.input_to_mesh = sample_distances(input, to_mesh, spacing);
  return fidelity;
}

}  // namespace tetpress
