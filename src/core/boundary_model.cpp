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

namespace {

// The triangles for which orient(regions) is 1 (as they are) or -1 (flipped; 0: left out), as
// the boundary of one region 1 against the exterior 0.
template <class Orient>
BoundaryModel one_region_part(const BoundaryModel& model, const char* region_name, const char* patch_name,
                              Orient orient) {
  BoundaryModel part;
  part.vertices = model.vertices;
  part.source = model.source;
  part.region_names = {{0, "exterior"}, {1, region_name}};
  part.patches = {{patch_name, {1, 0}}};
  for (std::size_t t = 0; t < model.triangles.size(); ++t) {
    const int side = orient(model.triangle_regions[t]);
    if (side == 0) continue;
    Triangle triangle = model.triangles[t];
    if (side < 0) std::swap(triangle[1], triangle[2]);
    part.triangles.push_back(triangle);
    part.triangle_regions.push_back({1, 0});
    part.triangle_patch.push_back(0);
  }
  return part;
}

}  // namespace

// See boundary_model.hpp.
BoundaryModel outer_boundary(const BoundaryModel& model) {
  // Pointing out of M: a triangle whose `from` is the exterior is flipped.
  return one_region_part(model, "model", "outer boundary", [](const RegionPair& pair) {
    if (!faces_exterior(pair)) return 0;
    return pair.from == 0 ? -1 : 1;
  });
}

BoundaryModel region_boundary(const BoundaryModel& model, int32_t r) {
  return one_region_part(model, "region", "boundary", [r](const RegionPair& pair) {
    if (pair.from != r && pair.to != r) return 0;
    return pair.to == r ? -1 : 1;
  });
}

}  // namespace tetpress
