// Edge contraction: the role and surface conditions, the tets of the merged star, and the link
// of the kept vertex checked to be a sphere or a disk (so the result is still a 3-manifold mesh).
#include "improve/contraction.hpp"

#include <algorithm>
#include <utility>

#include "improve/tet_quality.hpp"
#include "tetpress/union_find.hpp"

namespace tetpress::improve_detail {
namespace {

std::size_t at(int32_t v) { return static_cast<std::size_t>(v); }

bool contains(const Tet& t, int32_t v) { return std::find(t.begin(), t.end(), v) != t.end(); }

Face sorted(Face f) {
  std::sort(f.begin(), f.end());
  return f;
}

// What the star of v touches: its labels, and whether v lies on the hull or on any surface
// (a hull face or a face between two labels through v).
struct StarFacts {
  std::vector<int32_t> labels;
  bool hull = false;
  bool surface = false;
};

StarFacts facts_of(const TetTopology& topology, int32_t v, const std::vector<int32_t>& star) {
  StarFacts f;
  for (const int32_t t : star) {
    f.labels.push_back(topology.label(t));
    const Tet& k = topology.tet(t);
    for (int i = 0; i < 4; ++i) {
      if (k[static_cast<std::size_t>(i)] == v) continue;  // the face opposite v does not contain it
      if (topology.neighbour(t, i) == kNoTet) f.hull = true;
      if (!topology.interior_face(t, i)) f.surface = true;
    }
  }
  std::sort(f.labels.begin(), f.labels.end());
  f.labels.erase(std::unique(f.labels.begin(), f.labels.end()), f.labels.end());
  return f;
}

}  // namespace

bool sphere_or_disk(const std::vector<std::array<int32_t, 3>>& triangles) {
  std::vector<std::pair<int32_t, int32_t>> edges;
  std::vector<int32_t> vertices;
  for (const Face& f : triangles) {
    for (int i = 0; i < 3; ++i) {
      const int32_t a = f[static_cast<std::size_t>(i)], b = f[static_cast<std::size_t>((i + 1) % 3)];
      edges.emplace_back(std::min(a, b), std::max(a, b));
      vertices.push_back(a);
    }
  }
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  std::sort(edges.begin(), edges.end());
  std::vector<std::pair<int32_t, int32_t>> distinct;
  bool boundary = false;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i > 2) return false;
    if (j - i == 1) boundary = true;
    distinct.push_back(edges[i]);
    i = j;
  }
  const auto euler = static_cast<int64_t>(vertices.size()) - static_cast<int64_t>(distinct.size()) +
                     static_cast<int64_t>(triangles.size());
  if (euler != (boundary ? 1 : 2)) return false;
  const auto index = [&](int32_t v) {
    return static_cast<int32_t>(std::lower_bound(vertices.begin(), vertices.end(), v) - vertices.begin());
  };
  UnionFind connected(vertices.size());
  for (const auto& [a, b] : distinct) connected.unite(index(a), index(b));
  if (!connected.one_set()) return false;
  // Every vertex a manifold point: the edges opposite it in its triangles form one path or
  // cycle (degrees are at most 2 since no edge has three triangles), not two fans that meet
  // only there.
  for (const int32_t u : vertices) {
    std::vector<std::pair<int32_t, int32_t>> opposite;
    for (const Face& f : triangles)
      for (int i = 0; i < 3; ++i)
        if (f[static_cast<std::size_t>(i)] == u)
          opposite.emplace_back(f[static_cast<std::size_t>((i + 1) % 3)], f[static_cast<std::size_t>((i + 2) % 3)]);
    std::vector<int32_t> around;
    for (const auto& [a, b] : opposite) {
      around.push_back(a);
      around.push_back(b);
    }
    std::sort(around.begin(), around.end());
    around.erase(std::unique(around.begin(), around.end()), around.end());
    const auto local = [&](int32_t v) {
      return static_cast<int32_t>(std::lower_bound(around.begin(), around.end(), v) - around.begin());
    };
    UnionFind fan(around.size());
    for (const auto& [a, b] : opposite) fan.unite(local(a), local(b));
    if (!fan.one_set()) return false;
  }
  return true;
}

bool plan_edge_contraction(const TetTopology& topology, const std::vector<Vec3>& x, const std::vector<VertexRole>& roles,
                           const std::vector<uint8_t>& pending, const ConstraintFn& target, int32_t gone, int32_t kept,
                           ContractionPlan& plan) {
  plan = ContractionPlan{};
  plan.gone = gone;
  plan.kept = kept;
  if (gone == kept || roles[at(gone)] == VertexRole::fixed) return false;
  std::vector<int32_t> kept_star;
  topology.star(gone, plan.removed);
  topology.star(kept, kept_star);
  const auto edge_tet = std::find_if(plan.removed.begin(), plan.removed.end(),
                                     [&](int32_t t) { return contains(topology.tet(t), kept); });
  if (edge_tet == plan.removed.end()) return false;

  const StarFacts g = facts_of(topology, gone, plan.removed);
  const StarFacts k = facts_of(topology, kept, kept_star);
  if (!std::includes(k.labels.begin(), k.labels.end(), g.labels.begin(), g.labels.end())) return false;
  if (g.hull && !k.hull) return false;
  if (g.surface) {
    const VertexRole rg = roles[at(gone)], rk = roles[at(kept)];
    if (rg == VertexRole::free || !target) return false;
    if (rk == VertexRole::free || (rg == VertexRole::curve && rk == VertexRole::surface)) return false;
    EdgeRing ring;
    topology.ring(gone, kept, *edge_tet, ring);
    if (ring.kind == RingKind::closed) return false;  // the edge leaves the surface
    // Where kept is (or, pending, will be) must lie on gone's target.
    const Vec3 place = pending[at(kept)] != 0 ? target(kept, x[at(kept)]).closest : x[at(kept)];
    const double length = norm(x[at(kept)] - x[at(gone)]);
    if (norm(target(gone, place).closest - place) > 1e-6 * length) return false;
  }

  const QualityWeights angles_only{0.0, 0.0};
  std::vector<int32_t> w_star;
  for (const int32_t t : plan.removed) {
    const Tet& old = topology.tet(t);
    for (int i = 0; i < 4; ++i)
      if (old[static_cast<std::size_t>(i)] != gone && topology.neighbour(t, i) == kNoTet) {
        const Face f = face_of(old, i);
        plan.old_hull.push_back(f);
        if (!contains(old, kept)) {
          Face moved = f;
          std::replace(moved.begin(), moved.end(), gone, kept);
          plan.new_hull.push_back(sorted(moved));
        }
      }
    if (contains(old, kept)) {
      // A tet of the edge whose face opposite `kept` lies on the hull while its face opposite
      // `gone` does not: merging would expose that inner face as hull, which a contraction does
      // not do (the hull only loses the faces of the edge). cow --tolerance 0.5% met one.
      const int ik = static_cast<int>(std::find(old.begin(), old.end(), kept) - old.begin());
      const int ig = static_cast<int>(std::find(old.begin(), old.end(), gone) - old.begin());
      if (topology.neighbour(t, ik) == kNoTet && topology.neighbour(t, ig) != kNoTet) return false;
      // Its two other corners must keep a tet: a corner in tets of the edge only would be lost
      // (an ear on the hull; saltdome -l 13 with the grid's diamonds flipped met one).
      for (const int32_t w : old) {
        if (w == gone || w == kept) continue;
        topology.star(w, w_star);
        if (std::all_of(w_star.begin(), w_star.end(), [&](int32_t s) { return contains(topology.tet(s), gone) && contains(topology.tet(s), kept); }))
          return false;
      }
      continue;
    }
    Tet merged = old;
    std::replace(merged.begin(), merged.end(), gone, kept);
    const std::array<Vec3, 4> p{x[at(merged[0])], x[at(merged[1])], x[at(merged[2])], x[at(merged[3])]};
    if (tet_quality(p, angles_only) == kInvalidQuality) return false;
    plan.added.push_back(merged);
    plan.labels.push_back(topology.label(t));
  }

  // The link of `kept` afterwards: the faces opposite it in its tets that stay and in the new
  // ones. Refused where a moved hull face (it holds `kept`) is already a face of a tet of
  // kept's that stays: the two tets would share it with the hull on both sides, a crack the
  // topology cannot hold (cow -e 1% with a slightly different compression met one, and a
  // later contraction found a cavity face uncovered). The link does not show it: the two
  // link triangles meet at one edge like neighbours.
  std::vector<Face> link;
  for (const int32_t t : kept_star) {
    const Tet& s = topology.tet(t);
    if (contains(s, gone)) continue;
    const int opposite_kept = static_cast<int>(std::find(s.begin(), s.end(), kept) - s.begin());
    for (int i = 0; i < 4 && !plan.new_hull.empty(); ++i)
      if (i != opposite_kept &&
          std::find(plan.new_hull.begin(), plan.new_hull.end(), face_of(s, i)) != plan.new_hull.end())
        return false;
    link.push_back(face_of(s, opposite_kept));
  }
  for (const Tet& s : plan.added)
    link.push_back(face_of(s, static_cast<int>(std::find(s.begin(), s.end(), kept) - s.begin())));
  return sphere_or_disk(link);
}

}  // namespace tetpress::improve_detail
