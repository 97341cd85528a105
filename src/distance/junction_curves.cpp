// Junction segments and points of a multi-region boundary model, found from the region sets
// around each welded edge, and nearest-point queries through one BVH per region set.
#include "tetpress/junction_curves.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>

#include "distance/bvh.hpp"
#include "tetpress/edge_key.hpp"
#include "tetpress/errors.hpp"

namespace tetpress {
namespace {

bool lexicographic_less(const Vec3& a, const Vec3& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  return a.z < b.z;
}

// rep[v] = the lowest index of the vertices at v's position (for the referenced vertices;
// unreferenced ones map to themselves).
std::vector<int32_t> weld_vertices(const BoundaryModel& model) {
  const auto n = static_cast<int32_t>(model.vertices.size());
  std::vector<char> used(model.vertices.size(), 0);
  for (std::size_t t = 0; t < model.triangles.size(); ++t) {
    for (const int32_t v : model.triangles[t]) {
      if (v < 0 || v >= n) {
        throw InvalidInput(model.source + ": triangle " + std::to_string(t) + " has vertex index " +
                           std::to_string(v) + " out of range (" + std::to_string(n) +
                           " vertices)");
      }
      if (!is_finite(model.vertices[static_cast<std::size_t>(v)])) {
        throw InvalidInput(model.source + ": vertex " + std::to_string(v) +
                           " has a non-finite coordinate");
      }
      used[static_cast<std::size_t>(v)] = 1;
    }
  }
  std::vector<int32_t> order;
  for (int32_t v = 0; v < n; ++v) {
    if (used[static_cast<std::size_t>(v)]) order.push_back(v);
  }
  const auto& pos = model.vertices;
  std::sort(order.begin(), order.end(), [&](int32_t a, int32_t b) {
    const Vec3& pa = pos[static_cast<std::size_t>(a)];
    const Vec3& pb = pos[static_cast<std::size_t>(b)];
    if (lexicographic_less(pa, pb)) return true;
    if (lexicographic_less(pb, pa)) return false;
    return a < b;
  });
  std::vector<int32_t> rep(model.vertices.size());
  std::iota(rep.begin(), rep.end(), 0);
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i + 1;
    const Vec3& first = pos[static_cast<std::size_t>(order[i])];
    while (j < order.size() && pos[static_cast<std::size_t>(order[j])] == first) {
      rep[static_cast<std::size_t>(order[j])] = order[i];
      ++j;
    }
    i = j;
  }
  return rep;
}

bool is_subset(RegionMask s, RegionMask mask) { return (s & ~mask) == 0; }

}  // namespace

Vec3 closest_point_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = dot(ab, ab);
  if (!(len2 > 0.0)) return a;
  const double t = dot(p - a, ab);
  if (t <= 0.0) return a;
  if (t >= len2) return b;
  return a + (t / len2) * ab;
}

JunctionCurves::JunctionCurves(const BoundaryModel& model) {
  const std::vector<Vec3>& vertices = model.vertices;
  const std::vector<int32_t> rep = weld_vertices(model);
  if (model.triangle_regions.size() != model.triangles.size()) {
    throw InvalidInput(model.source + ": " + std::to_string(model.triangle_regions.size()) +
                       " region pairs for " + std::to_string(model.triangles.size()) +
                       " triangles");
  }
  for (const RegionPair& rp : model.triangle_regions) {
    if (region_bit(rp.from) == 0 || region_bit(rp.to) == 0) {
      supported_ = false;
      return;
    }
  }

  // Every triangle edge once per triangle: (edge_key, regions), then merged.
  std::vector<std::pair<uint64_t, RegionMask>> edges;
  edges.reserve(3 * model.triangles.size());
  for (std::size_t t = 0; t < model.triangles.size(); ++t) {
    const Triangle& tri = model.triangles[t];
    const RegionMask m = region_bit(model.triangle_regions[t].from) |
                         region_bit(model.triangle_regions[t].to);
    for (int k = 0; k < 3; ++k) {
      const int32_t u = rep[static_cast<std::size_t>(tri[static_cast<std::size_t>(k)])];
      const int32_t w = rep[static_cast<std::size_t>(tri[static_cast<std::size_t>((k + 1) % 3)])];
      if (u == w) continue;
      edges.emplace_back(edge_key(u, w), m);
    }
  }
  std::sort(edges.begin(), edges.end());
  for (std::size_t i = 0; i < edges.size();) {
    RegionMask m = 0;
    std::size_t j = i;
    for (; j < edges.size() && edges[j].first == edges[i].first; ++j) m |= edges[j].second;
    if (std::popcount(m) >= 3) {
      segment_vertices_.push_back({edge_lo(edges[i].first), edge_hi(edges[i].first)});
      segment_regions_.push_back(m);
    }
    i = j;
  }
  segment_sets_ = segment_regions_;
  std::sort(segment_sets_.begin(), segment_sets_.end());
  segment_sets_.erase(std::unique(segment_sets_.begin(), segment_sets_.end()),
                      segment_sets_.end());

  // Junction points: union of the incident segments' sets with >= 4 regions.
  std::vector<RegionMask> vertex_union(vertices.size(), 0);
  for (std::size_t s = 0; s < segment_count(); ++s) {
    for (const int32_t v : segment_vertices_[s]) {
      vertex_union[static_cast<std::size_t>(v)] |= segment_regions_[s];
    }
  }
  for (std::size_t v = 0; v < vertex_union.size(); ++v) {
    if (std::popcount(vertex_union[v]) >= 4) {
      point_vertex_.push_back(static_cast<int32_t>(v));
      point_regions_.push_back(vertex_union[v]);
    }
  }
  point_sets_ = point_regions_;
  std::sort(point_sets_.begin(), point_sets_.end());
  point_sets_.erase(std::unique(point_sets_.begin(), point_sets_.end()), point_sets_.end());

  std::vector<Vec3> a, b;
  a.reserve(segment_count());
  b.reserve(segment_count());
  for (const auto& sv : segment_vertices_) {
    a.push_back(vertices[static_cast<std::size_t>(sv[0])]);
    b.push_back(vertices[static_cast<std::size_t>(sv[1])]);
  }
  segment_forest_ = build_forest(segment_regions_, a, b);
  a.clear();
  for (const int32_t v : point_vertex_) a.push_back(vertices[static_cast<std::size_t>(v)]);
  point_forest_ = build_forest(point_regions_, a, a);
}

JunctionCurves::Forest JunctionCurves::build_forest(std::span<const RegionMask> masks,
                                                    std::span<const Vec3> a,
                                                    std::span<const Vec3> b) {
  constexpr int kLeafSize = 4;
  Forest forest;
  std::vector<int32_t> by_mask(masks.size());
  std::iota(by_mask.begin(), by_mask.end(), 0);
  std::stable_sort(by_mask.begin(), by_mask.end(),
                   [&](int32_t x, int32_t y) { return masks[static_cast<std::size_t>(x)] <
                                                      masks[static_cast<std::size_t>(y)]; });
  std::vector<Box3> boxes;
  for (std::size_t i = 0; i < by_mask.size();) {
    const RegionMask m = masks[static_cast<std::size_t>(by_mask[i])];
    std::size_t j = i;
    while (j < by_mask.size() && masks[static_cast<std::size_t>(by_mask[j])] == m) ++j;
    boxes.clear();
    for (std::size_t k = i; k < j; ++k) {
      const auto id = static_cast<std::size_t>(by_mask[k]);
      Box3 box;
      box.extend(a[id]);
      box.extend(b[id]);
      boxes.push_back(box);
    }
    const detail::Bvh bvh = detail::build_bvh(boxes, kLeafSize);
    const auto node_offset = static_cast<int32_t>(forest.nodes.size());
    const auto item_offset = static_cast<int32_t>(forest.items.size());
    for (const detail::Bvh::Node& n : bvh.nodes) {
      forest.nodes.push_back({n.box, n.first_child < 0 ? -1 : n.first_child + node_offset,
                              n.begin + item_offset, n.end + item_offset});
    }
    for (const int32_t local : bvh.order) {
      const auto id = by_mask[i + static_cast<std::size_t>(local)];
      forest.items.push_back(id);
      forest.a.push_back(a[static_cast<std::size_t>(id)]);
      forest.b.push_back(b[static_cast<std::size_t>(id)]);
    }
    forest.groups.push_back({m, node_offset});
    i = j;
  }
  return forest;
}

JunctionCurves::Hit JunctionCurves::search(const Forest& forest, const Vec3& p, RegionMask mask) {
  Hit best;
  // Median splits give depth <= log2(n) + 1, and the stack holds at most one entry per level
  // plus one, so 96 entries cover any count that fits int32_t.
  std::array<int32_t, 96> stack{};
  for (const Group& g : forest.groups) {
    if (!is_subset(g.mask, mask)) continue;
    if (forest.nodes[static_cast<std::size_t>(g.root)].box.squared_distance(p) >
        best.squared_distance) {
      continue;
    }
    std::size_t top = 0;
    stack[top++] = g.root;
    while (top > 0) {
      const Node& node = forest.nodes[static_cast<std::size_t>(stack[--top])];
      if (node.box.squared_distance(p) > best.squared_distance) continue;
      if (node.first_child < 0) {
        for (int32_t k = node.begin; k < node.end; ++k) {
          const auto slot = static_cast<std::size_t>(k);
          const Vec3 c = closest_point_on_segment(p, forest.a[slot], forest.b[slot]);
          const double d2 = squared_norm(p - c);
          const int32_t id = forest.items[slot];
          if (d2 < best.squared_distance || (d2 == best.squared_distance && id < best.id)) {
            best = {d2, c, id};
          }
        }
        continue;
      }
      const int32_t c0 = node.first_child;
      const int32_t c1 = node.first_child + 1;
      const double d0 = forest.nodes[static_cast<std::size_t>(c0)].box.squared_distance(p);
      const double d1 = forest.nodes[static_cast<std::size_t>(c1)].box.squared_distance(p);
      // Push the farther child first so that the nearer one is searched first.
      if (d0 <= d1) {
        if (d1 <= best.squared_distance) stack[top++] = c1;
        if (d0 <= best.squared_distance) stack[top++] = c0;
      } else {
        if (d0 <= best.squared_distance) stack[top++] = c0;
        if (d1 <= best.squared_distance) stack[top++] = c1;
      }
    }
  }
  return best;
}

JunctionNearest JunctionCurves::nearest(const Vec3& p, RegionMask mask) const {
  const Hit hit = search(segment_forest_, p, mask);
  JunctionNearest result;
  if (hit.id < 0) return result;
  result.distance = std::sqrt(hit.squared_distance);
  result.closest = hit.closest;
  result.segment = hit.id;
  result.regions = segment_regions_[static_cast<std::size_t>(hit.id)];
  return result;
}

JunctionPointNearest JunctionCurves::nearest_point(const Vec3& p, RegionMask mask) const {
  const Hit hit = search(point_forest_, p, mask);
  JunctionPointNearest result;
  if (hit.id < 0) return result;
  result.distance = std::sqrt(hit.squared_distance);
  result.closest = hit.closest;
  result.point = hit.id;
  result.vertex = point_vertex_[static_cast<std::size_t>(hit.id)];
  result.regions = point_regions_[static_cast<std::size_t>(hit.id)];
  return result;
}

}  // namespace tetpress
