// Tests of vertex smoothing: the min-norm point, a free vertex leaving a flat corner, a surface
// vertex that stays on its plane / sphere, a curve vertex on its line, fixed and pending ones.
#include <gtest/gtest.h>

#include <cmath>

#include "improve/smoothing.hpp"
#include "improve_support.hpp"

namespace tetpress::improve_detail {
namespace {

using improve_test::at;
using improve_test::regular_ring;

SmoothingParams params() { return SmoothingParams{}; }

double star_min(const TetMesh& mesh, int32_t v) {
  double q = std::numeric_limits<double>::infinity();
  for (const Tet& t : mesh.tets)
    if (std::find(t.begin(), t.end(), v) != t.end())
      q = std::min(q, tet_quality(mesh.vertices[at(t[0])], mesh.vertices[at(t[1])], mesh.vertices[at(t[2])],
                                  mesh.vertices[at(t[3])], QualityWeights{}));
  return q;
}

// A double cone: the centre vertex 0 with the ring (in z = 0) and the apexes (0, 0, +-1).
TetMesh double_cone(const Vec3& centre, const std::vector<Vec3>& ring) {
  TetMesh mesh;
  mesh.vertices = {centre, {0, 0, 1}, {0, 0, -1}};
  mesh.vertices.insert(mesh.vertices.end(), ring.begin(), ring.end());
  const auto n = static_cast<int32_t>(ring.size());
  for (int32_t i = 0; i < n; ++i) {
    const int32_t a = 3 + i, b = 3 + (i + 1) % n;
    mesh.tets.push_back({0, a, b, 1});
    mesh.tets.push_back({0, b, a, 2});
  }
  mesh.tet_region.assign(mesh.tets.size(), 1);
  return mesh;
}

// A cone over the ring: the centre lies on the hull plane z = 0.
TetMesh cone(const Vec3& centre, const std::vector<Vec3>& ring) {
  TetMesh mesh;
  mesh.vertices = {centre, {0, 0, 1}};
  mesh.vertices.insert(mesh.vertices.end(), ring.begin(), ring.end());
  const auto n = static_cast<int32_t>(ring.size());
  for (int32_t i = 0; i < n; ++i) mesh.tets.push_back({0, 2 + i, 2 + (i + 1) % n, 1});
  mesh.tet_region.assign(mesh.tets.size(), 1);
  return mesh;
}

struct World {
  TetMesh mesh;
  TetTopology topology;
  std::vector<VertexRole> roles;
  std::vector<uint8_t> pending;
  ConstraintFn target;
  std::vector<int32_t> star;
  World(TetMesh m, ConstraintFn f) : mesh(std::move(m)), topology(mesh), target(std::move(f)) {
    roles.assign(mesh.vertices.size(), VertexRole::fixed);
    pending.assign(mesh.vertices.size(), 0);
    topology.star(0, star);
  }
  SmoothingWorld view() { return {topology, mesh.vertices, roles, pending, target}; }
};

TEST(MinNormPoint, SmallCases) {
  const std::vector<Vec3> one{{1, 2, 3}};
  EXPECT_EQ(min_norm_point(one), (Vec3{1, 2, 3}));
  const std::vector<Vec3> segment{{1, 1, 0}, {1, -1, 0}};
  const Vec3 s = min_norm_point(segment);
  EXPECT_NEAR(s.x, 1.0, 1e-12);
  EXPECT_NEAR(s.y, 0.0, 1e-12);
  const std::vector<Vec3> opposite{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}};
  EXPECT_NEAR(norm(min_norm_point(opposite)), 0.0, 1e-12);  // the origin is in the hull
  const std::vector<Vec3> triangle{{1, 0, 1}, {0, 1, 1}, {-1, -1, 1}, {5, 5, 5}};
  const Vec3 t = min_norm_point(triangle);
  EXPECT_NEAR(t.x, 0.0, 1e-12);
  EXPECT_NEAR(t.y, 0.0, 1e-12);
  EXPECT_NEAR(t.z, 1.0, 1e-12);
}

TEST(Smoothing, FreeVertexLeavesAFlatCorner) {
  World w(double_cone({0.3, 0.2, 0.05}, regular_ring(6, 1.0)), {});
  w.roles[0] = VertexRole::free;
  const double before = star_min(w.mesh, 0);
  SmoothingScratch scratch;
  const SmoothingOutcome o = smooth_vertex(w.view(), {0, VertexRole::free, false}, w.star, params(), scratch);
  EXPECT_GT(o.moves, 0);
  EXPECT_NEAR(o.quality_before, before, 1e-12);
  EXPECT_NEAR(o.quality_after, star_min(w.mesh, 0), 1e-12);
  EXPECT_GT(o.quality_after, before + 5.0);
  EXPECT_LT(norm(w.mesh.vertices[0]), 0.05);  // close to the symmetric centre
}

TEST(Smoothing, FixedVertexStays) {
  World w(double_cone({0.3, 0.2, 0.05}, regular_ring(6, 1.0)), {});
  SmoothingScratch scratch;
  const SmoothingOutcome o = smooth_vertex(w.view(), {0, VertexRole::fixed, false}, w.star, params(), scratch);
  EXPECT_EQ(o.moves, 0);
  EXPECT_EQ(w.mesh.vertices[0], (Vec3{0.3, 0.2, 0.05}));
}

TEST(Smoothing, SurfaceVertexStaysOnItsPlane) {
  const ConstraintFn plane = [](int32_t, const Vec3& p) { return ConstraintPoint{{p.x, p.y, 0.0}, {0, 0, 1}}; };
  World w(cone({0.45, -0.3, 0.0}, regular_ring(6, 1.0)), plane);
  const double before = star_min(w.mesh, 0);
  SmoothingScratch scratch;
  const SmoothingOutcome o = smooth_vertex(w.view(), {0, VertexRole::surface, false}, w.star, params(), scratch);
  EXPECT_GT(o.moves, 0);
  EXPECT_GT(o.quality_after, before + 5.0);
  EXPECT_EQ(w.mesh.vertices[0].z, 0.0);
  EXPECT_LT(norm(w.mesh.vertices[0]), 0.05);
}

TEST(Smoothing, SurfaceVertexStaysOnASphere) {
  // The cone's base on the unit sphere around (0, 0, -3): the centre vertex slides on it.
  const Vec3 c{0, 0, -3};
  const double radius = 3.0;
  const ConstraintFn sphere = [&](int32_t, const Vec3& p) {
    const Vec3 n = normalized(p - c);
    return ConstraintPoint{c + radius * n, n};
  };
  std::vector<Vec3> ring = regular_ring(6, 1.0);
  for (Vec3& p : ring) p = sphere(0, p).closest;
  World w(cone(sphere(0, {0.4, 0.3, 0.0}).closest, ring), sphere);
  const double before = star_min(w.mesh, 0);
  SmoothingScratch scratch;
  const SmoothingOutcome o = smooth_vertex(w.view(), {0, VertexRole::surface, false}, w.star, params(), scratch);
  EXPECT_GT(o.moves, 0);
  EXPECT_GT(o.quality_after, before);
  EXPECT_NEAR(norm(w.mesh.vertices[0] - c), radius, 1e-12);
}

TEST(Smoothing, CurveVertexStaysOnItsLine) {
  // The line y = 0, z = 0: the vertex may slide along x only.
  const ConstraintFn line = [](int32_t, const Vec3& p) { return ConstraintPoint{{p.x, 0.0, 0.0}, {1, 0, 0}}; };
  World w(double_cone({0.4, 0.0, 0.0}, regular_ring(6, 1.0)), line);
  const double before = star_min(w.mesh, 0);
  SmoothingScratch scratch;
  const SmoothingOutcome o = smooth_vertex(w.view(), {0, VertexRole::curve, false}, w.star, params(), scratch);
  EXPECT_GT(o.moves, 0);
  EXPECT_GT(o.quality_after, before + 5.0);
  EXPECT_EQ(w.mesh.vertices[0].y, 0.0);
  EXPECT_EQ(w.mesh.vertices[0].z, 0.0);
  EXPECT_LT(std::abs(w.mesh.vertices[0].x), 0.05);
}

TEST(Smoothing, FeatureGuardKeepsAnEdgeOnASharpRidge) {
  // Surface: the ridge |y| = x tan(45 deg) ... modelled as the folded plane z = -|y|; the
  // neighbour 2 lies on the far side of the fold. Moving vertex 0 across would cut the ridge.
  const ConstraintFn fold = [](int32_t, const Vec3& p) {
    // Nearest point on z = -|y| (two half-planes meeting on the x axis).
    const double s = std::sqrt(0.5);
    Vec3 best;
    double best_d = std::numeric_limits<double>::infinity();
    Vec3 normal;
    for (const double side : {1.0, -1.0}) {
      const Vec3 n{0, side * s, s};  // the normal of z = -side*y
      Vec3 q = p - dot(p, n) * n;
      if (side * q.y < 0) q = {q.x, 0, 0};  // beyond the ridge: the ridge line
      const double d = norm(q - p);
      if (d < best_d) {
        best_d = d;
        best = q;
        normal = n;
      }
    }
    return ConstraintPoint{best, normal};
  };
  SmoothingParams p = params();
  p.feature_tolerance = 0.02;
  std::vector<Vec3> ring = regular_ring(6, 1.0);
  for (Vec3& r : ring) r = fold(0, r).closest;
  World w(cone(fold(0, {0.1, 0.6, 0.0}).closest, ring), fold);
  for (std::size_t v = 2; v < w.mesh.vertices.size(); ++v) w.roles[v] = VertexRole::surface;
  ASSERT_GT(star_min(w.mesh, 0), 0.0);  // precondition: a valid star
  SmoothingScratch scratch;
  smooth_vertex(w.view(), {0, VertexRole::surface, false}, w.star, p, scratch);
  // Every surface edge from vertex 0 keeps its midpoint near the folded surface.
  for (std::size_t v = 2; v < w.mesh.vertices.size(); ++v) {
    const Vec3 m = 0.5 * (w.mesh.vertices[0] + w.mesh.vertices[v]);
    const Vec3 before_mid = 0.5 * (fold(0, {0.1, 0.6, 0.0}).closest + w.mesh.vertices[v]);
    const double allowed = std::max(norm(fold(0, before_mid).closest - before_mid), 0.02 * norm(w.mesh.vertices[0] - w.mesh.vertices[v]));
    EXPECT_LE(norm(fold(0, m).closest - m), allowed + 1e-12) << "edge to " << v;
  }
}

TEST(Smoothing, PendingVertexNeverMovesAwayFromItsTarget) {
  const ConstraintFn plane = [](int32_t, const Vec3& p) { return ConstraintPoint{{p.x, p.y, 0.0}, {0, 0, 1}}; };
  World w(double_cone({0.3, 0.2, 0.3}, regular_ring(6, 1.0)), plane);
  const double gap_before = 0.3;
  SmoothingScratch scratch;
  smooth_vertex(w.view(), {0, VertexRole::surface, true}, w.star, params(), scratch);
  EXPECT_LE(std::abs(w.mesh.vertices[0].z), gap_before + 1e-12);
}

TEST(Placement, HaltedVertexGoesToItsTargetWhenTheStarAllows) {
  const ConstraintFn plane = [](int32_t, const Vec3& p) { return ConstraintPoint{{p.x, p.y, 0.0}, {0, 0, 1}}; };
  World w(double_cone({0.0, 0.0, 0.2}, regular_ring(6, 1.0)), plane);
  SmoothingScratch scratch;
  EXPECT_EQ(place_pending(w.view(), 0, VertexRole::surface, w.star, params(), 15.0, 6, scratch), 2);
  EXPECT_EQ(w.mesh.vertices[0], (Vec3{0, 0, 0}));
  // A target that would flatten the star (the apex plane z = 1) is reached only part way.
  const ConstraintFn high = [](int32_t, const Vec3& p) { return ConstraintPoint{{p.x, p.y, 0.98}, {0, 0, 1}}; };
  World h(double_cone({0.0, 0.0, 0.2}, regular_ring(6, 1.0)), high);
  const int outcome = place_pending(h.view(), 0, VertexRole::surface, h.star, params(), 15.0, 6, scratch);
  EXPECT_LT(h.mesh.vertices[0].z, 0.98);
  if (outcome == 1) {
    EXPECT_GT(h.mesh.vertices[0].z, 0.2);
  }
  EXPECT_GE(star_min(h.mesh, 0), std::min(15.0, star_min(double_cone({0.0, 0.0, 0.2}, regular_ring(6, 1.0)), 0)) - 1e-12);
}

}  // namespace
}  // namespace tetpress::improve_detail
