// BoundaryDistance: the paper's octree (or a BVH) over the boundary triangles, branch-and-bound
// nearest-point queries, radius-limited queries, and the side of a point by pseudo-normals.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include <tbb/parallel_sort.h>

#include "distance/box_overlap.hpp"
#include "distance/bvh.hpp"
#include "distance/model_check.hpp"
#include "tetpress/distance.hpp"
#include "tetpress/edge_key.hpp"

namespace tetpress {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

struct OctNode {
  int32_t first_child = -1;  // -1: leaf; else 8 consecutive children, octant bit i = axis i high
  int32_t begin = 0;         // leaf: range [begin, end) of leaf_triangles
  int32_t end = 0;
  uint64_t pairs = 0;  // bit min(pair, 63) set when a triangle of that pair lies below
};

struct RegionNormal {
  int32_t region = 0;
  Vec3 normal;  // outward pseudo-normal of `region`'s boundary at the feature
};

struct Candidate {  // best so far in a nearest search
  double d2 = inf;
  int32_t triangle = -1;
  PointTriangleResult r;
};

double farthest_squared(const Vec3& p, const Vec3& lo, const Vec3& hi) { return Box3{lo, hi}.farthest_squared_distance(p); }

double corner_angle(const Vec3& a, const Vec3& b, const Vec3& c) {  // angle at a
  const Vec3 u = b - a;
  const Vec3 v = c - a;
  return std::atan2(norm(cross(u, v)), dot(u, v));
}

}  // namespace

struct BoundaryDistance::Impl {
  DistanceParams params;
  std::vector<Vec3> vertices;
  std::vector<Triangle> triangles;
  std::vector<RegionPair> regions;
  std::vector<std::array<Vec3, 3>> corners;
  std::vector<Vec3> unit_normal;
  std::vector<int32_t> triangle_pair;               // index into pairs
  std::vector<std::pair<int32_t, int32_t>> pairs;   // sorted unordered region pairs (min, max)
  // Octree.
  Vec3 root_center;
  double root_half = 0.0;
  std::vector<OctNode> nodes;
  std::vector<int32_t> leaf_triangles;
  int32_t depth = 0;
  // BVH variant.
  detail::Bvh bvh;
  std::vector<uint64_t> bvh_pairs;
  // Pseudo-normals per (edge, region) and (vertex, region), CSR.
  std::vector<int32_t> triangle_edge;  // 3 per triangle: edge k = corners k, k+1
  std::vector<int32_t> edge_offsets;
  std::vector<RegionNormal> edge_normals;
  std::vector<int32_t> vertex_offsets;
  std::vector<RegionNormal> vertex_normals;
  // Vertex -> incident triangles, CSR.
  std::vector<int32_t> vt_offsets;
  std::vector<int32_t> vt_triangles;
  std::optional<WindingNumbers> winding;  // only with params.sides and params.winding_numbers

  Impl(const BoundaryModel& model, const DistanceParams& p) : params(p) {
    if (p.sides && p.winding_numbers) winding.emplace(model, p.winding);
  }
  void require_sides(const char* query) const {
    if (!params.sides) throw std::logic_error(std::string("BoundaryDistance::") + query + ": built without sides");
  }
  void require_winding(const char* query) const {
    require_sides(query);
    if (!winding)
      throw std::logic_error(std::string("BoundaryDistance::") + query + ": built without winding numbers");
  }

  static uint64_t pair_bit(int32_t pair) { return uint64_t{1} << std::min(pair, 63); }

  void build_octree_node(int32_t node, const Vec3& c, double h, int32_t d,
                         const std::vector<int32_t>& tris) {
    depth = std::max(depth, d);
    uint64_t mask = 0;
    if (static_cast<int>(tris.size()) <= params.max_leaf_triangles || d >= params.max_depth) {
      nodes[node].begin = static_cast<int32_t>(leaf_triangles.size());
      for (const int32_t t : tris) {
        leaf_triangles.push_back(t);
        mask |= pair_bit(triangle_pair[t]);
      }
      nodes[node].end = static_cast<int32_t>(leaf_triangles.size());
      nodes[node].pairs = mask;
      return;
    }
    const auto first = static_cast<int32_t>(nodes.size());
    nodes[node].first_child = first;
    nodes.resize(nodes.size() + 8);
    std::vector<int32_t> sub;
    for (int o = 0; o < 8; ++o) {
      const double q = 0.5 * h;
      const Vec3 cc{c.x + ((o & 1) ? q : -q), c.y + ((o & 2) ? q : -q), c.z + ((o & 4) ? q : -q)};
      sub.clear();
      for (const int32_t t : tris) {
        const auto& v = corners[t];
        if (detail::triangle_box_overlap(cc, q, v[0], v[1], v[2])) sub.push_back(t);
      }
      build_octree_node(first + o, cc, q, d + 1, sub);
      mask |= nodes[first + o].pairs;
    }
    nodes[node].pairs = mask;
  }

  void build_pseudo_normals() {
    const std::size_t n = triangles.size();
    // Edges: sort the 3n slots by their (min, max) vertex key.
    std::vector<std::pair<uint64_t, int32_t>> slots(3 * n);
    for (std::size_t t = 0; t < n; ++t) {
      for (int k = 0; k < 3; ++k) {
        const uint64_t key = edge_key(triangles[t][k], triangles[t][(k + 1) % 3]);
        slots[3 * t + k] = {key, static_cast<int32_t>(3 * t + k)};
      }
    }
    tbb::parallel_sort(slots.begin(), slots.end());  // a total order (slots differ): the same result
    triangle_edge.assign(3 * n, -1);
    edge_offsets.clear();
    edge_normals.clear();
    auto add = [](std::vector<RegionNormal>& out, std::size_t from, int32_t region, Vec3 v) {
      for (std::size_t i = from; i < out.size(); ++i) {
        if (out[i].region == region) {
          out[i].normal += v;
          return;
        }
      }
      out.push_back({region, v});
    };
    for (std::size_t i = 0; i < slots.size();) {
      std::size_t j = i;
      const auto edge = static_cast<int32_t>(edge_offsets.size());
      const std::size_t start = edge_normals.size();
      edge_offsets.push_back(static_cast<int32_t>(start));
      while (j < slots.size() && slots[j].first == slots[i].first) {
        const int32_t t = slots[j].second / 3;
        triangle_edge[slots[j].second] = edge;
        add(edge_normals, start, regions[t].from, unit_normal[t]);
        add(edge_normals, start, regions[t].to, -unit_normal[t]);
        ++j;
      }
      i = j;
    }
    edge_offsets.push_back(static_cast<int32_t>(edge_normals.size()));
    // Vertex -> triangles.
    vt_offsets.assign(vertices.size() + 1, 0);
    for (const auto& tri : triangles) {
      for (const int32_t v : tri) ++vt_offsets[v + 1];
    }
    for (std::size_t v = 0; v < vertices.size(); ++v) vt_offsets[v + 1] += vt_offsets[v];
    vt_triangles.resize(3 * n);
    std::vector<int32_t> fill(vt_offsets.begin(), vt_offsets.end() - 1);
    for (std::size_t t = 0; t < n; ++t) {
      for (const int32_t v : triangles[t]) vt_triangles[fill[v]++] = static_cast<int32_t>(t);
    }
    // Angle-weighted vertex pseudo-normals per region.
    vertex_offsets.assign(vertices.size() + 1, 0);
    vertex_normals.clear();
    for (std::size_t v = 0; v < vertices.size(); ++v) {
      const std::size_t start = vertex_normals.size();
      vertex_offsets[v] = static_cast<int32_t>(start);
      for (int32_t i = vt_offsets[v]; i < vt_offsets[v + 1]; ++i) {
        const int32_t t = vt_triangles[i];
        const Vec3 an = corner_weighted_normal(t, static_cast<int32_t>(v));
        add(vertex_normals, start, regions[t].from, an);
        add(vertex_normals, start, regions[t].to, -an);
      }
    }
    vertex_offsets[vertices.size()] = static_cast<int32_t>(vertex_normals.size());
  }

  Vec3 corner_weighted_normal(int32_t t, int32_t v) const {
    const auto& tri = triangles[t];
    const int k = tri[0] == v ? 0 : (tri[1] == v ? 1 : 2);
    const double angle = corner_angle(vertices[tri[k]], vertices[tri[(k + 1) % 3]],
                                      vertices[tri[(k + 2) % 3]]);
    return angle * unit_normal[t];
  }

  // The region containing p, from the pseudo-normals at the closest feature; -1 if ambiguous.
  int32_t side(const Vec3& p, int32_t t, const PointTriangleResult& r) const {
    const Vec3 d = p - r.closest;
    if (r.feature.kind == FeatureKind::face) {
      const double s = dot(d, unit_normal[t]);
      return s > 0.0 ? regions[t].to : (s < 0.0 ? regions[t].from : -1);
    }
    const RegionNormal* b = nullptr;
    const RegionNormal* e = nullptr;
    if (r.feature.kind == FeatureKind::edge) {
      const int32_t edge = triangle_edge[3 * t + r.feature.index];
      b = edge_normals.data() + edge_offsets[edge];
      e = edge_normals.data() + edge_offsets[edge + 1];
    } else {
      const int32_t v = triangles[t][r.feature.index];
      b = vertex_normals.data() + vertex_offsets[v];
      e = vertex_normals.data() + vertex_offsets[v + 1];
    }
    int32_t found = -1;
    int count = 0;
    for (; b != e; ++b) {
      if (dot(d, b->normal) < 0.0) {
        found = b->region;
        ++count;
      }
    }
    return count == 1 ? found : -1;
  }

  // Side of the {a, b} interface (a or b, -1 on it) at the closest feature of triangle t.
  int32_t interface_side(const Vec3& p, int32_t t, const PointTriangleResult& r, int32_t a,
                         int32_t pair) const {
    const Vec3 d = p - r.closest;
    auto oriented = [&](int32_t u) {  // normal of u oriented from region a
      return regions[u].from == a ? unit_normal[u] : -unit_normal[u];
    };
    Vec3 nrm;
    if (r.feature.kind == FeatureKind::face) {
      nrm = oriented(t);
    } else {
      const int32_t v = triangles[t][r.feature.index];
      const int32_t w = triangles[t][(r.feature.index + 1) % 3];
      for (int32_t i = vt_offsets[v]; i < vt_offsets[v + 1]; ++i) {
        const int32_t u = vt_triangles[i];
        if (triangle_pair[u] != pair) continue;
        if (r.feature.kind == FeatureKind::edge) {
          const auto& tri = triangles[u];
          if (tri[0] == w || tri[1] == w || tri[2] == w) nrm += oriented(u);
        } else {
          nrm += (regions[u].from == a ? 1.0 : -1.0) * corner_weighted_normal(u, v);
        }
      }
    }
    const double s = dot(d, nrm);
    const auto& pr = pairs[pair];
    const int32_t other = pr.first == a ? pr.second : pr.first;
    return s > 0.0 ? other : (s < 0.0 ? a : -1);
  }

  void test_leaf_triangle(const Vec3& p, int32_t t, Candidate& best) const {
    const auto& v = corners[t];
    const PointTriangleResult r = closest_point_on_triangle(p, v[0], v[1], v[2]);
    if (r.squared_distance < best.d2 || (r.squared_distance == best.d2 && t < best.triangle)) {
      best.d2 = r.squared_distance;
      best.triangle = t;
      best.r = r;
    }
  }

  // The search's first candidate: triangle `hint` where it is one (of the pair). The result
  // does not depend on it (the least (distance, index) over all triangles either way); a
  // near one prunes the search sooner.
  Candidate seed(const Vec3& p, int32_t pair, int32_t hint) const {
    Candidate best;
    if (hint >= 0 && static_cast<std::size_t>(hint) < corners.size() &&
        (pair < 0 || triangle_pair[hint] == pair))
      test_leaf_triangle(p, hint, best);
    return best;
  }

  // Branch and bound; pair < 0: every triangle, else only triangles of that pair.
  Candidate search_octree(const Vec3& p, int32_t pair, int32_t hint) const {
    Candidate best = seed(p, pair, hint);
    if (nodes.empty()) return best;
    const uint64_t want = pair < 0 ? ~uint64_t{0} : pair_bit(pair);
    if ((nodes[0].pairs & want) == 0) return best;
    struct Entry {
      int32_t node;
      double d2;
      Vec3 c;
      double h;
    };
    Entry stack[8 * 40];
    int top = 0;
    const Vec3 rh{root_half, root_half, root_half};
    stack[top++] = {0, Box3{root_center - rh, root_center + rh}.squared_distance(p), root_center,
                    root_half};
    while (top > 0) {
      const Entry e = stack[--top];
      if (e.d2 > best.d2) continue;
      const OctNode& node = nodes[e.node];
      if (node.first_child < 0) {
        for (int32_t i = node.begin; i < node.end; ++i) {
          const int32_t t = leaf_triangles[i];
          if (pair >= 0 && triangle_pair[t] != pair) continue;
          test_leaf_triangle(p, t, best);
        }
        continue;
      }
      Entry kids[8];
      int nk = 0;
      const double q = 0.5 * e.h;
      for (int o = 0; o < 8; ++o) {
        const int32_t child = node.first_child + o;
        if ((nodes[child].pairs & want) == 0) continue;
        const Vec3 cc{e.c.x + ((o & 1) ? q : -q), e.c.y + ((o & 2) ? q : -q),
                      e.c.z + ((o & 4) ? q : -q)};
        double d2 = 0.0;
        for (int axis = 0; axis < 3; ++axis) {
          const double g = std::max(std::abs(p[axis] - cc[axis]) - q, 0.0);
          d2 += g * g;
        }
        if (d2 > best.d2) continue;
        // Insertion by descending distance so that the nearest is pushed last.
        int k = nk++;
        while (k > 0 && kids[k - 1].d2 < d2) {
          kids[k] = kids[k - 1];
          --k;
        }
        kids[k] = {child, d2, cc, q};
      }
      for (int k = 0; k < nk; ++k) stack[top++] = kids[k];
    }
    return best;
  }

  Candidate search_bvh(const Vec3& p, int32_t pair, int32_t hint) const {
    Candidate best = seed(p, pair, hint);
    if (bvh.nodes.empty()) return best;
    const uint64_t want = pair < 0 ? ~uint64_t{0} : pair_bit(pair);
    struct Entry {
      int32_t node;
      double d2;
    };
    Entry stack[128];
    int top = 0;
    stack[top++] = {0, bvh.nodes[0].box.squared_distance(p)};
    while (top > 0) {
      const Entry e = stack[--top];
      if (e.d2 > best.d2) continue;
      const auto& node = bvh.nodes[e.node];
      if (node.first_child < 0) {
        for (int32_t i = node.begin; i < node.end; ++i) {
          const int32_t t = bvh.order[i];
          if (pair >= 0 && triangle_pair[t] != pair) continue;
          test_leaf_triangle(p, t, best);
        }
        continue;
      }
      const int32_t c0 = node.first_child;
      const int32_t c1 = c0 + 1;
      const bool u0 = (bvh_pairs[c0] & want) != 0;
      const bool u1 = (bvh_pairs[c1] & want) != 0;
      const double d0 = u0 ? bvh.nodes[c0].box.squared_distance(p) : inf;
      const double d1 = u1 ? bvh.nodes[c1].box.squared_distance(p) : inf;
      if (d0 <= d1) {
        if (d1 <= best.d2) stack[top++] = {c1, d1};
        if (d0 <= best.d2) stack[top++] = {c0, d0};
      } else {
        if (d0 <= best.d2) stack[top++] = {c0, d0};
        if (d1 <= best.d2) stack[top++] = {c1, d1};
      }
    }
    return best;
  }

  Candidate search(const Vec3& p, int32_t pair, int32_t hint = -1) const {
    return params.structure == DistanceStructure::bvh ? search_bvh(p, pair, hint)
                                                      : search_octree(p, pair, hint);
  }

  // The any_within searches take two filters: `node_ok(node)` (false: no triangle below the
  // node counts) and `triangle_ok(t)`; without them every triangle counts.
  static constexpr auto kEvery = [](int32_t) { return true; };

  // The first listed triangle within sqrt(r2) of p that triangle_ok accepts, or -1.
  template <class TriangleOk>
  int32_t within_leaf(const Vec3& p, double r2, const int32_t* b, const int32_t* e,
                      const TriangleOk& triangle_ok) const {
    for (; b != e; ++b) {
      if (!triangle_ok(*b)) continue;
      if (within(p, r2, *b)) return *b;
    }
    return -1;
  }
  bool within(const Vec3& p, double r2, int32_t t) const {
    const auto& v = corners[static_cast<std::size_t>(t)];
    return closest_point_on_triangle(p, v[0], v[1], v[2]).squared_distance <= r2;
  }

  template <class NodeOk, class TriangleOk>
  bool any_within_octree(const Vec3& p, double radius, const NodeOk& node_ok,
                         const TriangleOk& triangle_ok) const {
    if (nodes.empty() || nodes[0].pairs == 0 || !node_ok(0)) return false;
    const double r2 = radius * radius;
    struct Entry {
      int32_t node;
      Vec3 c;
      double h;
    };
    Entry stack[8 * 40];
    int top = 0;
    stack[top++] = {0, root_center, root_half};
    while (top > 0) {
      const Entry e = stack[--top];
      const Vec3 hv{e.h, e.h, e.h};
      const Vec3 lo = e.c - hv;
      const Vec3 hi = e.c + hv;
      if (Box3{lo, hi}.squared_distance(p) > r2) continue;
      // Every triangle listed below meets the box: if all of the box is within the radius,
      // so is that triangle (1e-6 margin for the inflated overlap test).
      const double far = std::sqrt(farthest_squared(p, lo, hi)) + 1e-6 * e.h;
      if (far <= radius) return true;  // node_ok: some triangle below counts
      const OctNode& node = nodes[e.node];
      if (node.first_child < 0) {
        if (within_leaf(p, r2, leaf_triangles.data() + node.begin, leaf_triangles.data() + node.end,
                        triangle_ok) >= 0) {
          return true;
        }
        continue;
      }
      const double q = 0.5 * e.h;
      for (int o = 7; o >= 0; --o) {
        const int32_t child = node.first_child + o;
        if (nodes[child].pairs == 0 || !node_ok(child)) continue;
        stack[top++] = {child,
                        {e.c.x + ((o & 1) ? q : -q), e.c.y + ((o & 2) ? q : -q),
                         e.c.z + ((o & 4) ? q : -q)},
                        q};
      }
    }
    return false;
  }

  // A triangle that node_ok and triangle_ok accept within `radius` of p: its index, or
  // kUnnamed where a node's box lies within the radius (some accepted triangle below it is
  // within, but with the filters not one named here); -1 when there is none. Without filters
  // the answer is always a triangle.
  static constexpr int32_t kUnnamed = -2;
  template <class NodeOk, class TriangleOk>
  int32_t within_bvh(const Vec3& p, double radius, const NodeOk& node_ok, const TriangleOk& triangle_ok,
                     bool filtered) const {
    if (bvh.nodes.empty()) return -1;
    const double r2 = radius * radius;
    int32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const int32_t index = stack[--top];
      const auto& node = bvh.nodes[static_cast<std::size_t>(index)];
      if (!node_ok(index) || node.box.squared_distance(p) > r2) continue;
      if (farthest_squared(p, node.box.min, node.box.max) <= r2)
        return filtered ? kUnnamed : bvh.order[node.begin];
      if (node.first_child < 0) {
        const int32_t t =
            within_leaf(p, r2, bvh.order.data() + node.begin, bvh.order.data() + node.end, triangle_ok);
        if (t >= 0) return t;
        continue;
      }
      stack[top++] = node.first_child + 1;
      stack[top++] = node.first_child;
    }
    return -1;
  }
  template <class NodeOk, class TriangleOk>
  bool any_within_bvh(const Vec3& p, double radius, const NodeOk& node_ok,
                      const TriangleOk& triangle_ok) const {
    return within_bvh(p, radius, node_ok, triangle_ok, true) != -1;
  }
};

BoundaryDistance::BoundaryDistance(const BoundaryModel& model, const DistanceParams& params)
    : impl_(std::make_unique<Impl>(model, params)) {
  Impl& m = *impl_;
  detail::check_model(model);
  if (params.max_leaf_triangles < 1 || params.max_depth < 0 || params.max_depth > 32 ||
      !(params.root_growth >= 0.0)) {
    throw InvalidInput("distance parameters: max_leaf_triangles >= 1, max_depth in [0, 32], "
                       "root_growth >= 0 required");
  }
  if (params.sides) m.vertices = model.vertices;  // the corners below are all the rest needs
  m.triangles = model.triangles;
  m.regions = model.triangle_regions;
  const std::size_t n = m.triangles.size();
  m.corners.resize(n);
  m.unit_normal.resize(n);
  m.triangle_pair.resize(n);
  Box3 bbox;
  for (std::size_t t = 0; t < n; ++t) {
    const auto& tri = m.triangles[t];
    m.corners[t] = {model.vertices[tri[0]], model.vertices[tri[1]], model.vertices[tri[2]]};
    m.unit_normal[t] = normalized(triangle_area_vector(m.corners[t][0], m.corners[t][1],
                                                       m.corners[t][2]));
    for (const Vec3& v : m.corners[t]) bbox.extend(v);
    const auto rp = m.regions[t];
    m.pairs.emplace_back(std::min(rp.from, rp.to), std::max(rp.from, rp.to));
  }
  std::sort(m.pairs.begin(), m.pairs.end());
  m.pairs.erase(std::unique(m.pairs.begin(), m.pairs.end()), m.pairs.end());
  for (std::size_t t = 0; t < n; ++t) {
    const auto rp = m.regions[t];
    const std::pair<int32_t, int32_t> key{std::min(rp.from, rp.to), std::max(rp.from, rp.to)};
    m.triangle_pair[t] =
        static_cast<int32_t>(std::lower_bound(m.pairs.begin(), m.pairs.end(), key) - m.pairs.begin());
  }
  if (params.sides) m.build_pseudo_normals();
  if (n == 0) return;
  if (params.structure == DistanceStructure::octree) {
    const Vec3 s = bbox.size();
    const double side = std::max({s.x, s.y, s.z, 1e-300});
    m.root_center = bbox.center();
    m.root_half = 0.5 * side * (1.0 + 2.0 * params.root_growth);
    m.nodes.resize(1);
    std::vector<int32_t> all(n);
    for (std::size_t t = 0; t < n; ++t) all[t] = static_cast<int32_t>(t);
    m.build_octree_node(0, m.root_center, m.root_half, 0, all);
  } else {
    std::vector<Box3> boxes(n);
    for (std::size_t t = 0; t < n; ++t) {
      for (const Vec3& v : m.corners[t]) boxes[t].extend(v);
    }
    m.bvh = detail::build_bvh(boxes, params.bvh_leaf_triangles);
    m.bvh_pairs.assign(m.bvh.nodes.size(), 0);
    for (std::size_t k = m.bvh.nodes.size(); k-- > 0;) {  // children come after parents
      const auto& node = m.bvh.nodes[k];
      if (node.first_child < 0) {
        for (int32_t i = node.begin; i < node.end; ++i) {
          m.bvh_pairs[k] |= Impl::pair_bit(m.triangle_pair[m.bvh.order[i]]);
        }
      } else {
        m.bvh_pairs[k] = m.bvh_pairs[node.first_child] | m.bvh_pairs[node.first_child + 1];
      }
    }
  }
}

BoundaryDistance::~BoundaryDistance() = default;
BoundaryDistance::BoundaryDistance(BoundaryDistance&&) noexcept = default;
BoundaryDistance& BoundaryDistance::operator=(BoundaryDistance&&) noexcept = default;

NearestResult BoundaryDistance::nearest(const Vec3& p, int32_t hint) const {
  impl_->require_winding("nearest");
  NearestResult out = nearest_by_pseudo_normals(p, hint);
  if (out.triangle < 0) {
    out.region = 0;
  } else if (out.region < 0) {
    out.region = impl_->winding->region_of(p);
    out.region_from_winding = true;
  }
  return out;
}

NearestResult BoundaryDistance::nearest_by_pseudo_normals(const Vec3& p, int32_t hint) const {
  const Impl& m = *impl_;
  m.require_sides("nearest");
  const Candidate c = m.search(p, -1, hint);
  NearestResult out;
  out.distance = c.triangle < 0 ? inf : std::sqrt(c.d2);
  out.closest = c.r.closest;
  out.triangle = c.triangle;
  out.feature = c.r.feature;
  out.region = c.triangle < 0 ? -1 : m.side(p, c.triangle, c.r);
  return out;
}

NearestResult BoundaryDistance::closest(const Vec3& p, int32_t hint) const {
  const Candidate c = impl_->search(p, -1, hint);
  NearestResult out;
  out.distance = c.triangle < 0 ? inf : std::sqrt(c.d2);
  out.closest = c.r.closest;
  out.triangle = c.triangle;
  out.feature = c.r.feature;
  out.region = -1;
  return out;
}

namespace {
// The index of the unordered region pair {a, b} in `pairs` (sorted), -1 when no triangle has it.
int32_t pair_index(const std::vector<std::pair<int32_t, int32_t>>& pairs, int32_t a, int32_t b) {
  const std::pair<int32_t, int32_t> key{std::min(a, b), std::max(a, b)};
  const auto it = std::lower_bound(pairs.begin(), pairs.end(), key);
  return it == pairs.end() || *it != key ? -1 : static_cast<int32_t>(it - pairs.begin());
}
}  // namespace

NearestResult BoundaryDistance::closest_between(const Vec3& p, int32_t a, int32_t b, int32_t hint) const {
  const Impl& m = *impl_;
  NearestResult out;
  out.distance = inf;
  out.region = -1;
  const int32_t pair = pair_index(m.pairs, a, b);
  if (pair < 0) return out;
  const Candidate c = m.search(p, pair, hint);
  if (c.triangle < 0) return out;
  out.distance = std::sqrt(c.d2);
  out.closest = c.r.closest;
  out.triangle = c.triangle;
  out.feature = c.r.feature;
  return out;
}

NearestResult BoundaryDistance::nearest_between(const Vec3& p, int32_t a, int32_t b, int32_t hint) const {
  const Impl& m = *impl_;
  m.require_sides("nearest_between");
  NearestResult out;
  out.distance = inf;
  out.region = -1;
  const int32_t pair = pair_index(m.pairs, a, b);
  if (pair < 0) return out;
  const Candidate c = m.search(p, pair, hint);
  if (c.triangle < 0) return out;
  out.distance = std::sqrt(c.d2);
  out.closest = c.r.closest;
  out.triangle = c.triangle;
  out.feature = c.r.feature;
  out.region = m.interface_side(p, c.triangle, c.r, a, pair);
  return out;
}

bool BoundaryDistance::any_within(const Vec3& p, double radius) const {
  if (!(radius >= 0.0)) return false;
  return impl_->params.structure == DistanceStructure::bvh
             ? impl_->any_within_bvh(p, radius, Impl::kEvery, Impl::kEvery)
             : impl_->any_within_octree(p, radius, Impl::kEvery, Impl::kEvery);
}

bool BoundaryDistance::any_within(const Vec3& p, double radius, int32_t& witness) const {
  if (!(radius >= 0.0)) return false;
  const Impl& m = *impl_;
  const double r2 = radius * radius;
  if (witness >= 0 && static_cast<std::size_t>(witness) < m.corners.size() && m.within(p, r2, witness))
    return true;
  if (m.params.structure != DistanceStructure::bvh)
    return m.any_within_octree(p, radius, Impl::kEvery, Impl::kEvery);
  const int32_t found = m.within_bvh(p, radius, Impl::kEvery, Impl::kEvery, false);
  if (found < 0) return false;
  witness = found;
  return true;
}

void BoundaryDistance::triangles_near(const Vec3& p, double radius, int32_t a, int32_t b,
                                      std::vector<int32_t>& out) const {
  const Impl& m = *impl_;
  if (!(radius >= 0.0)) return;
  const int32_t pair = a < 0 ? -1 : pair_index(m.pairs, a, b);
  if (a >= 0 && pair < 0) return;
  const std::size_t first = out.size();
  const double r2 = radius * radius;
  const auto take = [&](int32_t t) {
    if (pair >= 0 && m.triangle_pair[static_cast<std::size_t>(t)] != pair) return;
    Box3 box;
    for (const Vec3& v : m.corners[static_cast<std::size_t>(t)]) box.extend(v);
    if (box.squared_distance(p) <= r2) out.push_back(t);
  };
  const uint64_t want = pair < 0 ? ~uint64_t{0} : Impl::pair_bit(pair);
  if (m.params.structure == DistanceStructure::bvh) {
    if (m.bvh.nodes.empty()) return;
    int32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const int32_t index = stack[--top];
      const auto& node = m.bvh.nodes[static_cast<std::size_t>(index)];
      if ((m.bvh_pairs[static_cast<std::size_t>(index)] & want) == 0 || node.box.squared_distance(p) > r2)
        continue;
      if (node.first_child < 0) {
        for (int32_t i = node.begin; i < node.end; ++i) take(m.bvh.order[static_cast<std::size_t>(i)]);
        continue;
      }
      stack[top++] = node.first_child + 1;
      stack[top++] = node.first_child;
    }
  } else {
    if (m.nodes.empty()) return;
    struct Entry {
      int32_t node;
      Vec3 c;
      double h;
    };
    std::vector<Entry> stack{{0, m.root_center, m.root_half}};
    while (!stack.empty()) {
      const Entry e = stack.back();
      stack.pop_back();
      const OctNode& node = m.nodes[static_cast<std::size_t>(e.node)];
      const Vec3 hv{e.h, e.h, e.h};
      if ((node.pairs & want) == 0 || Box3{e.c - hv, e.c + hv}.squared_distance(p) > r2) continue;
      if (node.first_child < 0) {
        for (int32_t i = node.begin; i < node.end; ++i) take(m.leaf_triangles[static_cast<std::size_t>(i)]);
        continue;
      }
      const double q = 0.5 * e.h;
      for (int o = 0; o < 8; ++o)
        stack.push_back({node.first_child + o,
                         {e.c.x + ((o & 1) ? q : -q), e.c.y + ((o & 2) ? q : -q), e.c.z + ((o & 4) ? q : -q)},
                         q});
    }
  }
  // The BVH lists each triangle once, the octree in every leaf it meets.
  std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
  out.erase(std::unique(out.begin() + static_cast<std::ptrdiff_t>(first), out.end()), out.end());
}

TriangleMinima BoundaryDistance::minima(std::vector<double> values) const {
  const Impl& m = *impl_;
  if (values.size() != m.triangles.size())
    throw std::invalid_argument("minima: " + std::to_string(values.size()) + " values for " +
                                std::to_string(m.triangles.size()) + " triangles");
  TriangleMinima out;
  constexpr double kNone = std::numeric_limits<double>::infinity();
  if (m.params.structure == DistanceStructure::bvh) {
    out.per_node.assign(m.bvh.nodes.size(), kNone);
    for (std::size_t k = 0; k < m.bvh.nodes.size(); ++k) {  // a node's range covers its subtree
      const auto& node = m.bvh.nodes[k];
      for (int32_t i = node.begin; i < node.end; ++i)
        out.per_node[k] = std::min(
            out.per_node[k], values[static_cast<std::size_t>(m.bvh.order[static_cast<std::size_t>(i)])]);
    }
  } else {
    out.per_node.assign(m.nodes.size(), kNone);
    const auto fill = [&](const auto& self, int32_t k) -> double {
      const OctNode& node = m.nodes[static_cast<std::size_t>(k)];
      double low = kNone;
      if (node.first_child < 0) {
        for (int32_t i = node.begin; i < node.end; ++i)
          low =
              std::min(low, values[static_cast<std::size_t>(m.leaf_triangles[static_cast<std::size_t>(i)])]);
      } else {
        for (int o = 0; o < 8; ++o) low = std::min(low, self(self, node.first_child + o));
      }
      return out.per_node[static_cast<std::size_t>(k)] = low;
    };
    if (!m.nodes.empty()) fill(fill, 0);
  }
  out.per_triangle = std::move(values);
  return out;
}

bool BoundaryDistance::any_within_below(const Vec3& p, double radius, const TriangleMinima& values,
                                        double below) const {
  if (!(radius >= 0.0)) return false;
  const auto node_ok = [&](int32_t k) { return values.per_node[static_cast<std::size_t>(k)] < below; };
  const auto triangle_ok = [&](int32_t t) {
    return values.per_triangle[static_cast<std::size_t>(t)] < below;
  };
  return impl_->params.structure == DistanceStructure::bvh
             ? impl_->any_within_bvh(p, radius, node_ok, triangle_ok)
             : impl_->any_within_octree(p, radius, node_ok, triangle_ok);
}

const WindingNumbers& BoundaryDistance::winding_numbers() const {
  impl_->require_winding("winding_numbers");
  return *impl_->winding;
}

DistanceStats BoundaryDistance::stats() const {
  const Impl& m = *impl_;
  DistanceStats s;
  s.region_pairs = static_cast<int32_t>(m.pairs.size());
  if (m.params.structure == DistanceStructure::octree) {
    s.nodes = static_cast<int64_t>(m.nodes.size());
    for (const auto& node : m.nodes) s.leaves += node.first_child < 0 ? 1 : 0;
    s.leaf_references = static_cast<int64_t>(m.leaf_triangles.size());
    s.depth = m.depth;
  } else {
    s.nodes = static_cast<int64_t>(m.bvh.nodes.size());
    for (const auto& node : m.bvh.nodes) s.leaves += node.first_child < 0 ? 1 : 0;
    s.leaf_references = static_cast<int64_t>(m.bvh.order.size());
  }
  return s;
}

}  // namespace tetpress
