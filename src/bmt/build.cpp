// build_bmt: sets up the lattice over the grown box and refines it in rounds: evaluate the
// pending leaves in parallel, insert the wanted diamonds in sorted order, queue the new leaves.
#include <algorithm>
#include <cmath>
#include <string>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "bmt/lattice.hpp"
#include "tetpress/bmt.hpp"
#include "tetpress/errors.hpp"

namespace tetpress {

namespace {

// A pending leaf: packed vertex keys in Maubach order and its level (40 bytes).
struct PackedTet {
  std::array<uint64_t, 4> v;
  int32_t level;
};

PackedTet pack_tet(const BmtTet& t) {
  return {{bmt::pack(t.v[0]), bmt::pack(t.v[1]), bmt::pack(t.v[2]), bmt::pack(t.v[3])}, t.level};
}

BmtGrid make_lattice(const Box3& box, const BmtParams& params) {
  if (box.empty() || !is_finite(box.min) || !is_finite(box.max)) {
    throw InvalidInput("bmt: the box to cover is empty or not finite");
  }
  if (params.max_level < 0 || params.max_level > 60) {
    throw InvalidInput("bmt: max level " + std::to_string(params.max_level) +
                       " outside [0, 60]");
  }
  if (params.min_level < 0 || params.min_level > params.max_level) {
    throw InvalidInput("bmt: min level " + std::to_string(params.min_level) +
                       " outside [0, max level " + std::to_string(params.max_level) + "]");
  }
  if (!std::isfinite(params.coarse_cell)) throw InvalidInput("bmt: coarse cell is not finite");
  const double c = bmt_coarse_cell(box, params);
  BmtGrid g;
  g.coarse_cell = c;
  g.max_level = params.max_level;
  g.lattice_shift = std::max(1, (params.max_level + 2) / 3);
  const double side = static_cast<double>(int64_t{1} << g.lattice_shift);
  const Vec3 size = box.size();
  const Vec3 center = box.center();
  for (int a = 0; a < 3; ++a) {
    // One margin cell on each side; the slack is shared equally.
    const double n = std::ceil(size[a] / c - 1e-9) + 2.0;
    if (n * side > static_cast<double>(bmt::kKeyMask)) {
      throw InvalidInput("bmt: " + std::to_string(static_cast<int64_t>(n)) +
                         " coarse cells of 2^" + std::to_string(g.lattice_shift) +
                         " lattice units (max level " + std::to_string(params.max_level) +
                         ") exceed the 21-bit lattice; use fewer levels or a larger coarse cell");
    }
    g.cells[static_cast<std::size_t>(a)] = static_cast<int32_t>(std::max(1.0, n));
    g.origin[a] = center[a] - 0.5 * g.cells[static_cast<std::size_t>(a)] * c;
  }
  const double cubes = double(g.cells[0]) * double(g.cells[1]) * double(g.cells[2]);
  if (cubes > double(1 << 24)) {
    throw InvalidInput("bmt: " + std::to_string(static_cast<int64_t>(cubes)) +
                       " coarse cells exceed 2^24; use a larger coarse cell");
  }
  g.unit = c / side;
  return g;
}

}  // namespace

BmtGrid build_bmt(const Box3& box, const BmtParams& params, const BmtCriterion& criterion) {
  BmtGrid grid = make_lattice(box, params);
  const int max_level = params.max_level;
  const int min_level = params.min_level;
  std::vector<double> mean_edge(static_cast<std::size_t>(max_level) + 1);
  for (int l = 0; l <= max_level; ++l) {
    mean_edge[static_cast<std::size_t>(l)] = bmt_mean_edge_length(grid.coarse_cell, l);
  }

  // Pending leaves live in per-thread buffers, reused from round to round (no copies).
  using Buffers = tbb::enumerable_thread_specific<std::vector<PackedTet>>;
  Buffers buffers[2];
  Buffers* pending = &buffers[0];
  Buffers* next = &buffers[1];
  std::size_t pending_count = 0;
  if (max_level > 0) {
    auto& roots = pending->local();
    roots.reserve(grid.root_count());
    for (std::size_t r = 0; r < grid.root_count(); ++r) roots.push_back(pack_tet(grid.root_tet(r)));
    pending_count = roots.size();
  }

  tbb::enumerable_thread_specific<std::vector<uint64_t>> local_wanted;
  std::vector<uint64_t> wanted;
  std::vector<LatticePoint> added;
  while (pending_count > 0) {
    // 1. Evaluate the pending leaves (all below max_level) in parallel.
    for (auto& w : local_wanted) w.clear();
    for (const std::vector<PackedTet>& chunk : *pending) {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunk.size(), 256),
                        [&](const tbb::blocked_range<std::size_t>& range) {
                          auto& out = local_wanted.local();
                          for (std::size_t i = range.begin(); i != range.end(); ++i) {
                            const PackedTet& t = chunk[i];
                            const int k = 3 - t.level % 3;
                            bool split = t.level < min_level;
                            if (!split) {
                              LatticePoint sum{0, 0, 0};
                              for (const uint64_t key : t.v) {
                                const LatticePoint p = bmt::unpack(key);
                                for (std::size_t a = 0; a < 3; ++a) sum[a] += p[a];
                              }
                              const Vec3 centroid =
                                  grid.origin + (0.25 * grid.unit) *
                                                    Vec3{static_cast<double>(sum[0]),
                                                         static_cast<double>(sum[1]),
                                                         static_cast<double>(sum[2])};
                              split = criterion(centroid,
                                                mean_edge[static_cast<std::size_t>(t.level)]);
                            }
                            if (split) {
                              out.push_back(bmt::pack(bmt::midpoint(
                                  bmt::unpack(t.v[0]),
                                  bmt::unpack(t.v[static_cast<std::size_t>(k)]))));
                            }
                          }
                        });
    }
    wanted.clear();
    for (const auto& w : local_wanted) wanted.insert(wanted.end(), w.begin(), w.end());
    std::sort(wanted.begin(), wanted.end());
    wanted.erase(std::unique(wanted.begin(), wanted.end()), wanted.end());

    // 2. Split the wanted diamonds, parents first, in sorted order (deterministic).
    added.clear();
    for (const uint64_t key : wanted) grid.split(bmt::unpack(key), &added);

    // 3. The new leaves: children of the tets of every diamond split in this round.
    for (auto& v : *next) v.clear();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, added.size(), 64),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        auto& out = next->local();
                        // Room for every child (virtual until touched): no copies on growth.
                        if (out.capacity() < 16 * added.size()) out.reserve(16 * added.size());
                        std::array<BmtTet, 8> tets;
                        for (std::size_t i = range.begin(); i != range.end(); ++i) {
                          const int n = bmt::diamond_tets(grid, added[i], tets);
                          for (int j = 0; j < n; ++j) {
                            BmtTet c[2];
                            bmt::bisect(tets[static_cast<std::size_t>(j)], c[0], c[1]);
                            for (const BmtTet& child : c) {
                              if (child.level < max_level &&
                                  !grid.is_split(child.refinement_midpoint())) {
                                out.push_back(pack_tet(child));
                              }
                            }
                          }
                        }
                      });
    std::swap(pending, next);
    pending_count = 0;
    for (const auto& v : *pending) pending_count += v.size();
  }
  return grid;
}

}  // namespace tetpress
