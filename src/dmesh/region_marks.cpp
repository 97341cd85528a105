// The label sets of the vertices of a labelled mesh, their marks (two or more labels) and the
// internal edges with both ends marked (on no face of the hull or between two labels).
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <iterator>
#include <string>

#include "dmesh/regions_internal.hpp"
#include "tetpress/errors.hpp"

namespace tetpress::dmesh_detail {
namespace {

struct LabelledFace {
  Face face;
  int32_t label;
  friend auto operator<=>(const LabelledFace&, const LabelledFace&) = default;
};

}  // namespace

Marks evaluate_marks(const WorkMesh& mesh, const std::vector<uint8_t>& dmesh_marked) {
  const std::size_t nv = mesh.positions.size();
  const std::size_t nt = mesh.tets.size();
  Marks out;
  out.labels.assign(nv, 0);
  for (std::size_t v = 0; v < nv; ++v)
    if (v < dmesh_marked.size() && dmesh_marked[v] != 0) out.labels[v] = 1;  // bit 0

  // Every face with its tet's label, sorted: a face seen once is on the hull, a face seen
  // twice with two labels is on a delimiting surface.
  const std::vector<LabelledFace> faces = collect_sorted<LabelledFace>(nt, [&](std::size_t t, std::vector<LabelledFace>& f) {
    const Tet& tet = mesh.tets[t];
    for (const auto& k : kTetFaces)
      f.push_back({dmesh_detail::sorted_face(tet[k[0]], tet[k[1]], tet[k[2]]), mesh.region[t]});
  });
  std::vector<uint64_t> surface_edges;
  for (std::size_t i = 0; i < faces.size();) {
    std::size_t j = i + 1;
    while (j < faces.size() && faces[j].face == faces[i].face) ++j;
    if (j - i > 2)
      throw InvalidInput("dmesh: a face is shared by " + std::to_string(j - i) + " tets (non-conforming mesh)");
    const Face& f = faces[i].face;
    const bool hull = j - i == 1;
    if (hull || faces[i].label != faces[i + 1].label) {
      if (hull)
        for (const int32_t v : f) out.labels[static_cast<std::size_t>(v)] |= 1;
      surface_edges.push_back(edge_key(f[0], f[1]));
      surface_edges.push_back(edge_key(f[0], f[2]));
      surface_edges.push_back(edge_key(f[1], f[2]));
    }
    i = j;
  }
  std::sort(surface_edges.begin(), surface_edges.end());
  surface_edges.erase(std::unique(surface_edges.begin(), surface_edges.end()), surface_edges.end());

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
