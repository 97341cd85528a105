// `tetpress info INPUT...`: reads and checks a boundary model and prints its facts as JSON.
// Open or defective models are reported, not refused; unreadable input is an error.
#include <iostream>

#include "commands.hpp"
#include "tetpress/model_json.hpp"
#include "tetpress/distance.hpp"
#include "tetpress/io.hpp"
#include "tetpress/model_check.hpp"
#include "tetpress/winding_solid.hpp"

namespace tetpress::app {

int run_info(const InfoOptions& options) {
  BoundaryModel model = read_boundary_model(options.inputs);
  ModelCheckOptions check_options;
  check_options.allow_open = true;  // report, don't refuse
  const ModelCheck check = check_model(model, check_options);
  nlohmann::json facts = model_facts_json(model, check);
  const SelfIntersectionReport crossings = count_self_intersections(model);
  facts["defects"]["self_intersecting_pairs"] = crossings.disjoint_pairs;
  facts["defects"]["self_intersecting_pairs_sharing_a_vertex"] = crossings.vertex_sharing_pairs;
  // An open or self-intersecting model: the holes, and the solid its winding numbers give
  // (what the mesher meshes with --allow-open / --allow-self-intersections; sheets left out).
  const BoundaryModel hull = outer_boundary(model);
  const HoleFacts holes = hole_facts(hull);
  facts["holes"] = {{"count", holes.perimeters.size()},
                    {"longest_perimeter", holes.perimeters.empty() ? 0.0 : holes.perimeters.front()},
                    {"perimeters", holes.perimeters}};
  if (!check.closed() || crossings.total() > 0) {
    const WindingSolid solid(hull, {});
    const WindingSolidStats s = solid.stats();
    Box3 box = check.bbox;
    const Vec3 pad = 0.01 * box.size();
    box.extend(box.min - pad);
    box.extend(box.max + pad);
    constexpr int kCells = 96;
    facts["winding_solid"] = {{"bounding_triangles", s.bounding},
                              {"internal_triangles", s.internal},
                              {"sheet_triangles", s.sheet},
                              {"volume_estimate", winding_volume(solid, box, kCells)},
                              {"volume_estimate_cells", kCells}};
  }
  std::cout << facts.dump(1) << '\n';
  return 0;
}

}  // namespace tetpress::app
