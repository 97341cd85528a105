// Facts about a BoundaryModel that every stage may ask for.
#include "tetpress/boundary_model.hpp"

namespace tetpress {

Box3 bounding_box(const BoundaryModel& model) {
  Box3 box;
  for (const Triangle& triangle : model.triangles) {
    for (const int32_t vertex : triangle) box.extend(model.vertices[static_cast<std::size_t>(vertex)]);
  }
  return box;
}

}  // namespace tetpress
