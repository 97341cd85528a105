// Tests of improve_mesh: jittered Kuhn boxes (better, never inverted, hull and interfaces
// kept, volume kept), the same bytes for any thread count, bad input, and a compressed model.
#include <limits>

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include "improve_support.hpp"
#include "tetpress/distance.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/improve.hpp"
#include "tetpress/io.hpp"
#include "tetpress/model_check.hpp"
#include "tetpress/pipeline.hpp"
#include "tetpress/quality.hpp"

namespace tetpress {
namespace {

using improve_test::at;
using improve_test::expect_valid;
using improve_test::hull_faces;
using improve_test::interface_faces;
using improve_test::kuhn_box;
using improve_test::total_volume;

// Roles for a box: vertices on its sides fixed, the rest free.
ImproveConstraints box_constraints(const TetMesh& mesh) {
  Box3 box;
  for (const Vec3& p : mesh.vertices) box.extend(p);
  ImproveConstraints c;
  c.role.assign(mesh.vertices.size(), VertexRole::free);
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Vec3& p = mesh.vertices[v];
    for (int axis = 0; axis < 3; ++axis)
      if (p[axis] == box.min[axis] || p[axis] == box.max[axis]) c.role[v] = VertexRole::fixed;
  }
  return c;
}

TEST(Improve, JitteredBoxGetsBetter) {
  TetMesh mesh = kuhn_box(5, 5, 5, 0.45, 5);
  const QualitySummary before = summarize_quality(mesh);
  const double volume = total_volume(mesh);
  const ImproveResult r = improve_mesh(mesh, box_constraints(mesh));
  const QualitySummary after = summarize_quality(mesh);
  expect_valid(mesh);
  EXPECT_EQ(after.n_inverted + after.n_zero_volume + after.n_nonpositive, 0);
  EXPECT_NEAR(r.stats.min_dihedral_before_deg, before.min_dihedral_deg, 1e-5);  // the stage's acos: 2e-8 rad
  EXPECT_NEAR(r.stats.min_dihedral_after_deg, after.min_dihedral_deg, 1e-5);
  EXPECT_NEAR(r.stats.max_dihedral_after_deg, after.max_dihedral_deg, 1e-5);
  EXPECT_GT(after.min_dihedral_deg, before.min_dihedral_deg + 10.0);
  EXPECT_LT(after.max_dihedral_deg, before.max_dihedral_deg - 10.0);
  EXPECT_GT(r.stats.min_quality_after_deg, r.stats.min_quality_before_deg);
  EXPECT_LT(r.stats.worklist_after, r.stats.worklist_before);
  EXPECT_GT(r.stats.smoothing_moves, 0);
  EXPECT_EQ(r.stats.invalid_after, 0);
  EXPECT_EQ(r.stats.tets_after, static_cast<int64_t>(mesh.tets.size()));
  EXPECT_NEAR(total_volume(mesh), volume, 1e-9 * volume);
  // Hull vertices fixed and the box faces flat: the hull stays the box surface.
  for (const auto& [face, label] : hull_faces(mesh)) {
    bool on_a_side = false;
    for (int axis = 0; axis < 3; ++axis) {
      const double c = mesh.vertices[at(face[0])][axis];
      if ((c == 0.0 || c == 5.0) && mesh.vertices[at(face[1])][axis] == c && mesh.vertices[at(face[2])][axis] == c)
        on_a_side = true;
    }
    EXPECT_TRUE(on_a_side);
  }
}

TEST(Improve, FlipsAndSmoothingEachHelp) {
  const TetMesh start = kuhn_box(4, 4, 4, 0.45, 9);
  ImproveParams flips_only;
  flips_only.smoothing = false;
  ImproveParams smoothing_only;
  smoothing_only.flips = false;
  TetMesh a = start, b = start;
  const ImproveResult ra = improve_mesh(a, box_constraints(a), flips_only);
  const ImproveResult rb = improve_mesh(b, box_constraints(b), smoothing_only);
  int64_t removals = ra.stats.flips_23;
  for (const int64_t n : ra.stats.edge_removals) removals += n;
  EXPECT_GT(removals, 0);
  EXPECT_EQ(ra.stats.smoothing_moves, 0);
  EXPECT_GT(ra.stats.min_quality_after_deg, ra.stats.min_quality_before_deg);
  expect_valid(a);
  EXPECT_EQ(rb.stats.tets_after, rb.stats.tets_before);
  EXPECT_GT(rb.stats.min_quality_after_deg, rb.stats.min_quality_before_deg);
  expect_valid(b);
}

// kuhn_box(4, 3, 3, 0.45, 13) with the tets of centroid x < 2 labelled 1, the others 2.
TetMesh two_region_box() {
  TetMesh mesh = kuhn_box(4, 3, 3, 0.45, 13);
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    Vec3 c;
    for (const int32_t v : mesh.tets[t]) c += mesh.vertices[at(v)];
    mesh.tet_region[t] = c.x / 4.0 < 2.0 ? 1 : 2;
  }
  return mesh;
}

// Six times the volume of the tets labelled `label`.
double label_volume6(const TetMesh& mesh, int32_t label) {
  double volume = 0.0;
  for (std::size_t t = 0; t < mesh.tets.size(); ++t)
    if (mesh.tet_region[t] == label)
      volume += signed_volume6(mesh.vertices[at(mesh.tets[t][0])], mesh.vertices[at(mesh.tets[t][1])],
                               mesh.vertices[at(mesh.tets[t][2])], mesh.vertices[at(mesh.tets[t][3])]);
  return volume;
}

TEST(Improve, InterfacesAndLabelsAreKept) {
  TetMesh mesh = two_region_box();
  const auto interfaces = interface_faces(mesh);
  ASSERT_FALSE(interfaces.empty());
  ImproveConstraints c = box_constraints(mesh);
  for (const auto& [face, pair] : interfaces)
    for (const int32_t v : face) c.role[at(v)] = VertexRole::fixed;  // interface vertices stay
  const double volume1 = label_volume6(mesh, 1);
  const ImproveResult r = improve_mesh(mesh, c);
  EXPECT_GT(r.stats.min_quality_after_deg, r.stats.min_quality_before_deg);
  expect_valid(mesh);
  EXPECT_EQ(interface_faces(mesh), interfaces);
  const double after1 = label_volume6(mesh, 1);
  EXPECT_NEAR(after1, volume1, 1e-9 * volume1);
}

// The late placement rounds place a pending vertex only where that takes the labels whose
// volume is off towards their volumes: interface vertices of two_region_box pending for the
// plane x = 2.8 (placing them grows label 1 and shrinks label 2) are placed there when label 1
// should be larger, and not when it should be smaller (where they would take it farther off).
TEST(Improve, LatePlacementGoesTowardsTheVolumes) {
  const TetMesh start = two_region_box();
  ImproveConstraints c = box_constraints(start);
  c.pending.assign(start.vertices.size(), 0);
  for (const auto& [face, pair] : interface_faces(start))
    for (const int32_t v : face)
      if (c.role[at(v)] != VertexRole::fixed) {
        c.role[at(v)] = VertexRole::surface;
        c.pending[at(v)] = 1;
      }
  ASSERT_GE(std::count(c.pending.begin(), c.pending.end(), uint8_t{1}), 4);
  c.target = [](int32_t, const Vec3& p) { return ConstraintPoint{Vec3{2.6, p.y, p.z}, Vec3{1.0, 0.0, 0.0}}; };
  ImproveParams params;
  params.pending_floor_deg = 90.0;  // the rounds place nothing that lowers a star
  params.last_pending_floor_deg = 1.0;
  params.volume_tolerance = 0.01;
  params.contraction = false;  // every vertex stays in the mesh (expect_valid)
  const double volume1 = label_volume6(start, 1) / 6.0;
  auto run = [&](double wanted1, bool late) {
    TetMesh mesh = start;
    ImproveConstraints given = c;
    given.label_volume = {0.0, wanted1, 0.0};  // label 2: unknown
    ImproveParams p = params;
    if (!late) p.last_pending_floor_deg = p.pending_floor_deg;
    const ImproveResult r = improve_mesh(mesh, given, p);
    expect_valid(mesh);
    return std::pair{r.stats.pending_placed, label_volume6(mesh, 1) / 6.0};
  };
  const auto [none_placed, none_volume] = run(volume1, false);
  const auto [grow_placed, grow_volume] = run(1.1 * volume1, true);
  const auto [shrink_placed, shrink_volume] = run(0.9 * volume1, true);
  EXPECT_GT(grow_placed, none_placed);
  EXPECT_GT(grow_volume, none_volume);
  EXPECT_EQ(shrink_placed, none_placed);
  EXPECT_DOUBLE_EQ(shrink_volume, none_volume);
}

// Free vertices on the hull or on an interface (roles given as free) are kept in place.
TEST(Improve, FreeVerticesOnSurfacesStay) {
  TetMesh mesh = two_region_box();
  const std::vector<Vec3> start = mesh.vertices;
  std::vector<uint8_t> on_surface(mesh.vertices.size(), 0);
  for (const auto& [face, pair] : interface_faces(mesh))
    for (const int32_t v : face) on_surface[at(v)] = 1;
  for (const auto& [face, label] : hull_faces(mesh))
    for (const int32_t v : face) on_surface[at(v)] = 1;
  const ImproveResult r = improve_mesh(mesh, {});
  EXPECT_GT(r.stats.smoothing_moves, 0);
  EXPECT_EQ(r.stats.free_vertices_fixed, std::count(on_surface.begin(), on_surface.end(), uint8_t{1}));
  expect_valid(mesh);
  for (std::size_t v = 0; v < start.size(); ++v)
    if (on_surface[v] != 0) {
      EXPECT_EQ(mesh.vertices[v], start[v]) << "vertex " << v;
    }
}

// A needle of label 2 in a ring of label 1 around a long edge, all corners constrained (here
// fixed): no flip crosses the interface, so the needle takes its neighbours' label and the
// 4-4 flip removes the edge.
TEST(Improve, ThinTetWithConstrainedCornersIsRelabelledAndFlipped) {
  TetMesh mesh = improve_test::edge_star(improve_test::regular_ring(4, 0.5), 1.5);
  mesh.tet_region = {1, 1, 2, 1};
  const double volume = total_volume(mesh);
  ImproveConstraints c;
  c.role.assign(mesh.vertices.size(), VertexRole::fixed);
  ImproveParams params;
  params.insertion = false;
  TetMesh plain = mesh;
  params.target_quality_deg = 60.0;
  params.insertion_below_deg = 0.0;  // relabelling is tried only below this
  const ImproveResult without = improve_mesh(plain, c, params);
  EXPECT_EQ(without.stats.relabelled, 0);
  EXPECT_EQ(plain.tets, mesh.tets);
  params.insertion_below_deg = 60.0;
  const ImproveResult r = improve_mesh(mesh, c, params);
  EXPECT_EQ(r.stats.relabelled, 1);
  EXPECT_EQ(r.stats.edge_removals[4], 1);
  EXPECT_GT(r.stats.min_quality_after_deg, r.stats.min_quality_before_deg);
  expect_valid(mesh);
  EXPECT_NEAR(total_volume(mesh), volume, 1e-12);
  EXPECT_EQ(std::count(mesh.tet_region.begin(), mesh.tet_region.end(), 1), 4);
}

TEST(Improve, SameResultForAnyThreadCount) {
  const TetMesh start = kuhn_box(6, 5, 5, 0.45, 21);
  TetMesh one = start, two = start;
  {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    improve_mesh(one, box_constraints(one));
  }
  {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    improve_mesh(two, box_constraints(two));
  }
  EXPECT_EQ(one.tets, two.tets);
  EXPECT_EQ(one.vertices, two.vertices);
  EXPECT_EQ(one.tet_region, two.tet_region);
}

// The flips worked out ahead (ImproveParams::flip_chunk) change nothing: the plain loop, small
// chunks (many plans redone) and the default give the same mesh and the same counts.
TEST(Improve, FlipsWorkedOutAheadGiveThePlainLoopsMesh) {
  const TetMesh start = kuhn_box(7, 6, 6, 0.45, 33);
  ImproveParams plain;
  plain.flip_chunk = 0;
  TetMesh reference = start;
  const ImproveResult expected = improve_mesh(reference, box_constraints(reference), plain);
  int64_t removals = expected.stats.flips_23;
  for (const int64_t n : expected.stats.edge_removals) removals += n;
  ASSERT_GT(removals, 100);
  ASSERT_GT(expected.stats.edge_splits[0], 0);  // insertions tried and kept, some undone in between
  for (const int chunk : {1, 7, 256}) {
    ImproveParams ahead;
    ahead.flip_chunk = chunk;
    TetMesh mesh = start;
    const ImproveResult r = improve_mesh(mesh, box_constraints(mesh), ahead);
    EXPECT_EQ(mesh.tets, reference.tets) << "chunk " << chunk;
    EXPECT_EQ(mesh.vertices, reference.vertices) << "chunk " << chunk;
    EXPECT_EQ(r.stats.flip_attempts, expected.stats.flip_attempts);
    EXPECT_EQ(r.stats.edge_removals, expected.stats.edge_removals);
    EXPECT_EQ(r.stats.smoothing_moves, expected.stats.smoothing_moves);
  }
}

// The polish (ImproveParams::polish_target_deg) works on the tets below a higher target after
// the rounds at the target, with edits that never lower the worst quality around them: the
// worst tet ends at least as good as without it, and here better on every box; at or below the
// target it changes nothing.
TEST(Improve, PolishRaisesTheWorstTet) {
  for (const uint32_t seed : {5u, 9u, 21u, 33u}) {
    const TetMesh start = kuhn_box(5, 5, 5, 0.45, seed);
    ImproveParams plain;
    plain.target_quality_deg = 25.0;
    plain.contraction_below_deg = 25.0;
    ImproveParams polished = plain;
    polished.polish_target_deg = 40.0;
    ImproveParams below = plain;
    below.polish_target_deg = 20.0;
    TetMesh a = start, b = start, c = start;
    const ImproveResult ra = improve_mesh(a, box_constraints(a), plain);
    const ImproveResult rb = improve_mesh(b, box_constraints(b), polished);
    const ImproveResult rc = improve_mesh(c, box_constraints(c), below);
    const QualitySummary q = summarize_quality(b);  // (contracted vertices are in no tet)
    EXPECT_EQ(q.n_inverted + q.n_zero_volume + q.n_nonpositive, 0);
    EXPECT_EQ(rb.stats.invalid_after, 0);
    // Worst q 25.03 -> 27.43, 25.18 -> 28.33, 25.01 -> 31.16, 25.08 -> 29.73 degrees.
    EXPECT_GT(rb.stats.min_quality_after_deg, ra.stats.min_quality_after_deg + 2.0) << "seed " << seed;
    EXPECT_GT(rb.stats.rounds, ra.stats.rounds);
    EXPECT_EQ(c.vertices, a.vertices);
    EXPECT_EQ(c.tets, a.tets);
  }
}

// The last resort tries contraction worst first and gives up on a round once its tries have
// rarely contracted (ImproveParams::contraction_probe_tries, contraction_min_success). On a
// regular Kuhn box below an unreachable target every try is undone: without the rule each
// round tries every tet; with it a round stops after the probe, and the mesh is as good.
TEST(Improve, ContractionRoundsStopWhereTriesRarelyContract) {
  const TetMesh start = kuhn_box(5, 5, 5, 0.0, 1);  // Kuhn tets: q = 45 degrees
  ImproveParams every;
  every.target_quality_deg = 50.0;
  every.contraction_below_deg = 50.0;
  every.contraction_probe_tries = std::numeric_limits<int64_t>::max();
  ImproveParams probed = every;
  probed.contraction_probe_tries = 16;
  probed.contraction_min_success = 0.5;
  TetMesh a = start, b = start;
  const ImproveResult ra = improve_mesh(a, box_constraints(a), every);
  const ImproveResult rb = improve_mesh(b, box_constraints(b), probed);
  expect_valid(b);
  EXPECT_EQ(ra.stats.edge_contractions, 0);
  EXPECT_EQ(rb.stats.edge_contractions, 0);
  // A round stops at its probe unless all its tries so far contracted (here 16 per round).
  EXPECT_GT(rb.stats.contraction_attempts, 0);
  EXPECT_LE(rb.stats.contraction_attempts, rb.stats.rounds * 16);
  EXPECT_GT(ra.stats.contraction_attempts, 10 * rb.stats.contraction_attempts);
  EXPECT_EQ(b.vertices, a.vertices);
  EXPECT_EQ(summarize_quality(b).min_dihedral_deg, summarize_quality(a).min_dihedral_deg);
}

TEST(Improve, RejectsBadInput) {
  TetMesh mesh = kuhn_box(2, 2, 2, 0.1, 1);
  ImproveConstraints wrong_size;
  wrong_size.role.assign(3, VertexRole::free);
  EXPECT_THROW(improve_mesh(mesh, wrong_size), InvalidInput);
  ImproveConstraints no_target;
  no_target.role.assign(mesh.vertices.size(), VertexRole::surface);
  EXPECT_THROW(improve_mesh(mesh, no_target), InvalidInput);
  ImproveParams bad;
  bad.max_ring = 2;
  EXPECT_THROW(improve_mesh(mesh, {}, bad), InvalidInput);
  ImproveParams bad_polish;
  bad_polish.polish_target_deg = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(improve_mesh(mesh, {}, bad_polish), InvalidInput);
  ImproveParams bad_success;
  bad_success.contraction_min_success = 1.5;
  EXPECT_THROW(improve_mesh(mesh, {}, bad_success), InvalidInput);
  ImproveParams negative_chunk;
  negative_chunk.flip_chunk = -1;
  EXPECT_THROW(improve_mesh(mesh, {}, negative_chunk), InvalidInput);
  TetMesh broken = mesh;
  broken.tets[0][1] = -4;
  EXPECT_THROW(improve_mesh(broken, {}), InvalidInput);
}

TEST(Improve, GoodMeshIsLeftAlone) {
  TetMesh mesh = kuhn_box(3, 3, 3, 0.0, 1);  // Kuhn tets: q = 45 degrees
  const TetMesh copy = mesh;
  const ImproveResult r = improve_mesh(mesh, {});
  EXPECT_EQ(r.stats.worklist_before, 0);
  EXPECT_EQ(r.stats.smoothing_moves, 0);
  EXPECT_EQ(mesh.vertices, copy.vertices);
  EXPECT_EQ(mesh.tets, copy.tets);
}

// A real model compressed at level 12 (spot): the stage lifts the worst tet a long way and keeps
// every surface vertex on the input.
TEST(ImproveModel, CompressedSpot) {
  BoundaryModel model = read_boundary_model({std::string(TETPRESS_DATA_DIR) + "/single/spot.obj"});
  check_model(model);
  MeshOptions options;
  options.max_level = 12;
  options.stop_after = PipelineStage::compress;
  PipelineResult compressed = run_pipeline(model, options);
  options.stop_after = PipelineStage::finish;
  const PipelineResult improved = run_pipeline(model, options);
  ASSERT_TRUE(improved.stats.improved);
  const ImproveStats& s = improved.stats.improve;
  const QualitySummary q = summarize_quality(improved.mesh);
  EXPECT_EQ(q.n_inverted + q.n_zero_volume + q.n_nonpositive, 0);
  EXPECT_NEAR(s.min_dihedral_before_deg, summarize_quality(compressed.mesh).min_dihedral_deg, 1e-5);
  EXPECT_NEAR(s.min_dihedral_after_deg, q.min_dihedral_deg, 1e-5);
  EXPECT_GE(q.min_dihedral_deg, 20.0);   // 13.7 after compression
  EXPECT_LE(q.max_dihedral_deg, 135.0);  // 153.4 after compression
  EXPECT_GT(s.pending_placed, s.pending / 2);
  const BoundaryDistance distance(model);
  double worst = 0.0;
  for (std::size_t v = 0; v < improved.mesh.vertices.size(); ++v)
    if (improved.arrived[v]) worst = std::max(worst, distance.nearest(improved.mesh.vertices[v]).distance);
  EXPECT_LT(worst, 1e-9 * bounding_box(model).diagonal());
}

// One region: the compression stops once 10 steps bring fewer than 0.1% of the marked vertices
// (homer at level 11: 179 steps without the rule, 54 with it), the improvement places the
// vertices left on their way, and the mesh is as good and as close to the input as without.
TEST(ImproveModel, OneRegionCompressionStopsWhenArrivalsStall) {
  BoundaryModel model = read_boundary_model({std::string(TETPRESS_DATA_DIR) + "/single/homer.obj"});
  check_model(model);
  MeshOptions options;
  options.max_level = 11;
  options.one_region_stall_steps = 0;  // as the compression's default: never
  const PipelineResult plain = run_pipeline(model, options);
  options.one_region_stall_steps = 10;
  const PipelineResult stalled = run_pipeline(model, options);
  ASSERT_TRUE(plain.stats.improved && stalled.stats.improved);
  EXPECT_FALSE(plain.stats.compress_stalled);
  EXPECT_TRUE(stalled.stats.compress_stalled);
  EXPECT_LT(2 * stalled.stats.compress_steps, plain.stats.compress_steps);
  EXPECT_GT(stalled.stats.still_moving + stalled.stats.stuck, plain.stats.still_moving + plain.stats.stuck);
  const BoundaryDistance distance(model);
  const double finest = stalled.stats.finest_edge_length;
  for (const PipelineResult* r : {&plain, &stalled}) {
    const QualitySummary q = summarize_quality(r->mesh);
    EXPECT_EQ(q.n_inverted + q.n_zero_volume + q.n_nonpositive, 0);
    EXPECT_GE(q.min_dihedral_deg, 25.0);  // 26.0 and 26.1
    EXPECT_LE(q.max_dihedral_deg, 130.0);  // 128.0 and 126.5
    // Every marked vertex ends within half a finest edge of the input (placed or nearly).
    double worst = 0.0;
    for (std::size_t v = 0; v < r->mesh.vertices.size(); ++v)
      if (r->marked[v]) worst = std::max(worst, distance.nearest(r->mesh.vertices[v]).distance);
    EXPECT_LT(worst, 0.5 * finest);
  }
}

// The same on a real model with several regions (saltdome at level 10), where an undone
// insertion puts tets back in other slots that flips worked out ahead had read: redone.
TEST(ImproveModel, FlipsWorkedOutAheadOnSaltdome) {
  BoundaryModel model = read_boundary_model({std::string(TETPRESS_DATA_DIR) + "/multi/saltdome/saltdome.msh"});
  check_model(model);
  MeshOptions options;
  options.max_level = 10;
  options.improve.flip_chunk = 0;
  const PipelineResult plain = run_pipeline(model, options);
  options.improve.flip_chunk = 256;
  const PipelineResult ahead = run_pipeline(model, options);
  ASSERT_TRUE(plain.stats.improved && ahead.stats.improved);
  EXPECT_GT(plain.stats.improve.flip_attempts, 1000);
  EXPECT_EQ(ahead.mesh.tets, plain.mesh.tets);
  EXPECT_EQ(ahead.mesh.vertices, plain.mesh.vertices);
  EXPECT_EQ(ahead.mesh.tet_region, plain.mesh.tet_region);
}

// The largest relative volume error of a mesh's regions against the model's.
double worst_region_volume_error(const TetMesh& mesh, const ModelCheck& check) {
  double worst = 0.0;
  for (const RegionQuality& region : summarize_quality(mesh).regions)
    for (const RegionFacts& facts : check.regions)
      if (facts.id == region.region && facts.enclosed_volume > 0.0)
        worst = std::max(worst, std::abs(region.volume / facts.enclosed_volume - 1.0));
  return worst;
}

// The last rounds place halted vertices the rounds before could not, never below their floor,
// and only while a region's volume is off by more than the tolerance (several regions:
// boxes_sphere at level 12, where the sphere came out 2.4% short without).
TEST(ImproveModel, LastRoundsPlaceMoreDownToTheirFloor) {
  BoundaryModel model = read_boundary_model({std::string(TETPRESS_DATA_DIR) + "/multi/boxes_sphere/multi.json"});
  const ModelCheck check = check_model(model);
  MeshOptions options;
  options.max_level = 12;
  options.multi_region_last_pending_floor_deg = options.improve.pending_floor_deg;  // none
  const PipelineResult without = run_pipeline(model, options);
  options.multi_region_last_pending_floor_deg = 21.0;
  const PipelineResult late = run_pipeline(model, options);
  ASSERT_TRUE(without.stats.improved && late.stats.improved);
  EXPECT_GT(late.stats.improve.pending_placed, 2 * without.stats.improve.pending_placed);
  EXPECT_GT(late.stats.improve.rounds, without.stats.improve.rounds);
  EXPECT_GE(late.stats.improve.min_quality_after_deg, std::min(21.0, without.stats.improve.min_quality_after_deg) - 1e-9);
  const QualitySummary q = summarize_quality(late.mesh);
  EXPECT_EQ(q.n_inverted + q.n_zero_volume + q.n_nonpositive, 0);
  // The default tolerance (1%) is reached; without the rounds it is not.
  const double without_error = worst_region_volume_error(without.mesh, check);
  const double late_error = worst_region_volume_error(late.mesh, check);
  EXPECT_GT(without_error, options.multi_region_volume_tolerance);
  EXPECT_LE(late_error, options.multi_region_volume_tolerance);
  // A tighter tolerance, out of reach here, runs more of them.
  options.multi_region_volume_tolerance = 0.005;
  const PipelineResult tighter = run_pipeline(model, options);
  EXPECT_GT(worst_region_volume_error(tighter.mesh, check), options.multi_region_volume_tolerance);
  EXPECT_GT(tighter.stats.improve.rounds, late.stats.improve.rounds);
  // Only for regions whose volume is off by more than the tolerance.
  options.multi_region_volume_tolerance = 1.0;
  const PipelineResult tolerant = run_pipeline(model, options);
  EXPECT_EQ(tolerant.stats.improve.rounds, without.stats.improve.rounds);
  EXPECT_EQ(tolerant.stats.improve.pending_placed, without.stats.improve.pending_placed);
}

}  // namespace
}  // namespace tetpress
