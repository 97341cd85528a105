// Internal: validation shared by the distance-stage constructors (indices, regions, finiteness).
// Throws InvalidInput with a one-line message naming the model's source.
#pragma once

#include <cstdint>
#include <string>

#include "tetpress/boundary_model.hpp"
#include "tetpress/errors.hpp"

namespace tetpress::detail {

inline constexpr int32_t max_region_id = 65535;

// Returns 1 + the largest region id.
inline int32_t check_model(const BoundaryModel& model) {
  const std::string src = model.source.empty() ? std::string("boundary model") : model.source;
  if (model.triangle_regions.size() != model.triangles.size()) {
    throw InvalidInput(src + ": " + std::to_string(model.triangle_regions.size()) +
                       " region pairs for " + std::to_string(model.triangles.size()) +
                       " triangles");
  }
  for (std::size_t v = 0; v < model.vertices.size(); ++v) {
    if (!is_finite(model.vertices[v])) {
      throw InvalidInput(src + ": vertex " + std::to_string(v) + " is not finite");
    }
  }
  const auto nv = static_cast<int64_t>(model.vertices.size());
  int32_t slots = 1;
  for (std::size_t t = 0; t < model.triangles.size(); ++t) {
    for (const int32_t v : model.triangles[t]) {
      if (v < 0 || v >= nv) {
        throw InvalidInput(src + ": triangle " + std::to_string(t) + " vertex index " +
                           std::to_string(v) + " out of range (" + std::to_string(nv) +
                           " vertices)");
      }
    }
    for (const int32_t r : {model.triangle_regions[t].from, model.triangle_regions[t].to}) {
      if (r < 0 || r > max_region_id) {
        throw InvalidInput(src + ": triangle " + std::to_string(t) + " region id " +
                           std::to_string(r) + " out of range [0, " +
                           std::to_string(max_region_id) + "]");
      }
      slots = std::max(slots, r + 1);
    }
  }
  return slots;
}

}  // namespace tetpress::detail
