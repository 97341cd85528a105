// Facts about a BoundaryModel that every stage may ask for.
#include "tetpress/boundary_model.hpp"

#include <utility>

namespace tetpress {

Box3 bounding_box(const BoundaryModel& model) {
  Box3 box;
  for (const Triangle& triangle : model.triangles) {
    for (const int32_t vertex : triangle) box.extend(model.vertices[static_cast<std::size_t>(vertex)]);
  }
  return box;
}

// See boundary_model.hpp.
BoundaryModel outer_boundary(const BoundaryModel& model) {
  BoundaryModel hull;
  hull.vertices = model.vertices;
  hull.source = model.source;
  hull.region_names = {{0, "exterior"}, {1, "model"}};
  hull.patches = {{"outer boundary", {1, 0}}};
  for (std::size_t t = 0; t < model.triangles.size(); ++t) {
    const RegionPair& pair = model.triangle_regions[t];
    if (pair.from != 0 && pair.to != 0) continue;
    Triangle triangle = model.triangles[t];
    if (pair.from == 0) std::swap(triangle[1], triangle[2]);  // make it point out of M
    hull.triangles.push_back(triangle);
    hull.triangle_regions.push_back({1, 0});
    hull.triangle_patch.push_back(0);
  }
  return hull;
}

}  // namespace tetpress
