// Edge bisection of the whole working mesh: every tet around a split edge is cut in two at
// the edge midpoint (several edges in increasing key order), keeping orientation and conformity.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>

#include "dmesh/dmesh_internal.hpp"

namespace tetpress::dmesh_detail {
namespace {

constexpr int kMaxChildren = 64;  // 2^6: each of the 6 edges at most doubles the pieces

struct Pieces {
  std::array<Tet, kMaxChildren> tets;
  std::array<int32_t, kMaxChildren> splits;  // bisections each piece went through
  int count = 0;
};

// The ranks in `edges` of the split edges of `tet`, ascending (at most 6).
int split_ranks(const Tet& tet, const std::vector<uint64_t>& edges, const std::vector<uint8_t>& touched,
                std::array<int32_t, 6>& ranks) {
  int touched_count = 0;
  for (const int32_t v : tet) touched_count += touched[static_cast<std::size_t>(v)];
  if (touched_count < 2) return 0;
  int n = 0;
  for (const auto& e : kTetEdges) {
    const uint64_t key = edge_key(tet[e[0]], tet[e[1]]);
    const auto it = std::lower_bound(edges.begin(), edges.end(), key);
    if (it != edges.end() && *it == key) ranks[static_cast<std::size_t>(n++)] = static_cast<int32_t>(it - edges.begin());
  }
  std::sort(ranks.begin(), ranks.begin() + n);
  return n;
}

// Splits `tet` by the edges of `ranks` in order: each piece (.., a, .., b, ..) around edge a-b
// becomes the piece with b replaced by the midpoint m and the one with a replaced by m.
void split_tet(const Tet& tet, const std::vector<uint64_t>& edges, const std::array<int32_t, 6>& ranks, int n,
               int32_t first_new_vertex, Pieces& out) {
  out.count = 1;
  out.tets[0] = tet;
  out.splits[0] = 0;
  for (int r = 0; r < n; ++r) {
    const uint64_t key = edges[static_cast<std::size_t>(ranks[static_cast<std::size_t>(r)])];
    const int32_t a = edge_lo(key), b = edge_hi(key);
    const int32_t m = first_new_vertex + ranks[static_cast<std::size_t>(r)];
    const int before = out.count;
    for (int p = 0; p < before; ++p) {
      Tet& piece = out.tets[static_cast<std::size_t>(p)];
      int ia = -1, ib = -1;
      for (int i = 0; i < 4; ++i) {
        if (piece[static_cast<std::size_t>(i)] == a) ia = i;
        if (piece[static_cast<std::size_t>(i)] == b) ib = i;
      }
      if (ia < 0 || ib < 0) continue;
      Tet other = piece;
      other[static_cast<std::size_t>(ia)] = m;  // (m, b, c, d)
      piece[static_cast<std::size_t>(ib)] = m;  // (a, m, c, d)
      const int32_t depth = ++out.splits[static_cast<std::size_t>(p)];
      out.tets[static_cast<std::size_t>(out.count)] = other;
      out.splits[static_cast<std::size_t>(out.count)] = depth;
      ++out.count;
    }
  }
}

// n elements, growing to exactly that capacity (resize alone may double it: the midpoints are
// few, the arrays long).
template <class T>
void grow_exactly(std::vector<T>& values, std::size_t n) {
  values.reserve(n);
  values.resize(n);
}

// The tets that are cut and their pieces, in tet order: tets[k] becomes piece_tets[first[k] ..
// first[k + 1]) (piece_splits: the bisections each went through); every other tet t keeps one
// piece, at t plus the pieces added before it.
struct CutTets {
  std::vector<std::size_t> tets;
  std::vector<std::size_t> first{0};
  std::vector<Tet> piece_tets;
  std::vector<int32_t> piece_splits;

  std::size_t added_before(std::size_t k) const { return first[k] - k; }  // over tets[0, k)
  std::size_t new_count(std::size_t old_count) const { return old_count + added_before(tets.size()); }

  // Every array per tet, rewritten with the pieces in place of the cut tets; piece_value(value
  // of the cut tet, piece index) gives a piece's value.
  template <class T, class PieceValue>
  std::vector<T> spread(const std::vector<T>& values, const PieceValue& piece_value) const {
    std::vector<T> out(new_count(values.size()));
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tets.size() + 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t k = r.begin(); k != r.end(); ++k) {
                          // The uncut run before tets[k] (after tets[k - 1]), then tets[k]'s pieces.
                          const std::size_t begin = k == 0 ? 0 : tets[k - 1] + 1;
                          const std::size_t end = k == tets.size() ? values.size() : tets[k];
                          std::copy(values.begin() + static_cast<std::ptrdiff_t>(begin),
                                    values.begin() + static_cast<std::ptrdiff_t>(end),
                                    out.begin() + static_cast<std::ptrdiff_t>(begin + added_before(k)));
                          if (k == tets.size()) continue;
                          for (std::size_t p = first[k]; p < first[k + 1]; ++p)
                            out[p + tets[k] - k] = piece_value(values[tets[k]], p);
                        }
                      });
    return out;
  }
};

CutTets cut_tets(const WorkMesh& mesh, const std::vector<uint64_t>& edges,
                 const std::vector<uint8_t>& touched, int32_t first_new) {
  CutTets cut;
  cut.tets = collect_sorted<std::size_t>(mesh.tets.size(), [&](std::size_t t, std::vector<std::size_t>& out) {
    std::array<int32_t, 6> ranks{};
    if (split_ranks(mesh.tets[t], edges, touched, ranks) > 0) out.push_back(t);
  });
  std::array<int32_t, 6> ranks{};
  Pieces pieces;
  for (const std::size_t t : cut.tets) {
    const int n = split_ranks(mesh.tets[t], edges, touched, ranks);
    split_tet(mesh.tets[t], edges, ranks, n, first_new, pieces);
    for (int p = 0; p < pieces.count; ++p) {
      cut.piece_tets.push_back(pieces.tets[static_cast<std::size_t>(p)]);
      cut.piece_splits.push_back(pieces.splits[static_cast<std::size_t>(p)]);
    }
    cut.first.push_back(cut.piece_tets.size());
  }
  return cut;
}

}  // namespace

void bisect_edges(WorkMesh& mesh, const std::vector<uint64_t>& edges, const std::vector<uint8_t>& force,
                  const SignedDistanceFn& phi) {
  if (edges.empty()) return;
  const std::size_t nv = mesh.positions.size();
  const std::size_t ne = edges.size();
  const int32_t first_new = static_cast<int32_t>(nv);

  // New vertices: midpoints, phi, forced and grid-boundary flags (both ends may be on it).
  grow_exactly(mesh.positions, nv + ne);
  grow_exactly(mesh.phi, nv + ne);
  grow_exactly(mesh.forced, nv + ne);
  grow_exactly(mesh.grid_boundary, nv + ne);
  if (!mesh.barred.empty()) grow_exactly(mesh.barred, nv + ne);
  if (!mesh.landing.empty()) grow_exactly(mesh.landing, nv + ne);  // set by add_landing_points
  std::vector<uint8_t> touched(nv, 0);
  for (const uint64_t key : edges) {
    touched[static_cast<std::size_t>(edge_lo(key))] = 1;
    touched[static_cast<std::size_t>(edge_hi(key))] = 1;
  }
  tbb::parallel_for(std::size_t{0}, ne, [&](std::size_t k) {
    const auto a = static_cast<std::size_t>(edge_lo(edges[k]));
    const auto b = static_cast<std::size_t>(edge_hi(edges[k]));
    const Vec3 m = 0.5 * (mesh.positions[a] + mesh.positions[b]);
    mesh.positions[nv + k] = m;
    mesh.phi[nv + k] = phi(m);
    mesh.forced[nv + k] = force[k];
    mesh.grid_boundary[nv + k] = (mesh.grid_boundary[a] != 0 && mesh.grid_boundary[b] != 0) ? 1 : 0;
  });

  // Each cut tet's pieces take its place (the others move up); one array at a time, so that
  // at most one is held twice.
  const CutTets cut = cut_tets(mesh, edges, touched, first_new);
  mesh.tets = cut.spread(mesh.tets, [&](const Tet&, std::size_t p) { return cut.piece_tets[p]; });
  mesh.region = cut.spread(mesh.region, [](int32_t label, std::size_t) { return label; });
  for (std::size_t d = 0; d < mesh.cell_data.size(); ++d) {
    const bool level = d == mesh.level_slot;
    mesh.cell_data[d] = cut.spread(mesh.cell_data[d], [&](int32_t value, std::size_t p) {
      return value + (level ? cut.piece_splits[p] : 0);
    });
  }
}

}  // namespace tetpress::dmesh_detail
