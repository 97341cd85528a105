// Face adjacency of a tet mesh in linear time: for every face of every tet, the face of the
// other tet glued to it (faces bucketed by their smallest vertex, each bucket sorted).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "tetpress/tet_mesh.hpp"

namespace tetpress {

struct FacePairs {
  // Per face slot 4 t + k (the face of tet t opposite its corner k): the slot of the other
  // tet's face with the same three vertices, or -1 when no other tet has it.
  std::vector<int32_t> partner;
  // A slot of a face that three or more tets share (then `partner` is not meaningful there),
  // or -1: the mesh is conforming.
  int64_t overfull_slot = -1;
};

// tets index vertices in [0, vertex_count); deterministic for any thread count.
FacePairs face_pairs(const std::vector<Tet>& tets, std::size_t vertex_count);

// 1 on every vertex of a face that no other tet shares (the mesh's boundary), else 0.
std::vector<uint8_t> unshared_face_vertices(const std::vector<Tet>& tets, std::size_t vertex_count,
                                            const FacePairs& pairs);

}  // namespace tetpress
