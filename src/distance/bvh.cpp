// Internal: median-split BVH construction over triangle bounding boxes, subtrees in parallel.
// Deterministic: the split is an nth_element on (centroid, index), a total order, and every
// subtree writes its nodes at offsets fixed by the triangle counts alone, so the node array is
// the same for any thread count (and the same as a sequential depth-first build).
#include "distance/bvh.hpp"

#include <algorithm>
#include <map>
#include <numeric>

#include <tbb/parallel_invoke.h>

namespace tetpress::detail {
namespace {

// Subtrees with fewer triangles than this are built by one thread.
constexpr int32_t kParallelTriangles = 8192;

struct Builder {
  std::span<const Box3> boxes;
  std::vector<Vec3> centroids;
  int leaf_size;
  Bvh bvh;
  std::map<int32_t, int32_t> below;  // triangle count -> nodes a subtree of that many adds below its root

  // The nodes added below a subtree root of n triangles (its two children and theirs, ...).
  int32_t nodes_below(int32_t n) {
    if (n <= leaf_size) return 0;
    if (const auto it = below.find(n); it != below.end()) return it->second;
    const int32_t half = n / 2;
    const int32_t count = 2 + nodes_below(half) + nodes_below(n - half);
    below.emplace(n, count);
    return count;
  }

  // Builds node `node` over order[begin, end); its descendants go to nodes[next ...] in
  // depth-first order: the two children at next and next + 1, then the left subtree, then the
  // right one. `below` is filled beforehand for every count that occurs (read-only here).
  void build(int32_t node, int32_t begin, int32_t end, int32_t next) {
    Box3 box;
    Box3 cbox;
    for (int32_t i = begin; i < end; ++i) {
      box.extend(boxes[bvh.order[i]]);
      cbox.extend(centroids[bvh.order[i]]);
    }
    bvh.nodes[node].box = box;
    bvh.nodes[node].begin = begin;
    bvh.nodes[node].end = end;
    if (end - begin <= leaf_size) return;
    const Vec3 ext = cbox.size();
    const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    const int32_t mid = begin + (end - begin) / 2;
    std::nth_element(bvh.order.begin() + begin, bvh.order.begin() + mid, bvh.order.begin() + end,
                     [&](int32_t a, int32_t b) {
                       const double ca = centroids[a][axis];
                       const double cb = centroids[b][axis];
                       return ca < cb || (ca == cb && a < b);
                     });
    bvh.nodes[node].first_child = next;
    const int32_t left_next = next + 2;
    const int32_t left = mid - begin;
    const int32_t right_next = left_next + (left <= leaf_size ? 0 : below.at(left));
    if (end - begin < kParallelTriangles) {
      build(next, begin, mid, left_next);
      build(next + 1, mid, end, right_next);
    } else {
      tbb::parallel_invoke([&] { build(next, begin, mid, left_next); },
                           [&] { build(next + 1, mid, end, right_next); });
    }
  }
};

}  // namespace

Bvh build_bvh(std::span<const Box3> boxes, int leaf_size) {
  Builder b{boxes, {}, std::max(1, leaf_size), {}, {}};
  if (boxes.empty()) return {};
  b.centroids.reserve(boxes.size());
  for (const Box3& box : boxes) b.centroids.push_back(box.center());
  b.bvh.order.resize(boxes.size());
  std::iota(b.bvh.order.begin(), b.bvh.order.end(), 0);
  const auto n = static_cast<int32_t>(boxes.size());
  b.bvh.nodes.resize(1 + static_cast<std::size_t>(b.nodes_below(n)));
  b.build(0, 0, n, 1);
  return std::move(b.bvh);
}

}  // namespace tetpress::detail
