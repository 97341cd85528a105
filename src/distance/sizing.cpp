// BoundarySizing: a BVH over the input triangles with the smallest finest edge per node, for
// the grid's "a finer size nearby" test, and the deviation of the input from a plane in a ball.
#include "tetpress/sizing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "distance/bvh.hpp"
#include "distance/model_check.hpp"
#include "tetpress/distance.hpp"
#include "tetpress/errors.hpp"

namespace tetpress {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// q lies in the triangle (a, b, c) of area vector m, q in its plane (up to rounding).
bool inside_triangle(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& m) {
  const double slack = -1e-12 * squared_norm(m);
  return dot(cross(b - a, q - a), m) >= slack && dot(cross(c - b, q - b), m) >= slack &&
         dot(cross(a - c, q - c), m) >= slack;
}

}  // namespace

std::pair<double, double> height_range_in_ball(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& center,
                                               double radius, const Vec3& normal) {
  double lo = kInfinity;
  double hi = -kInfinity;
  const auto take = [&](const Vec3& q) {
    const double h = dot(normal, q - center);
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  };
  const double r2 = radius * radius;
  // The nearest point always lies in the part inside the ball (the precondition).
  take(closest_point_on_triangle(center, a, b, c).closest);
  const Vec3 corners[3] = {a, b, c};
  for (int k = 0; k < 3; ++k) {
    const Vec3& u = corners[k];
    const Vec3& v = corners[(k + 1) % 3];
    if (squared_norm(u - center) <= r2) take(u);
    // Where the edge u + t (v - u) crosses the sphere.
    const Vec3 d = v - u;
    const double qa = dot(d, d);
    if (qa <= 0.0) continue;
    const double qb = 2.0 * dot(d, u - center);
    const double qc = squared_norm(u - center) - r2;
    const double disc = qb * qb - 4.0 * qa * qc;
    if (disc < 0.0) continue;
    const double root = std::sqrt(disc);
    for (const double t : {(-qb - root) / (2.0 * qa), (-qb + root) / (2.0 * qa)}) {
      if (t >= 0.0 && t <= 1.0) take(u + t * d);
    }
  }
  // The extreme points of the disk the ball cuts from the triangle's plane, where in the triangle.
  const Vec3 m = triangle_area_vector(a, b, c);
  const double m_norm = norm(m);
  if (m_norm > 0.0) {
    const Vec3 unit_m = m / m_norm;
    const double offset = dot(unit_m, center - a);
    const double disk_r2 = r2 - offset * offset;
    const Vec3 along = normal - dot(normal, unit_m) * unit_m;  // the height's gradient in the plane
    const double along_norm = norm(along);
    if (disk_r2 > 0.0 && along_norm > 1e-12) {
      const Vec3 foot = center - offset * unit_m;
      const Vec3 step = (std::sqrt(disk_r2) / along_norm) * along;
      for (const Vec3& q : {foot + step, foot - step}) {
        if (inside_triangle(q, a, b, c, m)) take(q);
      }
    }
  }
  return {lo, hi};
}

struct BoundarySizing::Impl {
  SizingParams params;
  std::vector<std::array<Vec3, 3>> corners;
  std::vector<double> finest_edge;
  std::vector<double> required_edge;
  detail::Bvh bvh;
  std::vector<double> node_finest;    // per node: the smallest finest edge below it
  std::vector<double> node_required;  // per node: the smallest required edge below it

  // Children come after their parent (depth-first layout): fill the minima backwards.
  static void fill_minima(const detail::Bvh& bvh, const std::vector<double>& values, std::vector<double>& minima) {
    minima.assign(bvh.nodes.size(), kInfinity);
    for (std::size_t i = bvh.nodes.size(); i-- > 0;) {
      const auto& node = bvh.nodes[i];
      double smallest = kInfinity;
      if (node.first_child < 0) {
        for (int32_t k = node.begin; k < node.end; ++k)
          smallest = std::min(smallest, values[static_cast<std::size_t>(bvh.order[k])]);
      } else {
        smallest = std::min(minima[static_cast<std::size_t>(node.first_child)],
                            minima[static_cast<std::size_t>(node.first_child) + 1]);
      }
      minima[i] = smallest;
    }
  }

  // A triangle within `radius` of p whose value is below `edge` (node minima prune the search).
  bool below_within(const Vec3& p, double radius, double edge, const std::vector<double>& values,
                    const std::vector<double>& minima) const {
    if (bvh.nodes.empty()) return false;
    const double r2 = radius * radius;
    int32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const int32_t index = stack[--top];
      const auto& node = bvh.nodes[static_cast<std::size_t>(index)];
      if (minima[static_cast<std::size_t>(index)] >= edge || node.box.squared_distance(p) > r2) continue;
      if (node.first_child < 0) {
        for (int32_t i = node.begin; i < node.end; ++i) {
          const auto t = static_cast<std::size_t>(bvh.order[i]);
          if (values[t] >= edge) continue;
          const auto& v = corners[t];
          if (closest_point_on_triangle(p, v[0], v[1], v[2]).squared_distance <= r2) return true;
        }
        continue;
      }
      stack[top++] = node.first_child + 1;
      stack[top++] = node.first_child;
    }
    return false;
  }

  // Visits (triangle, whole) for every triangle within `radius` of p; whole: all of it lies
  // in the ball (its node's box does).
  template <typename Visit>
  void for_each_within(const Vec3& p, double radius, const Visit& visit) const {
    if (bvh.nodes.empty()) return;
    const double r2 = radius * radius;
    int32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const auto& node = bvh.nodes[stack[--top]];
      if (node.box.squared_distance(p) > r2) continue;
      if (node.box.farthest_squared_distance(p) <= r2) {
        for (int32_t i = node.begin; i < node.end; ++i) visit(bvh.order[i], true);
        continue;
      }
      if (node.first_child < 0) {
        for (int32_t i = node.begin; i < node.end; ++i) {
          const int32_t t = bvh.order[i];
          const auto& v = corners[t];
          if (closest_point_on_triangle(p, v[0], v[1], v[2]).squared_distance <= r2) visit(t, false);
        }
        continue;
      }
      stack[top++] = node.first_child + 1;
      stack[top++] = node.first_child;
    }
  }

  // The half spread of the heights in the ball, or as soon as it exceeds `limit`, a value above it.
  double deviation(const Vec3& p, double radius, double limit) const {
    struct Near {
      int32_t triangle;
      bool whole;
    };
    std::vector<Near> near;
    near.reserve(64);
    Vec3 normal_sum{};
    double weight_sum = 0.0;
    const double r2 = radius * radius;
    const double disk_area = std::numbers::pi * r2;
    for_each_within(p, radius, [&](int32_t t, bool whole) {
      const auto& v = corners[static_cast<std::size_t>(t)];
      whole = whole || (squared_norm(v[0] - p) <= r2 && squared_norm(v[1] - p) <= r2 && squared_norm(v[2] - p) <= r2);
      near.push_back({t, whole});
      const Vec3 area_vector = triangle_area_vector(v[0], v[1], v[2]);
      const double area = 0.5 * norm(area_vector);
      if (area <= 0.0) return;
      // A large triangle counts for the disk it can show inside the ball at most.
      const double weight = std::min(area, disk_area);
      normal_sum += (weight / area * 0.5) * area_vector;
      weight_sum += weight;
    });
    if (near.empty()) return 0.0;
    const double agreement = norm(normal_sum);
    if (!(agreement > 0.5 * weight_sum)) return kInfinity;  // opposite sides or a fold in the ball
    const Vec3 normal = normal_sum / agreement;
    double lo = kInfinity;
    double hi = -kInfinity;
    for (const Near& n : near) {
      const auto& v = corners[static_cast<std::size_t>(n.triangle)];
      if (n.whole) {  // the corners give the range
        for (const Vec3& q : v) {
          const double h = dot(normal, q - p);
          lo = std::min(lo, h);
          hi = std::max(hi, h);
        }
      } else {
        const auto [a, b] = height_range_in_ball(v[0], v[1], v[2], p, radius, normal);
        lo = std::min(lo, a);
        hi = std::max(hi, b);
      }
      if (0.5 * (hi - lo) > limit) break;
    }
    return 0.5 * (hi - lo);
  }
};

BoundarySizing::BoundarySizing(const BoundaryModel& model, std::vector<double> finest_edge,
                               const SizingParams& params)
    : impl_(std::make_unique<Impl>()) {
  detail::check_model(model);
  const std::string src = model.source.empty() ? std::string("boundary model") : model.source;
  if (finest_edge.size() != model.triangles.size())
    throw InvalidInput(src + ": sizing: " + std::to_string(finest_edge.size()) + " sizes for " +
                       std::to_string(model.triangles.size()) + " triangles");
  for (const double edge : finest_edge) {
    if (!(edge > 0.0) || !std::isfinite(edge)) throw InvalidInput(src + ": sizing: a finest edge is not positive");
  }
  if (!(params.tolerance >= 0.0) || !std::isfinite(params.tolerance) || !(params.deviation_factor > 0.0) ||
      !(params.reach_factor > 0.0))
    throw InvalidInput(src + ": sizing: tolerance >= 0, deviation factor > 0 and reach factor > 0 required");
  Impl& m = *impl_;
  m.params = params;
  m.finest_edge = std::move(finest_edge);
  const std::size_t n = model.triangles.size();
  m.corners.resize(n);
  std::vector<Box3> boxes(n);
  for (std::size_t t = 0; t < n; ++t) {
    for (std::size_t k = 0; k < 3; ++k) {
      m.corners[t][k] = model.vertices[static_cast<std::size_t>(model.triangles[t][k])];
      boxes[t].extend(m.corners[t][k]);
    }
  }
  m.bvh = detail::build_bvh(boxes, 4);
  m.required_edge = params.tolerance > 0.0 ? std::vector<double>(n, kInfinity) : m.finest_edge;
  Impl::fill_minima(m.bvh, m.finest_edge, m.node_finest);
  Impl::fill_minima(m.bvh, m.required_edge, m.node_required);
}

BoundarySizing::~BoundarySizing() = default;
BoundarySizing::BoundarySizing(BoundarySizing&&) noexcept = default;
BoundarySizing& BoundarySizing::operator=(BoundarySizing&&) noexcept = default;

bool BoundarySizing::finer_within(const Vec3& p, double radius, double edge) const {
  return impl_->below_within(p, radius, edge, impl_->finest_edge, impl_->node_finest);
}

bool BoundarySizing::required_within(const Vec3& p, double radius, double edge) const {
  return impl_->below_within(p, radius, edge, impl_->required_edge, impl_->node_required);
}

int64_t BoundarySizing::require(std::span<const Vec3> points, std::span<const double> radii,
                                std::span<const double> edges) {
  Impl& m = *impl_;
  if (radii.size() != points.size() || edges.size() != points.size())
    throw InvalidInput("sizing: require() needs one radius and one edge per point");
  int64_t lowered = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    m.for_each_within(points[i], radii[i], [&](int32_t t, bool) {
      const auto k = static_cast<std::size_t>(t);
      const double wanted = std::max(edges[i], m.finest_edge[k]);
      if (wanted < m.required_edge[k]) {
        m.required_edge[k] = wanted;
        ++lowered;
      }
    });
  }
  Impl::fill_minima(m.bvh, m.required_edge, m.node_required);
  return lowered;
}

double BoundarySizing::deviation_from_plane(const Vec3& p, double radius) const {
  return impl_->deviation(p, radius, kInfinity);
}

bool BoundarySizing::wants_split(const Vec3& centroid, double mean_edge) const {
  const SizingParams& params = impl_->params;
  if (params.tolerance <= 0.0) return true;
  const double limit = params.deviation_factor * params.tolerance;
  return impl_->deviation(centroid, params.reach_factor * mean_edge, limit) > limit;
}

}  // namespace tetpress
