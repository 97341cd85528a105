// `tetpress INPUT... -o OUT`: reads and checks the model, runs the pipeline, writes the mesh
// and the JSON report (both atomically) and prints a short summary on stderr.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "model_json.hpp"
#include "tetpress/distance.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/fidelity.hpp"
#include "tetpress/io.hpp"
#include "tetpress/model_check.hpp"
#include "tetpress/pipeline.hpp"
#include "tetpress/quality.hpp"
#include "tetpress/writers.hpp"

namespace tetpress::app {
namespace {

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

void require_known_output(const std::filesystem::path& output) {
  const std::string ext = lower_extension(output);
  if (ext != ".msh" && ext != ".mesh" && ext != ".vtu" && ext != ".node" && ext != ".ele")
    throw InvalidInput(fmt::format("{}: unsupported output format '{}' (supported: .msh, .mesh, .vtu, .node/.ele)",
                                   output.string(), ext));
  const std::filesystem::path folder = output.has_parent_path() ? output.parent_path() : ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
    throw IoError(fmt::format("{}: the folder {} does not exist", output.string(), folder.string()));
}

PipelineStage parse_stage(const std::string& name) {
  if (name == "grid") return PipelineStage::grid;
  if (name == "dmesh") return PipelineStage::dmesh;
  if (name == "compress") return PipelineStage::compress;
  if (name == "finish") return PipelineStage::finish;
  throw InvalidInput(fmt::format("--stop-after {}: expected grid, dmesh, compress or finish", name));
}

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

void write_text_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path temporary = path.string() + ".tmp-tetpress";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(temporary, ec);
      throw IoError(fmt::format("{}: cannot write file", path.string()));
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    throw IoError(fmt::format("{}: cannot write file", path.string()));
  }
}

// Volume enclosed by the model: the sum over its non-exterior regions.
double input_volume(const ModelCheck& check) {
  double volume = 0.0;
  for (const RegionFacts& region : check.regions)
    if (region.id != 0) volume += region.enclosed_volume;
  return volume;
}

// A finite number, or null (an empty side of an interface gives +infinity).
nlohmann::json finite_or_null(double value) { return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(); }

std::string region_name(const BoundaryModel& model, int32_t region) {
  const auto it = model.region_names.find(region);
  return it != model.region_names.end() ? it->second : (region == 0 ? "exterior" : fmt::format("region {}", region));
}

// Per region: the mesh's tets and figures beside the input's enclosed volume, for every region
// of the input or the mesh (a region the mesh lost has 0 tets and null angles).
struct RegionRow {
  int32_t id = 0;
  const RegionQuality* mesh = nullptr;  // null: no tet carries the label
  double input_volume = 0.0;
  bool in_input = false;
  double volume_error_rel() const {
    return in_input && input_volume > 0.0 ? (mesh != nullptr ? mesh->volume : 0.0) / input_volume - 1.0
                                          : std::numeric_limits<double>::quiet_NaN();
  }
};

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

// 1234567 -> "1,234,567".
std::string with_thousands(int64_t value) {
  std::string digits = std::to_string(value < 0 ? -value : value);
  std::string out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return value < 0 ? "-" + out : out;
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
          {"flip_attempts", s.flip_attempts},
          {"smoothing_moves", s.smoothing_moves},
          {"vertices_smoothed", s.vertices_smoothed},
          {"vertices_moved", s.vertices_moved},
          {"halted", s.pending},
          {"halted_placed", s.pending_placed},
          {"max_distance_left", s.max_pending_distance_after},
          {"seconds", {{"total", s.seconds}, {"placement", s.placement_seconds}, {"smoothing", s.smoothing_seconds},
                       {"flips", s.flip_seconds}, {"contraction", s.contraction_seconds}}}};
}

nlohmann::json region_edges_json(const std::vector<RegionEdge>& edges, const BoundaryModel& model) {
  nlohmann::json out = nlohmann::json::array();
  for (const RegionEdge& edge : edges)
    out.push_back({{"region", edge.region}, {"name", region_name(model, edge.region)}, {"edge_length", edge.edge_length}});
  return out;
}

}  // namespace

int run_mesh(const MeshCommandOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  require_known_output(options.output);
  const PipelineStage stop_after = parse_stage(options.stop_after);

  BoundaryModel model = read_boundary_model(options.inputs);
  ModelCheckOptions check_options;
  check_options.allow_open = options.allow_open;
  const ModelCheck check = check_model(model, check_options);
  const SelfIntersectionReport crossings = count_self_intersections(model, 1);
  if (!options.allow_self_intersections) {
    if (crossings.total() > 0)
      throw InvalidInput(fmt::format(
          "{}: the boundary intersects itself ({} crossing triangle pairs, e.g. triangles {} and {}), so inside and "
          "outside are not defined; repair it first or pass --allow-self-intersections",
          model.source, crossings.total(), crossings.examples.front().first, crossings.examples.front().second));
  }
  for (const std::string& warning : check.warnings) spdlog::warn("{}", warning);

  MeshOptions mesh_options;
  mesh_options.max_level = options.max_level;
  mesh_options.edge_length = parse_length(options.edge_length, check.bbox.diagonal(), "--edge-length");
  mesh_options.sizing.tolerance = parse_length(options.tolerance, check.bbox.diagonal(), "--tolerance");
  for (const std::string& text : options.region_edges)
    mesh_options.region_edges.push_back(parse_region_edge(text, model, check.bbox.diagonal()));
  mesh_options.min_level = options.min_level;
  mesh_options.coarse_cell = options.coarse_cell;
  mesh_options.feature_levels = options.feature_levels;
  mesh_options.finish = options.finish;
  mesh_options.stop_after = stop_after;
  // A model that does not bound a solid by itself: the solid its winding numbers give.
  mesh_options.winding_solid = !check.closed() || crossings.total() > 0;

  ProgressFn progress;
  if (options.show_progress) {
    progress = [](const std::string& stage, double fraction) {
      std::cerr << fmt::format("\rtetpress: {:<10} {:5.1f}%", stage, 100.0 * fraction) << (fraction >= 1.0 ? "\n" : "")
                << std::flush;
    };
  }
  const PipelineResult result = run_pipeline(model, mesh_options, progress);
  const QualitySummary quality = summarize_quality(result.mesh);
  if (quality.n_inverted > 0 || quality.n_zero_volume > 0 || quality.n_nonpositive > 0)
    throw MeshingFailed(fmt::format("{} inverted and {} zero-volume tets: refusing to write them", quality.n_inverted,
                                    quality.n_zero_volume));

  // How far the boundary is from the input (not part of the meshing time).
  const auto evaluate_start = std::chrono::steady_clock::now();
  const bool fitted = stop_after == PipelineStage::compress || stop_after == PipelineStage::finish;
  // Measured for the report and the summary; a quiet run without a report shows neither.
  const bool wanted = !options.report.empty() || !options.quiet;
  const FidelityReport measured = fitted && wanted ? measure_fidelity_report(model, result.mesh) : FidelityReport{};
  const Fidelity& fidelity = measured.global;
  const double evaluate_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - evaluate_start).count();

  WriteOptions write_options;
  write_options.msh_version = options.msh_version;
  write_options.binary = options.binary;
  write_tet_mesh(options.output, result.mesh, write_options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() - evaluate_seconds;

  if (!options.report.empty()) {
    nlohmann::json timings = nlohmann::json::object();
    nlohmann::json peak_mb = nlohmann::json::object();
    for (const StageTiming& timing : result.stats.timings) {
      // A stage that ran in several passes (--tolerance): its seconds summed, its highest peak.
      const double before = timings.contains(timing.stage) ? timings[timing.stage].get<double>() : 0.0;
      const double peak = peak_mb.contains(timing.stage) ? peak_mb[timing.stage].get<double>() : 0.0;
      timings[timing.stage] = before + timing.seconds;
      peak_mb[timing.stage] = std::max(peak, static_cast<double>(timing.peak_rss_bytes) / (1024.0 * 1024.0));
    }
    const PipelineStats& stats = result.stats;
    const nlohmann::json report = {
        {"tetpress_version", "0.1.0"},
        {"input", model_facts_json(model, check)},
        {"options",
         {{"max_level", stats.max_level},
          {"finest_edge_length", stats.finest_edge_length},
          {"coarse_cell", stats.coarse_cell},
          {"feature_levels", options.feature_levels},
          {"feature_max_level", stats.feature_max_level},
          {"min_level", options.min_level},
          {"global_edge_length", stats.global_edge_length},
          {"tolerance", stats.tolerance},
          {"tolerance_passes", stats.tolerance_passes},
          {"region_edges", region_edges_json(mesh_options.region_edges, model)},
          {"stop_after", options.stop_after},
          {"output", options.output.string()}}},
        {"grid", {{"tets", stats.grid_tets}, {"vertices", stats.grid_vertices}, {"split_diamonds", stats.grid_split_diamonds}}},
        {"dmesh",
         {{"passes", stats.dmesh.passes},
          {"edges_bisected", stats.dmesh.edges_bisected},
          {"vertices_enveloped_later", stats.dmesh.vertices_enveloped_later},
          {"tets", stats.dmesh.tets},
          {"enveloped", stats.dmesh.enveloped},
          {"marked", stats.dmesh.marked}}},
        {"regions", regions_stage_json(stats)},
        {"winding_solid",
         {{"used", mesh_options.winding_solid},
          {"internal_triangles", stats.solid_internal_triangles},
          {"sheet_triangles", stats.solid_sheet_triangles}}},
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
        {"quality", quality_json(quality, model, check)},
        {"fidelity",
         {{"measured", fitted},
          {"bbox_diagonal", fidelity.diagonal},
          {"hausdorff", fidelity.hausdorff()},
          {"hausdorff_rel", fidelity.diagonal > 0 ? fidelity.hausdorff() / fidelity.diagonal : 0.0},
          {"hausdorff_over_finest_edge", fidelity.hausdorff() / stats.finest_edge_length},
          {"mean_symmetric", fidelity.mean_symmetric()},
          {"tolerance", stats.tolerance},
          {"within_tolerance", stats.tolerance > 0.0 ? nlohmann::json(fidelity.hausdorff() <= stats.tolerance) : nlohmann::json()},
          {"mesh_to_input", {{"max", fidelity.mesh_to_input.max}, {"mean", fidelity.mesh_to_input.mean},
                             {"samples", fidelity.mesh_to_input.samples}}},
          {"input_to_mesh", {{"max", fidelity.input_to_mesh.max}, {"mean", fidelity.input_to_mesh.mean},
                             {"samples", fidelity.input_to_mesh.samples}}},
          {"volume_input", input_volume(check)},
          {"volume_mesh", quality.total_volume},
          {"volume_error_rel", input_volume(check) > 0 ? quality.total_volume / input_volume(check) - 1.0 : 0.0},
          {"interfaces", interfaces_json(measured.pairs, model, stats.finest_edge_length)}}},
        {"evaluate_seconds", evaluate_seconds},
        {"seconds", timings},
        {"peak_memory_mb", peak_mb},  // the process's peak resident memory at each stage's end
        {"total_seconds", seconds},
        {"tets_per_second", seconds > 0.0 ? static_cast<double>(quality.n_tets) / seconds : 0.0}};
    write_text_atomically(options.report, report.dump(1) + "\n");
  }

  if (!options.quiet) {
    std::cerr << fmt::format("tetpress: wrote {} ({} tets, {} vertices) in {:.2f} s\n", options.output.string(),
                             quality.n_tets, quality.n_vertices, seconds);
    if (result.stats.improved) {
      const ImproveStats& s = result.stats.improve;
      int64_t removals = 0;
      for (const int64_t count : s.edge_removals) removals += count;
      for (const int64_t count : s.hull_edge_removals) removals += count;
      std::cerr << fmt::format("tetpress: improvement {:.2f}..{:.2f} -> {:.2f}..{:.2f} deg in {:.2f} s: {} edge removals, "
                               "{} 2-3 flips, {} smoothing moves, {} vertices inserted, {} contracted, {} of {} halted placed, "
                               "{} rounds\n",
                               s.min_dihedral_before_deg, s.max_dihedral_before_deg, s.min_dihedral_after_deg,
                               s.max_dihedral_after_deg, s.seconds, with_thousands(removals), with_thousands(s.flips_23),
                               with_thousands(s.smoothing_moves), with_thousands(s.edge_splits[0] + s.edge_splits[1]),
                               with_thousands(s.edge_contractions), with_thousands(s.pending_placed), with_thousands(s.pending), s.rounds);
    }
    std::cerr << fmt::format("tetpress: dihedral angles {:.2f}..{:.2f} deg, radius ratio min {:.3f}, inverted {}\n",
                             quality.min_dihedral_deg, quality.max_dihedral_deg, quality.min_radius_ratio,
                             quality.n_inverted);
    if (fitted)
      std::cerr << fmt::format("tetpress: boundary distance to the input: Hausdorff {:.4g} ({:.3f}% of the diagonal, "
                               "{:.2f} x finest edge), mean {:.3g}; volume {:+.3f}%\n",
                               fidelity.hausdorff(), 100.0 * fidelity.hausdorff() / fidelity.diagonal,
                               fidelity.hausdorff() / result.stats.finest_edge_length, fidelity.mean_symmetric(),
                               100.0 * (quality.total_volume / input_volume(check) - 1.0));
    if (fitted && result.stats.tolerance > 0.0)
      std::cerr << fmt::format("tetpress: tolerance {:.4g} ({:.3f}% of the diagonal): {}\n", result.stats.tolerance,
                               100.0 * result.stats.tolerance / fidelity.diagonal,
                               fidelity.hausdorff() <= result.stats.tolerance ? "met" : "NOT met (the Hausdorff above exceeds it)");
    // Per region and the worst interface, only for several regions (else the lines above say it).
    const std::vector<RegionRow> rows = region_rows(quality, check);
    if (result.stats.multi_region)
      std::cerr << fmt::format("tetpress: marked vertices aimed at an interface {}, a junction curve {}, a junction "
                               "point {}, the nearest interface among their labels (fallback) {}\n",
                               with_thousands(result.stats.interface_targets),
                               with_thousands(result.stats.junction_targets),
                               with_thousands(result.stats.junction_point_targets),
                               with_thousands(result.stats.target_fallbacks));
    if (rows.size() > 1) {
      for (const RegionRow& row : rows) {
        const std::string volume =
            std::isfinite(row.volume_error_rel()) ? fmt::format("volume {:+.2f}%", 100.0 * row.volume_error_rel())
                                                  : std::string(row.in_input ? "volume n/a" : "not in the input");
        const std::string angles =
            row.mesh != nullptr ? fmt::format(", {:.1f}..{:.1f} deg", row.mesh->min_dihedral_deg, row.mesh->max_dihedral_deg)
                                : std::string();
        std::cerr << fmt::format("tetpress: region {} {}: {} tets, {}{}\n", row.id, region_name(model, row.id),
                                 with_thousands(row.mesh != nullptr ? row.mesh->tets : 0), volume, angles);
      }
    }
    if (measured.pairs.size() > 1) {
      const auto worst = std::max_element(measured.pairs.begin(), measured.pairs.end(),
                                          [](const PairFidelity& x, const PairFidelity& y) { return x.hausdorff() < y.hausdorff(); });
      const std::string what =
          worst->measured() ? fmt::format("Hausdorff {:.2f} x finest edge", worst->hausdorff() / result.stats.finest_edge_length)
                            : fmt::format("{} mesh faces, {} input triangles", worst->mesh_faces, worst->input_triangles);
      std::cerr << fmt::format("tetpress: worst interface {} {}|{}: {}\n", fmt::format("{}|{}", worst->a, worst->b),
                               region_name(model, worst->a), region_name(model, worst->b), what);
    }
  }
  return 0;
}

}  // namespace tetpress::app
