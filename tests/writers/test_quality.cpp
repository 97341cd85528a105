// Unit tests of the per-tet quality measures and the mesh summary on hand-checked tets:
// regular, Kuhn (45/60/90 degrees), sliver, inverted, zero-volume, and a perturbed grid.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "tetpress/errors.hpp"
#include "tetpress/quality.hpp"
#include "writers/fixtures.hpp"

namespace tetpress {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// Dihedral angles from the inward face normals (a different formula than the library's).
std::array<double, 6> naive_dihedrals(const std::array<Vec3, 4>& p) {
  // Face opposite vertex i, normal pointing towards vertex i.
  std::array<Vec3, 4> n;
  for (int i = 0; i < 4; ++i) {
    const Vec3& a = p[(i + 1) % 4];
    const Vec3& b = p[(i + 2) % 4];
    const Vec3& c = p[(i + 3) % 4];
    Vec3 m = normalized(cross(b - a, c - a));
    if (dot(m, p[i] - a) < 0) m = -m;
    n[i] = m;
  }
  std::array<double, 6> out{};
  int e = 0;
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) {
      out[e++] = 180.0 - std::acos(std::clamp(dot(n[i], n[j]), -1.0, 1.0)) * kDeg;
    }
  }
  return out;
}

TEST(TetQuality, RegularTet) {
  const Vec3 a{1, 1, 1}, b{1, -1, -1}, c{-1, 1, -1}, d{-1, -1, 1};
  const double s = signed_volume6(a, b, c, d) > 0 ? 1 : -1;
  const TetQuality q = s > 0 ? tet_quality(a, b, c, d) : tet_quality(a, c, b, d);
  const double expected = std::acos(1.0 / 3.0) * kDeg;  // 70.5288 degrees
  EXPECT_NEAR(q.min_dihedral_deg, expected, 1e-12);
  EXPECT_NEAR(q.max_dihedral_deg, expected, 1e-12);
  EXPECT_NEAR(expected, 70.528779, 1e-6);
  EXPECT_NEAR(q.radius_ratio, 1.0, 1e-12);
  EXPECT_NEAR(q.volume6, 16.0, 1e-12);  // 6 * (edge 2 sqrt 2)^3 / (6 sqrt 2)
  EXPECT_NEAR(q.longest_edge, 2.0 * std::sqrt(2.0), 1e-12);
  EXPECT_FALSE(q.inverted);
  EXPECT_FALSE(q.zero_volume);
  TetMesh m;
  m.vertices = {a, b, c, d};
  m.tets = {s > 0 ? Tet{0, 1, 2, 3} : Tet{0, 2, 1, 3}};
  m.tet_region = {1};
  const QualitySummary sum = summarize_quality(m);
  EXPECT_EQ(sum.dihedral_histogram[7], 6);  // all six angles in [70, 80)
  EXPECT_EQ(sum.min_dihedral_histogram[7], 1);
}

TEST(TetQuality, KuhnTetsOfTheUnitCube) {
  // Orthoscheme x1 >= x2 >= x3 >= 0, x1 <= 1: inward facet normals (0,0,1), (0,1,-1),
  // (1,-1,0), (-1,0,0) give dihedral angles 45, 45, 60, 90, 90, 90 degrees; inradius
  // 3V/S = 0.5 / (1 + sqrt 2), circumradius sqrt(3)/2 (midpoint of the diagonal).
  const TetMesh cube = test::kuhn_grid(1);
  ASSERT_EQ(cube.tets.size(), 6u);
  const double rr = std::sqrt(3.0) / (1.0 + std::sqrt(2.0));
  for (const Tet& t : cube.tets) {
    const auto& v = cube.vertices;
    const TetQuality q = tet_quality(v[t[0]], v[t[1]], v[t[2]], v[t[3]]);
    EXPECT_NEAR(q.min_dihedral_deg, 45.0, 1e-12);
    EXPECT_NEAR(q.max_dihedral_deg, 90.0, 1e-12);
    EXPECT_NEAR(q.radius_ratio, rr, 1e-12);
    EXPECT_NEAR(q.volume6, 1.0, 1e-15);
    auto angles = naive_dihedrals({v[t[0]], v[t[1]], v[t[2]], v[t[3]]});
    std::sort(angles.begin(), angles.end());
    const std::array<double, 6> expected = {45, 45, 60, 90, 90, 90};
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(angles[i], expected[i], 1e-9);
  }
  const QualitySummary s = summarize_quality(cube);
  EXPECT_EQ(s.n_tets, 6);
  EXPECT_EQ(s.n_vertices, 8);
  EXPECT_NEAR(s.min_dihedral_deg, 45.0, 1e-12);
  EXPECT_NEAR(s.max_dihedral_deg, 90.0, 1e-12);
  EXPECT_NEAR(s.total_volume, 1.0, 1e-15);
  EXPECT_NEAR(s.mean_radius_ratio, rr, 1e-12);
  EXPECT_EQ(s.n_inverted, 0);
  EXPECT_EQ(s.n_zero_volume, 0);
  EXPECT_EQ(s.n_nonpositive, 0);
  // 36 angles: 12 at 45, 6 at 60, 18 at 90 degrees; each may round to either side of its
  // bin edge (60 comes out as 59.99999999999999).
  const auto& h = s.dihedral_histogram;
  EXPECT_EQ(h[3] + h[4], 12);
  EXPECT_EQ(h[5] + h[6], 6);
  EXPECT_EQ(h[8] + h[9], 18);
  EXPECT_EQ(s.min_dihedral_histogram[3] + s.min_dihedral_histogram[4], 6);
  ASSERT_EQ(s.regions.size(), 1u);
  EXPECT_EQ(s.regions[0].region, 1);
  EXPECT_EQ(s.regions[0].tets, 6);
}

TEST(TetQuality, Sliver) {
  const double h = 1e-3;
  Vec3 a{1, 0, 0}, b{-1, 0, 0}, c{0, 1, h}, d{0, -1, h};
  if (signed_volume6(a, b, c, d) < 0) std::swap(c, d);
  const TetQuality q = tet_quality(a, b, c, d);
  // At edge ab the other two vertices are seen at (y,z) = (+-1, h): angle pi - 2 atan(h).
  EXPECT_NEAR(q.max_dihedral_deg, 180.0 - 2.0 * std::atan(h) * kDeg, 1e-9);
  auto angles = naive_dihedrals({a, b, c, d});
  EXPECT_NEAR(q.min_dihedral_deg, *std::min_element(angles.begin(), angles.end()), 1e-6);
  EXPECT_LT(q.min_dihedral_deg, 0.2);
  EXPECT_LT(q.radius_ratio, 0.01);
  EXPECT_GT(q.radius_ratio, 0.0);
  EXPECT_FALSE(q.zero_volume);
  EXPECT_FALSE(q.inverted);
}

TEST(TetQuality, InvertedAndZeroVolume) {
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0}, d{0, 0, 1};
  const TetQuality pos = tet_quality(a, b, c, d);
  const TetQuality neg = tet_quality(a, c, b, d);
  EXPECT_DOUBLE_EQ(pos.volume6, 1.0);
  EXPECT_DOUBLE_EQ(neg.volume6, -1.0);
  EXPECT_TRUE(neg.inverted);
  EXPECT_FALSE(neg.zero_volume);
  EXPECT_NEAR(neg.min_dihedral_deg, pos.min_dihedral_deg, 1e-12);  // orientation-independent
  EXPECT_NEAR(neg.radius_ratio, pos.radius_ratio, 1e-12);
  EXPECT_NEAR(pos.min_dihedral_deg, std::acos(1.0 / std::sqrt(3.0)) * kDeg, 1e-12);  // 54.7356

  const TetQuality flat = tet_quality(a, b, c, Vec3{1, 1, 0});  // coplanar
  EXPECT_TRUE(flat.zero_volume);
  EXPECT_FALSE(flat.inverted);
  EXPECT_DOUBLE_EQ(flat.radius_ratio, 0.0);
  EXPECT_NEAR(flat.min_dihedral_deg, 0.0, 1e-12);
  EXPECT_NEAR(flat.max_dihedral_deg, 180.0, 1e-12);
  // Tiny but not zero relative to the longest edge^3 (1e-12 tolerance, as tetquality).
  EXPECT_FALSE(tet_quality(a, b, c, Vec3{0.3, 0.3, 1e-9}).zero_volume);
  EXPECT_TRUE(tet_quality(a, b, c, Vec3{0.3, 0.3, 1e-13}).zero_volume);

  TetMesh m;
  m.vertices = {a, b, c, d, Vec3{1, 1, 0}};
  m.tets = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 1, 2, 4}};
  m.tet_region = {1, 1, 3};
  const QualitySummary s = summarize_quality(m);
  EXPECT_EQ(s.n_inverted, 1);
  EXPECT_EQ(s.n_zero_volume, 1);
  EXPECT_EQ(s.n_nonpositive, 2);
  EXPECT_NEAR(s.min_dihedral_deg, 0.0, 1e-12);
  EXPECT_NEAR(s.max_dihedral_deg, 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.min_radius_ratio, 0.0);
  ASSERT_EQ(s.regions.size(), 2u);
  EXPECT_EQ(s.regions[1].region, 3);
  EXPECT_NEAR(s.regions[0].volume, 2.0 / 6.0, 1e-15);
}

TEST(TetQuality, SummaryOfAPerturbedGridMatchesPerTetValues) {
  const TetMesh m = test::kuhn_grid(6, 0.12, 7);
  const QualitySummary s = summarize_quality(m);
  const std::vector<double> dmin = min_dihedral_per_tet(m);
  ASSERT_EQ(dmin.size(), m.tets.size());
  double lo = 180, hi = 0, vol = 0;
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    const auto& v = m.vertices;
    const Tet& k = m.tets[t];
    const TetQuality q = tet_quality(v[k[0]], v[k[1]], v[k[2]], v[k[3]]);
    EXPECT_EQ(q.min_dihedral_deg, dmin[t]);
    lo = std::min(lo, q.min_dihedral_deg);
    hi = std::max(hi, q.max_dihedral_deg);
    vol += q.volume6 / 6.0;
  }
  EXPECT_EQ(s.min_dihedral_deg, lo);
  EXPECT_EQ(s.max_dihedral_deg, hi);
  EXPECT_LT(s.min_dihedral_deg, 45.0);  // the perturbation did something
  EXPECT_NEAR(s.total_volume, 216.0, 1e-9);
  EXPECT_NEAR(vol, 216.0, 1e-9);
  EXPECT_EQ(s.n_nonpositive, 0);
  int64_t hist_total = 0;
  for (const int64_t c : s.dihedral_histogram) hist_total += c;
  EXPECT_EQ(hist_total, 6 * s.n_tets);
  ASSERT_EQ(s.regions.size(), 2u);
  EXPECT_EQ(s.regions[0].tets + s.regions[1].tets, s.n_tets);
  EXPECT_NEAR(s.regions[0].volume + s.regions[1].volume, 216.0, 1e-9);
}

TEST(TetQuality, RejectsInconsistentMeshes) {
  TetMesh m = test::kuhn_grid(1);
  m.tets[2][1] = 8;
  EXPECT_THROW(summarize_quality(m), InvalidInput);
  m = test::kuhn_grid(1);
  m.tet_region.pop_back();
  EXPECT_THROW(summarize_quality(m), InvalidInput);
}

}  // namespace
}  // namespace tetpress
