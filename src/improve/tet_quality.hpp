// The quality of a tet for the improvement stage, q = min(theta_min, w (180 - theta_max),
// rho * radius ratio) in degrees, and the gradient of its limiting term with respect to a corner.
#pragma once

#include <array>
#include <limits>

#include "tetpress/geometry.hpp"

namespace tetpress::improve_detail {

constexpr double kInvalidQuality = -std::numeric_limits<double>::infinity();

// The six edges (i, j) of a tet with their two other corners (k, l).
constexpr std::array<std::array<int, 4>, 6> kEdgeWings{
    {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2}, {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}}};

// The weights of q's terms: w of the largest angle (0: left out) and rho of the radius ratio
// 3 r_in / r_circ (0: left out). Dihedral angles alone accept needles (four nearly collinear
// corners can have any dihedral angles); the radius ratio term rejects them.
struct QualityWeights {
  double max_angle = 0.5;
  double radius_ratio = 250.0;  // degrees per unit of radius ratio: 0.1 counts as 25 degrees
};

// q of tet (a, b, c, d), or kInvalidQuality when 6V <= 1e-12 * longest edge^3 (which includes
// every inverted tet).
double tet_quality(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, const QualityWeights& w);
inline double tet_quality(const std::array<Vec3, 4>& p, const QualityWeights& w) {
  return tet_quality(p[0], p[1], p[2], p[3], w);
}
// tet_quality of two tets at once (two lanes of one vector register): the same bits.
std::array<double, 2> tet_quality_pair(const std::array<Vec3, 4>& p, const std::array<Vec3, 4>& q, const QualityWeights& w);
// tet_quality of four tets at once: four lanes of one AVX2 register where the processor has
// them (x86-64 builds), else two pairs (also with two_lanes, for the tests). The same bits.
std::array<double, 4> tet_quality_quad(const std::array<std::array<Vec3, 4>, 4>& tets,
                                       const QualityWeights& w, bool two_lanes = false);

// q with the smallest and largest dihedral angles (degrees, to about 1e-6 degrees: as
// ../shared/tools/tetquality's to its printed digits); an invalid tet gets them from the exact
// atan2 formula and q = kInvalidQuality.
struct TetMeasures {
  double quality = kInvalidQuality;
  double min_dihedral_deg = 0.0;
  double max_dihedral_deg = 0.0;
};
TetMeasures measure_tet(const std::array<Vec3, 4>& p, const QualityWeights& w);

struct QualityGradient {
  double quality = kInvalidQuality;
  Vec3 gradient;  // d q / d p[corner], degrees per model length (zero for an invalid tet)
};

// q of tet p and the gradient, with respect to p[corner], of the term that limits q
// (analytic for the angles, central differences for the radius ratio).
QualityGradient tet_quality_gradient(const std::array<Vec3, 4>& p, int corner, const QualityWeights& w);
// tet_quality_gradient of four tets (each with its corner) at once, lanes as tet_quality_quad:
// the same bits.
std::array<QualityGradient, 4> tet_quality_gradient_quad(const std::array<std::array<Vec3, 4>, 4>& tets,
                                                         const std::array<int, 4>& corners,
                                                         const QualityWeights& w, bool two_lanes = false);

}  // namespace tetpress::improve_detail
