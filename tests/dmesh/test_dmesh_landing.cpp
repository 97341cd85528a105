// Landing points (the nearest surface point from phi alone), collapsing edges (inadequate (d))
// and the settling of E, on hand-made tets over the plane z = 0 (phi = z).
#include <gtest/gtest.h>

#include <cmath>

#include "dmesh/dmesh_internal.hpp"
#include "dmesh/dmesh_support.hpp"
#include "tetpress/dmesh.hpp"

namespace tetpress {
namespace {

double plane_phi(const Vec3& p) { return p.z; }

void orient(TetMesh& m) {
  for (Tet& t : m.tets) {
    if (dmesh_test::tet_volume(m, t) < 0) std::swap(t[2], t[3]);
  }
}

int32_t source_index(const DMesh& d, int32_t input_vertex) {
  for (std::size_t v = 0; v < d.source_vertex.size(); ++v) {
    if (d.source_vertex[v] == input_vertex) return static_cast<int32_t>(v);
  }
  return -1;  // not in the d-mesh
}

TEST(DMeshLanding, LandingPointIsTheNearestSurfacePoint) {
  const Vec3 c{0.1, -0.2, 0.3};
  const double r = 0.7;
  const SignedDistanceFn sphere = [&](const Vec3& p) { return dmesh_test::sphere_phi(p, c, r); };
  for (const Vec3& p : {Vec3{1.2, 0.4, -0.3}, Vec3{0.2, -0.1, 0.5}, Vec3{-0.5, -0.2, 0.31}}) {
    const Vec3 landing = dmesh_detail::landing_point(p, sphere(p), sphere);
    const Vec3 nearest = c + (r / norm(p - c)) * (p - c);
    // Central differences: second order in the step |phi| / 64, against the curvature radius.
    EXPECT_LT(norm(landing - nearest), 1e-3 * std::abs(sphere(p)));
  }
  // On the surface: the point itself.
  const Vec3 on{c.x + r, c.y, c.z};
  EXPECT_EQ(dmesh_detail::landing_point(on, 0.0, sphere), on);
  // The plane: straight down or up.
  const Vec3 above = dmesh_detail::landing_point({0.3, 0.4, 0.25}, 0.25, plane_phi);
  EXPECT_NEAR(norm(above - Vec3{0.3, 0.4, 0.0}), 0.0, 1e-12);
}

// One tet (a, b, e, f): e and f enveloped, a just inside and b outside above it, so a-b stands
// across the plane and both its ends land on the same point.
TetMesh standing_edge(double a_z) {
  TetMesh m;
  m.vertices = {{0, 0, a_z}, {0, 0, 0.9}, {1, 0, -1}, {0, 1, -1}};
  m.tets = {{0, 1, 2, 3}};
  orient(m);
  return m;
}

TEST(DMeshLanding, StandingEdgeIsCollapsingAndItsInsideEndJoinsE) {
  const TetMesh m = standing_edge(-0.1);  // a fails the 25% rule (b at 0.9 > 3 * 0.1): marked
  const DMesh d = build_dmesh(m, plane_phi);
  const auto& first = d.stats.evaluations.front();
  EXPECT_EQ(first.marked, 2);
  EXPECT_EQ(first.collapsing_edges, 1);
  EXPECT_EQ(first.internal_marked_edges + first.nonmanifold_edges + first.nonmanifold_vertices, 0);
  EXPECT_EQ(d.stats.passes, 1);
  EXPECT_EQ(d.stats.vertices_enveloped_later, 1);
  EXPECT_EQ(d.enveloped[static_cast<std::size_t>(source_index(d, 0))], 1);  // a, the deeper end
  EXPECT_EQ(d.marked[static_cast<std::size_t>(source_index(d, 1))], 1);
  EXPECT_EQ(d.stats.evaluations.back().collapsing_edges, 0);
  // The check off: a stays marked.
  DMeshParams off;
  off.collapse_ratio = 0.0;
  const DMesh kept = build_dmesh(m, plane_phi, off);
  EXPECT_EQ(kept.stats.passes, 0);
  EXPECT_EQ(kept.marked[static_cast<std::size_t>(source_index(kept, 0))], 1);
}

TEST(DMeshLanding, CollapsingEdgesLeftAtThePassLimitAreAccepted) {
  // With no pass allowed the standing edge stays: the d-mesh is taken as it is (it has no
  // inadequacy of kind (a) to (c)), the edge counted, both ends marked. It used to throw.
  const TetMesh m = standing_edge(-0.1);
  DMeshParams none;
  none.max_passes = 0;
  const DMesh d = build_dmesh(m, plane_phi, none);
  EXPECT_EQ(d.stats.passes, 0);
  EXPECT_EQ(d.stats.collapsing_edges_left, 1);
  EXPECT_EQ(d.stats.tets, 1);
  EXPECT_EQ(d.marked[static_cast<std::size_t>(source_index(d, 0))], 1);
  EXPECT_EQ(d.marked[static_cast<std::size_t>(source_index(d, 1))], 1);
  // With the passes it is resolved and nothing is left.
  EXPECT_EQ(build_dmesh(m, plane_phi).stats.collapsing_edges_left, 0);
}

TEST(DMeshLanding, StandingEdgeWithNoEndInsideIsLeft) {
  // Both ends outside: forcing one into E would put E outside the model.
  const DMesh d = build_dmesh(standing_edge(0.05), plane_phi);
  EXPECT_EQ(d.stats.evaluations.front().collapsing_edges, 0);
  EXPECT_EQ(d.stats.passes, 0);
}

// T1 = (e, m1, m2, m3): e shallow (-0.12) and alone in E, its three neighbours 0.3 above the
// plane; landed on it, e keeps 0.12 of its height 0.42 (29%). With `deep`, T2 = (e, m1, m2, d)
// on the other side of the face (e, m1, m2), d deep in E.
TetMesh shallow_anchor(bool deep) {
  TetMesh m;
  m.vertices = {{0, 0, -0.12}, {1, 0, 0.3}, {0, 1, 0.3}, {-1, -1, 0.3}, {0, 0, -1.5}};
  m.tets = {{0, 1, 2, 3}};
  if (deep) m.tets.push_back({0, 1, 2, 4});
  orient(m);
  return m;
}

TEST(DMeshLanding, ShallowAnchorOfAFlatteningTetLeavesE) {
  const TetMesh m = shallow_anchor(true);
  {
    // The precondition, by the stage's own measure.
    dmesh_detail::WorkMesh w;
    w.positions = m.vertices;
    w.tets = m.tets;
    w.phi = {-0.12, 0.3, 0.3, 0.3, -1.5};
    w.landing = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, -1, 0}, {0, 0, -1.5}};
    const double ratio = dmesh_detail::landed_height_ratio(w, m.tets[0], {0, 1, 1, 1, 0});
    EXPECT_NEAR(ratio, 0.12 / 0.42, 1e-3);  // e's height over the face: the smallest
  }
  const DMesh d = build_dmesh(m, plane_phi);
  EXPECT_EQ(d.stats.vertices_settled_out, 1);
  // T1 lost its only enveloped vertex: discarded, m3 gone; e is marked and will rise to the plane.
  ASSERT_EQ(d.mesh.tets.size(), 1u);
  EXPECT_EQ(source_index(d, 3), -1);
  EXPECT_EQ(d.marked[static_cast<std::size_t>(source_index(d, 0))], 1);
  EXPECT_EQ(d.enveloped[static_cast<std::size_t>(source_index(d, 4))], 1);
  dmesh_test::expect_valid_dmesh(d, false);
  // Settling off: e stays.
  DMeshParams off;
  off.flatten_limit = 0.0;
  const DMesh kept = build_dmesh(m, plane_phi, off);
  EXPECT_EQ(kept.stats.vertices_settled_out, 0);
  EXPECT_EQ(kept.mesh.tets.size(), 2u);
  EXPECT_EQ(kept.enveloped[static_cast<std::size_t>(source_index(kept, 0))], 1);
}

TEST(DMeshLanding, AnchorWithNoDeeperEnvelopedNeighbourStays) {
  // Without d, e is the deepest vertex of its part of E: it stays, and so does T1.
  const DMesh d = build_dmesh(shallow_anchor(false), plane_phi);
  EXPECT_EQ(d.stats.vertices_settled_out, 0);
  EXPECT_EQ(d.mesh.tets.size(), 1u);
  EXPECT_EQ(d.enveloped[static_cast<std::size_t>(source_index(d, 0))], 1);
}

}  // namespace
}  // namespace tetpress
