// Tests of edge contraction: an interior vertex into a hull neighbour, a hull vertex along its
// hull plane, the refusals (roles, labels, an edge leaving the surface, nothing left), and every
// accepted contraction of a jittered box giving a valid mesh (the link check).
#include <gtest/gtest.h>

#include <set>

#include "improve/contraction.hpp"
#include "improve/tet_quality.hpp"
#include "improve_support.hpp"

namespace tetpress::improve_detail {
namespace {

using improve_test::at;
using improve_test::hull_faces;
using improve_test::kuhn_box;
using improve_test::labelled_faces;
using improve_test::total_volume;

// Orients every tet positively.
void orient(TetMesh& mesh) {
  for (Tet& t : mesh.tets)
    if (signed_volume6(mesh.vertices[at(t[0])], mesh.vertices[at(t[1])], mesh.vertices[at(t[2])], mesh.vertices[at(t[3])]) < 0)
      std::swap(t[2], t[3]);
}

// Applies a plan to a copy of the mesh; the vanished vertex stays in mesh.vertices.
TetMesh contract(const TetMesh& mesh, TetTopology& topology, const ContractionPlan& plan) {
  TetMesh out = mesh;
  topology.replace(plan.removed, plan.added, plan.labels, plan.new_hull, plan.gone);
  topology.check();
  EXPECT_EQ(topology.tet_of(plan.gone), kNoTet);
  topology.write_to(out);
  return out;
}

// Every tet positive, no duplicate tet, no face in three tets, every vertex but `gone` used.
void expect_valid_without(const TetMesh& mesh, int32_t gone) {
  std::vector<uint8_t> used(mesh.vertices.size(), 0);
  std::set<std::array<int32_t, 4>> sets;
  for (const Tet& t : mesh.tets) {
    EXPECT_GT(signed_volume6(mesh.vertices[at(t[0])], mesh.vertices[at(t[1])], mesh.vertices[at(t[2])], mesh.vertices[at(t[3])]), 0.0);
    std::array<int32_t, 4> s = t;
    std::sort(s.begin(), s.end());
    EXPECT_TRUE(sets.insert(s).second) << "duplicate tet";
    for (const int32_t v : t) used[at(v)] = 1;
  }
  for (const auto& [face, labels] : labelled_faces(mesh)) EXPECT_LE(labels.size(), 2u);
  for (std::size_t v = 0; v < used.size(); ++v) EXPECT_EQ(used[v], static_cast<int32_t>(v) == gone ? 0 : 1) << "vertex " << v;
}

// An octahedron split at its centre (vertex 0) into 8 tets; vertices 1..6 at +-x, +-y, +-z.
TetMesh split_octahedron() {
  TetMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const int32_t x : {1, 2})
    for (const int32_t y : {3, 4})
      for (const int32_t z : {5, 6}) mesh.tets.push_back({0, x, y, z});
  mesh.tet_region.assign(mesh.tets.size(), 1);
  orient(mesh);
  return mesh;
}

// A square pyramid on the hull plane z = 0 with a vertex (0) at the centre of its base:
// base ring 1..4, apex 5.
TetMesh pyramid_with_base_centre() {
  TetMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}, {0, 0, 1}};
  for (int32_t i = 0; i < 4; ++i) mesh.tets.push_back({0, 1 + i, 1 + (i + 1) % 4, 5});
  mesh.tet_region.assign(mesh.tets.size(), 1);
  orient(mesh);
  return mesh;
}

const ConstraintFn kPlaneZ0 = [](int32_t, const Vec3& p) { return ConstraintPoint{{p.x, p.y, 0.0}, {0, 0, 1}}; };
// A target that every point lies on.
const ConstraintFn kAnywhere = [](int32_t, const Vec3& p) { return ConstraintPoint{p, {0, 0, 1}}; };

// Whether gone merges into kept on `mesh` (oriented) with every vertex on a surface that
// holds any point (kAnywhere) and none pending.
bool contracts_on_any_surface(const TetMesh& mesh, int32_t gone, int32_t kept) {
  const TetTopology topology(mesh);
  const std::vector<VertexRole> roles(mesh.vertices.size(), VertexRole::surface);
  const std::vector<uint8_t> pending(mesh.vertices.size(), 0);
  ContractionPlan plan;
  return plan_edge_contraction(topology, mesh.vertices, roles, pending, kAnywhere, gone, kept, plan);
}

TEST(EdgeContraction, InteriorVertexIntoAHullNeighbour) {
  const TetMesh mesh = split_octahedron();
  TetTopology topology(mesh);
  std::vector<VertexRole> roles(mesh.vertices.size(), VertexRole::fixed);
  roles[0] = VertexRole::free;
  const std::vector<uint8_t> pending(mesh.vertices.size(), 0);
  ContractionPlan plan;
  ASSERT_TRUE(plan_edge_contraction(topology, mesh.vertices, roles, pending, {}, 0, 1, plan));
  EXPECT_EQ(plan.removed.size(), 8u);
  EXPECT_EQ(plan.added.size(), 4u);  // the four tets away from +x, now around the edge +x -x
  EXPECT_TRUE(plan.new_hull.empty());
  EXPECT_TRUE(plan.old_hull.empty());
  const TetMesh out = contract(mesh, topology, plan);
  expect_valid_without(out, 0);
  EXPECT_EQ(out.tets.size(), 4u);
  EXPECT_NEAR(total_volume(out), total_volume(mesh), 1e-12);
  EXPECT_EQ(hull_faces(out), hull_faces(mesh));
  EXPECT_NE(topology.tet_with_edge(1, 2), kNoTet);
}

TEST(EdgeContraction, HullVertexAlongItsPlane) {
  const TetMesh mesh = pyramid_with_base_centre();
  TetTopology topology(mesh);
  std::vector<VertexRole> roles(mesh.vertices.size(), VertexRole::surface);
  roles[5] = VertexRole::fixed;
  const std::vector<uint8_t> pending(mesh.vertices.size(), 0);
  ContractionPlan plan;
  ASSERT_TRUE(plan_edge_contraction(topology, mesh.vertices, roles, pending, kPlaneZ0, 0, 1, plan));
  EXPECT_EQ(plan.added.size(), 2u);
  EXPECT_EQ(plan.old_hull.size(), 4u);  // the four base triangles
  EXPECT_EQ(plan.new_hull.size(), 2u);  // the two away from vertex 1, now fanned from it
  const TetMesh out = contract(mesh, topology, plan);
  expect_valid_without(out, 0);
  EXPECT_NEAR(total_volume(out), total_volume(mesh), 1e-12);
  const auto hull = hull_faces(out);
  EXPECT_EQ(hull.size(), 6u);  // 4 sides, the base in 2
  EXPECT_EQ(hull.count({1, 2, 3}), 1u);
  EXPECT_EQ(hull.count({1, 3, 4}), 1u);
  for (const auto& [face, label] : hull) {
    if (std::find(face.begin(), face.end(), 5) != face.end()) continue;
    for (const int32_t v : face) EXPECT_EQ(out.vertices[at(v)].z, 0.0);  // the base stays in its plane
  }
}

TEST(EdgeContraction, PendingKeptEndMustLandOnTheSurface) {
  const TetMesh mesh = pyramid_with_base_centre();
  const TetTopology topology(mesh);
  std::vector<VertexRole> roles(mesh.vertices.size(), VertexRole::surface);
  roles[5] = VertexRole::fixed;
  std::vector<uint8_t> pending(mesh.vertices.size(), 0);
  pending[1] = 1;
  ContractionPlan plan;
  // Vertex 1's own target is the plane too: accepted.
  EXPECT_TRUE(plan_edge_contraction(topology, mesh.vertices, roles, pending, kPlaneZ0, 0, 1, plan));
  // Vertex 1 heads for z = 0.5: where it goes is off vertex 0's plane.
  const ConstraintFn two = [](int32_t v, const Vec3& p) {
    return ConstraintPoint{{p.x, p.y, v == 1 ? 0.5 : 0.0}, {0, 0, 1}};
  };
  EXPECT_FALSE(plan_edge_contraction(topology, mesh.vertices, roles, pending, two, 0, 1, plan));
}

TEST(EdgeContraction, Refusals) {
  const TetMesh mesh = pyramid_with_base_centre();
  const TetTopology topology(mesh);
  std::vector<VertexRole> roles(mesh.vertices.size(), VertexRole::surface);
  roles[5] = VertexRole::fixed;
  const std::vector<uint8_t> pending(mesh.vertices.size(), 0);
  ContractionPlan plan;
  // Not an edge; a fixed vertex never goes; no target for a surface vertex.
  EXPECT_FALSE(plan_edge_contraction(topology, mesh.vertices, roles, pending, kPlaneZ0, 1, 3, plan));
  EXPECT_FALSE(plan_edge_contraction(topology, mesh.vertices, roles, pending, kPlaneZ0, 5, 0, plan));
  EXPECT_FALSE(plan_edge_contraction(topology, mesh.vertices, roles, pending, {}, 0, 1, plan));
  // The edge to the apex leaves the hull plane (its ring is closed), whatever the apex's role.
  roles[5] = VertexRole::surface;
  EXPECT_FALSE(plan_edge_contraction(topology, mesh.vertices, roles, pending, kPlaneZ0, 0, 5, plan));
  // A curve vertex goes only into a curve or fixed vertex; a surface vertex not into a free one.
  roles[5] = VertexRole::fixed;
  roles[0] = VertexRole::curve;
  EXPECT_FALSE(plan_edge_contraction(topology, mesh.vertices, roles, pending, kPlaneZ0, 0, 1, plan));
  roles[1] = VertexRole::curve;
  EXPECT_TRUE(plan_edge_contraction(topology, mesh.vertices, roles, pending, kPlaneZ0, 0, 1, plan));
  roles[0] = VertexRole::surface;
  roles[1] = VertexRole::free;
  EXPECT_FALSE(plan_edge_contraction(topology, mesh.vertices, roles, pending, kPlaneZ0, 0, 1, plan));
  // A vertex on the hull never goes into an interior one.
  const TetMesh octahedron = split_octahedron();
  const TetTopology inside(octahedron);
  const std::vector<VertexRole> octahedron_roles(octahedron.vertices.size(), VertexRole::surface);
  const std::vector<uint8_t> none(octahedron.vertices.size(), 0);
  const ConstraintFn identity = [](int32_t, const Vec3& p) { return ConstraintPoint{p, {0, 0, 1}}; };
  EXPECT_FALSE(plan_edge_contraction(inside, octahedron.vertices, octahedron_roles, none, identity, 1, 0, plan));
}

TEST(EdgeContraction, LabelsOfTheGoneEndMustSurroundTheKeptEnd) {
  // The octahedron with its x > 0 half labelled 2: the centre touches labels 1 and 2, the
  // vertex -x only label 1.
  TetMesh mesh = split_octahedron();
  for (std::size_t t = 0; t < mesh.tets.size(); ++t)
    mesh.tet_region[t] = std::find(mesh.tets[t].begin(), mesh.tets[t].end(), 1) != mesh.tets[t].end() ? 2 : 1;
  const TetTopology topology(mesh);
  std::vector<VertexRole> roles(mesh.vertices.size(), VertexRole::fixed);
  roles[0] = VertexRole::surface;
  const std::vector<uint8_t> pending(mesh.vertices.size(), 0);
  const ConstraintFn plane_x0 = [](int32_t, const Vec3& p) { return ConstraintPoint{{0.0, p.y, p.z}, {1, 0, 0}}; };
  ContractionPlan plan;
  EXPECT_FALSE(plan_edge_contraction(topology, mesh.vertices, roles, pending, plane_x0, 0, 2, plan));  // -x: label 1 only
  EXPECT_FALSE(plan_edge_contraction(topology, mesh.vertices, roles, pending, plane_x0, 0, 1, plan));  // +x: label 2 only
  // +y lies on the interface x = 0 and touches both labels: the interface goes through it.
  ASSERT_TRUE(plan_edge_contraction(topology, mesh.vertices, roles, pending, plane_x0, 0, 3, plan));
  TetTopology applied(mesh);
  const TetMesh out = contract(mesh, applied, plan);
  expect_valid_without(out, 0);
  double label2 = 0.0;
  for (std::size_t t = 0; t < out.tets.size(); ++t)
    if (out.tet_region[t] == 2) {
      const Tet& k = out.tets[t];
      label2 += signed_volume6(out.vertices[at(k[0])], out.vertices[at(k[1])], out.vertices[at(k[2])], out.vertices[at(k[3])]) / 6.0;
    }
  EXPECT_NEAR(label2, 2.0 / 3.0, 1e-12);  // the half octahedron x > 0 keeps its volume
}

TEST(EdgeContraction, NothingLeftIsRefused) {
  // Three tets around the edge 0-1: every tet has both ends.
  TetMesh mesh = improve_test::edge_star(improve_test::regular_ring(3, 1.0));
  orient(mesh);
  const TetTopology topology(mesh);
  const std::vector<VertexRole> roles(mesh.vertices.size(), VertexRole::free);
  const std::vector<uint8_t> pending(mesh.vertices.size(), 0);
  ContractionPlan plan;
  EXPECT_FALSE(plan_edge_contraction(topology, mesh.vertices, roles, pending, {}, 0, 1, plan));
}

TEST(EdgeContraction, AnInnerFaceIsNeverExposedAsHull) {
  // Tet (0, 1, 2, 3) stands on the hull face (0, 2, 3); tet (1, 2, 3, 4) lies beyond its face
  // (1, 2, 3). Merging 0 into 1 would leave (1, 2, 3) covered by one tet: a new hull face.
  // The link of 1 afterwards, (2, 3, 4), is a disk, so only this rule refuses it (replace()
  // would find the cavity face (1, 2, 3) uncovered: cow --tolerance 0.5% met it).
  TetMesh mesh;
  mesh.vertices = {{0, 0, 0}, {0.3, 0.3, 0.5}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0.6}};
  mesh.tets = {{0, 1, 2, 3}, {1, 2, 3, 4}};
  mesh.tet_region.assign(mesh.tets.size(), 1);
  orient(mesh);
  EXPECT_FALSE(contracts_on_any_surface(mesh, 0, 1));
}

TEST(EdgeContraction, AVertexOfTheEdgeTetsOnlyIsNeverLost) {
  // The pyramid over its base centre 0, with an ear below the base: tet (0, 1, 2, 5') holds
  // vertex 5' = 6 and nothing else does. Merging 0 into 1 collapses that tet, and vertex 6 would
  // be in no tet (replace() found that as an internal failure: saltdome -l 13 with BCC diamonds).
  TetMesh mesh = pyramid_with_base_centre();
  mesh.vertices.push_back({0.3, 0.3, -0.5});
  mesh.tets.push_back({0, 1, 2, 6});
  mesh.tet_region.push_back(1);
  orient(mesh);
  const TetTopology topology(mesh);
  std::vector<VertexRole> roles(mesh.vertices.size(), VertexRole::surface);
  roles[5] = VertexRole::fixed;
  const std::vector<uint8_t> pending(mesh.vertices.size(), 0);
  ContractionPlan plan;
  EXPECT_FALSE(plan_edge_contraction(topology, mesh.vertices, roles, pending, kAnywhere, 0, 1, plan));
  // Without the ear the same contraction is fine.
  const TetMesh plain = pyramid_with_base_centre();
  const TetTopology plain_topology(plain);
  std::vector<VertexRole> plain_roles(plain.vertices.size(), VertexRole::surface);
  plain_roles[5] = VertexRole::fixed;
  EXPECT_TRUE(plan_edge_contraction(plain_topology, plain.vertices, plain_roles, std::vector<uint8_t>(plain.vertices.size(), 0),
                                    kAnywhere, 0, 1, plan));
}

TEST(EdgeContraction, TwoHullFacesAreNeverGluedTogether) {
  // Around the edge 2-3 the tets V = (0, 4, 2, 3), X = (4, 5, 2, 3) and U = (1, 2, 3, 5) leave
  // the hull faces (0, 2, 3) and (1, 2, 3) facing each other; E = (0, 1, 4, 2) holds the edge
  // 0-1 and Y = (1, 2, 4, 5) joins the star of 1 round to U. Merging 0 into 1 turns V into
  // (1, 4, 2, 3), whose face (1, 2, 3) is U's: two tets on one face, both seeing the hull
  // there, a crack the topology cannot hold (a later edit found a cavity face uncovered: cow
  // -e 1% with a slightly different compression). The link of 1 afterwards, (2, 4, 5),
  // (2, 3, 5) and (4, 2, 3), is a disk, so only this rule refuses it.
  TetMesh mesh;
  mesh.vertices = {{1, 0.1, 0.5}, {1, -0.1, 0.5}, {0, 0, 0}, {0, 0, 1}, {0.5, 1, 0.5}, {0.5, -1, 0.5}};
  mesh.tets = {{0, 1, 4, 2}, {0, 4, 2, 3}, {4, 5, 2, 3}, {1, 2, 4, 5}, {1, 2, 3, 5}};
  mesh.tet_region.assign(mesh.tets.size(), 1);
  orient(mesh);
  EXPECT_FALSE(contracts_on_any_surface(mesh, 0, 1));
  // Without U the same contraction is fine: (1, 2, 3) becomes a hull face of one tet.
  TetMesh without_u = mesh;
  without_u.tets.pop_back();
  without_u.tet_region.pop_back();
  TetTopology without_u_topology(without_u);
  const std::vector<VertexRole> roles(without_u.vertices.size(), VertexRole::surface);
  const std::vector<uint8_t> pending(without_u.vertices.size(), 0);
  ContractionPlan plan;
  ASSERT_TRUE(plan_edge_contraction(without_u_topology, without_u.vertices, roles, pending, kAnywhere, 0, 1, plan));
  const TetMesh out = contract(without_u, without_u_topology, plan);
  expect_valid_without(out, 0);
  EXPECT_EQ(out.tets.size(), 3u);
  EXPECT_EQ(hull_faces(out).count({1, 2, 3}), 1u);
}

TEST(EdgeContraction, LinkIsASphereOrADisk) {
  using Faces = std::vector<std::array<int32_t, 3>>;
  const Faces tetrahedron{{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  EXPECT_TRUE(sphere_or_disk(tetrahedron));
  EXPECT_TRUE(sphere_or_disk({{0, 1, 2}, {0, 2, 3}, {0, 3, 4}}));  // a fan
  EXPECT_FALSE(sphere_or_disk({}));
  // Two tetrahedra's boundaries sharing a vertex (a pinch), or apart.
  Faces pinched = tetrahedron;
  for (const auto& f : tetrahedron) pinched.push_back({f[0] == 0 ? 0 : f[0] + 3, f[1] + 3, f[2] + 3});
  EXPECT_FALSE(sphere_or_disk(pinched));
  Faces apart = tetrahedron;
  for (const auto& f : tetrahedron) apart.push_back({f[0] + 4, f[1] + 4, f[2] + 4});
  EXPECT_FALSE(sphere_or_disk(apart));
  // Two fans sharing their centre (a disk pinched at a vertex), an edge on three triangles, an
  // annulus (a strip closed round).
  EXPECT_FALSE(sphere_or_disk({{0, 1, 2}, {0, 2, 3}, {0, 4, 5}, {0, 5, 6}}));
  EXPECT_FALSE(sphere_or_disk({{0, 1, 2}, {0, 2, 3}, {0, 3, 1}, {0, 4, 5}, {0, 5, 6}, {0, 6, 4}}));  // two closed fans
  EXPECT_FALSE(sphere_or_disk({{0, 1, 2}, {0, 1, 3}, {0, 1, 4}}));
  EXPECT_FALSE(sphere_or_disk({{0, 1, 3}, {1, 4, 3}, {1, 2, 4}, {2, 5, 4}, {2, 0, 5}, {0, 3, 5}}));
}

TEST(EdgeContraction, EveryAcceptedContractionOfAJitteredBoxIsAValidMesh) {
  // Interior vertices free, hull vertices fixed: each accepted plan must give a mesh with
  // positive tets, conforming faces, the same hull and the same volume.
  const TetMesh mesh = kuhn_box(4, 4, 3, 0.45, 7);
  const TetTopology topology(mesh);
  const auto hull = hull_faces(mesh);
  std::vector<uint8_t> on_hull(mesh.vertices.size(), 0);
  for (const auto& [face, label] : hull)
    for (const int32_t v : face) on_hull[at(v)] = 1;
  std::vector<VertexRole> roles(mesh.vertices.size(), VertexRole::free);
  for (std::size_t v = 0; v < roles.size(); ++v)
    if (on_hull[v] != 0) roles[v] = VertexRole::fixed;
  const std::vector<uint8_t> pending(mesh.vertices.size(), 0);
  std::set<std::pair<int32_t, int32_t>> edges;
  for (const Tet& t : mesh.tets)
    for (const auto& w : kEdgeWings) {
      const int32_t a = t[at(w[0])], b = t[at(w[1])];
      edges.insert({a, b});
      edges.insert({b, a});
    }
  int accepted = 0, refused = 0;
  ContractionPlan plan;
  for (const auto& [gone, kept] : edges) {
    if (!plan_edge_contraction(topology, mesh.vertices, roles, pending, {}, gone, kept, plan)) {
      ++refused;
      continue;
    }
    ++accepted;
    TetTopology copy(mesh);
    const TetMesh out = contract(mesh, copy, plan);
    expect_valid_without(out, gone);
    EXPECT_EQ(hull_faces(out), hull);
    EXPECT_NEAR(total_volume(out), total_volume(mesh), 1e-9);
  }
  EXPECT_GT(accepted, 50);
  EXPECT_GT(refused, 50);  // hull ends, and stars the kept end does not see
}

}  // namespace
}  // namespace tetpress::improve_detail
