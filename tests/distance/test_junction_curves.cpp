// Tests of the junction curves: hand-built cube complexes (3 and 4 regions), welding, ties,
// bad input, and brute-force agreement plus the README's junction counts on the shared models.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "tetpress/errors.hpp"
#include "tetpress/io.hpp"
#include "tetpress/junction_curves.hpp"

namespace tetpress {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

RegionMask mask_of(std::initializer_list<int32_t> regions) {
  RegionMask m = 0;
  for (const int32_t r : regions) m |= region_bit(r);
  return m;
}

// A complex of unit cubes (integer origin -> region id >= 1). Each face between different
// regions (0 where there is no cube) is emitted once, as an n x n grid of squares cut into
// two triangles, normal from the cube's region into the neighbour's. With weld = false every
// face gets its own vertices (bit-identical copies at shared corners).
BoundaryModel cube_complex(const std::map<std::tuple<int, int, int>, int32_t>& cubes, int n,
                           bool weld) {
  BoundaryModel m;
  m.source = "cube_complex";
  std::map<std::tuple<double, double, double>, int32_t> index;
  auto vertex = [&](const Vec3& p) {
    if (weld) {
      const auto [it, inserted] =
          index.emplace(std::make_tuple(p.x, p.y, p.z), static_cast<int32_t>(m.vertices.size()));
      if (inserted) m.vertices.push_back(p);
      return it->second;
    }
    m.vertices.push_back(p);
    return static_cast<int32_t>(m.vertices.size() - 1);
  };
  const int dirs[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  int32_t patch = 0;
  for (const auto& [cell, region] : cubes) {
    const auto [cx, cy, cz] = cell;
    for (const auto& d : dirs) {
      const auto nb_cell = std::make_tuple(cx + d[0], cy + d[1], cz + d[2]);
      const auto nb = cubes.find(nb_cell);
      const int32_t other = nb == cubes.end() ? 0 : nb->second;
      if (other == region) continue;
      if (nb != cubes.end() && nb_cell < cell) continue;  // emitted by the other cube
      // Face with outward normal d: origin o, edge vectors u, v with cross(u, v) = d.
      const Vec3 normal{double(d[0]), double(d[1]), double(d[2])};
      const int axis = d[0] != 0 ? 0 : (d[1] != 0 ? 1 : 2);
      Vec3 u, v;
      u[(axis + 1) % 3] = 1.0;
      v[(axis + 2) % 3] = 1.0;
      if (dot(cross(u, v), normal) < 0) std::swap(u, v);
      Vec3 o{double(cx), double(cy), double(cz)};
      if (normal[axis] > 0) o[axis] += 1.0;
      std::vector<int32_t> grid;
      for (int i = 0; i <= n; ++i) {
        for (int j = 0; j <= n; ++j) {
          grid.push_back(vertex(o + (double(i) / n) * u + (double(j) / n) * v));
        }
      }
      auto g = [&](int i, int j) { return grid[static_cast<std::size_t>(i * (n + 1) + j)]; };
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          m.triangles.push_back({g(i, j), g(i + 1, j), g(i + 1, j + 1)});
          m.triangles.push_back({g(i, j), g(i + 1, j + 1), g(i, j + 1)});
          for (int k = 0; k < 2; ++k) {
            m.triangle_regions.push_back({region, other});
            m.triangle_patch.push_back(patch);
          }
        }
      }
      m.patches.push_back({"face " + std::to_string(patch), {region, other}});
      ++patch;
    }
  }
  return m;
}

// Two unit cubes sharing the face x = 1: box_a (1) and box_b (2).
BoundaryModel two_cubes(int n, bool weld) {
  return cube_complex({{{0, 0, 0}, 1}, {{1, 0, 0}, 2}}, n, weld);
}

// The two cubes with a 2x1x1 slab of region 3 on top: four regions meet at (1, 0, 1) and (1, 1, 1).
BoundaryModel cubes_and_slab(int n) {
  return cube_complex({{{0, 0, 0}, 1}, {{1, 0, 0}, 2}, {{0, 0, 1}, 3}, {{1, 0, 1}, 3}}, n, true);
}

// Brute force over every segment (same distance function, so results agree bit for bit).
JunctionNearest brute_nearest(const JunctionCurves& jc, const BoundaryModel& m, const Vec3& p,
                              RegionMask mask) {
  JunctionNearest best;
  double best2 = kInf;
  for (std::size_t s = 0; s < jc.segment_count(); ++s) {
    if ((jc.segment_regions(s) & ~mask) != 0) continue;
    const auto sv = jc.segment_vertices(s);
    const Vec3 c = closest_point_on_segment(p, m.vertices[static_cast<std::size_t>(sv[0])],
                                            m.vertices[static_cast<std::size_t>(sv[1])]);
    const double d2 = squared_norm(p - c);
    if (d2 < best2) {
      best2 = d2;
      best = {std::sqrt(d2), c, static_cast<int32_t>(s), jc.segment_regions(s)};
    }
  }
  return best;
}

JunctionPointNearest brute_nearest_point(const JunctionCurves& jc, const BoundaryModel& m,
                                         const Vec3& p, RegionMask mask) {
  JunctionPointNearest best;
  double best2 = kInf;
  for (std::size_t i = 0; i < jc.point_count(); ++i) {
    if ((jc.point_regions(i) & ~mask) != 0) continue;
    const Vec3 c = m.vertices[static_cast<std::size_t>(jc.point_vertex(i))];
    const double d2 = squared_norm(p - c);
    if (d2 < best2) {
      best2 = d2;
      best = {std::sqrt(d2), c, static_cast<int32_t>(i), jc.point_vertex(i), jc.point_regions(i)};
    }
  }
  return best;
}

void expect_same(const JunctionNearest& a, const JunctionNearest& b) {
  EXPECT_EQ(a.segment, b.segment);
  EXPECT_EQ(a.distance, b.distance);
  EXPECT_EQ(a.regions, b.regions);
  if (a.segment >= 0) {
    EXPECT_EQ(a.closest, b.closest);
  }
}

void expect_near(const Vec3& a, const Vec3& b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(ClosestPointOnSegment, HandChecked) {
  const Vec3 a{0, 0, 0}, b{2, 0, 0};
  EXPECT_EQ(closest_point_on_segment({1, 3, 0}, a, b), (Vec3{1, 0, 0}));
  EXPECT_EQ(closest_point_on_segment({-1, 1, 1}, a, b), a);
  EXPECT_EQ(closest_point_on_segment({5, -1, 0}, a, b), b);
  EXPECT_EQ(closest_point_on_segment({0.5, 0, 7}, a, b), (Vec3{0.5, 0, 0}));
  EXPECT_EQ(closest_point_on_segment({4, 4, 4}, a, a), a);  // zero length
}

TEST(JunctionCurves, TwoCubesShareASquareOutline) {
  for (const bool weld : {true, false}) {
    SCOPED_TRACE(weld ? "welded" : "duplicated vertices");
    const BoundaryModel m = two_cubes(4, weld);
    const JunctionCurves jc(m);
    EXPECT_TRUE(jc.supported());
    // The 4 edges of the shared square, 4 triangle edges each, all with regions {0, 1, 2}.
    ASSERT_EQ(jc.segment_count(), 16u);
    for (std::size_t s = 0; s < jc.segment_count(); ++s) {
      EXPECT_EQ(jc.segment_regions(s), mask_of({0, 1, 2}));
      const auto sv = jc.segment_vertices(s);
      EXPECT_LT(sv[0], sv[1]);
      const Vec3 a = m.vertices[static_cast<std::size_t>(sv[0])];
      const Vec3 b = m.vertices[static_cast<std::size_t>(sv[1])];
      EXPECT_EQ(a.x, 1.0);
      EXPECT_EQ(b.x, 1.0);
      EXPECT_DOUBLE_EQ(norm(b - a), 0.25);
      // On the outline: y or z is 0 or 1 at both ends, the same coordinate.
      const bool on_y = (a.y == 0 || a.y == 1) && a.y == b.y;
      const bool on_z = (a.z == 0 || a.z == 1) && a.z == b.z;
      EXPECT_TRUE(on_y || on_z);
    }
    ASSERT_EQ(jc.region_sets().size(), 1u);
    EXPECT_EQ(jc.region_sets()[0], mask_of({0, 1, 2}));
    EXPECT_EQ(jc.point_count(), 0u);  // only one region set: no four-region point

    // Nearest on the outline: the y = 0 edge at (1, 0, 0.6), distance sqrt(0.3^2 + 0.2^2).
    const JunctionNearest q = jc.nearest({1.3, 0.2, 0.6}, mask_of({0, 1, 2}));
    EXPECT_NEAR(q.distance, std::sqrt(0.13), 1e-15);
    expect_near(q.closest, {1.0, 0.0, 0.6}, 1e-15);
    EXPECT_EQ(q.regions, mask_of({0, 1, 2}));
    // Far outside: the corner (1, 1, 0).
    const JunctionNearest far = jc.nearest({5, 3, -2}, ~RegionMask{0});
    EXPECT_DOUBLE_EQ(far.distance, std::sqrt(24.0));
    EXPECT_EQ(far.closest, (Vec3{1, 1, 0}));
    // A larger mask admits the same segments; a smaller one none.
    EXPECT_EQ(jc.nearest({1.3, 0.2, 0.6}, mask_of({0, 1, 2, 5})).segment, q.segment);
    const JunctionNearest none = jc.nearest({1.3, 0.2, 0.6}, mask_of({0, 1}));
    EXPECT_EQ(none.distance, kInf);
    EXPECT_EQ(none.segment, -1);
    EXPECT_EQ(jc.nearest({1, 0.5, 0.5}, mask_of({1, 2, 3})).segment, -1);
    EXPECT_EQ(jc.nearest_point({1, 0.5, 0.5}, ~RegionMask{0}).point, -1);
  }
}

TEST(JunctionCurves, TiesGoToTheLowerSegmentIndex) {
  const BoundaryModel m = two_cubes(4, true);
  const JunctionCurves jc(m);
  // The centre of the shared square is 0.5 from all four sides; a corner's two segments tie.
  for (const Vec3& p : {Vec3{1, 0.5, 0.5}, Vec3{1.5, 0.5, 0.5}, Vec3{0.2, -1, -1},
                        Vec3{1, 0.25, -3}}) {
    const JunctionNearest q = jc.nearest(p, mask_of({0, 1, 2}));
    const JunctionNearest b = brute_nearest(jc, m, p, mask_of({0, 1, 2}));
    expect_same(q, b);
    int ties = 0;
    for (std::size_t s = 0; s < jc.segment_count(); ++s) {
      const auto sv = jc.segment_vertices(s);
      const Vec3 c = closest_point_on_segment(p, m.vertices[static_cast<std::size_t>(sv[0])],
                                              m.vertices[static_cast<std::size_t>(sv[1])]);
      if (squared_norm(p - c) == q.distance * q.distance || norm(p - c) == q.distance) ++ties;
    }
    EXPECT_GE(ties, 2);  // the cases were chosen to tie
  }
}

TEST(JunctionCurves, FourRegionsMeetAtTwoPoints) {
  const BoundaryModel m = cubes_and_slab(4);
  const JunctionCurves jc(m);
  // Unit edges: {0,1,2} x3 (sides and bottom of the a|b square), {1,2,3} x1 (its top),
  // {0,1,3} x3 and {0,2,3} x3 (outlines of the a|slab and b|slab squares); 4 segments each.
  std::map<RegionMask, int> per_set;
  for (std::size_t s = 0; s < jc.segment_count(); ++s) ++per_set[jc.segment_regions(s)];
  const std::map<RegionMask, int> expected{{mask_of({0, 1, 2}), 12},
                                           {mask_of({1, 2, 3}), 4},
                                           {mask_of({0, 1, 3}), 12},
                                           {mask_of({0, 2, 3}), 12}};
  EXPECT_EQ(per_set, expected);
  EXPECT_EQ(jc.segment_count(), 40u);
  EXPECT_EQ(jc.region_sets().size(), 4u);
  ASSERT_EQ(jc.point_count(), 2u);
  std::vector<Vec3> points;
  for (std::size_t i = 0; i < jc.point_count(); ++i) {
    EXPECT_EQ(jc.point_regions(i), mask_of({0, 1, 2, 3}));
    points.push_back(m.vertices[static_cast<std::size_t>(jc.point_vertex(i))]);
  }
  EXPECT_TRUE((points == std::vector<Vec3>{{1, 0, 1}, {1, 1, 1}}) ||
              (points == std::vector<Vec3>{{1, 1, 1}, {1, 0, 1}}));

  // Every set admitted: the a|b top edge (1, y, 1) is nearest.
  const Vec3 p{0.8, 0.4, 1.2};
  const JunctionNearest all = jc.nearest(p, ~RegionMask{0});
  EXPECT_NEAR(all.distance, std::sqrt(0.08), 1e-15);
  expect_near(all.closest, {1.0, 0.4, 1.0}, 1e-15);
  EXPECT_EQ(all.regions, mask_of({1, 2, 3}));
  // Only the a|slab outline admitted: its y = 0 edge at (0.8, 0, 1).
  const JunctionNearest a_slab = jc.nearest(p, mask_of({0, 1, 3}));
  EXPECT_NEAR(a_slab.distance, std::sqrt(0.2), 1e-15);
  expect_near(a_slab.closest, {0.8, 0.0, 1.0}, 1e-15);
  EXPECT_EQ(a_slab.regions, mask_of({0, 1, 3}));
  // {0,1,2,3} admits everything.
  expect_same(jc.nearest(p, mask_of({0, 1, 2, 3})), all);

  const JunctionPointNearest pt = jc.nearest_point({1.2, -0.5, 1.1}, mask_of({0, 1, 2, 3}));
  EXPECT_EQ(pt.closest, (Vec3{1, 0, 1}));
  EXPECT_DOUBLE_EQ(pt.distance, std::sqrt(0.04 + 0.25 + 0.01));
  EXPECT_EQ(pt.regions, mask_of({0, 1, 2, 3}));
  EXPECT_EQ(m.vertices[static_cast<std::size_t>(pt.vertex)], (Vec3{1, 0, 1}));
  EXPECT_EQ(jc.nearest_point({1.2, -0.5, 1.1}, mask_of({0, 1, 2})).point, -1);
  EXPECT_EQ(jc.nearest_point({1.2, -0.5, 1.1}, mask_of({1, 2, 3})).distance, kInf);
}

TEST(JunctionCurves, UnsupportedRegionIdsGiveNoSegments) {
  BoundaryModel m = two_cubes(2, true);
  for (const int32_t bad : {64, -1}) {
    BoundaryModel copy = m;
    copy.triangle_regions[3].to = bad;
    const JunctionCurves jc(copy);
    EXPECT_FALSE(jc.supported());
    EXPECT_EQ(jc.segment_count(), 0u);
    EXPECT_EQ(jc.point_count(), 0u);
    EXPECT_EQ(jc.nearest({1, 0, 0}, ~RegionMask{0}).distance, kInf);
    EXPECT_EQ(jc.nearest_point({1, 0, 0}, ~RegionMask{0}).distance, kInf);
  }
  // Region 63 is still fine.
  BoundaryModel high = m;
  for (auto& rp : high.triangle_regions) {
    if (rp.to == 0) rp.to = 63;
  }
  const JunctionCurves jc(high);
  EXPECT_TRUE(jc.supported());
  EXPECT_EQ(jc.segment_count(), 8u);
  EXPECT_EQ(jc.segment_regions(0), mask_of({1, 2, 63}));
}

TEST(JunctionCurves, BadInputThrows) {
  BoundaryModel m = two_cubes(1, true);
  BoundaryModel bad_index = m;
  bad_index.triangles[2][1] = static_cast<int32_t>(m.vertices.size());
  EXPECT_THROW(JunctionCurves{bad_index}, InvalidInput);
  BoundaryModel bad_regions = m;
  bad_regions.triangle_regions.pop_back();
  EXPECT_THROW(JunctionCurves{bad_regions}, InvalidInput);
  BoundaryModel bad_vertex = m;
  bad_vertex.vertices[static_cast<std::size_t>(m.triangles[0][0])].y = std::nan("");
  EXPECT_THROW(JunctionCurves{bad_vertex}, InvalidInput);
  const JunctionCurves empty{BoundaryModel{}};
  EXPECT_EQ(empty.segment_count(), 0u);
  EXPECT_EQ(empty.nearest({0, 0, 0}, ~RegionMask{0}).segment, -1);
}

// ---- the shared models ----

struct ModelCase {
  std::string name;
  std::size_t segments;                 // junction segments
  std::map<RegionMask, int> per_set;    // segments per region set
  std::vector<Vec3> points;             // junction points (>= 4 regions), in index order
};

// Segments: the README's count of edges with 3 incident triangles (cgal_complex 120, saltdome
// 554, boxes_sphere 90, nested_spheres none); each such edge borders 3 regions, and no edge
// has more triangles. The sets were found here and fit the geometry:
// - cgal_complex: the three subdomains meet along one curve {1,2,3} that ends on the outer
//   boundary at two four-region points (x = 0 and x = 100); each pair of subdomains meets the
//   exterior along {0,i,j}.
// - saltdome: each of the three horizons meets the box walls in one closed loop ({0,2,3},
//   {0,3,4}, {0,4,5}) and the salt in one closed loop ({1,2,3}, {1,3,4}, {1,4,5}); the salt
//   meets the base in a circle ({0,1,2}). The salt touches no wall, so no curve meets another:
//   no four-region point.
// - boxes_sphere: the outline of the shared square {0,1,2} and the circle where the sphere
//   crosses it {1,2,3}; they do not touch, so no point.
// - nested_spheres: only two regions meet anywhere.
const std::vector<ModelCase>& model_cases() {
  static const std::vector<ModelCase> cases{
      {"cgal_complex", 120,
       {{mask_of({0, 1, 2}), 36}, {mask_of({0, 1, 3}), 36}, {mask_of({0, 2, 3}), 30},
        {mask_of({1, 2, 3}), 18}},
       {{0, 50, 66.66}, {100, 50, 66.66}}},
      {"saltdome", 554,
       {{mask_of({0, 1, 2}), 58}, {mask_of({0, 2, 3}), 92}, {mask_of({1, 2, 3}), 59},
        {mask_of({0, 3, 4}), 95}, {mask_of({1, 3, 4}), 83}, {mask_of({0, 4, 5}), 94},
        {mask_of({1, 4, 5}), 73}},
       {}},
      {"boxes_sphere", 90, {{mask_of({0, 1, 2}), 60}, {mask_of({1, 2, 3}), 30}}, {}},
      {"nested_spheres", 0, {}, {}}};
  return cases;
}

std::string model_path(const std::string& name, bool msh) {
  const std::string dir = std::string(TETPRESS_DATA_DIR) + "/multi/" + name;
  return msh ? dir + "/" + name + ".msh" : dir + "/multi.json";
}

TEST(JunctionCurvesModels, CountsAgreeWithTheReadme) {
  for (const ModelCase& mc : model_cases()) {
    for (const bool msh : {true, false}) {
      SCOPED_TRACE(mc.name + (msh ? " (msh)" : " (json)"));
      const BoundaryModel m = read_boundary_model({model_path(mc.name, msh)});
      const JunctionCurves jc(m);
      ASSERT_TRUE(jc.supported());
      EXPECT_EQ(jc.segment_count(), mc.segments);
      // Independent check: triangles per edge of the model as read (no welding).
      std::map<std::pair<int32_t, int32_t>, int> incidence;
      for (const Triangle& t : m.triangles) {
        for (int k = 0; k < 3; ++k) {
          ++incidence[std::minmax(t[static_cast<std::size_t>(k)],
                                  t[static_cast<std::size_t>((k + 1) % 3)])];
        }
      }
      std::size_t three = 0, more = 0;
      for (const auto& [edge, count] : incidence) {
        if (count == 3) ++three;
        if (count > 3) ++more;
      }
      EXPECT_EQ(three, mc.segments);
      EXPECT_EQ(more, 0u);
      for (std::size_t s = 0; s < jc.segment_count(); ++s) {
        const auto sv = jc.segment_vertices(s);
        EXPECT_EQ((incidence[{sv[0], sv[1]}]), 3) << "segment " << s;
        EXPECT_EQ(std::popcount(jc.segment_regions(s)), 3) << "segment " << s;
      }
      // The readers weld: every distinct referenced position has one vertex.
      std::map<std::tuple<double, double, double>, int32_t> positions;
      std::vector<char> used(m.vertices.size(), 0);
      for (const Triangle& t : m.triangles) {
        for (const int32_t v : t) used[static_cast<std::size_t>(v)] = 1;
      }
      std::size_t referenced = 0;
      for (std::size_t v = 0; v < m.vertices.size(); ++v) {
        if (!used[v]) continue;
        ++referenced;
        positions.emplace(std::make_tuple(m.vertices[v].x, m.vertices[v].y, m.vertices[v].z),
                          static_cast<int32_t>(v));
      }
      EXPECT_EQ(positions.size(), referenced);
      std::map<RegionMask, int> per_set;
      for (std::size_t i = 0; i < jc.segment_count(); ++i) ++per_set[jc.segment_regions(i)];
      EXPECT_EQ(per_set, mc.per_set);
      EXPECT_EQ(jc.region_sets().size(), mc.per_set.size());
      ASSERT_EQ(jc.point_count(), mc.points.size());
      std::vector<Vec3> points;  // sorted by x: independent of the reader's vertex order
      for (std::size_t i = 0; i < jc.point_count(); ++i) {
        points.push_back(m.vertices[static_cast<std::size_t>(jc.point_vertex(i))]);
        EXPECT_EQ(jc.point_regions(i), mask_of({0, 1, 2, 3}));
        if (i > 0) {
          EXPECT_LT(jc.point_vertex(i - 1), jc.point_vertex(i));
        }
      }
      std::sort(points.begin(), points.end(),
                [](const Vec3& u, const Vec3& v) { return u.x < v.x; });
      for (std::size_t i = 0; i < points.size(); ++i) expect_near(points[i], mc.points[i], 1e-9);
    }
  }
}

// Random points (in the enlarged box, and close to random segments) and random masks.
TEST(JunctionCurvesModels, AgreeWithBruteForce) {
  std::mt19937_64 rng(12345);
  for (const ModelCase& mc : model_cases()) {
    SCOPED_TRACE(mc.name);
    const BoundaryModel m = read_boundary_model({model_path(mc.name, false)});
    const JunctionCurves jc(m);
    RegionMask used = 0;
    for (const RegionPair& rp : m.triangle_regions) used |= region_bit(rp.from) | region_bit(rp.to);
    const Box3 box = bounding_box(m);
    const Vec3 lo = box.min - 0.2 * box.size(), hi = box.max + 0.2 * box.size();
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double h = 0.02 * box.diagonal();
    int found = 0;
    for (int i = 0; i < 1500; ++i) {
      Vec3 p;
      if (i % 2 == 0 || jc.segment_count() == 0) {
        p = {lo.x + unit(rng) * (hi.x - lo.x), lo.y + unit(rng) * (hi.y - lo.y),
             lo.z + unit(rng) * (hi.z - lo.z)};
      } else {
        const auto sv = jc.segment_vertices(rng() % jc.segment_count());
        const double t = unit(rng);
        p = (1 - t) * m.vertices[static_cast<std::size_t>(sv[0])] +
            t * m.vertices[static_cast<std::size_t>(sv[1])] +
            Vec3{h * (unit(rng) - 0.5), h * (unit(rng) - 0.5), h * (unit(rng) - 0.5)};
      }
      // Masks: everything, a random subset of the regions in use, or a random segment's set
      // (plus random extra regions).
      RegionMask mask = ~RegionMask{0};
      if (i % 3 == 1) mask = rng() & used;
      if (i % 3 == 2 && jc.segment_count() > 0) {
        mask = jc.segment_regions(rng() % jc.segment_count()) | (rng() & rng() & used);
      }
      const JunctionNearest q = jc.nearest(p, mask);
      expect_same(q, brute_nearest(jc, m, p, mask));
      if (q.segment >= 0) ++found;
      const JunctionPointNearest qp = jc.nearest_point(p, mask);
      const JunctionPointNearest bp = brute_nearest_point(jc, m, p, mask);
      EXPECT_EQ(qp.point, bp.point);
      EXPECT_EQ(qp.distance, bp.distance);
    }
    if (jc.segment_count() > 0) {
      EXPECT_GT(found, 500);
    }
  }
}

TEST(JunctionCurvesModels, ConcurrentQueriesMatchSerialAndTiming) {
  const BoundaryModel m = read_boundary_model({model_path("saltdome", true)});
  const JunctionCurves jc(m);
  ASSERT_EQ(jc.segment_count(), 554u);
  // Query points near the boundary (triangle centroids pushed off a little), as the mesher
  // asks; masks alternate between everything and the triangle's own two regions plus one.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> off(-0.2, 0.2);
  std::vector<Vec3> points;
  std::vector<RegionMask> masks;
  constexpr int kQueries = 100000;
  for (int i = 0; i < kQueries; ++i) {
    const auto t = static_cast<std::size_t>(rng() % m.triangles.size());
    const Triangle& tri = m.triangles[t];
    const Vec3 c = (m.vertices[static_cast<std::size_t>(tri[0])] +
                    m.vertices[static_cast<std::size_t>(tri[1])] +
                    m.vertices[static_cast<std::size_t>(tri[2])]) / 3.0;
    points.push_back(c + Vec3{off(rng), off(rng), off(rng)});
    masks.push_back(i % 2 == 0 ? ~RegionMask{0}
                               : region_bit(m.triangle_regions[t].from) |
                                     region_bit(m.triangle_regions[t].to) |
                                     region_bit(static_cast<int32_t>(rng() % 6)));
  }
  std::vector<JunctionNearest> serial(points.size());
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < points.size(); ++i) serial[i] = jc.nearest(points[i], masks[i]);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("saltdome_us_per_query", std::to_string(1e6 * seconds / kQueries));

  std::vector<JunctionNearest> parallel(points.size());
  std::vector<std::thread> threads;
  for (std::size_t w = 0; w < 4; ++w) {
    threads.emplace_back([&, w] {
      for (std::size_t i = w; i < points.size(); i += 4) {
        parallel[i] = jc.nearest(points[i], masks[i]);
      }
    });
  }
  for (auto& t : threads) t.join();
  int mismatches = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (parallel[i].segment != serial[i].segment || parallel[i].distance != serial[i].distance) {
      ++mismatches;
    }
  }
  EXPECT_EQ(mismatches, 0);
  // Spot-check the serial answers against brute force.
  for (std::size_t i = 0; i < points.size(); i += 97) {
    expect_same(serial[i], brute_nearest(jc, m, points[i], masks[i]));
  }
}

}  // namespace
}  // namespace tetpress
