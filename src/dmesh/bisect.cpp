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

}  // namespace

void bisect_edges(WorkMesh& mesh, const std::vector<uint64_t>& edges, const std::vector<uint8_t>& force,
                  const SignedDistanceFn& phi) {
  if (edges.empty()) return;
  const std::size_t nv = mesh.positions.size();
  const std::size_t nt = mesh.tets.size();
  const std::size_t ne = edges.size();
  const int32_t first_new = static_cast<int32_t>(nv);

  // New vertices: midpoints, phi, forced and grid-boundary flags (both ends may be on it).
  mesh.positions.resize(nv + ne);
  mesh.phi.resize(nv + ne);
  mesh.forced.resize(nv + ne);
  mesh.grid_boundary.resize(nv + ne);
  if (!mesh.barred.empty()) mesh.barred.resize(nv + ne, 0);
  if (!mesh.landing.empty()) mesh.landing.resize(nv + ne);  // set by add_landing_points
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

  // Pieces per tet, then their offsets, then the pieces themselves.
  std::vector<int32_t> piece_count(nt, 1);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    std::array<int32_t, 6> ranks{};
    Pieces pieces;
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      const int n = split_ranks(mesh.tets[t], edges, touched, ranks);
      if (n == 0) continue;
      split_tet(mesh.tets[t], edges, ranks, n, first_new, pieces);
      piece_count[t] = pieces.count;
    }
  });
  std::vector<std::size_t> offset(nt + 1, 0);
  for (std::size_t t = 0; t < nt; ++t) offset[t + 1] = offset[t] + static_cast<std::size_t>(piece_count[t]);
  const std::size_t total = offset[nt];

  std::vector<Tet> tets(total);
  std::vector<int32_t> region(total);
  std::vector<std::vector<int32_t>> cell_data(mesh.cell_data.size(), std::vector<int32_t>(total));
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    std::array<int32_t, 6> ranks{};
    Pieces pieces;
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      const std::size_t o = offset[t];
      const int n = piece_count[t] == 1 ? 0 : split_ranks(mesh.tets[t], edges, touched, ranks);
      if (n == 0) {
        pieces.count = 1;
        pieces.tets[0] = mesh.tets[t];
        pieces.splits[0] = 0;
      } else {
        split_tet(mesh.tets[t], edges, ranks, n, first_new, pieces);
      }
      for (int p = 0; p < pieces.count; ++p) {
        const std::size_t out = o + static_cast<std::size_t>(p);
        tets[out] = pieces.tets[static_cast<std::size_t>(p)];
        region[out] = mesh.region[t];
        for (std::size_t d = 0; d < cell_data.size(); ++d) {
          cell_data[d][out] = mesh.cell_data[d][t] + (d == mesh.level_slot ? pieces.splits[static_cast<std::size_t>(p)] : 0);
        }
      }
    }
  });
  mesh.tets = std::move(tets);
  mesh.region = std::move(region);
  mesh.cell_data = std::move(cell_data);
}

}  // namespace tetpress::dmesh_detail
