// Hand-checked d-mesh cases: the 25% rule at and around its threshold, an internal edge with
// both ends marked bisected, a non-manifold edge repaired by the passes, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

#include "dmesh/dmesh_support.hpp"
#include "tetpress/dmesh.hpp"
#include "tetpress/errors.hpp"

namespace tetpress {
namespace {

using dmesh_test::expect_valid_dmesh;

// phi from a table of exact positions, `fallback` elsewhere (bisection midpoints).
SignedDistanceFn table_phi(const std::vector<Vec3>& points, const std::vector<double>& values, double fallback) {
  return [points, values, fallback](const Vec3& p) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (points[i] == p) return values[i];
    }
    return fallback;
  };
}

void orient(TetMesh& m) {
  for (Tet& t : m.tets) {
    if (dmesh_test::tet_volume(m, t) < 0) std::swap(t[2], t[3]);
  }
}

// Two tets (v, n1, n2, n3) and (v, n2, n1, n4): v has exactly the neighbours n1..n4.
TetMesh two_tets() {
  TetMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}};
  m.tets = {{0, 1, 2, 3}, {0, 2, 1, 4}};
  m.tet_region = {1, 1};
  m.int_cell_data = {{"level", {0, 0}}};
  return m;
}

std::vector<uint8_t> enveloped_input(const DMesh& d, std::size_t n) {
  std::vector<uint8_t> e(n, 0);
  for (std::size_t v = 0; v < d.source_vertex.size(); ++v) {
    if (d.source_vertex[v] >= 0) e[static_cast<std::size_t>(d.source_vertex[v])] = d.enveloped[v];
  }
  return e;
}

TEST(DMeshRule, TwentyFivePercentAtAndAroundTheThreshold) {
  const TetMesh m = two_tets();
  // v = -1 with neighbours -3, -2.9, +2.9 and x: enveloped iff x <= 3 (-3 * phi_v).
  for (const auto& [x, expected] : std::vector<std::pair<double, int>>{{3.1, 0}, {3.0, 1}, {2.9, 1}, {-3.0, 1}}) {
    const DMesh d = build_dmesh(m, table_phi(m.vertices, {-1.0, -3.0, -2.9, 2.9, x}, 0.0));
    const auto e = enveloped_input(d, 5);
    EXPECT_EQ(e[0], expected) << "x = " << x;
    EXPECT_EQ(e[1], 1);  // -3: neighbours <= 9
    EXPECT_EQ(e[2], 1);  // -2.9: neighbours <= 8.7
    EXPECT_EQ(e[3], 0);  // outside
    EXPECT_EQ(e[4], x < 0 ? 1 : 0);
    EXPECT_EQ(d.stats.passes, 0);
    expect_valid_dmesh(d, false);
  }
  // f = 0.5: phi_j <= -phi_v, so +2.9 next to -1 fails.
  DMeshParams half;
  half.envelope_fraction = 0.5;
  const DMesh d = build_dmesh(m, table_phi(m.vertices, {-1.0, -3.0, -2.9, 0.9, 1.0}, 0.0), half);
  EXPECT_EQ(enveloped_input(d, 5)[0], 1);
  const DMesh d2 = build_dmesh(m, table_phi(m.vertices, {-1.0, -3.0, -2.9, 0.9, 1.1}, 0.0), half);
  EXPECT_EQ(enveloped_input(d2, 5)[0], 0);
  // Nothing enveloped: an empty d-mesh.
  const DMesh none = build_dmesh(m, [](const Vec3&) { return 1.0; });
  EXPECT_TRUE(none.mesh.tets.empty());
  EXPECT_TRUE(none.mesh.vertices.empty());
}

// A ring of 6 tets around the axis a-b (a bipyramid over a hexagon): a = 0, b = 1, c_k = 2 + k.
TetMesh bipyramid() {
  TetMesh m;
  m.vertices = {{0, 0, -1}, {0, 0, 1}};
  for (int k = 0; k < 6; ++k) {
    const double t = k * std::numbers::pi / 3;
    m.vertices.push_back({std::cos(t), std::sin(t), 0});
  }
  for (int k = 0; k < 6; ++k) m.tets.push_back({0, 1, 2 + k, 2 + (k + 1) % 6});
  orient(m);
  m.tet_region.assign(6, 1);
  m.int_cell_data = {{"level", std::vector<int32_t>(6, 0)}};
  return m;
}

TEST(DMeshPasses, InternalEdgeWithBothEndsMarkedIsBisected) {
  const TetMesh m = bipyramid();
  // c0, c2, c4 enveloped: every tet kept, a and b marked, a-b internal.
  for (const double midpoint_phi : {-0.5, 5.0}) {
    const DMesh d = build_dmesh(m, table_phi(m.vertices, {1, 1, -1, 1, -1, 1, -1, 1}, midpoint_phi));
    ASSERT_EQ(d.stats.evaluations.size(), 2u);
    EXPECT_EQ(d.stats.evaluations[0].internal_marked_edges, 1);
    EXPECT_EQ(d.stats.evaluations[0].nonmanifold_edges, 0);
    EXPECT_EQ(d.stats.evaluations[0].tets, 6);
    EXPECT_EQ(d.stats.passes, 1);
    EXPECT_EQ(d.stats.edges_bisected, 1);
    EXPECT_EQ(d.stats.internal_edges_bisected, 1);
    EXPECT_EQ(d.stats.vertices_enveloped_later, 0);
    ASSERT_EQ(d.mesh.tets.size(), 12u);
    ASSERT_EQ(d.mesh.vertices.size(), 9u);
    EXPECT_EQ(d.source_vertex[8], -1);
    EXPECT_EQ(d.mesh.vertices[8], (Vec3{0, 0, 0}));
    EXPECT_EQ(d.phi[8], midpoint_phi);
    EXPECT_EQ(d.enveloped[8], 1);  // forced, even at phi = +5
    // At phi(m) = +5 the c_k fail the rule (5 > 3): only m is left in E.
    for (int k = 0; k < 6; ++k) EXPECT_EQ(d.enveloped[2 + k], midpoint_phi < 0 && k % 2 == 0 ? 1 : 0);
    for (const auto& level : d.mesh.int_cell_data[0].second) EXPECT_EQ(level, 1);
    const auto fig = expect_valid_dmesh(d, false);
    EXPECT_NEAR(fig.volume, 2.0 * (3.0 * std::sqrt(3.0) / 2.0) / 3.0, 1e-12);  // two pyramids
  }
}

TEST(DMeshPasses, NonManifoldEdgeIsRepaired) {
  const TetMesh m = bipyramid();
  // c0 and c3 enveloped: kept tets {c5 c0, c0 c1} and {c2 c3, c3 c4} share only the edge a-b.
  const std::vector<double> values = {0.5, 0.6, -1, 1, 1, -1, 1, 1};
  for (const auto rule : {DMeshParams::EnvelopeRule::smaller_distance, DMeshParams::EnvelopeRule::molino_excluded_centroid_phi}) {
    DMeshParams params;
    params.later_pass_rule = rule;
    const DMesh d = build_dmesh(m, table_phi(m.vertices, values, 1.0), params);
    const auto& first = d.stats.evaluations.front();
    EXPECT_EQ(first.tets, 4);
    EXPECT_EQ(first.nonmanifold_edges, 1);
    EXPECT_EQ(first.internal_marked_edges, 0);
    EXPECT_EQ(first.boundary_faces, 4 + 4 + 4);  // 2 x (4 outer faces) + 4 faces around a-b
    EXPECT_EQ(d.stats.edges_bisected, 1);
    EXPECT_EQ(d.stats.internal_edges_bisected, 0);
    EXPECT_GE(d.stats.passes, 2);
    EXPECT_GT(d.stats.vertices_enveloped_later, 0);
    const auto& last = d.stats.evaluations.back();
    EXPECT_EQ(last.nonmanifold_edges + last.nonmanifold_vertices + last.internal_marked_edges, 0);
    expect_valid_dmesh(d, false);
  }
  // With no pass allowed past max_passes the non-manifold edge is still resolved (it makes the
  // d-mesh boundary non-manifold): the passes go on to validity_passes.
  DMeshParams short_limit;
  short_limit.max_passes = 0;
  const DMesh resolved = build_dmesh(m, table_phi(m.vertices, values, 1.0), short_limit);
  EXPECT_GE(resolved.stats.passes, 2);
  const auto& resolved_last = resolved.stats.evaluations.back();
  EXPECT_EQ(resolved_last.nonmanifold_edges + resolved_last.nonmanifold_vertices + resolved_last.internal_marked_edges, 0);
  // With no pass allowed at all the non-manifold edge is reported.
  DMeshParams none;
  none.max_passes = 0;
  none.validity_passes = 0;
  try {
    build_dmesh(m, table_phi(m.vertices, values, 1.0), none);
    ADD_FAILURE() << "no throw";
  } catch (const MeshingFailed& e) {
    EXPECT_NE(std::string(e.what()).find("1 non-manifold edges"), std::string::npos) << e.what();
  }
}

TEST(DMeshPasses, NonManifoldVertexGetsEnveloped) {
  // Two tets sharing only the vertex 0, each with its own enveloped vertex.
  TetMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
  m.tets = {{0, 1, 2, 3}, {0, 4, 5, 6}};
  orient(m);
  const DMesh d = build_dmesh(m, table_phi(m.vertices, {1, -1, 1, 1, -1, 1, 1}, 1.0));
  EXPECT_EQ(d.stats.evaluations[0].nonmanifold_vertices, 1);
  EXPECT_EQ(d.stats.evaluations[0].nonmanifold_edges, 0);
  EXPECT_EQ(d.stats.passes, 1);
  EXPECT_EQ(d.stats.edges_bisected, 0);
  EXPECT_EQ(d.stats.vertices_enveloped_later, 1);
  EXPECT_EQ(d.enveloped[0], 1);
  // Still pinched (the grid itself is), but every tet now has vertex 0 in E: no boundary vertex
  // is marked there, so the stage sees no non-manifold marked vertex.
  EXPECT_EQ(d.stats.evaluations.back().nonmanifold_vertices, 0);
}

// Known phi values are taken as given (the function is not asked there), NaN ones asked.
TEST(DMeshInput, KnownPhiIsTakenAsGiven) {
  const TetMesh m = two_tets();
  const std::vector<double> table{-1.0, -3.0, -2.9, 2.9, 3.1};
  const DMesh reference = build_dmesh(m, table_phi(m.vertices, table, 0.0));
  DMeshParams known;
  known.known_phi = table;
  known.known_phi[4] = std::nan("");
  // The function gives -5 at vertex 0 (deep enough for its neighbour at 3.1): the known -1
  // (not deep enough) wins there; vertex 4 (NaN) comes from the function, 3.1.
  std::vector<double> other = table;
  other[0] = -5.0;
  const DMesh d = build_dmesh(m, table_phi(m.vertices, other, 0.0), known);
  EXPECT_EQ(d.phi, reference.phi);
  EXPECT_EQ(enveloped_input(d, 5), enveloped_input(reference, 5));
  EXPECT_EQ(enveloped_input(d, 5)[0], 0);
  EXPECT_EQ(enveloped_input(build_dmesh(m, table_phi(m.vertices, other, 0.0)), 5)[0], 1);
  known.known_phi.pop_back();
  EXPECT_THROW(build_dmesh(m, table_phi(m.vertices, table, 0.0), known), InvalidInput);
}

TEST(DMeshInput, BadInputThrows) {
  const TetMesh m = two_tets();
  const auto phi = [](const Vec3& p) { return p.x - 0.5; };
  DMeshParams bad;
  bad.envelope_fraction = 0.0;
  EXPECT_THROW(build_dmesh(m, phi, bad), InvalidInput);
  bad.envelope_fraction = 1.0;
  EXPECT_THROW(build_dmesh(m, phi, bad), InvalidInput);
  bad.envelope_fraction = std::nan("");
  EXPECT_THROW(build_dmesh(m, phi, bad), InvalidInput);
  TetMesh out_of_range = m;
  out_of_range.tets[1][3] = 5;
  EXPECT_THROW(build_dmesh(out_of_range, phi), InvalidInput);
  TetMesh short_data = m;
  short_data.int_cell_data[0].second.pop_back();
  EXPECT_THROW(build_dmesh(short_data, phi), InvalidInput);
  EXPECT_THROW(build_dmesh(m, [](const Vec3&) { return std::nan(""); }), InvalidInput);
  EXPECT_THROW(build_dmesh(m, SignedDistanceFn{}), InvalidInput);
}

}  // namespace
}  // namespace tetpress
