// Builds the CSR adjacency of a tet mesh for the compression stage (vertex->tets, edges,
// boundary faces), in parallel where it pays and with a deterministic numbering.
#include "compress/topology.hpp"

#include <algorithm>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace tetpress::compress_detail {
namespace {

constexpr std::size_t kGrain = 2048;

Csr vertex_tet_csr(std::size_t n, const std::vector<Tet>& tets) {
  Csr csr;
  csr.start.assign(n + 1, 0);
  for (const Tet& t : tets) {
    for (int32_t v : t) ++csr.start[static_cast<std::size_t>(v) + 1];
  }
  for (std::size_t i = 0; i < n; ++i) csr.start[i + 1] += csr.start[i];
  csr.item.resize(static_cast<std::size_t>(csr.start[n]));
  std::vector<int64_t> fill(csr.start.begin(), csr.start.end() - 1);
  for (std::size_t t = 0; t < tets.size(); ++t) {
    for (int k = 0; k < 4; ++k) {
      const auto v = static_cast<std::size_t>(tets[t][static_cast<std::size_t>(k)]);
      csr.item[static_cast<std::size_t>(fill[v]++)] =
          static_cast<int32_t>(t * 4 + static_cast<std::size_t>(k));
    }
  }
  return csr;
}

// Neighbours j > i of vertex i, sorted, unique: each new one found by a linear search of the
// few kept so far (a vertex has a handful of upper neighbours, each met in several of its tets),
// then an insertion sort.
void upper_neighbours(std::size_t i, const Csr& vt, const std::vector<Tet>& tets, std::vector<int32_t>& out) {
  out.clear();
  for (int64_t s = vt.begin(i); s < vt.end(i); ++s) {
    const Tet& t = tets[static_cast<std::size_t>(vt.item[static_cast<std::size_t>(s)] / 4)];
    for (int32_t v : t) {
      if (static_cast<std::size_t>(v) > i && std::find(out.begin(), out.end(), v) == out.end())
        out.push_back(v);
    }
  }
  for (std::size_t k = 1; k < out.size(); ++k) {
    const int32_t v = out[k];
    std::size_t j = k;
    for (; j > 0 && out[j - 1] > v; --j) out[j] = out[j - 1];
    out[j] = v;
  }
}

bool tet_has(const Tet& t, int32_t v) {
  return t[0] == v || t[1] == v || t[2] == v || t[3] == v;
}

}  // namespace

MeshTopology build_topology(std::size_t n, const std::vector<Tet>& tets, const std::vector<int32_t>& labels,
                            const std::vector<int32_t>& edge_order) {
  const auto label_of = [&](std::size_t t) { return labels.empty() ? 1 : labels[t]; };
  MeshTopology topo;
  topo.vertex_tets = vertex_tet_csr(n, tets);
  const Csr& vt = topo.vertex_tets;

  // Edges: per vertex its upper neighbours, numbered by (a, b). Blocks of kGrain vertices
  // keep their lists until the counts are summed.
  std::vector<int64_t> edge_start(n + 1, 0);
  const std::size_t blocks = (n + kGrain - 1) / kGrain;
  std::vector<std::vector<int32_t>> block_neighbours(blocks);
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
    std::vector<int32_t> nb;
    std::vector<int32_t>& all = block_neighbours[b];
    for (std::size_t i = b * kGrain; i < std::min(n, (b + 1) * kGrain); ++i) {
      upper_neighbours(i, vt, tets, nb);
      edge_start[i + 1] = static_cast<int64_t>(nb.size());
      all.insert(all.end(), nb.begin(), nb.end());
    }
  });
  for (std::size_t i = 0; i < n; ++i) edge_start[i + 1] += edge_start[i];
  topo.edges.resize(static_cast<std::size_t>(edge_start[n]));
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
    const std::vector<int32_t>& all = block_neighbours[b];
    std::size_t next = 0;
    for (std::size_t i = b * kGrain; i < std::min(n, (b + 1) * kGrain); ++i)
      for (auto e = static_cast<std::size_t>(edge_start[i]); e < static_cast<std::size_t>(edge_start[i + 1]);
           ++e)
        topo.edges[e] = {static_cast<int32_t>(i), all[next++]};
    std::vector<int32_t>().swap(block_neighbours[b]);
  });

  // vertex -> edges, by increasing edge index.
  Csr& ve = topo.vertex_edges;
  ve.start.assign(n + 1, 0);
  for (const auto& e : topo.edges) {
    ++ve.start[static_cast<std::size_t>(e[0]) + 1];
    ++ve.start[static_cast<std::size_t>(e[1]) + 1];
  }
  for (std::size_t i = 0; i < n; ++i) ve.start[i + 1] += ve.start[i];
  ve.item.resize(static_cast<std::size_t>(ve.start[n]));
  {
    std::vector<int64_t> fill(ve.start.begin(), ve.start.end() - 1);
    for (std::size_t e = 0; e < topo.edges.size(); ++e) {
      for (int end = 0; end < 2; ++end) {
        const auto v = static_cast<std::size_t>(topo.edges[e][static_cast<std::size_t>(end)]);
        ve.item[static_cast<std::size_t>(fill[v]++)] =
            static_cast<int32_t>(e * 2 + static_cast<std::size_t>(end));
      }
    }
  }
  // By increasing edge index, a vertex's edges come by increasing number of the other end
  // (first those from lower numbers, then its own); in another order only when asked.
  if (!edge_order.empty()) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain), [&](const auto& r) {
      for (std::size_t i = r.begin(); i < r.end(); ++i) {
        const auto other_order = [&](int32_t item) {
          const auto& e = topo.edges[static_cast<std::size_t>(item >> 1)];
          return edge_order[static_cast<std::size_t>(e[(item & 1) == 0 ? 1 : 0])];
        };
        int32_t* first = ve.item.data() + ve.start[i];
        int32_t* last = ve.item.data() + ve.start[i + 1];
        for (int32_t* k = first + 1; k < last; ++k) {  // a few dozen items: insertion sort
          const int32_t item = *k;
          const int32_t key = other_order(item);
          int32_t* j = k;
          for (; j > first && other_order(*(j - 1)) > key; --j) *j = *(j - 1);
          *j = item;
        }
      }
    });
  }

  // Surface faces: a face is shared iff another tet of the star of its first vertex holds
  // its other two vertices (conforming mesh: at most one such tet). Stored: the label on the
  // other side (0 = none) when it is a surface face seen from this tet, else -1.
  std::vector<int32_t> other_label(tets.size() * 4, -1);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tets.size(), kGrain), [&](const auto& r) {
    for (std::size_t t = r.begin(); t < r.end(); ++t) {
      for (int k = 0; k < 4; ++k) {
        const auto f = outward_face(tets[t], k);
        // Scan the smallest of the three stars.
        std::size_t a = static_cast<std::size_t>(f[0]);
        for (int m = 1; m < 3; ++m) {
          const auto c = static_cast<std::size_t>(f[static_cast<std::size_t>(m)]);
          if (vt.end(c) - vt.begin(c) < vt.end(a) - vt.begin(a)) a = c;
        }
        // The star's tets all hold a: look for the face's other two corners.
        int32_t b = f[0], c = f[1];
        if (static_cast<std::size_t>(b) == a) b = f[2];
        if (static_cast<std::size_t>(c) == a) c = f[2];
        int32_t across = 0;
        for (int64_t s = vt.begin(a); s < vt.end(a) && across == 0; ++s) {
          const auto t2 = static_cast<std::size_t>(vt.item[static_cast<std::size_t>(s)] / 4);
          if (t2 == t) continue;
          const Tet& other = tets[t2];
          if (tet_has(other, b) && tet_has(other, c)) across = label_of(t2);
        }
        const int32_t mine = label_of(t);
        other_label[t * 4 + static_cast<std::size_t>(k)] = (across == 0 || across < mine) ? across : -1;
      }
    }
  });
  for (std::size_t t = 0; t < tets.size(); ++t) {
    for (int k = 0; k < 4; ++k) {
      const int32_t across = other_label[t * 4 + static_cast<std::size_t>(k)];
      if (across < 0) continue;
      topo.boundary_faces.push_back(outward_face(tets[t], k));
      topo.boundary_face_labels.push_back({across, label_of(t)});
    }
  }
  Csr& vb = topo.vertex_boundary_faces;
  vb.start.assign(n + 1, 0);
  for (const auto& f : topo.boundary_faces) {
    for (int32_t v : f) ++vb.start[static_cast<std::size_t>(v) + 1];
  }
  for (std::size_t i = 0; i < n; ++i) vb.start[i + 1] += vb.start[i];
  vb.item.resize(static_cast<std::size_t>(vb.start[n]));
  {
    std::vector<int64_t> fill(vb.start.begin(), vb.start.end() - 1);
    for (std::size_t f = 0; f < topo.boundary_faces.size(); ++f) {
      for (int32_t v : topo.boundary_faces[f]) {
        vb.item[static_cast<std::size_t>(fill[static_cast<std::size_t>(v)]++)] = static_cast<int32_t>(f);
      }
    }
  }
  return topo;
}

}  // namespace tetpress::compress_detail
