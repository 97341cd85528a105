// Tests of the local feature size (inner / outer medial radius by shrinking balls): sphere,
// slab, torus, stacked regions, a thin gap, determinism, bad input, and the shared models.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <tuple>

#include <tbb/task_arena.h>

#include "distance/test_models.hpp"
#include "tetpress/distance.hpp"
#include "tetpress/errors.hpp"

namespace tetpress {
namespace {

double enclosed_volume(const BoundaryModel& m) {
  double v6 = 0.0;
  for (const auto& t : m.triangles) {
    v6 += signed_volume6({}, m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]);
  }
  return v6 / 6.0;
}

// Icosahedron refined `levels` times by edge midpoints pushed onto the sphere (20 * 4^levels
// triangles), outward.
BoundaryModel icosphere(double radius, int levels) {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  BoundaryModel m;
  for (const Vec3& p : {Vec3{-1, g, 0}, Vec3{1, g, 0}, Vec3{-1, -g, 0}, Vec3{1, -g, 0},
                        Vec3{0, -1, g}, Vec3{0, 1, g}, Vec3{0, -1, -g}, Vec3{0, 1, -g},
                        Vec3{g, 0, -1}, Vec3{g, 0, 1}, Vec3{-g, 0, -1}, Vec3{-g, 0, 1}}) {
    m.vertices.push_back(radius * normalized(p));
  }
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int32_t, int32_t>, int32_t> mid;
    auto midpoint = [&](int32_t a, int32_t b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.vertices.push_back(radius * normalized(m.vertices[a] + m.vertices[b]));
      const auto id = static_cast<int32_t>(m.vertices.size() - 1);
      mid.emplace(key, id);
      return id;
    };
    std::vector<Triangle> next;
    for (const auto& t : m.triangles) {
      const int32_t ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      next.push_back({t[0], ab, ca});
      next.push_back({t[1], bc, ab});
      next.push_back({t[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    m.triangles = std::move(next);
  }
  m.triangle_regions.assign(m.triangles.size(), {1, 0});
  m.source = "icosphere";
  return m;
}

// Append the box [lo, hi] with n[axis] grid steps per axis, outward normals (region pair
// `regions`), into m; vertices keyed by their exact coordinates so boxes can share faces.
void add_box(BoundaryModel& m, std::map<std::tuple<double, double, double>, int32_t>& index,
             const Vec3& lo, const Vec3& hi, std::array<int, 3> n, RegionPair regions) {
  auto coord = [&](int axis, int i) {
    return i == n[axis] ? hi[axis] : lo[axis] + (hi[axis] - lo[axis]) * i / n[axis];
  };
  auto vertex = [&](std::array<int, 3> ijk) {
    const Vec3 p{coord(0, ijk[0]), coord(1, ijk[1]), coord(2, ijk[2])};
    const auto [it, fresh] =
        index.emplace(std::tuple{p.x, p.y, p.z}, static_cast<int32_t>(m.vertices.size()));
    if (fresh) m.vertices.push_back(p);
    return it->second;
  };
  for (int a = 0; a < 3; ++a) {
    const int u = (a + 1) % 3, w = (a + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      for (int i = 0; i < n[u]; ++i) {
        for (int j = 0; j < n[w]; ++j) {
          std::array<int32_t, 4> q{};
          const int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
          for (int k = 0; k < 4; ++k) {
            std::array<int, 3> ijk{};
            ijk[a] = side * n[a];
            ijk[u] = i + di[k];
            ijk[w] = j + dj[k];
            q[k] = vertex(ijk);
          }
          // e_u x e_w = e_a: outward on the max side, flipped on the min side.
          if (side == 1) {
            m.triangles.push_back({q[0], q[1], q[2]});
            m.triangles.push_back({q[0], q[2], q[3]});
          } else {
            m.triangles.push_back({q[0], q[2], q[1]});
            m.triangles.push_back({q[0], q[3], q[2]});
          }
          m.triangle_regions.push_back(regions);
          m.triangle_regions.push_back(regions);
        }
      }
    }
  }
}

BoundaryModel box_model(const Vec3& lo, const Vec3& hi, std::array<int, 3> n) {
  BoundaryModel m;
  std::map<std::tuple<double, double, double>, int32_t> index;
  add_box(m, index, lo, hi, n, {1, 0});
  m.source = "box";
  return m;
}

// Torus around the z axis: centre-line radius big, tube radius small; nu x nv quads.
BoundaryModel torus(double big, double small, int nu, int nv) {
  BoundaryModel m;
  for (int i = 0; i < nu; ++i) {
    const double u = 2.0 * std::numbers::pi * i / nu;
    for (int j = 0; j < nv; ++j) {
      const double v = 2.0 * std::numbers::pi * j / nv;
      m.vertices.push_back({(big + small * std::cos(v)) * std::cos(u),
                            (big + small * std::cos(v)) * std::sin(u), small * std::sin(v)});
    }
  }
  auto id = [&](int i, int j) { return static_cast<int32_t>((i % nu) * nv + (j % nv)); };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  m.triangle_regions.assign(m.triangles.size(), {1, 0});
  m.source = "torus";
  return m;
}

struct Summary {
  double min = 0, median = 0, max = 0;
};
Summary summarize(std::vector<double> r) {
  std::sort(r.begin(), r.end());
  return {r.front(), r[r.size() / 2], r.back()};
}

TEST(FeatureSize, SphereRadiusEverywhere) {
  const BoundaryModel m = icosphere(2.0, 3);  // 1280 triangles, 642 vertices
  ASSERT_GT(enclosed_volume(m), 0.0);
  const BoundaryDistance d(m);
  const std::vector<double> r = inner_medial_radius(m, d);
  ASSERT_EQ(r.size(), m.vertices.size());
  for (const double x : r) EXPECT_NEAR(x, 2.0, 0.02 * 2.0);
  // Outside a convex body nothing limits the ball: the maximum radius everywhere.
  const double r_max = 0.5 * bounding_box(m).diagonal();
  for (const double x : outer_medial_radius(m, d)) EXPECT_DOUBLE_EQ(x, r_max);
}

TEST(FeatureSize, SlabHalfThickness) {
  const BoundaryModel m = box_model({0, 0, 0}, {1, 1, 0.1}, {20, 20, 2});
  const BoundaryDistance d(m);
  const std::vector<double> r = inner_medial_radius(m, d);
  const double r_min = 1e-4 * bounding_box(m).diagonal();
  int middle = 0;
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    const Vec3& p = m.vertices[v];
    EXPECT_GE(r[v], r_min);
    EXPECT_LE(r[v], 0.075) << "vertex " << v;  // never far above the half thickness
    if (p.x >= 0.05 && p.x <= 0.95 && p.y >= 0.05 && p.y <= 0.95) {
      EXPECT_NEAR(r[v], 0.05, 1e-9) << "vertex " << v;
      ++middle;
    }
  }
  EXPECT_EQ(middle, 2 * 19 * 19);
}

TEST(FeatureSize, TorusTubeRadius) {
  const BoundaryModel m = torus(1.0, 0.2, 64, 24);
  ASSERT_GT(enclosed_volume(m), 0.0);
  const BoundaryDistance d(m);
  for (const double x : inner_medial_radius(m, d)) EXPECT_NEAR(x, 0.2, 0.03 * 0.2);
  // Outside: the hole (radius 0.8) limits the inner-equator vertices to about 0.8.
  const std::vector<double> outer = outer_medial_radius(m, d);
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    const Vec3& p = m.vertices[v];
    if (std::hypot(p.x, p.y) < 0.8 + 1e-9) {
      EXPECT_NEAR(outer[v], 0.8, 0.03 * 0.8);
    }
  }
}

TEST(FeatureSize, StackedRegionsTakeTheThinnerSide) {
  // Region 1: [0,1]^2 x [-1,0]; region 2, a slab [0,1]^2 x [0,0.1] on top of it. Both boxes
  // share the vertex map, so the face z = 0 is built twice from the same vertices: keep region
  // 1's copy as the 1|2 interface (its normal points from 1 into 2), drop region 2's.
  std::map<std::tuple<double, double, double>, int32_t> index;
  BoundaryModel both;
  add_box(both, index, {0, 0, -1}, {1, 1, 0}, {10, 10, 10}, {1, 0});
  const std::size_t below = both.triangles.size();
  add_box(both, index, {0, 0, 0}, {1, 1, 0.1}, {10, 10, 1}, {2, 0});
  BoundaryModel merged;
  merged.vertices = both.vertices;
  merged.source = "stacked";
  for (std::size_t t = 0; t < both.triangles.size(); ++t) {
    const auto& tri = both.triangles[t];
    const bool interface = both.vertices[tri[0]].z == 0.0 && both.vertices[tri[1]].z == 0.0 &&
                           both.vertices[tri[2]].z == 0.0;
    if (interface && t >= below) continue;
    merged.triangles.push_back(tri);
    merged.triangle_regions.push_back(interface ? RegionPair{1, 2} : both.triangle_regions[t]);
  }
  const BoundaryDistance d(merged);
  const std::vector<double> r = inner_medial_radius(merged, d);
  int interface_middle = 0, bottom_centre = 0;
  for (std::size_t v = 0; v < merged.vertices.size(); ++v) {
    const Vec3& p = merged.vertices[v];
    if (p.x < 0.05 || p.x > 0.95 || p.y < 0.05 || p.y > 0.95) continue;
    if (p.z == 0.0 || p.z == 0.1) {  // both sides of the slab: limited by region 2
      EXPECT_NEAR(r[v], 0.05, 1e-9) << "vertex " << v;
      ++interface_middle;
    }
    if (p.z == -1.0 && std::abs(p.x - 0.5) < 1e-9 && std::abs(p.y - 0.5) < 1e-9) {
      EXPECT_NEAR(r[v], 0.5, 1e-9);  // the largest ball in the unit cube
      ++bottom_centre;
    }
  }
  EXPECT_EQ(interface_middle, 2 * 9 * 9);
  EXPECT_EQ(bottom_centre, 1);
}

TEST(FeatureSize, OuterRadiusAcrossAThinGap) {
  // Two slabs 0.3 thick, 0.1 apart, one region: the gap gives an outer radius of 0.05.
  BoundaryModel m;
  std::map<std::tuple<double, double, double>, int32_t> index;
  add_box(m, index, {0, 0, 0}, {1, 1, 0.3}, {10, 10, 3}, {1, 0});
  add_box(m, index, {0, 0, 0.4}, {1, 1, 0.7}, {10, 10, 3}, {1, 0});
  m.source = "two slabs";
  const BoundaryDistance d(m);
  const std::vector<double> outer = outer_medial_radius(m, d);
  const std::vector<double> inner = inner_medial_radius(m, d);
  int facing = 0;
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    const Vec3& p = m.vertices[v];
    if (p.x < 0.05 || p.x > 0.95 || p.y < 0.05 || p.y > 0.95) continue;
    if (p.z == 0.3 || p.z == 0.4) {
      EXPECT_NEAR(outer[v], 0.05, 1e-9);
      ++facing;
      // Inside, 0.15 (half the slab) wherever that ball fits between the side walls.
      if (p.x >= 0.15 && p.x <= 0.85 && p.y >= 0.15 && p.y <= 0.85) {
        EXPECT_NEAR(inner[v], 0.15, 1e-9);
      }
    }
  }
  EXPECT_EQ(facing, 2 * 9 * 9);
}

TEST(FeatureSize, DeterministicAcrossThreadCounts) {
  const BoundaryModel m = torus(1.0, 0.3, 40, 16);
  const BoundaryDistance d(m);
  std::vector<double> one, many;
  tbb::task_arena(1).execute([&] { one = inner_medial_radius(m, d); });
  tbb::task_arena(4).execute([&] { many = inner_medial_radius(m, d); });
  EXPECT_EQ(one, many);
}

TEST(FeatureSize, EdgeCasesAndBadInput) {
  BoundaryModel m = box_model({0, 0, 0}, {1, 1, 1}, {1, 1, 1});
  m.vertices.push_back({5, 5, 5});  // used by no triangle: the maximum radius
  const BoundaryDistance d(m);
  const std::vector<double> r = inner_medial_radius(m, d);
  const double diag = bounding_box(m).diagonal();
  EXPECT_DOUBLE_EQ(r.back(), 0.5 * diag);
  // The corners of a cube keep the thickness behind them (about 0.5), not the floor.
  for (std::size_t v = 0; v + 1 < r.size(); ++v) {
    EXPECT_GT(r[v], 0.4);
    EXPECT_LT(r[v], 0.75);
  }
  // A sharp filter (separation 100 deg < the corner's 109.5): the faces beyond the corner's own
  // triangles limit it, to a fraction of the grid step (0.1) instead of the thickness.
  FeatureSizeParams sharp;
  sharp.min_separation_degrees = 100.0;
  const BoundaryModel fine = box_model({0, 0, 0}, {1, 1, 1}, {10, 10, 10});
  const BoundaryDistance fine_distance(fine);
  const std::vector<double> blunt = inner_medial_radius(fine, fine_distance);
  const std::vector<double> pointed = inner_medial_radius(fine, fine_distance, sharp);
  int corners = 0;
  for (std::size_t v = 0; v < fine.vertices.size(); ++v) {
    const Vec3& p = fine.vertices[v];
    if ((p.x == 0 || p.x == 1) && (p.y == 0 || p.y == 1) && (p.z == 0 || p.z == 1)) {
      EXPECT_GT(blunt[v], 0.4);
      EXPECT_LT(pointed[v], 0.1);
      ++corners;
    }
  }
  EXPECT_EQ(corners, 8);
  for (const auto& bad : {FeatureSizeParams{0, 1e-4, 0.5, 120.0},
                          FeatureSizeParams{30, 0.0, 0.5, 120.0},
                          FeatureSizeParams{30, 0.1, 0.01, 120.0},
                          FeatureSizeParams{30, 1e-4, 0.5, 0.0},
                          FeatureSizeParams{30, 1e-4, 0.5, 181.0}}) {
    EXPECT_THROW(inner_medial_radius(m, d, bad), InvalidInput);
  }
}

// ------------------------------------------------------------------ shared models

TEST(FeatureSizeModels, CheburashkaEarsAreThin) {
  const BoundaryModel m = test::load_obj(std::string(TETPRESS_DATA_DIR) + "/single/cheburashka.obj");
  const BoundaryDistance d(m);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<double> r = inner_medial_radius(m, d);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double diag = bounding_box(m).diagonal();
  // Ears: the two big discs at the top sides (y > 0.7, |x - 0.5| > 0.3); head: the middle.
  std::vector<double> ears, head;
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    const Vec3& p = m.vertices[v];
    if (p.y > 0.7 && std::abs(p.x - 0.5) > 0.3) ears.push_back(r[v]);
    if (p.y > 0.45 && std::abs(p.x - 0.5) < 0.15) head.push_back(r[v]);
  }
  ASSERT_FALSE(ears.empty());
  ASSERT_FALSE(head.empty());
  const Summary all = summarize(r), e = summarize(ears), h = summarize(head);
  std::printf("cheburashka: %zu vertices, %.3f s; radius / diagonal min %.4g median %.4g max %.4g;"
              " ears (%zu) median %.4g, head (%zu) median %.4g\n",
              m.vertices.size(), seconds, all.min / diag, all.median / diag, all.max / diag,
              ears.size(), e.median / diag, head.size(), h.median / diag);
  EXPECT_LT(e.median, 0.25 * h.median);
  for (const double x : r) {
    EXPECT_GE(x, 1e-4 * diag);
    EXPECT_LE(x, 0.5 * diag);
  }
}

TEST(FeatureSizeModels, SaltdomeLayers) {
  const BoundaryModel m = test::load_patch_complex(std::string(TETPRESS_DATA_DIR) + "/multi/saltdome");
  const BoundaryDistance d(m);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<double> r = inner_medial_radius(m, d);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Summary all = summarize(r);
  std::printf("saltdome: %zu vertices, %.3f s; radius min %.4g median %.4g max %.4g\n",
              m.vertices.size(), seconds, all.min, all.median, all.max);
  // The model is 10 x 8 x 5 cut into 4 layers: no ball is wider than the thickest layer
  // (at most the 5-unit height), and none reaches the floor on these smooth interfaces.
  const double diag = bounding_box(m).diagonal();
  for (const double x : r) {
    EXPECT_GT(x, 1e-4 * diag);
    EXPECT_LT(x, 2.5);
  }
}

}  // namespace
}  // namespace tetpress
