// `tetpress info INPUT...`: reads and checks a boundary model and prints its facts as JSON.
// Open or defective models are reported, not refused; unreadable input is an error.
#include <iostream>

#include "commands.hpp"
#include "model_json.hpp"
#include "tetpress/distance.hpp"
#include "tetpress/io.hpp"
#include "tetpress/model_check.hpp"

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
  std::cout << facts.dump(1) << '\n';
  return 0;
}

}  // namespace tetpress::app
