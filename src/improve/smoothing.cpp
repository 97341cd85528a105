// Vertex smoothing: the steepest ascent direction of the worst tets of a star (the min-norm
// point of their gradients' hull, Freitag & Ollivier-Gooch 1997), constrained moves, placement.
#include "improve/smoothing.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

namespace tetpress::improve_detail {
namespace {

std::size_t at(int32_t v) { return static_cast<std::size_t>(v); }

int corner_of(const Tet& t, int32_t v) {
  for (int k = 0; k < 4; ++k)
    if (t[static_cast<std::size_t>(k)] == v) return k;
  return -1;
}

std::array<Vec3, 4> corners_with(const SmoothingWorld& w, const Tet& t, int32_t v, const Vec3& y) {
  std::array<Vec3, 4> p;
  for (std::size_t k = 0; k < 4; ++k) p[k] = t[k] == v ? y : w.positions[at(t[k])];
  return p;
}

// The minimum quality of the star with v at y; stops at the first tet at or below `bound`.
// Two tets at a time, so past the bound one more tet may be in the minimum: the answer is at or
// below the bound either way. Four are evaluated at once (tet_quality_quad) and taken in two
// pairs, the second only when the first stays above the bound: the pairs' answer, sooner.
double star_quality(const SmoothingWorld& w, int32_t v, std::span<const int32_t> star, const Vec3& y, const QualityWeights& weight,
                    double bound) {
  double q = std::numeric_limits<double>::infinity();
  std::size_t i = 0;
  for (; i + 3 < star.size(); i += 4) {
    const auto four = tet_quality_quad(
        {corners_with(w, w.topology.tet(star[i]), v, y), corners_with(w, w.topology.tet(star[i + 1]), v, y),
         corners_with(w, w.topology.tet(star[i + 2]), v, y),
         corners_with(w, w.topology.tet(star[i + 3]), v, y)},
        weight);
    q = std::min(std::min(q, four[0]), four[1]);
    if (q <= bound) return q;
    q = std::min(std::min(q, four[2]), four[3]);
    if (q <= bound) return q;
  }
  for (; i + 1 < star.size(); i += 2) {
    const auto pair = tet_quality_pair(corners_with(w, w.topology.tet(star[i]), v, y),
                                       corners_with(w, w.topology.tet(star[i + 1]), v, y), weight);
    q = std::min(std::min(q, pair[0]), pair[1]);
    if (q <= bound) return q;
  }
  if (i < star.size()) q = std::min(q, tet_quality(corners_with(w, w.topology.tet(star[i]), v, y), weight));
  return q;
}

// q of each tet of the star with v at x and the gradient of its limiting term with respect to
// v (four at a time, tet_quality_gradient_quad); returns their minimum.
double star_gradients(const SmoothingWorld& w, int32_t v, std::span<const int32_t> star, const Vec3& x,
                      const QualityWeights& weight, std::vector<double>& quality,
                      std::vector<Vec3>& gradient) {
  quality.resize(star.size());
  gradient.resize(star.size());
  double f = std::numeric_limits<double>::infinity();
  std::size_t i = 0;
  for (; i + 3 < star.size(); i += 4) {
    std::array<std::array<Vec3, 4>, 4> tets;
    std::array<int, 4> corners{};
    for (std::size_t k = 0; k < 4; ++k) {
      const Tet& t = w.topology.tet(star[i + k]);
      tets[k] = corners_with(w, t, v, x);
      corners[k] = corner_of(t, v);
    }
    const auto four = tet_quality_gradient_quad(tets, corners, weight);
    for (std::size_t k = 0; k < 4; ++k) {
      quality[i + k] = four[k].quality;
      gradient[i + k] = four[k].gradient;
      f = std::min(f, four[k].quality);
    }
  }
  for (; i < star.size(); ++i) {
    const Tet& t = w.topology.tet(star[i]);
    const QualityGradient g = tet_quality_gradient(corners_with(w, t, v, x), corner_of(t, v), weight);
    quality[i] = g.quality;
    gradient[i] = g.gradient;
    f = std::min(f, g.quality);
  }
  return f;
}

// Affine min-norm point of points[idx[0..m)] if it lies in their simplex.
bool simplex_min_norm(std::span<const Vec3> points, const std::array<int, 4>& idx, int m, Vec3& out) {
  const Vec3& p0 = points[static_cast<std::size_t>(idx[0])];
  if (m == 1) {
    out = p0;
    return true;
  }
  const int k = m - 1;
  double g[3][4] = {};
  std::array<Vec3, 3> d;
  for (int i = 0; i < k; ++i) d[static_cast<std::size_t>(i)] = points[static_cast<std::size_t>(idx[static_cast<std::size_t>(i + 1)])] - p0;
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j < k; ++j) g[i][j] = dot(d[static_cast<std::size_t>(i)], d[static_cast<std::size_t>(j)]);
    g[i][3] = -dot(p0, d[static_cast<std::size_t>(i)]);
  }
  double scale = 0.0;
  for (int i = 0; i < k; ++i) scale = std::max(scale, g[i][i]);
  if (!(scale > 0.0)) return false;
  // Gaussian elimination with partial pivoting on the k x k system.
  for (int c = 0; c < k; ++c) {
    int pivot = c;
    for (int r = c + 1; r < k; ++r)
      if (std::abs(g[r][c]) > std::abs(g[pivot][c])) pivot = r;
    if (std::abs(g[pivot][c]) <= 1e-12 * scale) return false;
    for (int j = 0; j < 4; ++j) std::swap(g[c][j], g[pivot][j]);
    for (int r = 0; r < k; ++r) {
      if (r == c) continue;
      const double f = g[r][c] / g[c][c];
      for (int j = c; j < 4; ++j) g[r][j] -= f * g[c][j];
    }
  }
  double sum = 0.0;
  Vec3 p = p0;
  for (int i = 0; i < k; ++i) {
    const double lambda = g[i][3] / g[i][i];
    if (lambda < -1e-12) return false;
    sum += lambda;
    p += lambda * d[static_cast<std::size_t>(i)];
  }
  if (sum > 1.0 + 1e-12) return false;
  out = p;
  return true;
}

}  // namespace

Vec3 min_norm_point(std::span<const Vec3> points) {
  const int n = static_cast<int>(std::min<std::size_t>(points.size(), 6));
  Vec3 best;
  double best_norm = std::numeric_limits<double>::infinity();
  std::array<int, 4> idx{};
  // Every subset of 1 to 4 points (Caratheodory: the nearest point lies in one of them).
  for (int mask = 1; mask < (1 << n); ++mask) {
    const int m = __builtin_popcount(static_cast<unsigned>(mask));
    if (m > 4) continue;
    int c = 0;
    for (int i = 0; i < n; ++i)
      if (mask & (1 << i)) idx[static_cast<std::size_t>(c++)] = i;
    Vec3 p;
    if (!simplex_min_norm(points, idx, m, p)) continue;
    const double s = squared_norm(p);
    if (s < best_norm) {
      best_norm = s;
      best = p;
    }
  }
  return best;
}

SmoothingOutcome smooth_vertex(const SmoothingWorld& w, const SmoothingVertex& sv, std::span<const int32_t> star,
                               const SmoothingParams& params, SmoothingScratch& s) {
  SmoothingOutcome outcome;
  const int32_t v = sv.vertex;
  Vec3 x = w.positions[at(v)];
  // The star worst first (re-sorted at every ascent step): a candidate that does not beat the
  // minimum usually fails on one of the worst tets, and star_quality stops there.
  s.ordered.clear();
  s.quality.clear();
  double fx = std::numeric_limits<double>::infinity();
  std::size_t four_end = 0;
  for (; four_end + 3 < star.size(); four_end += 4) {
    const auto four = tet_quality_quad({corners_with(w, w.topology.tet(star[four_end]), v, x),
                                        corners_with(w, w.topology.tet(star[four_end + 1]), v, x),
                                        corners_with(w, w.topology.tet(star[four_end + 2]), v, x),
                                        corners_with(w, w.topology.tet(star[four_end + 3]), v, x)},
                                       params.weight);
    s.quality.insert(s.quality.end(), four.begin(), four.end());
  }
  for (std::size_t i = four_end; i < star.size(); i += 2) {
    const std::array<Vec3, 4> first = corners_with(w, w.topology.tet(star[i]), v, x);
    if (i + 1 == star.size()) {
      s.quality.push_back(tet_quality(first, params.weight));
    } else {
      const auto pair = tet_quality_pair(first, corners_with(w, w.topology.tet(star[i + 1]), v, x), params.weight);
      s.quality.insert(s.quality.end(), pair.begin(), pair.end());
    }
  }
  for (const double q : s.quality) fx = std::min(fx, q);
  s.order.resize(star.size());
  std::iota(s.order.begin(), s.order.end(), 0);
  std::sort(s.order.begin(), s.order.end(), [&](int32_t a, int32_t b) {
    return s.quality[at(a)] < s.quality[at(b)] || (s.quality[at(a)] == s.quality[at(b)] && a < b);
  });
  for (const int32_t i : s.order) s.ordered.push_back(star[at(i)]);
  outcome.quality_before = fx;
  outcome.quality_after = fx;
  if (sv.role == VertexRole::fixed || star.empty() || fx == kInvalidQuality) return outcome;
  const bool on_target = !sv.pending && (sv.role == VertexRole::surface || sv.role == VertexRole::curve);

  // Neighbours, the shortest incident edge, and the surface-edge midpoint gaps. A surface
  // neighbour shares a hull or interface face with v (the edge lies on the surface); for a
  // curve vertex only those on a curve or fixed count (the edges along the curve). Only a
  // vertex on its target asks (guarded), so the others skip the faces' neighbours.
  s.neighbours.clear();
  s.surface.clear();
  for (const int32_t t : star) {
    const Tet& tet = w.topology.tet(t);
    for (int i = 0; i < 4; ++i) {
      const int32_t u = tet[static_cast<std::size_t>(i)];
      if (u == v) continue;
      s.neighbours.push_back(u);
      if (!on_target || w.topology.interior_face(t, i)) continue;  // the face opposite u: v and two others
      for (int k = 0; k < 4; ++k)
        if (k != i && tet[static_cast<std::size_t>(k)] != v) s.surface.push_back(tet[static_cast<std::size_t>(k)]);
    }
  }
  std::sort(s.neighbours.begin(), s.neighbours.end());
  s.neighbours.erase(std::unique(s.neighbours.begin(), s.neighbours.end()), s.neighbours.end());
  std::sort(s.surface.begin(), s.surface.end());
  s.surface.erase(std::unique(s.surface.begin(), s.surface.end()), s.surface.end());
  auto gap_at = [&](const Vec3& p) { return norm(w.target(v, p).closest - p); };
  auto guarded = [&](int32_t u) {
    if (!w.pending.empty() && w.pending[at(u)] != 0) return false;
    if (!std::binary_search(s.surface.begin(), s.surface.end(), u)) return false;
    const VertexRole r = w.roles[at(u)];
    if (sv.role == VertexRole::surface) return true;
    return r == VertexRole::curve || r == VertexRole::fixed;  // curve: its own edges
  };
  // Surface-edge midpoint gaps at the vertex's place when the call began, computed when first
  // needed (-1: not yet): a move may not take a midpoint farther from the surface than
  // max(that gap, feature_tolerance * the edge's length).
  const Vec3 start = x;
  s.edge_gap.assign(s.neighbours.size(), -1.0);
  double pending_gap = sv.pending ? gap_at(x) : 0.0;

  // A candidate: where it lands (projected when on a target) and its star quality, or
  // kInvalidQuality when it does not beat the current minimum or breaks a constraint.
  auto evaluate = [&](const Vec3& raw, Vec3& y) -> double {
    y = on_target ? w.target(v, raw).closest : raw;
    if (!is_finite(y) || y == x) return kInvalidQuality;
    const double bound = fx + params.min_improvement;
    const double q = star_quality(w, v, s.ordered, y, params.weight, bound);
    if (q <= bound) return kInvalidQuality;
    if (sv.pending && gap_at(y) > pending_gap) return kInvalidQuality;
    if (on_target) {
      const double half_step = 0.5 * norm(y - start);
      for (std::size_t i = 0; i < s.neighbours.size(); ++i) {
        if (!guarded(s.neighbours[i])) continue;
        const Vec3& p = w.positions[at(s.neighbours[i])];
        if (s.edge_gap[i] < 0.0) s.edge_gap[i] = gap_at(0.5 * (start + p));
        const double allowed = std::max(s.edge_gap[i], params.feature_tolerance * norm(y - p));
        // The gap is 1-Lipschitz and the midpoint moved by half the step: often no query is needed.
        if (s.edge_gap[i] + half_step <= allowed) continue;
        if (gap_at(0.5 * (y + p)) > allowed) return kInvalidQuality;
      }
    }
    return q;
  };
  auto accept = [&](const Vec3& y, double q) {
    x = y;
    fx = q;
    w.positions[at(v)] = y;
    ++outcome.moves;
    if (sv.pending) pending_gap = gap_at(x);
  };

  Vec3 y;
  // The centroid of the neighbours (those on the same target for a constrained vertex).
  {
    Vec3 sum;
    int count = 0;
    for (const int32_t u : s.neighbours) {
      if (on_target && !guarded(u)) continue;
      sum += w.positions[at(u)];
      ++count;
    }
    if (count >= 2) {
      const double q = evaluate(sum / static_cast<double>(count), y);
      if (q != kInvalidQuality) accept(y, q);
    }
  }

  double shortest = std::numeric_limits<double>::infinity();
  for (const int32_t u : s.neighbours) shortest = std::min(shortest, norm(w.positions[at(u)] - x));

  for (int iteration = 0; iteration < params.iterations; ++iteration) {
    // Qualities and gradients of the star's tets at x.
    const double f = star_gradients(w, v, star, x, params.weight, s.quality, s.gradient);
    if (f == kInvalidQuality) break;
    Vec3 frame;
    if (on_target) frame = w.target(v, x).direction;
    auto constrain = [&](const Vec3& g) {
      if (!on_target || squared_norm(frame) == 0.0) return g;
      if (sv.role == VertexRole::curve) return dot(g, frame) * frame;
      return g - dot(g, frame) * frame;
    };
    // The active set: the worst tets (at most 6), worst first.
    s.order.resize(star.size());
    std::iota(s.order.begin(), s.order.end(), 0);
    std::sort(s.order.begin(), s.order.end(), [&](int32_t a, int32_t b) {
      return s.quality[at(a)] < s.quality[at(b)] || (s.quality[at(a)] == s.quality[at(b)] && a < b);
    });
    std::array<Vec3, 6> active;
    std::size_t m = 0;
    for (const int32_t i : s.order) {
      if (m == active.size() || s.quality[at(i)] > f + params.active_window) break;
      active[m++] = constrain(s.gradient[at(i)]);
    }
    s.ordered.clear();
    for (const int32_t i : s.order) s.ordered.push_back(star[at(i)]);
    const Vec3 d = min_norm_point(std::span<const Vec3>(active.data(), m));
    const double dd = squared_norm(d);
    if (!(dd > 1e-20)) break;  // a local optimum of the minimum
    // The step where a tet outside the active set would become the worst (linear model).
    double alpha = 0.5 * shortest / std::sqrt(dd);
    for (std::size_t i = 0; i < star.size(); ++i) {
      if (s.quality[i] <= f + params.active_window) continue;
      const double slope = dot(constrain(s.gradient[i]), d);
      if (slope < dd) alpha = std::min(alpha, (s.quality[i] - f) / (dd - slope));
    }
    bool improved = false;
    for (int k = 0; k < params.line_search_steps && !improved; ++k, alpha *= 0.5) {
      const double q = evaluate(x + alpha * d, y);
      if (q != kInvalidQuality) {
        accept(y, q);
        improved = true;
      }
    }
    if (!improved) break;
  }
  outcome.quality_after = fx;
  return outcome;
}

int place_pending(const SmoothingWorld& w, int32_t v, VertexRole role, std::span<const int32_t> star,
                  const SmoothingParams& params, double floor, int fractions, SmoothingScratch& scratch) {
  const Vec3 x = w.positions[at(v)];
  const Vec3 goal = w.target(v, x).closest;
  if (goal == x) return 2;
  const QualityWeights& weight = params.weight;
  const double q0 = star_quality(w, v, star, x, weight, -std::numeric_limits<double>::infinity());
  const double threshold = std::min(q0, floor);
  // The whole way, then (a surface or curve vertex) the best place near it on its target.
  const double at_goal = star_quality(w, v, star, goal, weight, -std::numeric_limits<double>::infinity());
  if (at_goal != kInvalidQuality) {
    w.positions[at(v)] = goal;
    double q = at_goal;
    if (q < threshold && role != VertexRole::fixed) q = smooth_vertex(w, {v, role, false}, star, params, scratch).quality_after;
    if (q >= threshold) return 2;
    w.positions[at(v)] = x;
  }
  double fraction = 0.5;
  for (int k = 1; k < fractions; ++k, fraction *= 0.5) {
    const Vec3 y = x + fraction * (goal - x);
    const double q = star_quality(w, v, star, y, weight, -std::numeric_limits<double>::infinity());
    if (q != kInvalidQuality && q >= threshold) {
      w.positions[at(v)] = y;
      return 1;
    }
  }
  return 0;
}

}  // namespace tetpress::improve_detail
