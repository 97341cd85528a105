// The settling of E with its local updates against the plain loop of full envelopes, and the
// grid-boundary flags of a box grid, on BMT grids of spot.obj and analytic shapes.
#include <gtest/gtest.h>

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
