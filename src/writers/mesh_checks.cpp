// Consistency checks of a TetMesh before it is measured or written; the messages name the
// caller's subject (usually the output file) and the first offending tet or array.
#include "writers/mesh_checks.hpp"

#include <fmt/format.h>

#include <cstddef>
#include <cstdint>

#include "tetpress/errors.hpp"

namespace tetpress::detail {

void check_tet_mesh(const TetMesh& mesh, std::string_view what) {
  const auto nv = static_cast<int64_t>(mesh.vertices.size());
  if (nv > INT32_MAX) {
    throw InvalidInput(fmt::format("{}: {} vertices exceed the 32-bit index range", what, nv));
  }
  if (mesh.tet_region.size() != mesh.tets.size()) {
    throw InvalidInput(
        fmt::format("{}: {} region labels for {} tets", what, mesh.tet_region.size(), mesh.tets.size()));
  }
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    for (const int32_t v : mesh.tets[t]) {
      if (v < 0 || v >= nv) {
        throw InvalidInput(
            fmt::format("{}: tet {} has vertex index {} out of range ({} vertices)", what, t, v, nv));
      }
    }
    if (mesh.tet_region[t] < 1) {
      throw InvalidInput(
          fmt::format("{}: tet {} has region label {} (labels must be >= 1)", what, t, mesh.tet_region[t]));
    }
  }
  for (const auto& [name, values] : mesh.int_cell_data) {
    if (values.size() != mesh.tets.size()) {
      throw InvalidInput(fmt::format("{}: cell data \"{}\" has {} values for {} tets", what, name,
                                     values.size(), mesh.tets.size()));
    }
  }
}

}  // namespace tetpress::detail
