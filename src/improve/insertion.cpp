// Edge split: the new vertex's place and role from the edge's ends, and the two halves of each
// tet around the edge (ring order, so the result does not depend on where the walk started).
#include "improve/insertion.hpp"

#include <algorithm>
#include <cmath>

#include "improve/tet_quality.hpp"

namespace tetpress::improve_detail {
namespace {

std::size_t at(int32_t v) { return static_cast<std::size_t>(v); }

bool on_target(VertexRole r) { return r == VertexRole::surface || r == VertexRole::curve || r == VertexRole::fixed; }

}  // namespace

bool plan_edge_split(const TetTopology& topology, const std::vector<Vec3>& x, const std::vector<VertexRole>& roles,
                     const std::vector<uint8_t>& pending, const ConstraintFn& target, int32_t a, int32_t b, int32_t t,
                     int32_t new_vertex, EdgeRing& ring, SplitPlan& plan) {
  topology.ring(a, b, t, ring);
  const bool open = ring.apexes.size() == ring.tets.size() + 1;
  const bool surface_edge = open || ring.kind == RingKind::interface;
  plan = SplitPlan{};
  plan.a = a;
  plan.b = b;
  const Vec3 mid = 0.5 * (x[at(a)] + x[at(b)]);
  plan.point = mid;
  if (surface_edge) {
    const VertexRole ra = roles[at(a)], rb = roles[at(b)];
    if (!on_target(ra) || !on_target(rb) || pending[at(a)] != 0 || pending[at(b)] != 0 || !target) return false;
    if (ra == VertexRole::fixed && rb == VertexRole::fixed) return false;
    // The end whose target the new vertex takes: a surface end first, else a curve end.
    const auto rank = [](VertexRole r) { return r == VertexRole::surface ? 0 : (r == VertexRole::curve ? 1 : 2); };
    plan.parent = rank(ra) <= rank(rb) ? a : b;
    plan.role = roles[at(plan.parent)];
    const int32_t other = plan.parent == a ? b : a;
    plan.point = target(plan.parent, mid).closest;
    // Both ends on the same target: the other end's target (when it has one of the same kind)
    // gives the same point.
    if (roles[at(other)] == plan.role) {
      const Vec3 check = target(other, mid).closest;
      if (norm(check - plan.point) > 1e-9 * norm(x[at(a)] - x[at(b)])) return false;
    }
    if (!is_finite(plan.point)) return false;
  }
  plan.removed = ring.tets;
  for (const int32_t old : ring.tets) {
    const Tet& k = topology.tet(old);
    Tet lower = k, upper = k;
    for (std::size_t c = 0; c < 4; ++c) {
      if (k[c] == a) lower[c] = new_vertex;
      if (k[c] == b) upper[c] = new_vertex;
    }
    plan.added.push_back(lower);
    plan.added.push_back(upper);
    plan.labels.push_back(topology.label(old));
    plan.labels.push_back(topology.label(old));
  }
  // Every half positive with the new vertex at its place (a projected point leaves the segment).
  const QualityWeights angles_only{0.0, 0.0};
  for (const Tet& k : plan.added) {
    std::array<Vec3, 4> p;
    for (std::size_t c = 0; c < 4; ++c) p[c] = k[c] == new_vertex ? plan.point : x[at(k[c])];
    if (tet_quality(p, angles_only) == kInvalidQuality) return false;
  }
  if (open) {
    for (const int32_t apex : {ring.apexes.front(), ring.apexes.back()})
      for (const int32_t end : {a, b}) {
        std::array<int32_t, 3> f{end, new_vertex, apex};
        std::sort(f.begin(), f.end());
        plan.new_hull.push_back(f);
      }
  }
  return true;
}

}  // namespace tetpress::improve_detail
