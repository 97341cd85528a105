// The mesher end to end: wires the stages (distance, grid, d-mesh, compression, finish) on
// a checked BoundaryModel, with per-stage timings, counts and a progress callback.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "tetpress/boundary_model.hpp"
#include "tetpress/tet_mesh.hpp"

namespace tetpress {

enum class PipelineStage { grid, dmesh, compress, finish };

struct MeshOptions {
  // Resolution: the finest bisection level, or (when max_level < 0) the finest mean edge
  // length in model units; when both are unset, edge_length = 1% of the bbox diagonal.
  int max_level = -1;
  double edge_length = 0.0;
  int min_level = 0;          // every tet is refined at least this far (bisections)
  double coarse_cell = 0.0;   // level-0 cube side, model units; <= 0: longest bbox side / 4
  PipelineStage stop_after = PipelineStage::finish;
};

struct StageTiming {
  std::string stage;
  double seconds = 0.0;
};

struct PipelineStats {
  int max_level = 0;              // the level used
  double finest_edge_length = 0;  // mean edge length of a tet at max_level
  double coarse_cell = 0;
  int64_t grid_tets = 0;
  int64_t grid_vertices = 0;
  int64_t grid_split_diamonds = 0;
  std::vector<StageTiming> timings;
};

// Progress: stage name and fraction done in [0, 1]; called from the calling thread.
using ProgressFn = std::function<void(const std::string& stage, double fraction)>;

struct PipelineResult {
  TetMesh mesh;  // the mesh of the last stage run (labels: see run_pipeline)
  PipelineStats stats;
};

// Runs the stages up to options.stop_after. The grid stage labels its tets 1 "inside"
// (all four vertices inside the model), 2 "crossing", 3 "outside". Throws InvalidInput for
// unusable options, MeshingFailed when a stage cannot produce a valid mesh.
PipelineResult run_pipeline(const BoundaryModel& model, const MeshOptions& options,
                            const ProgressFn& progress = {});

}  // namespace tetpress
