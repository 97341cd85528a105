// Unit tests of the per-region quality figures and the per-interface fidelity on two labelled
// cubes of Kuhn tets against a hand-made model of the two boxes: exact fit, one moved vertex.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <thread>

#include "tetpress/errors.hpp"
#include "tetpress/fidelity.hpp"
#include "tetpress/quality.hpp"
#include "writers/fixtures.hpp"

namespace tetpress {
namespace {

// Adds the rectangle origin + [0,1] u + [0,1] v as two triangles separating `regions`.
void add_rectangle(BoundaryModel& model, const Vec3& origin, const Vec3& u, const Vec3& v, RegionPair regions) {
  const auto base = static_cast<int32_t>(model.vertices.size());
  for (const Vec3& p : {origin, origin + u, origin + u + v, origin + v}) model.vertices.push_back(p);
  model.triangles.push_back({base, base + 1, base + 2});
  model.triangles.push_back({base, base + 2, base + 3});
  model.triangle_regions.push_back(regions);
  model.triangle_regions.push_back(regions);
}

// The box [0,2]^3, region 1 where x < 1 and region 2 where x > 1 (two_regions), else all 1.
BoundaryModel two_boxes(bool two_regions) {
  BoundaryModel model;
  model.source = "two boxes";
  const RegionPair left{1, 0};
  const RegionPair right{two_regions ? 2 : 1, 0};
  const Vec3 x{1, 0, 0}, y{0, 2, 0}, z{0, 0, 2};
  add_rectangle(model, {0, 0, 0}, z, y, left);   // x = 0
  add_rectangle(model, {2, 0, 0}, y, z, right);  // x = 2
  for (const double x0 : {0.0, 1.0}) {
    const RegionPair side = x0 == 0.0 ? left : right;
    add_rectangle(model, {x0, 0, 0}, x, z, side);  // y = 0
    add_rectangle(model, {x0, 2, 0}, z, x, side);  // y = 2
    add_rectangle(model, {x0, 0, 0}, y, x, side);  // z = 0
    add_rectangle(model, {x0, 0, 2}, x, y, side);  // z = 2
  }
  if (two_regions) add_rectangle(model, {1, 0, 0}, y, z, RegionPair{1, 2});  // x = 1
  return model;
}

const PairFidelity& find_pair(const std::vector<PairFidelity>& pairs, int32_t a, int32_t b) {
  const auto it = std::find_if(pairs.begin(), pairs.end(), [&](const PairFidelity& p) { return p.a == a && p.b == b; });
  if (it == pairs.end()) throw std::runtime_error("pair not reported");
  return *it;
}

// Coarser samples than the default (the cubes are few triangles of the whole diagonal).
const FidelityParams kParams{.spacing_fraction = 2e-2};

// The vertex at grid point (1, 1, 1) of kuhn_grid(2): on the x = 1 interface, inside the box.
constexpr std::size_t kCentre = (1 * 3 + 1) * 3 + 1;

TEST(InterfaceFidelity, TwoCubesFitExactlyOnEveryPair) {
  const TetMesh mesh = test::kuhn_grid(2);
  const std::vector<PairFidelity> pairs = measure_interface_fidelity(two_boxes(true), mesh, kParams);
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0].a, 0);
  EXPECT_EQ(pairs[0].b, 1);
  EXPECT_EQ(pairs[1].a, 0);
  EXPECT_EQ(pairs[1].b, 2);
  EXPECT_EQ(pairs[2].a, 1);
  EXPECT_EQ(pairs[2].b, 2);
  // Hull of one half: the x face (2 x 2 squares, 2 triangles each) and 4 half faces (1 x 2).
  EXPECT_EQ(pairs[0].mesh_faces, 8 + 4 * 4);
  EXPECT_EQ(pairs[1].mesh_faces, 8 + 4 * 4);
  EXPECT_EQ(pairs[2].mesh_faces, 8);
  EXPECT_EQ(pairs[0].input_triangles, 10);
  EXPECT_EQ(pairs[1].input_triangles, 10);
  EXPECT_EQ(pairs[2].input_triangles, 2);
  for (const PairFidelity& pair : pairs) {
    EXPECT_TRUE(pair.measured());
    EXPECT_LT(pair.hausdorff(), 1e-12) << pair.a << "|" << pair.b;
    EXPECT_LT(pair.mean_symmetric(), 1e-12);
    EXPECT_GT(pair.mesh_to_input.samples, 0);
    EXPECT_GT(pair.input_to_mesh.samples, 0);
  }
}

TEST(InterfaceFidelity, MovedInterfaceVertexShowsOnItsPairOnly) {
  TetMesh mesh = test::kuhn_grid(2);
  constexpr double kShift = 0.1;
  mesh.vertices[kCentre].x += kShift;
  const QualitySummary quality = summarize_quality(mesh);
  ASSERT_EQ(quality.n_nonpositive, 0);
  const FidelityReport report = measure_fidelity_report(two_boxes(true), mesh, kParams);
  const PairFidelity& interface = find_pair(report.pairs, 1, 2);
  // The moved vertex is a corner sample, 0.1 from the plane x = 1 and no point of the tent
  // around it is farther.
  EXPECT_NEAR(interface.mesh_to_input.max, kShift, 1e-12);
  EXPECT_NEAR(interface.hausdorff(), kShift, 1e-12);
  EXPECT_GT(interface.input_to_mesh.max, 0.0);
  EXPECT_LT(interface.input_to_mesh.max, kShift);
  EXPECT_GT(interface.mean_symmetric(), 0.0);
  EXPECT_LT(find_pair(report.pairs, 0, 1).hausdorff(), 1e-12);
  EXPECT_LT(find_pair(report.pairs, 0, 2).hausdorff(), 1e-12);
  // The interface is nearest to the vertex overall too: the global figure is the same.
  EXPECT_NEAR(report.global.hausdorff(), kShift, 1e-12);
  // The same samples: the per-pair sample counts add up to the global ones.
  int64_t mesh_samples = 0;
  int64_t input_samples = 0;
  for (const PairFidelity& pair : report.pairs) {
    mesh_samples += pair.mesh_to_input.samples;
    input_samples += pair.input_to_mesh.samples;
  }
  EXPECT_EQ(mesh_samples, report.global.mesh_to_input.samples);
  EXPECT_EQ(input_samples, report.global.input_to_mesh.samples);
  // The parts of the report are what the two other functions return.
  const Fidelity global = measure_fidelity(two_boxes(true), mesh, kParams);
  EXPECT_EQ(global.hausdorff(), report.global.hausdorff());
  EXPECT_EQ(global.mean_symmetric(), report.global.mean_symmetric());
}

TEST(InterfaceFidelity, InterfaceMovedAgainstTheHullIsMeasuredAgainstItsOwnPair) {
  // A hull vertex of region 1 pushed inwards towards the interface: its distance to the hull
  // (its own pair) counts, not the (nearer) interface of the other pair.
  TetMesh mesh = test::kuhn_grid(2);
  constexpr std::size_t kHullCentre = (1 * 3 + 1) * 3 + 0;  // (0, 1, 1), on x = 0
  constexpr double kShift = 0.6;                              // to x = 0.6: 0.4 from x = 1
  mesh.vertices[kHullCentre].x += kShift;
  ASSERT_EQ(summarize_quality(mesh).n_nonpositive, 0);
  const FidelityReport report = measure_fidelity_report(two_boxes(true), mesh, kParams);
  EXPECT_NEAR(find_pair(report.pairs, 0, 1).mesh_to_input.max, kShift, 1e-12);
  // Overall, the nearest input triangle of that vertex is the interface at x = 1 (0.4); the
  // largest overall distance of the dented hull is attained elsewhere on it but below 0.6.
  EXPECT_LT(report.global.mesh_to_input.max, kShift - 1e-3);
  EXPECT_LT(find_pair(report.pairs, 1, 2).hausdorff(), 1e-12);
}

// The box of two_boxes(false) whose face x = 0 is a fan of 2 * kSlivers long thin triangles
// from the corner (0, 0, 0) to its two far edges (as scans and CAD exports often have).
constexpr int kSlivers = 100;
BoundaryModel box_with_sliver_face() {
  BoundaryModel plain = two_boxes(false);
  BoundaryModel model;
  model.source = "box with a sliver face";
  model.vertices = plain.vertices;
  for (std::size_t t = 2; t < plain.triangles.size(); ++t) {  // all but the face x = 0
    model.triangles.push_back(plain.triangles[t]);
    model.triangle_regions.push_back(plain.triangle_regions[t]);
  }
  const auto apex = static_cast<int32_t>(model.vertices.size());
  model.vertices.push_back({0, 0, 0});
  for (int i = 0; i <= 2 * kSlivers; ++i) {  // (0, 0, 2) -> (0, 2, 2) -> (0, 2, 0)
    const double s = 2.0 * static_cast<double>(std::min(i, kSlivers)) / kSlivers;
    const double r = 2.0 * static_cast<double>(std::max(0, i - kSlivers)) / kSlivers;
    model.vertices.push_back({0, s, 2.0 - r});
    if (i > 0) {
      model.triangles.push_back({apex, apex + i, apex + i + 1});
      model.triangle_regions.push_back({1, 0});
    }
  }
  return model;
}

TEST(InterfaceFidelity, SliverFacesAreSampledByTheirAreaWithTheSameDistances) {
  // The hull vertex (0, 1, 1) pushed in: the input's face x = 0 is farthest from the mesh there.
  TetMesh mesh = test::kuhn_grid(2);
  constexpr std::size_t kHullCentre = (1 * 3 + 1) * 3 + 0;
  mesh.vertices[kHullCentre].x += 0.3;
  ASSERT_EQ(summarize_quality(mesh).n_nonpositive, 0);
  const FidelityReport plain = measure_fidelity_report(two_boxes(false), mesh, kParams);
  const FidelityReport fan = measure_fidelity_report(box_with_sliver_face(), mesh, kParams);
  const double spacing = kParams.spacing_fraction * plain.global.diagonal;
  EXPECT_GT(plain.global.input_to_mesh.max, 0.2);
  EXPECT_NEAR(fan.global.input_to_mesh.max, plain.global.input_to_mesh.max, 0.5 * spacing);
  EXPECT_NEAR(fan.global.input_to_mesh.mean, plain.global.input_to_mesh.mean,
              0.1 * plain.global.input_to_mesh.mean);
  EXPECT_NEAR(fan.global.mesh_to_input.max, plain.global.mesh_to_input.max, 1e-12);
  // A barycentric grid on each sliver (sub-edge <= spacing) takes over 3x the samples here.
  EXPECT_LT(fan.global.input_to_mesh.samples, 3 * plain.global.input_to_mesh.samples);
}

TEST(InterfaceFidelity, SingleRegionGivesOnePairEqualToTheGlobalFigures) {
  TetMesh mesh = test::kuhn_grid(2);
  std::fill(mesh.tet_region.begin(), mesh.tet_region.end(), 1);
  mesh.vertices[(1 * 3 + 1) * 3 + 0].x += 0.3;  // dent the x = 0 face
  mesh.vertices[(0 * 3 + 1) * 3 + 1].z -= 0.2;  // bulge the z = 0 face
  const BoundaryModel input = two_boxes(false);
  const Fidelity global = measure_fidelity(input, mesh, kParams);
  const std::vector<PairFidelity> pairs = measure_interface_fidelity(input, mesh, kParams);
  ASSERT_EQ(pairs.size(), 1u);
  const PairFidelity& pair = pairs.front();
  EXPECT_EQ(pair.a, 0);
  EXPECT_EQ(pair.b, 1);
  EXPECT_EQ(pair.mesh_faces, 6 * 8);
  EXPECT_EQ(pair.input_triangles, static_cast<int64_t>(input.triangles.size()));
  EXPECT_NEAR(global.hausdorff(), 0.3, 1e-12);
  EXPECT_EQ(pair.mesh_to_input.max, global.mesh_to_input.max);
  EXPECT_EQ(pair.mesh_to_input.mean, global.mesh_to_input.mean);
  EXPECT_EQ(pair.mesh_to_input.samples, global.mesh_to_input.samples);
  EXPECT_EQ(pair.input_to_mesh.max, global.input_to_mesh.max);
  EXPECT_EQ(pair.input_to_mesh.mean, global.input_to_mesh.mean);
  EXPECT_EQ(pair.input_to_mesh.samples, global.input_to_mesh.samples);
}

// The box rectangle as k x k squares of two triangles each (a finer input than two_boxes).
void add_fine_rectangle(BoundaryModel& model, const Vec3& origin, const Vec3& u, const Vec3& v, int k,
                        RegionPair regions) {
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j)
      add_rectangle(model, origin + (double(i) / k) * u + (double(j) / k) * v, (1.0 / k) * u, (1.0 / k) * v,
                    regions);
}

BoundaryModel fine_two_boxes(int k) {
  BoundaryModel model;
  model.source = "fine two boxes";
  const BoundaryModel coarse = two_boxes(true);
  for (std::size_t t = 0; t < coarse.triangles.size(); t += 2) {  // each rectangle: corners 0, 1, 3
    const auto& tri = coarse.triangles[t];
    const Vec3& o = coarse.vertices[static_cast<std::size_t>(tri[0])];
    const Vec3 u = coarse.vertices[static_cast<std::size_t>(tri[1])] - o;
    const Vec3 w = coarse.vertices[static_cast<std::size_t>(coarse.triangles[t + 1][2])] - o;
    add_fine_rectangle(model, o, u, w, k, coarse.triangle_regions[t]);
  }
  return model;
}

// Every sample's distance is the same whether a block of samples shares one search for the
// target triangles near it or each sample searches the whole target: the figures are equal,
// to the bit, globally and per pair, for an input coarser than the mesh and for one finer.
TEST(InterfaceFidelity, SharedSearchesGiveTheSameFigures) {
  TetMesh mesh = test::kuhn_grid(6);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.04, 0.04);
  for (Vec3& p : mesh.vertices) p = (1.0 / 3.0) * p + Vec3{jitter(rng), jitter(rng), jitter(rng)};
  ASSERT_EQ(summarize_quality(mesh).n_nonpositive, 0);
  for (const BoundaryModel& input : {two_boxes(true), fine_two_boxes(9)}) {
    FidelityParams shared{.spacing_fraction = 4e-3};
    FidelityParams alone = shared;
    alone.shared_searches = false;
    const FidelityReport a = measure_fidelity_report(input, mesh, shared);
    const FidelityReport b = measure_fidelity_report(input, mesh, alone);
    EXPECT_GT(a.global.hausdorff(), 0.02);
    EXPECT_GT(a.global.input_to_mesh.samples, 10000);
    EXPECT_EQ(a.global.mesh_to_input.max, b.global.mesh_to_input.max);
    EXPECT_EQ(a.global.mesh_to_input.mean, b.global.mesh_to_input.mean);
    EXPECT_EQ(a.global.mesh_to_input.samples, b.global.mesh_to_input.samples);
    EXPECT_EQ(a.global.input_to_mesh.max, b.global.input_to_mesh.max);
    EXPECT_EQ(a.global.input_to_mesh.mean, b.global.input_to_mesh.mean);
    EXPECT_EQ(a.global.input_to_mesh.samples, b.global.input_to_mesh.samples);
    ASSERT_EQ(a.pairs.size(), b.pairs.size());
    for (std::size_t k = 0; k < a.pairs.size(); ++k) {
      EXPECT_EQ(a.pairs[k].mesh_to_input.max, b.pairs[k].mesh_to_input.max) << k;
      EXPECT_EQ(a.pairs[k].mesh_to_input.mean, b.pairs[k].mesh_to_input.mean) << k;
      EXPECT_EQ(a.pairs[k].input_to_mesh.max, b.pairs[k].input_to_mesh.max) << k;
      EXPECT_EQ(a.pairs[k].input_to_mesh.mean, b.pairs[k].input_to_mesh.mean) << k;
    }
  }
}

// The progress: told from the calling thread, never going back, through both directions'
// first passes (16 steps each) to 1; the figures are those measured without it.
TEST(InterfaceFidelity, ProgressRisesToOneFromTheCallingThread) {
  const TetMesh mesh = test::kuhn_grid(4, 0.15, 7);
  std::vector<double> told;
  const std::thread::id caller = std::this_thread::get_id();
  bool other_thread = false;
  FidelityParams params = kParams;
  params.progress = [&](double fraction) {
    told.push_back(fraction);
    other_thread = other_thread || std::this_thread::get_id() != caller;
  };
  const FidelityReport report = measure_fidelity_report(two_boxes(true), mesh, params);
  EXPECT_FALSE(other_thread);
  ASSERT_GE(told.size(), 34u);
  EXPECT_TRUE(std::is_sorted(told.begin(), told.end()));
  EXPECT_GT(told.front(), 0.0);
  EXPECT_EQ(told.back(), 1.0);
  EXPECT_NE(std::find(told.begin(), told.end(), 0.5), told.end());  // the first direction's end
  const FidelityReport quiet = measure_fidelity_report(two_boxes(true), mesh, kParams);
  EXPECT_EQ(report.global.hausdorff(), quiet.global.hausdorff());
  EXPECT_EQ(report.global.mean_symmetric(), quiet.global.mean_symmetric());
}

TEST(InterfaceFidelity, PairsOnOneSideOnlyAreCountedAndInfinite) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Mesh labelled 1 | 2, input one region: {0,2} and {1,2} exist only in the mesh.
  const std::vector<PairFidelity> mesh_only = measure_interface_fidelity(two_boxes(false), test::kuhn_grid(2), kParams);
  ASSERT_EQ(mesh_only.size(), 3u);
  EXPECT_TRUE(mesh_only[0].measured());
  EXPECT_LT(mesh_only[0].mesh_to_input.max, 1e-12);  // the region-1 hull lies on the input
  for (const PairFidelity* pair : {&mesh_only[1], &mesh_only[2]}) {
    EXPECT_FALSE(pair->measured());
    EXPECT_GT(pair->mesh_faces, 0);
    EXPECT_EQ(pair->input_triangles, 0);
    EXPECT_EQ(pair->hausdorff(), kInf);
    EXPECT_EQ(pair->mean_symmetric(), kInf);
    EXPECT_EQ(pair->mesh_to_input.samples, 0);
  }
  // Mesh labelled 1 only, input 1 | 2: {1,2} exists only in the input.
  TetMesh one = test::kuhn_grid(2);
  std::fill(one.tet_region.begin(), one.tet_region.end(), 1);
  const std::vector<PairFidelity> input_only = measure_interface_fidelity(two_boxes(true), one, kParams);
  const PairFidelity& interface = find_pair(input_only, 1, 2);
  EXPECT_EQ(interface.mesh_faces, 0);
  EXPECT_EQ(interface.input_triangles, 2);
  EXPECT_EQ(interface.hausdorff(), kInf);
  // Nothing to measure at all: empty mesh.
  const FidelityReport empty = measure_fidelity_report(two_boxes(true), TetMesh{}, kParams);
  EXPECT_EQ(empty.global.hausdorff(), 0.0);
  EXPECT_EQ(empty.pairs.size(), 3u);
  for (const PairFidelity& pair : empty.pairs) EXPECT_FALSE(pair.measured());
}

// The input's samples that do not count are left out of input -> mesh: the box's own faces lie
// on the mesh boundary (the box), and a wall inside it at x = 1.5 lies up to 0.5 from it; with
// only the wall's points below z = 0.25 counting, up to 0.25.
TEST(InterfaceFidelity, FilteredInputSamplesAreLeftOut) {
  const BoundaryModel box = two_boxes(false);
  BoundaryModel input = box;
  add_rectangle(input, {1.5, 0, 0}, {0, 2, 0}, {0, 0, 2}, RegionPair{1, 0});
  const TetMesh mesh = test::kuhn_grid(2);
  const Fidelity all = measure_fidelity(input, mesh, kParams);
  EXPECT_NEAR(all.input_to_mesh.max, 0.5, 1e-9);
  // Flags without a filter on any triangle of theirs change nothing, to the bit.
  FidelityParams none = kParams;
  none.filtered_input.assign(input.triangles.size(), 0);
  none.input_sample_counts = [](std::size_t, const Vec3&) { return false; };
  const Fidelity same = measure_fidelity(input, mesh, none);
  EXPECT_EQ(same.input_to_mesh.max, all.input_to_mesh.max);
  EXPECT_EQ(same.input_to_mesh.mean, all.input_to_mesh.mean);
  EXPECT_EQ(same.input_to_mesh.samples, all.input_to_mesh.samples);
  // The wall's two triangles (the last ones) filtered: below z = 0.25 only.
  FidelityParams low = none;
  low.filtered_input[input.triangles.size() - 1] = 1;
  low.filtered_input[input.triangles.size() - 2] = 1;
  low.input_sample_counts = [&](std::size_t t, const Vec3& p) {
    EXPECT_GE(t, input.triangles.size() - 2);
    return p.z < 0.25;
  };
  const Fidelity filtered = measure_fidelity(input, mesh, low);
  EXPECT_LE(filtered.input_to_mesh.max, 0.25);
  EXPECT_GT(filtered.input_to_mesh.max, 0.2);
  EXPECT_LT(filtered.input_to_mesh.samples, all.input_to_mesh.samples);
  EXPECT_LT(filtered.input_to_mesh.mean, all.input_to_mesh.mean);
  EXPECT_EQ(filtered.mesh_to_input.max, all.mesh_to_input.max);  // the other direction as before
  // None of the wall counting: the box fits.
  low.input_sample_counts = [](std::size_t, const Vec3&) { return false; };
  EXPECT_LT(measure_fidelity(input, mesh, low).input_to_mesh.max, 1e-12);
  // Flags without a filter are an error.
  FidelityParams unset = kParams;
  unset.filtered_input.assign(input.triangles.size(), 1);
  EXPECT_THROW(measure_fidelity(input, mesh, unset), InvalidInput);
}

// The input triangles farther than FidelityParams::far_input_distance from the mesh boundary:
// the wall inside the box (up to 0.5 from it) is, the box's own faces (on it) are not; a
// filter that leaves out the wall's far points takes it off the list.
TEST(InterfaceFidelity, FarInputTrianglesAreListed) {
  const BoundaryModel box = two_boxes(false);
  BoundaryModel input = box;
  add_rectangle(input, {1.5, 0, 0}, {0, 2, 0}, {0, 0, 2}, RegionPair{1, 0});
  const TetMesh mesh = test::kuhn_grid(2);
  const auto wall_first = static_cast<int32_t>(input.triangles.size() - 2);
  EXPECT_TRUE(measure_fidelity(input, mesh, kParams).far_input_triangles.empty());  // by default none
  FidelityParams far = kParams;
  far.far_input_distance = 0.4;
  const Fidelity both = measure_fidelity(input, mesh, far);
  EXPECT_EQ(both.far_input_triangles, (std::vector<int32_t>{wall_first, wall_first + 1}));
  // Input -> mesh alone: the same figures and list, mesh -> input not measured.
  far.measure_mesh_to_input = false;
  const Fidelity one_way = measure_fidelity(input, mesh, far);
  EXPECT_EQ(one_way.far_input_triangles, both.far_input_triangles);
  EXPECT_EQ(one_way.input_to_mesh.max, both.input_to_mesh.max);
  EXPECT_EQ(one_way.input_to_mesh.mean, both.input_to_mesh.mean);
  EXPECT_EQ(one_way.input_to_mesh.samples, both.input_to_mesh.samples);
  EXPECT_EQ(one_way.mesh_to_input.samples, 0);
  EXPECT_EQ(one_way.mesh_to_input.max, 0.0);
  EXPECT_GT(both.mesh_to_input.samples, 0);
  // Mesh -> input alone: its figures as with both, input -> mesh not measured, none listed.
  far.measure_mesh_to_input = true;
  far.measure_input_to_mesh = false;
  const Fidelity other_way = measure_fidelity(input, mesh, far);
  EXPECT_EQ(other_way.mesh_to_input.max, both.mesh_to_input.max);
  EXPECT_EQ(other_way.mesh_to_input.mean, both.mesh_to_input.mean);
  EXPECT_EQ(other_way.mesh_to_input.samples, both.mesh_to_input.samples);
  EXPECT_EQ(other_way.input_to_mesh.samples, 0);
  EXPECT_EQ(other_way.input_to_mesh.max, 0.0);
  EXPECT_TRUE(other_way.far_input_triangles.empty());
  far.measure_input_to_mesh = true;
  far.far_input_distance = 0.51;  // the wall's farthest points lie at 0.5
  EXPECT_TRUE(measure_fidelity(input, mesh, far).far_input_triangles.empty());
  far.far_input_distance = 0.2;
  far.filtered_input.assign(input.triangles.size(), 0);
  far.filtered_input[static_cast<std::size_t>(wall_first)] = 1;
  far.input_sample_counts = [](std::size_t, const Vec3& p) { return p.z < 0.1; };
  EXPECT_EQ(measure_fidelity(input, mesh, far).far_input_triangles, (std::vector<int32_t>{wall_first + 1}));
}

TEST(RegionQuality, PerRegionFiguresAreThoseOfItsTets) {
  TetMesh mesh = test::kuhn_grid(4, 0.15, 7);
  const QualitySummary summary = summarize_quality(mesh);
  struct Expected {
    int64_t tets = 0;
    double volume = 0.0;
    double min_dihedral = 180.0;
    double max_dihedral = 0.0;
    double min_rr = 2.0;
    double sum_rr = 0.0;
  };
  std::map<int32_t, Expected> expected;
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    const auto& v = mesh.vertices;
    const Tet& tet = mesh.tets[t];
    const TetQuality q = tet_quality(v[tet[0]], v[tet[1]], v[tet[2]], v[tet[3]]);
    Expected& e = expected[mesh.tet_region[t]];
    ++e.tets;
    e.volume += std::abs(q.volume6) / 6.0;
    e.min_dihedral = std::min(e.min_dihedral, q.min_dihedral_deg);
    e.max_dihedral = std::max(e.max_dihedral, q.max_dihedral_deg);
    e.min_rr = std::min(e.min_rr, q.radius_ratio);
    e.sum_rr += q.radius_ratio;
  }
  ASSERT_EQ(summary.regions.size(), 2u);
  int64_t tets = 0;
  double volume = 0.0;
  for (const RegionQuality& r : summary.regions) {
    const Expected& e = expected.at(r.region);
    EXPECT_EQ(r.tets, e.tets);
    EXPECT_NEAR(r.volume, e.volume, 1e-12 * e.volume);
    EXPECT_EQ(r.min_dihedral_deg, e.min_dihedral);
    EXPECT_EQ(r.max_dihedral_deg, e.max_dihedral);
    EXPECT_EQ(r.min_radius_ratio, e.min_rr);
    EXPECT_NEAR(r.mean_radius_ratio, e.sum_rr / static_cast<double>(e.tets), 1e-12);
    tets += r.tets;
    volume += r.volume;
  }
  EXPECT_EQ(tets, summary.n_tets);
  EXPECT_NEAR(volume, summary.total_volume, 1e-12 * summary.total_volume);
  EXPECT_NEAR(volume, 64.0, 1e-9);  // the perturbation moves interior vertices only
  EXPECT_EQ(std::max(summary.regions[0].max_dihedral_deg, summary.regions[1].max_dihedral_deg),
            summary.max_dihedral_deg);
  EXPECT_EQ(std::min(summary.regions[0].min_radius_ratio, summary.regions[1].min_radius_ratio),
            summary.min_radius_ratio);
}

}  // namespace
}  // namespace tetpress
