// Benchmarks of the distance stage: build time and nearest / any_within throughput of the
// octree and the BVH, against brute force and CGAL's AABB_tree (when CGAL is available).
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>

#include "distance/test_models.hpp"
#include "tetpress/distance.hpp"

#ifdef TETPRESS_HAVE_CGAL
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>
#endif

namespace {
using namespace tetpress;

BoundaryModel sphere(int lat, int lon) {  // UV sphere, radius 1: 2 lon (lat - 1) triangles
  BoundaryModel m;
  m.vertices.push_back({0, 0, 1});
  for (int i = 1; i < lat; ++i) {
    const double th = std::numbers::pi * i / lat;
    for (int j = 0; j < lon; ++j) {
      const double ph = 2 * std::numbers::pi * j / lon;
      m.vertices.push_back({std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)});
    }
  }
  m.vertices.push_back({0, 0, -1});
  const auto south = static_cast<int32_t>(m.vertices.size() - 1);
  auto ring = [&](int i, int j) { return 1 + (i - 1) * lon + (j % lon); };
  for (int j = 0; j < lon; ++j) {
    m.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
    m.triangles.push_back({south, ring(lat - 1, j + 1), ring(lat - 1, j)});
  }
  for (int i = 1; i + 1 < lat; ++i) {
    for (int j = 0; j < lon; ++j) {
      m.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  }
  m.triangle_regions.assign(m.triangles.size(), {1, 0});
  return m;
}

struct Data {
  BoundaryModel model;
  std::vector<Vec3> near, uniform;
};

Data make(BoundaryModel m) {
  Data d{std::move(m), {}, {}};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Box3 box = bounding_box(d.model);
  const double diag = box.diagonal();
  for (int i = 0; i < 20000; ++i) {
    d.uniform.push_back({box.min.x + u(rng) * (box.max.x - box.min.x),
                         box.min.y + u(rng) * (box.max.y - box.min.y),
                         box.min.z + u(rng) * (box.max.z - box.min.z)});
    const auto& t = d.model.triangles[static_cast<std::size_t>(u(rng) * d.model.triangles.size()) %
                                      d.model.triangles.size()];
    const Vec3 a = d.model.vertices[t[0]], b = d.model.vertices[t[1]], c = d.model.vertices[t[2]];
    const Vec3 n = normalized(triangle_area_vector(a, b, c));
    d.near.push_back((a + b + c) / 3.0 + ((2 * u(rng) - 1) * 0.01 * diag) * n);
  }
  return d;
}

const Data& data(int which) {
  if (which == 0) {
    static const Data salt =
        make(test::load_patch_complex(std::string(TETPRESS_DATA_DIR) + "/multi/saltdome"));
    return salt;
  }
  static const Data sph = make(sphere(501, 1000));
  return sph;
}
const char* name(int which) { return which == 0 ? "saltdome" : "sphere1M"; }

const BoundaryDistance& distance(int which, DistanceStructure s) {
  static std::unique_ptr<BoundaryDistance> cache[2][2];
  auto& c = cache[which][static_cast<int>(s)];
  if (!c) {
    DistanceParams p;
    p.structure = s;
    c = std::make_unique<BoundaryDistance>(data(which).model, p);
  }
  return *c;
}

void BM_Build(benchmark::State& st) {
  const int which = static_cast<int>(st.range(0));
  DistanceParams p;
  p.structure = static_cast<DistanceStructure>(st.range(1));
  const Data& d = data(which);
  for (auto _ : st) benchmark::DoNotOptimize(BoundaryDistance(d.model, p));
  st.SetLabel(std::string(name(which)) + (st.range(1) ? " bvh" : " octree"));
}

void BM_Nearest(benchmark::State& st) {
  const int which = static_cast<int>(st.range(0));
  const auto s = static_cast<DistanceStructure>(st.range(1));
  const bool uniform = st.range(2) != 0;
  const BoundaryDistance& bd = distance(which, s);
  const auto& pts = uniform ? data(which).uniform : data(which).near;
  std::size_t i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(bd.nearest(pts[i++ % pts.size()]));
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations()));
  st.SetLabel(std::string(name(which)) + (st.range(1) ? " bvh" : " octree") +
              (uniform ? " uniform" : " near"));
}

// Closest points near the boundary, started (range 1) from the triangle of the answer at a point
// nearby (the same point moved by 0.1% of the diagonal), as the step loops and the smoothing do.
void BM_ClosestHinted(benchmark::State& st) {
  const int which = static_cast<int>(st.range(0));
  const bool hinted = st.range(1) != 0;
  const BoundaryDistance& bd = distance(which, DistanceStructure::bvh);
  const auto& pts = data(which).near;
  const double step = 0.001 * bounding_box(data(which).model).diagonal();
  std::vector<int32_t> hints(pts.size(), -1);
  if (hinted)
    for (std::size_t k = 0; k < pts.size(); ++k)
      hints[k] = bd.closest(pts[k] + Vec3{step, step, step}).triangle;
  std::size_t i = 0;
  for (auto _ : st) {
    const std::size_t k = i++ % pts.size();
    benchmark::DoNotOptimize(bd.closest(pts[k], hints[k]));
  }
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations()));
  st.SetLabel(std::string(name(which)) + (hinted ? " hinted" : " from the root"));
}

void BM_AnyWithin(benchmark::State& st) {  // radius 1% of the diagonal, uniform points
  const int which = static_cast<int>(st.range(0));
  const auto s = static_cast<DistanceStructure>(st.range(1));
  const BoundaryDistance& bd = distance(which, s);
  const auto& pts = data(which).uniform;
  const double r = 0.01 * bounding_box(data(which).model).diagonal();
  std::size_t i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(bd.any_within(pts[i++ % pts.size()], r));
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations()));
  st.SetLabel(std::string(name(which)) + (st.range(1) ? " bvh" : " octree"));
}

void BM_BruteForce(benchmark::State& st) {
  const Data& d = data(static_cast<int>(st.range(0)));
  std::size_t i = 0;
  for (auto _ : st) {
    const Vec3& p = d.near[i++ % d.near.size()];
    double best = 1e300;
    for (const auto& t : d.model.triangles) {
      best = std::min(best, closest_point_on_triangle(p, d.model.vertices[t[0]], d.model.vertices[t[1]],
                                                      d.model.vertices[t[2]])
                                .squared_distance);
    }
    benchmark::DoNotOptimize(best);
  }
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations()));
  st.SetLabel(name(static_cast<int>(st.range(0))));
}

#ifdef TETPRESS_HAVE_CGAL
using K = CGAL::Simple_cartesian<double>;
using Tri = K::Triangle_3;
using Prim = CGAL::AABB_triangle_primitive<K, std::vector<Tri>::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Prim>>;

const std::vector<Tri>& cgal_tris(int which) {
  static std::vector<Tri> cache[2];
  auto& v = cache[which];
  if (v.empty()) {
    const auto& m = data(which).model;
    for (const auto& t : m.triangles) {
      auto P = [&](int k) { const Vec3& q = m.vertices[t[k]]; return K::Point_3(q.x, q.y, q.z); };
      v.emplace_back(P(0), P(1), P(2));
    }
  }
  return v;
}

void BM_CgalBuild(benchmark::State& st) {
  const auto& tris = cgal_tris(static_cast<int>(st.range(0)));
  for (auto _ : st) {
    Tree tree(tris.begin(), tris.end());
    tree.accelerate_distance_queries();
    benchmark::DoNotOptimize(tree.size());
  }
  st.SetLabel(name(static_cast<int>(st.range(0))));
}

void BM_CgalNearest(benchmark::State& st) {
  const int which = static_cast<int>(st.range(0));
  const bool uniform = st.range(1) != 0;
  const auto& tris = cgal_tris(which);
  static std::unique_ptr<Tree> trees[2];
  if (!trees[which]) {
    trees[which] = std::make_unique<Tree>(tris.begin(), tris.end());
    trees[which]->accelerate_distance_queries();
    trees[which]->closest_point(K::Point_3(0, 0, 0));  // CGAL builds its search tree lazily
  }
  const auto& pts = uniform ? data(which).uniform : data(which).near;
  std::size_t i = 0;
  for (auto _ : st) {
    const Vec3& p = pts[i++ % pts.size()];
    benchmark::DoNotOptimize(trees[which]->closest_point(K::Point_3(p.x, p.y, p.z)));
  }
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations()));
  st.SetLabel(std::string(name(which)) + (uniform ? " uniform" : " near"));
}
BENCHMARK(BM_CgalBuild)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_CgalNearest)->ArgsProduct({{0, 1}, {0, 1}});
#endif

BENCHMARK(BM_Build)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Nearest)->ArgsProduct({{0, 1}, {0, 1}, {0, 1}});
BENCHMARK(BM_ClosestHinted)->ArgsProduct({{0, 1}, {0, 1}});
BENCHMARK(BM_AnyWithin)->ArgsProduct({{0, 1}, {0, 1}});
BENCHMARK(BM_BruteForce)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
