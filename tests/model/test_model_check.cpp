// check_model on tiny hand-built models: closedness, orientation fixes, pinched vertices,
// zero-area triangles, region-pair errors, volumes.
#include <gtest/gtest.h>

#include <cmath>

#include "tetpress/errors.hpp"
#include "tetpress/model_check.hpp"

namespace tetpress {
namespace {

// Adds an axis-aligned box [lo, hi] with outward normals, region pair {from, to}.
void add_box(BoundaryModel& model, Vec3 lo, Vec3 hi, RegionPair pair, bool inward = false) {
  const auto base = static_cast<int32_t>(model.vertices.size());
  for (int i = 0; i < 8; ++i)
    model.vertices.push_back({(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z});
  // Quads with outward normals (right-hand rule), as corner bit patterns.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  const auto patch = static_cast<int32_t>(model.patches.size());
  model.patches.push_back({"box", pair});
  for (const auto& q : quads) {
    for (const Triangle tri : {Triangle{q[0], q[1], q[2]}, Triangle{q[0], q[2], q[3]}}) {
      Triangle t{base + tri[0], base + tri[1], base + tri[2]};
      if (inward) std::swap(t[1], t[2]);
      model.triangles.push_back(t);
      model.triangle_regions.push_back(pair);
      model.triangle_patch.push_back(patch);
    }
  }
  model.source = "test-model";
}

const RegionFacts& facts_of(const ModelCheck& check, int32_t id) {
  for (const RegionFacts& r : check.regions)
    if (r.id == id) return r;
  throw std::runtime_error("no region");
}

TEST(ModelCheck, ClosedOutwardBox) {
  BoundaryModel model;
  add_box(model, {0, 0, 0}, {2, 1, 1}, {1, 0});
  const ModelCheck check = check_model(model);
  EXPECT_TRUE(check.closed());
  ASSERT_EQ(check.regions.size(), 2u);
  EXPECT_NEAR(facts_of(check, 1).enclosed_volume, 2.0, 1e-12);
  EXPECT_NEAR(facts_of(check, 0).enclosed_volume, -2.0, 1e-12);
  EXPECT_EQ(facts_of(check, 1).boundary_triangles, 12);
  EXPECT_EQ(check.defects.flipped_surfaces, 0);
  EXPECT_EQ(check.defects.boundary_edges, 0);
  EXPECT_EQ(check.defects.non_manifold_edges, 0);
  ASSERT_EQ(check.pairs.size(), 1u);
  EXPECT_EQ(check.pairs[0].triangles, 12);
}

TEST(ModelCheck, InsideOutBoxIsFlippedWithAWarning) {
  BoundaryModel model;
  add_box(model, {0, 0, 0}, {1, 1, 1}, {1, 0}, /*inward=*/true);
  const ModelCheck check = check_model(model);
  EXPECT_EQ(check.defects.flipped_surfaces, 1);
  EXPECT_NEAR(facts_of(check, 1).enclosed_volume, 1.0, 1e-12);
  ASSERT_FALSE(check.warnings.empty());
  EXPECT_NE(check.warnings.front().find("inside out"), std::string::npos);
}

TEST(ModelCheck, CavityKeepsItsInwardOrientation) {
  BoundaryModel model;
  add_box(model, {0, 0, 0}, {4, 4, 4}, {1, 0});
  add_box(model, {1, 1, 1}, {2, 2, 2}, {1, 0}, /*inward=*/true);  // a hollow: correct as given
  const ModelCheck check = check_model(model);
  EXPECT_EQ(check.defects.flipped_surfaces, 0);
  EXPECT_NEAR(facts_of(check, 1).enclosed_volume, 64.0 - 1.0, 1e-12);
}

TEST(ModelCheck, CavityGivenOutwardIsFlipped) {
  BoundaryModel model;
  add_box(model, {0, 0, 0}, {4, 4, 4}, {1, 0});
  add_box(model, {1, 1, 1}, {2, 2, 2}, {1, 0});
  const ModelCheck check = check_model(model);
  EXPECT_EQ(check.defects.flipped_surfaces, 1);
  EXPECT_NEAR(facts_of(check, 1).enclosed_volume, 63.0, 1e-12);
}

TEST(ModelCheck, SurfacesCrossingAnotherAreNoCavity) {
  // A self-intersecting model: the second box starts inside the first and leaves it; its
  // first corner is inside, but it is no hollow of the first (the solid is their union).
  BoundaryModel model;
  add_box(model, {0, 0, 0}, {4, 4, 4}, {1, 0});
  add_box(model, {3, 1, 1}, {5, 2, 2}, {1, 0});
  const ModelCheck check = check_model(model);
  EXPECT_EQ(check.defects.flipped_surfaces, 0);
  EXPECT_NEAR(facts_of(check, 1).enclosed_volume, 64.0 + 2.0, 1e-12);
}

TEST(ModelCheck, VolumesFarFromTheOriginAreExact) {
  // Volumes summed from the origin lose all digits 1e6 away (terms of 1e18): the box would
  // look inside out (and be flipped) or of a wrong volume.
  for (const double offset : {1e5, 1e6, 1e8}) {
    BoundaryModel model;
    add_box(model, {offset, offset, offset}, {offset + 2, offset + 1, offset + 1}, {1, 0});
    add_box(model, {offset + 0.5, offset + 0.25, offset + 0.25}, {offset + 1, offset + 0.75, offset + 0.75},
            {1, 0},
            /*inward=*/true);
    const ModelCheck check = check_model(model);
    EXPECT_EQ(check.defects.flipped_surfaces, 0) << offset;
    EXPECT_NEAR(facts_of(check, 1).enclosed_volume, 2.0 - 0.125, 1e-6) << offset;
  }
}

TEST(ModelCheck, OpenBoxIsRefusedNamingTheRegionAndTheOpenEdges) {
  BoundaryModel model;
  add_box(model, {0, 0, 0}, {1, 1, 1}, {1, 0});
  model.region_names = {{0, "exterior"}, {1, "part"}};
  model.triangles.pop_back();
  model.triangle_regions.pop_back();
  model.triangle_patch.pop_back();
  try {
    check_model(model);
    FAIL() << "an open box was accepted";
  } catch (const InvalidInput& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("region 1 (part)"), std::string::npos) << message;
    EXPECT_NE(message.find("3 open edge"), std::string::npos) << message;
    EXPECT_NE(message.find("test-model"), std::string::npos) << message;
  }
  ModelCheckOptions allow;
  allow.allow_open = true;
  const ModelCheck check = check_model(model, allow);
  EXPECT_FALSE(check.closed());
  EXPECT_EQ(facts_of(check, 1).open_edges, 3);
  EXPECT_EQ(check.defects.boundary_edges, 3);
}

TEST(ModelCheck, TwoRegionsSharingAFace) {
  // Box [0,1] region 1, box [1,2] region 2; the shared face x = 1 is kept once, as {1, 2}.
  BoundaryModel model;
  add_box(model, {0, 0, 0}, {1, 1, 1}, {1, 0});
  add_box(model, {1, 0, 0}, {2, 1, 1}, {2, 0});
  // Weld the shared corners, then turn the two coincident faces into one interface.
  std::vector<Triangle> triangles;
  std::vector<RegionPair> pairs;
  for (std::size_t t = 0; t < model.triangles.size(); ++t) {
    Triangle tri = model.triangles[t];
    for (int32_t& v : tri) {
      for (int32_t w = 0; w < v; ++w)
        if (model.vertices[static_cast<std::size_t>(w)] == model.vertices[static_cast<std::size_t>(v)]) {
          v = w;
          break;
        }
    }
    bool on_shared_face = true;
    for (const int32_t v : tri) on_shared_face = on_shared_face && model.vertices[static_cast<std::size_t>(v)].x == 1.0;
    if (on_shared_face && model.triangle_regions[t].from == 2) continue;  // drop box 2's copy
    triangles.push_back(tri);
    pairs.push_back(on_shared_face ? RegionPair{1, 2} : model.triangle_regions[t]);
  }
  model.triangles = triangles;
  model.triangle_regions = pairs;
  model.triangle_patch.assign(triangles.size(), 0);
  const ModelCheck check = check_model(model);
  EXPECT_TRUE(check.closed());
  EXPECT_NEAR(facts_of(check, 1).enclosed_volume, 1.0, 1e-12);
  EXPECT_NEAR(facts_of(check, 2).enclosed_volume, 1.0, 1e-12);
  EXPECT_NEAR(facts_of(check, 0).enclosed_volume, -2.0, 1e-12);
  EXPECT_EQ(check.defects.unreferenced_vertices, 4);  // box 2's copies of the shared corners

  // Swapping the interface's pair makes both regions' boundaries run the same way twice.
  for (RegionPair& pair : model.triangle_regions)
    if (pair.from == 1 && pair.to == 2) pair = {2, 1};
  EXPECT_THROW(check_model(model), InvalidInput);
}

TEST(ModelCheck, PinchedVertexIsCounted) {
  // Two boxes touching at one corner (1,1,1): one region, closed, one pinched vertex.
  BoundaryModel model;
  add_box(model, {0, 0, 0}, {1, 1, 1}, {1, 0});
  add_box(model, {1, 1, 1}, {2, 2, 2}, {1, 0});
  for (Triangle& tri : model.triangles)
    for (int32_t& v : tri)
      if (v == 8) v = 7;  // weld the touching corners
  const ModelCheck check = check_model(model);
  EXPECT_TRUE(check.closed());
  EXPECT_EQ(check.defects.pinched_vertices, 1);
  EXPECT_EQ(facts_of(check, 1).pinched_vertices, 1);
}

TEST(ModelCheck, ZeroAreaTrianglesAreDroppedWithAWarning) {
  BoundaryModel model;
  add_box(model, {0, 0, 0}, {1, 1, 1}, {1, 0});
  model.vertices.push_back({0.5, 0.0, 0.0});
  model.triangles.push_back({0, 1, 8});  // collinear: (0,0,0), (1,0,0), (0.5,0,0)
  model.triangle_regions.push_back({1, 0});
  model.triangle_patch.push_back(0);
  model.triangles.push_back({2, 2, 3});  // repeated index
  model.triangle_regions.push_back({1, 0});
  model.triangle_patch.push_back(0);
  const ModelCheck check = check_model(model);
  EXPECT_EQ(check.defects.zero_area_triangles_dropped, 2);
  EXPECT_EQ(model.triangles.size(), 12u);
  EXPECT_EQ(model.triangle_patch.size(), 12u);
  EXPECT_TRUE(check.closed());
}

TEST(ModelCheck, OnlyZeroAreaTrianglesIsRefused) {
  BoundaryModel model;
  model.source = "flat";
  model.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  model.triangles = {{0, 1, 2}};
  model.triangle_regions = {{1, 0}};
  EXPECT_THROW(check_model(model), InvalidInput);
}

TEST(ModelCheck, NonFiniteCoordinateIsRefused) {
  BoundaryModel model;
  add_box(model, {0, 0, 0}, {1, 1, 1}, {1, 0});
  model.vertices[3].y = std::nan("");
  EXPECT_THROW(check_model(model), InvalidInput);
  model.vertices[3].y = INFINITY;
  EXPECT_THROW(check_model(model), InvalidInput);
}

TEST(ModelCheck, BadRegionPairsAndIndicesAreRefused) {
  BoundaryModel model;
  add_box(model, {0, 0, 0}, {1, 1, 1}, {1, 0});
  BoundaryModel same = model;
  same.triangle_regions[4] = {1, 1};
  EXPECT_THROW(check_model(same), InvalidInput);
  BoundaryModel negative = model;
  negative.triangle_regions[4] = {-1, 0};
  EXPECT_THROW(check_model(negative), InvalidInput);
  BoundaryModel out_of_range = model;
  out_of_range.triangles[2][1] = 8;
  EXPECT_THROW(check_model(out_of_range), InvalidInput);
  BoundaryModel empty;
  EXPECT_THROW(check_model(empty), InvalidInput);
}

TEST(ModelCheck, WrongVolumeSignIsRefused) {
  // A box whose pair says region 0 is inside: balanced, closed, but the exterior is finite.
  BoundaryModel model;
  add_box(model, {0, 0, 0}, {1, 1, 1}, {0, 1});
  ModelCheckOptions keep;
  keep.fix_orientation = false;
  EXPECT_THROW(check_model(model, keep), InvalidInput);
}

}  // namespace
}  // namespace tetpress
