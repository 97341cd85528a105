// Edge removal by dynamic programming over the ring polygon (Shewchuk 2002, "Two discrete
// optimization algorithms for the topological improvement of tetrahedral meshes") and 2-3 flips.
#include "improve/flips.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tetpress::improve_detail {
namespace {

std::size_t at(int32_t v) { return static_cast<std::size_t>(v); }

double quality_of(const std::vector<Vec3>& x, const Tet& t, const QualityWeights& weight) {
  return tet_quality(x[at(t[0])], x[at(t[1])], x[at(t[2])], x[at(t[3])], weight);
}

// Appends the tets of the best triangulation of sub-polygon r_i..r_j.
void emit_triangulation(const EdgeRemovalScratch& s, const std::vector<int32_t>& r, int32_t a, int32_t b,
                        std::size_t n, std::size_t i, std::size_t j, std::vector<Tet>& out) {
  if (j < i + 2) return;
  const auto k = static_cast<std::size_t>(s.split[i * n + j]);
  out.push_back({r[i], r[k], r[j], b});
  out.push_back({r[i], r[j], r[k], a});
  emit_triangulation(s, r, a, b, n, i, k, out);
  emit_triangulation(s, r, a, b, n, k, j, out);
}

}  // namespace

bool plan_edge_removal(const TetTopology& topology, const std::vector<Vec3>& x, int32_t a, int32_t b, int32_t t,
                       int max_ring, double boundary_flatness, const QualityWeights& weight, EdgeRemovalScratch& s,
                       FlipPlan& plan, const RemovalBar& bar) {
  topology.ring(a, b, t, s.ring);
  const bool open = s.ring.kind == RingKind::open;
  if (s.ring.kind == RingKind::interface || (open && !(boundary_flatness > 0.0))) return false;
  const std::size_t n = s.ring.apexes.size();
  if (n < 3 || s.ring.tets.size() > static_cast<std::size_t>(max_ring)) return false;
  const std::vector<int32_t>& r = s.ring.apexes;
  if (open) {
    const Vec3 &pa = x[at(a)], &pb = x[at(b)], &pc = x[at(r.front())], &pd = x[at(r.back())];
    const double across = norm(cross(pb - pa, pd - pc));
    const double shorter = std::min(norm(pb - pa), norm(pd - pc));
    if (!(std::abs(signed_volume6(pa, pb, pc, pd)) <= boundary_flatness * shorter * across)) return false;
    if (topology.tet_with_edge(r.front(), r.back()) != kNoTet) return false;
  }

  double quality_before = std::numeric_limits<double>::infinity();
  for (const int32_t old : s.ring.tets) quality_before = std::min(quality_before, quality_of(x, topology.tet(old), weight));
  // A tet at or below the bar spoils every triangulation it is in (invalid tets included).
  const double floor = std::max(bar.quality, quality_before + bar.gain);
  s.triangle.assign(n * n * n, kInvalidQuality);
  // Both tets of a triangle (above and below it) at once, two triangles at a time where the
  // quad kernel has four lanes (the bits of one tet at a time either way).
  const auto above_tet = [&](std::size_t i, std::size_t k, std::size_t j) {
    return std::array<Vec3, 4>{x[at(r[i])], x[at(r[k])], x[at(r[j])], x[at(b)]};
  };
  const auto below_tet = [&](std::size_t i, std::size_t k, std::size_t j) {
    return std::array<Vec3, 4>{x[at(r[i])], x[at(r[j])], x[at(r[k])], x[at(a)]};
  };
  const auto keep = [&](std::size_t i, std::size_t k, std::size_t j, double above, double below) {
    if (above == kInvalidQuality || above <= floor || below <= floor) return;
    s.triangle[(i * n + k) * n + j] = std::min(above, below);
  };
  std::array<std::size_t, 3> held{};
  bool holding = false;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = i + 1; k < n; ++k)
      for (std::size_t j = k + 1; j < n; ++j) {
        if (!holding) {
          held = {i, k, j};
          holding = true;
          continue;
        }
        const auto [hi, hk, hj] = held;
        const auto q = tet_quality_quad(
            {above_tet(hi, hk, hj), below_tet(hi, hk, hj), above_tet(i, k, j), below_tet(i, k, j)}, weight);
        keep(hi, hk, hj, q[0], q[1]);
        keep(i, k, j, q[2], q[3]);
        holding = false;
      }
  if (holding) {
    const auto [hi, hk, hj] = held;
    const auto [above, below] = tet_quality_pair(above_tet(hi, hk, hj), below_tet(hi, hk, hj), weight);
    keep(hi, hk, hj, above, below);
  }
  s.best.assign(n * n, kInvalidQuality);
  s.split.assign(n * n, -1);
  for (std::size_t i = 0; i + 1 < n; ++i) s.best[i * n + i + 1] = std::numeric_limits<double>::infinity();
  for (std::size_t gap = 2; gap < n; ++gap)
    for (std::size_t i = 0; i + gap < n; ++i) {
      const std::size_t j = i + gap;
      double best = kInvalidQuality;
      int32_t split = -1;
      for (std::size_t k = i + 1; k < j; ++k) {
        const double q = std::min({s.best[i * n + k], s.best[k * n + j], s.triangle[(i * n + k) * n + j]});
        if (q > best) {
          best = q;
          split = static_cast<int32_t>(k);
        }
      }
      s.best[i * n + j] = best;
      s.split[i * n + j] = split;
    }
  const double after = s.best[n - 1];  // i = 0, j = n - 1
  if (after == kInvalidQuality) return false;

  plan = FlipPlan{};
  plan.kind = FlipKind::edge_removal;
  plan.ring_size = static_cast<int>(s.ring.tets.size());
  plan.on_hull = open;
  if (open) {
    for (const int32_t apex : {a, b}) {
      std::array<int32_t, 3> f{apex, r.front(), r.back()};
      std::sort(f.begin(), f.end());
      plan.new_hull.push_back(f);
    }
  }
  plan.label = topology.label(t);
  plan.removed = s.ring.tets;
  plan.quality_after = after;
  plan.quality_before = quality_before;
  emit_triangulation(s, r, a, b, n, 0, n - 1, plan.added);
  return true;
}

bool plan_face_flip(const TetTopology& topology, const std::vector<Vec3>& x, int32_t t, int corner, const QualityWeights& weight,
                    FlipPlan& plan) {
  if (!topology.interior_face(t, corner)) return false;
  // The face opposite `corner`, ordered so that (p, q, r, d) is an even permutation of t.
  constexpr int kFace[4][3] = {{1, 3, 2}, {0, 2, 3}, {0, 3, 1}, {0, 1, 2}};
  const Tet& tt = topology.tet(t);
  const int32_t p = tt[at(kFace[corner][0])], q = tt[at(kFace[corner][1])], r = tt[at(kFace[corner][2])];
  const int32_t d = tt[at(corner)];
  const int32_t other = topology.neighbour(t, corner);
  int32_t e = kNoTet;
  for (const int32_t u : topology.tet(other))
    if (u != p && u != q && u != r) e = u;
  const std::array<Tet, 3> added{Tet{p, q, e, d}, Tet{q, r, e, d}, Tet{r, p, e, d}};
  double after = std::numeric_limits<double>::infinity();
  for (const Tet& n : added) {
    after = std::min(after, quality_of(x, n, weight));
    if (after == kInvalidQuality) return false;
  }
  plan = FlipPlan{};
  plan.kind = FlipKind::face_23;
  plan.label = topology.label(t);
  plan.removed = {t, other};
  plan.added.assign(added.begin(), added.end());
  plan.quality_after = after;
  plan.quality_before = std::min(quality_of(x, tt, weight), quality_of(x, topology.tet(other), weight));
  return true;
}

std::vector<int32_t> apply_flip(TetTopology& topology, const FlipPlan& plan) {
  return topology.replace(plan.removed, plan.added, plan.label, plan.new_hull);
}

}  // namespace tetpress::improve_detail
