// The meshing job of the front ends (the command line and the Python module): options as a
// user gives them, the model checks, the pipeline at one or several resolutions, the reports.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tetpress/boundary_model.hpp"
#include "tetpress/fidelity.hpp"
#include "tetpress/lost_parts.hpp"
#include "tetpress/model_check.hpp"
#include "tetpress/pipeline.hpp"
#include "tetpress/quality.hpp"

namespace tetpress {

// The meshing options of `tetpress INPUT -o OUT` (lengths as text: "0.01" in model units or
// "1%" of the bbox diagonal).
struct MeshJobOptions {
  std::vector<int> max_levels;            // -l: finest levels (several: one mesh each)
  std::vector<std::string> edge_lengths;  // -e: finest edges (several: one mesh each); neither: 1%
  int min_level = 0;
  std::string tolerance;                  // --tolerance (empty: none)
  std::vector<std::string> region_edges;  // --region-edge REGION=LENGTH, REGION an id or a name
  double coarse_cell = 0.0;
  int feature_levels = 6;
  int focus_levels = 3;  // MeshOptions::focus_levels (0: off)
  std::string stop_after = "finish";  // grid | dmesh | compress | finish
  bool allow_open = false;
  bool allow_self_intersections = false;
  bool finish = true;
  bool polish = true;            // one region: the improvement's polish (--no-polish turns it off)
  bool measure_fidelity = true;  // the boundary's distance to the input (for the report)
};

// One resolution's mesh and figures.
struct MeshJobLevel {
  PipelineResult result;
  QualitySummary quality;
  FidelityReport fidelity;     // default (zeros) unless measured
  // With triangles inside the winding-number solid (PipelineResult::internal_triangles): the
  // fidelity against the input without them, the surface the mesh is meant to follow; on the
  // triangles that cross others its points count only where they separate inside from outside.
  Fidelity solid_fidelity;
  int64_t internal_triangles = 0;
  int64_t pointwise_triangles = 0;  // the crossing ones, measured point by point
  LostParts lost;              // measured with the fidelity (zeros unless)
  // boundary_faces(result.mesh), found for the fidelity and kept for the writer (none when
  // the fidelity is not measured).
  std::optional<std::vector<FacePatch>> boundary;
  bool fitted = false;         // the compression ran: the fidelity means something
  double seconds = 0.0;        // the pipeline and quality time of this level
  double evaluate_seconds = 0.0;  // the fidelity measurement
};

// Per region of the input or the mesh: the mesh's figures beside the input's volume.
struct RegionRow {
  int32_t id = 0;
  const RegionQuality* mesh = nullptr;  // null: no tet carries the label
  double input_volume = 0.0;
  bool in_input = false;
  double volume_error_rel() const;  // NaN when not in the input or of no volume
};
std::vector<RegionRow> region_rows(const QualitySummary& quality, const ModelCheck& check);

// The volume the model encloses: the sum over its non-exterior regions.
double input_volume(const ModelCheck& check);

// The name of a region of the model ("exterior" for 0, "region N" when unnamed).
std::string region_name(const BoundaryModel& model, int32_t region);

// "0.01" or "1%" of `diagonal`; InvalidInput naming `option` otherwise.
double parse_length(const std::string& text, double diagonal, const std::string& option);

class MeshJob {
 public:
  // Checks the model and the options: InvalidInput for an open or self-intersecting model
  // without its flag, a bad length, an unknown region, a bad stage, two resolutions of one
  // level. The model's warnings go to the log.
  MeshJob(BoundaryModel model, MeshJobOptions options);

  const BoundaryModel& model() const { return model_; }
  const ModelCheck& check() const { return check_; }
  const MeshOptions& mesh_options() const { return mesh_options_; }
  std::size_t resolutions() const { return resolutions_.size(); }

  // Meshes every resolution, coarse to fine; on_level gets each as soon as it is done.
  // MeshingFailed when a stage fails or a mesh has inverted or zero-volume tets.
  void run(const ProgressFn& progress, const std::function<void(MeshJobLevel&)>& on_level) const;

  // The JSON report of one level; `output` is the file written ("" none), total_seconds the
  // time it took (as the caller counts it).
  nlohmann::json level_report(const MeshJobLevel& level, const std::string& output, double total_seconds) const;
  // The report of a run at several resolutions: the input, one entry per level, the time.
  nlohmann::json levels_report(const std::vector<nlohmann::json>& levels, double total_seconds) const;

 private:
  MeshJobLevel finish_level(PipelineResult&& result, double seconds, const ProgressFn& progress) const;
  void warn_of_region_volumes(const MeshJobLevel& level) const;

  BoundaryModel model_;
  MeshJobOptions options_;
  ModelCheck check_;
  MeshOptions mesh_options_;
  std::vector<PipelineResolution> resolutions_;
};

}  // namespace tetpress
