// Landing points: where the compression will put a marked vertex, x - phi(x) * grad phi / |grad
// phi| (the nearest surface point of a signed distance), with a central-difference gradient.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "dmesh/dmesh_internal.hpp"

namespace tetpress::dmesh_detail {

Vec3 landing_point(const Vec3& x, double phi_x, const SignedDistanceFn& phi) {
  if (phi_x == 0.0) return x;
  // A step well inside the ball of radius |phi| around x keeps every sample on the same side of
  // the surface, where the distance is smooth away from the medial axis.
  const double h = std::abs(phi_x) / 64.0;
  Vec3 gradient;
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 step;
    step[axis] = h;
    gradient[axis] = phi(x + step) - phi(x - step);
  }
  const double length = norm(gradient);
  if (!(length > 0.0) || !std::isfinite(length)) return x;
  return x - (phi_x / length) * gradient;
}

void add_landing_points(WorkMesh& mesh, std::size_t from, const SignedDistanceFn& phi, const ClosestPointFn& landing) {
  const std::size_t nv = mesh.positions.size();
  // Only vertices within reach of the surface can ever be marked: |phi| below the longest edge
  // of a tet around them (a marked vertex shares a tet with an enveloped one, which is inside).
  std::vector<double> reach(nv, 0.0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.tets.size(), 4096), [&](const auto& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      const Tet& tet = mesh.tets[t];
      bool touches = false;
      for (const int32_t v : tet) touches = touches || static_cast<std::size_t>(v) >= from;
      if (!touches) continue;
      const double longest2 = longest_edge_squared(mesh.positions, tet);
      for (const int32_t v : tet) atomic_max(reach[static_cast<std::size_t>(v)], longest2);
    }
  });
  mesh.landing.resize(nv);
  tbb::parallel_for(from, nv, [&](std::size_t v) {
    const bool near = mesh.phi[v] * mesh.phi[v] <= reach[v];
    if (!near) {
      mesh.landing[v] = mesh.positions[v];
    } else {
      mesh.landing[v] = landing ? landing(mesh.positions[v]) : landing_point(mesh.positions[v], mesh.phi[v], phi);
    }
  });
}

}  // namespace tetpress::dmesh_detail
