// A labelled tetrahedral mesh as the stages hand it on and the writers take it:
// positions, positively oriented tets, a region label per tet, optional per-tet integer data.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "tetpress/geometry.hpp"

namespace tetpress {

using Tet = std::array<int32_t, 4>;

struct TetMesh {
  std::vector<Vec3> vertices;
  std::vector<Tet> tets;                        // signed_volume6 > 0 for each
  std::vector<int32_t> tet_region;              // one per tet, >= 1 (0 = outside is never stored)
  std::map<int32_t, std::string> region_names;  // names of the labels in use (optional)
  // Extra integer cell data written where the format allows (e.g. "level").
  std::vector<std::pair<std::string, std::vector<int32_t>>> int_cell_data;
};

}  // namespace tetpress
