// Tests of the improvement stage's tet quality: hand-checked values (regular, Kuhn, flat,
// needle), agreement with the writers' dihedral angles, and gradients against differences.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>

#include "improve/tet_quality.hpp"
#include "tetpress/quality.hpp"

namespace tetpress::improve_detail {
namespace {

constexpr QualityWeights kAngles{0.5, 0.0};  // dihedral terms only
constexpr double kAcos = 2e-6;                // degrees: the stage's acos is good to 2e-8 radians
constexpr QualityWeights kDefault{};

std::array<Vec3, 4> regular() {
  return {Vec3{1, -1, -1}, Vec3{1, 1, 1}, Vec3{-1, 1, -1}, Vec3{-1, -1, 1}};  // positive
}

TEST(TetQuality, RegularTetIsLimitedByItsLargestAngle) {
  const double theta = std::acos(1.0 / 3.0) * 180.0 / M_PI;  // 70.53 degrees, all six
  EXPECT_NEAR(tet_quality(regular(), kAngles), 0.5 * (180.0 - theta), kAcos);
  EXPECT_NEAR(tet_quality(regular(), {0.0, 0.0}), theta, kAcos);
  // Radius ratio 1: the term is rho and does not limit.
  EXPECT_NEAR(tet_quality(regular(), {0.0, 250.0}), theta, kAcos);
  EXPECT_NEAR(tet_quality(regular(), {0.0, 50.0}), 50.0, 1e-9);
}

TEST(TetQuality, KuhnTet) {
  // Dihedral angles 45, 60 and 90 degrees: q = min(45, 0.5 (180 - 90)) = 45; radius ratio
  // 3 r_in / r_circ with r_in = 3V / area = 0.5 / (1 + sqrt 2), r_circ = sqrt(3) / 2: 0.717.
  const std::array<Vec3, 4> kuhn{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{1, 1, 0}, Vec3{1, 1, 1}};
  EXPECT_NEAR(tet_quality(kuhn, kAngles), 45.0, kAcos);
  EXPECT_NEAR(tet_quality(kuhn, kDefault), 45.0, kAcos);
  const double rr = 3.0 * (0.5 / (1.0 + std::sqrt(2.0))) / (std::sqrt(3.0) / 2.0);
  EXPECT_NEAR(tet_quality(kuhn, {0.0, 50.0}), 50.0 * rr, 1e-9);
}

TEST(TetQuality, FlatAndInvertedTetsAreInvalid) {
  std::array<Vec3, 4> p = regular();
  p[3] = (p[0] + p[1] + p[2]) / 3.0;  // in the plane of the others
  EXPECT_EQ(tet_quality(p, kDefault), kInvalidQuality);
  std::array<Vec3, 4> inverted = regular();
  std::swap(inverted[0], inverted[1]);
  EXPECT_EQ(tet_quality(inverted, kDefault), kInvalidQuality);
  EXPECT_EQ(tet_quality_gradient(inverted, 0, kDefault).quality, kInvalidQuality);
}

TEST(TetQuality, NeedleHasFineAnglesButIsRejectedByTheRadiusRatio) {
  // A thin prism-like needle: four corners near the z axis, well-spread in cross section.
  const std::array<Vec3, 4> needle{Vec3{0.01, 0, 0}, Vec3{-0.005, 0.0087, 0}, Vec3{-0.005, -0.0087, 0},
                                   Vec3{0, 0, 1}};
  const TetQuality m = tetpress::tet_quality(needle[0], needle[1], needle[2], needle[3]);
  ASSERT_GT(m.min_dihedral_deg, 20.0);  // precondition: the angles alone accept it
  EXPECT_GT(tet_quality(needle, kAngles), 20.0);
  EXPECT_LT(m.radius_ratio, 0.05);
  EXPECT_NEAR(tet_quality(needle, kDefault), 250.0 * m.radius_ratio, 1e-6);
  EXPECT_LT(tet_quality(needle, kDefault), 12.5);
}

TEST(TetQuality, AgreesWithTheWritersAngles) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::array<Vec3, 4> p;
    for (Vec3& x : p) x = {u(rng), u(rng), u(rng)};
    if (signed_volume6(p[0], p[1], p[2], p[3]) < 0.0) std::swap(p[0], p[1]);
    const TetQuality m = tetpress::tet_quality(p[0], p[1], p[2], p[3]);
    if (m.zero_volume) continue;
    const double expected = std::min({m.min_dihedral_deg, 0.5 * (180.0 - m.max_dihedral_deg), 250.0 * m.radius_ratio});
    EXPECT_NEAR(tet_quality(p, kDefault), expected, kAcos);
    ++checked;
  }
  EXPECT_GT(checked, 1900);
}

// Two or four tets at once give the bits of one at a time, for every weighting, the quality and
// (four at once) the gradient of its limiting term: random tets of any shape and scale
// (positive, inverted, nearly flat, needles, a repeated corner), in every lane.
TEST(TetQuality, PairsGiveTheBitsOfSingleTets) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 4);
  const auto random_tet = [&]() {
    std::array<Vec3, 4> p;
    const double scale = std::pow(10.0, 3.0 * u(rng));
    for (Vec3& c : p) c = scale * Vec3{u(rng), u(rng), u(rng)};
    switch (kind(rng)) {
      case 0: p[3] = (1.0 / 3.0) * (p[0] + p[1] + p[2]) + 1e-9 * scale * Vec3{u(rng), u(rng), u(rng)}; break;  // flat
      case 1: for (int k = 1; k < 4; ++k) p[k] = p[0] + 1e-3 * (p[k] - p[0]) + (k * scale) * Vec3{1, 0, 0}; break;  // needle
      case 2: p[2] = p[1]; break;  // a repeated corner
      default: break;
    }
    return p;
  };
  int valid = 0, invalid = 0;
  for (const QualityWeights w : {kDefault, kAngles, QualityWeights{0.0, 0.0}, QualityWeights{0.0, 250.0}}) {
    for (int trial = 0; trial < 4000; ++trial) {
      const std::array<Vec3, 4> a = random_tet(), b = random_tet();
      const std::array<double, 2> pair = tet_quality_pair(a, b, w);
      const double qa = tet_quality(a, w), qb = tet_quality(b, w);
      ASSERT_EQ(std::bit_cast<uint64_t>(pair[0]), std::bit_cast<uint64_t>(qa)) << trial << ": " << pair[0] << " vs " << qa;
      ASSERT_EQ(std::bit_cast<uint64_t>(pair[1]), std::bit_cast<uint64_t>(qb)) << trial << ": " << pair[1] << " vs " << qb;
      (qa == kInvalidQuality ? invalid : valid) += 1;
      // Four at once (AVX2 lanes where the processor has them, and two pairs), a and b among them.
      const std::array<std::array<Vec3, 4>, 4> four{b, random_tet(), a, random_tet()};
      const std::array<int, 4> corners{trial % 4, (trial + 1) % 4, (trial / 4) % 4, 3};
      for (const bool two_lanes : {false, true}) {
        const std::array<double, 4> quad = tet_quality_quad(four, w, two_lanes);
        const std::array<QualityGradient, 4> gradients =
            tet_quality_gradient_quad(four, corners, w, two_lanes);
        for (std::size_t t = 0; t < 4; ++t) {
          ASSERT_EQ(std::bit_cast<uint64_t>(quad[t]), std::bit_cast<uint64_t>(tet_quality(four[t], w)))
              << trial << " tet " << t << (two_lanes ? " (two lanes)" : "");
          const QualityGradient one = tet_quality_gradient(four[t], corners[t], w);
          ASSERT_EQ(std::bit_cast<uint64_t>(gradients[t].quality), std::bit_cast<uint64_t>(one.quality))
              << trial << " tet " << t;
          for (int axis = 0; axis < 3; ++axis)
            ASSERT_EQ(std::bit_cast<uint64_t>(gradients[t].gradient[axis]),
                      std::bit_cast<uint64_t>(one.gradient[axis]))
                << trial << " tet " << t << " axis " << axis << (two_lanes ? " (two lanes)" : "");
        }
      }
    }
  }
  EXPECT_GT(valid, 4000);
  EXPECT_GT(invalid, 4000);  // inverted ones are half of the random ones
}

TEST(TetQuality, GradientMatchesCentralDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::array<Vec3, 4> p;
    for (Vec3& x : p) x = {u(rng), u(rng), u(rng)};
    if (signed_volume6(p[0], p[1], p[2], p[3]) < 0.0) std::swap(p[0], p[1]);
    if (tet_quality(p, kDefault) < 2.0) continue;  // keep away from degenerate ones
    for (const QualityWeights& w : {kAngles, kDefault, QualityWeights{0.0, 0.0}}) {
      for (int corner = 0; corner < 4; ++corner) {
        const QualityGradient g = tet_quality_gradient(p, corner, w);
        ASSERT_NEAR(g.quality, tet_quality(p, w), 1e-9);
        const double h = 1e-6;
        Vec3 numeric;
        for (int axis = 0; axis < 3; ++axis) {
          std::array<Vec3, 4> plus = p, minus = p;
          plus[static_cast<std::size_t>(corner)][axis] += h;
          minus[static_cast<std::size_t>(corner)][axis] -= h;
          numeric[axis] = (tet_quality(plus, w) - tet_quality(minus, w)) / (2.0 * h);
        }
        // Where two terms or two angles tie, q has a kink and the differences mix both sides.
        std::array<Vec3, 4> nudged = p;
        nudged[static_cast<std::size_t>(corner)] += 1e-4 * normalized(g.gradient);
        if (std::abs(tet_quality(nudged, w) - g.quality - 1e-4 * norm(g.gradient)) > 1e-5 * (1.0 + norm(g.gradient))) continue;
        EXPECT_NEAR(norm(numeric - g.gradient), 0.0, 1e-4 * (1.0 + norm(g.gradient)))
            << "corner " << corner << " trial " << trial;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000);
}

}  // namespace
}  // namespace tetpress::improve_detail
