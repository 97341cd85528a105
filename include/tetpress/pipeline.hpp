// The mesher end to end: wires the stages (distance, grid, d-mesh, compression, finish) on
// a checked BoundaryModel, with per-stage timings, counts and a progress callback.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tetpress/boundary_model.hpp"
#include "tetpress/compress.hpp"
#include "tetpress/dmesh.hpp"
#include "tetpress/fidelity.hpp"
#include "tetpress/improve.hpp"
#include "tetpress/sizing.hpp"
#include "tetpress/tet_mesh.hpp"

namespace tetpress {

class WindingSolid;  // winding_solid.hpp

enum class PipelineStage { grid, dmesh, compress, finish };

// A region's own finest edge near its boundary (its interfaces included), model units.
struct RegionEdge {
  int32_t region = 0;
  double edge_length = 0.0;
};

struct MeshOptions {
  // Resolution: the finest bisection level, or (when max_level < 0) the finest mean edge
  // length in model units; when both are unset, edge_length = 1% of the bbox diagonal.
  int max_level = -1;
  double edge_length = 0.0;
  int min_level = 0;          // every tet is refined at least this far (bisections)
  // Sizing (BoundarySizing): sizing.tolerance is a fidelity budget H in model units (0: off):
  // near the boundary, tets coarser than max_level / edge_length are split only where the input
  // deviates from a plane by more than about H (SizingParams); with neither max_level nor
  // edge_length given, the finest edge is H itself.
  SizingParams sizing;
  // With a tolerance: after the improvement, where the boundary is farther than H from the
  // input, the triangles there require finer edges and the stages from the grid on run again,
  // up to this many passes in all.
  int tolerance_passes = 3;
  std::vector<RegionEdge> region_edges;  // per region, the finest edge next to its triangles
  double coarse_cell = 0.0;   // level-0 cube side, model units; <= 0: longest bbox side / 4
  // Thin parts: near the boundary, tets are split further (up to this many levels past the
  // finest, i.e. edges down to 2^(-levels/3) of it) while their mean edge exceeds the local
  // inner medial radius of the model (its half-thickness). 0: the paper's criterion only.
  int feature_levels = 6;
  PipelineStage stop_after = PipelineStage::finish;
  DMeshParams dmesh;
  CompressParams compress;
  bool finish = true;  // run the improvement stage (PipelineStage::finish; --no-finish turns it off)
  // One region: the grid's four-tet diamonds of the finest level (levels = 1 mod 3, tets of
  // 45..120 degrees) are flipped to body-centred cubic tets (60..90; flip_diamonds,
  // improve.hpp) before the d-mesh, except where the new edge would cross the boundary so
  // steeply that its ends' landing points lie closer than bcc_steep_ratio of its length (the
  // d-mesh's collapse_ratio is 0.5; at 0.5 fandisk -l 16 took 26 d-mesh passes, at 0.7 4).
  // The stages from the d-mesh on see the flipped grid; --stop-after grid writes the BMT as
  // built. Measured at -l 13 and -l 16 on spot, fandisk, rocker-arm, cheburashka and homer
  // (see the closing note of the quality issue): every min and max dihedral as good or better
  // but cheburashka -l 13's max (128.33 -> 128.39), 2-11x fewer tets below the improvement's
  // target after the compression, 2-18 fewer compression steps (of 53-59). Several regions: not
  // flipped (cgal_complex -l 13: volume error 0.06% -> 0.25%, saltdome 23.0 -> 20.9 degrees).
  bool bcc_diamonds = true;
  double bcc_steep_ratio = 0.7;
  ImproveParams improve;
  // With several regions, while a region's volume is off by more than
  // multi_region_volume_tolerance after the improvement rounds, its vertices still short of
  // their target whose placement takes the off regions towards their volumes (see
  // ImproveParams::last_rounds) are placed down to this floor (ImproveParams::last_pending_floor_deg and
  // volume_tolerance; the floors there are 20 / 140 degrees): boxes_sphere -l 12 kept its
  // sphere 2.4% short of its volume without these rounds, 0.9% with them. The tolerance is the
  // 1% we require, not the 0.5% we aim at: rounds for that aim cost 3-5 degrees where it was
  // out of reach anyway (boxes_sphere -l 13: 25.46 -> 21.10 degrees for a sphere 0.89% ->
  // 0.66% short; -l 15 24.75 -> 21.56 for 0.57% -> 0.21%).
  double multi_region_last_pending_floor_deg = 21.0;
  double multi_region_volume_tolerance = 0.01;
  // The compression stops when this many steps bring fewer arrivals than 0.1% of the marked
  // vertices (CompressParams::stall_steps; 0: as `compress` says); the vertices still on their
  // way are placed by the improvement stage. One region: 10 steps. The last ~60% of the steps
  // brought 0.02% of the arrivals (spot -e 0.5%: 75,005 -> 75,022 of 75,764 after step 30 of
  // 75), and stopping there leaves the improved angles as they were (over 32 runs of 6 models,
  // levels 10-17 and -e 0.5%, the min dihedral moved by +0.04 deg on average, -0.61..+0.92)
  // and the compression 15-65% shorter (spot -e 0.5% 4.9 -> 3.0 s, cheburashka -e 0.5% 8.1
  // -> 3.1 s). Several regions: 20 (10 cost angles there: boxes_sphere -l 12 22.7 -> 21.3 deg).
  int one_region_stall_steps = 10;
  int multi_region_stall_steps = 20;
  // The improvement's last resort (ImproveParams::contraction_below_deg) for one region: every
  // tet still below the target (27.5), not only those below 25. Same run, 25 -> 27.5, min /
  // max dihedral: spot -e 0.5% 26.88 / 125.57 -> 27.19 / 125.20, fandisk -e 0.5% 26.59 /
  // 125.86 -> 27.32 / 125.35, -l 14 26.75 -> 27.50, -l 15 25.98 -> 27.50, cheburashka -e 0.5%
  // 24.31 / 131.38 -> 27.10 / 125.71, rocker-arm -l 15 26.16 -> 27.50, homer -e 1% 26.42 ->
  // 26.71, cow -e 1% 25.62 -> 26.45, beast 25.22 -> 26.02; the improvement 0.79 -> 0.85 s on
  // spot. Several regions keep 25 (ImproveParams' default): at the target, over 25 cases, most
  // rose by up to 1.8 degrees, but ids 1/5/9 -l 11 fell 25.28 -> 21.44 and the improvement
  // took 2-3x as long (saltdome -l 13 5.9 -> 15.9 s).
  double one_region_contraction_below_deg = 27.5;
  // The improvement's polish (ImproveParams::polish_target_deg) for one region: after the
  // rounds at the target, the same again for every tet below 28.5 (q: the max dihedral then
  // stays below 123 where it is reached), never lowering the worst tet. 0: none. Over 24
  // one-region cases (levels 11-15, -e 1% and 0.5%, dirty models), none worse, min / max
  // dihedral: spot -e 0.5% 27.19 / 125.20 -> 28.28 / 123.47, fandisk -e 0.5% 27.32 / 125.35 ->
  // 28.11 / 123.50, cheburashka -e 0.5% 27.10 / 125.71 -> 28.28 / 123.77, homer -e 1% 26.71 /
  // 127.18 -> 27.77 / 123.89, spot -l 14 27.50 / 125.00 -> 28.44 / 123.00; the improvement took
  // 1.2-1.5x as long (spot -e 0.5% 1.15 -> 1.59 s). A target of 28.5 from the start instead
  // fell on two (fandisk -l 15 27.50 -> 26.81, cow 26.45 -> 25.18): its placements may lower a
  // star down to pending_floor_deg.
  double one_region_polish_target_deg = 28.5;
  // An open or self-intersecting model: the solid it evidently encloses comes from its winding
  // numbers (WindingSolid): parts inside other parts are no target, sheets become plates of
  // this half thickness (in finest edges), holes get w = 1/2 caps.
  bool winding_solid = false;
  double sheet_half_thickness_edges = 0.75;
  // A winding solid with thin parts on: after the improvement, where the solid's surface lies
  // farther than focus_distance_edges finest edges from the mesh boundary (measured as the
  // report does: measure_solid_surface_fidelity), the thin-part refinement may go focus_levels
  // past feature_levels within focus_reach_edges finest edges of those input triangles, and
  // the stages from the grid on run once more. Where the first mesh is that close everywhere
  // it is the result, as without. 0: off. With both flags: beast -e 1%, whose slot 0.23
  // finest edges wide the feature levels leave filled, 1.18 -> 0.81 finest edges, 244,417 ->
  // 312,172 tets, 26.02 -> 26.03 degrees, 4.5 -> 9.6 s; ogre -l 13, thin voids inside,
  // 3.82 -> 1.37 finest edges, 434,275 -> 799,018 tets, 26.02 -> 25.57 degrees, 12.7 -> 36.8 s
  // (the improvement's targets near the holes' rims); -l 14 4.94 -> 2.05, 25.55 -> 26.04
  // degrees, 12.4 -> 38.9 s. Reach 1 or 0.5 (an earlier binary): beast 0.85 / 0.93, ogre no
  // faster. Three focused passes on ogre -l 13: 1.37 -> 1.19 -> 1.16, 5.2M tets, 379 s.
  int focus_levels = 3;
  double focus_distance_edges = 1.0;
  double focus_reach_edges = 2.0;
};

struct StageTiming {
  std::string stage;
  double seconds = 0.0;
  int64_t peak_rss_bytes = 0;  // the process's peak resident memory so far, at the stage's end (0: unknown)
};

struct PipelineStats {
  int max_level = 0;              // the level of the finest edge asked for
  int global_level = 0;           // the level of the global -l / -e (max_level without region edges)
  int feature_max_level = 0;      // the deepest level allowed in thin parts
  double finest_edge_length = 0;  // mean edge length of a tet at max_level (the finest asked for anywhere)
  double global_edge_length = 0;  // ... of the global setting (larger where only a region asks for finer)
  double tolerance = 0;           // MeshOptions::sizing.tolerance (0: off)
  int tolerance_passes = 1;       // how many times the stages from the grid on ran
  double coarse_cell = 0;
  int64_t grid_tets = 0;
  int64_t grid_vertices = 0;
  int64_t grid_split_diamonds = 0;
  int64_t grid_diamond_flips = 0;  // four-tet diamonds flipped to BCC tets (MeshOptions::bcc_diamonds)
  DMeshStats dmesh;
  // Compression (without the per-vertex arrays).
  int compress_steps = 0;
  int marked = 0;
  int arrived = 0;
  int stuck = 0;
  int still_moving = 0;          // not arrived, not stuck: the step cap or the stall ended the run
  bool compress_stalled = false;  // the stall rule (CompressParams::stall_steps) ended the run
  int64_t solid_internal_triangles = 0;  // MeshOptions::winding_solid: input triangles inside the solid
  int64_t solid_sheet_triangles = 0;     // ... and sheets, meshed as plates
  // MeshOptions::focus_levels: the input triangles the focused pass refined near (0: it did not
  // run), and the solid surface's input -> mesh distance of the first mesh.
  int64_t focus_triangles = 0;
  double focus_first_input_to_mesh = 0.0;
  double max_distance_left = 0.0;
  double mean_distance_left = 0.0;
  double min_height_ratio = 1.0;
  // Improvement (when run).
  bool improved = false;
  double improve_target_deg = 0.0;  // the quality target it worked toward
  ImproveStats improve;
  // Several regions: the labelling of the d-mesh, and how the targets were found.
  bool multi_region = false;
  RegionLabelStats labels;
  int64_t interface_targets = 0;  // marked vertices aimed at the interface of their two labels
  int64_t junction_targets = 0;   // marked vertices aimed at the junction curve of their 3+ labels
  int64_t junction_point_targets = 0;  // 4+ labels, aimed at a point where 4+ of them meet
  int64_t target_fallbacks = 0;   // marked vertices whose labels meet nowhere in the input:
                                  // aimed at the nearest of the interfaces among their labels
  std::vector<StageTiming> timings;
};

// Progress: stage name and fraction done in [0, 1]; called from the calling thread.
using ProgressFn = std::function<void(const std::string& stage, double fraction)>;

struct PipelineResult {
  TetMesh mesh;  // the mesh of the last stage run (labels: see run_pipeline)
  // Per vertex of `mesh`, after the d-mesh stage (empty for the grid stage):
  std::vector<uint8_t> marked;   // 1: pushed onto the boundary by the compression
  std::vector<uint8_t> arrived;  // 1: marked and placed exactly on the boundary (compress on)
  // Per input triangle, 1 where it lies inside the solid the winding numbers give (parts of a
  // self-intersecting model inside others: MeshOptions::winding_solid), so that no mesh face
  // follows it; empty when there is none.
  std::vector<uint8_t> internal_triangles;
  // With the winding solid: per input triangle, 1 where it crosses another input triangle, so
  // that parts of it may lie inside the solid and others on its boundary (empty when none
  // does); and the solid, whose separates() tells them apart point by point.
  std::vector<uint8_t> crossing_triangles;
  std::shared_ptr<const WindingSolid> solid;
  // The focus check's input -> solid-surface distance (measure_solid_surface_fidelity with the
  // default FidelityParams, one way) where it measured this mesh and found nothing to focus on;
  // the report takes it instead of measuring it again. Empty elsewhere.
  std::optional<OneSidedDistance> solid_input_to_mesh;
  PipelineStats stats;
};

// Runs the stages up to options.stop_after. The grid stage labels its tets 1 "inside"
// (all four vertices inside the model), 2 "crossing", 3 "outside". The d-mesh is built on the
// model's outer boundary (the triangles with the exterior on one side); with one region every
// kept tet is in it; with several, label_regions (dmesh.hpp) gives each tet its region and
// marks the vertices of the delimiting surfaces. The compression then pushes each marked
// vertex onto the input surface between its labels: the r|s interface for two, the nearest
// junction point for four or more where four or more of them meet, else the junction curve
// for three or more (junction_curves.hpp), else the nearest interface among them.
// Throws InvalidInput for unusable options, MeshingFailed when a stage cannot produce a
// valid mesh.
PipelineResult run_pipeline(const BoundaryModel& model, const MeshOptions& options,
                            const ProgressFn& progress = {});

// One resolution of several: a finest level, or (max_level < 0) a finest edge length.
struct PipelineResolution {
  int max_level = -1;
  double edge_length = 0.0;
};

// The stages at several resolutions (options.max_level / edge_length are not used), coarse
// to fine: the distance structures are built once and, without a sizing (tolerance, region
// edges) and without thin parts (feature_levels 0), the grid hierarchy of each level is the
// previous one refined further (else each level builds its own: the criterion is then not
// monotone in the level, see grid()); the thin-part sizes are found per level. on_result gets each level's result as soon as it is done; it is the
// result run_pipeline gives for that resolution alone, byte for byte. The stage times of the
// shared structures are in the first level's stats. Throws as run_pipeline, and InvalidInput
// when two resolutions give the same level.
void run_pipeline_levels(const BoundaryModel& model, const MeshOptions& options,
                         const std::vector<PipelineResolution>& resolutions,
                         const std::function<void(PipelineResult&&)>& on_result, const ProgressFn& progress = {});

}  // namespace tetpress
