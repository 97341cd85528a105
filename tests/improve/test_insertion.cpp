// Tests of edge splits: interior edges (midpoint, free), hull edges (on the target, hull faces
// halved), interface edges (labels kept on both sides), and the refusals.
#include <gtest/gtest.h>

#include "improve/insertion.hpp"
#include "improve_support.hpp"

namespace tetpress::improve_detail {
namespace {

using improve_test::at;
using improve_test::edge_star;
using improve_test::expect_valid;
using improve_test::hull_faces;
using improve_test::interface_faces;
using improve_test::regular_ring;
using improve_test::total_volume;

// Applies a split plan to a copy of the mesh (the new vertex appended).
TetMesh split(const TetMesh& mesh, TetTopology& topology, const SplitPlan& plan) {
  TetMesh out = mesh;
  EXPECT_EQ(topology.add_vertex(), static_cast<int32_t>(mesh.vertices.size()));
  out.vertices.push_back(plan.point);
  topology.replace(plan.removed, plan.added, plan.labels, plan.new_hull);
  topology.check();
  topology.write_to(out);
  return out;
}

const ConstraintFn kPlaneZ0 = [](int32_t, const Vec3& p) { return ConstraintPoint{{p.x, p.y, 0.0}, {0, 0, 1}}; };

TEST(EdgeSplit, InteriorEdgeAtItsMidpoint) {
  const TetMesh mesh = edge_star(regular_ring(5, 1.0));
  TetTopology topology(mesh);
  const std::vector<VertexRole> roles(mesh.vertices.size(), VertexRole::free);
  const std::vector<uint8_t> pending(mesh.vertices.size(), 0);
  EdgeRing ring;
  SplitPlan plan;
  const auto m = static_cast<int32_t>(mesh.vertices.size());
  ASSERT_TRUE(plan_edge_split(topology, mesh.vertices, roles, pending, {}, 0, 1, 2, m, ring, plan));
  EXPECT_EQ(plan.role, VertexRole::free);
  EXPECT_EQ(plan.parent, -1);
  EXPECT_EQ(plan.point, (Vec3{0, 0, 0}));
  EXPECT_EQ(plan.removed.size(), 5u);
  EXPECT_EQ(plan.added.size(), 10u);
  EXPECT_TRUE(plan.new_hull.empty());
  const TetMesh out = split(mesh, topology, plan);
  expect_valid(out);
  EXPECT_EQ(out.tets.size(), 10u);
  EXPECT_NEAR(total_volume(out), total_volume(mesh), 1e-12);
  EXPECT_EQ(hull_faces(out).size(), hull_faces(mesh).size());
  EXPECT_EQ(topology.tet_with_edge(0, 1), kNoTet);
  EXPECT_NE(topology.tet_with_edge(0, m), kNoTet);
}

TEST(EdgeSplit, HullEdgeOnItsSurface) {
  // Two tets on the hull plane z = 0 around the hull edge 0-1 (the plane is their target).
  TetMesh mesh;
  mesh.vertices = {{-1, 0, 0}, {1, 0, 0}, {0, -0.8, 0}, {0, 0.8, 0}, {0, 0, 1.0}};
  mesh.tets = {{0, 1, 4, 2}, {0, 1, 3, 4}};
  for (Tet& t : mesh.tets)
    if (signed_volume6(mesh.vertices[at(t[0])], mesh.vertices[at(t[1])], mesh.vertices[at(t[2])], mesh.vertices[at(t[3])]) < 0)
      std::swap(t[2], t[3]);
  mesh.tet_region = {1, 1};
  TetTopology topology(mesh);
  std::vector<VertexRole> roles(mesh.vertices.size(), VertexRole::surface);
  roles[4] = VertexRole::free;
  const std::vector<uint8_t> pending(mesh.vertices.size(), 0);
  EdgeRing ring;
  SplitPlan plan;
  ASSERT_TRUE(plan_edge_split(topology, mesh.vertices, roles, pending, kPlaneZ0, 0, 1, 0, 5, ring, plan));
  EXPECT_EQ(plan.role, VertexRole::surface);
  EXPECT_EQ(plan.point.z, 0.0);
  EXPECT_EQ(plan.new_hull.size(), 4u);
  const TetMesh out = split(mesh, topology, plan);
  expect_valid(out);
  EXPECT_NEAR(total_volume(out), total_volume(mesh), 1e-12);
  const auto hull = hull_faces(out);
  EXPECT_EQ(hull.size(), hull_faces(mesh).size() + 2);  // the two hull faces at the edge halved
  EXPECT_EQ(hull.count({0, 2, 5}), 1u);
  EXPECT_EQ(hull.count({1, 3, 5}), 1u);
  EXPECT_EQ(hull.count({0, 1, 2}), 0u);
}

TEST(EdgeSplit, InterfaceEdgeKeepsBothLabels) {
  // An edge on the plane y = 0 between labels 1 (y > 0) and 2 (y < 0).
  std::vector<Vec3> ring = regular_ring(4, 1.0);  // (1,0,0) (0,1,0) (-1,0,0) (0,-1,0)
  TetMesh mesh;
  mesh.vertices = {{0, 0, -1}, {0, 0, 1}};
  mesh.vertices.insert(mesh.vertices.end(), ring.begin(), ring.end());
  mesh.vertices[0] = {0.0, 0.0, -1.0};
  // Edge 0-1 runs along z: put it in the plane x = 0 ... the ring's (1,0,0) and (-1,0,0)
  // lie on y = 0, so faces (0, 1, 2) and (0, 1, 4) are the interface.
  for (int32_t i = 0; i < 4; ++i) mesh.tets.push_back({0, 1, 2 + i, 2 + (i + 1) % 4});
  mesh.tet_region = {1, 1, 2, 2};
  const ConstraintFn plane_y0 = [](int32_t, const Vec3& p) { return ConstraintPoint{{p.x, 0.0, p.z}, {0, 1, 0}}; };
  const auto interfaces = interface_faces(mesh);
  ASSERT_EQ(interfaces.size(), 2u);
  TetTopology topology(mesh);
  std::vector<VertexRole> roles(mesh.vertices.size(), VertexRole::free);
  roles[0] = roles[1] = VertexRole::surface;
  const std::vector<uint8_t> pending(mesh.vertices.size(), 0);
  EdgeRing r;
  SplitPlan plan;
  ASSERT_TRUE(plan_edge_split(topology, mesh.vertices, roles, pending, plane_y0, 0, 1, 0, 6, r, plan));
  EXPECT_EQ(plan.role, VertexRole::surface);
  EXPECT_TRUE(plan.new_hull.empty());
  const TetMesh out = split(mesh, topology, plan);
  expect_valid(out);
  EXPECT_EQ(interface_faces(out).size(), 4u);  // each interface face halved
  int label1 = 0, label2 = 0;
  for (const int32_t l : out.tet_region) (l == 1 ? label1 : label2)++;
  EXPECT_EQ(label1, 4);
  EXPECT_EQ(label2, 4);
}

TEST(EdgeSplit, Refusals) {
  TetMesh mesh;
  mesh.vertices = {{-1, 0, 0}, {1, 0, 0}, {0, -0.8, 0}, {0, 0.8, 0}, {0, 0, 1.0}};
  mesh.tets = {{0, 1, 4, 2}, {0, 1, 3, 4}};
  for (Tet& t : mesh.tets)
    if (signed_volume6(mesh.vertices[at(t[0])], mesh.vertices[at(t[1])], mesh.vertices[at(t[2])], mesh.vertices[at(t[3])]) < 0)
      std::swap(t[2], t[3]);
  mesh.tet_region = {1, 1};
  const TetTopology topology(mesh);
  std::vector<VertexRole> roles(mesh.vertices.size(), VertexRole::surface);
  std::vector<uint8_t> pending(mesh.vertices.size(), 0);
  EdgeRing ring;
  SplitPlan plan;
  // A hull edge with a free end, or a pending end, or no target.
  roles[1] = VertexRole::free;
  EXPECT_FALSE(plan_edge_split(topology, mesh.vertices, roles, pending, kPlaneZ0, 0, 1, 0, 5, ring, plan));
  roles[1] = VertexRole::surface;
  pending[0] = 1;
  EXPECT_FALSE(plan_edge_split(topology, mesh.vertices, roles, pending, kPlaneZ0, 0, 1, 0, 5, ring, plan));
  pending[0] = 0;
  EXPECT_FALSE(plan_edge_split(topology, mesh.vertices, roles, pending, {}, 0, 1, 0, 5, ring, plan));
  // Ends on different targets (the other end projects elsewhere).
  const ConstraintFn two = [](int32_t v, const Vec3& p) {
    return ConstraintPoint{{p.x, p.y, v == 0 ? 0.0 : 0.5}, {0, 0, 1}};
  };
  EXPECT_FALSE(plan_edge_split(topology, mesh.vertices, roles, pending, two, 0, 1, 0, 5, ring, plan));
  // A target that would put the new vertex beyond the apex: a half would be inverted.
  const ConstraintFn high = [](int32_t, const Vec3& p) { return ConstraintPoint{{p.x, p.y, 2.0}, {0, 0, 1}}; };
  EXPECT_FALSE(plan_edge_split(topology, mesh.vertices, roles, pending, high, 0, 1, 0, 5, ring, plan));
}

}  // namespace
}  // namespace tetpress::improve_detail
