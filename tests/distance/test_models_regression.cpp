// Regression tests of the distance stage on every shared model: octree and BVH against brute
// force, sides against winding numbers, hierarchical winding numbers, self-intersections.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "distance/test_models.hpp"
#include "tetpress/distance.hpp"

namespace tetpress {
namespace {

struct ModelCase {
  std::string name;
  bool multi;
  int64_t self_intersections;  // per data/README.md (cow: 71 genuine crossings)
};

BoundaryModel load(const ModelCase& c) {
  const std::string dir = TETPRESS_DATA_DIR;
  return c.multi ? test::load_patch_complex(dir + "/multi/" + c.name)
                 : test::load_obj(dir + "/single/" + c.name + ".obj");
}

struct Brute {
  double d2 = std::numeric_limits<double>::infinity();
  int32_t triangle = -1;
};

Brute brute_nearest(const BoundaryModel& m, const Vec3& p, const std::vector<int32_t>* subset) {
  Brute b;
  const std::size_t n = subset ? subset->size() : m.triangles.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto t = subset ? (*subset)[i] : static_cast<int32_t>(i);
    const auto& tri = m.triangles[t];
    const double d2 = closest_point_on_triangle(p, m.vertices[tri[0]], m.vertices[tri[1]],
                                                m.vertices[tri[2]])
                          .squared_distance;
    if (d2 < b.d2) b = {d2, t};
  }
  return b;
}

// Query points: uniform in the bbox grown by 10%, near-surface (a random point of a random
// triangle moved along its normal by +-1e-3, 1e-6, 1e-10 of the diagonal), vertices, edge
// points, and points near the junction (3-triangle) edges.
std::vector<Vec3> sample_points(const BoundaryModel& m, std::size_t count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Box3 box = bounding_box(m);
  const Vec3 grow = 0.05 * box.size();
  box.min -= grow;
  box.max += grow;
  const double diag = box.diagonal();
  std::map<std::pair<int32_t, int32_t>, int> edge_use;
  for (const auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) {
      ++edge_use[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
    }
  }
  std::vector<std::pair<int32_t, int32_t>> junction;
  for (const auto& [e, c] : edge_use) {
    if (c > 2) junction.push_back(e);
  }
  std::vector<Vec3> pts;
  pts.reserve(count);
  const double offsets[] = {1e-3, -1e-3, 1e-6, -1e-6, 1e-10, -1e-10};
  auto pick = [&](std::size_t n) {
    return static_cast<std::size_t>(u(rng) * static_cast<double>(n)) % n;
  };
  while (pts.size() < count) {
    const int kind = static_cast<int>(pts.size() % 10);
    const auto& tri = m.triangles[pick(m.triangles.size())];
    const Vec3 a = m.vertices[tri[0]], b = m.vertices[tri[1]], c = m.vertices[tri[2]];
    if (kind < 4) {
      pts.push_back({box.min.x + u(rng) * (box.max.x - box.min.x),
                     box.min.y + u(rng) * (box.max.y - box.min.y),
                     box.min.z + u(rng) * (box.max.z - box.min.z)});
    } else if (kind < 7) {
      double s = u(rng), t = u(rng);
      if (s + t > 1) s = 1 - s, t = 1 - t;
      const Vec3 q = a + s * (b - a) + t * (c - a);
      pts.push_back(q + (offsets[pick(6)] * diag) * normalized(triangle_area_vector(a, b, c)));
    } else if (kind == 7) {
      pts.push_back(a);
    } else if (kind == 8) {
      pts.push_back(a + u(rng) * (b - a));
    } else if (!junction.empty()) {  // near a junction edge
      const auto& e = junction[pick(junction.size())];
      const Vec3 q = m.vertices[e.first] + u(rng) * (m.vertices[e.second] - m.vertices[e.first]);
      const double r = 1e-3 * diag;
      pts.push_back(q + Vec3{r * (2 * u(rng) - 1), r * (2 * u(rng) - 1), r * (2 * u(rng) - 1)});
    } else {
      pts.push_back(b + u(rng) * (c - b));
    }
  }
  return pts;
}

class Models : public ::testing::TestWithParam<ModelCase> {};

// Octree and BVH nearest / any_within / nearest_between equal brute force; the region of
// nearest() equals the exact winding-number region away from the surface.
TEST_P(Models, QueriesMatchBruteForce) {
  const BoundaryModel m = load(GetParam());
  const double diag = bounding_box(m).diagonal();
  // Brute force is O(points x triangles): 2,000 points (100,000 are compared against the
  // hierarchical winding numbers in SidesMatchWindingNumbers).
  const std::vector<Vec3> pts = sample_points(m, 2000, 1);
  std::map<std::pair<int32_t, int32_t>, std::vector<int32_t>> by_pair;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto rp = m.triangle_regions[t];
    by_pair[{std::min(rp.from, rp.to), std::max(rp.from, rp.to)}].push_back(
        static_cast<int32_t>(t));
  }
  std::vector<Brute> brute(pts.size());
  std::vector<int32_t> exact_region(pts.size(), -1);
  {
    const WindingNumbers w(m);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      brute[i] = brute_nearest(m, pts[i], nullptr);
      if (std::sqrt(brute[i].d2) > 1e-9 * diag && i % 6 == 0) {
        exact_region[i] = w.region_of_exact(pts[i]);  // O(triangles) too
      }
    }
  }
  // any_within_below: random values per triangle; every 8th point asks below one of four
  // thresholds, against the nearest of the triangles below it.
  std::vector<double> values(m.triangles.size());
  {
    std::mt19937 random(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (double& v : values) v = unit(random);
  }
  const auto threshold = [](std::size_t i) { return 0.2 * static_cast<double>(1 + (i / 8) % 4); };
  std::vector<Brute> brute_below(pts.size());
  for (std::size_t i = 0; i < pts.size(); i += 8) {
    std::vector<int32_t> below;
    for (std::size_t t = 0; t < values.size(); ++t)
      if (values[t] < threshold(i)) below.push_back(static_cast<int32_t>(t));
    brute_below[i] = brute_nearest(m, pts[i], &below);
  }
  for (const auto structure : {DistanceStructure::octree, DistanceStructure::bvh}) {
    DistanceParams params;
    params.structure = structure;
    const BoundaryDistance d(m, params);
    const TriangleMinima minima = d.minima(values);
    int32_t last_triangle = -1;
    for (std::size_t i = 0; i < pts.size(); i += 8) {
      const double bd = std::sqrt(brute_below[i].d2), below = threshold(i);
      const double radius = 0.05 * diag * static_cast<double>(i % 7);
      EXPECT_EQ(d.any_within_below(pts[i], radius, minima, below), brute_below[i].d2 <= radius * radius) << i;
      EXPECT_TRUE(d.any_within_below(pts[i], bd * (1 + 1e-9), minima, below)) << GetParam().name << " " << i;
      if (bd > 0) {
        EXPECT_FALSE(d.any_within_below(pts[i], bd * (1 - 1e-9), minima, below))
            << GetParam().name << " " << i;
      }
      EXPECT_FALSE(d.any_within_below(pts[i], 2.0 * diag, minima, 0.0));  // no value below 0
    }
    EXPECT_THROW(d.minima(std::vector<double>(values.size() + 1)), std::invalid_argument);
    int region_checked = 0;
    int region_wrong = 0;
    int ambiguous = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Vec3& p = pts[i];
      const Brute& b = brute[i];
      const double bd = std::sqrt(b.d2);
      const NearestResult r = d.nearest(p);
      ASSERT_NEAR(r.distance, bd, 1e-12 * bd + 1e-300) << GetParam().name << " point " << i;
      // A hint (any triangle, the last point's, or none that exists) changes nothing.
      const auto ntri = static_cast<int32_t>(m.triangles.size());
      for (const int32_t hint :
           {static_cast<int32_t>((i * 7919) % m.triangles.size()), last_triangle, ntri}) {
        const NearestResult h = d.nearest(p, hint);
        EXPECT_EQ(h.triangle, r.triangle) << i;
        EXPECT_EQ(h.distance, r.distance);
        EXPECT_EQ(h.closest, r.closest);
        EXPECT_EQ(h.region, r.region);
        const NearestResult c = d.closest(p, hint);
        EXPECT_EQ(c.triangle, r.triangle);
        EXPECT_EQ(c.distance, r.distance);
      }
      last_triangle = r.triangle;
      EXPECT_NEAR(norm(r.closest - p), r.distance, 1e-12 * diag);
      ambiguous += r.region_from_winding ? 1 : 0;
      if (exact_region[i] >= 0) {
        ++region_checked;
        region_wrong += r.region != exact_region[i] ? 1 : 0;
      }
      if (bd > 0) {
        EXPECT_EQ(d.any_within(p, bd * (1 + 1e-9)), true);
        EXPECT_EQ(d.any_within(p, bd * (1 - 1e-9)), false) << GetParam().name << " " << i;
      }
      const double radius = 0.05 * diag * static_cast<double>(i % 7);
      EXPECT_EQ(d.any_within(p, radius), b.d2 <= radius * radius);
      // With this point's nearest triangle, or any triangle, as the witness: the same answer.
      int32_t witness = i % 3 == 0 ? static_cast<int32_t>((i * 7919) % m.triangles.size()) : last_triangle;
      EXPECT_EQ(d.any_within(p, radius, witness), b.d2 <= radius * radius) << i;
      if (i % (structure == DistanceStructure::octree ? 8 : 32) == 0) {
        for (const auto& [pr, tris] : by_pair) {
          const Brute bp = brute_nearest(m, p, &tris);
          const NearestResult rp = d.nearest_between(p, pr.second, pr.first);
          ASSERT_NEAR(rp.distance, std::sqrt(bp.d2), 1e-12 * std::sqrt(bp.d2) + 1e-300);
          // Hints of the pair, of any pair, or none: the same answer.
          for (const int32_t hint : {tris[(i * 31) % tris.size()], r.triangle, -1}) {
            const NearestResult hp = d.nearest_between(p, pr.second, pr.first, hint);
            EXPECT_EQ(hp.triangle, rp.triangle);
            EXPECT_EQ(hp.closest, rp.closest);
            EXPECT_EQ(hp.region, rp.region);
            EXPECT_EQ(d.closest_between(p, pr.first, pr.second, hint).triangle, rp.triangle);
          }
          if (std::sqrt(bp.d2) > 1e-9 * diag) {
            // -1: p lies in the plane of an open interface's boundary edge, beyond it.
            EXPECT_TRUE(rp.region == pr.first || rp.region == pr.second ||
                        (rp.region == -1 && rp.feature.kind != FeatureKind::face))
                << rp.region << " feature " << int(rp.feature.kind) << " " << rp.distance;
          }
        }
      }
    }
    // cow.obj crosses itself (71 pairs), where pseudo-normal sides and winding numbers may
    // legitimately differ; every other model must agree everywhere.
    if (GetParam().self_intersections == 0) {
      EXPECT_EQ(region_wrong, 0) << GetParam().name << ": " << region_checked << " checked";
    } else {
      EXPECT_LE(region_wrong, region_checked / 50) << GetParam().name;
    }
    RecordProperty("ambiguous_sides", ambiguous);
    std::printf("[ %s %s ] %d/%d sides differ from exact winding; %d of %zu sides ambiguous "
                "(winding fallback)\n",
                GetParam().name.c_str(), structure == DistanceStructure::octree ? "octree" : "bvh",
                region_wrong, region_checked, ambiguous, pts.size());
  }
}

// The model's unordered region pairs (lower id first), sorted.
std::vector<std::pair<int32_t, int32_t>> region_pairs(const BoundaryModel& m) {
  std::vector<std::pair<int32_t, int32_t>> pairs;
  for (const RegionPair& rp : m.triangle_regions)
    pairs.emplace_back(std::min(rp.from, rp.to), std::max(rp.from, rp.to));
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

// Built without sides (DistanceParams::sides = false, as the fidelity measure builds it), the
// structure answers closest() and closest_between() exactly as the full one answers nearest()
// and nearest_between() (same distance, triangle and point), and refuses the side queries.
TEST_P(Models, ClosestPointsWithoutSides) {
  const BoundaryModel m = load(GetParam());
  const std::vector<Vec3> pts = sample_points(m, 2000, 3);
  const std::vector<std::pair<int32_t, int32_t>> pairs = region_pairs(m);
  const BoundaryDistance full(m);
  DistanceParams params;
  params.sides = false;
  const BoundaryDistance bare(m, params);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const NearestResult a = full.nearest(pts[i]);
    const NearestResult b = bare.closest(pts[i]);
    ASSERT_EQ(a.distance, b.distance) << GetParam().name << " point " << i;
    ASSERT_EQ(a.triangle, b.triangle);
    ASSERT_EQ(a.closest, b.closest);
    EXPECT_EQ(b.region, -1);
    const auto& [lo, hi] = pairs[i % pairs.size()];
    const NearestResult c = full.nearest_between(pts[i], lo, hi);
    const NearestResult d = bare.closest_between(pts[i], lo, hi);
    ASSERT_EQ(c.distance, d.distance);
    ASSERT_EQ(c.triangle, d.triangle);
  }
  EXPECT_THROW((void)bare.nearest(pts[0]), std::logic_error);
  EXPECT_THROW((void)bare.nearest_between(pts[0], pairs[0].first, pairs[0].second), std::logic_error);
  EXPECT_THROW((void)bare.region_of(pts[0]), std::logic_error);
  EXPECT_THROW((void)bare.winding_numbers(), std::logic_error);
}

// Without winding numbers the pseudo-normal sides and every interface query are the same.
TEST_P(Models, PseudoNormalSidesWithoutWindingNumbers) {
  const BoundaryModel m = load(GetParam());
  const std::vector<Vec3> pts = sample_points(m, 2000, 5);
  const BoundaryDistance full(m);
  DistanceParams params;
  params.winding_numbers = false;
  const BoundaryDistance sides(m, params);
  const std::vector<std::pair<int32_t, int32_t>> pairs = region_pairs(m);
  int ambiguous = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const NearestResult a = full.nearest_by_pseudo_normals(pts[i]);
    const NearestResult b = sides.nearest_by_pseudo_normals(pts[i]);
    ASSERT_EQ(a.distance, b.distance) << GetParam().name << " point " << i;
    ASSERT_EQ(a.triangle, b.triangle);
    ASSERT_EQ(a.region, b.region);
    ambiguous += b.region < 0 ? 1 : 0;
    const auto& [lo, hi] = pairs[i % pairs.size()];
    const NearestResult c = full.nearest_between(pts[i], lo, hi);
    const NearestResult d = sides.nearest_between(pts[i], lo, hi);
    ASSERT_EQ(c.region, d.region);
    ASSERT_EQ(c.triangle, d.triangle);
  }
  EXPECT_LT(ambiguous, static_cast<int>(pts.size()));
  EXPECT_THROW((void)sides.nearest(pts[0]), std::logic_error);
  EXPECT_THROW((void)sides.region_of(pts[0]), std::logic_error);
  EXPECT_THROW((void)sides.winding_numbers(), std::logic_error);
}

// 100,000 points: nearest().region against the hierarchical winding numbers, and the
// hierarchical winding numbers against the exact ones (on a subset) within 1e-3.
TEST_P(Models, SidesMatchWindingNumbers) {
  const BoundaryModel m = load(GetParam());
  const double diag = bounding_box(m).diagonal();
  const BoundaryDistance d(m);
  const WindingNumbers& w = d.winding_numbers();
  const std::vector<Vec3> pts = sample_points(m, 100000, 2);
  std::atomic<int> wrong{0}, checked{0}, ambiguous{0};
  tbb::parallel_for(std::size_t{0}, pts.size(), [&](std::size_t i) {
    const NearestResult r = d.nearest(pts[i]);
    ambiguous += r.region_from_winding ? 1 : 0;
    if (r.distance <= 1e-9 * diag) return;
    ++checked;
    wrong += r.region != w.region_of(pts[i]) ? 1 : 0;
  });
  if (GetParam().self_intersections == 0) {
    EXPECT_EQ(wrong.load(), 0) << GetParam().name;
  } else {
    EXPECT_LE(wrong.load(), checked.load() / 50) << GetParam().name;
  }
  // Second-order far field at the default beta = 4: within 1e-3 of the exact sums (max 2.4e-4
  // spot, 2.7e-4 fandisk, 4.5e-4 saltdome; 6.6e-3 / 6.1e-3 / 7.6e-3 at beta = 2, where the
  // first-order one alone was off by up to 3.6e-2 and needed beta ~ 10 for 1e-3).
  std::vector<double> fast(static_cast<std::size_t>(w.region_slots()));
  std::vector<double> exact(fast.size());
  double max_err = 0.0;
  for (std::size_t i = 0; i < pts.size(); i += 200) {
    w.fast(pts[i], fast);
    w.exact(pts[i], exact);
    for (std::size_t r = 0; r < fast.size(); ++r) {
      max_err = std::max(max_err, std::abs(fast[r] - exact[r]));
    }
  }
  EXPECT_LT(max_err, 1e-3) << GetParam().name;
  // The coarse first look of WindingSolid (beta = 2, decided when |w - 1/2| > 0.1) must stay
  // well inside its margin (measured: at most 7.6e-3 here; 4.0e-2 at beta = 1.5).
  double coarse_err = 0.0;
  for (std::size_t i = 0; i < pts.size(); i += 200) {
    w.fast(pts[i], fast, 2.0);
    w.exact(pts[i], exact);
    for (std::size_t r = 0; r < fast.size(); ++r) coarse_err = std::max(coarse_err, std::abs(fast[r] - exact[r]));
  }
  EXPECT_LT(coarse_err, 0.02) << GetParam().name;
  std::printf("[ %s ] winding max |fast - exact| at beta 2: %.2e\n", GetParam().name.c_str(), coarse_err);
  std::printf("[ %s ] %d/%d sides differ from hierarchical winding, %d ambiguous; winding "
              "max |fast - exact| = %.2e\n",
              GetParam().name.c_str(), wrong.load(), checked.load(), ambiguous.load(), max_err);
}

// The same queries from 2 TBB threads give the same results as one thread.
TEST_P(Models, ThreadSafe) {
  const BoundaryModel m = load(GetParam());
  const BoundaryDistance d(m);
  const std::vector<Vec3> pts = sample_points(m, 20000, 3);
  std::vector<NearestResult> serial(pts.size()), parallel(pts.size());
  std::vector<char> within_s(pts.size()), within_p(pts.size());
  const double r = 0.01 * bounding_box(m).diagonal();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    serial[i] = d.nearest(pts[i]);
    within_s[i] = d.any_within(pts[i], r);
  }
  tbb::task_arena arena(2);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, pts.size(), [&](std::size_t i) {
      parallel[i] = d.nearest(pts[i]);
      within_p[i] = d.any_within(pts[i], r);
    });
  });
  for (std::size_t i = 0; i < pts.size(); ++i) {
    ASSERT_EQ(serial[i].distance, parallel[i].distance);
    ASSERT_EQ(serial[i].triangle, parallel[i].triangle);
    ASSERT_EQ(serial[i].region, parallel[i].region);
    ASSERT_EQ(within_s[i], within_p[i]);
  }
}

TEST_P(Models, SelfIntersections) {
  const BoundaryModel m = load(GetParam());
  const SelfIntersectionReport rep = count_self_intersections(m);
  // cow.obj: 71 crossing pairs sharing no vertex (the README's genuine crossings), plus pairs
  // that share one vertex and cross elsewhere (counted separately; see the report).
  EXPECT_EQ(rep.disjoint_pairs, GetParam().self_intersections) << GetParam().name;
  if (GetParam().self_intersections == 0) {
    EXPECT_EQ(rep.total(), 0) << GetParam().name;
  }
  std::printf("[ %s ] self-intersections: %lld disjoint + %lld sharing a vertex\n",
              GetParam().name.c_str(), static_cast<long long>(rep.disjoint_pairs),
              static_cast<long long>(rep.vertex_sharing_pairs));
}

INSTANTIATE_TEST_SUITE_P(
    Shared, Models,
    ::testing::Values(ModelCase{"spot", false, 0}, ModelCase{"cheburashka", false, 0},
                      ModelCase{"homer", false, 0}, ModelCase{"rocker-arm", false, 0},
                      ModelCase{"fandisk", false, 0}, ModelCase{"cow", false, 71},
                      ModelCase{"cgal_complex", true, 0}, ModelCase{"saltdome", true, 0},
                      ModelCase{"nested_spheres", true, 0}, ModelCase{"boxes_sphere", true, 0}),
    [](const auto& param_info) {
      std::string n = param_info.param.name;
      std::replace(n.begin(), n.end(), '-', '_');
      return n;
    });

}  // namespace
}  // namespace tetpress
