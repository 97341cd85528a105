// JSON form of the model facts that `tetpress info` prints and the mesh report embeds.
// Only the front ends (src/job, apps/, python/) build JSON: the stages return plain structs.
#pragma once

#include <nlohmann/json.hpp>

#include "tetpress/boundary_model.hpp"
#include "tetpress/model_check.hpp"

namespace tetpress {

nlohmann::json model_facts_json(const BoundaryModel& model, const ModelCheck& check);

}  // namespace tetpress
