// Tests of the distance stage: point-triangle distance by hand, octree/BVH against brute force
// on every shared model, sides against winding numbers, winding numbers, self-intersections.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <map>
#include <random>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "distance/test_models.hpp"
#include "tetpress/distance.hpp"
#include "tetpress/errors.hpp"

namespace tetpress {
namespace {

const std::string data_dir = TETPRESS_DATA_DIR;

// ---------------------------------------------------------------- point-triangle distance

void expect_near_vec(const Vec3& a, const Vec3& b, double tol = 1e-14) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(PointTriangle, SevenVoronoiRegions) {
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
  struct Case {
    Vec3 p, q;
    FeatureKind kind;
    int index;
  };
  const Case cases[] = {
      {{0.2, 0.3, 1.0}, {0.2, 0.3, 0}, FeatureKind::face, 0},
      {{-1, -1, 0.5}, a, FeatureKind::vertex, 0},
      {{2, -0.5, -1}, b, FeatureKind::vertex, 1},
      {{-0.5, 2, 3}, c, FeatureKind::vertex, 2},
      {{0.5, -1, 0}, {0.5, 0, 0}, FeatureKind::edge, 0},
      {{1, 1, 2}, {0.5, 0.5, 0}, FeatureKind::edge, 1},
      {{-1, 0.25, -1}, {0, 0.25, 0}, FeatureKind::edge, 2},
  };
  for (const Case& k : cases) {
    const PointTriangleResult r = closest_point_on_triangle(k.p, a, b, c);
    expect_near_vec(r.closest, k.q);
    EXPECT_EQ(r.feature.kind, k.kind);
    EXPECT_EQ(r.feature.index, k.index);
    EXPECT_NEAR(r.squared_distance, squared_norm(k.p - k.q), 1e-14);
  }
}

TEST(PointTriangle, DegenerateTriangles) {
  // Collinear corners: nearest of the three edges.
  const PointTriangleResult r =
      closest_point_on_triangle({1.5, 1, 0}, {0, 0, 0}, {1, 0, 0}, {2, 0, 0});
  expect_near_vec(r.closest, {1.5, 0, 0});
  EXPECT_EQ(r.feature.kind, FeatureKind::edge);
  EXPECT_EQ(r.feature.index, 1);
  EXPECT_NEAR(r.squared_distance, 1.0, 1e-14);
  // All corners equal.
  const PointTriangleResult z = closest_point_on_triangle({1, 2, 2}, {1, 0, 0}, {1, 0, 0}, {1, 0, 0});
  EXPECT_EQ(z.feature.kind, FeatureKind::vertex);
  EXPECT_NEAR(z.squared_distance, 8.0, 1e-14);
  // Needle (height 1e-14): finite, and as close as any sampled point of it.
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0.5, 1e-14, 0};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 2.0);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 p{u(rng), u(rng), u(rng)};
    const PointTriangleResult n = closest_point_on_triangle(p, a, b, c);
    ASSERT_TRUE(std::isfinite(n.squared_distance));
    for (int s = 0; s <= 100; ++s) {
      const Vec3 q = a + (s / 100.0) * (b - a);
      EXPECT_LE(std::sqrt(n.squared_distance), norm(p - q) + 1e-12);
    }
  }
}

TEST(PointTriangle, RandomTrianglesNeverBeatenBySamples) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 300; ++i) {
    const Vec3 a{u(rng), u(rng), u(rng)}, b{u(rng), u(rng), u(rng)}, c{u(rng), u(rng), u(rng)};
    const Vec3 p{2 * u(rng), 2 * u(rng), 2 * u(rng)};
    const PointTriangleResult r = closest_point_on_triangle(p, a, b, c);
    // The closest point lies in the triangle's plane and inside it (barycentrics >= 0).
    EXPECT_NEAR(signed_volume6(a, b, c, r.closest), 0.0, 1e-12);
    for (int s = 0; s <= 30; ++s) {
      for (int t = 0; s + t <= 30; ++t) {
        const Vec3 q = a + (s / 30.0) * (b - a) + (t / 30.0) * (c - a);
        EXPECT_LE(r.squared_distance, squared_norm(p - q) + 1e-12);
      }
    }
  }
}

// ---------------------------------------------------------------- tiny hand-made models

// Adds an axis-aligned quad as 2 triangles whose normal is `normal` (from -> to).
void add_quad(BoundaryModel& m, std::map<std::tuple<double, double, double>, int32_t>& idx,
              std::array<Vec3, 4> q, const Vec3& normal, RegionPair rp) {
  if (dot(triangle_area_vector(q[0], q[1], q[2]), normal) < 0) std::swap(q[1], q[3]);
  int32_t id[4];
  for (int k = 0; k < 4; ++k) {
    const auto [it, fresh] = idx.emplace(std::tuple{q[k].x, q[k].y, q[k].z},
                                         static_cast<int32_t>(m.vertices.size()));
    if (fresh) m.vertices.push_back(q[k]);
    id[k] = it->second;
  }
  m.triangles.push_back({id[0], id[1], id[2]});
  m.triangles.push_back({id[0], id[2], id[3]});
  m.triangle_regions.push_back(rp);
  m.triangle_regions.push_back(rp);
}

// Box [lo, hi] as region `r`; its face x = lo.x borders region `left` (skipped when
// `skip_left`).
void add_box(BoundaryModel& m, std::map<std::tuple<double, double, double>, int32_t>& idx,
             Vec3 lo, Vec3 hi, int32_t r, int32_t left, bool skip_left) {
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      std::array<Vec3, 4> q;
      for (int k = 0; k < 4; ++k) {
        q[k][axis] = side ? hi[axis] : lo[axis];
        q[k][u] = (k == 1 || k == 2) ? hi[u] : lo[u];
        q[k][v] = (k >= 2) ? hi[v] : lo[v];
      }
      Vec3 n;
      n[axis] = side ? 1.0 : -1.0;
      const bool is_left = axis == 0 && side == 0;
      if (is_left && skip_left) continue;
      add_quad(m, idx, q, n, {r, is_left ? left : 0});
    }
  }
}

BoundaryModel two_boxes() {  // box 1 = [0,1]^3, box 2 = [1,2]x[0,1]^2, sharing x = 1
  BoundaryModel m;
  std::map<std::tuple<double, double, double>, int32_t> idx;
  add_box(m, idx, {1, 0, 0}, {2, 1, 1}, 2, 1, false);  // its face x = 1 is [2, 1]
  add_box(m, idx, {0, 0, 0}, {1, 1, 1}, 1, 0, false);
  // Remove box 1's face x = 1 (region pair [1, 0] at x = 1): box 2 provides it.
  BoundaryModel out;
  out.vertices = m.vertices;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    bool at_one = true;
    for (const int32_t v : m.triangles[t]) at_one = at_one && m.vertices[v].x == 1.0;
    if (at_one && m.triangle_regions[t].from == 1) continue;
    out.triangles.push_back(m.triangles[t]);
    out.triangle_regions.push_back(m.triangle_regions[t]);
  }
  out.source = "two boxes";
  return out;
}

// One triangle, region 1 on its back (an open surface).
BoundaryModel one_open_triangle() {
  BoundaryModel m;
  m.vertices = {{0.0, 0.0, 0.0}, {1.0, 0.1, 0.0}, {0.3, 0.9, 0.2}};
  m.triangles = {{0, 1, 2}};
  m.triangle_regions = {{1, 0}};
  m.source = "one triangle";
  return m;
}

// The far field of one open triangle seen from distance D (the root node far): with the
// second-order term its error falls as D^-5 (doubling D divides it by ~32; a first-order far
// field gives ~16), and at D = 8 node radii it is far below 1e-3.
TEST(WindingNumbers, SecondOrderFarField) {
  const BoundaryModel m = one_open_triangle();
  WindingParams params;
  params.beta = 1.5;
  const WindingNumbers w(m, params);
  std::vector<double> fast(2), exact(2);
  const Vec3 direction = normalized(Vec3{0.3, -0.5, 0.8});
  std::vector<double> error;
  for (const double distance : {4.0, 8.0, 16.0}) {
    const Vec3 p = Vec3{0.4, 0.35, 0.07} + distance * direction;
    w.fast(p, fast);
    w.exact(p, exact);
    EXPECT_NE(exact[1], 0.0);
    error.push_back(std::abs(fast[1] - exact[1]));
  }
  EXPECT_GT(error[0] / error[1], 24.0);
  EXPECT_GT(error[1] / error[2], 24.0);
  EXPECT_LT(error[1], 1e-5);
}

// The gradient beside the value: the same value bits as fast_region, and the central
// differences of the sum, exact (beta 0) and hierarchical (a far triangle alone; two boxes with
// far and near nodes, where a difference that straddles a node's change from far to near, seen
// as two step sizes disagreeing, is not compared).
TEST(WindingNumbers, GradientMatchesDifferences) {
  const auto differences = [](const WindingNumbers& w, const Vec3& p, double beta, double h) {
    Vec3 g;
    for (int axis = 0; axis < 3; ++axis) {
      Vec3 e;
      e[axis] = h;
      g[axis] = (w.fast_region(p + e, 1, beta) - w.fast_region(p - e, 1, beta)) / (2.0 * h);
    }
    return g;
  };
  WindingParams far_params;
  far_params.beta = 1.5;
  const WindingNumbers triangle(one_open_triangle(), far_params);
  for (const double beta : {0.0, 1.5}) {
    for (const Vec3& p : {Vec3{0.3, 0.2, 0.5}, Vec3{0.3, 0.2, -0.05}, Vec3{2.0, 3.0, 1.0}, Vec3{-4.0, 1.0, 6.0}}) {
      Vec3 g;
      ASSERT_EQ(triangle.fast_region_gradient(p, 1, beta, g), triangle.fast_region(p, 1, beta));
      const Vec3 expected = differences(triangle, p, beta, 1e-6);
      EXPECT_LT(norm(g - expected), 1e-6 * (1.0 + norm(expected))) << beta << " " << p.x;
      EXPECT_GT(norm(g), 0.0);
    }
  }
  const BoundaryModel m = two_boxes();
  WindingParams params;
  params.max_leaf_triangles = 2;
  const WindingNumbers boxes(m, params);
  std::mt19937 random(11);
  std::uniform_real_distribution<double> coordinate(-1.0, 3.0);
  int compared = 0;
  for (int i = 0; i < 300; ++i) {
    const Vec3 p{coordinate(random), coordinate(random), coordinate(random)};
    for (const double beta : {0.0, 2.0, 4.0}) {
      Vec3 g;
      ASSERT_EQ(boxes.fast_region_gradient(p, 1, beta, g), boxes.fast_region(p, 1, beta));
      const Vec3 coarse = differences(boxes, p, beta, 2e-6), fine = differences(boxes, p, beta, 1e-6);
      if (norm(coarse - fine) > 1e-5 * (1.0 + norm(fine))) continue;
      ++compared;
      EXPECT_LT(norm(g - fine), 1e-5 * (1.0 + norm(fine))) << i << " " << beta;
    }
  }
  EXPECT_GT(compared, 850);
}

// One region's winding number alone is fast()'s value for it, to the bit, at any beta (exact
// at beta 0), on two boxes with three region slots; no such slot is refused.
TEST(WindingNumbers, OneRegionIsItsSlotOfAll) {
  const BoundaryModel m = two_boxes();
  WindingParams params;
  params.max_leaf_triangles = 2;
  const WindingNumbers w(m, params);
  ASSERT_EQ(w.region_slots(), 3);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> coordinate(-1.0, 3.0);
  std::vector<double> all(3);
  int far_and_near = 0;
  for (int i = 0; i < 200; ++i) {
    const Vec3 p{coordinate(random), coordinate(random), coordinate(random)};
    for (const double beta : {0.0, 1.0, 2.0, 4.0}) {
      w.fast(p, all, beta);
      for (int32_t region = 0; region < 3; ++region)
        ASSERT_EQ(w.fast_region(p, region, beta), all[static_cast<std::size_t>(region)])
            << beta << " " << region;
    }
    std::vector<double> exact(3);
    w.exact(p, exact);
    far_and_near += w.fast_region(p, 1, 1.0) != exact[1] ? 1 : 0;  // the far field was used
  }
  EXPECT_GT(far_and_near, 0);
  EXPECT_THROW(static_cast<void>(w.fast_region({0, 0, 0}, 3, 4.0)), InvalidInput);
  EXPECT_THROW(static_cast<void>(w.fast_region({0, 0, 0}, -1, 4.0)), InvalidInput);
}

TEST(BoundaryDistance, TwoBoxesSidesAndInterface) {
  const BoundaryModel m = two_boxes();
  ASSERT_EQ(m.triangles.size(), 22u);
  for (const auto structure : {DistanceStructure::octree, DistanceStructure::bvh}) {
    DistanceParams params;
    params.structure = structure;
    params.max_leaf_triangles = 2;
    const BoundaryDistance d(m, params);
    struct Case {
      Vec3 p;
      double dist;
      int32_t region;
    };
    const Case cases[] = {
        {{0.5, 0.5, 0.5}, 0.5, 1},   {{1.5, 0.5, 0.5}, 0.5, 2},  {{1.1, 0.5, 0.5}, 0.1, 2},
        {{0.9, 0.5, 0.5}, 0.1, 1},   {{-1, -1, -1}, std::sqrt(3.0), 0},
        {{1.0, -0.5, 0.5}, 0.5, 0},  // nearest: the junction edge x = 1, y = 0
        {{1.0, -0.5, -0.5}, std::sqrt(0.5), 0},  // the junction vertex (1, 0, 0)
        {{0.95, 0.05, 0.5}, 0.05, 1}, {{1.05, 0.05, 0.5}, 0.05, 2},
        {{3, 0.5, 0.5}, 1.0, 0},
    };
    for (const Case& k : cases) {
      const NearestResult r = d.nearest(k.p);
      EXPECT_NEAR(r.distance, k.dist, 1e-14) << k.p.x << " " << k.p.y << " " << k.p.z;
      EXPECT_EQ(r.region, k.region) << k.p.x << " " << k.p.y << " " << k.p.z;
      EXPECT_FALSE(r.region_from_winding);
      EXPECT_EQ(d.winding_numbers().region_of_exact(k.p), k.region);
      EXPECT_EQ(d.any_within(k.p, k.dist * 1.0001), true);
      EXPECT_EQ(d.any_within(k.p, k.dist * 0.9999), false);
      // With a witness: the same answers; a found triangle becomes the witness, a miss keeps it.
      for (const int32_t start : {-1, 0, r.triangle}) {
        int32_t witness = start;
        EXPECT_TRUE(d.any_within(k.p, k.dist * 1.0001, witness));
        if (structure == DistanceStructure::bvh) {  // the triangle found, within the radius
          ASSERT_GE(witness, 0);
          const Triangle& t = m.triangles[static_cast<std::size_t>(witness)];
          EXPECT_LE(closest_point_on_triangle(k.p, m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]])
                        .squared_distance,
                    k.dist * 1.0001 * k.dist * 1.0001);
        }
        int32_t kept = start;
        EXPECT_FALSE(d.any_within(k.p, k.dist * 0.9999, kept));
        EXPECT_EQ(kept, start);
      }
    }
    // The interface 1|2 is the square x = 1.
    const NearestResult i = d.nearest_between({0.2, 0.5, 0.5}, 2, 1);
    EXPECT_NEAR(i.distance, 0.8, 1e-14);
    EXPECT_EQ(i.region, 1);
    const NearestResult j = d.nearest_between({1.5, 1.5, 0.5}, 1, 2);  // nearest: its edge
    EXPECT_NEAR(j.distance, std::sqrt(0.5), 1e-14);
    EXPECT_EQ(j.region, 2);
    EXPECT_EQ(d.nearest_between({0, 0, 0}, 1, 3).triangle, -1);
    // On the surface: ambiguous, from the winding numbers (0.5 each side: exterior... or a box).
    EXPECT_TRUE(d.nearest({1.0, 0.5, 0.5}).region_from_winding);
  }
}

// triangles_near: exactly the triangles of the pair whose corners' box lies within the
// radius, each once, in increasing index, after what `out` held; both structures.
TEST(BoundaryDistance, TrianglesNearAreThoseWhoseBoxIsWithin) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  BoundaryModel soup;
  soup.source = "soup";
  for (int t = 0; t < 400; ++t) {
    const Vec3 centre{unit(rng), unit(rng), unit(rng)};
    const double size = 0.01 + 0.1 * unit(rng);
    const auto base = static_cast<int32_t>(soup.vertices.size());
    for (int k = 0; k < 3; ++k)
      soup.vertices.push_back(centre + size * Vec3{unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5});
    soup.triangles.push_back({base, base + 1, base + 2});
    soup.triangle_regions.push_back(t % 3 == 0 ? RegionPair{1, 2} : RegionPair{1, 0});
  }
  for (const auto structure : {DistanceStructure::octree, DistanceStructure::bvh}) {
    DistanceParams params;
    params.structure = structure;
    params.sides = false;
    const BoundaryDistance d(soup, params);
    for (int q = 0; q < 200; ++q) {
      const Vec3 p{1.4 * unit(rng) - 0.2, 1.4 * unit(rng) - 0.2, 1.4 * unit(rng) - 0.2};
      const double radius = 0.3 * unit(rng);
      const int32_t a = q % 3 == 0 ? -1 : 1;
      const int32_t b = q % 3 == 1 ? 2 : 0;
      std::vector<int32_t> expected{-7};
      for (std::size_t t = 0; t < soup.triangles.size(); ++t) {
        const RegionPair& r = soup.triangle_regions[t];
        if (a >= 0 && !(std::min(r.from, r.to) == std::min(a, b) && std::max(r.from, r.to) == std::max(a, b)))
          continue;
        Box3 box;
        for (const int32_t v : soup.triangles[t]) box.extend(soup.vertices[static_cast<std::size_t>(v)]);
        if (box.squared_distance(p) <= radius * radius) expected.push_back(static_cast<int32_t>(t));
      }
      std::vector<int32_t> found{-7};
      d.triangles_near(p, radius, a, b, found);
      EXPECT_EQ(found, expected) << "query " << q;
    }
    std::vector<int32_t> none;
    d.triangles_near({0.5, 0.5, 0.5}, 1.0, 3, 4, none);  // no triangle has the pair
    EXPECT_TRUE(none.empty());
  }
}

TEST(BoundaryDistance, RejectsBadInput) {
  BoundaryModel m = two_boxes();
  m.triangles[3][1] = 99;
  EXPECT_THROW(BoundaryDistance{m}, InvalidInput);
  BoundaryModel e;
  const BoundaryDistance empty(e);
  EXPECT_TRUE(std::isinf(empty.nearest({0, 0, 0}).distance));
  EXPECT_FALSE(empty.any_within({0, 0, 0}, 1.0));
}

}  // namespace
}  // namespace tetpress
