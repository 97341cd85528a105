// BmtGrid: the lattice geometry and the hash set of split diamonds (open addressing on
// packed midpoint keys), diamond queries, and the level/edge-length conversions.
#include <algorithm>
#include <cmath>
#include <string>

#include "bmt/lattice.hpp"
#include "tetpress/bmt.hpp"
#include "tetpress/errors.hpp"

namespace tetpress {

using bmt::hash_key;

LatticePoint BmtTet::refinement_midpoint() const {
  return bmt::midpoint(v[0], v[static_cast<std::size_t>(tag())]);
}

BmtTet BmtGrid::root_tet(std::size_t index) const {
  static constexpr int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                      {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  const std::size_t cube = index / 6;
  const auto& p = perms[index % 6];
  const auto nx = static_cast<std::size_t>(cells[0]);
  const auto ny = static_cast<std::size_t>(cells[1]);
  const int32_t s = cube_side();
  const LatticePoint corner = {static_cast<int32_t>(cube % nx) * s,
                               static_cast<int32_t>((cube / nx) % ny) * s,
                               static_cast<int32_t>(cube / (nx * ny)) * s};
  BmtTet t;
  t.level = 0;
  t.v[0] = corner;
  t.v[1] = bmt::add(corner, p[0], s);
  t.v[2] = bmt::add(t.v[1], p[1], s);
  t.v[3] = {corner[0] + s, corner[1] + s, corner[2] + s};
  return t;
}

Box3 BmtGrid::domain() const {
  Box3 b;
  b.min = origin;
  b.max = origin + Vec3{cells[0] * coarse_cell, cells[1] * coarse_cell, cells[2] * coarse_cell};
  return b;
}

Vec3 BmtGrid::position(const LatticePoint& p) const {
  return origin + unit * Vec3{static_cast<double>(p[0]), static_cast<double>(p[1]),
                              static_cast<double>(p[2])};
}

bool BmtGrid::in_domain(const LatticePoint& p) const { return bmt::in_domain(*this, p); }

std::size_t BmtGrid::find_slot(uint64_t key) const { return bmt::find_slot(table_, key); }

bool BmtGrid::is_split(const LatticePoint& midpoint) const {
  for (std::size_t a = 0; a < 3; ++a) {
    if (midpoint[a] < 0 || midpoint[a] > static_cast<int32_t>(bmt::kKeyMask)) return false;
  }
  return find_slot(bmt::pack(midpoint)) != npos;
}

void BmtGrid::grow() {
  std::vector<uint64_t> old = std::move(table_);
  table_.assign(std::max<std::size_t>(1024, old.size() * 2), 0);
  const std::size_t mask = table_.size() - 1;
  for (const uint64_t key : old) {
    if (key == 0) continue;
    std::size_t i = hash_key(key, mask);
    while (table_[i] != 0) i = (i + 1) & mask;
    table_[i] = key;
  }
}

bool BmtGrid::insert_key(uint64_t key) {
  if (2 * (count_ + 1) > table_.size()) grow();
  const std::size_t mask = table_.size() - 1;
  std::size_t i = hash_key(key, mask);
  while (table_[i] != 0) {
    if (table_[i] == key) return false;
    i = (i + 1) & mask;
  }
  table_[i] = key;
  ++count_;
  return true;
}

std::size_t BmtGrid::split(const LatticePoint& midpoint, std::vector<LatticePoint>* added_points) {
  if (is_split(midpoint)) return 0;
  const bmt::DiamondClass d = bmt::classify(midpoint, lattice_shift);
  if (!in_domain(midpoint) || d.level < 0 || d.level >= 3 * lattice_shift) {
    throw InvalidInput("bmt: (" + std::to_string(midpoint[0]) + ", " +
                       std::to_string(midpoint[1]) + ", " + std::to_string(midpoint[2]) +
                       ") is not a diamond midpoint of this lattice");
  }
  std::size_t added = 0;
  std::array<LatticePoint, 4> parents;
  const int np = bmt::diamond_parents(*this, midpoint, parents);
  for (int i = 0; i < np; ++i) added += split(parents[static_cast<std::size_t>(i)], added_points);
  if (insert_key(bmt::pack(midpoint))) {
    ++added;
    if (added_points != nullptr) added_points->push_back(midpoint);
    refined_level_ = std::max(refined_level_, d.level + 1);
  }
  return added;
}

std::vector<LatticePoint> BmtGrid::split_diamonds() const {
  std::vector<uint64_t> keys;
  keys.reserve(count_);
  for (const uint64_t k : table_) {
    if (k != 0) keys.push_back(k);
  }
  std::sort(keys.begin(), keys.end());
  std::vector<LatticePoint> out;
  out.reserve(keys.size());
  for (const uint64_t k : keys) out.push_back(bmt::unpack(k));
  return out;
}

std::vector<BmtTet> bmt_diamond_tets(const BmtGrid& grid, const LatticePoint& midpoint) {
  std::array<BmtTet, 8> tets;
  const int n = bmt::diamond_tets(grid, midpoint, tets);
  return {tets.begin(), tets.begin() + n};
}

std::vector<LatticePoint> bmt_diamond_parents(const BmtGrid& grid, const LatticePoint& midpoint) {
  std::array<LatticePoint, 4> parents;
  const int n = bmt::diamond_parents(grid, midpoint, parents);
  return {parents.begin(), parents.begin() + n};
}

int bmt_diamond_level(const BmtGrid& grid, const LatticePoint& midpoint) {
  return bmt::classify(midpoint, grid.lattice_shift).level;
}

double bmt_coarse_cell(const Box3& box, const BmtParams& params) {
  if (params.coarse_cell > 0.0) return params.coarse_cell;
  if (box.empty() || !is_finite(box.min) || !is_finite(box.max)) {
    throw InvalidInput("bmt: the box to cover is empty or not finite");
  }
  const Vec3 s = box.size();
  const double longest = std::max({s.x, s.y, s.z});
  if (!(longest > 0.0)) throw InvalidInput("bmt: the box to cover has zero size");
  return longest / 4.0;
}

double bmt_mean_edge_length(double coarse_cell, int level) {
  if (level < 0) throw InvalidInput("bmt: negative level " + std::to_string(level));
  // Descend a root Kuhn tet of a cube of side 2^(level/3 + 1) lattice units, in doubles.
  BmtGrid g;
  g.cells = {1, 1, 1};
  g.lattice_shift = level / 3 + 1;
  BmtTet t = g.root_tet(0);
  for (int i = 0; i < level; ++i) {
    BmtTet c1, c2;
    bmt::bisect(t, c1, c2);
    t = c1;
  }
  double sum = 0.0;
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) {
      double d2 = 0.0;
      for (std::size_t a = 0; a < 3; ++a) {
        const double d = t.v[static_cast<std::size_t>(i)][a] - t.v[static_cast<std::size_t>(j)][a];
        d2 += d * d;
      }
      sum += std::sqrt(d2);
    }
  }
  return coarse_cell * (sum / 6.0) / static_cast<double>(g.cube_side());
}

int bmt_level_for_edge_length(double coarse_cell, double edge_length) {
  if (!(coarse_cell > 0.0) || !(edge_length > 0.0) || !std::isfinite(edge_length)) {
    throw InvalidInput("bmt: edge length and coarse cell must be positive");
  }
  for (int level = 0; level <= 60; ++level) {
    if (bmt_mean_edge_length(coarse_cell, level) <= edge_length) return level;
  }
  throw InvalidInput("bmt: edge length " + std::to_string(edge_length) +
                     " needs more than 60 levels for coarse cell " + std::to_string(coarse_cell));
}

}  // namespace tetpress
