// Runs the meshing stages in order on one boundary model and collects what they report.
// The stages know nothing of each other: the callables that connect them are made here.
#include "tetpress/pipeline.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>

#include <sys/resource.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "tetpress/bmt.hpp"
#include "tetpress/distance.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/face_pairs.hpp"
#include "tetpress/fidelity.hpp"
#include "tetpress/improve.hpp"
#include "tetpress/junction_curves.hpp"
#include "tetpress/winding_solid.hpp"

namespace tetpress {
namespace {

// The peak resident set of this process so far (getrusage; 0 where it fails).
int64_t peak_resident_bytes() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0;
  return static_cast<int64_t>(usage.ru_maxrss) * 1024;  // kilobytes on Linux
}

class StageClock {
 public:
  StageClock(PipelineStats& stats, std::string stage)
      : stats_(stats), stage_(std::move(stage)), start_(std::chrono::steady_clock::now()) {}
  ~StageClock() {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    stats_.timings.push_back({stage_, seconds, peak_resident_bytes()});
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
  // With only a tolerance, the finest edge is the tolerance (the sizing keeps it where needed).
  const double edge = options.edge_length > 0.0 ? options.edge_length
                      : options.sizing.tolerance > 0.0 ? options.sizing.tolerance
                                                : 0.01 * box.diagonal();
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

// Labels each tet with the model region containing its centroid (at least 1: a tet whose
// centroid falls outside goes to the region of its nearest vertex inside, else region 1).
void label_by_centroid(TetMesh& mesh, const BoundaryModel& model, const BoundaryDistance& distance) {
  mesh.tet_region.assign(mesh.tets.size(), 1);
  mesh.region_names.clear();
  for (const auto& [id, name] : model.region_names)
    if (id != 0) mesh.region_names[id] = name;
  if (mesh.region_names.size() <= 1) {  // one region: every kept tet is in it
    if (!mesh.region_names.empty()) mesh.tet_region.assign(mesh.tets.size(), mesh.region_names.begin()->first);
    return;
  }
  tbb::parallel_for(std::size_t{0}, mesh.tets.size(), [&](std::size_t t) {
    const Tet& tet = mesh.tets[t];
    Vec3 centroid;
    for (const int32_t v : tet) centroid += mesh.vertices[static_cast<std::size_t>(v)];
    int32_t region = distance.region_of(centroid / 4.0);
    for (std::size_t k = 0; region == 0 && k < 4; ++k) region = distance.region_of(mesh.vertices[static_cast<std::size_t>(tet[k])]);
    mesh.tet_region[t] = region == 0 ? 1 : region;
  });
}

// The non-exterior region ids of the triangles, ascending (named or not).
std::vector<int32_t> region_ids(const BoundaryModel& model) {
  std::vector<int32_t> ids;
  for (const RegionPair& pair : model.triangle_regions) {
    if (pair.from != 0) ids.push_back(pair.from);
    if (pair.to != 0) ids.push_back(pair.to);
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

// Per vertex, the input triangle of its last nearest-point answer, where its next search starts:
// only a start (the answer is the least (distance, index) either way), so threads that share a
// slot (vertices inserted from one parent) may overwrite each other's, and an id out of range
// has none.
class TriangleHints {
 public:
  explicit TriangleHints(std::size_t vertices) : slots_(vertices, -1) {}
  int32_t get(int32_t v) const {
    const auto slot = static_cast<std::size_t>(v);
    return slot < slots_.size() ? std::atomic_ref<int32_t>(slots_[slot]).load(std::memory_order_relaxed) : -1;
  }
  void set(int32_t v, int32_t triangle) const {
    const auto slot = static_cast<std::size_t>(v);
    if (slot < slots_.size())
      std::atomic_ref<int32_t>(slots_[slot]).store(triangle, std::memory_order_relaxed);
  }

 private:
  mutable std::vector<int32_t> slots_;
};

// The input surfaces the marked vertices of a labelled d-mesh are pushed onto: per vertex its
// label set, the interface of two labels, the junction of three or more, else (the labels
// meet nowhere in the input) the nearest interface among them.
class RegionTargets {
 public:
  RegionTargets(const BoundaryModel& model, const BoundaryDistance& distance, std::vector<uint64_t> labels)
      : model_(model),
        distance_(distance),
        junctions_(model),
        labels_(std::move(labels)),
        hints_(labels_.size()) {
    for (const RegionPair& pair : model.triangle_regions) {
      if (pair.from < 0 || pair.from >= 64 || pair.to < 0 || pair.to >= 64) continue;
      pairs_.push_back(region_bit(pair.from) | region_bit(pair.to));
    }
    std::sort(pairs_.begin(), pairs_.end());
    pairs_.erase(std::unique(pairs_.begin(), pairs_.end()), pairs_.end());
  }

  enum class Kind { interface, junction, junction_point, fallback };
  Kind kind(uint64_t mask) const {
    if (std::popcount(mask) == 2) return has_pair(mask) ? Kind::interface : Kind::fallback;
    if (has_junction_point(mask)) return Kind::junction_point;
    for (const RegionMask set : junctions_.region_sets())
      if ((set & ~mask) == 0) return Kind::junction;
    return Kind::fallback;
  }

  BoundaryTarget operator()(int32_t vertex, const Vec3& p) const { return query(vertex, p, nullptr); }

  // The role of marked vertex v in the improvement stage, and its target with the local frame.
  VertexRole role(int32_t vertex) const {
    switch (kind(labels_[static_cast<std::size_t>(vertex)])) {
      case Kind::junction: return VertexRole::curve;
      case Kind::junction_point: return VertexRole::fixed;
      default: return VertexRole::surface;
    }
  }
  // Whether v lies where two or more labels meet (or on the hull), marked or not: the
  // labelling may drop a mark and keep the vertex in place.
  bool between_labels(int32_t vertex) const {
    const auto v = static_cast<std::size_t>(vertex);
    return v < labels_.size() && std::popcount(labels_[v]) >= 2;
  }
  ConstraintPoint constraint(int32_t vertex, const Vec3& p) const {
    ConstraintPoint c;
    c.closest = query(vertex, p, &c.direction).closest;
    return c;
  }

 private:
  // The target of `vertex` seen from p; `direction` (when given) gets the unit normal of the
  // nearest triangle (an interface) or the unit direction of the nearest junction segment.
  BoundaryTarget query(int32_t vertex, const Vec3& p, Vec3* direction) const {
    const uint64_t mask = labels_[static_cast<std::size_t>(vertex)];
    if (std::popcount(mask) == 2 && has_pair(mask)) {
      const int32_t a = std::countr_zero(mask), b = 63 - std::countl_zero(mask);
      if (direction != nullptr) {  // a projection: no side needed
        const NearestResult r = distance_.closest_between(p, a, b, hints_.get(vertex));
        hints_.set(vertex, r.triangle);
        *direction = triangle_normal(r.triangle);
        return {r.closest, r.distance, false};
      }
      const NearestResult r = distance_.nearest_between(p, a, b, hints_.get(vertex));
      hints_.set(vertex, r.triangle);
      return {r.closest, r.region == b ? -r.distance : r.distance, false};
    }
    if (has_junction_point(mask)) {  // four or more labels where four or more regions meet
      const JunctionPointNearest j = junctions_.nearest_point(p, mask);
      return {j.closest, j.distance, true};
    }
    if (std::popcount(mask) >= 3) {
      const JunctionNearest j = junctions_.nearest(p, mask);
      if (std::isfinite(j.distance)) {
        if (direction != nullptr && j.segment >= 0) {
          const auto ends = junctions_.segment_vertices(static_cast<std::size_t>(j.segment));
          *direction = normalized(model_.vertices[static_cast<std::size_t>(ends[1])] -
                                  model_.vertices[static_cast<std::size_t>(ends[0])]);
        }
        return {j.closest, j.distance, true};
      }
    }
    BoundaryTarget best{p, std::numeric_limits<double>::infinity(), true};
    int32_t triangle = -1;
    for (const RegionMask pair : pairs_) {
      if ((pair & ~mask) != 0) continue;
      const int32_t a = std::countr_zero(pair), b = 63 - std::countl_zero(pair);
      const NearestResult r = distance_.closest_between(p, a, b);  // no side needed
      if (r.distance < best.signed_distance) {
        best = {r.closest, r.distance, true};
        triangle = r.triangle;
      }
    }
    if (!std::isfinite(best.signed_distance)) {
      const NearestResult r = distance_.closest(p);
      best = {r.closest, r.distance, true};
      triangle = r.triangle;
    }
    if (direction != nullptr) *direction = triangle_normal(triangle);
    return best;
  }

  Vec3 triangle_normal(int32_t t) const {
    if (t < 0) return {};
    const Triangle& k = model_.triangles[static_cast<std::size_t>(t)];
    const auto& x = model_.vertices;
    return normalized(triangle_area_vector(x[static_cast<std::size_t>(k[0])], x[static_cast<std::size_t>(k[1])],
                                           x[static_cast<std::size_t>(k[2])]));
  }

  bool has_pair(uint64_t mask) const { return std::binary_search(pairs_.begin(), pairs_.end(), mask); }
  bool has_junction_point(uint64_t mask) const {
    if (std::popcount(mask) < 4) return false;
    for (const RegionMask set : junctions_.point_region_sets())
      if ((set & ~mask) == 0) return true;
    return false;
  }
  const BoundaryModel& model_;
  const BoundaryDistance& distance_;
  JunctionCurves junctions_;
  std::vector<uint64_t> labels_;
  std::vector<RegionMask> pairs_;  // the region pairs of the input triangles, sorted
  TriangleHints hints_;            // of the interface answers
};

// Per region id (< 64): the volume its input triangles enclose (their normals point out of
// `from` and into `to`); 0 for the exterior and for ids without triangles.
std::vector<double> region_volumes(const BoundaryModel& model) {
  Box3 box;
  for (const Vec3& p : model.vertices) box.extend(p);
  const Vec3 origin = 0.5 * (box.min + box.max);
  std::vector<double> volume;
  for (std::size_t t = 0; t < model.triangles.size(); ++t) {
    const Triangle& k = model.triangles[t];
    const double v = signed_volume6(origin, model.vertices[static_cast<std::size_t>(k[0])], model.vertices[static_cast<std::size_t>(k[1])],
                                    model.vertices[static_cast<std::size_t>(k[2])]) / 6.0;
    const RegionPair& pair = model.triangle_regions[t];
    for (const auto& [region, sign] : {std::pair{pair.from, 1.0}, std::pair{pair.to, -1.0}}) {
      if (region <= 0 || region >= 64) continue;
      if (static_cast<std::size_t>(region) >= volume.size()) volume.resize(static_cast<std::size_t>(region) + 1, 0.0);
      volume[static_cast<std::size_t>(region)] += sign * v;
    }
  }
  return volume;
}

// 1 for every vertex of a face that belongs to one tet only.
std::vector<uint8_t> hull_vertices(const TetMesh& mesh) {
  return unshared_face_vertices(mesh.tets, mesh.vertices.size(), face_pairs(mesh.tets, mesh.vertices.size()));
}

// Removes the vertices flagged in `gone` (in no tet) from the result's mesh and its per-vertex
// flags; the others keep their order.
void drop_vertices(const std::vector<uint8_t>& gone, PipelineResult& result) {
  if (std::find(gone.begin(), gone.end(), uint8_t{1}) == gone.end()) return;
  std::vector<int32_t> index(result.mesh.vertices.size(), -1);
  std::size_t next = 0;
  for (std::size_t v = 0; v < index.size(); ++v) {
    if (v < gone.size() && gone[v] != 0) continue;
    index[v] = static_cast<int32_t>(next);
    result.mesh.vertices[next] = result.mesh.vertices[v];
    result.marked[next] = result.marked[v];
    result.arrived[next] = result.arrived[v];
    ++next;
  }
  result.mesh.vertices.resize(next);
  result.marked.resize(next);
  result.arrived.resize(next);
  for (Tet& t : result.mesh.tets)
    for (int32_t& v : t) {
      v = index[static_cast<std::size_t>(v)];
      if (v < 0) throw std::logic_error("pipeline: a tet uses a contracted vertex");
    }
}

void name_regions(TetMesh& mesh, const BoundaryModel& model) {
  mesh.region_names.clear();
  for (const auto& [id, name] : model.region_names)
    if (id != 0) mesh.region_names[id] = name;
}

// One run of the stages: each stage is a method that reads what the earlier ones left in the
// members and adds its own (the mesh and per-vertex flags in result_, figures in result_.stats).
class PipelineRun {
 public:
  PipelineRun(const BoundaryModel& model, const MeshOptions& options, const ProgressFn& progress)
      : model_(model), options_(options), progress_(progress), stats_(result_.stats) {}

  // The resolution of options_ alone.
  PipelineResult run() {
    distances({PipelineResolution{options_.max_level, options_.edge_length}});
    return run_level(levels_.front());
  }

  // Several resolutions, coarse to fine, from one distance structure (and, without a sizing,
  // one grid hierarchy refined further for each).
  void run_levels(const std::vector<PipelineResolution>& resolutions, const std::function<void(PipelineResult&&)>& on_result) {
    distances(resolutions);
    for (std::size_t i = 0; i < levels_.size(); ++i) {
      if (i > 0) result_ = PipelineResult{};
      on_result(run_level(levels_[i]));
    }
  }

 private:
  // The stages from the grid on at one global level (the passes of a tolerance included).
  PipelineResult run_level(int global_level) {
    level_setup(global_level);
    for (int pass = 1;; ++pass) {
      grid();
      if (options_.stop_after == PipelineStage::grid) {
        const StageClock clock(stats_, "label");
        label_grid_tets(result_.mesh, *distance_);
        report(progress_, stage_name("grid"), 1.0);
        return std::move(result_);
      }
      if (pass == 1) hull_distances();
      if (options_.bcc_diamonds && region_ids(model_).size() == 1) flip_grid_diamonds();
      DMesh dmesh = build_dmesh_stage();
      regions(dmesh);
      result_.mesh = std::move(dmesh.mesh);
      result_.marked = dmesh.marked;
      if (options_.stop_after == PipelineStage::dmesh) {
        finish_labels();
        report(progress_, stage_name("dmesh"), 1.0);
        return std::move(result_);
      }
      compress();
      if (options_.stop_after == PipelineStage::finish && options_.finish) improve();
      stats_.tolerance_passes = pass;
      if (refine_where_beyond_tolerance(pass)) continue;
      if (!focus_where_input_far()) break;
    }
    finish_labels();
    return std::move(result_);
  }

  // The progress name of a stage: with several levels, the level after it.
  std::string stage_name(const char* stage) const {
    return levels_.size() > 1 ? fmt::format("{} l{}", stage, stats_.global_level) : std::string(stage);
  }

  // Distances to the model and the global levels of the resolutions, coarse to fine
  // (InvalidInput when two give the same level).
  void distances(const std::vector<PipelineResolution>& resolutions) {
    box_ = bounding_box(model_);
    if (box_.empty()) throw InvalidInput(fmt::format("{}: the model has no vertices", model_.source));
    if (resolutions.empty()) throw InvalidInput("no resolution to mesh at");
    grid_params_.coarse_cell = options_.coarse_cell;
    stats_.coarse_cell = bmt_coarse_cell(box_, grid_params_);
    for (const PipelineResolution& resolution : resolutions) {
      MeshOptions asked = options_;
      asked.max_level = resolution.max_level;
      asked.edge_length = resolution.edge_length;
      levels_.push_back(choose_level(box_, asked, stats_.coarse_cell));
    }
    std::sort(levels_.begin(), levels_.end());
    const auto same = std::adjacent_find(levels_.begin(), levels_.end());
    if (same != levels_.end())
      throw InvalidInput(fmt::format("two of the resolutions asked for give the same level {}", *same));
    report(progress_, "distance", 0.0);
    {
      const StageClock clock(stats_, "distance");
      distance_.emplace(model_);
    }
    report(progress_, "distance", 1.0);
    // The lattice holds the finest level's deepest tets (the region edges' levels included).
    int deepest = levels_.back();
    for (const RegionEdge& r : options_.region_edges)
      if (r.edge_length > 0.0 && std::isfinite(r.edge_length))
        deepest = std::max(deepest, bmt_level_for_edge_length(stats_.coarse_cell, r.edge_length));
    lattice_level_ = deepest + std::max(0, options_.feature_levels);
  }

  // The grid's levels and, for thin parts, the medial radii, at one global level.
  void level_setup(int global_level) {
    grid_params_.coarse_cell = options_.coarse_cell;
    grid_params_.min_level = options_.min_level;
    grid_params_.lattice_level = lattice_level_;
    stats_.coarse_cell = bmt_coarse_cell(box_, grid_params_);
    stats_.global_level = global_level;
    stats_.global_edge_length = bmt_mean_edge_length(stats_.coarse_cell, global_level);
    sizing_.reset();
    deviation_memo_.clear();
    deepest_region_level_ = 0;
    const double largest_finest_edge = sizing(global_level);
    grid_params_.max_level = std::max(global_level, deepest_region_level_);
    if (grid_params_.min_level > grid_params_.max_level) grid_params_.min_level = grid_params_.max_level;
    stats_.max_level = grid_params_.max_level;
    stats_.finest_edge_length = bmt_mean_edge_length(stats_.coarse_cell, stats_.max_level);
    spdlog::info("grid: level {} (finest mean edge {:.4g}, coarse cell {:.4g})", stats_.max_level,
                 stats_.finest_edge_length, stats_.coarse_cell);
    // Thin parts: the inner medial radius at each boundary vertex bounds the edge length there
    // (per level: the search starts at twice the largest finest edge, and where it starts
    // changes the radii found a little).
    if (options_.feature_levels > 0) {
      const StageClock clock(stats_, "feature size");
      FeatureSizeParams feature_params;
      feature_params.max_radius_fraction = std::min(0.5, 2.0 * largest_finest_edge / box_.diagonal());
      // Thin parts (inner radius) and narrow gaps or pockets (outer radius) alike.
      std::vector<double> medial_radius = inner_medial_radius(model_, *distance_, feature_params);
      const std::vector<double> outer = outer_medial_radius(model_, *distance_, feature_params);
      for (std::size_t v = 0; v < medial_radius.size(); ++v) medial_radius[v] = std::min(medial_radius[v], outer[v]);
      // Per triangle, the least of its corners' radii: its half thickness.
      std::vector<double> half_thickness(model_.triangles.size());
      for (std::size_t t = 0; t < half_thickness.size(); ++t) {
        half_thickness[t] = medial_radius[static_cast<std::size_t>(model_.triangles[t][0])];
        for (const int32_t v : model_.triangles[t])
          half_thickness[t] = std::min(half_thickness[t], medial_radius[static_cast<std::size_t>(v)]);
      }
      half_thickness_ = distance_->minima(std::move(half_thickness));
    }
    stats_.feature_max_level = stats_.max_level + std::max(0, options_.feature_levels);
    focus_ = {};
    focus_edge_ = 0.0;
    grid_params_.max_level = stats_.feature_max_level;
    if (grid_params_.lattice_level < grid_params_.max_level) grid_params_.lattice_level = grid_params_.max_level;
  }

  // The sizing (MeshOptions::sizing.tolerance, region_edges) when asked for: each triangle's finest
  // edge (the smaller of its two regions' sizes); sets deepest_region_level_. Returns the
  // largest finest edge over the triangles (the global one without sizing).
  double sizing(int global_level) {
    const double global_edge = bmt_mean_edge_length(stats_.coarse_cell, global_level);
    const double tolerance = options_.sizing.tolerance;
    stats_.tolerance = tolerance;
    if (!(tolerance >= 0.0) || !std::isfinite(tolerance))
      throw InvalidInput(fmt::format("tolerance {} is not a non-negative length", tolerance));
    if (tolerance == 0.0 && options_.region_edges.empty()) return global_edge;
    std::map<int32_t, double> region_edge;  // region -> the finest edge of its level
    for (const RegionEdge& r : options_.region_edges) {
      if (!(r.edge_length > 0.0) || !std::isfinite(r.edge_length))
        throw InvalidInput(fmt::format("region {}: edge length {} is not a positive length", r.region, r.edge_length));
      const bool known = r.region > 0 && std::any_of(model_.triangle_regions.begin(), model_.triangle_regions.end(),
                                                      [&](const RegionPair& pair) { return pair.from == r.region || pair.to == r.region; });
      if (!known) throw InvalidInput(fmt::format("{}: no region {} to give an edge length", model_.source, r.region));
      const int level = bmt_level_for_edge_length(stats_.coarse_cell, r.edge_length);
      deepest_region_level_ = std::max(deepest_region_level_, level);
      region_edge[r.region] = bmt_mean_edge_length(stats_.coarse_cell, level);
    }
    const auto size_of = [&](int32_t region) {
      const auto it = region_edge.find(region);
      return it != region_edge.end() ? it->second : global_edge;
    };
    std::vector<double> finest(model_.triangles.size());
    for (std::size_t t = 0; t < finest.size(); ++t) {
      const RegionPair& pair = model_.triangle_regions[t];
      finest[t] = std::min(size_of(pair.from), size_of(pair.to));
    }
    const double largest = *std::max_element(finest.begin(), finest.end());
    sizing_.emplace(model_, std::move(finest), options_.sizing);
    return largest;
  }

  // The tolerance's deviation test for a grid tet, remembered across passes: a later pass
  // asks the same tets first (the grid is deterministic), so it looks them up. New answers go
  // to `fresh` (one list per thread) and join the memo after the grid.
  struct DeviationDecision {
    std::array<double, 4> key;  // centroid, mean edge
    bool split;
  };
  using FreshDecisions = tbb::enumerable_thread_specific<std::vector<DeviationDecision>>;
  bool flat_enough_memo(const Vec3& centroid, double radius, FreshDecisions& fresh) const {
    const std::array<double, 4> key{centroid.x, centroid.y, centroid.z, radius};
    const auto it = std::lower_bound(deviation_memo_.begin(), deviation_memo_.end(), key,
                                     [](const DeviationDecision& d, const std::array<double, 4>& k) { return d.key < k; });
    if (it != deviation_memo_.end() && it->key == key) return it->split;
    const bool split = sizing_->wants_split(centroid, radius);
    fresh.local().push_back({key, split});
    return split;
  }

  // The BMT grid refined near the boundary, as result_.mesh.
  void grid() {
    report(progress_, stage_name("grid"), 0.0);
    const double finest_edge = stats_.finest_edge_length;
    FreshDecisions fresh_decisions;
    // Per thread, the triangle of its last radius query that found one: its tets come one
    // after another in space, so it is mostly within the next one's radius too.
    tbb::enumerable_thread_specific<int32_t> witness(-1);
    {
      const StageClock clock(stats_, "grid");
      const BmtCriterion criterion = [&](const Vec3& centroid, double radius) {
        // The paper's criterion down to the finest level (per triangle with a sizing, and
        // there only where the input is not flat enough for the tolerance).
        if (sizing_) {
          if (!distance_->any_within(centroid, radius, witness.local())) return false;
          const double edge = radius / (1.0 + 1e-9);
          if (sizing_->required_within(centroid, radius, edge)) return true;
          if (sizing_->finer_within(centroid, radius, edge))
            return flat_enough_memo(centroid, radius, fresh_decisions);
        } else if (radius > finest_edge * (1.0 + 1e-9)) {
          return distance_->any_within(centroid, radius, witness.local());
        }
        // Thin parts: split where the nearest triangle is thinner than the radius. That one lies
        // within the radius, so where no thinner triangle does (nor, then, any triangle at all:
        // the test above is not needed) the answer is no, mostly without a search below the root.
        if (!thin_parts() || !distance_->any_within_below(centroid, radius, half_thickness_, radius))
          return false;
        // Past the feature levels (MeshOptions::focus_levels): only near the triangles focused on.
        if (radius <= focus_edge_ &&
            !distance_->any_within_below(centroid, radius + options_.focus_reach_edges * finest_edge, focus_, 0.5))
          return false;
        const int32_t nearest = distance_->closest(centroid).triangle;
        return radius > half_thickness_.per_triangle[static_cast<std::size_t>(nearest)];
      };
      // Without a sizing and without thin parts the criterion at a finer level asks for at
      // least what it asked at a coarser one: the grid of the level before is refined further
      // (the same grid as a build from scratch). A sizing's passes and required edges differ
      // per level, and so do the medial radii a little (their search starts at the level's
      // edge): spot -l 8,10 refined from level 8 was not the grid of -l 10 alone.
      const BmtProgressFn grid_progress = [&](double fraction) { report(progress_, stage_name("grid"), 0.9 * fraction); };
      if (grid_ && !sizing_ && !thin_parts()) {
        refine_bmt(*grid_, grid_params_, criterion, grid_progress);
      } else {
        grid_.emplace(build_bmt(box_, grid_params_, criterion, grid_progress));
      }
      const BmtGrid& grid = *grid_;
      stats_.grid_split_diamonds = static_cast<int64_t>(grid.split_count());
      result_.mesh = extract_bmt_mesh(grid);
      // Done with the hierarchy unless the next level refines it.
      if (levels_.size() <= 1 || sizing_ || thin_parts()) grid_.reset();
      if (stats_.tolerance > 0.0 && options_.tolerance_passes > 1) {
        for (auto& list : fresh_decisions) deviation_memo_.insert(deviation_memo_.end(), list.begin(), list.end());
        tbb::parallel_sort(deviation_memo_.begin(), deviation_memo_.end(),
                           [](const DeviationDecision& a, const DeviationDecision& b) { return a.key < b.key; });
      }
    }
    stats_.grid_tets = static_cast<int64_t>(result_.mesh.tets.size());
    stats_.grid_vertices = static_cast<int64_t>(result_.mesh.vertices.size());
    report(progress_, stage_name("grid"), 1.0);
    spdlog::info("grid: {} tets, {} vertices", stats_.grid_tets, stats_.grid_vertices);
  }

  // The grid's four-tet diamonds of the finest level to BCC tets (MeshOptions::bcc_diamonds),
  // but for a new edge that crosses the boundary steeply: the d-mesh would find it collapsing
  // (both ends marked, landing close together) and resolve such edges a few per pass. The
  // phi values asked here go on to the d-mesh.
  void flip_grid_diamonds() {
    const StageClock clock(stats_, "diamonds");
    const std::vector<Vec3>& x = result_.mesh.vertices;
    grid_phi_.assign(x.size(), std::numeric_limits<double>::quiet_NaN());
    const auto phi_of = [&](int32_t v) {
      std::atomic_ref<double> slot(grid_phi_[static_cast<std::size_t>(v)]);
      double value = slot.load(std::memory_order_relaxed);
      if (std::isnan(value)) {  // another thread may compute the same value: no harm
        value = hull_signed_distance(x[static_cast<std::size_t>(v)]);
        slot.store(value, std::memory_order_relaxed);
      }
      return value;
    };
    const double ratio = options_.bcc_steep_ratio;
    const std::function<bool(int32_t, int32_t)> not_steep = [&](int32_t p, int32_t q) {
      const double a = phi_of(p), b = phi_of(q);
      if ((a < 0.0) == (b < 0.0)) return true;
      // |phi(p) - phi(q)| / |p - q| is the cosine of the edge's angle with the boundary normal
      // (a plane between p and q): the sine is how far apart their landing points are, per length.
      const double c = std::min(1.0, std::abs(a - b) / norm(x[static_cast<std::size_t>(p)] - x[static_cast<std::size_t>(q)]));
      return std::sqrt(1.0 - c * c) >= ratio;
    };
    const DiamondFlipStats d = flip_diamonds(result_.mesh, stats_.max_level, options_.improve, not_steep);
    stats_.grid_diamond_flips = d.flipped;
    if (d.diamonds > 0) spdlog::info("grid: {} of {} four-tet diamonds flipped to BCC tets", d.flipped, d.diamonds);
  }

  // The model M = the union of all regions: its boundary is every triangle with the exterior
  // on one side. Signed distances to it drive the d-mesh and the compression.
  void hull_distances() {
    if (hull_distance_ == nullptr) {
      hull_ = outer_boundary(model_);
      const StageClock clock(stats_, "hull distance");
      // One region whose triangles all face out (as OBJ, STL, PLY and OFF give it) is its own
      // outer boundary: the model's distance structure answers the same (one structure less:
      // 3.7 MB of max RSS on spot).
      if (hull_.triangles == model_.triangles && hull_.triangle_regions == model_.triangle_regions) {
        hull_distance_ = &*distance_;
      } else {
        hull_distance_ = &own_hull_distance_.emplace(hull_);
      }
    }
    if (options_.winding_solid) {
      const StageClock clock(stats_, "hull distance");
      winding_solid();
    }
  }

  // The solid of an open or self-intersecting model (MeshOptions::winding_solid).
  void winding_solid() {
    WindingSolidParams params;
    params.sheet_half_thickness = options_.sheet_half_thickness_edges * stats_.finest_edge_length;
    params.cap_step = 0.25 * stats_.finest_edge_length;
    solid_ = std::make_shared<const WindingSolid>(hull_, params);
    result_.solid = solid_;
    const WindingSolidStats s = solid_->stats();
    stats_.solid_internal_triangles = s.internal;
    stats_.solid_sheet_triangles = s.sheet;
    // The solid's per-triangle facts, per input triangle (0 where it is not the hull's): hull_
    // holds the input triangles that face the exterior, in their order.
    const auto per_input_triangle = [&](const auto& per_hull, const auto& flag) {
      std::vector<uint8_t> out(model_.triangles.size(), 0);
      std::size_t k = 0;
      for (std::size_t t = 0; t < model_.triangles.size() && k < per_hull.size(); ++t)
        if (faces_exterior(model_.triangle_regions[t])) out[t] = flag(per_hull[k++]) ? 1 : 0;
      return out;
    };
    const std::vector<uint8_t>& crossing = solid_->crossing();
    result_.crossing_triangles.clear();
    if (std::find(crossing.begin(), crossing.end(), uint8_t{1}) != crossing.end())
      result_.crossing_triangles = per_input_triangle(crossing, [](uint8_t c) { return c != 0; });
    result_.internal_triangles.clear();
    if (s.internal > 0) {
      result_.internal_triangles =
          per_input_triangle(solid_->roles(), [](TriangleRole role) { return role == TriangleRole::internal; });
      spdlog::warn("{}: {} triangles lie inside the solid that the winding numbers give (self-intersections): they "
                   "are not meshed as boundary",
                   model_.source, s.internal);
    }
    if (s.sheet > 0)
      spdlog::warn("{}: {} triangles enclose nothing (sheets): meshed as plates {:.3g} thick", model_.source, s.sheet,
                   2.0 * params.sheet_half_thickness);
  }
  double hull_signed_distance(const Vec3& p) const {
    if (solid_) return solid_->target(p).signed_distance;
    // Each thread's last nearest triangle starts its next search (the d-mesh asks in vertex
    // order, neighbours mostly close together).
    int32_t& hint = hull_hint_.local();
    const NearestResult nearest = hull_distance_->nearest(p, hint);
    hint = nearest.triangle;
    return nearest.region != 0 ? -nearest.distance : nearest.distance;
  }

  DMesh build_dmesh_stage() {
    const auto signed_distance = [&](const Vec3& p) { return hull_signed_distance(p); };
    report(progress_, stage_name("dmesh"), 0.0);
    DMesh dmesh;
    {
      const StageClock clock(stats_, "dmesh");
      DMeshParams params = options_.dmesh;
      params.known_phi = std::move(grid_phi_);
      grid_phi_.clear();
      params.grid_is_box = true;  // a BMT grid over its box
      params.progress = [&](double fraction) { report(progress_, stage_name("dmesh"), 0.95 * fraction); };
      // The landing points are where the compression's boundary queries put a vertex: the
      // closest point, one search without the side (not six signed distances for a gradient;
      // the winding solid's nearest_point() is its target()'s point).
      if (solid_) {
        params.landing = [&](const Vec3& p) { return solid_->nearest_point(p).closest; };
      } else {
        params.landing = [&](const Vec3& p) {
          int32_t& hint = hull_hint_.local();
          const NearestResult nearest = hull_distance_->closest(p, hint);
          hint = nearest.triangle;
          return nearest.closest;
        };
      }
      dmesh = build_dmesh(std::move(result_.mesh), signed_distance, params);  // the grid is done with
    }
    // Not a failure of the method: the model is too thin for the asked resolution everywhere
    // (a 10 x 0.1 x 0.1 box of 12 triangles at -l 10: finest edge 0.31). Bad usage (exit 2).
    if (dmesh.mesh.tets.empty())
      throw InvalidInput(fmt::format("{}: no grid vertex is enveloped by the model at level {} (finest edge {:.4g}): "
                                     "the model is too thin for it; refine (-l {} or finer, or a smaller -e)",
                                     model_.source.empty() ? std::string("the model") : model_.source,
                                     stats_.max_level, stats_.finest_edge_length, stats_.max_level + 1));
    stats_.dmesh = dmesh.stats;
    report(progress_, stage_name("dmesh"), 1.0);
    spdlog::info("dmesh: {} tets, {} enveloped and {} marked vertices, {} passes", dmesh.stats.tets,
                 dmesh.stats.enveloped, dmesh.stats.marked, dmesh.stats.passes);
    if (dmesh.stats.collapsing_edges_left > 0) {
      spdlog::warn(
          "dmesh: {} collapsing edges left after {} passes (an end of each may halt in the compression)",
          dmesh.stats.collapsing_edges_left, dmesh.stats.passes);
    }
    return dmesh;
  }

  // Several regions: label the kept tets, mark the delimiting surfaces, aim at the interfaces.
  void regions(DMesh& dmesh) {
    const std::vector<int32_t> regions = region_ids(model_);
    stats_.multi_region = regions.size() > 1;
    if (!stats_.multi_region) return;
    report(progress_, stage_name("regions"), 0.0);
    const StageClock clock(stats_, "regions");
    std::vector<std::unique_ptr<BoundaryDistance>> region_distance;
    if (regions.front() < 0 || regions.back() > 63)
      throw InvalidInput(fmt::format("{}: region ids must lie in [0, 63] for several regions (found {})",
                                     model_.source, regions.front() < 0 ? regions.front() : regions.back()));
    // Distances to each region's boundary, no side: closest points only (no pseudo-normals or
    // winding numbers to build).
    DistanceParams distance_only;
    distance_only.sides = false;
    for (const int32_t id : regions) {
      if (static_cast<std::size_t>(id) >= region_distance.size()) region_distance.resize(static_cast<std::size_t>(id) + 1);
      region_distance[static_cast<std::size_t>(id)] =
          std::make_unique<BoundaryDistance>(region_boundary(model_, id), distance_only);
    }
    const RegionSampleFn sample = [&](const Vec3& p) {
      const NearestResult r = distance_->nearest(p);
      return RegionSample{r.region, r.distance};
    };
    const RegionBoundaryDistanceFn to_region = [&](const Vec3& p, int32_t r) {
      const auto slot = static_cast<std::size_t>(r);
      if (r <= 0 || slot >= region_distance.size() || !region_distance[slot]) return std::numeric_limits<double>::infinity();
      return region_distance[slot]->closest(p).distance;
    };
    RegionLabels labels = label_regions(dmesh, sample, to_region, options_.dmesh);
    report(progress_, stage_name("regions"), 1.0);
    stats_.labels = labels.stats;
    targets_.emplace(model_, *distance_, labels.vertex_labels);
    for (std::size_t v = 0; v < dmesh.marked.size(); ++v) {
      if (!dmesh.marked[v]) continue;
      switch (targets_->kind(labels.vertex_labels[v])) {
        case RegionTargets::Kind::interface: ++stats_.interface_targets; break;
        case RegionTargets::Kind::junction: ++stats_.junction_targets; break;
        case RegionTargets::Kind::junction_point: ++stats_.junction_point_targets; break;
        case RegionTargets::Kind::fallback: ++stats_.target_fallbacks; break;
      }
    }
    spdlog::info("regions: {} tets labelled by centroid, {} interface and {} junction vertices, {} edges bisected, "
                 "{} tets relabelled and {} marks dropped (four marked), {} target fallbacks",
                 stats_.labels.centroid_labelled, stats_.labels.interface_vertices, stats_.labels.junction_vertices,
                 stats_.labels.edges_bisected, stats_.labels.relabelled_four_marked, stats_.labels.unmarked_four_marked,
                 stats_.target_fallbacks);
  }

  // The mass-spring compression of result_.mesh onto the boundary.
  void compress() {
    report(progress_, stage_name("compress"), 0.0);
    {
      const StageClock clock(stats_, "compress");
      // Per vertex, the triangle of its last answer starts its next search.
      std::vector<int32_t> last_triangle(result_.mesh.vertices.size(), -1);
      BoundaryQueryFn boundary = [&](int32_t v, const Vec3& p) {
        if (solid_) {
          const SolidTarget target = solid_->target(p);
          return BoundaryTarget{target.closest, target.signed_distance};
        }
        int32_t& hint = last_triangle[static_cast<std::size_t>(v)];
        const NearestResult nearest = hull_distance_->nearest(p, hint);
        hint = nearest.triangle;
        return BoundaryTarget{nearest.closest, nearest.region != 0 ? -nearest.distance : nearest.distance};
      };
      if (targets_) boundary = [&](int32_t v, const Vec3& p) { return (*targets_)(v, p); };
      // The steps cost about the same: the fraction is the steps done over those done and left.
      const auto compress_progress = [&](int step, int, int, int steps_left) {
        report(progress_, stage_name("compress"), static_cast<double>(step) / (step + steps_left));
      };
      // d-mesh bisections may take a tet one level past the grid's finest.
      int deepest = stats_.max_level;
      for (const auto& [name, values] : result_.mesh.int_cell_data)
        if (name == "level" && !values.empty()) deepest = std::max(deepest, *std::max_element(values.begin(), values.end()));
      CompressParams cp = options_.compress;
      const int stall_steps = stats_.multi_region ? options_.multi_region_stall_steps : options_.one_region_stall_steps;
      if (stall_steps > 0) cp.stall_steps = stall_steps;
      const CompressResult compressed =
          compress_to_boundary(result_.mesh, result_.marked, deepest, boundary, cp, compress_progress);
      result_.mesh.vertices = compressed.positions;
      result_.arrived = compressed.arrived;
      hull_vertex_ = compressed.on_hull;
      stats_.compress_steps = compressed.steps;
      stats_.marked = compressed.marked_count;
      stats_.arrived = compressed.arrived_count;
      stats_.stuck = compressed.stuck_count;
      stats_.still_moving = compressed.moving_count;
      stats_.compress_stalled = compressed.stalled;
      stats_.max_distance_left = compressed.max_distance_left;
      stats_.mean_distance_left = compressed.mean_distance_left;
      stats_.min_height_ratio = compressed.min_height_ratio;
    }
    report(progress_, stage_name("compress"), 1.0);
    spdlog::info("compress: {} steps, {} of {} marked vertices arrived, {} halted (max distance left {:.3g})",
                 stats_.compress_steps, stats_.arrived, stats_.marked, stats_.stuck + stats_.still_moving,
                 stats_.max_distance_left);
  }

  // The roles and targets of the improvement stage: marked vertices stay on (or, when halted,
  // go to) their target; the other vertices on the hull of the d-mesh (none, unless it reaches
  // the grid's box) stay put.
  ImproveConstraints improve_constraints() const {
    ImproveConstraints constraints;
    const std::size_t n = result_.mesh.vertices.size();
    constraints.role.assign(n, VertexRole::free);
    constraints.pending.assign(n, 0);
    // The compression found the d-mesh's hull (its tets have not changed since).
    const std::vector<uint8_t> hull_vertex =
        hull_vertex_.size() == n ? hull_vertex_ : hull_vertices(result_.mesh);
    for (std::size_t v = 0; v < n; ++v) {
      if (result_.marked[v]) {
        constraints.role[v] = targets_ ? targets_->role(static_cast<int32_t>(v)) : VertexRole::surface;
        constraints.pending[v] = result_.arrived[v] ? 0 : 1;
      } else if (hull_vertex[v]) {
        constraints.role[v] = VertexRole::fixed;
      } else if (targets_ && targets_->between_labels(static_cast<int32_t>(v))) {
        // Its mark dropped by the labelling (it stayed put): placed on its target if the star allows.
        constraints.role[v] = targets_->role(static_cast<int32_t>(v));
        constraints.pending[v] = 1;
      }
    }
    auto hints = std::make_shared<const TriangleHints>(n);
    constraints.target = [this, hints](int32_t v, const Vec3& p) {
      if (solid_) {
        const SolidTarget target = solid_->nearest_point(p, hints->get(v));
        hints->set(v, target.bounding_triangle);
        return ConstraintPoint{target.closest, target.normal};
      }
      const NearestResult nearest = hull_distance_->closest(p, hints->get(v));
      hints->set(v, nearest.triangle);
      const Triangle& t = hull_.triangles[static_cast<std::size_t>(nearest.triangle)];
      const auto& x = hull_.vertices;
      return ConstraintPoint{nearest.closest,
                             normalized(triangle_area_vector(x[static_cast<std::size_t>(t[0])], x[static_cast<std::size_t>(t[1])],
                                                             x[static_cast<std::size_t>(t[2])]))};
    };
    if (targets_) constraints.target = [this](int32_t v, const Vec3& p) { return targets_->constraint(v, p); };
    if (stats_.multi_region) constraints.label_volume = region_volumes(model_);
    return constraints;
  }

  // The improvement stage on result_.mesh; inserted vertices join the flags, contracted ones
  // leave the mesh.
  void improve() {
    const StageClock clock(stats_, "improve");
    report(progress_, stage_name("improve"), 0.0);
    const ImproveConstraints constraints = improve_constraints();
    ImproveParams params = options_.improve;
    params.progress = [&](double fraction) { report(progress_, stage_name("improve"), fraction); };
    if (stats_.multi_region) {
      params.last_pending_floor_deg = std::min(params.last_pending_floor_deg, options_.multi_region_last_pending_floor_deg);
      params.volume_tolerance = options_.multi_region_volume_tolerance;
    } else {
      params.contraction_below_deg = options_.one_region_contraction_below_deg;
      params.polish_target_deg = options_.one_region_polish_target_deg;
    }
    const std::size_t n = result_.mesh.vertices.size();
    const ImproveResult improved = improve_mesh(result_.mesh, constraints, params);
    if (improved.stats.invalid_after > 0)
      throw MeshingFailed(fmt::format("the improvement stage left {} tets that are not positively oriented",
                                      improved.stats.invalid_after));
    for (std::size_t v = 0; v < n; ++v) result_.arrived[v] = result_.marked[v] && !improved.pending_left[v] ? 1 : 0;
    // Inserted vertices: on their target when constrained.
    for (std::size_t v = n; v < result_.mesh.vertices.size(); ++v) {
      const uint8_t on_target = improved.roles[v] != VertexRole::free ? 1 : 0;
      result_.marked.push_back(on_target);
      result_.arrived.push_back(on_target);
    }
    drop_vertices(improved.contracted, result_);
    stats_.improved = true;
    stats_.improve_target_deg = options_.improve.target_quality_deg;
    stats_.improve = improved.stats;
    const ImproveStats& s = improved.stats;
    int64_t removals = 0;
    for (const int64_t count : s.edge_removals) removals += count;
    for (const int64_t count : s.hull_edge_removals) removals += count;
    report(progress_, stage_name("improve"), 1.0);
    spdlog::info("improve: dihedral {:.2f}..{:.2f} -> {:.2f}..{:.2f} deg, {} tets below target -> {}, {} edge removals, "
                 "{} 2-3 flips, {} smoothing moves, {} contracted, {} of {} halted placed, {} rounds",
                 s.min_dihedral_before_deg, s.max_dihedral_before_deg, s.min_dihedral_after_deg, s.max_dihedral_after_deg,
                 s.worklist_before, s.worklist_after, removals, s.flips_23, s.smoothing_moves, s.edge_contractions,
                 s.pending_placed, s.pending, s.rounds);
    for (std::size_t r = 0; r < s.history.size(); ++r) {
      const ImproveRound& round = s.history[r];
      spdlog::debug("improve: round {}: {} placed, {} smoothing moves, {} flips; {} tets below target, "
                    "lowest q {:.2f} deg; {:.3f} s",
                    r + 1, round.placed, round.smoothing_moves, round.flips, round.worklist, round.min_quality,
                    round.seconds);
    }
  }

  // Where the boundary is beyond the tolerance: points there, a radius around them and the
  // edge wanted there (tolerance_misses).
  struct ToleranceMisses {
    std::vector<Vec3> points;
    std::vector<double> radii;
    std::vector<double> edges;
    double worst = 0.0;  // the largest distance seen, either way
    // A miss by `distance` next to a mesh face with this longest edge: the faces around ask
    // for an edge that would bring it to half the tolerance (the error grows about linearly
    // with the edge there: halted vertices, creases), at least one level finer.
    void add(const Vec3& p, double longest_edge, double distance, double tolerance) {
      points.push_back(p);
      radii.push_back(2.0 * longest_edge);
      edges.push_back(std::min(longest_edge * std::pow(2.0, -1.0 / 3.0), longest_edge * 0.5 * tolerance / distance));
    }
  };

  double longest_edge(const Triangle& f) const {
    const auto& x = result_.mesh.vertices;
    const Vec3& a = x[static_cast<std::size_t>(f[0])];
    const Vec3& b = x[static_cast<std::size_t>(f[1])];
    const Vec3& c = x[static_cast<std::size_t>(f[2])];
    return longest_side(a, b, c);
  }

  // Mesh to input: each boundary face's corners and the inner points of its barycentric grid
  // of side 1/4, measured to the input, or for an open or self-intersecting model to the
  // boundary of its winding solid (caps over holes, plates around sheets).
  void mesh_to_input_misses(const std::vector<Triangle>& boundary, ToleranceMisses& misses) const {
    const TetMesh& mesh = result_.mesh;
    const auto to_input = [&](const Vec3& p) {
      return solid_ ? norm(solid_->nearest_point(p).closest - p) : distance_->closest(p).distance;
    };
    std::vector<int32_t> corners;
    for (const auto& f : boundary) corners.insert(corners.end(), f.begin(), f.end());
    std::sort(corners.begin(), corners.end());
    corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
    std::vector<double> vertex_distance(mesh.vertices.size(), 0.0);
    tbb::parallel_for(std::size_t{0}, corners.size(), [&](std::size_t i) {
      const auto v = static_cast<std::size_t>(corners[i]);
      vertex_distance[v] = to_input(mesh.vertices[v]);
    });
    std::vector<double> face_distance(boundary.size());
    tbb::parallel_for(std::size_t{0}, boundary.size(), [&](std::size_t i) {
      const auto& f = boundary[i];
      const Vec3& a = mesh.vertices[static_cast<std::size_t>(f[0])];
      const Vec3& b = mesh.vertices[static_cast<std::size_t>(f[1])];
      const Vec3& c = mesh.vertices[static_cast<std::size_t>(f[2])];
      double d = 0.0;
      for (const int32_t v : f) d = std::max(d, vertex_distance[static_cast<std::size_t>(v)]);
      constexpr int kSteps = 4;
      for (int j = 0; j <= kSteps; ++j) {
        for (int k = 0; j + k <= kSteps; ++k) {
          const int l = kSteps - j - k;
          if (j == kSteps || k == kSteps || l == kSteps) continue;  // the corners: done above
          const Vec3 q = (static_cast<double>(j) * a + static_cast<double>(k) * b + static_cast<double>(l) * c) / kSteps;
          d = std::max(d, to_input(q));
        }
      }
      face_distance[i] = d;
    });
    for (std::size_t i = 0; i < boundary.size(); ++i) {
      misses.worst = std::max(misses.worst, face_distance[i]);
      if (face_distance[i] <= stats_.tolerance) continue;
      const auto& f = boundary[i];
      const Vec3 centroid = (mesh.vertices[static_cast<std::size_t>(f[0])] + mesh.vertices[static_cast<std::size_t>(f[1])] +
                             mesh.vertices[static_cast<std::size_t>(f[2])]) / 3.0;
      misses.add(centroid, longest_edge(f), face_distance[i], stats_.tolerance);
    }
  }

  // Input to mesh: the input's corners, edge midpoints and centroids farther than H from the
  // mesh boundary (a crease or a tip the mesh cuts off); the mesh face nearest to each gives
  // the edge. Not for a winding solid: its internal triangles are meant to stay inside.
  void input_to_mesh_misses(const BoundaryModel& surface, ToleranceMisses& misses) const {
    if (solid_) return;
    const std::vector<Triangle>& boundary = surface.triangles;
    const BoundaryDistance to_mesh(surface);
    std::vector<Vec3> samples(model_.vertices);
    for (const Triangle& t : model_.triangles) {
      const Vec3& a = model_.vertices[static_cast<std::size_t>(t[0])];
      const Vec3& b = model_.vertices[static_cast<std::size_t>(t[1])];
      const Vec3& c = model_.vertices[static_cast<std::size_t>(t[2])];
      samples.push_back((a + b + c) / 3.0);
      samples.push_back(0.5 * (a + b));
      samples.push_back(0.5 * (b + c));
      samples.push_back(0.5 * (c + a));
    }
    std::vector<NearestResult> nearest(samples.size());
    tbb::parallel_for(std::size_t{0}, samples.size(), [&](std::size_t i) { nearest[i] = to_mesh.closest(samples[i]); });
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const double d = nearest[i].distance;
      misses.worst = std::max(misses.worst, d);
      if (!(d > stats_.tolerance) || nearest[i].triangle < 0) continue;
      misses.add(samples[i], longest_edge(boundary[static_cast<std::size_t>(nearest[i].triangle)]), d, stats_.tolerance);
    }
  }

  // MeshOptions::sizing.tolerance, after a full run: where the boundary of result_.mesh and the input
  // are farther apart than H (halted vertices, creases, facets too coarse for the curvature),
  // the input triangles around require a finer edge; true when the stages are to run again.
  bool refine_where_beyond_tolerance(int pass) {
    if (!sizing_ || stats_.tolerance <= 0.0 || pass >= options_.tolerance_passes || !stats_.improved) return false;
    const StageClock clock(stats_, "tolerance check");
    BoundaryModel surface = mesh_boundary(result_.mesh);
    ToleranceMisses misses;
    mesh_to_input_misses(surface.triangles, misses);
    // One region is enough for the distances to it (no per-pair structures).
    surface.triangle_regions.assign(surface.triangles.size(), RegionPair{1, 0});
    input_to_mesh_misses(surface, misses);
    spdlog::debug("tolerance: the boundary and the input up to {:.4g} apart (H {:.4g})", misses.worst, stats_.tolerance);
    if (misses.points.empty()) return false;
    const int64_t lowered = sizing_->require(misses.points, misses.radii, misses.edges);
    if (lowered == 0) {
      spdlog::info("tolerance: {} boundary points beyond {:.4g} (up to {:.4g}) where the edges are the finest already",
                   misses.points.size(), stats_.tolerance, misses.worst);
      return false;
    }
    spdlog::info("tolerance: {} boundary points farther than {:.4g} from the input or the input from them (up to "
                 "{:.4g}); {} input triangles require finer edges: meshing again (pass {})",
                 misses.points.size(), stats_.tolerance, misses.worst, lowered, pass + 1);
    drop_mesh_for_next_pass();
    return true;
  }

  // Before the stages from the grid on run again (a tolerance pass, the focused pass): the
  // mesh and its per-vertex flags go; the stats stay, the next pass overwrites them.
  void drop_mesh_for_next_pass() {
    result_.mesh = TetMesh{};
    result_.marked.clear();
    result_.arrived.clear();
    result_.solid_input_to_mesh.reset();
  }

  // MeshOptions::focus_levels, after a full run on a winding solid: where the solid's surface is
  // farther than focus_distance_edges from the mesh boundary, the thin-part refinement goes
  // deeper near those triangles; true when the stages are to run again (once per level).
  bool focus_where_input_far() {
    if (!solid_ || !thin_parts() || options_.focus_levels <= 0 || focus_edge_ > 0.0 || !stats_.improved)
      return false;
    const StageClock clock(stats_, "focus check");
    const double finest_edge = stats_.finest_edge_length;
    FidelityParams params;
    params.far_input_distance = options_.focus_distance_edges * finest_edge;
    params.measure_mesh_to_input = false;
    const Fidelity fidelity = measure_solid_surface_fidelity(model_, result_.internal_triangles,
                                                             result_.crossing_triangles, solid_.get(),
                                                             mesh_boundary(result_.mesh), params);
    stats_.focus_first_input_to_mesh = fidelity.input_to_mesh.max;
    if (fidelity.far_input_triangles.empty()) {
      result_.solid_input_to_mesh = fidelity.input_to_mesh;
      return false;
    }
    std::vector<double> focused(model_.triangles.size(), 1.0);
    for (const int32_t t : fidelity.far_input_triangles) focused[static_cast<std::size_t>(t)] = 0.0;
    focus_ = distance_->minima(std::move(focused));
    focus_edge_ = bmt_mean_edge_length(stats_.coarse_cell, stats_.feature_max_level) * (1.0 + 1e-9);
    stats_.focus_triangles = static_cast<int64_t>(fidelity.far_input_triangles.size());
    stats_.feature_max_level += options_.focus_levels;
    grid_params_.max_level = stats_.feature_max_level;
    grid_params_.lattice_level = std::max(grid_params_.lattice_level, grid_params_.max_level);
    spdlog::info("focus: {} input triangles up to {:.3g} finest edges from the mesh boundary (more than {:.3g}): "
                 "up to {} more levels near them, meshing again",
                 stats_.focus_triangles, fidelity.input_to_mesh.max / finest_edge, options_.focus_distance_edges,
                 options_.focus_levels);
    drop_mesh_for_next_pass();
    return true;
  }

  void finish_labels() {
    if (stats_.multi_region) {
      name_regions(result_.mesh, model_);
    } else {
      label_by_centroid(result_.mesh, model_, *distance_);
    }
  }

  const BoundaryModel& model_;
  const MeshOptions options_;
  const ProgressFn& progress_;
  PipelineResult result_;
  PipelineStats& stats_;
  Box3 box_;
  BmtParams grid_params_;
  std::vector<int> levels_;  // the global levels asked for, coarse to fine
  int lattice_level_ = 0;    // the deepest level the grid's lattice must hold
  std::optional<BmtGrid> grid_;  // the hierarchy, kept between levels
  // Per vertex of the compressed d-mesh: on its hull (CompressResult::on_hull).
  std::vector<uint8_t> hull_vertex_;
  mutable tbb::enumerable_thread_specific<int32_t> hull_hint_{-1};  // hull_signed_distance's per thread
  std::vector<double> grid_phi_;  // phi at the grid's vertices the diamond flips asked (NaN elsewhere)
  // Thin parts are on (MeshOptions::feature_levels): the half thicknesses were found.
  bool thin_parts() const { return !half_thickness_.per_triangle.empty(); }
  TriangleMinima half_thickness_;         // thin parts: per triangle, the least medial radius of its corners
  // MeshOptions::focus_levels: 0 on the triangles focused on (1 elsewhere), and the mean edge
  // of the feature levels' deepest level (0: no focus), past which the grid splits only near them.
  TriangleMinima focus_;
  double focus_edge_ = 0.0;
  std::optional<BoundarySizing> sizing_;  // MeshOptions::sizing.tolerance or region_edges
  std::vector<DeviationDecision> deviation_memo_;  // sorted by key (flat_enough_memo)
  int deepest_region_level_ = 0;          // the level of the finest region edge (0: none)
  std::optional<BoundaryDistance> distance_;
  BoundaryModel hull_;
  const BoundaryDistance* hull_distance_ = nullptr;  // own_hull_distance_, or distance_ when the same
  std::optional<BoundaryDistance> own_hull_distance_;
  std::shared_ptr<const WindingSolid> solid_;  // MeshOptions::winding_solid
  std::optional<RegionTargets> targets_;
};

}  // namespace

PipelineResult run_pipeline(const BoundaryModel& model, const MeshOptions& options, const ProgressFn& progress) {
  return PipelineRun(model, options, progress).run();
}

void run_pipeline_levels(const BoundaryModel& model, const MeshOptions& options,
                         const std::vector<PipelineResolution>& resolutions,
                         const std::function<void(PipelineResult&&)>& on_result, const ProgressFn& progress) {
  PipelineRun(model, options, progress).run_levels(resolutions, on_result);
}

}  // namespace tetpress
