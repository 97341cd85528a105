// Extraction of the BMT leaf mesh at a level: parallel depth-first descent of the root tets
// through the split set (count, then fill), vertices numbered by lattice key.
#include <algorithm>
#include <string>

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "bmt/lattice.hpp"
#include "tetpress/bmt.hpp"
#include "tetpress/errors.hpp"

namespace tetpress {

namespace {

int cut_level(const BmtGrid& grid, int level) {
  if (level < -1) throw InvalidInput("bmt: extraction level " + std::to_string(level) + " < -1");
  return level == -1 ? grid.refined_level() : std::min(level, grid.refined_level());
}

// Vertex numbering of the level-k mesh: level-0 cube corners and the midpoints of the split
// diamonds below level k, sorted by packed key. Index by table slot or by corner number.
struct Numbering {
  std::vector<uint64_t> keys;          // sorted, one per vertex
  std::vector<int32_t> slot_index;     // per table slot (-1 unused)
  std::vector<int32_t> corner_index;   // per level-0 corner
};

Numbering number_vertices(const BmtGrid& grid, int k) {
  const auto& table = grid.table();
  const int32_t s = grid.cube_side();
  const std::size_t nx = static_cast<std::size_t>(grid.cells[0]) + 1;
  const std::size_t ny = static_cast<std::size_t>(grid.cells[1]) + 1;
  const std::size_t nz = static_cast<std::size_t>(grid.cells[2]) + 1;
  const std::size_t corners = nx * ny * nz;
  // (key, reference): reference < table.size() is a slot, otherwise table.size() + corner.
  std::vector<std::pair<uint64_t, std::size_t>> refs;
  refs.reserve(corners + grid.split_count());
  for (std::size_t c = 0; c < corners; ++c) {
    const LatticePoint p = {static_cast<int32_t>(c % nx) * s, static_cast<int32_t>((c / nx) % ny) * s,
                            static_cast<int32_t>(c / (nx * ny)) * s};
    refs.emplace_back(bmt::pack(p), table.size() + c);
  }
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (table[i] != 0 && bmt::classify(bmt::unpack(table[i]), grid.lattice_shift).level < k) {
      refs.emplace_back(table[i], i);
    }
  }
  tbb::parallel_sort(refs.begin(), refs.end());
  Numbering n;
  n.keys.resize(refs.size());
  n.slot_index.assign(table.size(), -1);
  n.corner_index.assign(corners, -1);
  for (std::size_t i = 0; i < refs.size(); ++i) {
    n.keys[i] = refs[i].first;
    const auto index = static_cast<int32_t>(i);
    if (refs[i].second < table.size()) {
      n.slot_index[refs[i].second] = index;
    } else {
      n.corner_index[refs[i].second - table.size()] = index;
    }
  }
  return n;
}

struct Node {
  BmtTet tet;
  std::array<int32_t, 4> index;
};

// Depth-first descent of one root tet; emit(tet, indices) for each leaf, in order.
template <bool kIndices, class Emit>  // kIndices: carry vertex numbers
void descend(const BmtGrid& grid, const Numbering* numbering, std::size_t root, int k,
             Emit&& emit) {
  std::vector<Node> stack;
  stack.reserve(2 * static_cast<std::size_t>(k) + 2);
  Node r;
  r.tet = grid.root_tet(root);
  if constexpr (kIndices) {
    const int32_t s = grid.cube_side();
    const std::size_t nx = static_cast<std::size_t>(grid.cells[0]) + 1;
    const std::size_t ny = static_cast<std::size_t>(grid.cells[1]) + 1;
    for (std::size_t i = 0; i < 4; ++i) {
      const auto& p = r.tet.v[i];
      const std::size_t c = static_cast<std::size_t>(p[0] / s) +
                            nx * (static_cast<std::size_t>(p[1] / s) +
                                  ny * static_cast<std::size_t>(p[2] / s));
      r.index[i] = numbering->corner_index[c];
    }
  }
  stack.push_back(r);
  while (!stack.empty()) {
    const Node node = stack.back();
    stack.pop_back();
    std::size_t slot = BmtGrid::npos;
    if (node.tet.level < k) slot = grid.find_slot(bmt::pack(node.tet.refinement_midpoint()));
    if (slot == BmtGrid::npos) {
      emit(node);
      continue;
    }
    Node c1, c2;
    bmt::bisect(node.tet, c1.tet, c2.tet);
    if constexpr (kIndices) {
      const int32_t z = numbering->slot_index[slot];
      const auto& x = node.index;
      switch (node.tet.tag()) {  // as bmt::bisect
        case 3:
          c1.index = {x[0], x[1], x[2], z};
          c2.index = {x[1], x[2], x[3], z};
          break;
        case 2:
          c1.index = {x[0], x[1], z, x[3]};
          c2.index = {x[1], x[2], z, x[3]};
          break;
        default:
          c1.index = {x[0], z, x[2], x[3]};
          c2.index = {x[1], z, x[2], x[3]};
          break;
      }
    }
    stack.push_back(c2);
    stack.push_back(c1);
  }
}

}  // namespace

TetMesh extract_bmt_mesh(const BmtGrid& grid, int level) {
  const int k = cut_level(grid, level);
  const Numbering numbering = number_vertices(grid, k);
  const std::size_t roots = grid.root_count();

  // One descent per root into its own buffer, then copied in root order (deterministic).
  std::vector<std::vector<Tet>> root_tets(roots);
  std::vector<std::vector<int32_t>> root_levels(roots);
  tbb::parallel_for(std::size_t{0}, roots, [&](std::size_t r) {
    auto& tets = root_tets[r];
    auto& lv = root_levels[r];
    descend<true>(grid, &numbering, r, k, [&](const Node& node) {
      Tet t = node.index;
      const int64_t o = bmt::orientation6(node.tet);
      if (o < 0) std::swap(t[0], t[1]);
      if (o == 0) throw MeshingFailed("bmt: degenerate leaf tet (a bug)");
      tets.push_back(t);
      lv.push_back(node.tet.level);
    });
  });
  std::vector<std::size_t> offset(roots + 1, 0);
  for (std::size_t r = 0; r < roots; ++r) offset[r + 1] = offset[r] + root_tets[r].size();
  TetMesh mesh;
  const std::size_t n = offset[roots];
  mesh.tets.resize(n);
  std::vector<int32_t> levels(n);
  tbb::parallel_for(std::size_t{0}, roots, [&](std::size_t r) {
    std::copy(root_tets[r].begin(), root_tets[r].end(), mesh.tets.begin() + static_cast<std::ptrdiff_t>(offset[r]));
    std::copy(root_levels[r].begin(), root_levels[r].end(), levels.begin() + static_cast<std::ptrdiff_t>(offset[r]));
    std::vector<Tet>().swap(root_tets[r]);
    std::vector<int32_t>().swap(root_levels[r]);
  });
  mesh.vertices.resize(numbering.keys.size());
  tbb::parallel_for(std::size_t{0}, numbering.keys.size(), [&](std::size_t i) {
    mesh.vertices[i] = grid.position(bmt::unpack(numbering.keys[i]));
  });
  mesh.tet_region.assign(n, 1);
  mesh.int_cell_data.emplace_back("level", std::move(levels));
  return mesh;
}

std::vector<LatticePoint> bmt_vertex_lattice(const BmtGrid& grid, int level) {
  const Numbering numbering = number_vertices(grid, cut_level(grid, level));
  std::vector<LatticePoint> out(numbering.keys.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = bmt::unpack(numbering.keys[i]);
  return out;
}

void for_each_bmt_tet(const BmtGrid& grid, int level,
                      const std::function<void(const BmtTet& tet, bool is_leaf)>& visit) {
  const int k = cut_level(grid, level);
  std::vector<BmtTet> stack;
  for (std::size_t r = 0; r < grid.root_count(); ++r) {
    stack.push_back(grid.root_tet(r));
    while (!stack.empty()) {
      const BmtTet t = stack.back();
      stack.pop_back();
      const bool leaf = t.level >= k || !grid.is_split(t.refinement_midpoint());
      visit(t, leaf);
      if (leaf) continue;
      BmtTet c1, c2;
      bmt::bisect(t, c1, c2);
      stack.push_back(c2);
      stack.push_back(c1);
    }
  }
}

}  // namespace tetpress
