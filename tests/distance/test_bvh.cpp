// Tests of the BVH build: structure (ranges, children, boxes, leaf sizes) and the same node
// array for one thread and for several (subtrees are built in parallel at fixed offsets).
#include <gtest/gtest.h>

#include <random>

#include <tbb/task_arena.h>

#include "distance/bvh.hpp"

namespace tetpress::detail {
namespace {

std::vector<Box3> random_boxes(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Box3> boxes(n);
  for (Box3& b : boxes) {
    const Vec3 c{u(rng), u(rng), u(rng)};
    b.extend(c);
    b.extend(c + Vec3{0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng)});
  }
  // Ties on every axis for some boxes (the index breaks them).
  for (std::size_t i = 0; i + 1 < n; i += 97) boxes[i + 1] = boxes[i];
  return boxes;
}

bool contains(const Box3& outer, const Box3& inner) {
  return outer.min.x <= inner.min.x && outer.min.y <= inner.min.y && outer.min.z <= inner.min.z &&
         outer.max.x >= inner.max.x && outer.max.y >= inner.max.y && outer.max.z >= inner.max.z;
}

TEST(Bvh, StructureHolds) {
  const std::vector<Box3> boxes = random_boxes(30011, 3);
  const Bvh bvh = build_bvh(boxes, 4);
  ASSERT_FALSE(bvh.nodes.empty());
  EXPECT_EQ(bvh.nodes[0].begin, 0);
  EXPECT_EQ(bvh.nodes[0].end, static_cast<int32_t>(boxes.size()));
  std::vector<int> seen(boxes.size(), 0);
  for (const int32_t t : bvh.order) ++seen[static_cast<std::size_t>(t)];
  for (const int s : seen) EXPECT_EQ(s, 1);
  std::vector<int> parents(bvh.nodes.size(), 0);
  for (std::size_t k = 0; k < bvh.nodes.size(); ++k) {
    const auto& node = bvh.nodes[k];
    for (int32_t i = node.begin; i < node.end; ++i) EXPECT_TRUE(contains(node.box, boxes[static_cast<std::size_t>(bvh.order[static_cast<std::size_t>(i)])]));
    if (node.first_child < 0) {
      EXPECT_LE(node.end - node.begin, 4);
      EXPECT_GT(node.end - node.begin, 0);
      continue;
    }
    ASSERT_GT(node.first_child, static_cast<int32_t>(k));  // children come after parents
    ASSERT_LT(node.first_child + 1, static_cast<int32_t>(bvh.nodes.size()));
    const auto& left = bvh.nodes[static_cast<std::size_t>(node.first_child)];
    const auto& right = bvh.nodes[static_cast<std::size_t>(node.first_child + 1)];
    EXPECT_EQ(left.begin, node.begin);
    EXPECT_EQ(left.end, right.begin);
    EXPECT_EQ(right.end, node.end);
    EXPECT_EQ(left.end - left.begin, (node.end - node.begin) / 2);
    ++parents[static_cast<std::size_t>(node.first_child)];
    ++parents[static_cast<std::size_t>(node.first_child + 1)];
  }
  EXPECT_EQ(parents[0], 0);
  for (std::size_t k = 1; k < parents.size(); ++k) EXPECT_EQ(parents[k], 1) << "node " << k;  // every slot used once
}

TEST(Bvh, SameNodesForAnyThreadCount) {
  const std::vector<Box3> boxes = random_boxes(100003, 11);
  Bvh one, two;
  tbb::task_arena(1).execute([&] { one = build_bvh(boxes, 2); });
  tbb::task_arena(2).execute([&] { two = build_bvh(boxes, 2); });
  EXPECT_EQ(one.order, two.order);
  ASSERT_EQ(one.nodes.size(), two.nodes.size());
  for (std::size_t k = 0; k < one.nodes.size(); ++k) {
    EXPECT_EQ(one.nodes[k].first_child, two.nodes[k].first_child);
    EXPECT_EQ(one.nodes[k].begin, two.nodes[k].begin);
    EXPECT_EQ(one.nodes[k].end, two.nodes[k].end);
    EXPECT_EQ(one.nodes[k].box.min, two.nodes[k].box.min);
    EXPECT_EQ(one.nodes[k].box.max, two.nodes[k].box.max);
  }
}

TEST(Bvh, SmallInputs) {
  EXPECT_TRUE(build_bvh({}, 4).nodes.empty());
  const std::vector<Box3> three = random_boxes(3, 5);
  const Bvh leaf = build_bvh(three, 4);
  ASSERT_EQ(leaf.nodes.size(), 1u);
  EXPECT_EQ(leaf.nodes[0].first_child, -1);
  EXPECT_EQ(build_bvh(three, 1).nodes.size(), 5u);  // 3 -> 1 + 2 -> leaves
}

}  // namespace
}  // namespace tetpress::detail
