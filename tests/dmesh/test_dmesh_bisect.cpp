// Edge bisection of the working mesh, hand-checked: the pieces of each cut tet take its place in
// order, the other tets move up, levels count the cuts, and the vertex arrays grow exactly.
#include <gtest/gtest.h>

#include "dmesh/dmesh_internal.hpp"

namespace tetpress {
namespace {

// Three tets: 0 and 2 share edge 0-1, 1 is apart (vertices 4..7). Levels 5, 6, 7; regions 1, 2, 3.
dmesh_detail::WorkMesh three_tets() {
  dmesh_detail::WorkMesh m;
  m.positions = {{0, 0, 0},  {2, 0, 0},  {0, 2, 0},  {0, 0, 2}, {10, 0, 0},
                 {11, 0, 0}, {10, 1, 0}, {10, 0, 1}, {0, -2, 0}};
  m.phi = {-1, -1, -1, -1, -1, -1, -1, -1, -1};
  m.forced.assign(9, 0);
  m.grid_boundary = {1, 1, 0, 0, 0, 0, 0, 0, 0};
  m.landing = m.positions;
  m.tets = {{0, 1, 2, 3}, {4, 5, 6, 7}, {1, 0, 8, 3}};
  m.region = {1, 2, 3};
  m.cell_data = {{5, 6, 7}, {40, 41, 42}};
  m.level_slot = 0;
  m.input_vertices = 9;
  m.positions.shrink_to_fit();
  m.landing.shrink_to_fit();
  return m;
}

double signed_volume(const dmesh_detail::WorkMesh& m, const Tet& t) {
  const Vec3 a = m.positions[static_cast<std::size_t>(t[0])];
  return dot(cross(m.positions[static_cast<std::size_t>(t[1])] - a,
                   m.positions[static_cast<std::size_t>(t[2])] - a),
             m.positions[static_cast<std::size_t>(t[3])] - a) /
         6.0;
}

TEST(DMeshBisect, PiecesTakeTheCutTetsPlaceInOrder) {
  dmesh_detail::WorkMesh m = three_tets();
  const std::vector<double> before = {signed_volume(m, m.tets[0]), signed_volume(m, m.tets[2])};
  dmesh_detail::bisect_edges(m, {dmesh_detail::edge_key(0, 1)}, {1}, [](const Vec3& p) { return p.x - 5.0; });

  // The midpoint of 0-1 is vertex 9: at (1, 0, 0), phi from the callable, forced, on the grid
  // boundary (both ends are).
  ASSERT_EQ(m.positions.size(), 10u);
  EXPECT_EQ(m.positions[9], (Vec3{1, 0, 0}));
  EXPECT_EQ(m.phi[9], -4.0);
  EXPECT_EQ(m.forced[9], 1);
  EXPECT_EQ(m.grid_boundary[9], 1);
  EXPECT_EQ(m.landing.size(), 10u);
  // Exactly as long as needed: a plain resize would double the capacity of these long arrays.
  EXPECT_EQ(m.positions.capacity(), m.positions.size());
  EXPECT_EQ(m.landing.capacity(), m.landing.size());

  // Around a-b (a < b) a piece becomes the piece with b replaced by m, then the one with a
  // replaced by m, in the cut tet's place: (0, 1, 2, 3) -> (0, 9, 2, 3), (9, 1, 2, 3);
  // (1, 0, 8, 3) -> (9, 0, 8, 3), (1, 9, 8, 3).
  const std::vector<Tet> tets = {{0, 9, 2, 3}, {9, 1, 2, 3}, {4, 5, 6, 7}, {9, 0, 8, 3}, {1, 9, 8, 3}};
  EXPECT_EQ(m.tets, tets);
  EXPECT_EQ(m.region, (std::vector<int32_t>{1, 1, 2, 3, 3}));
  EXPECT_EQ(m.cell_data[0], (std::vector<int32_t>{6, 6, 6, 8, 8}));  // levels: one cut more
  EXPECT_EQ(m.cell_data[1], (std::vector<int32_t>{40, 40, 41, 42, 42}));
  // Orientation kept, volume halved.
  for (const std::size_t t : {0u, 1u}) EXPECT_DOUBLE_EQ(signed_volume(m, m.tets[t]), before[0] / 2) << t;
  for (const std::size_t t : {3u, 4u}) EXPECT_DOUBLE_EQ(signed_volume(m, m.tets[t]), before[1] / 2) << t;
}

TEST(DMeshBisect, TwoEdgesOfOneTetCutItInFour) {
  dmesh_detail::WorkMesh m = three_tets();
  // Edges 0-1 (rank 0, midpoint 9) and 2-3 (rank 1, midpoint 10): tet 0 has both, tet 2 one.
  // Tet 0: by 0-1 into (0, 9, 2, 3), (9, 1, 2, 3); each by 2-3 in turn, its second piece
  // appended: (0, 9, 2, 10), (9, 1, 2, 10), (0, 9, 10, 3), (9, 1, 10, 3).
  dmesh_detail::bisect_edges(m, {dmesh_detail::edge_key(0, 1), dmesh_detail::edge_key(2, 3)}, {0, 0},
                             [](const Vec3&) { return -1.0; });
  const std::vector<Tet> tets = {{0, 9, 2, 10}, {9, 1, 2, 10}, {0, 9, 10, 3}, {9, 1, 10, 3},
                                 {4, 5, 6, 7},  {9, 0, 8, 3},  {1, 9, 8, 3}};
  EXPECT_EQ(m.tets, tets);
  EXPECT_EQ(m.cell_data[0], (std::vector<int32_t>{7, 7, 7, 7, 6, 8, 8}));
  EXPECT_EQ(m.region, (std::vector<int32_t>{1, 1, 1, 1, 2, 3, 3}));
  EXPECT_EQ(m.grid_boundary[10], 0);
  EXPECT_EQ(m.forced[9], 0);
}

}  // namespace
}  // namespace tetpress
