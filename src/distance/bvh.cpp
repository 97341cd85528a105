// Internal: median-split BVH construction over triangle bounding boxes.
// Deterministic: the split is an nth_element on (centroid, index), a total order.
#include "distance/bvh.hpp"

#include <algorithm>
#include <numeric>

namespace tetpress::detail {
namespace {

struct Builder {
  std::span<const Box3> boxes;
  std::vector<Vec3> centroids;
  int leaf_size;
  Bvh bvh;

  void build(int32_t node, int32_t begin, int32_t end) {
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
    const auto child = static_cast<int32_t>(bvh.nodes.size());
    bvh.nodes[node].first_child = child;
    bvh.nodes.resize(bvh.nodes.size() + 2);
    build(child, begin, mid);
    build(child + 1, mid, end);
  }
};

}  // namespace

Bvh build_bvh(std::span<const Box3> boxes, int leaf_size) {
  Builder b{boxes, {}, std::max(1, leaf_size), {}};
  b.centroids.reserve(boxes.size());
  for (const Box3& box : boxes) b.centroids.push_back(box.center());
  b.bvh.order.resize(boxes.size());
  std::iota(b.bvh.order.begin(), b.bvh.order.end(), 0);
  if (boxes.empty()) return {};
  b.bvh.nodes.reserve(4 * boxes.size() / static_cast<std::size_t>(b.leaf_size) + 2);
  b.bvh.nodes.resize(1);
  b.build(0, 0, static_cast<int32_t>(boxes.size()));
  return std::move(b.bvh);
}

}  // namespace tetpress::detail
