// The vectorized edge-spring sums of the compression step loop, two or four edges at a time in
// vector registers (altitude_kernel.hpp's KernelWidth), bitwise equal to edge_force's sum.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "compress/altitude_kernel.hpp"
#include "compress/topology.hpp"
#include "tetpress/geometry.hpp"

namespace tetpress::compress_detail {

// Sum over items[0, count) of the edge-spring forces on the vertex: item = 2 e + end, edge e
// joins edges[e][0] and edges[e][1], its force computed from edges[e][0] (edge_force) and
// negated for the other end. The per-edge arithmetic is that of edge_force, operation by
// operation, and the forces are added in item order, so the result is bitwise the same as the
// scalar loop's.
Vec3 edge_force_sum(const int32_t* items, std::size_t count, const std::vector<std::array<int32_t, 2>>& edges,
                    const std::vector<Vec3>& x, const std::vector<Vec3>& v, const std::vector<double>& rest,
                    double ks, double kd, KernelWidth width = KernelWidth::widest);

// force[i] = edge_force_sum of vertex i's edges (vertex_edges) for every vertex of [i0, i1) that
// is not fixed; the others are left as they are.
void edge_springs_range(std::size_t i0, std::size_t i1, const Csr& vertex_edges,
                        const std::vector<std::array<int32_t, 2>>& edges, const std::vector<Vec3>& x,
                        const std::vector<Vec3>& v, const std::vector<double>& rest, double ks, double kd,
                        const std::vector<uint8_t>& fixed, std::vector<Vec3>& force,
                        KernelWidth width = KernelWidth::widest);

}  // namespace tetpress::compress_detail
