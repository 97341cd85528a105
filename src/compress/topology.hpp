// Adjacency of a tet mesh as CSR arrays for the compression stage: vertex->tets, the edge
// list with vertex->edges, and the surface faces (hull or between labels) with vertex->faces.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "tetpress/tet_mesh.hpp"

namespace tetpress::compress_detail {

struct Csr {
  std::vector<int64_t> start;  // size n + 1
  std::vector<int32_t> item;
  int64_t begin(std::size_t i) const { return start[i]; }
  int64_t end(std::size_t i) const { return start[i + 1]; }
};

struct MeshTopology {
  Csr vertex_tets;  // item = tet * 4 + local index, per vertex in increasing tet order
  std::vector<std::array<int32_t, 2>> edges;  // (a, b), a < b, sorted
  // item = edge * 2 + (0 if the vertex is edges[e][0], 1 otherwise); per vertex by increasing
  // number (or edge_order, see build_topology) of the edge's other end.
  Csr vertex_edges;
  // Surface faces: every face with one tet (label pair {0, its label}) and every face between
  // tets of different labels a < b (once, from the tet labelled b), oriented out of the tet
  // with the larger label; sorted by (tet, k).
  std::vector<std::array<int32_t, 3>> boundary_faces;
  std::vector<std::array<int32_t, 2>> boundary_face_labels;  // per surface face: (a, b), a < b
  Csr vertex_boundary_faces;                                  // item = surface face index
};

// tets must index vertices in [0, vertex_count); labels: one per tet (all >= 1), or empty
// (every tet labelled 1). edge_order: one distinct value per vertex, or empty; each vertex's
// edges then come by increasing edge_order of their other end (the order of the vertex numbers
// edge_order gives, for a mesh renumbered from those).
MeshTopology build_topology(std::size_t vertex_count, const std::vector<Tet>& tets,
                            const std::vector<int32_t>& labels = {}, const std::vector<int32_t>& edge_order = {});

// The face of a positive tet opposite local vertex k, oriented outward.
inline std::array<int32_t, 3> outward_face(const Tet& t, int k) {
  switch (k) {
    case 0:
      return {t[1], t[2], t[3]};
    case 1:
      return {t[0], t[3], t[2]};
    case 2:
      return {t[0], t[1], t[3]};
    default:
      return {t[0], t[2], t[1]};
  }
}

}  // namespace tetpress::compress_detail
