// Compression with tet labels: the vertices of an interface between two labelled blocks of a
// Kuhn grid are pushed onto the interface plane (and onto a junction line when aimed there).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "compress_support.hpp"
#include "tetpress/compress.hpp"
#include "tetpress/face_pairs.hpp"
#include "writers/fixtures.hpp"

namespace tetpress {
namespace {

constexpr int kCells = 6;          // the grid spans [0, 6]^3 in unit cubes
constexpr double kInterface = 3.0;  // labels 1 (x < 3) and 2 (x > 3)

struct LabelledGrid {
  TetMesh mesh;
  std::vector<uint8_t> marked;
  std::vector<Vec3> start;  // positions before the displacement
};

// Labels by centroid, then the interface's vertices off the hull are marked and moved by
// `shift` (x) so that they must travel back to x = 3.
LabelledGrid labelled_grid(double shift) {
  LabelledGrid g;
  g.mesh = test::kuhn_grid(kCells);
  g.mesh.tet_region.clear();
  for (const Tet& t : g.mesh.tets) {
    double cx = 0.0;
    for (const int32_t v : t) cx += 0.25 * g.mesh.vertices[static_cast<std::size_t>(v)].x;
    g.mesh.tet_region.push_back(cx < kInterface ? 1 : 2);
  }
  g.mesh.int_cell_data = {{"level", std::vector<int32_t>(g.mesh.tets.size(), 1)}};
  g.start = g.mesh.vertices;
  g.marked.assign(g.mesh.vertices.size(), 0);
  for (std::size_t v = 0; v < g.mesh.vertices.size(); ++v) {
    Vec3& p = g.mesh.vertices[v];
    const bool on_hull = p.y == 0 || p.y == kCells || p.z == 0 || p.z == kCells;
    if (p.x == kInterface && !on_hull) {
      g.marked[v] = 1;
      p.x += shift;
    }
  }
  return g;
}

// The plane x = 3 seen from p: negative on the side of label 2 (the larger id), as the
// pipeline signs an interface.
BoundaryTarget interface_plane(const Vec3& p) { return {{kInterface, p.y, p.z}, kInterface - p.x, false}; }

TEST(CompressLabels, InterfaceVerticesReachTheInterfacePlaneFromEitherSide) {
  for (const double shift : {0.3, -0.3}) {
    const LabelledGrid g = labelled_grid(shift);
    ASSERT_GT(compress_test::min_signed_volume6(g.mesh.vertices, g.mesh.tets), 0.0);
    const CompressResult r = compress_to_boundary(g.mesh, g.marked, 1, compress_test::per_vertex(interface_plane));
    EXPECT_EQ(r.marked_count, 25) << shift;  // the 5 x 5 interior vertices of the plane
    EXPECT_EQ(r.arrived_count, r.marked_count) << shift;
    for (std::size_t v = 0; v < g.marked.size(); ++v) {
      if (!g.marked[v]) continue;
      EXPECT_EQ(r.positions[v].x, kInterface) << v;
      // Moved across the plane's normal, not along it.
      EXPECT_NEAR(r.positions[v].y, g.start[v].y, 0.05) << v;
      EXPECT_NEAR(r.positions[v].z, g.start[v].z, 0.05) << v;
    }
    EXPECT_GT(compress_test::min_signed_volume6(r.positions, g.mesh.tets), 0.0) << shift;
    // The hull: the corners of the faces of one tet, not those of the interface between labels.
    const std::size_t n = g.mesh.vertices.size();
    const std::vector<uint8_t> hull = unshared_face_vertices(g.mesh.tets, n, face_pairs(g.mesh.tets, n));
    EXPECT_EQ(r.on_hull, hull) << shift;
    for (std::size_t v = 0; v < n; ++v) {
      if (g.marked[v]) {
        EXPECT_EQ(r.on_hull[v], 0) << v;  // inside the grid, on the interface
      }
    }
  }
}

// A vertex aimed at a curve (a junction) heads straight for the closest point on it, here
// the line x = 3, y = 3.25 in the interface: the vertex moved to (3.3, 3, 3) ends on it.
TEST(CompressLabels, PointTargetIsReachedStraight) {
  const LabelledGrid g = labelled_grid(0.3);
  std::vector<uint8_t> marked(g.marked.size(), 0);
  std::size_t chosen = 0;
  for (std::size_t v = 0; v < g.start.size(); ++v)
    if (g.start[v] == Vec3{3, 3, 3}) chosen = v;
  marked[chosen] = 1;
  const BoundaryQueryFn line = [](int32_t, const Vec3& p) {
    const Vec3 closest{kInterface, 3.25, p.z};
    return BoundaryTarget{closest, norm(closest - p), true};
  };
  const CompressResult r = compress_to_boundary(g.mesh, marked, 1, line);
  ASSERT_EQ(r.arrived_count, 1);
  EXPECT_EQ(r.positions[chosen].x, kInterface);
  EXPECT_EQ(r.positions[chosen].y, 3.25);
  EXPECT_NEAR(r.positions[chosen].z, 3.0, 0.05);
  EXPECT_GT(compress_test::min_signed_volume6(r.positions, g.mesh.tets), 0.0);
}

}  // namespace
}  // namespace tetpress
