// Builds the JSON object of model facts: regions, patches, region pairs, closedness, defects.
#include "tetpress/model_json.hpp"

namespace tetpress {

nlohmann::json model_facts_json(const BoundaryModel& model, const ModelCheck& check) {
  using nlohmann::json;
  json regions = json::array();
  for (const RegionFacts& region : check.regions) {
    regions.push_back({{"id", region.id},
                       {"name", region.name},
                       {"boundary_triangles", region.boundary_triangles},
                       {"patches", region.patches},
                       {"closed", region.closed()},
                       {"open_edges", region.open_edges},
                       {"oriented", region.oriented()},
                       {"unbalanced_edges", region.unbalanced_edges},
                       {"pinched_vertices", region.pinched_vertices},
                       {"enclosed_volume", region.enclosed_volume}});
  }
  json pairs = json::array();
  for (const PairFacts& pair : check.pairs)
    pairs.push_back({{"regions", {pair.regions.from, pair.regions.to}}, {"triangles", pair.triangles}});
  json patches = json::array();
  std::vector<int64_t> patch_triangles(model.patches.size(), 0);
  for (const int32_t patch : model.triangle_patch)
    if (patch >= 0 && static_cast<std::size_t>(patch) < patch_triangles.size()) ++patch_triangles[static_cast<std::size_t>(patch)];
  for (std::size_t p = 0; p < model.patches.size(); ++p) {
    patches.push_back({{"name", model.patches[p].name},
                       {"regions", {model.patches[p].regions.from, model.patches[p].regions.to}},
                       {"triangles", patch_triangles[p]}});
  }
  const ModelDefects& d = check.defects;
  return {{"source", model.source},
          {"vertices", model.vertices.size()},
          {"triangles", model.triangles.size()},
          {"bbox", {{"min", {check.bbox.min.x, check.bbox.min.y, check.bbox.min.z}},
                    {"max", {check.bbox.max.x, check.bbox.max.y, check.bbox.max.z}},
                    {"diagonal", check.bbox.diagonal()}}},
          {"closed", check.closed()},
          {"regions", regions},
          {"region_pairs", pairs},
          {"patches", patches},
          {"defects",
           {{"zero_area_triangles", d.zero_area_triangles_dropped},
            {"duplicate_triangles", d.duplicate_triangles},
            {"unreferenced_vertices", d.unreferenced_vertices},
            {"duplicate_vertex_positions", d.duplicate_vertex_positions},
            {"boundary_edges", d.boundary_edges},
            {"non_manifold_edges", d.non_manifold_edges},
            {"pinched_vertices", d.pinched_vertices},
            {"flipped_surfaces", d.flipped_surfaces}}},
          {"warnings", check.warnings}};
}

}  // namespace tetpress
