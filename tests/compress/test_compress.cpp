// Tests of the compression stage: spring kernels against hand values and finite differences,
// halting and arrival on one tet, and compression of graded grids around a sphere and a box.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <tbb/global_control.h>

#include "compress_support.hpp"
#include "tetpress/compress.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/face_pairs.hpp"

namespace tetpress {
namespace {

using compress_test::at;

const std::array<Vec3, 4> kCorner{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}};

TEST(CompressSprings, EdgeSpringHandValues) {
  // Stretched by 1 and separating at speed 1: tension 1.5 * 1 + 0.8 * 1 = 2.3, pulls i back.
  Vec3 f = edge_spring_force({2, 0, 0}, {0, 0, 0}, {1, 0, 0}, {0, 0, 0}, 1.0, 1.5, 0.8);
  EXPECT_DOUBLE_EQ(f.x, -2.3);
  EXPECT_DOUBLE_EQ(f.y, 0.0);
  EXPECT_DOUBLE_EQ(f.z, 0.0);
  // Compressed to 0.5 of rest 1, sideways velocity (no damping): pushes i away, 1.5 * 0.5.
  f = edge_spring_force({0, 0.5, 0}, {0, 0, 0}, {3, 0, 0}, {0, 0, 0}, 1.0, 1.5, 0.8);
  EXPECT_DOUBLE_EQ(f.y, 0.75);
  EXPECT_DOUBLE_EQ(f.x, 0.0);
  // Approaching at speed 2 at rest length: damping only, 0.8 * (-2) tension -> pushes apart.
  f = edge_spring_force({0, 0, 1}, {0, 0, 0}, {0, 0, -2}, {0, 0, 0}, 1.0, 1.5, 0.8);
  EXPECT_DOUBLE_EQ(f.z, 1.6);
}

TEST(CompressSprings, EdgeSpringIsMinusGradientOfItsPotential) {
  const double ks = 1.7, x0 = 0.8, eps = 1e-6;
  const Vec3 xj{0.1, -0.2, 0.3};
  auto energy = [&](const Vec3& xi) {
    const double s = norm(xi - xj) - x0;
    return 0.5 * ks * s * s;
  };
  for (const Vec3& xi : {Vec3{1.0, 0.4, -0.2}, Vec3{0.2, 0.1, 0.5}, Vec3{-0.6, 0.3, 0.9}}) {
    const Vec3 f = edge_spring_force(xi, xj, {}, {}, x0, ks, 0.0);
    for (int a = 0; a < 3; ++a) {
      Vec3 hi = xi, lo = xi;
      hi[a] += eps;
      lo[a] -= eps;
      EXPECT_NEAR(f[a], -(energy(hi) - energy(lo)) / (2 * eps), 1e-7);
    }
  }
}

TEST(CompressSprings, AltitudeSpringMagnitudeAndGradient) {
  const double ks = 1.3, h0 = 1.0;
  for (const double h : {0.5, 0.8, 1.0, 1.7}) {
    std::array<Vec3, 4> p = kCorner;
    p[3] = {0.2, 0.3, h};
    const auto f = tet_altitude_forces(p, {0, 0, 0, h0}, ks, false);
    EXPECT_NEAR(f[3].z, ks * (h0 * h0 / h - h), 1e-12);
    EXPECT_NEAR(f[3].x, 0.0, 1e-12);
    EXPECT_NEAR(f[3].y, 0.0, 1e-12);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(norm(f[static_cast<std::size_t>(k)]), 0.0);
  }
  // General tet: the force on the apex is minus the gradient of ks(h^2/2 - h0^2 ln h).
  const std::array<Vec3, 4> p{Vec3{0.1, 0, 0.05}, Vec3{1.2, 0.1, -0.1}, Vec3{0.3, 0.9, 0.2},
                              Vec3{0.4, 0.3, 0.7}};
  const double eps = 1e-6, rest = 0.9;
  for (int k = 0; k < 4; ++k) {
    std::array<double, 4> h0s{0, 0, 0, 0};
    h0s[static_cast<std::size_t>(k)] = rest;
    const auto f = tet_altitude_forces(p, h0s, ks, false);
    auto energy = [&](const std::array<Vec3, 4>& q) {
      const double h = tet_heights(q)[static_cast<std::size_t>(k)];
      return ks * (h * h / 2 - rest * rest * std::log(h));
    };
    for (int a = 0; a < 3; ++a) {
      auto hi = p, lo = p;
      hi[static_cast<std::size_t>(k)][a] += eps;
      lo[static_cast<std::size_t>(k)][a] -= eps;
      EXPECT_NEAR(f[static_cast<std::size_t>(k)][a], -(energy(hi) - energy(lo)) / (2 * eps), 1e-6);
    }
  }
}

TEST(CompressSprings, AltitudeBarrierGrowsWithoutBound) {
  double previous = 0.0;
  for (const double h : {1e-1, 1e-2, 1e-4, 1e-6, 1e-9}) {
    std::array<Vec3, 4> p = kCorner;
    p[3] = {0.25, 0.25, h};
    const double f = tet_altitude_forces(p, {0, 0, 0, 1.0}, 1.5, true)[3].z;
    EXPECT_GT(f, previous);
    EXPECT_GT(f, 1.0 / h);
    previous = f;
  }
}

TEST(CompressSprings, AltitudeBarrierStopsAConstantPushInFineSteps) {
  // Apex of mass 1 pushed toward its fixed face by a constant force 3, no damping: it turns
  // back near h = 0.1 (a force of 20 would need h ~ 1e-6, beyond what dt = 1e-4 resolves).
  const double ks = 1.5, g = 3.0, dt = 1e-4;
  std::array<Vec3, 4> p = kCorner;
  Vec3 v{};
  double min_h = 1.0;
  for (int s = 0; s < 100000; ++s) {
    const Vec3 f = tet_altitude_forces(p, {0, 0, 0, 1.0}, ks, false)[3] + Vec3{0, 0, -g};
    v += dt * f;
    p[3] += dt * v;
    min_h = std::min(min_h, tet_heights(p)[3]);
  }
  EXPECT_GT(min_h, 0.05);
  EXPECT_GT(tet_heights(p)[3], 0.0);
  // Energy bound: g (1 - h) <= ks (h^2/2 - ln h) - ks/2 at the turning point.
  const double h = min_h;
  EXPECT_NEAR(g * (1 - h), ks * (h * h / 2 - std::log(h)) - ks / 2, 0.05);
}

TEST(CompressSprings, BarycentricReactionBalancesMomentum) {
  const std::array<Vec3, 4> p{Vec3{0.1, 0, 0.05}, Vec3{1.2, 0.1, -0.1}, Vec3{0.3, 0.9, 0.2},
                              Vec3{0.4, 0.3, 0.7}};
  const auto f = tet_altitude_forces(p, {0.9, 0.4, 1.1, 0.6}, 1.5, true);
  Vec3 sum{}, torque{};
  for (int k = 0; k < 4; ++k) {
    sum += f[static_cast<std::size_t>(k)];
    torque += cross(p[static_cast<std::size_t>(k)], f[static_cast<std::size_t>(k)]);
  }
  EXPECT_LT(norm(sum), 1e-12);
  EXPECT_LT(norm(torque), 1e-12);
  const auto one_sided = tet_altitude_forces(p, {0.9, 0.4, 1.1, 0.6}, 1.5, false);
  Vec3 sum1{};
  for (const Vec3& v : one_sided) sum1 += v;
  EXPECT_GT(norm(sum1), 0.1);  // the paper's form does not balance
}

TEST(CompressSprings, HeightsOfTheCornerTet) {
  const auto h = tet_heights(kCorner);
  EXPECT_NEAR(h[0], 1.0 / std::sqrt(3.0), 1e-15);
  EXPECT_DOUBLE_EQ(h[1], 1.0);
  EXPECT_DOUBLE_EQ(h[2], 1.0);
  EXPECT_DOUBLE_EQ(h[3], 1.0);
}

TetMesh one_tet() {
  TetMesh m;
  m.vertices = {kCorner[0], kCorner[1], kCorner[2], Vec3{0.25, 0.25, 1.0}};
  m.tets = {{0, 1, 2, 3}};
  m.tet_region = {1};
  m.int_cell_data.emplace_back("level", std::vector<int32_t>{3});
  return m;
}

// one_tet with a second tet below its base face, apex 4 at (0.3, 0.3, -1).
TetMesh two_tets() {
  TetMesh m = one_tet();
  m.vertices.push_back({0.3, 0.3, -1.0});
  m.tets.push_back({0, 2, 1, 4});
  m.int_cell_data[0].second.push_back(3);
  m.tet_region.push_back(1);
  return m;
}

compress_test::ShapeFn plane_below(double z0) {  // model = {z < z0}
  return [z0](const Vec3& p) { return BoundaryTarget{{p.x, p.y, z0}, p.z - z0}; };
}

TEST(CompressRun, MarkedVertexHeadingIntoItsFaceIsHaltedAtTheFloor) {
  // Apex marked, target far below the opposite face; soft springs so the face hardly moves.
  const TetMesh mesh = one_tet();
  CompressParams params;
  params.ks = 0.01;
  params.kd = 0.0;
  params.speed = 1.0;
  params.clamp_steps = true;  // approach the floor in ever shorter steps instead of stopping early
  params.max_steps = 60;
  params.record_history = true;
  const auto r = compress_to_boundary(mesh, {0, 0, 0, 1}, 3, compress_test::per_vertex(plane_below(-5.0)), params);
  EXPECT_EQ(r.arrived_count, 0);
  EXPECT_GE(r.min_height_ratio, params.min_height_fraction);
  EXPECT_LT(r.min_height_ratio, 0.45);  // it did reach the floor
  int halted_steps = 0;
  for (const auto& s : r.history) halted_steps += s.halted > 0;
  EXPECT_GT(halted_steps, 10);
  EXPECT_GT(compress_test::min_signed_volume6(r.positions, mesh.tets), 0.0);
  const double h = tet_heights({r.positions[0], r.positions[1], r.positions[2], r.positions[3]})[3];
  EXPECT_GE(h, 0.4 * 0.999);
  EXPECT_EQ(r.stuck_count + r.moving_count, 1);
}

TEST(CompressRun, MarkedVertexCrossingAPlaneIsPlacedOnItAndFixed) {
  const TetMesh mesh = one_tet();
  const auto target = plane_below(0.55);
  int calls = 0, last_total = 0, first_left = -1, last_left = -1;
  const auto r = compress_to_boundary(mesh, {0, 0, 0, 1}, 3, compress_test::per_vertex(target), {},
                                      [&](int, int, int total, int steps_left) {
                                        ++calls;
                                        last_total = total;
                                        if (first_left < 0) first_left = steps_left;
                                        last_left = steps_left;
                                      });
  EXPECT_EQ(last_total, 1);
  // The progress estimate: steps still to come while the vertex travels, none once it arrived.
  if (r.steps > 1) {
    EXPECT_GE(first_left, 1);
  }
  EXPECT_EQ(last_left, 0);
  ASSERT_EQ(r.arrived_count, 1);
  EXPECT_EQ(r.arrived[3], 1);
  EXPECT_EQ(r.positions[3].z, 0.55);  // exactly the query's closest point
  EXPECT_EQ(calls, r.steps);
  EXPECT_LT(r.steps, CompressParams{}.max_steps);
  EXPECT_EQ(r.max_distance_left, 0.0);
  EXPECT_GT(compress_test::min_signed_volume6(r.positions, mesh.tets), 0.0);
  // Fixed once placed: a second marked vertex that never arrives keeps the run going.
  const TetMesh two = two_tets();
  CompressParams long_run;
  long_run.max_steps = 200;
  const auto r2 = compress_to_boundary(two, {0, 0, 0, 1, 1}, 3, compress_test::per_vertex(plane_below(0.55)), long_run);
  EXPECT_EQ(r2.arrived[3], 1);
  EXPECT_EQ(r2.positions[3].z, 0.55);
  EXPECT_GT(compress_test::min_signed_volume6(r2.positions, two.tets), 0.0);
}

TEST(CompressRun, StallEndsARunWhoseLastVertexNoLongerArrives) {
  // Vertex 3 arrives within a few steps. Vertex 4 lies inside its model {z < 0}, so it moves out
  // along its outward normal (down), away from the plane: it keeps moving and never arrives.
  const TetMesh two = two_tets();
  CompressParams params;
  params.max_steps = 200;
  params.clamp_steps = true;  // long steps are shortened: vertex 4 is never halted (stuck)
  params.ks = 0.01;           // soft springs: the face under vertex 3 hardly moves
  params.kd = 0.0;
  params.stall_steps = 0;     // never: the step cap ends the run
  const auto near = plane_below(0.55), away = plane_below(0.0);
  const BoundaryQueryFn targets = [&](int32_t v, const Vec3& p) { return v == 4 ? away(p) : near(p); };
  const auto capped = compress_to_boundary(two, {0, 0, 0, 1, 1}, 3, targets, params);
  ASSERT_EQ(capped.arrived_count, 1);
  EXPECT_EQ(capped.steps, 200);
  EXPECT_FALSE(capped.stalled);
  params.stall_steps = 20;  // no arrival in 20 steps: stop
  int last_step = 0, last_arrival_step = 0, arrived_before = 0;
  const auto stalled = compress_to_boundary(two, {0, 0, 0, 1, 1}, 3, targets, params,
                                            [&](int step, int arrived, int, int) {
                                              if (arrived > arrived_before) last_arrival_step = step;
                                              arrived_before = arrived;
                                              last_step = step;
                                            });
  EXPECT_TRUE(stalled.stalled);
  EXPECT_EQ(stalled.arrived_count, 1);
  EXPECT_EQ(stalled.steps, last_step);
  EXPECT_EQ(stalled.steps, std::max(last_arrival_step, 0) + 20);  // the first window without an arrival
  EXPECT_EQ(stalled.stuck_count + stalled.moving_count, 1);
  EXPECT_GT(compress_test::min_signed_volume6(stalled.positions, two.tets), 0.0);
  params.stall_steps = -1;
  EXPECT_THROW(compress_to_boundary(two, {0, 0, 0, 1, 1}, 3, targets, params), InvalidInput);
}

TEST(CompressRun, RejectsBadInput) {
  const TetMesh mesh = one_tet();
  const auto target = plane_below(0.5);
  EXPECT_THROW(compress_to_boundary(mesh, {0, 0, 1}, 3, compress_test::per_vertex(target)), InvalidInput);
  EXPECT_THROW(compress_to_boundary(mesh, {1, 1, 1, 1}, 3, compress_test::per_vertex(target)), InvalidInput);
  EXPECT_THROW(compress_to_boundary(mesh, {0, 0, 0, 1}, 2, compress_test::per_vertex(target)), InvalidInput);  // level 3 > 2
  TetMesh flipped = mesh;
  std::swap(flipped.tets[0][0], flipped.tets[0][1]);
  EXPECT_THROW(compress_to_boundary(flipped, {0, 0, 0, 1}, 3, compress_test::per_vertex(target)), InvalidInput);
  CompressParams bad;
  bad.altitude_springs_per_tet = 2;
  EXPECT_THROW(compress_to_boundary(mesh, {0, 0, 0, 1}, 3, compress_test::per_vertex(target), bad), InvalidInput);
}

// Graded grids around analytic shapes.
void check_compressed(const compress_test::DMeshCase& c, const compress_test::ShapeFn& shape,
                      const CompressResult& r, const CompressParams& params, const char* name) {
  ASSERT_EQ(r.positions.size(), c.mesh.vertices.size());
  EXPECT_GT(compress_test::min_signed_volume6(r.positions, c.mesh.tets), 0.0) << name;
  EXPECT_GE(r.min_height_ratio, params.min_height_fraction - 1e-12) << name;
  double worst = 0.0;
  for (std::size_t i = 0; i < r.positions.size(); ++i) {
    if (!c.marked[i]) continue;
    const BoundaryTarget b = shape(r.positions[i]);
    if (r.arrived[i]) {
      EXPECT_LT(std::abs(b.signed_distance), 1e-12) << name << " vertex " << i;
    } else {
      worst = std::max(worst, std::abs(b.signed_distance));
    }
  }
  EXPECT_LE(worst, c.finest_edge) << name;
  EXPECT_DOUBLE_EQ(worst, r.max_distance_left) << name;
  EXPECT_GE(r.arrived_count, 0.9 * r.marked_count) << name;
  const auto d = compress_test::dihedral_range(r.positions, c.mesh.tets);
  std::printf(
      "[ %s ] %zu tets, %d marked, %.1f%% arrived, %d steps, max left %.3g (finest edge %.3g), "
      "dihedral %.1f..%.1f deg, min height ratio %.3f\n",
      name, c.mesh.tets.size(), r.marked_count, 100.0 * r.arrived_count / std::max(1, r.marked_count),
      r.steps, r.max_distance_left, c.finest_edge, d.min, d.max, r.min_height_ratio);
  EXPECT_GT(d.min, 5.0) << name;
}

TEST(CompressGrid, Sphere) {
  const Vec3 centre{0.5, 0.5, 0.5};
  const compress_test::ShapeFn shape = [&](const Vec3& p) { return compress_test::sphere_target(p, centre, 0.3); };
  const auto c = compress_test::make_case(shape, 0.25, 6);
  ASSERT_GT(c.mesh.tets.size(), 1000u);
  const CompressParams params;
  const auto r = compress_to_boundary(c.mesh, c.marked, c.max_level, compress_test::per_vertex(shape), params);
  check_compressed(c, shape, r, params, "sphere");
  // The d-mesh's hull is its marked layer: every corner of a face of one tet, none else.
  const std::size_t n = c.mesh.vertices.size();
  EXPECT_EQ(r.on_hull, unshared_face_vertices(c.mesh.tets, n, face_pairs(c.mesh.tets, n)));
  std::size_t on_hull = 0;
  for (const uint8_t flag : r.on_hull) on_hull += flag;
  EXPECT_GT(on_hull, 100u);
}

TEST(CompressGrid, Box) {
  Box3 box;
  box.extend(Vec3{0.21, 0.27, 0.3});
  box.extend(Vec3{0.78, 0.74, 0.71});
  const compress_test::ShapeFn shape = [&](const Vec3& p) { return compress_test::box_target(p, box); };
  const auto c = compress_test::make_case(shape, 0.25, 6);
  ASSERT_GT(c.mesh.tets.size(), 1000u);
  const CompressParams params;
  const auto r = compress_to_boundary(c.mesh, c.marked, c.max_level, compress_test::per_vertex(shape), params);
  check_compressed(c, shape, r, params, "box");
}

TEST(CompressGrid, TorusSameResultForOneAndTwoThreads) {
  // Level 9 leaves a few marked vertices stuck (cap tets: 3 marked, 2 of them arrived).
  const Vec3 centre{0.5, 0.5, 0.5};
  const compress_test::ShapeFn shape = [&](const Vec3& p) {
    return compress_test::torus_target(p, centre, 0.28, 0.12);
  };
  const auto c = compress_test::make_case(shape, 0.25, 9);
  const CompressParams params;
  CompressResult one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = compress_to_boundary(c.mesh, c.marked, c.max_level, compress_test::per_vertex(shape), params);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = compress_to_boundary(c.mesh, c.marked, c.max_level, compress_test::per_vertex(shape), params);
  }
  EXPECT_EQ(one.steps, two.steps);
  EXPECT_EQ(one.arrived, two.arrived);
  ASSERT_EQ(one.positions.size(), two.positions.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < one.positions.size(); ++i)
    differing += one.positions[i] == two.positions[i] ? 0 : 1;
  EXPECT_EQ(differing, 0u);
  EXPECT_EQ(one.max_distance_left, two.max_distance_left);
  check_compressed(c, shape, one, params, "torus");
}

// The altitude springs in phases of a few tets (every vertex's tets spread over several
// phases, with both spring kinds) give the bits of one phase over the whole mesh.
TEST(CompressGrid, AltitudePhasesDoNotChangeTheResult) {
  const Vec3 centre{0.5, 0.5, 0.5};
  const compress_test::ShapeFn shape = [&](const Vec3& p) {
    return compress_test::torus_target(p, centre, 0.28, 0.12);
  };
  const auto c = compress_test::make_case(shape, 0.25, 7);
  ASSERT_GT(c.mesh.tets.size(), 2000u);
  for (const int springs : {4, 3}) {
    SCOPED_TRACE("springs per tet " + std::to_string(springs));
    CompressParams whole;
    whole.altitude_springs_per_tet = springs;
    whole.altitude_phase_tets = c.mesh.tets.size();
    CompressParams phased = whole;
    phased.altitude_phase_tets = 97;
    const auto a = compress_to_boundary(c.mesh, c.marked, c.max_level, compress_test::per_vertex(shape), whole);
    const auto b = compress_to_boundary(c.mesh, c.marked, c.max_level, compress_test::per_vertex(shape), phased);
    EXPECT_GT(a.steps, 10);
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(a.arrived, b.arrived);
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.min_height_ratio, b.min_height_ratio);
  }
  CompressParams none;
  none.altitude_phase_tets = 0;
  EXPECT_THROW(compress_to_boundary(c.mesh, c.marked, c.max_level, compress_test::per_vertex(shape), none),
               InvalidInput);
}

}  // namespace
}  // namespace tetpress
