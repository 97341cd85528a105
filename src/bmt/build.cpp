// build_bmt: sets up the lattice over the grown box and refines it in rounds: insert the
// wanted diamonds in sorted order, then evaluate the new leaves in parallel as they are made.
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

BmtGrid make_lattice(const Box3& box, const BmtParams& params) {
  if (box.empty() || !is_finite(box.min) || !is_finite(box.max)) {
    throw InvalidInput("bmt: the box to cover is empty or not finite");
  }
  if (params.max_level < 0 || params.max_level > 60) {
    throw InvalidInput("bmt: max level " + std::to_string(params.max_level) +
                       " outside [0, 60]");
  }
  if (params.lattice_level < 0 || params.lattice_level > 60) {
    throw InvalidInput("bmt: lattice level " + std::to_string(params.lattice_level) + " outside [0, 60]");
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
  g.lattice_shift = std::max(1, (std::max(params.max_level, params.lattice_level) + 2) / 3);
  const double side = static_cast<double>(int64_t{1} << g.lattice_shift);
  const int lattice_level = std::max(params.max_level, params.lattice_level);
  const Vec3 size = box.size();
  const Vec3 center = box.center();
  for (int a = 0; a < 3; ++a) {
    // One margin cell on each side; the slack is shared equally.
    const double n = std::ceil(size[a] / c - 1e-9) + 2.0;
    if (n * side > static_cast<double>(bmt::kKeyMask)) {
      throw InvalidInput("bmt: " + std::to_string(static_cast<int64_t>(n)) +
                         " coarse cells of 2^" + std::to_string(g.lattice_shift) +
                         " lattice units (max level " + std::to_string(lattice_level) +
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

BmtGrid build_bmt(const Box3& box, const BmtParams& params, const BmtCriterion& criterion,
                  const BmtProgressFn& progress) {
  BmtGrid grid = make_lattice(box, params);
  refine_bmt(grid, params, criterion, progress);
  return grid;
}

void refine_bmt(BmtGrid& grid, const BmtParams& params, const BmtCriterion& criterion, const BmtProgressFn& progress) {
  const int max_level = params.max_level;
  if (max_level < 0 || max_level > 3 * grid.lattice_shift) {
    throw InvalidInput("bmt: max level " + std::to_string(max_level) + " is deeper than the lattice holds (" +
                       std::to_string(3 * grid.lattice_shift) + ")");
  }
  grid.max_level = std::max(grid.max_level, max_level);
  const int min_level = params.min_level;
  std::vector<double> mean_edge(static_cast<std::size_t>(max_level) + 1);
  for (int l = 0; l <= max_level; ++l) {
    mean_edge[static_cast<std::size_t>(l)] = bmt_mean_edge_length(grid.coarse_cell, l);
  }
  // Whether a leaf (below max_level) is to be split.
  const auto wants_split = [&](const BmtTet& t) {
    if (t.level < min_level) return true;
    LatticePoint sum{0, 0, 0};
    for (const LatticePoint& p : t.v) {
      for (std::size_t a = 0; a < 3; ++a) sum[a] += p[a];
    }
    const Vec3 centroid =
        grid.origin + (0.25 * grid.unit) * Vec3{static_cast<double>(sum[0]),
                                                static_cast<double>(sum[1]),
                                                static_cast<double>(sum[2])};
    return criterion(centroid, mean_edge[static_cast<std::size_t>(t.level)]);
  };

  // Each round evaluates the leaves made by the previous one (the root tets first), as soon
  // as they are made: no list of pending leaves is stored. The tets of one diamond share
  // their refinement midpoint: once one of them wants the split, the others of the same
  // group are not evaluated (the criterion is pure and `wanted` is deduplicated, so the
  // result is the same as evaluating every leaf, with fewer calls).
  tbb::enumerable_thread_specific<std::vector<uint64_t>> local_wanted;
  if (max_level > 0 && grid.split_count() > 0) {
    // A grid refined before: every leaf below max_level is a candidate (in tet order; the
    // wanted list is sorted before use, so the order does not matter).
    std::vector<BmtTet> leaves;
    for_each_bmt_tet(grid, -1, [&](const BmtTet& t, bool is_leaf) {
      if (is_leaf && t.level < max_level) leaves.push_back(t);
    });
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.size(), 256),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        auto& out = local_wanted.local();
                        for (std::size_t i = range.begin(); i != range.end(); ++i)
                          if (wants_split(leaves[i])) out.push_back(bmt::pack(leaves[i].refinement_midpoint()));
                      });
  } else if (max_level > 0) {
    const std::size_t cubes = grid.root_count() / 6;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cubes, 64),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        auto& out = local_wanted.local();
                        for (std::size_t c = range.begin(); c != range.end(); ++c) {
                          for (std::size_t j = 0; j < 6; ++j) {  // one diamond: the cube
                            const BmtTet t = grid.root_tet(6 * c + j);
                            if (wants_split(t)) {
                              out.push_back(bmt::pack(t.refinement_midpoint()));
                              break;
                            }
                          }
                        }
                      });
  }

  std::vector<uint64_t> wanted;
  std::vector<LatticePoint> added;
  // The progress estimate: the diamonds split so far against those the levels left would
  // add at the growth of the last round (about 2^(2/3) per level near a surface).
  double split_so_far = 0.0, last_round = 0.0;
  const auto estimate_progress = [&](double this_round) {
    const double growth = last_round > 0.0 ? std::clamp(this_round / last_round, 1.0, 2.5) : 1.6;
    const int levels_left = std::max(0, max_level - grid.refined_level());
    double remaining = 0.0, next = this_round;
    for (int k = 0; k < levels_left; ++k) remaining += (next *= growth);
    split_so_far += this_round;
    last_round = this_round;
    if (progress && split_so_far > 0.0) progress(std::min(0.99, split_so_far / (split_so_far + remaining)));
  };
  for (;;) {
    wanted.clear();
    for (auto& w : local_wanted) {
      wanted.insert(wanted.end(), w.begin(), w.end());
      w.clear();
    }
    if (wanted.empty()) break;
    std::sort(wanted.begin(), wanted.end());
    wanted.erase(std::unique(wanted.begin(), wanted.end()), wanted.end());

    // Split the wanted diamonds, parents first, in sorted order (deterministic).
    added.clear();
    for (const uint64_t key : wanted) grid.split(bmt::unpack(key), &added);
    estimate_progress(static_cast<double>(added.size()));

    // The new leaves: children of the tets of every diamond split in this round, evaluated.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, added.size(), 64),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        auto& out = local_wanted.local();
                        const std::vector<uint64_t>& table = grid.table();
                        std::array<BmtTet, 8> tets;
                        // Per distinct child midpoint: 0 open, 1 split or wanted (done).
                        std::array<uint64_t, 16> seen_key{};
                        std::array<bool, 16> done{};
                        // And the last midpoints this range wanted (neighbouring diamonds
                        // make tets of the same child diamonds).
                        constexpr std::size_t kRecent = 32;
                        std::array<uint64_t, kRecent> recent{};
                        std::size_t recent_n = 0;
                        for (std::size_t i = range.begin(); i != range.end(); ++i) {
                          const int n = bmt::diamond_tets(grid, added[i], tets);
                          std::size_t seen = 0;
                          for (int j = 0; j < n; ++j) {
                            BmtTet c[2];
                            bmt::bisect(tets[static_cast<std::size_t>(j)], c[0], c[1]);
                            if (c[0].level >= max_level) continue;
                            for (const BmtTet& child : c) {
                              const uint64_t key = bmt::pack(child.refinement_midpoint());
                              std::size_t s = 0;
                              while (s < seen && seen_key[s] != key) ++s;
                              if (s == seen) {
                                seen_key[s] = key;
                                bool known = false;
                                for (std::size_t r = 0; r < std::min(recent_n, kRecent); ++r) {
                                  known = known || recent[r] == key;
                                }
                                done[s] = known || bmt::find_slot(table, key) != BmtGrid::npos;
                                ++seen;
                              }
                              if (done[s]) continue;
                              if (wants_split(child)) {
                                out.push_back(key);
                                recent[recent_n++ % kRecent] = key;
                                done[s] = true;
                              }
                            }
                          }
                        }
                      },
                      tbb::simple_partitioner());  // fixed ranges: the same calls every run
  }
}

}  // namespace tetpress
