// JSON form of the model facts that `tetpress info` prints and the mesh report embeds.
// Only apps/ builds JSON: the library returns plain structs.
#pragma once

#include <nlohmann/json.hpp>

#include "tetpress/boundary_model.hpp"
#include "tetpress/model_check.hpp"

namespace tetpress::app {

nlohmann::json model_facts_json(const BoundaryModel& model, const ModelCheck& check);

}  // namespace tetpress::app
