// Extraction of the BMT leaf mesh at a level: leaves counted per root from the split set, then
// a parallel depth-first descent of each root into its range; vertices numbered by lattice key.
#include <algorithm>
#include <atomic>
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
    if (node.tet.level < k) slot = bmt::find_slot(grid.table(), bmt::pack(node.tet.refinement_midpoint()));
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

// The leaf count of each root tet of the level-k mesh, from the split set alone: every tet
// of a split diamond below level k is bisected once (one more leaf in its root), and the
// root of a tet is the Kuhn tet of the level-0 cube that holds its centroid.
std::vector<int64_t> leaves_per_root(const BmtGrid& grid, int k) {
  std::vector<int64_t> count(grid.root_count(), 1);
  const auto& table = grid.table();
  const int64_t side4 = 4 * static_cast<int64_t>(grid.cube_side());
  const auto nx = static_cast<int64_t>(grid.cells[0]);
  const auto ny = static_cast<int64_t>(grid.cells[1]);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, table.size(), 4096),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      std::array<BmtTet, 8> tets;
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        if (table[i] == 0) continue;
                        const LatticePoint z = bmt::unpack(table[i]);
                        if (bmt::classify(z, grid.lattice_shift).level >= k) continue;
                        const int n = bmt::diamond_tets(grid, z, tets);
                        for (int j = 0; j < n; ++j) {
                          const BmtTet& t = tets[static_cast<std::size_t>(j)];
                          int64_t cube[3];
                          int64_t rel[3];
                          for (std::size_t a = 0; a < 3; ++a) {
                            const int64_t sum = int64_t{t.v[0][a]} + t.v[1][a] + t.v[2][a] + t.v[3][a];
                            cube[a] = sum / side4;
                            rel[a] = sum - cube[a] * side4;
                          }
                          // Permutation order of root_tet: rel[p0] > rel[p1] > rel[p2].
                          const int perm = rel[0] > rel[1]
                                               ? (rel[1] > rel[2] ? 0 : (rel[0] > rel[2] ? 1 : 4))
                                               : (rel[0] > rel[2] ? 2 : (rel[1] > rel[2] ? 3 : 5));
                          const auto root = static_cast<std::size_t>(
                              6 * (cube[0] + nx * (cube[1] + ny * cube[2])) + perm);
                          std::atomic_ref<int64_t>(count[root]).fetch_add(1, std::memory_order_relaxed);
                        }
                      }
                    });
  return count;
}

}  // namespace

TetMesh extract_bmt_mesh(const BmtGrid& grid, int level) {
  const int k = cut_level(grid, level);
  const Numbering numbering = number_vertices(grid, k);
  const std::size_t roots = grid.root_count();

  // Leaves counted per root first, then every root descends straight into its own range of
  // the output (root order, deterministic; no per-root buffers, no copies).
  const std::vector<int64_t> count = leaves_per_root(grid, k);
  std::vector<std::size_t> offset(roots + 1, 0);
  for (std::size_t r = 0; r < roots; ++r) offset[r + 1] = offset[r] + static_cast<std::size_t>(count[r]);
  TetMesh mesh;
  const std::size_t n = offset[roots];
  mesh.tets.resize(n);
  std::vector<int32_t> levels(n);
  tbb::parallel_for(std::size_t{0}, roots, [&](std::size_t r) {
    std::size_t next = offset[r];
    descend<true>(grid, &numbering, r, k, [&](const Node& node) {
      if (next == offset[r + 1]) throw MeshingFailed("bmt: more leaves than counted (a bug)");
      Tet t = node.index;
      const int64_t o = bmt::orientation6(node.tet);
      if (o < 0) std::swap(t[0], t[1]);
      if (o == 0) throw MeshingFailed("bmt: degenerate leaf tet (a bug)");
      mesh.tets[next] = t;
      levels[next] = node.tet.level;
      ++next;
    });
    if (next != offset[r + 1]) throw MeshingFailed("bmt: fewer leaves than counted (a bug)");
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
