// d-mesh on BMT grids: sphere, torus, box (analytic distances) and spot.obj (exact bucketed
// distance): invariants, closed manifold boundary, volume shell, thread-count determinism.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "dmesh/dmesh_support.hpp"
#include "tetpress/bmt.hpp"
#include "tetpress/dmesh.hpp"

namespace tetpress {
namespace {

using dmesh_test::expect_valid_dmesh;
using Rule = DMeshParams::EnvelopeRule;

Box3 unit_box() { return Box3{{0, 0, 0}, {1, 1, 1}}; }

TetMesh grid_for(const Box3& box, int max_level, const SignedDistanceFn& phi) {
  const BmtGrid grid = build_bmt(box, BmtParams{0.0, max_level, 0},
                                 [&](const Vec3& c, double r) { return std::abs(phi(c)) <= r; });
  return extract_bmt_mesh(grid);
}

// The longest edge of a tet touching a marked vertex (the shell's edge length).
double shell_edge(const DMesh& d) {
  double h = 0.0;
  for (const Tet& t : d.mesh.tets) {
    bool touches = false;
    for (const int32_t v : t) touches = touches || d.marked[static_cast<std::size_t>(v)];
    if (!touches) continue;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        h = std::max(h, norm(d.mesh.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(i)])] -
                             d.mesh.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(j)])]));
  }
  return h;
}

void expect_same(const DMesh& a, const DMesh& b) {
  EXPECT_EQ(a.mesh.vertices, b.mesh.vertices);
  EXPECT_EQ(a.mesh.tets, b.mesh.tets);
  EXPECT_EQ(a.mesh.int_cell_data, b.mesh.int_cell_data);
  EXPECT_EQ(a.phi, b.phi);
  EXPECT_EQ(a.enveloped, b.enveloped);
  EXPECT_EQ(a.source_vertex, b.source_vertex);
  EXPECT_EQ(a.stats.vertices_enveloped_later, b.stats.vertices_enveloped_later);
}

// Every tet is a BMT tet: the first pass bisects only diamond spines, so the d-mesh keeps the
// grid's dihedral angles, all in [45, 120] degrees (a bisection across another edge goes below).
void expect_bmt_shapes(const TetMesh& mesh) {
  const auto [lo, hi] = dmesh_test::dihedral_range(mesh);
  EXPECT_GT(lo, 45.0 - 1e-6);
  EXPECT_LT(hi, 120.0 + 1e-6);
}

struct Timed {
  DMesh dmesh;
  double seconds = 0.0;
};

Timed run_dmesh(const TetMesh& grid, const SignedDistanceFn& phi, Rule rule) {
  DMeshParams params;
  params.later_pass_rule = rule;
  const auto t0 = std::chrono::steady_clock::now();
  Timed r{build_dmesh(grid, phi, params), 0.0};
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

void report(const char* name, const TetMesh& grid, const Timed& r, const char* rule) {
  const DMeshStats& s = r.dmesh.stats;
  const auto& first = s.evaluations.front();
  std::printf("[dmesh] %s %s: grid %zu tets; passes %d, bisected %lld (internal %lld), enveloped later %lld; "
              "pass-0 internal %lld nm-edges %lld nm-vertices %lld; final %lld tets %lld vertices "
              "(%lld enveloped, %lld marked), %lld boundary faces; %.3f s (%.3f s per M grid tets)\n",
              name, rule, grid.tets.size(), s.passes, static_cast<long long>(s.edges_bisected),
              static_cast<long long>(s.internal_edges_bisected), static_cast<long long>(s.vertices_enveloped_later),
              static_cast<long long>(first.internal_marked_edges), static_cast<long long>(first.nonmanifold_edges),
              static_cast<long long>(first.nonmanifold_vertices), static_cast<long long>(s.tets),
              static_cast<long long>(s.vertices), static_cast<long long>(s.enveloped), static_cast<long long>(s.marked),
              static_cast<long long>(s.boundary_faces), r.seconds, r.seconds * 1e6 / double(grid.tets.size()));
}

// Both rules: valid d-mesh, the volume within one shell edge of `volume_at(offset)`, marked
// vertices within an edge length of the surface, the same result on 1 and 2 threads.
void check_model(const char* name, const TetMesh& grid, const SignedDistanceFn& phi,
                 const std::function<double(double)>& volume_at) {
  for (const Rule rule : {Rule::smaller_distance, Rule::molino_excluded_centroid_phi}) {
    const char* rule_name = rule == Rule::smaller_distance ? "smaller_distance" : "molino";
    SCOPED_TRACE(std::string(name) + " " + rule_name);
    Timed r1, r2;
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      r1 = run_dmesh(grid, phi, rule);
    }
    {
      tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
      r2 = run_dmesh(grid, phi, rule);
    }
    expect_same(r1.dmesh, r2.dmesh);
    report(name, grid, r2, rule_name);
    const auto fig = expect_valid_dmesh(r2.dmesh);
    expect_bmt_shapes(r2.dmesh.mesh);
    const double h = shell_edge(r2.dmesh);
    EXPECT_GT(fig.volume, volume_at(-h));
    EXPECT_LT(fig.volume, volume_at(h));
    EXPECT_LE(fig.max_marked_phi_over_edge, 1.0);
    std::printf("[dmesh] %s %s: volume %.6f in (%.6f, %.6f), shell edge %.4f, max |phi|/edge at marked %.3f\n",
                name, rule_name, fig.volume, volume_at(-h), volume_at(h), h, fig.max_marked_phi_over_edge);
    // Marked vertices hug the surface.
    for (std::size_t v = 0; v < r2.dmesh.phi.size(); ++v) {
      if (r2.dmesh.marked[v]) {
        ASSERT_LE(std::abs(r2.dmesh.phi[v]), h) << v;
      }
    }
  }
}

TEST(DMeshGrid, Sphere) {
  const Vec3 c{0.5, 0.5, 0.5};
  const double radius = 0.3;
  const SignedDistanceFn phi = [&](const Vec3& p) { return dmesh_test::sphere_phi(p, c, radius); };
  const TetMesh grid = grid_for(unit_box(), 11, phi);
  check_model("sphere", grid, phi, [&](double off) {
    return 4.0 / 3.0 * std::numbers::pi * std::pow(radius + off, 3);
  });
}

TEST(DMeshGrid, Torus) {
  const Vec3 c{0.5, 0.5, 0.5};
  const double major = 0.28, minor = 0.1;
  const SignedDistanceFn phi = [&](const Vec3& p) { return dmesh_test::torus_phi(p, c, major, minor); };
  const TetMesh grid = grid_for(unit_box(), 12, phi);
  check_model("torus", grid, phi, [&](double off) {
    const double r = std::max(minor + off, 0.0);
    return 2.0 * std::numbers::pi * std::numbers::pi * major * r * r;
  });
}

TEST(DMeshGrid, Box) {
  const Box3 b{{0.3, 0.25, 0.35}, {0.7, 0.8, 0.6}};
  const SignedDistanceFn phi = [&](const Vec3& p) { return dmesh_test::box_phi(p, b); };
  const TetMesh grid = grid_for(unit_box(), 10, phi);
  check_model("box", grid, phi, [&](double off) {
    const Vec3 s = b.size();
    if (off < 0) return (s.x + 2 * off) * (s.y + 2 * off) * (s.z + 2 * off);
    // Outer offset of a box: box + slabs + quarter cylinders + sphere octants.
    return s.x * s.y * s.z + 2 * off * (s.x * s.y + s.y * s.z + s.x * s.z) +
           std::numbers::pi * off * off * (s.x + s.y + s.z) + 4.0 / 3.0 * std::numbers::pi * off * off * off;
  });
}

// Thin tori (minor radius 1-3 grid edges): the first pass is not enough, later passes run.
// Compares the two later-pass rules on the same grids.
TEST(DMeshGrid, ThinToriNeedLaterPasses) {
  struct Totals {
    int passes = 0, cases_with_later = 0;
    long long later = 0, tets = 0;
  };
  Totals totals[2];
  int cases = 0;
  for (const int level : {6, 7, 8, 9}) {
    for (int k = 0; k < 10; ++k) {
      const Vec3 c{0.5 + 0.013 * k, 0.5 + 0.007 * k, 0.5 - 0.011 * k};
      const double minor = 0.02 + 0.006 * k;
      const SignedDistanceFn phi = [&](const Vec3& p) { return dmesh_test::torus_phi(p, c, 0.3, minor); };
      const TetMesh grid = grid_for(unit_box(), level, phi);
      ++cases;
      for (const Rule rule : {Rule::smaller_distance, Rule::molino_excluded_centroid_phi}) {
        SCOPED_TRACE("level " + std::to_string(level) + " k " + std::to_string(k) + " rule " + std::to_string(int(rule)));
        DMeshParams params;
        params.later_pass_rule = rule;
        const DMesh d = build_dmesh(grid, phi, params);
        if (d.mesh.tets.empty()) continue;  // thinner than the grid: nothing enveloped
        expect_valid_dmesh(d);
        Totals& t = totals[int(rule)];
        t.passes += d.stats.passes;
        t.later += d.stats.vertices_enveloped_later;
        t.tets += d.stats.tets;
        t.cases_with_later += d.stats.vertices_enveloped_later > 0 ? 1 : 0;
      }
    }
  }
  for (int r = 0; r < 2; ++r) {
    std::printf("[dmesh] thin tori, %s: %d grids, %d with later passes; total passes %d, vertices enveloped "
                "later %lld, kept tets %lld\n",
                r == 0 ? "smaller_distance" : "molino", cases, totals[r].cases_with_later, totals[r].passes,
                totals[r].later, totals[r].tets);
  }
  EXPECT_GT(totals[0].cases_with_later, 0);  // the later passes were exercised
  EXPECT_GT(totals[1].cases_with_later, 0);
  // One such grid on 1 and 2 threads.
  const Vec3 c{0.526, 0.514, 0.478};
  const SignedDistanceFn phi = [&](const Vec3& p) { return dmesh_test::torus_phi(p, c, 0.3, 0.04); };
  const TetMesh grid = grid_for(unit_box(), 7, phi);
  for (const Rule rule : {Rule::smaller_distance, Rule::molino_excluded_centroid_phi}) {
    Timed r1, r2;
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      r1 = run_dmesh(grid, phi, rule);
    }
    {
      tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
      r2 = run_dmesh(grid, phi, rule);
    }
    EXPECT_GT(r1.dmesh.stats.vertices_enveloped_later, 0);
    expect_same(r1.dmesh, r2.dmesh);
  }
}

TEST(DMeshGrid, SpotRegression) {
  const auto spot = dmesh_test::MeshDistance::from_obj(std::string(TETPRESS_DATA_DIR) + "/single/spot.obj", 24);
  ASSERT_EQ(spot.face_count(), 5856u);
  // The winding number is 1 inside and 0 outside.
  EXPECT_NEAR(spot.winding_number(spot.box().center() + Vec3{0, 0, 0.1}), 1.0, 0.02);
  EXPECT_NEAR(spot.winding_number(spot.box().max + Vec3{0.3, 0.3, 0.3}), 0.0, 0.02);
  const SignedDistanceFn phi = [&](const Vec3& p) { return spot.signed_distance(p); };
  const TetMesh grid = grid_for(spot.box(), 10, phi);
  for (const Rule rule : {Rule::smaller_distance, Rule::molino_excluded_centroid_phi}) {
    const char* rule_name = rule == Rule::smaller_distance ? "smaller_distance" : "molino";
    SCOPED_TRACE(rule_name);
    const Timed r = run_dmesh(grid, phi, rule);
    report("spot", grid, r, rule_name);
    const auto fig = expect_valid_dmesh(r.dmesh);
    expect_bmt_shapes(r.dmesh.mesh);
    EXPECT_LE(fig.max_marked_phi_over_edge, 1.0);
    const double h = shell_edge(r.dmesh);
    EXPECT_NEAR(fig.volume, spot.volume(), spot.area() * h);
    std::printf("[dmesh] spot %s: volume %.6f (model %.6f, area %.4f, shell edge %.4f), max |phi|/edge at marked %.3f\n",
                rule_name, fig.volume, spot.volume(), spot.area(), h, fig.max_marked_phi_over_edge);
  }
}

}  // namespace
}  // namespace tetpress
