// The label sets of the vertices of a labelled mesh, their marks (two or more labels) and the
// internal edges with both ends marked (on no face of the hull or between two labels).
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cstdint>
#include <iterator>
#include <string>

#include "dmesh/regions_internal.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/face_pairs.hpp"

namespace tetpress::dmesh_detail {

Marks evaluate_marks(const WorkMesh& mesh, const std::vector<uint8_t>& dmesh_marked) {
  const std::size_t nv = mesh.positions.size();
  const std::size_t nt = mesh.tets.size();
  Marks out;
  out.labels.assign(nv, 0);
  for (std::size_t v = 0; v < nv; ++v)
    if (v < dmesh_marked.size() && dmesh_marked[v] != 0) out.labels[v] = 1;  // bit 0

  // The faces glued to each face (face_pairs): a face of one tet is on the hull, a face
  // between two labels on a delimiting surface (its edges taken from the lower of its two slots).
  const FacePairs pairs = face_pairs(mesh.tets, nv);
  if (pairs.overfull_slot >= 0) {
    const auto slot = static_cast<std::size_t>(pairs.overfull_slot);
    throw InvalidInput("dmesh: a face at vertex " +
                       std::to_string(smallest_face_vertex(mesh.tets[slot / 4], slot % 4)) +
                       " is shared by more than two tets (non-conforming mesh)");
  }
  const auto on_surface = [&](std::size_t slot) {
    const int32_t partner = pairs.partner[slot];
    return partner < 0 || (static_cast<std::size_t>(partner) > slot &&
                           mesh.region[slot / 4] != mesh.region[static_cast<std::size_t>(partner) / 4]);
  };
  std::vector<uint64_t> surface_edges =
      collect_sorted<uint64_t>(nt, [&](std::size_t t, std::vector<uint64_t>& e) {
        const Tet& tet = mesh.tets[t];
        for (std::size_t k = 0; k < 4; ++k) {
          if (!on_surface(4 * t + k)) continue;
          const Face f =
              dmesh_detail::sorted_face(tet[kTetFaces[k][0]], tet[kTetFaces[k][1]], tet[kTetFaces[k][2]]);
          e.push_back(edge_key(f[0], f[1]));
          e.push_back(edge_key(f[0], f[2]));
          e.push_back(edge_key(f[1], f[2]));
        }
      });
  surface_edges.erase(std::unique(surface_edges.begin(), surface_edges.end()), surface_edges.end());
  for (std::size_t t = 0; t < nt; ++t)
    for (std::size_t k = 0; k < 4; ++k)
      if (pairs.partner[4 * t + k] < 0)
        for (std::size_t j = 0; j < 4; ++j)
          if (j != k) out.labels[static_cast<std::size_t>(mesh.tets[t][j])] |= 1;

  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      const uint64_t bit = uint64_t{1} << mesh.region[t];
      for (const int32_t v : mesh.tets[t]) {
        std::atomic_ref<uint64_t> slot(out.labels[static_cast<std::size_t>(v)]);
        if ((slot.load(std::memory_order_relaxed) & bit) == 0) slot.fetch_or(bit, std::memory_order_relaxed);
      }
    }
  });
  out.marked.assign(nv, 0);
  tbb::parallel_for(std::size_t{0}, nv, [&](std::size_t v) { out.marked[v] = std::popcount(out.labels[v]) >= 2 ? 1 : 0; });

  std::vector<uint64_t> edges = collect_sorted<uint64_t>(nt, [&](std::size_t t, std::vector<uint64_t>& e) {
    const Tet& tet = mesh.tets[t];
    for (const auto& k : kTetEdges) {
      const int32_t a = tet[k[0]], b = tet[k[1]];
      if (out.marked[static_cast<std::size_t>(a)] != 0 && out.marked[static_cast<std::size_t>(b)] != 0)
        e.push_back(edge_key(a, b));
    }
  });
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::set_difference(edges.begin(), edges.end(), surface_edges.begin(), surface_edges.end(),
                      std::back_inserter(out.internal_marked_edges));
  return out;
}

}  // namespace tetpress::dmesh_detail
