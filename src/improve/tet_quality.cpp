// Tet quality from the outward face normals (cos theta_ij = -n_k . n_l), the radius ratio, and
// the analytic gradient of one dihedral angle (a wing corner turns its face about the edge).
#include "improve/tet_quality.hpp"

#include "core/lanes.hpp"
#include "improve/quality_body.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace tetpress::improve_detail {
namespace {

constexpr double kDegrees = 180.0 / std::numbers::pi;

// acos to 2e-8 radians (Abramowitz & Stegun 4.4.46): sqrt(1 - |x|) times a degree-7
// polynomial, mirrored for x < 0. About three times faster than std::acos; q is only compared
// and optimised, the angles the stage reports come from the exact formula.
double fast_acos(double x) {
  const double a = std::min(std::abs(x), 1.0);
  const double p = ((((((-0.0012624911 * a + 0.0066700901) * a - 0.0170881256) * a + 0.0308918810) * a -
                      0.0501743046) * a + 0.0889789874) * a - 0.2145988016) * a + 1.5707963050;
  const double r = std::sqrt(1.0 - a) * p;
  return x < 0.0 ? std::numbers::pi - r : r;
}

// Outward (unnormalised) normals of the faces opposite each corner of a positive tet (lengths:
// twice the face areas), from the edges b, c, d out of corner 0: N1 = d x c, N2 = b x d,
// N3 = c x b, and N0 = -(N1 + N2 + N3) (the area vectors of a closed surface add up to 0).
struct Shape {
  std::array<Vec3, 4> normal;
  std::array<double, 4> inverse_length{};  // 1 / |N_m|
  double volume6 = 0.0;
  double rr = 0.0;  // radius ratio (when asked for)
};

// Fills `shape` and returns true when 6V > 1e-12 * longest edge^3.
bool analyse(const std::array<Vec3, 4>& p, bool with_radius_ratio, Shape& shape) {
  const Vec3 b = p[1] - p[0], c = p[2] - p[0], d = p[3] - p[0];
  const double bb = squared_norm(b), cc = squared_norm(c), dd = squared_norm(d);
  const double longest2 = std::max({bb, cc, dd, squared_norm(p[2] - p[1]), squared_norm(p[3] - p[1]), squared_norm(p[3] - p[2])});
  const Vec3 n1 = cross(d, c), n2 = cross(b, d), n3 = cross(c, b);
  shape.volume6 = -dot(n3, d);  // det(b, c, d)
  const double longest = std::sqrt(longest2);
  if (!(shape.volume6 > 1e-12 * longest * longest2)) return false;
  shape.normal = {-(n1 + n2 + n3), n1, n2, n3};
  double area_sum = 0.0;
  for (std::size_t m = 0; m < 4; ++m) {
    const double length = norm(shape.normal[m]);
    area_sum += length;
    shape.inverse_length[m] = 1.0 / length;
  }
  if (with_radius_ratio) {
    // r_in = 3V / (sum of areas) = 6V / sum |N_m|; the circumcentre lies at
    // (|b|^2 c x d + |c|^2 d x b + |d|^2 b x c) / (2 6V) = -(|b|^2 N1 + |c|^2 N2 + |d|^2 N3) / (2 6V) from p0.
    const Vec3 offset = bb * n1 + cc * n2 + dd * n3;
    const double inradius = shape.volume6 / area_sum;
    const double circumradius = norm(offset) / (2.0 * shape.volume6);
    shape.rr = 3.0 * inradius / circumradius;
  }
  return true;
}

struct Extremes {
  int min_edge = 0;  // index into kEdgeWings of the smallest angle
  int max_edge = 0;  // of the largest
  double min_deg = 0.0;
  double max_deg = 0.0;
};

Extremes extreme_angles(const Shape& shape) {
  Extremes x;
  double hi = -2.0, lo = 2.0;  // cosines: the smallest angle has the largest cosine
  for (int e = 0; e < 6; ++e) {
    const auto& w = kEdgeWings[static_cast<std::size_t>(e)];
    const auto k = static_cast<std::size_t>(w[2]), l = static_cast<std::size_t>(w[3]);
    const double cosine = -dot(shape.normal[k], shape.normal[l]) * shape.inverse_length[k] * shape.inverse_length[l];
    if (cosine > hi) {
      hi = cosine;
      x.min_edge = e;
    }
    if (cosine < lo) {
      lo = cosine;
      x.max_edge = e;
    }
  }
  x.min_deg = fast_acos(hi) * kDegrees;
  x.max_deg = fast_acos(lo) * kDegrees;
  return x;
}

// d theta_e / d p[corner] in radians per length, for edge e = (i, j) with wings (k, l).
Vec3 angle_gradient(const std::array<Vec3, 4>& p, const std::array<Vec3, 4>& normal, int e, int corner) {
  const auto& [i, j, k, l] = kEdgeWings[static_cast<std::size_t>(e)];
  const Vec3 edge = p[static_cast<std::size_t>(j)] - p[static_cast<std::size_t>(i)];
  const double length2 = squared_norm(edge);
  const double length = std::sqrt(length2);
  // Wing k lies in the face opposite l: moving it along that face's outward normal opens the
  // angle, at 1 / (its distance to the edge line) = |edge| / |N_l| radians per length.
  const Vec3& nl = normal[static_cast<std::size_t>(l)];
  const Vec3& nk = normal[static_cast<std::size_t>(k)];
  const Vec3 gk = (length / squared_norm(nl)) * nl;
  const Vec3 gl = (length / squared_norm(nk)) * nk;
  if (corner == k) return gk;
  if (corner == l) return gl;
  const double sk = dot(p[static_cast<std::size_t>(k)] - p[static_cast<std::size_t>(i)], edge) / length2;
  const double sl = dot(p[static_cast<std::size_t>(l)] - p[static_cast<std::size_t>(i)], edge) / length2;
  if (corner == i) return -(1.0 - sk) * gk - (1.0 - sl) * gl;
  return -sk * gk - sl * gl;  // corner == j
}

struct Terms {
  Extremes angles;
  double rr_term = std::numeric_limits<double>::infinity();  // rho * radius ratio
};

Terms terms_of(const Shape& shape, const QualityWeights& w) {
  Terms t;
  t.angles = extreme_angles(shape);
  if (w.radius_ratio > 0.0) t.rr_term = w.radius_ratio * shape.rr;
  return t;
}

double combine(const Terms& t, const QualityWeights& w) {
  double q = t.angles.min_deg;
  if (w.max_angle > 0.0) q = std::min(q, w.max_angle * (180.0 - t.angles.max_deg));
  return std::min(q, t.rr_term);
}

// Two or four tets at once (quality_body.hpp), lane by lane the operations above in the same
// order (so the same bits).
struct TwoLaneOps {
  static Lanes sqrt(Lanes a) { return lane_sqrt(a); }
  static Lanes abs(Lanes a) { return lane_abs(a); }
};
using TwoLaneKernel = QualityKernel<Lanes, kLanes, TwoLaneOps>;

constexpr bool same_wings() {
  for (std::size_t e = 0; e < 6; ++e)
    if (kQualityWings[e][0] != kEdgeWings[e][2] || kQualityWings[e][1] != kEdgeWings[e][3]) return false;
  return true;
}
static_assert(same_wings());

void flatten(const std::array<Vec3, 4>& p, double (&out)[12]) {
  for (std::size_t c = 0; c < 4; ++c) {
    out[3 * c] = p[c].x;
    out[3 * c + 1] = p[c].y;
    out[3 * c + 2] = p[c].z;
  }
}

std::array<double, 2> quality_lanes(const std::array<Vec3, 4>& p, const std::array<Vec3, 4>& q,
                                    const QualityWeights& w) {
  double tets[2][12];
  flatten(p, tets[0]);
  flatten(q, tets[1]);
  std::array<double, 2> out;
  TwoLaneKernel::run(tets, w.max_angle, w.radius_ratio, std::numbers::pi, kDegrees, kInvalidQuality,
                     out.data());
  return out;
}

}  // namespace

double tet_quality(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, const QualityWeights& w) {
  const std::array<Vec3, 4> p{a, b, c, d};
  Shape shape;
  if (!analyse(p, w.radius_ratio > 0.0, shape)) return kInvalidQuality;
  return combine(terms_of(shape, w), w);
}

std::array<double, 2> tet_quality_pair(const std::array<Vec3, 4>& p, const std::array<Vec3, 4>& q, const QualityWeights& w) {
  return quality_lanes(p, q, w);
}

std::array<double, 4> tet_quality_quad(const std::array<std::array<Vec3, 4>, 4>& tets,
                                       const QualityWeights& w, bool two_lanes) {
  double flat[4][12];
  for (std::size_t t = 0; t < 4; ++t) flatten(tets[t], flat[t]);
  std::array<double, 4> out;
#if defined(TETPRESS_AVX2_KERNELS)
  if (!two_lanes && cpu_has_avx2()) {
    tet_quality_avx2(flat, w.max_angle, w.radius_ratio, std::numbers::pi, kDegrees, kInvalidQuality,
                     out.data());
    return out;
  }
#endif
  (void)two_lanes;
  TwoLaneKernel::run(flat, w.max_angle, w.radius_ratio, std::numbers::pi, kDegrees, kInvalidQuality,
                     out.data());
  TwoLaneKernel::run(flat + 2, w.max_angle, w.radius_ratio, std::numbers::pi, kDegrees, kInvalidQuality,
                     out.data() + 2);
  return out;
}

TetMeasures measure_tet(const std::array<Vec3, 4>& p, const QualityWeights& w) {
  TetMeasures m;
  Shape shape;
  if (analyse(p, w.radius_ratio > 0.0, shape)) {
    const Terms t = terms_of(shape, w);
    m.quality = combine(t, w);
    m.min_dihedral_deg = t.angles.min_deg;
    m.max_dihedral_deg = t.angles.max_deg;
    return m;
  }
  const double v6 = signed_volume6(p[0], p[1], p[2], p[3]);
  m.min_dihedral_deg = 180.0;
  for (const auto& [i, j, a, b] : kEdgeWings) {
    const Vec3 e = p[static_cast<std::size_t>(j)] - p[static_cast<std::size_t>(i)];
    const Vec3 u = cross(e, p[static_cast<std::size_t>(a)] - p[static_cast<std::size_t>(i)]);
    const Vec3 v = cross(e, p[static_cast<std::size_t>(b)] - p[static_cast<std::size_t>(i)]);
    const double angle = std::atan2(norm(e) * std::abs(v6), dot(u, v)) * kDegrees;
    m.min_dihedral_deg = std::min(m.min_dihedral_deg, angle);
    m.max_dihedral_deg = std::max(m.max_dihedral_deg, angle);
  }
  return m;
}

namespace {

// The gradient with respect to p[corner] of the term that limits q, from the tet's terms.
QualityGradient limiting_gradient(const std::array<Vec3, 4>& p, int corner, const QualityWeights& w,
                                  double quality, const Terms& t, const std::array<Vec3, 4>& normal) {
  QualityGradient out;
  out.quality = quality;
  const double max_term = w.max_angle > 0.0 ? w.max_angle * (180.0 - t.angles.max_deg) : std::numeric_limits<double>::infinity();
  if (t.rr_term <= out.quality && t.rr_term < t.angles.min_deg && t.rr_term < max_term) {
    // The radius ratio limits: central differences, steps of 1e-6 of the longest edge.
    double longest2 = 0.0;
    for (const auto& e : kEdgeWings) longest2 = std::max(longest2, squared_norm(p[static_cast<std::size_t>(e[1])] - p[static_cast<std::size_t>(e[0])]));
    const double h = 1e-6 * std::sqrt(longest2);
    for (int axis = 0; axis < 3; ++axis) {
      std::array<Vec3, 4> plus = p, minus = p;
      plus[static_cast<std::size_t>(corner)][axis] += h;
      minus[static_cast<std::size_t>(corner)][axis] -= h;
      Shape sp, sm;
      if (!analyse(plus, true, sp) || !analyse(minus, true, sm)) return out;
      out.gradient[axis] = w.radius_ratio * (sp.rr - sm.rr) / (2.0 * h);
    }
  } else if (max_term < t.angles.min_deg) {
    out.gradient = (-w.max_angle * kDegrees) * angle_gradient(p, normal, t.angles.max_edge, corner);
  } else {
    out.gradient = kDegrees * angle_gradient(p, normal, t.angles.min_edge, corner);
  }
  return out;
}

}  // namespace

QualityGradient tet_quality_gradient(const std::array<Vec3, 4>& p, int corner, const QualityWeights& w) {
  Shape shape;
  if (!analyse(p, w.radius_ratio > 0.0, shape)) return {};
  const Terms t = terms_of(shape, w);
  return limiting_gradient(p, corner, w, combine(t, w), t, shape.normal);
}

std::array<QualityGradient, 4> tet_quality_gradient_quad(const std::array<std::array<Vec3, 4>, 4>& tets,
                                                         const std::array<int, 4>& corners,
                                                         const QualityWeights& w, bool two_lanes) {
  double flat[4][12];
  for (std::size_t t = 0; t < 4; ++t) flatten(tets[t], flat[t]);
  QualityTerms terms[4];
#if defined(TETPRESS_AVX2_KERNELS)
  if (!two_lanes && cpu_has_avx2()) {
    tet_quality_terms_avx2(flat, w.max_angle, w.radius_ratio, std::numbers::pi, kDegrees, kInvalidQuality,
                           terms);
  } else
#endif
  {
    (void)two_lanes;
    TwoLaneKernel::terms(flat, w.max_angle, w.radius_ratio, std::numbers::pi, kDegrees, kInvalidQuality,
                         terms);
    TwoLaneKernel::terms(flat + 2, w.max_angle, w.radius_ratio, std::numbers::pi, kDegrees, kInvalidQuality,
                         terms + 2);
  }
  std::array<QualityGradient, 4> out;
  for (std::size_t i = 0; i < 4; ++i) {
    const QualityTerms& k = terms[i];
    if (k.quality == kInvalidQuality) continue;
    Terms t;
    t.angles = {k.min_edge, k.max_edge, k.min_deg, k.max_deg};
    t.rr_term = k.rr_term;
    std::array<Vec3, 4> normal;
    for (std::size_t m = 0; m < 4; ++m) normal[m] = Vec3{k.normal[m][0], k.normal[m][1], k.normal[m][2]};
    out[i] = limiting_gradient(tets[i], corners[i], w, k.quality, t, normal);
  }
  return out;
}

}  // namespace tetpress::improve_detail
