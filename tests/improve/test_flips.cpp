// Tests of the flips: 3-2, 4-4 and larger edge removals (the dynamic programme against every
// triangulation of the ring), 2-3 flips, hull edge removal, and the constraints they keep.
#include <gtest/gtest.h>

#include <functional>

#include "improve/flips.hpp"
#include "improve_support.hpp"

namespace tetpress::improve_detail {
namespace {

using improve_test::at;
using improve_test::edge_star;
using improve_test::expect_valid;
using improve_test::hull_faces;
using improve_test::regular_ring;
using improve_test::total_volume;

constexpr QualityWeights kWeights{};

double min_quality(const TetMesh& mesh) {
  double q = std::numeric_limits<double>::infinity();
  for (const Tet& t : mesh.tets)
    q = std::min(q, tet_quality(mesh.vertices[at(t[0])], mesh.vertices[at(t[1])], mesh.vertices[at(t[2])],
                                mesh.vertices[at(t[3])], kWeights));
  return q;
}

TetMesh applied(const TetMesh& mesh, TetTopology& topology, const FlipPlan& plan) {
  apply_flip(topology, plan);
  TetMesh out = mesh;
  topology.write_to(out);
  return out;
}

// Best min quality over every triangulation of the polygon r_i..r_j (brute force).
double brute_best(const std::vector<Vec3>& x, const std::vector<int32_t>& r, int32_t a, int32_t b, std::size_t i,
                  std::size_t j) {
  if (j < i + 2) return std::numeric_limits<double>::infinity();
  double best = kInvalidQuality;
  for (std::size_t k = i + 1; k < j; ++k) {
    const double tri = std::min(tet_quality(x[at(r[i])], x[at(r[k])], x[at(r[j])], x[at(b)], kWeights),
                                tet_quality(x[at(r[i])], x[at(r[j])], x[at(r[k])], x[at(a)], kWeights));
    best = std::max(best, std::min({tri, brute_best(x, r, a, b, i, k), brute_best(x, r, a, b, k, j)}));
  }
  return best;
}

TEST(Flips, ThreeTwoFlipOfALongEdge) {
  const TetMesh mesh = edge_star(regular_ring(3, 1.0), 2.0);  // a long edge: three needles
  TetTopology topology(mesh);
  EdgeRemovalScratch scratch;
  FlipPlan plan;
  ASSERT_TRUE(plan_edge_removal(topology, mesh.vertices, 0, 1, 0, 10, 0.0, kWeights, scratch, plan));
  EXPECT_EQ(plan.kind, FlipKind::edge_removal);
  EXPECT_EQ(plan.ring_size, 3);
  EXPECT_EQ(plan.added.size(), 2u);
  EXPECT_NEAR(plan.quality_before, min_quality(mesh), 1e-12);
  EXPECT_GT(plan.quality_after, plan.quality_before + 1.0);
  const TetMesh out = applied(mesh, topology, plan);
  expect_valid(out);
  EXPECT_EQ(out.tets.size(), 2u);
  EXPECT_NEAR(total_volume(out), total_volume(mesh), 1e-12);
  EXPECT_EQ(hull_faces(out).size(), hull_faces(mesh).size());
  EXPECT_NEAR(min_quality(out), plan.quality_after, 1e-12);
}

TEST(Flips, EdgeRemovalFindsTheBestTriangulation) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  for (int n = 4; n <= 8; ++n) {
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<Vec3> ring = regular_ring(n, 1.0);
      for (Vec3& p : ring) p += Vec3{u(rng), u(rng), u(rng)};
      const TetMesh mesh = edge_star(ring, 0.6 + std::abs(u(rng)));
      if (!(min_quality(mesh) > kInvalidQuality)) continue;
      TetTopology topology(mesh);
      EdgeRemovalScratch scratch;
      FlipPlan plan;
      EdgeRing r;
      topology.ring(0, 1, 0, r);
      const double expected = brute_best(mesh.vertices, r.apexes, 0, 1, 0, r.apexes.size() - 1);
      const bool planned = plan_edge_removal(topology, mesh.vertices, 0, 1, 0, 10, 0.0, kWeights, scratch, plan);
      ASSERT_EQ(planned, expected > kInvalidQuality) << "n " << n;
      if (!planned) continue;
      EXPECT_NEAR(plan.quality_after, expected, 1e-12);
      EXPECT_EQ(plan.added.size(), static_cast<std::size_t>(2 * n - 4));
      const TetMesh out = applied(mesh, topology, plan);
      expect_valid(out);
      EXPECT_NEAR(total_volume(out), total_volume(mesh), 1e-9);
      EXPECT_EQ(hull_faces(out), hull_faces(mesh));  // the hull is untouched
      EXPECT_NEAR(min_quality(out), plan.quality_after, 1e-12);
    }
  }
}

TEST(Flips, ABarLeavesThePlansAboveItAsTheyAre) {
  // Random rings: with a bar, a plan comes back exactly when the plan without one clears it,
  // and then with the same tets and qualities; bars at, below and above the best triangulation.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  int cleared = 0, refused = 0;
  for (int n = 4; n <= 8; ++n) {
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<Vec3> ring = regular_ring(n, 1.0);
      for (Vec3& p : ring) p += Vec3{u(rng), u(rng), u(rng)};
      const TetMesh mesh = edge_star(ring, 0.6 + std::abs(u(rng)));
      TetTopology topology(mesh);
      EdgeRemovalScratch scratch;
      FlipPlan free_plan;
      if (!plan_edge_removal(topology, mesh.vertices, 0, 1, 0, 10, 0.0, kWeights, scratch, free_plan)) continue;
      const double best = free_plan.quality_after, before = free_plan.quality_before;
      for (const RemovalBar bar : {RemovalBar{best - 1.0}, RemovalBar{best}, RemovalBar{best - 0.5, best - before - 1.0},
                                   RemovalBar{kInvalidQuality, best - before}, RemovalBar{kInvalidQuality, best - before - 0.25}}) {
        FlipPlan plan;
        const bool clears = best > std::max(bar.quality, before + bar.gain);
        ASSERT_EQ(plan_edge_removal(topology, mesh.vertices, 0, 1, 0, 10, 0.0, kWeights, scratch, plan, bar), clears);
        if (!clears) {
          ++refused;
          continue;
        }
        ++cleared;
        EXPECT_EQ(plan.quality_after, best);
        EXPECT_EQ(plan.quality_before, before);
        EXPECT_EQ(plan.added, free_plan.added);
        EXPECT_EQ(plan.removed, free_plan.removed);
      }
    }
  }
  EXPECT_GT(cleared, 100);
  EXPECT_GT(refused, 100);
}

TEST(Flips, FourFourFlipIsTheRingOfFour) {
  // An octahedron whose edge 0-1 is much longer than the diagonals of the square ring.
  const TetMesh mesh = edge_star(regular_ring(4, 0.5), 1.5);
  TetTopology topology(mesh);
  EdgeRemovalScratch scratch;
  FlipPlan plan;
  ASSERT_TRUE(plan_edge_removal(topology, mesh.vertices, 0, 1, 0, 10, 0.0, kWeights, scratch, plan));
  EXPECT_EQ(plan.ring_size, 4);
  EXPECT_EQ(plan.added.size(), 4u);
  EXPECT_GT(plan.quality_after, plan.quality_before);
  const TetMesh out = applied(mesh, topology, plan);
  expect_valid(out);
  EXPECT_NEAR(total_volume(out), total_volume(mesh), 1e-12);
}

TEST(Flips, RingLargerThanTheLimitIsNotRemoved) {
  const TetMesh mesh = edge_star(regular_ring(7, 1.0));
  const TetTopology topology(mesh);
  EdgeRemovalScratch scratch;
  FlipPlan plan;
  EXPECT_FALSE(plan_edge_removal(topology, mesh.vertices, 0, 1, 0, 6, 0.0, kWeights, scratch, plan));
  EXPECT_TRUE(plan_edge_removal(topology, mesh.vertices, 0, 1, 0, 7, 0.0, kWeights, scratch, plan));
}

TEST(Flips, TwoThreeFlipsKeepTheRegion) {
  // Random pairs of tets on the triangle (0, 1, 2), apexes 3 above and 4 below it: every
  // planned flip gives three valid tets around 3-4 with the same hull and volume, and some
  // improve.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int planned = 0, improving = 0;
  for (int trial = 0; trial < 300; ++trial) {
    TetMesh mesh;
    mesh.vertices = {{1, 0, 0}, {-0.5, 0.87, 0}, {-0.5, -0.87, 0}, {u(rng), u(rng), 0.1 + std::abs(u(rng))},
                     {u(rng), u(rng), -0.1 - std::abs(u(rng))}};
    mesh.tets = {{0, 1, 2, 3}, {0, 2, 1, 4}};
    mesh.tet_region = {1, 1};
    TetTopology topology(mesh);
    FlipPlan plan;
    if (!plan_face_flip(topology, mesh.vertices, 0, 3, kWeights, plan)) continue;
    ++planned;
    EXPECT_EQ(plan.kind, FlipKind::face_23);
    EXPECT_EQ(plan.added.size(), 3u);
    EXPECT_NEAR(plan.quality_before, min_quality(mesh), 1e-12);
    if (plan.quality_after > plan.quality_before) ++improving;
    const TetMesh out = applied(mesh, topology, plan);
    expect_valid(out);
    EXPECT_EQ(out.tets.size(), 3u);
    EXPECT_NEAR(total_volume(out), total_volume(mesh), 1e-12);
    EXPECT_EQ(hull_faces(out), hull_faces(mesh));
    EXPECT_NEAR(min_quality(out), plan.quality_after, 1e-12);
  }
  EXPECT_GT(planned, 30);
  EXPECT_GT(improving, 5);
}

TEST(Flips, TwoThreeFlipNeedsTheEdgeThroughTheFace) {
  // The apexes' segment misses the shared triangle: a new tet would be inverted.
  TetMesh mesh;
  mesh.vertices = {{1, 0, 0}, {-0.5, 0.87, 0}, {-0.5, -0.87, 0}, {3, 0, 1}, {3, 0, -1}};
  mesh.tets = {{0, 1, 2, 3}, {0, 2, 1, 4}};
  mesh.tet_region = {1, 1};
  const TetTopology topology(mesh);
  FlipPlan plan;
  EXPECT_FALSE(plan_face_flip(topology, mesh.vertices, 0, 3, kWeights, plan));
  EXPECT_FALSE(plan_face_flip(topology, mesh.vertices, 0, 0, kWeights, plan));  // a hull face
}

TEST(Flips, NothingIsFlippedAcrossAnInterface) {
  TetMesh pair;
  pair.vertices = {{1, 0, 0}, {-0.5, 0.87, 0}, {-0.5, -0.87, 0}, {0, 0, 1.2}, {0, 0, -1.2}};
  pair.tets = {{0, 1, 2, 3}, {0, 2, 1, 4}};
  pair.tet_region = {1, 2};
  FlipPlan plan;
  EXPECT_FALSE(plan_face_flip(TetTopology(pair), pair.vertices, 0, 3, kWeights, plan));
  TetMesh star = edge_star(regular_ring(3, 1.0), 2.0);
  star.tet_region = {1, 1, 3};
  EdgeRemovalScratch scratch;
  EXPECT_FALSE(plan_edge_removal(TetTopology(star), star.vertices, 0, 1, 0, 10, 0.1, kWeights, scratch, plan));
}

TEST(Flips, FlippedTetsKeepTheirLabel) {
  TetMesh mesh = edge_star(regular_ring(3, 1.0), 2.0);
  mesh.tet_region = {4, 4, 4};
  TetTopology topology(mesh);
  EdgeRemovalScratch scratch;
  FlipPlan plan;
  ASSERT_TRUE(plan_edge_removal(topology, mesh.vertices, 0, 1, 0, 10, 0.0, kWeights, scratch, plan));
  EXPECT_EQ(plan.label, 4);
  const TetMesh out = applied(mesh, topology, plan);
  EXPECT_EQ(out.tet_region, (std::vector<int32_t>{4, 4}));
}

// Half of a flat hexagonal fan: the edge 0-1 on the hull z = 0 with the tets above it.
TetMesh hull_edge_fan(double bump) {
  TetMesh mesh;
  // Hull (bottom) vertices: 0, 1 the edge; 2 and 3 on either side, in z = 0 (or lifted by bump).
  mesh.vertices = {{-1, 0, 0}, {1, 0, 0}, {0, -0.8, bump}, {0, 0.8, bump}, {0, 0, 1.0}};
  // Tets (0, 1, r_i, r_i+1) in ring order 2 -> 4 -> 3 (from one hull face to the other).
  mesh.tets = {{0, 1, 4, 2}, {0, 1, 3, 4}};
  for (Tet& t : mesh.tets)
    if (signed_volume6(mesh.vertices[at(t[0])], mesh.vertices[at(t[1])], mesh.vertices[at(t[2])], mesh.vertices[at(t[3])]) < 0)
      std::swap(t[2], t[3]);
  mesh.tet_region = {1, 1};
  return mesh;
}

TEST(Flips, HullEdgeRemovalOnlyWhereTheHullIsFlat) {
  const TetMesh flat = hull_edge_fan(0.0);
  {
    TetTopology topology(flat);
    EdgeRemovalScratch scratch;
    FlipPlan plan;
    EXPECT_FALSE(plan_edge_removal(topology, flat.vertices, 0, 1, 0, 10, 0.0, kWeights, scratch, plan));  // off
    ASSERT_TRUE(plan_edge_removal(topology, flat.vertices, 0, 1, 0, 10, 0.01, kWeights, scratch, plan));
    EXPECT_TRUE(plan.on_hull);
    EXPECT_EQ(plan.ring_size, 2);
    EXPECT_EQ(plan.added.size(), 2u);
    const TetMesh out = applied(flat, topology, plan);
    expect_valid(out);
    EXPECT_NEAR(total_volume(out), total_volume(flat), 1e-12);  // flat: the region is the same
    const auto hull = hull_faces(out);
    EXPECT_TRUE(hull.count({0, 2, 3}) == 1 && hull.count({1, 2, 3}) == 1);  // the flipped hull faces
    EXPECT_EQ(hull.count({0, 1, 2}), 0u);
  }
  const TetMesh bent = hull_edge_fan(0.1);  // the faces (0,1,2), (0,1,3) fold by ~14 degrees
  TetTopology topology(bent);
  EdgeRemovalScratch scratch;
  FlipPlan plan;
  EXPECT_FALSE(plan_edge_removal(topology, bent.vertices, 0, 1, 0, 10, 0.02, kWeights, scratch, plan));
}

}  // namespace
}  // namespace tetpress::improve_detail
