// The finishing stage: quality-driven relocation of vertices (free, on the surface, halted)
// in colour batches that share no tet, and placement of halted vertices onto the boundary.
#include "tetpress/finish.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <span>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include "finish/tet_angles.hpp"
#include "tetpress/errors.hpp"

namespace tetpress {
namespace {

constexpr double kInvalid = -std::numeric_limits<double>::infinity();

enum class Kind : uint8_t { free, surface, pending, fixed };

// Vertex -> incident tets, CSR, tets in ascending order.
struct Star {
  std::vector<int64_t> offset;
  std::vector<int32_t> tets;
};

Star build_star(const TetMesh& mesh) {
  Star star;
  const std::size_t n = mesh.vertices.size();
  star.offset.assign(n + 1, 0);
  for (const Tet& tet : mesh.tets)
    for (const int32_t v : tet) ++star.offset[static_cast<std::size_t>(v) + 1];
  for (std::size_t v = 0; v < n; ++v) star.offset[v + 1] += star.offset[v];
  star.tets.resize(static_cast<std::size_t>(star.offset[n]));
  std::vector<int64_t> cursor(star.offset.begin(), star.offset.end() - 1);
  for (std::size_t t = 0; t < mesh.tets.size(); ++t)
    for (const int32_t v : mesh.tets[t])
      star.tets[static_cast<std::size_t>(cursor[static_cast<std::size_t>(v)]++)] = static_cast<int32_t>(t);
  return star;
}

// 1 for every vertex of a face that belongs to one tet only.
std::vector<uint8_t> hull_vertices(const TetMesh& mesh) {
  std::vector<std::array<int32_t, 3>> faces(mesh.tets.size() * 4);
  tbb::parallel_for(std::size_t{0}, mesh.tets.size(), [&](std::size_t t) {
    const Tet& tet = mesh.tets[t];
    for (int k = 0; k < 4; ++k) {
      std::array<int32_t, 3> face{};
      int m = 0;
      for (int j = 0; j < 4; ++j)
        if (j != k) face[static_cast<std::size_t>(m++)] = tet[static_cast<std::size_t>(j)];
      std::sort(face.begin(), face.end());
      faces[t * 4 + static_cast<std::size_t>(k)] = face;
    }
  });
  tbb::parallel_sort(faces.begin(), faces.end());
  std::vector<uint8_t> hull(mesh.vertices.size(), 0);
  for (std::size_t i = 0; i < faces.size();) {
    std::size_t j = i + 1;
    while (j < faces.size() && faces[j] == faces[i]) ++j;
    if (j - i == 1)
      for (const int32_t v : faces[i]) hull[static_cast<std::size_t>(v)] = 1;
    i = j;
  }
  return hull;
}

class Finisher {
 public:
  Finisher(TetMesh& mesh, const ProjectionFn& project, const FinishParams& params)
      : mesh_(mesh), project_(project), params_(params), star_(build_star(mesh)) {}

  std::vector<Kind> kind;
  std::vector<double> tet_q;  // cached quality per tet

  double quality(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) const {
    const TetAngles angles = tet_angles_fast(a, b, c, d);
    if (!angles.valid) return kInvalid;
    return params_.max_angle_weight > 0.0
               ? std::min(angles.min_deg, params_.max_angle_weight * (180.0 - angles.max_deg))
               : angles.min_deg;
  }

  double tet_quality_at(int32_t t, int32_t v, const Vec3& x) const {
    const Tet& tet = mesh_.tets[static_cast<std::size_t>(t)];
    std::array<Vec3, 4> p;
    for (std::size_t k = 0; k < 4; ++k)
      p[k] = tet[k] == v ? x : mesh_.vertices[static_cast<std::size_t>(tet[k])];
    return quality(p[0], p[1], p[2], p[3]);
  }

  void compute_all_qualities() {
    tet_q.resize(mesh_.tets.size());
    tbb::parallel_for(std::size_t{0}, mesh_.tets.size(), [&](std::size_t t) {
      const Tet& tet = mesh_.tets[t];
      const auto& x = mesh_.vertices;
      tet_q[t] = quality(x[static_cast<std::size_t>(tet[0])], x[static_cast<std::size_t>(tet[1])],
                         x[static_cast<std::size_t>(tet[2])], x[static_cast<std::size_t>(tet[3])]);
    });
  }

  double global_min_quality() const {
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, tet_q.size()), std::numeric_limits<double>::infinity(),
        [&](const tbb::blocked_range<std::size_t>& r, double m) {
          for (std::size_t t = r.begin(); t != r.end(); ++t) m = std::min(m, tet_q[t]);
          return m;
        },
        [](double a, double b) { return std::min(a, b); });
  }

  std::span<const int32_t> star(int32_t v) const {
    const auto b = static_cast<std::size_t>(star_.offset[static_cast<std::size_t>(v)]);
    const auto e = static_cast<std::size_t>(star_.offset[static_cast<std::size_t>(v) + 1]);
    return {star_.tets.data() + b, e - b};
  }

  // Q(v) at x: the minimum quality over the incident tets.
  double local_quality(int32_t v, const Vec3& x) const {
    double q = std::numeric_limits<double>::infinity();
    for (const int32_t t : star(v)) {
      q = std::min(q, tet_quality_at(t, v, x));
      if (q == kInvalid) break;
    }
    return q;
  }

  // Q(v) at x when it exceeds `bound`; otherwise some value <= bound (stops at the first tet
  // at or below it).
  double local_quality_above(int32_t v, const Vec3& x, double bound) const {
    double q = std::numeric_limits<double>::infinity();
    for (const int32_t t : star(v)) {
      q = std::min(q, tet_quality_at(t, v, x));
      if (q <= bound) break;
    }
    return q;
  }

  double cached_local_quality(int32_t v) const {
    double q = std::numeric_limits<double>::infinity();
    for (const int32_t t : star(v)) q = std::min(q, tet_q[static_cast<std::size_t>(t)]);
    return q;
  }

  // The distinct neighbours of v, ascending.
  void neighbours(int32_t v, std::vector<int32_t>& out) const {
    out.clear();
    for (const int32_t t : star(v))
      for (const int32_t u : mesh_.tets[static_cast<std::size_t>(t)])
        if (u != v) out.push_back(u);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }

  // Smallest altitude of v over its incident tets (0 when one is flat).
  double min_altitude(int32_t v) const {
    double h = std::numeric_limits<double>::infinity();
    const auto& x = mesh_.vertices;
    for (const int32_t t : star(v)) {
      const Tet& tet = mesh_.tets[static_cast<std::size_t>(t)];
      std::array<Vec3, 3> face;
      std::size_t m = 0;
      for (const int32_t u : tet)
        if (u != v) face[m++] = x[static_cast<std::size_t>(u)];
      const Vec3 n = triangle_area_vector(face[0], face[1], face[2]);
      const double area2 = norm(n);
      if (area2 <= 0.0) return 0.0;
      h = std::min(h, std::abs(dot(n, x[static_cast<std::size_t>(v)] - face[0])) / area2);
    }
    return std::isfinite(h) ? h : 0.0;
  }

  // Greedy colouring of `order` (priority order) so that two vertices sharing a tet differ.
  std::vector<std::vector<int32_t>> colour(const std::vector<int32_t>& order) {
    colour_of_.assign(mesh_.vertices.size(), -1);
    std::vector<std::vector<int32_t>> batches;
    std::vector<uint8_t> used;
    for (const int32_t v : order) {
      used.assign(batches.size() + 1, 0);
      for (const int32_t t : star(v))
        for (const int32_t u : mesh_.tets[static_cast<std::size_t>(t)]) {
          const int32_t c = colour_of_[static_cast<std::size_t>(u)];
          if (u != v && c >= 0) used[static_cast<std::size_t>(c)] = 1;
        }
      std::size_t c = 0;
      while (used[c] != 0) ++c;
      if (c == batches.size()) batches.emplace_back();
      batches[c].push_back(v);
      colour_of_[static_cast<std::size_t>(v)] = static_cast<int32_t>(c);
    }
    return batches;
  }

  void refresh_star(int32_t v) {
    for (const int32_t t : star(v)) {
      const Tet& tet = mesh_.tets[static_cast<std::size_t>(t)];
      const auto& x = mesh_.vertices;
      tet_q[static_cast<std::size_t>(t)] =
          quality(x[static_cast<std::size_t>(tet[0])], x[static_cast<std::size_t>(tet[1])],
                  x[static_cast<std::size_t>(tet[2])], x[static_cast<std::size_t>(tet[3])]);
    }
  }

  double surface_gap(int32_t v, const Vec3& p) const { return norm(project_(v, p) - p); }

  // Pending placement of v; returns 2 when placed on the surface, 1 when moved part way.
  int place_pending(int32_t v, double floor) {
    const Vec3 x = mesh_.vertices[static_cast<std::size_t>(v)];
    const Vec3 target = project_(v, x);
    if (target == x) return 2;
    const double q0 = local_quality(v, x);
    const double threshold = std::min(q0, floor);
    double fraction = 1.0;
    for (int k = 0; k < params_.pending_fractions; ++k, fraction *= 0.5) {
      const Vec3 y = k == 0 ? target : x + fraction * (target - x);
      const double q = local_quality(v, y);
      if (q != kInvalid && q >= threshold) {
        mesh_.vertices[static_cast<std::size_t>(v)] = y;
        refresh_star(v);
        return k == 0 ? 2 : 1;
      }
    }
    return 0;
  }

  // Relocation of v; returns the number of accepted moves.
  int relocate(int32_t v, std::vector<int32_t>& nbrs, std::vector<double>& edge_gap) {
    const Kind k = kind[static_cast<std::size_t>(v)];
    if (k == Kind::fixed) return 0;
    if (k == Kind::surface && !params_.move_surface_vertices) return 0;
    const auto& xs = mesh_.vertices;
    Vec3 x = xs[static_cast<std::size_t>(v)];
    double qx = local_quality(v, x);
    neighbours(v, nbrs);

    double pending_gap = 0.0;
    if (k == Kind::pending) pending_gap = surface_gap(v, x);
    auto update_edge_gaps = [&](const Vec3& at) {
      edge_gap.assign(nbrs.size(), 0.0);
      for (std::size_t i = 0; i < nbrs.size(); ++i)
        if (kind[static_cast<std::size_t>(nbrs[i])] == Kind::surface)
          edge_gap[i] = surface_gap(v, 0.5 * (at + xs[static_cast<std::size_t>(nbrs[i])]));
    };
    if (k == Kind::surface) update_edge_gaps(x);

    // The candidate y (already on the surface for a surface vertex) and its quality, or kInvalid.
    auto evaluate = [&](const Vec3& raw, Vec3& y) -> double {
      y = k == Kind::surface ? project_(v, raw) : raw;
      if (!is_finite(y) || y == x) return kInvalid;
      const double q = local_quality_above(v, y, qx);
      if (q <= qx) return q == kInvalid ? kInvalid : q;
      if (k == Kind::pending && surface_gap(v, y) > pending_gap) return kInvalid;
      if (k == Kind::surface) {
        for (std::size_t i = 0; i < nbrs.size(); ++i) {
          if (kind[static_cast<std::size_t>(nbrs[i])] != Kind::surface) continue;
          const Vec3& w = xs[static_cast<std::size_t>(nbrs[i])];
          const double allowed = std::max(edge_gap[i], params_.feature_tolerance * norm(y - w));
          if (surface_gap(v, 0.5 * (y + w)) > allowed) return kInvalid;
        }
      }
      return q;
    };

    int moves = 0;
    auto accept = [&](const Vec3& y, double q) {
      x = y;
      qx = q;
      mesh_.vertices[static_cast<std::size_t>(v)] = y;
      ++moves;
      if (k == Kind::pending) pending_gap = surface_gap(v, x);
      if (k == Kind::surface) update_edge_gaps(x);
    };

    Vec3 y;
    // 1. The centroid of the neighbours (on the same surface for surface and pending ones).
    {
      Vec3 sum;
      int count = 0;
      for (const int32_t u : nbrs) {
        const Kind ku = kind[static_cast<std::size_t>(u)];
        const bool use = k == Kind::free || ku == Kind::surface || ku == Kind::pending;
        if (!use) continue;
        sum += xs[static_cast<std::size_t>(u)];
        ++count;
      }
      if (count >= 3) {
        const double q = evaluate(sum / count, y);
        if (q > qx) accept(y, q);
      }
    }

    for (int iteration = 0; iteration < params_.vertex_iterations; ++iteration) {
      const double h = min_altitude(v);
      if (!(h > 0.0) || qx == kInvalid) break;
      // 2. Gradient of the soft minimum of the incident qualities (numerical, per tet).
      const double eps = 1e-4 * h;
      const double window = 3.0, tau = 1.0;  // degrees
      Vec3 gradient;
      for (const int32_t t : star(v)) {
        const double qt = tet_quality_at(t, v, x);
        if (qt > qx + window) continue;
        Vec3 g;
        for (int axis = 0; axis < 3; ++axis) {
          Vec3 plus = x, minus = x;
          plus[axis] += eps;
          minus[axis] -= eps;
          g[axis] = (tet_quality_at(t, v, plus) - tet_quality_at(t, v, minus)) / (2.0 * eps);
        }
        if (is_finite(g)) gradient += std::exp(-(qt - qx) / tau) * g;
      }
      bool improved = false;
      const Vec3 direction = normalized(gradient);
      if (squared_norm(direction) > 0.0) {
        double step = params_.initial_step * h;
        for (int s = 0; s < params_.line_search_steps && !improved; ++s, step *= params_.shrink) {
          const double q = evaluate(x + step * direction, y);
          if (q > qx) {
            accept(y, q);
            improved = true;
          }
        }
      }
      // 3. Pattern search along the axes: the best of the six at each step length.
      if (!improved) {
        double step = params_.initial_step * h;
        for (int s = 0; s < params_.line_search_steps && !improved; ++s, step *= params_.shrink) {
          double best_q = qx;
          Vec3 best;
          for (int axis = 0; axis < 3; ++axis)
            for (const double sign : {1.0, -1.0}) {
              Vec3 raw = x;
              raw[axis] += sign * step;
              const double q = evaluate(raw, y);
              if (q > best_q) {
                best_q = q;
                best = y;
              }
            }
          if (best_q > qx) {
            accept(best, best_q);
            improved = true;
          }
        }
      }
      if (!improved) break;
    }
    if (moves > 0) refresh_star(v);
    return moves;
  }

  TetMesh& mesh_;
  const ProjectionFn& project_;
  const FinishParams& params_;
  Star star_;
  std::vector<int32_t> colour_of_;
};

struct AngleRange {
  double min_deg = 180.0;
  double max_deg = 0.0;
  int64_t invalid = 0;
};

AngleRange angle_range(const TetMesh& mesh) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, mesh.tets.size()), AngleRange{},
      [&](const tbb::blocked_range<std::size_t>& r, AngleRange a) {
        const auto& x = mesh.vertices;
        for (std::size_t t = r.begin(); t != r.end(); ++t) {
          const Tet& tet = mesh.tets[t];
          const TetAngles angles =
              tet_angles(x[static_cast<std::size_t>(tet[0])], x[static_cast<std::size_t>(tet[1])],
                         x[static_cast<std::size_t>(tet[2])], x[static_cast<std::size_t>(tet[3])]);
          a.min_deg = std::min(a.min_deg, angles.min_deg);
          a.max_deg = std::max(a.max_deg, angles.max_deg);
          if (!angles.valid) ++a.invalid;
        }
        return a;
      },
      [](AngleRange a, const AngleRange& b) {
        a.min_deg = std::min(a.min_deg, b.min_deg);
        a.max_deg = std::max(a.max_deg, b.max_deg);
        a.invalid += b.invalid;
        return a;
      });
}

void check_inputs(const TetMesh& mesh, const std::vector<uint8_t>& on_surface,
                  const std::vector<uint8_t>& pending, const ProjectionFn& project,
                  const FinishParams& params) {
  const std::size_t n = mesh.vertices.size();
  if (!on_surface.empty() && on_surface.size() != n)
    throw InvalidInput(fmt::format("finish: on_surface has {} flags for {} vertices", on_surface.size(), n));
  if (!pending.empty() && pending.size() != n)
    throw InvalidInput(fmt::format("finish: pending has {} flags for {} vertices", pending.size(), n));
  if (!project && (!on_surface.empty() || !pending.empty()))
    throw InvalidInput("finish: surface or pending vertices given without a projection");
  for (std::size_t t = 0; t < mesh.tets.size(); ++t)
    for (const int32_t v : mesh.tets[t])
      if (v < 0 || static_cast<std::size_t>(v) >= n)
        throw InvalidInput(fmt::format("finish: tet {} has vertex index {} out of range ({} vertices)", t, v, n));
  if (!(params.shrink > 0.0 && params.shrink < 1.0))
    throw InvalidInput(fmt::format("finish: shrink {} is not in (0, 1)", params.shrink));
  if (!(params.initial_step > 0.0) || !(params.max_angle_weight >= 0.0) || !(params.feature_tolerance >= 0.0))
    throw InvalidInput("finish: initial_step must be > 0, max_angle_weight and feature_tolerance >= 0");
  if (params.max_passes < 0 || params.vertex_iterations < 0 || params.line_search_steps < 0 ||
      params.pending_fractions < 0)
    throw InvalidInput("finish: pass, iteration, step and fraction counts must be >= 0");
}

}  // namespace

FinishResult finish_mesh(TetMesh& mesh, const std::vector<uint8_t>& on_surface,
                         const std::vector<uint8_t>& pending, const ProjectionFn& project,
                         const FinishParams& params) {
  const auto start = std::chrono::steady_clock::now();
  check_inputs(mesh, on_surface, pending, project, params);
  const std::size_t n = mesh.vertices.size();
  FinishResult result;
  const AngleRange before = angle_range(mesh);
  result.min_dihedral_before_deg = mesh.tets.empty() ? 0.0 : before.min_deg;
  result.max_dihedral_before_deg = mesh.tets.empty() ? 0.0 : before.max_deg;

  Finisher finisher(mesh, project, params);
  const std::vector<uint8_t> hull = hull_vertices(mesh);
  finisher.kind.assign(n, Kind::free);
  for (std::size_t v = 0; v < n; ++v) {
    const bool surface = !on_surface.empty() && on_surface[v] != 0;
    const bool halted = !pending.empty() && pending[v] != 0;
    if (surface && halted)
      throw InvalidInput(fmt::format("finish: vertex {} is both on the surface and pending", v));
    if (surface) finisher.kind[v] = Kind::surface;
    else if (halted) finisher.kind[v] = Kind::pending;
    else if (hull[v] != 0) finisher.kind[v] = Kind::fixed;
    if (halted) ++result.pending;
  }
  const std::vector<Vec3> original = mesh.vertices;
  finisher.compute_all_qualities();

  std::vector<int32_t> order;
  for (int pass = 0; pass < params.max_passes; ++pass) {
    int64_t pass_moves = 0;
    // 1. Pending vertices toward the boundary.
    if (params.place_pending) {
      order.clear();
      for (std::size_t v = 0; v < n; ++v)
        if (finisher.kind[v] == Kind::pending) order.push_back(static_cast<int32_t>(v));
      const double floor = std::max(params.pending_min_dihedral_deg, finisher.global_min_quality());
      std::vector<uint8_t> outcome(n, 0);
      for (const auto& batch : finisher.colour(order))
        tbb::parallel_for(std::size_t{0}, batch.size(), [&](std::size_t i) {
          outcome[static_cast<std::size_t>(batch[i])] = static_cast<uint8_t>(finisher.place_pending(batch[i], floor));
        });
      for (const int32_t v : order) {
        const uint8_t o = outcome[static_cast<std::size_t>(v)];
        if (o == 2) finisher.kind[static_cast<std::size_t>(v)] = Kind::surface;
        if (o != 0 && mesh.vertices[static_cast<std::size_t>(v)] != original[static_cast<std::size_t>(v)]) ++pass_moves;
      }
    }
    // 2. Relocation of the vertices of the bad tets, worst first.
    std::vector<double> local(n, std::numeric_limits<double>::infinity());
    std::vector<uint8_t> active(n, 0);
    for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
      if (finisher.tet_q[t] >= params.target_dihedral_deg) continue;
      for (const int32_t v : mesh.tets[t]) {
        active[static_cast<std::size_t>(v)] = 1;
        local[static_cast<std::size_t>(v)] = std::min(local[static_cast<std::size_t>(v)], finisher.tet_q[t]);
      }
    }
    order.clear();
    for (std::size_t v = 0; v < n; ++v)
      if (active[v] != 0 && finisher.kind[v] != Kind::fixed &&
          (finisher.kind[v] != Kind::surface || params.move_surface_vertices))
        order.push_back(static_cast<int32_t>(v));
    std::stable_sort(order.begin(), order.end(), [&](int32_t a, int32_t b) {
      return local[static_cast<std::size_t>(a)] < local[static_cast<std::size_t>(b)];
    });
    std::vector<int32_t> moves(n, 0);
    for (const auto& batch : finisher.colour(order))
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, batch.size(), 16), [&](const tbb::blocked_range<std::size_t>& r) {
        std::vector<int32_t> nbrs;
        std::vector<double> gaps;
        for (std::size_t i = r.begin(); i != r.end(); ++i)
          moves[static_cast<std::size_t>(batch[i])] = finisher.relocate(batch[i], nbrs, gaps);
      });
    for (const int32_t v : order) pass_moves += moves[static_cast<std::size_t>(v)];
    result.moves += pass_moves;
    result.passes = pass + 1;
    if (pass_moves == 0) break;
  }

  const AngleRange after = angle_range(mesh);
  result.min_dihedral_after_deg = mesh.tets.empty() ? 0.0 : after.min_deg;
  result.max_dihedral_after_deg = mesh.tets.empty() ? 0.0 : after.max_deg;
  result.inverted_after = after.invalid;
  result.on_surface.assign(n, 0);
  std::vector<double> gap(n, 0.0);
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t v) {
    const Kind k = finisher.kind[v];
    if (k == Kind::surface || k == Kind::pending) gap[v] = finisher.surface_gap(static_cast<int32_t>(v), mesh.vertices[v]);
  });
  for (std::size_t v = 0; v < n; ++v) {
    const Kind k = finisher.kind[v];
    if (mesh.vertices[v] != original[v]) ++result.vertices_moved;
    if (k == Kind::surface) {
      result.on_surface[v] = 1;
      result.max_surface_deviation = std::max(result.max_surface_deviation, gap[v]);
      if (!pending.empty() && pending[v] != 0) ++result.pending_placed;
    } else if (k == Kind::pending) {
      result.max_pending_distance_after = std::max(result.max_pending_distance_after, gap[v]);
    }
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace tetpress
