// Internal: a binary bounding-volume hierarchy over triangles (median split on centroids),
// shared by the winding numbers, the self-intersection search and the BVH distance variant.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "tetpress/geometry.hpp"

namespace tetpress::detail {

struct Bvh {
  struct Node {
    Box3 box;                 // bounds of the node's triangles
    int32_t first_child = -1;  // -1: leaf; else children first_child and first_child + 1
    int32_t begin = 0;        // leaf: range [begin, end) of `order`; inner: the whole subtree
    int32_t end = 0;
  };
  std::vector<Node> nodes;     // nodes[0] is the root (when there is a triangle)
  std::vector<int32_t> order;  // triangle indices, every subtree contiguous
};

// Build over triangle boxes; leaves hold at most leaf_size triangles (>= 1).
Bvh build_bvh(std::span<const Box3> boxes, int leaf_size);

}  // namespace tetpress::detail
