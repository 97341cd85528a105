// One evaluation of the d-mesh: the enveloped set (25% rule, forced and barred vertices), kept
// tets, marks, boundary faces, the inadequate edges and vertices; in parallel, deterministic.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <iterator>

#include "dmesh/dmesh_internal.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/face_pairs.hpp"

namespace tetpress::dmesh_detail {
namespace {

void set_flag(std::vector<uint8_t>& flags, int32_t index) {
  std::atomic_ref<uint8_t> flag(flags[static_cast<std::size_t>(index)]);
  if (flag.load(std::memory_order_relaxed) == 0) flag.store(1, std::memory_order_relaxed);
}

// (v, x, y): boundary face (v, x, y) seen from its vertex v; the link edge x-y.
struct LinkEntry {
  int32_t v, x, y;
  friend auto operator<=>(const LinkEntry&, const LinkEntry&) = default;
};

// Number of connected components of the link edges entries[begin, end) (same v).
int link_components(const std::vector<LinkEntry>& entries, std::size_t begin, std::size_t end) {
  // Small: a vertex has a few dozen boundary faces at most; linear searches are fine.
  std::vector<int32_t> ids;
  std::vector<int32_t> parent;
  ids.reserve(2 * (end - begin));
  const auto slot = [&](int32_t id) {
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if (ids[i] == id) return static_cast<int32_t>(i);
    }
    ids.push_back(id);
    parent.push_back(static_cast<int32_t>(parent.size()));
    return static_cast<int32_t>(ids.size() - 1);
  };
  const auto find = [&](int32_t i) {
    while (parent[static_cast<std::size_t>(i)] != i) i = parent[static_cast<std::size_t>(i)];
    return i;
  };
  int components = 0;
  for (std::size_t e = begin; e < end; ++e) {
    const int32_t a = find(slot(entries[e].x));
    const int32_t b = find(slot(entries[e].y));
    if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
  for (std::size_t i = 0; i < parent.size(); ++i) {
    if (parent[i] == static_cast<int32_t>(i)) ++components;
  }
  return components;
}

}  // namespace

std::vector<uint8_t> grid_boundary_vertices(const std::vector<Tet>& tets, std::size_t vertex_count) {
  const FacePairs pairs = face_pairs(tets, vertex_count);
  if (pairs.overfull_slot >= 0) {
    const auto slot = static_cast<std::size_t>(pairs.overfull_slot);
    throw InvalidInput("grid: a face at vertex " +
                       std::to_string(smallest_face_vertex(tets[slot / 4], slot % 4)) +
                       " is shared by more than two tets");
  }
  return unshared_face_vertices(tets, vertex_count, pairs);
}

std::vector<uint8_t> box_boundary_vertices(const std::vector<Vec3>& positions) {
  Box3 box;
  for (const Vec3& p : positions) box.extend(p);
  std::vector<uint8_t> flags(positions.size(), 0);
  tbb::parallel_for(std::size_t{0}, positions.size(), [&](std::size_t v) {
    const Vec3& p = positions[v];
    bool on = false;
    for (int axis = 0; axis < 3; ++axis) on = on || p[axis] == box.min[axis] || p[axis] == box.max[axis];
    flags[v] = on ? 1 : 0;
  });
  return flags;
}

std::vector<uint8_t> failing_vertices(const WorkMesh& mesh, double ratio) {
  const auto& tets = mesh.tets;
  const auto& phi = mesh.phi;
  // The 25% rule: a vertex with phi < 0 fails when some neighbour has phi_j > -ratio * phi_i.
  std::vector<uint8_t> fails(mesh.positions.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tets.size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      const Tet& tet = tets[t];
      for (int i = 0; i < 4; ++i) {
        const double pi = phi[static_cast<std::size_t>(tet[i])];
        if (!(pi < 0.0)) continue;
        const double threshold = -ratio * pi;
        for (int j = 0; j < 4; ++j) {
          if (j != i && phi[static_cast<std::size_t>(tet[j])] > threshold) {
            set_flag(fails, tet[i]);
            break;
          }
        }
      }
    }
  });
  return fails;
}

Evaluation envelope(const WorkMesh& mesh, double ratio) {
  const std::size_t nv = mesh.positions.size();
  const std::size_t nt = mesh.tets.size();
  const auto& tets = mesh.tets;
  const auto& phi = mesh.phi;
  Evaluation ev;

  const std::vector<uint8_t> computed = mesh.fixed_fails.empty() ? failing_vertices(mesh, ratio) : std::vector<uint8_t>{};
  const std::vector<uint8_t>& fails = mesh.fixed_fails.empty() ? computed : mesh.fixed_fails;
  ev.enveloped.assign(nv, 0);
  const bool any_barred = !mesh.barred.empty();
  tbb::parallel_for(std::size_t{0}, nv, [&](std::size_t v) {
    const bool barred = any_barred && mesh.barred[v] != 0;
    ev.enveloped[v] = (mesh.forced[v] != 0 || (phi[v] < 0.0 && fails[v] == 0 && !barred)) ? 1 : 0;
  });

  // Kept tets and their vertices.
  ev.kept.assign(nt, 0);
  std::vector<uint8_t> in_dmesh(nv, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      const Tet& tet = tets[t];
      bool keep = false;
      for (const int32_t v : tet) keep = keep || ev.enveloped[static_cast<std::size_t>(v)] != 0;
      if (!keep) continue;
      ev.kept[t] = 1;
      for (const int32_t v : tet) set_flag(in_dmesh, v);
    }
  });
  ev.marked.assign(nv, 0);
  tbb::parallel_for(std::size_t{0}, nv, [&](std::size_t v) {
    ev.marked[v] = (in_dmesh[v] != 0 && ev.enveloped[v] == 0) ? 1 : 0;
  });
  DMeshPassCounts& c = ev.counts;
  for (std::size_t t = 0; t < nt; ++t) c.tets += ev.kept[t];
  for (std::size_t v = 0; v < nv; ++v) {
    c.enveloped += ev.enveloped[v] & in_dmesh[v];
    c.marked += ev.marked[v];
  }
  return ev;
}

// (d) among the edges of `layer`, the kept tets with a candidate corner (every kept tet with two
// marked corners is one).
std::vector<uint64_t> collapsing_edges(const WorkMesh& mesh, const Evaluation& ev, const std::vector<int32_t>& layer,
                                       double collapse_ratio) {
  if (!(collapse_ratio > 0.0)) return {};
  const auto& phi = mesh.phi;
  const double ratio2 = collapse_ratio * collapse_ratio;
  std::vector<uint64_t> edges = collect_sorted<uint64_t>(layer.size(), [&](std::size_t i, std::vector<uint64_t>& out) {
    const Tet& tet = mesh.tets[static_cast<std::size_t>(layer[i])];
    for (const auto& e : kTetEdges) {
      const auto a = static_cast<std::size_t>(tet[e[0]]), b = static_cast<std::size_t>(tet[e[1]]);
      if (ev.marked[a] == 0 || ev.marked[b] == 0 || !(std::min(phi[a], phi[b]) < 0.0)) continue;
      const double length2 = squared_norm(mesh.positions[a] - mesh.positions[b]);
      if (squared_norm(mesh.landing[a] - mesh.landing[b]) < ratio2 * length2) out.push_back(edge_key(tet[e[0]], tet[e[1]]));
    }
  });
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

Evaluation evaluate(const WorkMesh& mesh, double ratio, double collapse_ratio) {
  const std::size_t nv = mesh.positions.size();
  const std::size_t nt = mesh.tets.size();
  const auto& tets = mesh.tets;
  Evaluation ev = envelope(mesh, ratio);

  // Boundary faces. A face with an enveloped vertex has a kept tet on both sides unless it
  // lies on the grid's boundary, so only faces whose vertices are all marked or (enveloped and
  // possibly on the grid boundary) can be boundary faces: those seen once.
  std::vector<uint8_t> candidate(nv, 0);
  tbb::parallel_for(std::size_t{0}, nv, [&](std::size_t v) {
    candidate[v] = (ev.marked[v] != 0 || (ev.enveloped[v] != 0 && mesh.grid_boundary[v] != 0)) ? 1 : 0;
  });
  // The kept tets with a candidate corner, in order (a marked corner is a candidate): every
  // face and edge looked at below is theirs, so one sweep over all tets finds them.
  const std::vector<int32_t> layer = collect_sorted<int32_t>(nt, [&](std::size_t t, std::vector<int32_t>& out) {
    if (ev.kept[t] == 0) return;
    for (const int32_t v : tets[t]) {
      if (candidate[static_cast<std::size_t>(v)] != 0) {
        out.push_back(static_cast<int32_t>(t));
        return;
      }
    }
  });
  const std::vector<Face> faces = collect_sorted<Face>(layer.size(), [&](std::size_t i, std::vector<Face>& out) {
    const Tet& tet = tets[static_cast<std::size_t>(layer[i])];
    for (const auto& f : kTetFaces) {
      const int32_t a = tet[f[0]], b = tet[f[1]], c = tet[f[2]];
      if (candidate[static_cast<std::size_t>(a)] != 0 && candidate[static_cast<std::size_t>(b)] != 0 &&
          candidate[static_cast<std::size_t>(c)] != 0) {
        out.push_back(sorted_face(a, b, c));
      }
    }
  });
  for (std::size_t i = 0; i < faces.size();) {
    std::size_t j = i + 1;
    while (j < faces.size() && faces[j] == faces[i]) ++j;
    if (j - i == 1) ev.boundary_faces.push_back(faces[i]);
    i = j;
  }

  // Boundary edges and their face counts: (b).
  std::vector<uint64_t> boundary_edges;
  {
    std::vector<uint64_t> uses;
    uses.reserve(3 * ev.boundary_faces.size());
    for (const Face& f : ev.boundary_faces) {
      uses.push_back(edge_key(f[0], f[1]));
      uses.push_back(edge_key(f[0], f[2]));
      uses.push_back(edge_key(f[1], f[2]));
    }
    tbb::parallel_sort(uses.begin(), uses.end());
    for (std::size_t i = 0; i < uses.size();) {
      std::size_t j = i + 1;
      while (j < uses.size() && uses[j] == uses[i]) ++j;
      boundary_edges.push_back(uses[i]);
      // An edge between two enveloped vertices can only be the grid's own (on its boundary).
      if (j - i > 2 && (ev.marked[static_cast<std::size_t>(edge_lo(uses[i]))] != 0 ||
                        ev.marked[static_cast<std::size_t>(edge_hi(uses[i]))] != 0)) {
        ev.nonmanifold_edges.push_back(uses[i]);
      }
      i = j;
    }
  }

  // Internal edges of kept tets with both ends marked: (a).
  {
    std::vector<uint64_t> edges = collect_sorted<uint64_t>(layer.size(), [&](std::size_t i, std::vector<uint64_t>& out) {
      const Tet& tet = tets[static_cast<std::size_t>(layer[i])];
      for (const auto& e : kTetEdges) {
        const int32_t a = tet[e[0]], b = tet[e[1]];
        if (ev.marked[static_cast<std::size_t>(a)] != 0 && ev.marked[static_cast<std::size_t>(b)] != 0) {
          out.push_back(edge_key(a, b));
        }
      }
    });
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    std::set_difference(edges.begin(), edges.end(), boundary_edges.begin(), boundary_edges.end(),
                        std::back_inserter(ev.internal_marked_edges));
  }

  // Vertex links: (c).
  {
    std::vector<LinkEntry> entries;
    entries.reserve(3 * ev.boundary_faces.size());
    for (const Face& f : ev.boundary_faces) {
      entries.push_back({f[0], f[1], f[2]});
      entries.push_back({f[1], f[0], f[2]});
      entries.push_back({f[2], f[0], f[1]});
    }
    tbb::parallel_sort(entries.begin(), entries.end());
    std::vector<std::size_t> starts;
    for (std::size_t i = 0; i < entries.size(); ++i) {
      if (i == 0 || entries[i].v != entries[i - 1].v) starts.push_back(i);
    }
    starts.push_back(entries.size());
    const std::size_t groups = starts.size() - 1;
    std::vector<uint8_t> bad(groups, 0);
    tbb::parallel_for(std::size_t{0}, groups, [&](std::size_t g) {
      // Enveloped vertices are only on the boundary where the grid's boundary is: not ours to fix.
      const int32_t v = entries[starts[g]].v;
      bad[g] = ev.marked[static_cast<std::size_t>(v)] != 0 && link_components(entries, starts[g], starts[g + 1]) > 1 ? 1 : 0;
    });
    for (std::size_t g = 0; g < groups; ++g) {
      if (bad[g] != 0) ev.nonmanifold_vertices.push_back(entries[starts[g]].v);
    }
  }

  // Edges that the compression would crush: (d).
  ev.collapsing_edges = collapsing_edges(mesh, ev, layer, collapse_ratio);

  DMeshPassCounts& c = ev.counts;
  c.boundary_faces = static_cast<int64_t>(ev.boundary_faces.size());
  c.internal_marked_edges = static_cast<int64_t>(ev.internal_marked_edges.size());
  c.nonmanifold_edges = static_cast<int64_t>(ev.nonmanifold_edges.size());
  c.nonmanifold_vertices = static_cast<int64_t>(ev.nonmanifold_vertices.size());
  c.collapsing_edges = static_cast<int64_t>(ev.collapsing_edges.size());
  return ev;
}

}  // namespace tetpress::dmesh_detail
