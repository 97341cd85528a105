// The first pass bisects only diamond spines: the longest edge of a BMT tet is its refinement
// edge (all three shapes), and on a 3x3x3 Kuhn grid a doubly-marked cube diagonal is bisected
// while a doubly-marked face diagonal is not (an end is enveloped instead).
#include <gtest/gtest.h>

#include <map>

#include "dmesh/dmesh_internal.hpp"
#include "dmesh/dmesh_support.hpp"
#include "tetpress/bmt.hpp"
#include "tetpress/dmesh.hpp"

namespace tetpress {
namespace {

// The level-0 grid over [0, 1]^3 with one coarse cell: 3 x 3 x 3 Kuhn cubes (one cell of
// margin on every side), the cube [0, 1]^3 in the middle.
TetMesh kuhn_grid() {
  const BmtGrid grid = build_bmt(Box3{{0, 0, 0}, {1, 1, 1}}, BmtParams{1.0, 0, 0}, [](const Vec3&, double) { return false; });
  return extract_bmt_mesh(grid);
}

int32_t vertex_at(const TetMesh& m, const Vec3& p) {
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    if (norm(m.vertices[v] - p) < 1e-12) return static_cast<int32_t>(v);
  }
  ADD_FAILURE() << "no vertex at " << p.x << " " << p.y << " " << p.z;
  return -1;
}

// phi = -1 everywhere (every vertex enveloped) except at the two ends of one edge.
SignedDistanceFn two_marked(const Vec3& a, double phi_a, const Vec3& b, double phi_b) {
  return [=](const Vec3& p) {
    if (norm(p - a) < 1e-12) return phi_a;
    if (norm(p - b) < 1e-12) return phi_b;
    return -1.0;
  };
}

TEST(DMeshDiamonds, LongestEdgeIsTheRefinementEdgeOfEveryBmtTet) {
  const Vec3 c{0.5, 0.5, 0.5};
  const BmtGrid grid = build_bmt(Box3{{0, 0, 0}, {1, 1, 1}}, BmtParams{0.0, 8, 0},
                                 [&](const Vec3& p, double r) { return std::abs(norm(p - c) - 0.3) <= r; });
  std::map<int, int> per_shape;  // level mod 3 -> tets checked
  int wrong = 0;
  for_each_bmt_tet(grid, -1, [&](const BmtTet& t, bool) {
    std::vector<Vec3> x;
    for (const LatticePoint& p : t.v) x.push_back(grid.position(p));
    // kTetEdges lists (0, 1), (0, 2), (0, 3) first: the refinement edge x0-x(tag) is entry tag - 1.
    if (dmesh_detail::longest_edge(x, Tet{0, 1, 2, 3}) != t.tag() - 1) ++wrong;
    ++per_shape[t.level % 3];
  });
  EXPECT_EQ(wrong, 0);
  for (int shape = 0; shape < 3; ++shape) EXPECT_GT(per_shape[shape], 100) << shape;
  // A tie is no refinement edge: the regular tetrahedron has none.
  const std::vector<Vec3> regular = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  EXPECT_EQ(dmesh_detail::longest_edge(regular, Tet{0, 1, 2, 3}), -1);
}

TEST(DMeshDiamonds, SpinesOfAKuhnGrid) {
  const TetMesh m = kuhn_grid();
  ASSERT_EQ(m.tets.size(), 27u * 6u);
  const int32_t o = vertex_at(m, {0, 0, 0}), x = vertex_at(m, {1, 0, 0}), xy = vertex_at(m, {1, 1, 0});
  const int32_t xyz = vertex_at(m, {1, 1, 1});
  std::vector<uint64_t> edges = {dmesh_detail::edge_key(o, xyz), dmesh_detail::edge_key(o, xy), dmesh_detail::edge_key(o, x)};
  std::sort(edges.begin(), edges.end());
  const std::vector<uint8_t> spine = dmesh_detail::diamond_spines(m.vertices, m.tets, edges);
  for (std::size_t k = 0; k < edges.size(); ++k) {
    // Only the cube diagonal is the longest edge of its (six) tets.
    EXPECT_EQ(spine[k], edges[k] == dmesh_detail::edge_key(o, xyz) ? 1 : 0) << k;
  }
}

TEST(DMeshDiamonds, DoublyMarkedCubeDiagonalIsBisected) {
  const TetMesh m = kuhn_grid();
  const DMesh d = build_dmesh(m, two_marked({0, 0, 0}, 1.0, {1, 1, 1}, 0.5));
  const auto& first = d.stats.evaluations.front();
  EXPECT_EQ(first.internal_marked_edges, 1);
  EXPECT_EQ(first.tets, 162);
  EXPECT_EQ(d.stats.passes, 1);
  EXPECT_EQ(d.stats.edges_bisected, 1);
  EXPECT_EQ(d.stats.internal_edges_bisected, 1);
  EXPECT_EQ(d.stats.vertices_enveloped_later, 0);
  // The six tets of the middle cube became twelve of level 1 around its centre, which is in E.
  ASSERT_EQ(d.mesh.tets.size(), 162u + 6u);
  const int32_t centre = vertex_at(d.mesh, {0.5, 0.5, 0.5});
  ASSERT_GE(centre, 0);
  EXPECT_EQ(d.source_vertex[static_cast<std::size_t>(centre)], -1);
  EXPECT_EQ(d.enveloped[static_cast<std::size_t>(centre)], 1);
  int level_one = 0;
  for (const int32_t level : d.mesh.int_cell_data[0].second) level_one += level == 1 ? 1 : 0;
  EXPECT_EQ(level_one, 12);
  const auto [lo, hi] = dmesh_test::dihedral_range(d.mesh);
  EXPECT_NEAR(lo, 45.0, 1e-9);  // the level-1 shape: still a BMT tet
  EXPECT_NEAR(hi, 120.0, 1e-9);
  dmesh_test::expect_valid_dmesh(d, false);
}

TEST(DMeshDiamonds, DoublyMarkedFaceDiagonalIsNotBisected) {
  const TetMesh m = kuhn_grid();
  // The diagonal (0,0,0)-(1,1,0) of the face between the middle cube and the one below: an edge
  // of four tets, none of which has it as refinement edge. Its end with the smaller phi joins E.
  const DMesh d = build_dmesh(m, two_marked({0, 0, 0}, 0.5, {1, 1, 0}, 1.0));
  const auto& first = d.stats.evaluations.front();
  EXPECT_EQ(first.internal_marked_edges, 1);
  EXPECT_EQ(d.stats.edges_bisected, 0);
  EXPECT_EQ(d.stats.internal_edges_bisected, 0);
  EXPECT_EQ(d.stats.passes, 1);
  EXPECT_EQ(d.stats.vertices_enveloped_later, 1);
  ASSERT_EQ(d.mesh.tets.size(), 162u);
  ASSERT_EQ(d.mesh.vertices.size(), m.vertices.size());
  EXPECT_EQ(d.enveloped[static_cast<std::size_t>(vertex_at(d.mesh, {0, 0, 0}))], 1);
  EXPECT_EQ(d.marked[static_cast<std::size_t>(vertex_at(d.mesh, {1, 1, 0}))], 1);
  const auto [lo, hi] = dmesh_test::dihedral_range(d.mesh);
  EXPECT_NEAR(lo, 45.0, 1e-9);  // the Kuhn tets untouched (a midpoint split would go to 35.3)
  EXPECT_NEAR(hi, 90.0, 1e-9);
  dmesh_test::expect_valid_dmesh(d, false);
}

}  // namespace
}  // namespace tetpress
