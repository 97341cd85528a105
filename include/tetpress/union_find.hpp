// Disjoint sets over 0..n-1 with path halving; unite makes the smaller index the root, so the
// root of a set is its smallest member (find(i) == 0 tells whether i is with element 0).
#pragma once

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace tetpress {

struct UnionFind {
  std::vector<int32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int32_t find(int32_t x) {
    while (parent[at(x)] != x) x = parent[at(x)] = parent[at(parent[at(x)])];
    return x;
  }
  void unite(int32_t a, int32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[at(std::max(a, b))] = std::min(a, b);
  }
  // Whether every element is in one set (true for none).
  bool one_set() {
    for (std::size_t i = 0; i < parent.size(); ++i)
      if (find(static_cast<int32_t>(i)) != 0) return false;
    return true;
  }

 private:
  static std::size_t at(int32_t i) { return static_cast<std::size_t>(i); }
};

}  // namespace tetpress
