// Refinement edges: a BMT tet's refinement edge is its unique longest edge, so an edge that is
// the longest edge of every tet around it is a diamond spine and bisecting it keeps the shapes.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>

#include "dmesh/dmesh_internal.hpp"

namespace tetpress::dmesh_detail {

std::vector<uint8_t> diamond_spines(const std::vector<Vec3>& positions, const std::vector<Tet>& tets,
                                    const std::vector<uint64_t>& edges) {
  // 1 until some tet around the edge has another longest edge (or a tie).
  std::vector<uint8_t> spine(edges.size(), 1);
  if (edges.empty()) return spine;
  std::vector<uint8_t> end_vertex(positions.size(), 0);
  for (const uint64_t key : edges) {
    end_vertex[static_cast<std::size_t>(edge_lo(key))] = 1;
    end_vertex[static_cast<std::size_t>(edge_hi(key))] = 1;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tets.size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      const Tet& tet = tets[t];
      int ends = 0;
      for (const int32_t v : tet) ends += end_vertex[static_cast<std::size_t>(v)];
      if (ends < 2) continue;
      const int refinement = longest_edge(positions, tet);
      for (int e = 0; e < 6; ++e) {
        if (e == refinement) continue;
        const auto& k = kTetEdges[static_cast<std::size_t>(e)];
        const uint64_t key = edge_key(tet[static_cast<std::size_t>(k[0])], tet[static_cast<std::size_t>(k[1])]);
        const auto it = std::lower_bound(edges.begin(), edges.end(), key);
        if (it == edges.end() || *it != key) continue;
        std::atomic_ref<uint8_t>(spine[static_cast<std::size_t>(it - edges.begin())]).store(0, std::memory_order_relaxed);
      }
    }
  });
  return spine;
}

}  // namespace tetpress::dmesh_detail
