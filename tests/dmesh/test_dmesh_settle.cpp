// The settling of E with its local updates against the plain loop of full envelopes, the
// evaluation's lists against every kept tet looked at, box-grid flags; BMT grids of spot and shapes.
#include <gtest/gtest.h>

#include <algorithm>
#include <iterator>
#include <optional>
#include <string>

#include "dmesh/dmesh_internal.hpp"
#include "dmesh/dmesh_support.hpp"
#include "tetpress/bmt.hpp"
#include "tetpress/dmesh.hpp"

namespace tetpress {
namespace {

using dmesh_detail::WorkMesh;

TetMesh grid_for(const Box3& box, int max_level, const SignedDistanceFn& phi) {
  const BmtGrid grid = build_bmt(box, BmtParams{0.0, max_level, 0},
                                 [&](const Vec3& c, double r) { return std::abs(phi(c)) <= r; });
  return extract_bmt_mesh(grid);
}

// The working mesh build_dmesh starts from (what the settling reads of it).
WorkMesh work_mesh(const TetMesh& grid, const SignedDistanceFn& phi) {
  WorkMesh m;
  m.input_vertices = grid.vertices.size();
  m.positions = grid.vertices;
  m.tets = grid.tets;
  m.region.assign(grid.tets.size(), 1);
  for (const Vec3& p : m.positions) m.phi.push_back(phi(p));
  m.forced.assign(m.positions.size(), 0);
  m.barred.assign(m.positions.size(), 0);
  m.grid_boundary = dmesh_detail::grid_boundary_vertices(m.tets, m.positions.size());
  dmesh_detail::add_landing_points(m, 0, phi, {});
  return m;
}

// The settling as first written: a full envelope and anchor search every round.
struct PlainSettling {
  int64_t barred = 0;
  int rounds_with_anchors = 0;
};
PlainSettling plain_settle(WorkMesh& mesh, double ratio, const DMeshParams& params) {
  PlainSettling out;
  for (int round = 0; round < params.settle_rounds; ++round) {
    const dmesh_detail::Evaluation ev = dmesh_detail::envelope(mesh, ratio);
    const std::vector<int32_t> anchors =
        dmesh_detail::flattening_anchors(mesh, ev, params.flatten_limit, params.anchor_depth);
    if (anchors.empty()) break;
    for (const int32_t v : anchors) mesh.barred[static_cast<std::size_t>(v)] = 1;
    out.barred += static_cast<int64_t>(anchors.size());
    ++out.rounds_with_anchors;
  }
  return out;
}

void expect_same_settling(const TetMesh& grid, const SignedDistanceFn& phi, const DMeshParams& params,
                          int min_rounds) {
  const double ratio = (1.0 - params.envelope_fraction) / params.envelope_fraction;
  WorkMesh plain = work_mesh(grid, phi);
  WorkMesh local = plain;
  const PlainSettling expected = plain_settle(plain, ratio, params);
  std::optional<dmesh_detail::VertexStars> stars;
  EXPECT_EQ(dmesh_detail::settle(local, ratio, params, stars), expected.barred);
  EXPECT_EQ(local.barred, plain.barred);
  EXPECT_GE(expected.rounds_with_anchors, min_rounds);  // the local updates were exercised
  // A second settling on the settled mesh, with the stars kept, finds what the plain one finds.
  const PlainSettling again = plain_settle(plain, ratio, params);
  EXPECT_EQ(dmesh_detail::settle(local, ratio, params, stars), again.barred);
  EXPECT_EQ(local.barred, plain.barred);
}

TEST(DMeshSettle, LocalRoundsEqualFullRoundsOnSpot) {
  const auto spot = dmesh_test::MeshDistance::from_obj(std::string(TETPRESS_DATA_DIR) + "/single/spot.obj", 24);
  const SignedDistanceFn phi = [&](const Vec3& p) { return spot.signed_distance(p); };
  const TetMesh grid = grid_for(spot.box(), 10, phi);
  DMeshParams params;
  expect_same_settling(grid, phi, params, 3);
  // A stricter limit bars more, over more rounds.
  params.flatten_limit = 0.7;
  params.anchor_depth = 1.5;
  expect_same_settling(grid, phi, params, 4);
}

TEST(DMeshSettle, LocalRoundsEqualFullRoundsOnTori) {
  for (const int level : {8, 9, 10}) {
    SCOPED_TRACE("level " + std::to_string(level));
    const Vec3 c{0.51, 0.49, 0.5};
    const SignedDistanceFn phi = [&](const Vec3& p) { return dmesh_test::torus_phi(p, c, 0.28, 0.07); };
    const TetMesh grid = grid_for(Box3{{0, 0, 0}, {1, 1, 1}}, level, phi);
    DMeshParams params;
    params.flatten_limit = 0.6;
    expect_same_settling(grid, phi, params, 2);
  }
}

// The lists of an evaluation as first written, every kept tet looked at: boundary faces
// (candidate corners, seen once), internal edges with both ends marked, collapsing edges.
struct PlainLists {
  std::vector<dmesh_detail::Face> boundary_faces;
  std::vector<uint64_t> internal_marked_edges, collapsing_edges;
};
PlainLists plain_lists(const WorkMesh& m, const dmesh_detail::Evaluation& ev, double collapse_ratio) {
  using dmesh_detail::edge_key;
  const auto at = [](int32_t v) { return static_cast<std::size_t>(v); };
  std::vector<dmesh_detail::Face> faces;
  std::vector<uint64_t> marked_edges, boundary_edges;
  PlainLists out;
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    if (ev.kept[t] == 0) continue;
    const Tet& k = m.tets[t];
    for (const auto& f : dmesh_detail::kTetFaces) {
      bool all = true;
      for (const int i : f) {
        const auto v = at(k[static_cast<std::size_t>(i)]);
        all = all && (ev.marked[v] != 0 || (ev.enveloped[v] != 0 && m.grid_boundary[v] != 0));
      }
      if (all) faces.push_back(dmesh_detail::sorted_face(k[f[0]], k[f[1]], k[f[2]]));
    }
    for (const auto& e : dmesh_detail::kTetEdges) {
      const auto a = at(k[e[0]]), b = at(k[e[1]]);
      if (ev.marked[a] == 0 || ev.marked[b] == 0) continue;
      marked_edges.push_back(edge_key(k[e[0]], k[e[1]]));
      const double length2 = squared_norm(m.positions[a] - m.positions[b]);
      if (std::min(m.phi[a], m.phi[b]) < 0.0 &&
          squared_norm(m.landing[a] - m.landing[b]) < collapse_ratio * collapse_ratio * length2)
        out.collapsing_edges.push_back(edge_key(k[e[0]], k[e[1]]));
    }
  }
  std::sort(faces.begin(), faces.end());
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const bool twice = (i > 0 && faces[i - 1] == faces[i]) || (i + 1 < faces.size() && faces[i + 1] == faces[i]);
    if (twice) continue;
    out.boundary_faces.push_back(faces[i]);
    const auto& f = faces[i];
    for (const uint64_t key : {edge_key(f[0], f[1]), edge_key(f[0], f[2]), edge_key(f[1], f[2])}) boundary_edges.push_back(key);
  }
  const auto unique_sorted = [](std::vector<uint64_t>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  };
  unique_sorted(marked_edges);
  unique_sorted(boundary_edges);
  unique_sorted(out.collapsing_edges);
  std::set_difference(marked_edges.begin(), marked_edges.end(), boundary_edges.begin(), boundary_edges.end(),
                      std::back_inserter(out.internal_marked_edges));
  return out;
}

void expect_plain_lists(const WorkMesh& mesh, double ratio, double collapse_ratio) {
  const dmesh_detail::Evaluation ev = dmesh_detail::evaluate(mesh, ratio, collapse_ratio);
  const PlainLists plain = plain_lists(mesh, ev, collapse_ratio);
  EXPECT_FALSE(plain.boundary_faces.empty());
  EXPECT_EQ(ev.boundary_faces, plain.boundary_faces);
  EXPECT_EQ(ev.internal_marked_edges, plain.internal_marked_edges);
  EXPECT_EQ(ev.collapsing_edges, plain.collapsing_edges);
}

// evaluate() looks only at the kept tets with a candidate corner, found in one sweep, and the
// 25% rule's failures may be given (the passes after the last bisection): the same answers.
TEST(DMeshEvaluate, LayerSweepAndGivenFailuresGiveThePlainAnswers) {
  const auto spot = dmesh_test::MeshDistance::from_obj(std::string(TETPRESS_DATA_DIR) + "/single/spot.obj", 24);
  const SignedDistanceFn spot_phi = [&](const Vec3& p) { return spot.signed_distance(p); };
  const Vec3 c{0.51, 0.49, 0.5};
  const SignedDistanceFn torus_phi = [&](const Vec3& p) { return dmesh_test::torus_phi(p, c, 0.28, 0.07); };
  // A ball around a corner of the grid's box: E meets the grid's boundary, whose faces there
  // are boundary faces with no marked corner.
  const TetMesh torus_grid = grid_for(Box3{{0, 0, 0}, {1, 1, 1}}, 9, torus_phi);
  Box3 grid_box;
  for (const Vec3& p : torus_grid.vertices) grid_box.extend(p);
  const SignedDistanceFn ball_phi = [&](const Vec3& p) {
    return dmesh_test::sphere_phi(p, grid_box.min, 0.4 * norm(grid_box.max - grid_box.min));
  };
  struct Case {
    const char* name;
    TetMesh grid;
    const SignedDistanceFn* phi;
  };
  const Case cases[] = {{"spot l10", grid_for(spot.box(), 10, spot_phi), &spot_phi},
                        {"torus l9", torus_grid, &torus_phi},
                        {"ball at a corner of the grid", torus_grid, &ball_phi}};
  const DMeshParams params;
  const double ratio = (1.0 - params.envelope_fraction) / params.envelope_fraction;
  for (const Case& k : cases) {
    SCOPED_TRACE(k.name);
    WorkMesh mesh = work_mesh(k.grid, *k.phi);
    expect_plain_lists(mesh, ratio, params.collapse_ratio);
    // After a settling and with the ends of some marked edges forced, as in a later pass.
    std::optional<dmesh_detail::VertexStars> stars;
    dmesh_detail::settle(mesh, ratio, params, stars);
    const dmesh_detail::Evaluation before = dmesh_detail::evaluate(mesh, ratio, params.collapse_ratio);
    for (std::size_t i = 0; i < before.internal_marked_edges.size(); i += 2)
      mesh.forced[static_cast<std::size_t>(dmesh_detail::edge_lo(before.internal_marked_edges[i]))] = 1;
    expect_plain_lists(mesh, ratio, params.collapse_ratio);
    const dmesh_detail::Evaluation computed = dmesh_detail::evaluate(mesh, ratio, params.collapse_ratio);
    mesh.fixed_fails = dmesh_detail::failing_vertices(mesh, ratio);
    const dmesh_detail::Evaluation given = dmesh_detail::evaluate(mesh, ratio, params.collapse_ratio);
    EXPECT_EQ(given.enveloped, computed.enveloped);
    EXPECT_EQ(given.marked, computed.marked);
    EXPECT_EQ(given.boundary_faces, computed.boundary_faces);
    // The given failures are the ones used: given as none, more vertices are enveloped.
    std::fill(mesh.fixed_fails.begin(), mesh.fixed_fails.end(), uint8_t{0});
    EXPECT_NE(dmesh_detail::envelope(mesh, ratio).enveloped, computed.enveloped);
  }
}

// A BMT grid's boundary vertices all lie on its box, and the box flags give the same d-mesh.
TEST(DMeshSettle, BoxFlagsCoverTheGridBoundary) {
  const Vec3 c{0.45, 0.5, 0.55};
  // A sphere reaching out of the box, so that E meets the grid's boundary.
  const SignedDistanceFn phi = [&](const Vec3& p) { return dmesh_test::sphere_phi(p, c, 0.6); };
  const TetMesh grid = grid_for(Box3{{0, 0, 0}, {1, 1, 1}}, 9, phi);
  const std::vector<uint8_t> faces = dmesh_detail::grid_boundary_vertices(grid.tets, grid.vertices.size());
  const std::vector<uint8_t> box = dmesh_detail::box_boundary_vertices(grid.vertices);
  std::size_t on_faces = 0, extra = 0;
  for (std::size_t v = 0; v < faces.size(); ++v) {
    if (faces[v] != 0) {
      ++on_faces;
      EXPECT_NE(box[v], 0) << "vertex " << v;
    }
    extra += box[v] != 0 && faces[v] == 0 ? 1 : 0;
  }
  EXPECT_GT(on_faces, 0u);
  EXPECT_EQ(extra, 0u);  // a box grid: the same set
  DMeshParams params;
  const DMesh from_faces = build_dmesh(grid, phi, params);
  params.grid_is_box = true;
  const DMesh from_box = build_dmesh(grid, phi, params);
  EXPECT_EQ(from_faces.mesh.tets, from_box.mesh.tets);
  EXPECT_EQ(from_faces.mesh.vertices, from_box.mesh.vertices);
  EXPECT_EQ(from_faces.marked, from_box.marked);
  ASSERT_FALSE(from_faces.mesh.tets.empty());
}

}  // namespace
}  // namespace tetpress
