// MeshJob: checks a model against the options of a meshing run, runs the pipeline at each
// resolution asked for, refuses an invalid mesh, and builds the JSON report of each level.
#include "tetpress/mesh_job.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "tetpress/distance.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/model_json.hpp"

namespace tetpress {
namespace {

// True when every triangle of both models lies between the same two regions (unordered).
bool one_region_pair(const BoundaryModel& a, const BoundaryModel& b) {
  const auto key = [](const RegionPair& p) { return std::pair{std::min(p.from, p.to), std::max(p.from, p.to)}; };
  if (a.triangle_regions.empty()) return false;
  const auto first = key(a.triangle_regions.front());
  const auto same = [&](const RegionPair& p) { return key(p) == first; };
  return std::all_of(a.triangle_regions.begin(), a.triangle_regions.end(), same) &&
         std::all_of(b.triangle_regions.begin(), b.triangle_regions.end(), same);
}

PipelineStage parse_stage(const std::string& name) {
  if (name == "grid") return PipelineStage::grid;
  if (name == "dmesh") return PipelineStage::dmesh;
  if (name == "compress") return PipelineStage::compress;
  if (name == "finish") return PipelineStage::finish;
  throw InvalidInput(fmt::format("--stop-after {}: expected grid, dmesh, compress or finish", name));
}

// "--region-edge salt=0.5%" or "2=0.01": the region by id or name, the edge as -e.
RegionEdge parse_region_edge(const std::string& text, const BoundaryModel& model, double diagonal) {
  const std::size_t equals = text.find('=');
  if (equals == std::string::npos || equals == 0 || equals + 1 == text.size())
    throw InvalidInput(fmt::format("--region-edge {}: expected REGION=LENGTH, e.g. salt=0.5% or 2=0.01", text));
  const std::string key = text.substr(0, equals);
  RegionEdge edge;
  edge.edge_length = parse_length(text.substr(equals + 1), diagonal, "--region-edge " + key + "=");
  for (const auto& [id, name] : model.region_names) {
    if (name == key && id != 0) edge.region = id;
  }
  if (edge.region == 0) {
    std::size_t used = 0;
    int id = 0;
    try {
      id = std::stoi(key, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    std::string known;
    for (const auto& [region, name] : model.region_names) {
      if (region != 0) known += fmt::format("{}{} ({})", known.empty() ? "" : ", ", region, name);
    }
    if (used != key.size() || !model.region_names.contains(id) || id == 0)
      throw InvalidInput(fmt::format("--region-edge {}: {} names no region of {} (regions: {})", text, key,
                                     model.source, known));
    edge.region = id;
  }
  return edge;
}

// A finite number, or null (an empty side of an interface gives +infinity).
nlohmann::json finite_or_null(double value) { return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(); }


nlohmann::json quality_json(const QualitySummary& q, const BoundaryModel& model, const ModelCheck& check) {
  nlohmann::json regions = nlohmann::json::array();
  for (const RegionRow& row : region_rows(q, check)) {
    const RegionQuality empty{};
    const RegionQuality& r = row.mesh != nullptr ? *row.mesh : empty;
    const bool has_tets = row.mesh != nullptr;
    regions.push_back({{"region", row.id},
                       {"id", row.id},
                       {"name", region_name(model, row.id)},
                       {"tets", r.tets},
                       {"volume", r.volume},
                       {"input_volume", row.in_input ? nlohmann::json(row.input_volume) : nlohmann::json()},
                       {"volume_error_rel", finite_or_null(row.volume_error_rel())},
                       {"min_dihedral_deg", has_tets ? nlohmann::json(r.min_dihedral_deg) : nlohmann::json()},
                       {"max_dihedral_deg", has_tets ? nlohmann::json(r.max_dihedral_deg) : nlohmann::json()},
                       {"min_radius_ratio", has_tets ? nlohmann::json(r.min_radius_ratio) : nlohmann::json()},
                       {"mean_radius_ratio", has_tets ? nlohmann::json(r.mean_radius_ratio) : nlohmann::json()}});
  }
  return {{"vertices", q.n_vertices},
          {"tets", q.n_tets},
          {"min_dihedral_deg", q.min_dihedral_deg},
          {"max_dihedral_deg", q.max_dihedral_deg},
          {"dihedral_histogram_10deg", q.dihedral_histogram},
          {"min_dihedral_histogram_10deg", q.min_dihedral_histogram},
          {"tets_min_dihedral_below_5_10_15_20", q.n_min_dihedral_below},
          {"tets_max_dihedral_above_160", q.n_max_dihedral_above_160},
          {"min_radius_ratio", q.min_radius_ratio},
          {"mean_radius_ratio", q.mean_radius_ratio},
          {"inverted", q.n_inverted},
          {"zero_volume", q.n_zero_volume},
          {"total_volume", q.total_volume},
          {"regions", regions}};
}

nlohmann::json one_sided_json(const OneSidedDistance& d) {
  return {{"max", finite_or_null(d.max)}, {"mean", finite_or_null(d.mean)}, {"samples", d.samples}};
}

// Per region pair {a, b} (a < b, 0 = exterior): the distances between the mesh faces and the
// input triangles of that pair; null distances when one side has none.
nlohmann::json interfaces_json(const std::vector<PairFidelity>& pairs, const BoundaryModel& model,
                               double finest_edge) {
  nlohmann::json out = nlohmann::json::array();
  for (const PairFidelity& pair : pairs) {
    out.push_back({{"regions", {pair.a, pair.b}},
                   {"names", {region_name(model, pair.a), region_name(model, pair.b)}},
                   {"mesh_faces", pair.mesh_faces},
                   {"input_triangles", pair.input_triangles},
                   {"hausdorff", finite_or_null(pair.hausdorff())},
                   {"hausdorff_over_finest_edge", finite_or_null(pair.hausdorff() / finest_edge)},
                   {"mean_symmetric", finite_or_null(pair.mean_symmetric())},
                   {"mesh_to_input", one_sided_json(pair.mesh_to_input)},
                   {"input_to_mesh", one_sided_json(pair.input_to_mesh)}});
  }
  return out;
}

// The fidelity against the input without the triangles inside the winding-number solid
// (MeshJobLevel::solid_fidelity); null when there is none.
nlohmann::json solid_surface_json(const MeshJobLevel& level, double finest_edge) {
  if (level.internal_triangles == 0) return nlohmann::json();
  const Fidelity& f = level.solid_fidelity;
  return {{"internal_triangles_left_out", level.internal_triangles},
          {"crossing_triangles_pointwise", level.pointwise_triangles},
          {"hausdorff", f.hausdorff()},
          {"hausdorff_rel", f.diagonal > 0 ? f.hausdorff() / f.diagonal : 0.0},
          {"hausdorff_over_finest_edge", f.hausdorff() / finest_edge},
          {"mean_symmetric", f.mean_symmetric()},
          {"mesh_to_input", one_sided_json(f.mesh_to_input)},
          {"input_to_mesh", one_sided_json(f.input_to_mesh)}};
}

// The multi-region labelling (DESIGN §5) and where the marked vertices were aimed; null for
// a single region, whose d-mesh section says it all.
nlohmann::json regions_stage_json(const PipelineStats& stats) {
  if (!stats.multi_region) return nullptr;
  const RegionLabelStats& labels = stats.labels;
  return {{"enveloped", labels.enveloped},
          {"tets_labelled_by_centroid", labels.centroid_labelled},
          {"interface_vertices", labels.interface_vertices},
          {"junction_vertices", labels.junction_vertices},
          {"internal_edges_bisected", labels.edges_bisected},
          {"four_marked_tets_relabelled", labels.relabelled_four_marked},
          {"four_marked_tets_vertex_unmarked", labels.unmarked_four_marked},
          {"boundary_distance_queries", labels.boundary_distance_queries},
          {"interface_targets", stats.interface_targets},
          {"junction_targets", stats.junction_targets},
          {"junction_point_targets", stats.junction_point_targets},
          {"target_fallbacks", stats.target_fallbacks}};
}

// The improvement stage's figures: quality before and after, per operation counts, times.
nlohmann::json improve_json(const PipelineStats& stats) {
  if (!stats.improved) return {{"run", false}};
  const ImproveStats& s = stats.improve;
  nlohmann::json removals = nlohmann::json::object();
  nlohmann::json hull_removals = nlohmann::json::object();
  int64_t total_removals = 0, total_hull_removals = 0;
  for (std::size_t n = 1; n < s.edge_removals.size(); ++n) {
    if (s.edge_removals[n] != 0) {
      removals[std::to_string(n)] = s.edge_removals[n];
      total_removals += s.edge_removals[n];
    }
    if (s.hull_edge_removals[n] != 0) {
      hull_removals[std::to_string(n)] = s.hull_edge_removals[n];
      total_hull_removals += s.hull_edge_removals[n];
    }
  }
  return {{"run", true},
          {"min_dihedral_before_deg", s.min_dihedral_before_deg},
          {"max_dihedral_before_deg", s.max_dihedral_before_deg},
          {"min_quality_before_deg", s.min_quality_before_deg},
          {"min_dihedral_after_deg", s.min_dihedral_after_deg},
          {"max_dihedral_after_deg", s.max_dihedral_after_deg},
          {"min_quality_after_deg", s.min_quality_after_deg},
          {"target_quality_deg", stats.improve_target_deg},
          {"polish_target_deg", s.polish_target_deg},
          {"below_target_before", s.worklist_before},
          {"below_target_after", s.worklist_after},
          {"tets_before", s.tets_before},
          {"tets_after", s.tets_after},
          {"rounds", s.rounds},
          {"free_vertices_fixed", s.free_vertices_fixed},
          {"edge_removals", total_removals},
          {"edge_removals_by_ring_size", removals},
          {"hull_edge_removals", total_hull_removals},
          {"hull_edge_removals_by_ring_size", hull_removals},
          {"flips_2_3", s.flips_23},
          {"relabelled_tets", s.relabelled},
          {"vertices_inserted", s.edge_splits[0] + s.edge_splits[1]},
          {"vertices_inserted_on_surfaces", s.edge_splits[1]},
          {"edge_contractions", s.edge_contractions},
          {"contraction_attempts", s.contraction_attempts},
          {"flip_attempts", s.flip_attempts},
          {"smoothing_moves", s.smoothing_moves},
          {"vertices_smoothed", s.vertices_smoothed},
          {"vertices_moved", s.vertices_moved},
          {"halted", s.pending},
          {"halted_placed", s.pending_placed},
          {"max_distance_left", s.max_pending_distance_after},
          {"seconds",
           {{"total", s.seconds},
            {"placement", s.placement_seconds},
            {"smoothing", s.smoothing_seconds},
            {"flips", s.flip_seconds},
            {"contraction", s.contraction_seconds}}}};
}

nlohmann::json region_edges_json(const std::vector<RegionEdge>& edges, const BoundaryModel& model) {
  nlohmann::json out = nlohmann::json::array();
  for (const RegionEdge& edge : edges)
    out.push_back({{"region", edge.region}, {"name", region_name(model, edge.region)}, {"edge_length", edge.edge_length}});
  return out;
}

}  // namespace

// "0.02" in model units, or "1%" of the bbox diagonal; `option` names it in the message.
double parse_length(const std::string& text, double diagonal, const std::string& option) {
  if (text.empty()) return 0.0;
  const bool percent = text.back() == '%';
  const std::string number = percent ? text.substr(0, text.size() - 1) : text;
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(number, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != number.size() || number.empty() || !std::isfinite(value) || value <= 0.0)
    throw InvalidInput(fmt::format("{}{}{}: expected a positive length or a percentage like 1%", option,
                                   option.ends_with('=') ? "" : " ", text));
  return percent ? value / 100.0 * diagonal : value;
}

// Volume enclosed by the model: the sum over its non-exterior regions.
double input_volume(const ModelCheck& check) {
  double volume = 0.0;
  for (const RegionFacts& region : check.regions)
    if (region.id != 0) volume += region.enclosed_volume;
  return volume;
}

std::string region_name(const BoundaryModel& model, int32_t region) {
  const auto it = model.region_names.find(region);
  return it != model.region_names.end() ? it->second : (region == 0 ? "exterior" : fmt::format("region {}", region));
}

double RegionRow::volume_error_rel() const {
  return in_input && input_volume > 0.0 ? (mesh != nullptr ? mesh->volume : 0.0) / input_volume - 1.0
                                        : std::numeric_limits<double>::quiet_NaN();
}

std::vector<RegionRow> region_rows(const QualitySummary& q, const ModelCheck& check) {
  std::map<int32_t, RegionRow> rows;
  for (const RegionFacts& region : check.regions) {
    if (region.id == 0) continue;
    RegionRow& row = rows[region.id];
    row.id = region.id;
    row.input_volume = region.enclosed_volume;
    row.in_input = true;
  }
  for (const RegionQuality& region : q.regions) {
    RegionRow& row = rows[region.region];
    row.id = region.region;
    row.mesh = &region;
  }
  std::vector<RegionRow> out;
  for (const auto& [id, row] : rows) out.push_back(row);
  return out;
}


MeshJob::MeshJob(BoundaryModel model, MeshJobOptions options) : model_(std::move(model)), options_(std::move(options)) {
  const PipelineStage stop_after = parse_stage(options_.stop_after);
  ModelCheckOptions check_options;
  check_options.allow_open = options_.allow_open;
  check_ = check_model(model_, check_options);
  const SelfIntersectionReport crossings = count_self_intersections(model_, 1);
  if (!options_.allow_self_intersections && crossings.total() > 0)
    throw InvalidInput(fmt::format(
        "{}: the boundary intersects itself ({} pairs of triangles meet away from their shared corners and edges, "
        "crossing or touching, e.g. triangles {} and {}), so inside and "
        "outside are not defined; repair it first or pass --allow-self-intersections",
        model_.source, crossings.total(), crossings.examples.front().first, crossings.examples.front().second));
  for (const std::string& warning : check_.warnings) spdlog::warn("{}", warning);

  const double diagonal = check_.bbox.diagonal();
  if (!options_.max_levels.empty() && !options_.edge_lengths.empty())
    throw InvalidInput("--max-level and --edge-length exclude each other: give one of them");
  for (const int level : options_.max_levels) {
    if (level < 0 || level > 60) throw InvalidInput(fmt::format("--max-level {}: expected a level in [0, 60]", level));
    resolutions_.push_back({level, 0.0});
  }
  for (const std::string& text : options_.edge_lengths) resolutions_.push_back({-1, parse_length(text, diagonal, "--edge-length")});
  if (resolutions_.empty()) resolutions_.push_back({});  // the pipeline's default (1%, or the tolerance)
  mesh_options_.max_level = resolutions_.front().max_level;
  mesh_options_.edge_length = resolutions_.front().edge_length;
  mesh_options_.sizing.tolerance = parse_length(options_.tolerance, diagonal, "--tolerance");
  for (const std::string& text : options_.region_edges)
    mesh_options_.region_edges.push_back(parse_region_edge(text, model_, diagonal));
  if (options_.min_level < 0 || options_.min_level > 60)
    throw InvalidInput(fmt::format("--min-level {}: expected a level in [0, 60]", options_.min_level));
  if (options_.feature_levels < 0 || options_.feature_levels > 12)
    throw InvalidInput(fmt::format("--feature-levels {}: expected a count in [0, 12]", options_.feature_levels));
  if (options_.focus_levels < 0 || options_.focus_levels > 12)
    throw InvalidInput(fmt::format("--focus-levels {}: expected a count in [0, 12]", options_.focus_levels));
  if (!(options_.coarse_cell >= 0.0) || !std::isfinite(options_.coarse_cell))
    throw InvalidInput(fmt::format("--coarse-cell {}: expected a positive length", options_.coarse_cell));
  mesh_options_.min_level = options_.min_level;
  mesh_options_.coarse_cell = options_.coarse_cell;
  mesh_options_.feature_levels = options_.feature_levels;
  mesh_options_.focus_levels = options_.focus_levels;
  mesh_options_.finish = options_.finish;
  if (!options_.polish) mesh_options_.one_region_polish_target_deg = 0.0;
  mesh_options_.stop_after = stop_after;
  // A model that does not bound a solid by itself: the solid its winding numbers give.
  mesh_options_.winding_solid = !check_.closed() || crossings.total() > 0;
}

// A region whose tets' volume is off from its input volume by more than the 1% we require
// (a region about as small or thin as the finest edge; 0 tets: lost) is named in a warning.
void MeshJob::warn_of_region_volumes(const MeshJobLevel& level) const {
  constexpr double kRequired = 0.01;
  std::string regions;
  int count = 0;
  for (const RegionRow& row : region_rows(level.quality, check_)) {
    const double error = row.volume_error_rel();
    if (!std::isfinite(error) || std::abs(error) <= kRequired) continue;
    if (count++ < 4)
      regions += fmt::format("{}{} {}", regions.empty() ? "" : ", ", region_name(model_, row.id),
                             row.mesh == nullptr ? "got no tet" : fmt::format("{:+.2f}%", 100.0 * error));
  }
  if (count == 0) return;
  spdlog::warn(
      "{}: {} region(s) off by more than 1% in volume: {}{}; a finer -e / -l, or --region-edge for them, "
      "meshes them closer",
      model_.source, count, regions, count > 4 ? ", ..." : "");
}

MeshJobLevel MeshJob::finish_level(PipelineResult&& result, double seconds, const ProgressFn& progress) const {
  const auto start = std::chrono::steady_clock::now();
  MeshJobLevel level;
  level.result = std::move(result);
  level.quality = summarize_quality(level.result.mesh);
  const QualitySummary& quality = level.quality;
  if (quality.n_inverted > 0 || quality.n_zero_volume > 0 || quality.n_nonpositive > 0)
    throw MeshingFailed(fmt::format("{} inverted and {} zero-volume tets: refusing to write them", quality.n_inverted,
                                    quality.n_zero_volume));
  level.seconds = seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // How far the boundary is from the input (not part of the meshing time).
  const PipelineStage stop_after = mesh_options_.stop_after;
  level.fitted = stop_after == PipelineStage::compress || stop_after == PipelineStage::finish;
  if (level.fitted && !mesh_options_.winding_solid) warn_of_region_volumes(level);
  if (level.fitted && options_.measure_fidelity) {
    // The boundary faces before the evaluation's time: the writer takes them from here.
    level.boundary = boundary_faces(level.result.mesh);
    const auto evaluate_start = std::chrono::steady_clock::now();
    const std::string stage = resolutions_.size() > 1 ? fmt::format("fidelity l{}", level.result.stats.global_level) : "fidelity";
    if (progress) progress(stage, 0.0);
    const BoundaryModel surface = mesh_boundary(level.result.mesh, *level.boundary);
    const std::vector<uint8_t>& internal = level.result.internal_triangles;
    level.internal_triangles = std::count(internal.begin(), internal.end(), uint8_t{1});
    // With internal triangles the solid's surface is measured too: the two halves of the stage.
    const double share = level.internal_triangles > 0 ? 0.5 : 1.0;
    FidelityParams params;
    if (progress) params.progress = [&](double fraction) { progress(stage, share * fraction); };
    // Where the solid's surface is the whole input (no triangle inside the solid or crossing
    // another) between one pair of regions, the pipeline's focus check measured the whole
    // input -> mesh already, by the same call: its figures are the global and the pair's.
    const std::optional<OneSidedDistance>& checked = level.result.solid_input_to_mesh;
    const std::vector<uint8_t>& crossing = level.result.crossing_triangles;
    const bool whole_checked = checked && level.internal_triangles == 0 &&
                               std::find(crossing.begin(), crossing.end(), uint8_t{1}) == crossing.end() &&
                               one_region_pair(model_, surface);
    params.measure_input_to_mesh = !whole_checked;
    level.fidelity = measure_fidelity_report(model_, surface, params);
    if (whole_checked) {
      level.fidelity.global.input_to_mesh = *checked;
      for (PairFidelity& pair : level.fidelity.pairs)
        if (pair.measured()) pair.input_to_mesh = *checked;
    }
    if (level.internal_triangles > 0) {
      // The solid's surface: the triangles not inside it, point by point where a triangle
      // crosses another (its role may change along it): cow -e 1%: input to mesh 1.04 finest
      // edges with such triangles taken whole, 0.75 point by point.
      // Input -> mesh as the pipeline's focus check measured it where it did (the same call).
      FidelityParams solid_params = params;
      if (progress) solid_params.progress = [&](double fraction) { progress(stage, 0.5 + 0.5 * fraction); };
      solid_params.measure_input_to_mesh = !checked.has_value();
      level.solid_fidelity =
          measure_solid_surface_fidelity(model_, internal, crossing, level.result.solid.get(), surface, solid_params,
                                         &level.pointwise_triangles);
      if (checked) level.solid_fidelity.input_to_mesh = *checked;
    }
    level.lost = find_lost_parts(model_, level.result.mesh, level.result.stats.finest_edge_length);
    if (level.lost.lost > 0)
      spdlog::warn(
          "{}: {} of its {} connected surfaces ({} triangles, the largest {:.3g} across) got no tet within a "
          "finest edge ({:.3g}) of them: too small or thin for this level; a finer -e / -l (or --region-edge) "
          "keeps them",
          model_.source, level.lost.lost, level.lost.parts, level.lost.lost_triangles,
          level.lost.largest_lost_extent, level.result.stats.finest_edge_length);
    if (progress) progress(stage, 1.0);
    level.evaluate_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - evaluate_start).count();
  }
  return level;
}

void MeshJob::run(const ProgressFn& progress, const std::function<void(MeshJobLevel&)>& on_level) const {
  auto start = std::chrono::steady_clock::now();
  const auto since_start = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  if (resolutions_.size() == 1) {
    PipelineResult result = run_pipeline(model_, mesh_options_, progress);
    MeshJobLevel level = finish_level(std::move(result), since_start(), progress);
    on_level(level);
    return;
  }
  run_pipeline_levels(
      model_, mesh_options_, resolutions_,
      [&](PipelineResult&& result) {
        MeshJobLevel level = finish_level(std::move(result), since_start(), progress);
        on_level(level);
        start = std::chrono::steady_clock::now();  // the next level's time starts here
      },
      progress);
}

nlohmann::json MeshJob::level_report(const MeshJobLevel& level, const std::string& output, double total_seconds) const {
  nlohmann::json timings = nlohmann::json::object();
  nlohmann::json peak_mb = nlohmann::json::object();
  const PipelineStats& stats = level.result.stats;
  for (const StageTiming& timing : stats.timings) {
    // A stage that ran in several passes (--tolerance): its seconds summed, its highest peak.
    const double before = timings.contains(timing.stage) ? timings[timing.stage].get<double>() : 0.0;
    const double peak = peak_mb.contains(timing.stage) ? peak_mb[timing.stage].get<double>() : 0.0;
    timings[timing.stage] = before + timing.seconds;
    peak_mb[timing.stage] = std::max(peak, static_cast<double>(timing.peak_rss_bytes) / (1024.0 * 1024.0));
  }
  const QualitySummary& quality = level.quality;
  const Fidelity& fidelity = level.fidelity.global;
  const bool fitted = level.fitted;
  return {
      {"tetpress_version", "0.1.0"},
      {"input", model_facts_json(model_, check_)},
      {"options",
       {{"max_level", stats.max_level},
        {"finest_edge_length", stats.finest_edge_length},
        {"coarse_cell", stats.coarse_cell},
        {"feature_levels", options_.feature_levels},
        {"focus_levels", options_.focus_levels},
        {"feature_max_level", stats.feature_max_level},
        {"min_level", options_.min_level},
        {"global_level", stats.global_level},
        {"global_edge_length", stats.global_edge_length},
        {"tolerance", stats.tolerance},
        {"tolerance_passes", stats.tolerance_passes},
        {"region_edges", region_edges_json(mesh_options_.region_edges, model_)},
        {"stop_after", options_.stop_after},
        {"output", output}}},
      {"grid",
       {{"tets", stats.grid_tets},
        {"vertices", stats.grid_vertices},
        {"split_diamonds", stats.grid_split_diamonds},
        {"diamond_flips", stats.grid_diamond_flips}}},
      {"dmesh",
       {{"passes", stats.dmesh.passes},
        {"edges_bisected", stats.dmesh.edges_bisected},
        {"vertices_enveloped_later", stats.dmesh.vertices_enveloped_later},
        {"collapsing_edges_left", stats.dmesh.collapsing_edges_left},
        {"tets", stats.dmesh.tets},
        {"enveloped", stats.dmesh.enveloped},
        {"marked", stats.dmesh.marked}}},
      {"regions", regions_stage_json(stats)},
      {"winding_solid",
       {{"used", mesh_options_.winding_solid},
        {"internal_triangles", stats.solid_internal_triangles},
        {"sheet_triangles", stats.solid_sheet_triangles},
        {"focus_triangles", stats.focus_triangles},
        {"focus_first_input_to_mesh_over_finest_edge", stats.focus_triangles > 0
                                                            ? nlohmann::json(stats.focus_first_input_to_mesh /
                                                                             stats.finest_edge_length)
                                                            : nlohmann::json()}}},
      {"compress",
       {{"steps", stats.compress_steps},
        {"marked", stats.marked},
        {"arrived", stats.arrived},
        {"halted", stats.stuck},
        {"still_moving", stats.still_moving},
        {"stalled", stats.compress_stalled},
        {"max_distance_left", stats.max_distance_left},
        {"mean_distance_left", stats.mean_distance_left},
        {"min_height_ratio", stats.min_height_ratio}}},
      {"improve", improve_json(stats)},
      {"quality", quality_json(quality, model_, check_)},
      {"fidelity",
       {{"measured", fitted && options_.measure_fidelity},
        {"bbox_diagonal", fidelity.diagonal},
        {"hausdorff", fidelity.hausdorff()},
        {"hausdorff_rel", fidelity.diagonal > 0 ? fidelity.hausdorff() / fidelity.diagonal : 0.0},
        {"hausdorff_over_finest_edge", fidelity.hausdorff() / stats.finest_edge_length},
        {"mean_symmetric", fidelity.mean_symmetric()},
        {"tolerance", stats.tolerance},
        {"within_tolerance",
         stats.tolerance > 0.0 ? nlohmann::json(fidelity.hausdorff() <= stats.tolerance) : nlohmann::json()},
        {"mesh_to_input",
         {{"max", fidelity.mesh_to_input.max},
          {"mean", fidelity.mesh_to_input.mean},
          {"samples", fidelity.mesh_to_input.samples}}},
        {"input_to_mesh",
         {{"max", fidelity.input_to_mesh.max},
          {"mean", fidelity.input_to_mesh.mean},
          {"samples", fidelity.input_to_mesh.samples}}},
        {"volume_input", input_volume(check_)},
        {"volume_mesh", quality.total_volume},
        {"volume_error_rel",
         input_volume(check_) > 0 ? quality.total_volume / input_volume(check_) - 1.0 : 0.0},
        {"interfaces", interfaces_json(level.fidelity.pairs, model_, stats.finest_edge_length)},
        {"solid_surface", solid_surface_json(level, stats.finest_edge_length)},
        {"input_parts", level.lost.parts},
        {"lost_parts",
         {{"count", level.lost.lost},
          {"triangles", level.lost.lost_triangles},
          {"largest_extent", level.lost.largest_lost_extent}}}}},
      {"evaluate_seconds", level.evaluate_seconds},
      {"seconds", timings},
      {"peak_memory_mb", peak_mb},  // the process's peak resident memory at each stage's end
      {"total_seconds", total_seconds},
      {"tets_per_second", total_seconds > 0.0 ? static_cast<double>(quality.n_tets) / total_seconds : 0.0}};
}

nlohmann::json MeshJob::levels_report(const std::vector<nlohmann::json>& levels, double total_seconds) const {
  int64_t tets = 0;
  for (const nlohmann::json& level : levels) tets += level["quality"]["tets"].get<int64_t>();
  return {{"tetpress_version", "0.1.0"},
          {"input", model_facts_json(model_, check_)},
          {"levels", levels},
          {"total_seconds", total_seconds},
          {"tets", tets},
          {"tets_per_second", total_seconds > 0.0 ? static_cast<double>(tets) / total_seconds : 0.0}};
}

}  // namespace tetpress
