// Tests of WindingSolid: triangle roles (bounding, internal, sheet) on hand-made surfaces,
// targets on a closed sphere, over a hole (the w = 1/2 cap), at a sheet's plate, in a union.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tetpress/errors.hpp"
#include "tetpress/winding_solid.hpp"

namespace tetpress {
namespace {

// A UV sphere (outward), rings x segments quads split in two; triangles whose centroid lies
// within `hole` of `hole_at` are left out.
BoundaryModel sphere(const Vec3& center, double radius, int rings, int segments, const Vec3& hole_at = {},
                     double hole = 0.0, BoundaryModel m = {}) {
  const auto first = static_cast<int32_t>(m.vertices.size());
  m.vertices.push_back(center + Vec3{0, 0, radius});
  for (int i = 1; i < rings; ++i) {
    const double theta = std::numbers::pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2.0 * std::numbers::pi * j / segments;
      m.vertices.push_back(center + radius * Vec3{std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                                  std::cos(theta)});
    }
  }
  m.vertices.push_back(center - Vec3{0, 0, radius});
  const int32_t south = static_cast<int32_t>(m.vertices.size()) - 1;
  const auto ring = [&](int i, int j) { return first + 1 + (i - 1) * segments + (j % segments); };
  std::vector<Triangle> tris;
  for (int j = 0; j < segments; ++j) {
    tris.push_back({first, ring(1, j), ring(1, j + 1)});
    tris.push_back({south, ring(rings - 1, j + 1), ring(rings - 1, j)});
    for (int i = 1; i + 1 < rings; ++i) {
      tris.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      tris.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  }
  for (const Triangle& t : tris) {
    const Vec3 c = (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3.0;
    if (hole > 0.0 && norm(c - hole_at) < hole) continue;
    m.triangles.push_back(t);
    m.triangle_regions.push_back({1, 0});
    m.triangle_patch.push_back(0);
  }
  m.patches = {{"sphere", {1, 0}}};
  m.source = "test sphere";
  return m;
}

// A flat square sheet [0,1]^2 at z = 0, n x n quads.
BoundaryModel square_sheet(int n) {
  BoundaryModel m;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) m.vertices.push_back({static_cast<double>(i) / n, static_cast<double>(j) / n, 0.0});
  const auto at = [&](int i, int j) { return i * (n + 1) + j; };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
      m.triangle_regions.insert(m.triangle_regions.end(), 2, RegionPair{1, 0});
      m.triangle_patch.insert(m.triangle_patch.end(), 2, 0);
    }
  }
  m.patches = {{"sheet", {1, 0}}};
  m.source = "test sheet";
  return m;
}

int count(const std::vector<TriangleRole>& roles, TriangleRole role) {
  return static_cast<int>(std::count(roles.begin(), roles.end(), role));
}

TEST(WindingSolid, ClosedSphereBoundsItsBall) {
  const BoundaryModel m = sphere({}, 1.0, 24, 48);
  for (const double w : mean_side_winding(m)) EXPECT_NEAR(w, 0.5, 1e-3);
  const WindingSolid solid(m, {});
  EXPECT_EQ(count(solid.roles(), TriangleRole::bounding), static_cast<int>(m.triangles.size()));
  EXPECT_EQ(solid.stats().open_edges, 0);
  EXPECT_TRUE(solid.inside({0.1, 0.2, 0.3}));
  EXPECT_FALSE(solid.inside({0.0, 1.2, 0.0}));
  const SolidTarget t = solid.target({0.0, 0.0, 2.0});
  EXPECT_NEAR(t.signed_distance, 1.0, 1e-9);  // the pole is a vertex
  EXPECT_NEAR(t.closest.z, 1.0, 1e-9);
  EXPECT_GT(t.normal.z, 0.99);
  EXPECT_LT(solid.target({0.0, 0.0, 0.5}).signed_distance, -0.49);
}

// A hole of angular radius ~20 degrees at the north pole: a point above it aims for the
// w = 1/2 cap, not for the rim. For a planar rim the cap is the disk it bounds (the rim
// subtends 2 pi from every point of that disk), here about the plane z = cos 20 deg = 0.94.
TEST(WindingSolid, HoleGetsACapNotItsRim) {
  const BoundaryModel m = sphere({}, 1.0, 36, 72, {0.0, 0.0, 1.0}, 0.35);
  WindingSolidParams params;
  params.cap_step = 0.01;
  const WindingSolid solid(m, params);
  EXPECT_EQ(count(solid.roles(), TriangleRole::bounding), static_cast<int>(m.triangles.size()));
  EXPECT_GT(solid.stats().open_edges, 20);
  const Vec3 above{0.0, 0.0, 1.1};
  const SolidTarget cap = solid.target(above);
  EXPECT_TRUE(cap.on_cap);
  EXPECT_GT(cap.closest.z, 0.925);
  EXPECT_LT(cap.closest.z, 0.955);
  EXPECT_NEAR(std::hypot(cap.closest.x, cap.closest.y), 0.0, 0.02);
  EXPECT_NEAR(cap.signed_distance, norm(above - cap.closest), 1e-12);
  EXPECT_GT(cap.normal.z, 0.95);
  EXPECT_TRUE(solid.inside({0.0, 0.0, 0.9}));  // under the cap
  EXPECT_FALSE(solid.inside(above));
  // Without caps the target is the rim, farther away.
  const WindingSolid rims(m, {});
  const SolidTarget rim = rims.target(above);
  EXPECT_FALSE(rim.on_cap);
  EXPECT_GT(rim.signed_distance, cap.signed_distance + 0.05);
  EXPECT_GT(std::hypot(rim.closest.x, rim.closest.y), 0.3);
}

TEST(WindingSolid, FlatSheetBecomesAPlate) {
  const BoundaryModel m = square_sheet(8);
  for (const double w : mean_side_winding(m)) EXPECT_NEAR(w, 0.0, 1e-3);  // O(offset): 1e-4 of the edge
  WindingSolidParams params;
  params.sheet_half_thickness = 0.1;
  const WindingSolid solid(m, params);
  EXPECT_EQ(count(solid.roles(), TriangleRole::sheet), static_cast<int>(m.triangles.size()));
  EXPECT_TRUE(solid.inside({0.5, 0.5, 0.05}));
  EXPECT_TRUE(solid.inside({0.5, 0.5, -0.05}));
  EXPECT_FALSE(solid.inside({0.5, 0.5, 0.15}));
  const SolidTarget above = solid.target({0.3, 0.6, 0.4});
  EXPECT_NEAR(above.signed_distance, 0.3, 1e-12);
  EXPECT_NEAR(above.closest.z, 0.1, 1e-12);
  const SolidTarget below = solid.target({0.3, 0.6, -0.02});
  EXPECT_NEAR(below.signed_distance, -0.08, 1e-12);
  EXPECT_NEAR(below.closest.z, -0.1, 1e-12);
  // Without a thickness a sheet is dropped: nothing is inside.
  const WindingSolid dropped(m, {});
  EXPECT_FALSE(dropped.inside({0.5, 0.5, 0.0}));
  EXPECT_EQ(dropped.target({0.5, 0.5, 0.1}).signed_distance, std::numeric_limits<double>::infinity());
}

// A ball with a fin beside it (a sheet at z = 0, 0.08 from the ball, a plate 0.1 thick each
// way): nearest_point() finds the side only where the fin's plate could be nearer, and its
// answer is target()'s everywhere (inside the ball by the fin, the ball's own point).
TEST(WindingSolid, NearestPointIsTheTargetsPointBesideAPlate) {
  BoundaryModel m = sphere({0.0, 0.0, 0.0}, 1.0, 16, 32);
  const BoundaryModel fin = square_sheet(4);
  const auto first = static_cast<int32_t>(m.vertices.size());
  for (const Vec3& v : fin.vertices) m.vertices.push_back(Vec3{1.08 + v.x, v.y - 0.5, v.z});
  for (const Triangle& t : fin.triangles) {
    m.triangles.push_back({t[0] + first, t[1] + first, t[2] + first});
    m.triangle_regions.push_back({1, 0});
    m.triangle_patch.push_back(0);
  }
  WindingSolidParams params;
  params.sheet_half_thickness = 0.1;
  const WindingSolid solid(m, params);
  EXPECT_EQ(solid.stats().sheet, static_cast<int64_t>(fin.triangles.size()));
  int plate_nearer = 0, side_found = 0;
  for (int i = 0; i <= 20; ++i) {
    for (int j = 0; j <= 10; ++j) {
      for (int k = 0; k <= 10; ++k) {
        const Vec3 p{-1.5 + 0.2 * i, -1.0 + 0.2 * j, -0.5 + 0.1 * k};
        const SolidTarget full = solid.target(p);
        const SolidTarget nearest = solid.nearest_point(p);
        ASSERT_EQ(nearest.closest, full.closest) << p.x << " " << p.y << " " << p.z;
        ASSERT_EQ(nearest.normal, full.normal);
        const bool on_plate = norm(full.closest) > 1.01;  // the fin begins at x = 1.08
        // The signed distance, or the solid's without its sign where the side was not needed.
        if (on_plate) {
          ASSERT_EQ(nearest.signed_distance, full.signed_distance);
        }
        ASSERT_TRUE(nearest.signed_distance == full.signed_distance ||
                    nearest.signed_distance == std::abs(full.signed_distance));
        if (on_plate) ++plate_nearer;
        if (!on_plate && nearest.signed_distance < 0.0) ++side_found;
      }
    }
  }
  // Points by the fin were among them, and points inside the ball whose side was needed.
  EXPECT_GT(plate_nearer, 20);
  EXPECT_GT(side_found, 0);
}

// Two overlapping balls given as two closed spheres: the parts of each inside the other are
// internal, and a point in the lens aims for the union's boundary, not for them.
TEST(WindingSolid, OverlappingSpheresGiveTheirUnion) {
  const BoundaryModel m = sphere({0.5, 0.0, 0.0}, 1.0, 24, 48, {}, 0.0, sphere({-0.5, 0.0, 0.0}, 1.0, 24, 48));
  const WindingSolid solid(m, {});
  const WindingSolidStats s = solid.stats();
  EXPECT_GT(s.internal, 0);
  EXPECT_EQ(s.sheet, 0);
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const Vec3 c = (m.vertices[m.triangles[t][0]] + m.vertices[m.triangles[t][1]] + m.vertices[m.triangles[t][2]]) / 3.0;
    const bool deep_inside_other = norm(c - Vec3{c.x > 0 ? -0.5 : 0.5, 0, 0}) < 0.95;
    const bool well_outside_other = norm(c - Vec3{c.x > 0 ? -0.5 : 0.5, 0, 0}) > 1.05;
    if (deep_inside_other) {
      EXPECT_EQ(solid.roles()[t], TriangleRole::internal) << t;
    }
    if (well_outside_other) {
      EXPECT_EQ(solid.roles()[t], TriangleRole::bounding) << t;
    }
  }
  EXPECT_NEAR(solid.winding_number({0.0, 0.0, 0.0}), 2.0, 1e-3);
  const SolidTarget lens = solid.target({0.0, 0.0, 0.0});
  // The circle where the spheres meet, up to the triangles across it (kept whole: edge ~0.13).
  EXPECT_NEAR(lens.signed_distance, -std::sqrt(0.75), 0.06);
  // The triangles across that circle cross the other sphere's; point by point, a point of one
  // sphere separates inside from outside only outside the other ball.
  int crossing = 0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const Triangle& tri = m.triangles[t];
    const Vec3 c = (m.vertices[tri[0]] + m.vertices[tri[1]] + m.vertices[tri[2]]) / 3.0;
    const double to_other = norm(c - Vec3{c.x > 0 ? -0.5 : 0.5, 0, 0});
    if (solid.crossing()[t] != 0) {
      ++crossing;
      EXPECT_NEAR(to_other, 1.0, 0.15) << t;
    }
    const Vec3 n = normalized(triangle_area_vector(m.vertices[tri[0]], m.vertices[tri[1]], m.vertices[tri[2]]));
    if (to_other < 0.95) {
      EXPECT_FALSE(solid.separates(c, n, 1e-4)) << t;
    }
    if (to_other > 1.05) {
      EXPECT_TRUE(solid.separates(c, n, 1e-4)) << t;
      EXPECT_TRUE(solid.separates(c, -1.0 * n, 1e-4)) << t;  // either way round
    }
  }
  EXPECT_GT(crossing, 48);  // two rings of triangles at least
  EXPECT_LT(crossing, static_cast<int>(m.triangles.size()) / 4);
}

// The hole of HoleGetsACapNotItsRim is one loop about as long as its circle; the ball's volume
// from cell centres is within a few percent of 4/3 pi (the polygon's is 0.5% less).
TEST(WindingSolid, HoleFactsAndVolume) {
  const BoundaryModel holed = sphere({}, 1.0, 36, 72, {0.0, 0.0, 1.0}, 0.35);
  const HoleFacts holes = hole_facts(holed);
  ASSERT_EQ(holes.perimeters.size(), 1u);
  EXPECT_NEAR(holes.perimeters[0], 2.0 * std::numbers::pi * std::sin(20.0 * std::numbers::pi / 180.0), 0.3);
  EXPECT_TRUE(hole_facts(sphere({}, 1.0, 12, 24)).perimeters.empty());
  const WindingSolid ball(sphere({}, 1.0, 24, 48), {});
  Box3 box;
  box.extend(Vec3{-1.1, -1.1, -1.1});
  box.extend(Vec3{1.1, 1.1, 1.1});
  EXPECT_NEAR(winding_volume(ball, box, 64), 4.0 / 3.0 * std::numbers::pi, 0.04 * 4.0 / 3.0 * std::numbers::pi);
  EXPECT_THROW(winding_volume(ball, box, 0), InvalidInput);
}

TEST(WindingSolid, RejectsBadParameters) {
  WindingSolidParams params;
  params.sheet_half_thickness = -1.0;
  EXPECT_THROW(WindingSolid(square_sheet(2), params), InvalidInput);
  BoundaryModel two_sided = square_sheet(2);
  two_sided.triangle_regions[0] = {2, 1};
  EXPECT_THROW(WindingSolid(two_sided, {}), InvalidInput);
}

}  // namespace
}  // namespace tetpress
