// Runs the meshing stages in order on one boundary model and collects what they report.
// The stages know nothing of each other: the callables that connect them are made here.
#include "tetpress/pipeline.hpp"

#include <chrono>
#include <cmath>
#include <optional>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include "tetpress/bmt.hpp"
#include "tetpress/distance.hpp"
#include "tetpress/errors.hpp"

namespace tetpress {
namespace {

class StageClock {
 public:
  StageClock(PipelineStats& stats, std::string stage)
      : stats_(stats), stage_(std::move(stage)), start_(std::chrono::steady_clock::now()) {}
  ~StageClock() {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    stats_.timings.push_back({stage_, seconds});
    spdlog::debug("{}: {:.3f} s", stage_, seconds);
  }
  StageClock(const StageClock&) = delete;
  StageClock& operator=(const StageClock&) = delete;

 private:
  PipelineStats& stats_;
  std::string stage_;
  std::chrono::steady_clock::time_point start_;
};

void report(const ProgressFn& progress, const std::string& stage, double fraction) {
  if (progress) progress(stage, fraction);
}

int choose_level(const Box3& box, const MeshOptions& options, double coarse_cell) {
  if (options.max_level >= 0) return options.max_level;
  const double edge = options.edge_length > 0.0 ? options.edge_length : 0.01 * box.diagonal();
  if (!std::isfinite(edge) || edge <= 0.0)
    throw InvalidInput(fmt::format("edge length {} is not a positive length", edge));
  return bmt_level_for_edge_length(coarse_cell, edge);
}

// Grid-stage labels: 1 inside (every vertex inside the model), 2 crossing, 3 outside.
void label_grid_tets(TetMesh& mesh, const BoundaryDistance& distance) {
  std::vector<uint8_t> inside(mesh.vertices.size(), 0);
  tbb::parallel_for(std::size_t{0}, mesh.vertices.size(), [&](std::size_t v) {
    inside[v] = distance.region_of(mesh.vertices[v]) != 0 ? 1 : 0;
  });
  mesh.tet_region.resize(mesh.tets.size());
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    int count = 0;
    for (const int32_t v : mesh.tets[t]) count += inside[static_cast<std::size_t>(v)];
    mesh.tet_region[t] = count == 4 ? 1 : (count == 0 ? 3 : 2);
  }
  mesh.region_names = {{1, "inside"}, {2, "crossing"}, {3, "outside"}};
}

}  // namespace

PipelineResult run_pipeline(const BoundaryModel& model, const MeshOptions& options, const ProgressFn& progress) {
  PipelineResult result;
  PipelineStats& stats = result.stats;
  const Box3 box = bounding_box(model);
  if (box.empty()) throw InvalidInput(fmt::format("{}: the model has no vertices", model.source));

  report(progress, "distance", 0.0);
  std::optional<BoundaryDistance> distance;
  {
    const StageClock clock(stats, "distance");
    distance.emplace(model);
  }

  BmtParams grid_params;
  grid_params.coarse_cell = options.coarse_cell;
  grid_params.min_level = options.min_level;
  stats.coarse_cell = bmt_coarse_cell(box, grid_params);
  grid_params.max_level = choose_level(box, options, stats.coarse_cell);
  if (grid_params.min_level > grid_params.max_level) grid_params.min_level = grid_params.max_level;
  stats.max_level = grid_params.max_level;
  stats.finest_edge_length = bmt_mean_edge_length(stats.coarse_cell, stats.max_level);
  spdlog::info("grid: level {} (finest mean edge {:.4g}, coarse cell {:.4g})", stats.max_level,
               stats.finest_edge_length, stats.coarse_cell);

  report(progress, "grid", 0.0);
  {
    const StageClock clock(stats, "grid");
    const BmtGrid grid = build_bmt(box, grid_params, [&](const Vec3& centroid, double radius) {
      return distance->any_within(centroid, radius);
    });
    stats.grid_split_diamonds = static_cast<int64_t>(grid.split_count());
    result.mesh = extract_bmt_mesh(grid);
  }
  stats.grid_tets = static_cast<int64_t>(result.mesh.tets.size());
  stats.grid_vertices = static_cast<int64_t>(result.mesh.vertices.size());
  spdlog::info("grid: {} tets, {} vertices", stats.grid_tets, stats.grid_vertices);
  if (options.stop_after == PipelineStage::grid) {
    const StageClock clock(stats, "label");
    label_grid_tets(result.mesh, *distance);
    report(progress, "grid", 1.0);
    return result;
  }
  throw InvalidInput("meshing beyond the grid stage is not built yet: use --stop-after grid");
}

}  // namespace tetpress
