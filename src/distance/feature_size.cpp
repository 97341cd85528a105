// Local feature size per model vertex: inner / outer medial radius by the shrinking-ball
// method (Ma, Bae, Choi, Kim 2012), restricted to a cone against faceting artifacts.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "distance/bvh.hpp"
#include "distance/model_check.hpp"
#include "tetpress/distance.hpp"
#include "tetpress/errors.hpp"

namespace tetpress {
namespace {

double corner_angle(const Vec3& a, const Vec3& b, const Vec3& c) {  // angle at a
  const Vec3 u = b - a;
  const Vec3 w = c - a;
  return std::atan2(norm(cross(u, w)), dot(u, w));
}

enum class Sides : uint8_t { inner, outer };

// One vertex's outward pseudo-normal of one region bordering it (unnormalized).
struct SideNormal {
  int32_t region = 0;
  Vec3 normal;
};

class ShrinkingBall {
 public:
  ShrinkingBall(const BoundaryModel& model, const FeatureSizeParams& params) : model_(model) {
    const std::string src = model.source.empty() ? std::string("boundary model") : model.source;
    detail::check_model(model);
    if (params.max_iterations < 1) {
      throw InvalidInput(src + ": feature size max_iterations " +
                         std::to_string(params.max_iterations) + " is below 1");
    }
    if (!(params.min_radius_fraction > 0.0) ||
        !(params.max_radius_fraction >= params.min_radius_fraction) ||
        !std::isfinite(params.max_radius_fraction)) {
      throw InvalidInput(src + ": feature size radius fractions [" +
                         std::to_string(params.min_radius_fraction) + ", " +
                         std::to_string(params.max_radius_fraction) +
                         "] are not 0 < min <= max < inf");
    }
    if (!(params.min_separation_degrees > 0.0 && params.min_separation_degrees <= 180.0)) {
      throw InvalidInput(src + ": feature size min_separation_degrees " +
                         std::to_string(params.min_separation_degrees) + " is not in (0, 180]");
    }
    max_iterations_ = params.max_iterations;
    const double diagonal = bounding_box(model).diagonal();
    r_min_ = params.min_radius_fraction * diagonal;
    r_max_ = params.max_radius_fraction * diagonal;
    tiny2_ = (1e-12 * diagonal) * (1e-12 * diagonal);
    const double half = 0.5 * params.min_separation_degrees * std::numbers::pi / 180.0;
    cone_cos_ = std::sin(half);  // cos of the cone half-angle 90 deg - separation / 2
    cone_sin_ = std::cos(half);

    const std::size_t nt = model.triangles.size();
    corners_.resize(nt);
    std::vector<Box3> boxes(nt);
    for (std::size_t t = 0; t < nt; ++t) {
      for (int k = 0; k < 3; ++k) {
        corners_[t][k] = model.vertices[model.triangles[t][k]];
        boxes[t].extend(corners_[t][k]);
      }
    }
    bvh_ = detail::build_bvh(boxes, 4);
    // Vertex -> incident triangles (CSR), in triangle order.
    vt_offsets_.assign(model.vertices.size() + 1, 0);
    for (const auto& tri : model.triangles) {
      for (const int32_t v : tri) ++vt_offsets_[v + 1];
    }
    for (std::size_t v = 0; v < model.vertices.size(); ++v) vt_offsets_[v + 1] += vt_offsets_[v];
    vt_triangles_.resize(3 * nt);
    std::vector<int32_t> fill(vt_offsets_.begin(), vt_offsets_.end() - 1);
    for (std::size_t t = 0; t < nt; ++t) {
      for (const int32_t v : model.triangles[t]) {
        vt_triangles_[fill[v]++] = static_cast<int32_t>(t);
      }
    }
  }

  std::vector<double> run(Sides sides) const {
    std::vector<double> out(model_.vertices.size(), r_max_);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, out.size(), 64),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        std::vector<SideNormal> normals;
                        for (std::size_t v = range.begin(); v != range.end(); ++v) {
                          out[v] = vertex_radius(static_cast<int32_t>(v), sides, normals);
                        }
                      });
    return out;
  }

 private:
  double vertex_radius(int32_t v, Sides sides, std::vector<SideNormal>& normals) const {
    side_normals(v, normals);
    double best = r_max_;
    for (const SideNormal& s : normals) {
      if ((sides == Sides::inner) == (s.region == 0)) continue;
      const double length = norm(s.normal);
      // A fan whose angle-weighted normals cancel: two sheets folded onto each other.
      const double r = length > 0.0 ? radius(v, model_.vertices[v], s.normal / length) : r_min_;
      best = std::min(best, r);
    }
    return best;
  }

  // Angle-weighted outward pseudo-normal of every region bordering v: triangles with
  // from == r add their normal, those with to == r subtract it.
  void side_normals(int32_t v, std::vector<SideNormal>& out) const {
    out.clear();
    auto add = [&out](int32_t region, const Vec3& n) {
      for (SideNormal& s : out) {
        if (s.region == region) {
          s.normal += n;
          return;
        }
      }
      out.push_back({region, n});
    };
    for (int32_t i = vt_offsets_[v]; i < vt_offsets_[v + 1]; ++i) {
      const int32_t t = vt_triangles_[i];
      const auto& c = corners_[t];
      const auto& tri = model_.triangles[t];
      const int k = tri[0] == v ? 0 : (tri[1] == v ? 1 : 2);
      const Vec3 n = normalized(triangle_area_vector(c[0], c[1], c[2]));
      const Vec3 an = corner_angle(c[k], c[(k + 1) % 3], c[(k + 2) % 3]) * n;
      add(model_.triangle_regions[t].from, an);
      add(model_.triangle_regions[t].to, -an);
    }
  }

  // p may limit the ball at v (unit inward normal -n): inside the cone around -n.
  bool in_cone(const Vec3& v, const Vec3& n, const Vec3& p) const {
    const Vec3 w = v - p;
    const double w2 = squared_norm(w);
    if (w2 <= tiny2_) return false;
    const double wn = dot(w, n);
    return wn > 0.0 && wn * wn >= cone_cos_ * cone_cos_ * w2;
  }

  // The sphere (b, rho) misses the cone (apex v, axis -n): distance to it > rho.
  bool misses_cone(const Vec3& v, const Vec3& n, const Vec3& b, double rho) const {
    const Vec3 d = b - v;
    const double h = -dot(d, n);                              // along the axis
    const double l = std::sqrt(std::max(0.0, squared_norm(d) - h * h));  // off the axis
    return l * cone_cos_ - h * cone_sin_ > rho;
  }

  bool incident(int32_t t, int32_t v) const {
    const auto& tri = model_.triangles[t];
    return tri[0] == v || tri[1] == v || tri[2] == v;
  }

  // Shrink the ball (radius r, tangent at v, centre v - r n) against triangle t: while its
  // closest point p to the centre lies strictly inside the ball and in the cone, replace the
  // ball by the one through v and p tangent at v (smaller, nested). False at the floor.
  bool shrink(double& r, const Vec3& v, const Vec3& n, int32_t t) const {
    const auto& k = corners_[t];
    for (int it = 0; it < max_iterations_; ++it) {
      const Vec3 c = v - r * n;
      const PointTriangleResult q = closest_point_on_triangle(c, k[0], k[1], k[2]);
      const double limit = r * (1.0 - 1e-9);
      if (!(q.squared_distance < limit * limit) || !in_cone(v, n, q.closest)) return true;
      const Vec3 w = v - q.closest;  // in the cone: w.n > 0
      const double next = squared_norm(w) / (2.0 * dot(w, n));
      if (!(next < r)) return true;
      if (next <= r_min_) {
        r = r_min_;
        return false;
      }
      const bool stable = r - next <= 1e-9 * r;
      r = next;
      if (stable) return true;
    }
    return true;
  }

  // Inner radius at vertex vi (position v) with unit outward normal n: the largest ball tangent
  // at v, centred on v - r n, that no surface point in the cone of v lies strictly inside
  // (triangles incident to v excluded). One branch and bound over the BVH with a shrinking
  // ball, children nearer to v first (their points give the smaller balls): the balls are
  // nested, so a node outside the current ball is outside every later one.
  double radius(int32_t vi, const Vec3& v, const Vec3& n) const {
    double r = r_max_;
    if (bvh_.nodes.empty()) return r;
    std::array<int32_t, 128> stack{};
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const detail::Bvh::Node& node = bvh_.nodes[stack[--top]];
      const Vec3 c = v - r * n;
      if (node.box.squared_distance(c) >= r * r) continue;
      if (misses_cone(v, n, node.box.center(), 0.5 * node.box.diagonal())) continue;
      if (node.first_child < 0) {
        for (int32_t i = node.begin; i < node.end; ++i) {
          const int32_t t = bvh_.order[i];
          if (!incident(t, vi) && !shrink(r, v, n, t)) return r;
        }
        continue;
      }
      if (top + 2 > static_cast<int>(stack.size())) {
        throw MeshingFailed("feature size: BVH deeper than 128 levels");
      }
      const int32_t a = node.first_child;
      const int32_t b = a + 1;
      const bool a_first =
          bvh_.nodes[a].box.squared_distance(v) <= bvh_.nodes[b].box.squared_distance(v);
      stack[top++] = a_first ? b : a;  // the child nearer to v on top: visited first
      stack[top++] = a_first ? a : b;
    }
    return r;
  }

  const BoundaryModel& model_;
  int max_iterations_ = 30;
  double r_min_ = 0.0;
  double r_max_ = 0.0;
  double tiny2_ = 0.0;
  double cone_cos_ = 0.0;
  double cone_sin_ = 0.0;
  std::vector<std::array<Vec3, 3>> corners_;
  detail::Bvh bvh_;
  std::vector<int32_t> vt_offsets_;
  std::vector<int32_t> vt_triangles_;
};

}  // namespace

std::vector<double> inner_medial_radius(const BoundaryModel& model,
                                        const BoundaryDistance& /*distance*/,
                                        const FeatureSizeParams& params) {
  return ShrinkingBall(model, params).run(Sides::inner);
}

std::vector<double> outer_medial_radius(const BoundaryModel& model,
                                        const BoundaryDistance& /*distance*/,
                                        const FeatureSizeParams& params) {
  return ShrinkingBall(model, params).run(Sides::outer);
}

}  // namespace tetpress
