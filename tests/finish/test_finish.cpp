// Tests of the finishing stage: hand-built stars (free, surface and pending vertices), a
// jittered Kuhn grid in a box, determinism across thread counts, and a compressed real model.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <tbb/global_control.h>

#include "tetpress/distance.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/finish.hpp"
#include "tetpress/io.hpp"
#include "tetpress/model_check.hpp"
#include "tetpress/pipeline.hpp"
#include "tetpress/quality.hpp"

namespace tetpress {
namespace {

std::size_t at(int32_t v) { return static_cast<std::size_t>(v); }

QualitySummary summary(TetMesh mesh) {
  mesh.tet_region.assign(mesh.tets.size(), 1);
  return summarize_quality(mesh);
}

// A tet (0..3) split into four by the free vertex 4 at `inner`.
TetMesh split_tet(const Vec3& inner) {
  TetMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, inner};
  const Tet outer{0, 1, 2, 3};
  for (std::size_t k = 0; k < 4; ++k) {
    Tet t = outer;
    t[k] = 4;
    mesh.tets.push_back(t);
  }
  return mesh;
}

// A double cone: the ring (polygon in z = 0, counter-clockwise) around the centre vertex 0,
// apexes (0, 0, +-1); tets (0, r_i, r_i+1, top) and (0, r_i+1, r_i, bottom).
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
  return mesh;
}

// A single cone over the ring: the centre lies on the hull (the plane z = 0).
TetMesh cone(const Vec3& centre, const std::vector<Vec3>& ring) {
  TetMesh mesh;
  mesh.vertices = {centre, {0, 0, 1}};
  mesh.vertices.insert(mesh.vertices.end(), ring.begin(), ring.end());
  const auto n = static_cast<int32_t>(ring.size());
  for (int32_t i = 0; i < n; ++i) mesh.tets.push_back({0, 2 + i, 2 + (i + 1) % n, 1});
  return mesh;
}

std::vector<Vec3> regular_ring(int n, double radius, double z = 0.0) {
  std::vector<Vec3> ring;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    ring.push_back({radius * std::cos(a), radius * std::sin(a), z});
  }
  return ring;
}

TEST(Finish, FreeVertexOfBadTetsMovesInside) {
  TetMesh mesh = split_tet({0.2, 0.2, 0.02});  // close to face (0, 1, 2): flat tets
  const double before = summary(mesh).min_dihedral_deg;
  const FinishResult r = finish_mesh(mesh, {}, {}, {});
  const QualitySummary after = summary(mesh);
  EXPECT_NEAR(r.min_dihedral_before_deg, before, 1e-9);
  EXPECT_NEAR(r.min_dihedral_after_deg, after.min_dihedral_deg, 1e-9);
  EXPECT_GT(after.min_dihedral_deg, before + 5.0);
  EXPECT_EQ(after.n_inverted + after.n_zero_volume, 0);
  EXPECT_EQ(r.vertices_moved, 1);
  for (std::size_t v = 0; v < 4; ++v) EXPECT_EQ(mesh.vertices[v], split_tet({}).vertices[v]);  // hull fixed
  EXPECT_GT(mesh.vertices[4].z, 0.1);
}

TEST(Finish, GoodMeshIsLeftAlone) {
  TetMesh mesh = double_cone({0, 0, 0}, regular_ring(4, 1.0));  // octahedron: 90-degree angles
  FinishParams params;
  params.target_dihedral_deg = 40.0;
  const FinishResult r = finish_mesh(mesh, {}, {}, {}, params);
  EXPECT_EQ(r.moves, 0);
  EXPECT_EQ(mesh.vertices[0], (Vec3{0, 0, 0}));
}

TEST(Finish, InvertingCandidateIsRejected) {
  // Star-shaped ring whose vertex centroid (with the apexes: x = 1.5) lies outside the kernel.
  const std::vector<Vec3> ring{{1, -0.1, 0}, {6, -0.05, 0}, {6, 0.05, 0}, {1, 0.1, 0}, {-1, 1, 0}, {-1, -1, 0}};
  TetMesh mesh = double_cone({0, 0, 0}, ring);
  Vec3 centroid;
  for (std::size_t v = 1; v < mesh.vertices.size(); ++v) centroid += mesh.vertices[v];
  centroid = centroid / static_cast<double>(mesh.vertices.size() - 1);
  bool inverts = false;  // precondition: the plain Laplacian position inverts a tet
  for (const Tet& t : mesh.tets) {
    std::array<Vec3, 4> p;
    for (std::size_t k = 0; k < 4; ++k) p[k] = t[k] == 0 ? centroid : mesh.vertices[at(t[k])];
    inverts = inverts || signed_volume6(p[0], p[1], p[2], p[3]) <= 0.0;
  }
  ASSERT_TRUE(inverts);
  const double before = summary(mesh).min_dihedral_deg;
  const FinishResult r = finish_mesh(mesh, {}, {}, {});
  const QualitySummary after = summary(mesh);
  EXPECT_EQ(after.n_inverted + after.n_zero_volume + after.n_nonpositive, 0);
  EXPECT_GE(after.min_dihedral_deg, before);
  EXPECT_EQ(r.inverted_after, 0);
  EXPECT_NE(mesh.vertices[0], centroid);
}

TEST(Finish, SurfaceVertexStaysOnPlane) {
  TetMesh mesh = cone({0.55, 0.3, 0}, regular_ring(6, 1.0));
  std::vector<uint8_t> on_surface(mesh.vertices.size(), 0);
  on_surface[0] = 1;
  const ProjectionFn plane = [](int32_t, const Vec3& p) { return Vec3{p.x, p.y, 0.0}; };
  const double before = summary(mesh).min_dihedral_deg;
  FinishParams params;
  params.target_dihedral_deg = 60.0;  // keep working past the default target
  const FinishResult r = finish_mesh(mesh, on_surface, {}, plane, params);
  EXPECT_EQ(mesh.vertices[0].z, 0.0);
  EXPECT_GT(summary(mesh).min_dihedral_deg, before + 1.0);
  EXPECT_LT(norm(mesh.vertices[0]), 0.3);  // toward the centre of the ring
  EXPECT_EQ(r.max_surface_deviation, 0.0);
  EXPECT_EQ(r.on_surface, on_surface);
}

TEST(Finish, SurfaceVerticesStayOnSphere) {
  // A cap of the unit sphere: vertex 0 near the pole, a ring of 7 at z = 0.8, cone apex at the
  // centre; every cap vertex is on the sphere and may move along it.
  std::vector<Vec3> ring = regular_ring(7, 0.6, 0.8);
  TetMesh mesh;
  const Vec3 pole = normalized(Vec3{0.4, 0.1, 1.0});
  mesh.vertices = {pole, {0, 0, 0}};
  mesh.vertices.insert(mesh.vertices.end(), ring.begin(), ring.end());
  for (int32_t i = 0; i < 7; ++i) mesh.tets.push_back({0, 2 + (i + 1) % 7, 2 + i, 1});
  ASSERT_EQ(summary(mesh).n_inverted, 0);
  std::vector<uint8_t> on_surface(mesh.vertices.size(), 1);
  on_surface[1] = 0;
  const ProjectionFn sphere = [](int32_t, const Vec3& p) { return normalized(p); };
  const double before = summary(mesh).min_dihedral_deg;
  FinishParams params;
  params.target_dihedral_deg = 60.0;
  const FinishResult r = finish_mesh(mesh, on_surface, {}, sphere, params);
  const QualitySummary after = summary(mesh);
  EXPECT_GT(after.min_dihedral_deg, before);
  EXPECT_EQ(after.n_inverted + after.n_zero_volume, 0);
  EXPECT_GT(r.vertices_moved, 0);
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    if (on_surface[v] != 0) {
      EXPECT_NEAR(norm(mesh.vertices[v]), 1.0, 1e-12) << v;
    }
  EXPECT_LE(r.max_surface_deviation, 1e-12);
}

TEST(Finish, PendingVertexIsPlaced) {
  TetMesh mesh = cone({0.1, 0.05, 0.08}, regular_ring(6, 1.0));  // halted above the plane
  std::vector<uint8_t> pending(mesh.vertices.size(), 0);
  pending[0] = 1;
  const ProjectionFn plane = [](int32_t, const Vec3& p) { return Vec3{p.x, p.y, 0.0}; };
  const FinishResult r = finish_mesh(mesh, {}, pending, plane);
  EXPECT_EQ(r.pending, 1);
  EXPECT_EQ(r.pending_placed, 1);
  EXPECT_EQ(mesh.vertices[0].z, 0.0);
  EXPECT_EQ(r.on_surface[0], 1);
  EXPECT_EQ(r.max_pending_distance_after, 0.0);
  EXPECT_EQ(summary(mesh).n_inverted, 0);
}

TEST(Finish, PendingPlacementThatWouldInvertIsShortened) {
  // The "surface point" (3, 0, 0) lies outside the star of the vertex: going all the way
  // inverts tets, so the vertex stays pending and nothing inverts.
  TetMesh mesh = cone({0, 0, 0.05}, regular_ring(6, 1.0));
  std::vector<uint8_t> pending(mesh.vertices.size(), 0);
  pending[0] = 1;
  const ProjectionFn far = [](int32_t, const Vec3&) { return Vec3{3, 0, 0}; };
  FinishParams params;
  params.pending_min_dihedral_deg = 0.0;
  const FinishResult r = finish_mesh(mesh, {}, pending, far, params);
  EXPECT_EQ(r.pending_placed, 0);
  EXPECT_EQ(r.on_surface[0], 0);
  EXPECT_EQ(summary(mesh).n_inverted + summary(mesh).n_zero_volume, 0);
  EXPECT_GT(r.max_pending_distance_after, 0.0);
}

TEST(Finish, RejectsBadInput) {
  TetMesh mesh = split_tet({0.25, 0.25, 0.25});
  EXPECT_THROW(finish_mesh(mesh, {1, 0}, {}, [](int32_t, const Vec3& p) { return p; }), InvalidInput);
  EXPECT_THROW(finish_mesh(mesh, {1, 0, 0, 0, 0}, {}, {}), InvalidInput);  // no projection
  EXPECT_THROW(finish_mesh(mesh, {1, 0, 0, 0, 0}, {1, 0, 0, 0, 0}, [](int32_t, const Vec3& p) { return p; }),
               InvalidInput);
  FinishParams params;
  params.shrink = 1.0;
  EXPECT_THROW(finish_mesh(mesh, {}, {}, {}, params), InvalidInput);
  mesh.tets[0][0] = 9;
  EXPECT_THROW(finish_mesh(mesh, {}, {}, {}), InvalidInput);
}

// Kuhn grid of n^3 cubes in [0, 1]^3, interior vertices jittered by up to `jitter` cells and
// box-face vertices jittered inside their face (no tet inverted).
struct BoxCase {
  TetMesh mesh;
  std::vector<uint8_t> on_surface;
};

BoxCase jittered_kuhn_box(int n, double jitter, uint32_t seed) {
  BoxCase c;
  const double h = 1.0 / n;
  auto id = [n](int i, int j, int k) { return static_cast<int32_t>((k * (n + 1) + j) * (n + 1) + i); };
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) c.mesh.vertices.push_back({i * h, j * h, k * h});
  const std::array<std::array<int, 3>, 6> perms{{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        for (const auto& p : perms) {
          std::array<int, 3> at3{i, j, k};
          Tet t{};
          t[0] = id(at3[0], at3[1], at3[2]);
          for (std::size_t s = 0; s < 3; ++s) {
            ++at3[static_cast<std::size_t>(p[s])];
            t[s + 1] = id(at3[0], at3[1], at3[2]);
          }
          const auto& x = c.mesh.vertices;
          if (signed_volume6(x[at(t[0])], x[at(t[1])], x[at(t[2])], x[at(t[3])]) < 0) std::swap(t[2], t[3]);
          c.mesh.tets.push_back(t);
        }
  c.on_surface.assign(c.mesh.vertices.size(), 0);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter * h, jitter * h);
  const std::vector<Vec3> grid = c.mesh.vertices;
  for (std::size_t v = 0; v < grid.size(); ++v) {
    int on_faces = 0;
    for (int a = 0; a < 3; ++a) on_faces += grid[v][a] == 0.0 || grid[v][a] == 1.0;
    if (on_faces > 0) c.on_surface[v] = 1;
    if (on_faces > 1) continue;  // box edges and corners stay
    Vec3 d{u(rng), u(rng), u(rng)};
    for (int a = 0; a < 3; ++a)
      if (grid[v][a] == 0.0 || grid[v][a] == 1.0) d[a] = 0.0;
    c.mesh.vertices[v] = grid[v] + d;
  }
  return c;
}

// Closest point of the box [0, 1]^3 surface to p.
Vec3 box_surface_point(const Vec3& p) {
  Vec3 q{std::clamp(p.x, 0.0, 1.0), std::clamp(p.y, 0.0, 1.0), std::clamp(p.z, 0.0, 1.0)};
  if (q != p) return q;  // outside: the clamp is the closest point
  int best = 0;
  double best_d = 2.0, best_value = 0.0;
  for (int a = 0; a < 3; ++a)
    for (const double side : {0.0, 1.0})
      if (std::abs(p[a] - side) < best_d) {
        best_d = std::abs(p[a] - side);
        best = a;
        best_value = side;
      }
  q[best] = best_value;
  return q;
}

double box_gap(const Vec3& p) { return norm(box_surface_point(p) - p); }

Vec3 box_projection(int32_t, const Vec3& p) { return box_surface_point(p); }

TEST(Finish, JitteredKuhnGridImproves) {
  BoxCase c = jittered_kuhn_box(6, 0.2, 7);
  const QualitySummary before = summary(c.mesh);
  ASSERT_EQ(before.n_inverted + before.n_zero_volume, 0);
  const FinishResult r = finish_mesh(c.mesh, c.on_surface, {}, box_projection);
  const QualitySummary after = summary(c.mesh);
  EXPECT_GT(after.min_dihedral_deg, before.min_dihedral_deg + 3.0);
  EXPECT_EQ(after.n_inverted + after.n_zero_volume + after.n_nonpositive, 0);
  EXPECT_GT(r.vertices_moved, 0);
  EXPECT_NEAR(r.min_dihedral_after_deg, after.min_dihedral_deg, 1e-9);
  for (std::size_t v = 0; v < c.mesh.vertices.size(); ++v)
    if (c.on_surface[v] != 0) {
      EXPECT_LE(box_gap(c.mesh.vertices[v]), 1e-15) << v;
    }
  // Box corners stay corners (the feature guard keeps the edges straight).
  EXPECT_EQ(c.mesh.vertices[0], (Vec3{0, 0, 0}));
  EXPECT_EQ(c.mesh.vertices.back(), (Vec3{1, 1, 1}));
}

TEST(Finish, SameResultForAnyThreadCount) {
  BoxCase a = jittered_kuhn_box(5, 0.2, 11);
  BoxCase b = a;
  {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    finish_mesh(a.mesh, a.on_surface, {}, box_projection);
  }
  finish_mesh(b.mesh, b.on_surface, {}, box_projection);
  ASSERT_EQ(a.mesh.vertices.size(), b.mesh.vertices.size());
  for (std::size_t v = 0; v < a.mesh.vertices.size(); ++v) EXPECT_EQ(a.mesh.vertices[v], b.mesh.vertices[v]) << v;
}

TEST(FinishRegression, CompressedSpot) {
  BoundaryModel model = read_boundary_model({std::string(TETPRESS_DATA_DIR) + "/single/spot.obj"});
  check_model(model);
  const double diagonal = bounding_box(model).diagonal();
  MeshOptions options;
  options.edge_length = 0.02 * diagonal;
  options.stop_after = PipelineStage::compress;
  PipelineResult compressed = run_pipeline(model, options);
  TetMesh& mesh = compressed.mesh;
  const std::size_t n = mesh.vertices.size();
  std::vector<uint8_t> pending(n, 0);
  int64_t pending_count = 0;
  for (std::size_t v = 0; v < n; ++v) {
    pending[v] = compressed.marked[v] != 0 && compressed.arrived[v] == 0;
    pending_count += pending[v];
  }
  ASSERT_GT(pending_count, 0);
  const BoundaryDistance distance(model);
  const ProjectionFn project = [&](int32_t, const Vec3& p) { return distance.nearest(p).closest; };
  const QualitySummary before = summarize_quality(mesh);
  const FinishResult r = finish_mesh(mesh, compressed.arrived, pending, project);
  const QualitySummary after = summarize_quality(mesh);
  EXPECT_NEAR(r.min_dihedral_before_deg, before.min_dihedral_deg, 1e-9);
  EXPECT_NEAR(r.min_dihedral_after_deg, after.min_dihedral_deg, 1e-9);
  EXPECT_GT(after.min_dihedral_deg, before.min_dihedral_deg + 5.0);  // measured 14.9 -> 24.8
  EXPECT_LT(after.max_dihedral_deg, before.max_dihedral_deg);
  EXPECT_EQ(after.n_inverted + after.n_zero_volume + after.n_nonpositive, 0);
  EXPECT_EQ(r.pending, pending_count);
  EXPECT_GT(r.pending_placed, pending_count * 9 / 10);  // measured 332 of 340
  // Every surface vertex (arrived or placed) lies on the boundary.
  int64_t surface = 0;
  for (std::size_t v = 0; v < n; ++v) {
    if (r.on_surface[v] == 0) continue;
    ++surface;
    EXPECT_LE(distance.nearest(mesh.vertices[v]).distance, 1e-12 * diagonal) << v;
  }
  EXPECT_EQ(surface, compressed.stats.arrived + r.pending_placed);
  EXPECT_LE(r.max_surface_deviation, 1e-12 * diagonal);
}

}  // namespace
}  // namespace tetpress
