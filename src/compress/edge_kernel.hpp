// The vectorized edge-spring sum of the compression step loop: the force of all edge springs
// on one vertex, two edges at a time in vector registers, bitwise equal to edge_force's sum.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/lanes.hpp"
#include "compress/springs.hpp"

namespace tetpress::compress_detail {

// Sum over items[0, count) of the edge-spring forces on the vertex: item = 2 e + end, edge e
// joins edges[e][0] and edges[e][1], its force computed from edges[e][0] (edge_force) and
// negated for the other end. The per-edge arithmetic is that of edge_force, operation by
// operation, and the forces are added in item order, so the result is bitwise the same as the
// scalar loop's.
inline Vec3 edge_force_sum(const int32_t* items, std::size_t count, const std::vector<std::array<int32_t, 2>>& edges,
                           const std::vector<Vec3>& x, const std::vector<Vec3>& v, const std::vector<double>& rest,
                           double ks, double kd) {
  Vec3 force{};
  std::size_t s = 0;
  for (; s + kLanes <= count; s += kLanes) {
    Lanes dx, dy, dz, dvx, dvy, dvz, x0;
    for (std::size_t l = 0; l < kLanes; ++l) {
      const auto e = static_cast<std::size_t>(items[s + l] >> 1);
      const auto a = static_cast<std::size_t>(edges[e][0]), b = static_cast<std::size_t>(edges[e][1]);
      dx[l] = x[a].x - x[b].x;
      dy[l] = x[a].y - x[b].y;
      dz[l] = x[a].z - x[b].z;
      dvx[l] = v[a].x - v[b].x;
      dvy[l] = v[a].y - v[b].y;
      dvz[l] = v[a].z - v[b].z;
      x0[l] = rest[e];
    }
    const Lanes len = lane_sqrt(dx * dx + dy * dy + dz * dz);
    const Lanes ux = dx / len, uy = dy / len, uz = dz / len;
    const Lanes tension = ks * (len - x0) + kd * (dvx * ux + dvy * uy + dvz * uz);
    const Lanes minus = -tension;
    const Lanes zero{};
    const Lanes fx = len > 0.0 ? minus * ux : zero;  // edge_force: no force on a null edge
    const Lanes fy = len > 0.0 ? minus * uy : zero;
    const Lanes fz = len > 0.0 ? minus * uz : zero;
    for (std::size_t l = 0; l < kLanes; ++l) {
      const Vec3 f{fx[l], fy[l], fz[l]};
      force += (items[s + l] & 1) != 0 ? -f : f;
    }
  }
  for (; s < count; ++s) {
    const auto e = static_cast<std::size_t>(items[s] >> 1);
    const auto a = static_cast<std::size_t>(edges[e][0]), b = static_cast<std::size_t>(edges[e][1]);
    const Vec3 f = edge_force(x[a], x[b], v[a], v[b], rest[e], ks, kd);
    force += (items[s] & 1) != 0 ? -f : f;
  }
  return force;
}

}  // namespace tetpress::compress_detail
