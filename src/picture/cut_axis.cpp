// The default cut axis of a picture: the axis whose plane through the mesh's bbox centre has
// the largest cross-section, the sum over tets of the area of their slice by that plane.
#include <array>
#include <cmath>

#include "picture/drawing.hpp"
#include "tetpress/picture.hpp"
#include "writers/mesh_checks.hpp"

namespace tetpress {

namespace {

// Area of the polygon where the plane {p[axis] = value} cuts the tet (0 when it misses it).
// Corners on the plane count as above it, so a face lying in the plane is counted once, by
// the tet below it.
double slice_area(const std::array<Vec3, 4>& corners, int axis, double value) {
  std::array<int, 4> below{};
  std::array<int, 4> above{};
  int n_below = 0;
  int n_above = 0;
  for (int i = 0; i < 4; ++i) {
    if (corners[static_cast<std::size_t>(i)][axis] < value) {
      below[static_cast<std::size_t>(n_below++)] = i;
    } else {
      above[static_cast<std::size_t>(n_above++)] = i;
    }
  }
  if (n_below == 0 || n_above == 0) return 0.0;
  const int u_axis = (axis + 1) % 3;
  const int v_axis = (axis + 2) % 3;
  // Where edge (i, j), one corner on each side, crosses the plane, in the plane's 2D coordinates.
  const auto crossing = [&](int i, int j) {
    const Vec3& a = corners[static_cast<std::size_t>(i)];
    const Vec3& b = corners[static_cast<std::size_t>(j)];
    const double t = (value - a[axis]) / (b[axis] - a[axis]);
    return std::array<double, 2>{a[u_axis] + t * (b[u_axis] - a[u_axis]),
                                 a[v_axis] + t * (b[v_axis] - a[v_axis])};
  };
  std::array<std::array<double, 2>, 4> polygon{};
  std::size_t n_points = 0;
  if (n_below == 1 || n_above == 1) {
    const bool lone_below = n_below == 1;
    const int lone = lone_below ? below[0] : above[0];
    const std::array<int, 4>& others = lone_below ? above : below;
    for (std::size_t k = 0; k < 3; ++k) polygon[n_points++] = crossing(lone, others[k]);
  } else {
    // Two and two: the edges (b0, a0), (b0, a1), (b1, a1), (b1, a0) in this cyclic order
    // (consecutive ones share a face of the tet).
    polygon[n_points++] = crossing(below[0], above[0]);
    polygon[n_points++] = crossing(below[0], above[1]);
    polygon[n_points++] = crossing(below[1], above[1]);
    polygon[n_points++] = crossing(below[1], above[0]);
  }
  double twice_area = 0.0;
  for (std::size_t k = 0; k < n_points; ++k) {
    const auto& p = polygon[k];
    const auto& q = polygon[(k + 1) % n_points];
    twice_area += p[0] * q[1] - q[0] * p[1];
  }
  return 0.5 * std::abs(twice_area);
}

}  // namespace

namespace detail {

Box3 tet_vertex_box(const TetMesh& mesh) {
  Box3 box;
  for (const Tet& tet : mesh.tets) {
    for (const int32_t v : tet) box.extend(mesh.vertices[static_cast<std::size_t>(v)]);
  }
  return box;
}

}  // namespace detail

int default_cut_axis(const TetMesh& mesh) {
  detail::check_tet_mesh(mesh, "default_cut_axis");
  const Box3 box = detail::tet_vertex_box(mesh);
  if (box.empty()) return 2;
  const Vec3 centre = box.center();
  std::array<double, 3> cross_section{};
  for (const Tet& tet : mesh.tets) {
    const std::array<Vec3, 4> corners = {
        mesh.vertices[static_cast<std::size_t>(tet[0])], mesh.vertices[static_cast<std::size_t>(tet[1])],
        mesh.vertices[static_cast<std::size_t>(tet[2])], mesh.vertices[static_cast<std::size_t>(tet[3])]};
    for (int axis = 0; axis < 3; ++axis) {
      cross_section[static_cast<std::size_t>(axis)] += slice_area(corners, axis, centre[axis]);
    }
  }
  // z first, then y, then x: another axis wins only when clearly larger.
  int best = 2;
  for (const int axis : {1, 0}) {
    if (cross_section[static_cast<std::size_t>(axis)] >
        cross_section[static_cast<std::size_t>(best)] * (1.0 + 1e-9)) {
      best = axis;
    }
  }
  return best;
}

}  // namespace tetpress
