// Boundary and interface faces of a labelled tet mesh: the faces matched by face_pairs, then
// gathered per region pair in tet order.
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <map>
#include <utility>

#include "tetpress/errors.hpp"
#include "tetpress/face_pairs.hpp"
#include "tetpress/quality.hpp"
#include "writers/mesh_checks.hpp"

namespace tetpress {

namespace {

// Face f of a positively oriented tet (the face opposite vertex f), ordered so that its
// right-hand-rule normal points out of the tet.
constexpr int kOutwardFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

std::array<int32_t, 3> face_vertices(const Tet& tet, int f) {
  return {tet[static_cast<std::size_t>(kOutwardFace[f][0])],
          tet[static_cast<std::size_t>(kOutwardFace[f][1])],
          tet[static_cast<std::size_t>(kOutwardFace[f][2])]};
}

}  // namespace

std::vector<FacePatch> boundary_faces(const TetMesh& mesh) {
  detail::check_tet_mesh(mesh, "boundary_faces");
  const std::size_t nt = mesh.tets.size();
  const std::size_t nv = mesh.vertices.size();
  const std::size_t nf = 4 * nt;

  const FacePairs pairs = face_pairs(mesh.tets, nv);
  if (pairs.overfull_slot >= 0) {
    const auto slot = static_cast<std::size_t>(pairs.overfull_slot);
    const auto tri = face_vertices(mesh.tets[slot / 4], static_cast<int>(slot % 4));
    throw InvalidInput(fmt::format("boundary_faces: face ({}, {}, {}) of tet {} is shared by more than two tets",
                                   tri[0], tri[1], tri[2], slot / 4));
  }
  // other[face] = the label on the far side of a face to be emitted (0 = hull), -1 otherwise.
  // A face between two labels is emitted once, by the tet with the larger label.
  std::vector<int32_t> other(nf, -1);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const int32_t partner = pairs.partner[i];
      if (partner < 0) {
        other[i] = 0;
        continue;
      }
      const int32_t mine = mesh.tet_region[i / 4];
      const int32_t across = mesh.tet_region[static_cast<std::size_t>(partner) / 4];
      if (mine > across) other[i] = across;
    }
  });

  std::map<std::pair<int32_t, int32_t>, FacePatch> by_pair;  // key (b, a)
  for (std::size_t i = 0; i < nf; ++i) {
    if (other[i] < 0) {
      continue;
    }
    const std::size_t t = i / 4;
    const int32_t a = mesh.tet_region[t];
    FacePatch& patch = by_pair[{other[i], a}];
    patch.a = a;
    patch.b = other[i];
    patch.triangles.push_back(face_vertices(mesh.tets[t], static_cast<int>(i % 4)));
    patch.tets.push_back(static_cast<int32_t>(t));
  }
  std::vector<FacePatch> out;
  out.reserve(by_pair.size());
  for (auto& [key, patch] : by_pair) {
    out.push_back(std::move(patch));
  }
  return out;
}

}  // namespace tetpress
