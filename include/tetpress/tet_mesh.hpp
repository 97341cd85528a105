// A labelled tetrahedral mesh as the stages hand it on (positions, positively oriented tets, a
// region label and optional integer data per tet), and a tet's edges: keys, the longest one.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "tetpress/edge_key.hpp"
#include "tetpress/geometry.hpp"

namespace tetpress {

using Tet = std::array<int32_t, 4>;

// The six edges of a tet as pairs of its corners; an edge index below is one of these.
constexpr std::array<std::array<int, 2>, 6> kTetEdges = {{{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}};

// The index in kTetEdges of the strictly longest edge of `tet`, -1 on a tie. For a BMT tet it
// is the refinement edge: in each of the three Maubach shapes the refinement edge is the unique
// longest edge (its squared length is 3/2, 2 and 4/3 times the next one), so the rounding of
// lattice positions cannot change it.
inline int longest_edge(const std::vector<Vec3>& positions, const Tet& tet) {
  int longest = -1;
  double longest_length2 = -1.0;
  bool tie = false;
  for (int e = 0; e < 6; ++e) {
    const auto& ends = kTetEdges[static_cast<std::size_t>(e)];
    const double length2 = squared_norm(positions[static_cast<std::size_t>(tet[static_cast<std::size_t>(ends[0])])] -
                                        positions[static_cast<std::size_t>(tet[static_cast<std::size_t>(ends[1])])]);
    if (length2 > longest_length2) {
      longest = e;
      longest_length2 = length2;
      tie = false;
    } else if (length2 == longest_length2) {
      tie = true;
    }
  }
  return tie ? -1 : longest;
}

struct TetMesh {
  std::vector<Vec3> vertices;
  std::vector<Tet> tets;                        // signed_volume6 > 0 for each
  std::vector<int32_t> tet_region;              // one per tet, >= 1 (0 = outside is never stored)
  std::map<int32_t, std::string> region_names;  // names of the labels in use (optional)
  // Extra integer cell data written where the format allows (e.g. "level").
  std::vector<std::pair<std::string, std::vector<int32_t>>> int_cell_data;
};

}  // namespace tetpress
