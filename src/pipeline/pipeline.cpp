// Runs the meshing stages in order on one boundary model and collects what they report.
// The stages know nothing of each other: the callables that connect them are made here.
#include "tetpress/pipeline.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>

#include <sys/resource.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "tetpress/bmt.hpp"
#include "tetpress/distance.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/improve.hpp"
#include "tetpress/junction_curves.hpp"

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

// The triangles of `model` with the exterior on one side, as one region 1 (outward normals).
BoundaryModel outer_boundary(const BoundaryModel& model) {
  BoundaryModel hull;
  hull.vertices = model.vertices;
  hull.source = model.source;
  hull.region_names = {{0, "exterior"}, {1, "model"}};
  hull.patches = {{"outer boundary", {1, 0}}};
  for (std::size_t t = 0; t < model.triangles.size(); ++t) {
    const RegionPair& pair = model.triangle_regions[t];
    if (pair.from != 0 && pair.to != 0) continue;
    Triangle triangle = model.triangles[t];
    if (pair.from == 0) std::swap(triangle[1], triangle[2]);  // make it point out of M
    hull.triangles.push_back(triangle);
    hull.triangle_regions.push_back({1, 0});
    hull.triangle_patch.push_back(0);
  }
  return hull;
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

// The triangles with region r on one side, as the boundary of one region 1 (outward normals).
BoundaryModel region_boundary(const BoundaryModel& model, int32_t r) {
  BoundaryModel part;
  part.vertices = model.vertices;
  part.source = model.source;
  part.region_names = {{0, "exterior"}, {1, "region"}};
  part.patches = {{"boundary", {1, 0}}};
  for (std::size_t t = 0; t < model.triangles.size(); ++t) {
    const RegionPair& pair = model.triangle_regions[t];
    if (pair.from != r && pair.to != r) continue;
    Triangle triangle = model.triangles[t];
    if (pair.to == r) std::swap(triangle[1], triangle[2]);
    part.triangles.push_back(triangle);
    part.triangle_regions.push_back({1, 0});
    part.triangle_patch.push_back(0);
  }
  return part;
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

// The input surfaces the marked vertices of a labelled d-mesh are pushed onto: per vertex its
// label set, the interface of two labels, the junction of three or more, else (the labels
// meet nowhere in the input) the nearest interface among them.
class RegionTargets {
 public:
  RegionTargets(const BoundaryModel& model, const BoundaryDistance& distance, std::vector<uint64_t> labels)
      : model_(model), distance_(distance), junctions_(model), labels_(std::move(labels)) {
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
        const NearestResult r = distance_.closest_between(p, a, b);
        *direction = triangle_normal(r.triangle);
        return {r.closest, r.distance, false};
      }
      const NearestResult r = distance_.nearest_between(p, a, b);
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
      const NearestResult r = distance_.nearest_between(p, a, b);
      if (r.distance < best.signed_distance) {
        best = {r.closest, r.distance, true};
        triangle = r.triangle;
      }
    }
    if (!std::isfinite(best.signed_distance)) {
      const NearestResult r = distance_.nearest(p);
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
  std::vector<std::array<int32_t, 3>> faces(mesh.tets.size() * 4);
  tbb::parallel_for(std::size_t{0}, mesh.tets.size(), [&](std::size_t t) {
    const Tet& tet = mesh.tets[t];
    for (std::size_t k = 0; k < 4; ++k) {
      std::array<int32_t, 3> face{};
      std::size_t m = 0;
      for (std::size_t j = 0; j < 4; ++j)
        if (j != k) face[m++] = tet[j];
      std::sort(face.begin(), face.end());
      faces[t * 4 + k] = face;
    }
  });
  tbb::parallel_sort(faces.begin(), faces.end());
  std::vector<uint8_t> hull(mesh.vertices.size(), 0);
  for (std::size_t i = 0; i < faces.size();) {
    std::size_t j = i + 1;
    while (j < faces.size() && faces[j] == faces[i]) ++j;
    if (j - i == 1)
      for (const int32_t v : faces[i]) hull[static_cast<std::size_t>(v)] = 1;
    i = j;
  }
  return hull;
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

  // Thin parts: the inner medial radius at each boundary vertex bounds the edge length there.
  std::vector<double> medial_radius;
  const double finest_edge = stats.finest_edge_length;
  if (options.feature_levels > 0) {
    const StageClock clock(stats, "feature size");
    FeatureSizeParams feature_params;
    feature_params.max_radius_fraction = std::min(0.5, 2.0 * finest_edge / box.diagonal());
    // Thin parts (inner radius) and narrow gaps or pockets (outer radius) alike.
    medial_radius = inner_medial_radius(model, *distance, feature_params);
    const std::vector<double> outer = outer_medial_radius(model, *distance, feature_params);
    for (std::size_t v = 0; v < medial_radius.size(); ++v) medial_radius[v] = std::min(medial_radius[v], outer[v]);
  }
  stats.feature_max_level = stats.max_level + std::max(0, options.feature_levels);
  grid_params.max_level = stats.feature_max_level;

  report(progress, "grid", 0.0);
  {
    const StageClock clock(stats, "grid");
    const BmtGrid grid = build_bmt(box, grid_params, [&](const Vec3& centroid, double radius) {
      if (!distance->any_within(centroid, radius)) return false;
      if (radius > finest_edge * (1.0 + 1e-9)) return true;  // the paper's criterion to the finest level
      if (medial_radius.empty()) return false;
      const Triangle& nearest = model.triangles[static_cast<std::size_t>(distance->nearest(centroid).triangle)];
      double half_thickness = medial_radius[static_cast<std::size_t>(nearest[0])];
      for (const int32_t v : nearest) half_thickness = std::min(half_thickness, medial_radius[static_cast<std::size_t>(v)]);
      return radius > half_thickness;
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

  // The model M = the union of all regions: its boundary is every triangle with the exterior
  // on one side. Signed distances to it drive the d-mesh and the compression.
  const BoundaryModel hull = outer_boundary(model);
  std::optional<BoundaryDistance> hull_distance;
  {
    const StageClock clock(stats, "hull distance");
    hull_distance.emplace(hull);
  }
  const auto signed_distance = [&](const Vec3& p) {
    const NearestResult nearest = hull_distance->nearest(p);
    return nearest.region != 0 ? -nearest.distance : nearest.distance;
  };

  report(progress, "dmesh", 0.0);
  DMesh dmesh;
  {
    const StageClock clock(stats, "dmesh");
    dmesh = build_dmesh(result.mesh, signed_distance, options.dmesh);
  }
  if (dmesh.mesh.tets.empty())
    throw MeshingFailed(fmt::format("no grid vertex is enveloped by the model at level {}: refine (-l or -e)",
                                    stats.max_level));
  stats.dmesh = dmesh.stats;
  spdlog::info("dmesh: {} tets, {} enveloped and {} marked vertices, {} passes", dmesh.stats.tets,
               dmesh.stats.enveloped, dmesh.stats.marked, dmesh.stats.passes);

  // Several regions: label the kept tets, mark the delimiting surfaces, aim at the interfaces.
  const std::vector<int32_t> regions = region_ids(model);
  stats.multi_region = regions.size() > 1;
  std::optional<RegionTargets> targets;
  if (stats.multi_region) {
    const StageClock clock(stats, "regions");
    std::vector<std::unique_ptr<BoundaryDistance>> region_distance;
    if (regions.front() < 0 || regions.back() > 63)
      throw InvalidInput(fmt::format("{}: region ids must lie in [0, 63] for several regions (found {})",
                                     model.source, regions.front() < 0 ? regions.front() : regions.back()));
    for (const int32_t id : regions) {
      if (static_cast<std::size_t>(id) >= region_distance.size()) region_distance.resize(static_cast<std::size_t>(id) + 1);
      region_distance[static_cast<std::size_t>(id)] = std::make_unique<BoundaryDistance>(region_boundary(model, id));
    }
    const RegionSampleFn sample = [&](const Vec3& p) {
      const NearestResult r = distance->nearest(p);
      return RegionSample{r.region, r.distance};
    };
    const RegionBoundaryDistanceFn to_region = [&](const Vec3& p, int32_t r) {
      const auto slot = static_cast<std::size_t>(r);
      if (r <= 0 || slot >= region_distance.size() || !region_distance[slot]) return std::numeric_limits<double>::infinity();
      return region_distance[slot]->nearest(p).distance;
    };
    RegionLabels labels = label_regions(dmesh, sample, to_region, options.dmesh);
    stats.labels = labels.stats;
    targets.emplace(model, *distance, labels.vertex_labels);
    for (std::size_t v = 0; v < dmesh.marked.size(); ++v) {
      if (!dmesh.marked[v]) continue;
      switch (targets->kind(labels.vertex_labels[v])) {
        case RegionTargets::Kind::interface: ++stats.interface_targets; break;
        case RegionTargets::Kind::junction: ++stats.junction_targets; break;
        case RegionTargets::Kind::junction_point: ++stats.junction_point_targets; break;
        case RegionTargets::Kind::fallback: ++stats.target_fallbacks; break;
      }
    }
    spdlog::info("regions: {} tets labelled by centroid, {} interface and {} junction vertices, {} edges bisected, "
                 "{} tets relabelled and {} marks dropped (four marked), {} target fallbacks",
                 stats.labels.centroid_labelled, stats.labels.interface_vertices, stats.labels.junction_vertices,
                 stats.labels.edges_bisected, stats.labels.relabelled_four_marked, stats.labels.unmarked_four_marked, stats.target_fallbacks);
  }
  result.mesh = std::move(dmesh.mesh);
  result.marked = dmesh.marked;
  const auto finish_labels = [&] {
    if (stats.multi_region) {
      name_regions(result.mesh, model);
    } else {
      label_by_centroid(result.mesh, model, *distance);
    }
  };
  if (options.stop_after == PipelineStage::dmesh) {
    finish_labels();
    report(progress, "dmesh", 1.0);
    return result;
  }

  report(progress, "compress", 0.0);
  {
    const StageClock clock(stats, "compress");
    BoundaryQueryFn boundary = [&](int32_t, const Vec3& p) {
      const NearestResult nearest = hull_distance->nearest(p);
      return BoundaryTarget{nearest.closest, nearest.region != 0 ? -nearest.distance : nearest.distance};
    };
    if (targets) boundary = [&](int32_t v, const Vec3& p) { return (*targets)(v, p); };
    const auto compress_progress = [&](int, int arrived, int total) {
      report(progress, "compress", total > 0 ? static_cast<double>(arrived) / total : 1.0);
    };
    // d-mesh bisections may take a tet one level past the grid's finest.
    int deepest = stats.max_level;
    for (const auto& [name, values] : result.mesh.int_cell_data)
      if (name == "level" && !values.empty()) deepest = std::max(deepest, *std::max_element(values.begin(), values.end()));
    CompressParams cp = options.compress;
    if (stats.multi_region && options.multi_region_stall_steps > 0) cp.stall_steps = options.multi_region_stall_steps;
    const CompressResult compressed = compress_to_boundary(result.mesh, dmesh.marked, deepest, boundary,
                                                           cp, compress_progress);
    result.mesh.vertices = compressed.positions;
    result.arrived = compressed.arrived;
    stats.compress_steps = compressed.steps;
    stats.marked = compressed.marked_count;
    stats.arrived = compressed.arrived_count;
    stats.stuck = compressed.stuck_count;
    stats.still_moving = compressed.moving_count;
    stats.compress_stalled = compressed.stalled;
    stats.max_distance_left = compressed.max_distance_left;
    stats.mean_distance_left = compressed.mean_distance_left;
    stats.min_height_ratio = compressed.min_height_ratio;
  }
  spdlog::info("compress: {} steps, {} of {} marked vertices arrived, {} halted (max distance left {:.3g})",
               stats.compress_steps, stats.arrived, stats.marked, stats.stuck + stats.still_moving,
               stats.max_distance_left);
  report(progress, "compress", 1.0);

  if (options.stop_after == PipelineStage::finish && options.finish) {
    const StageClock clock(stats, "improve");
    report(progress, "improve", 0.0);
    // Roles: marked vertices stay on (or, when halted, go to) their target; the other
    // vertices on the hull of the d-mesh (none, unless it reaches the grid's box) stay put.
    ImproveConstraints constraints;
    const std::size_t n = result.mesh.vertices.size();
    constraints.role.assign(n, VertexRole::free);
    constraints.pending.assign(n, 0);
    const std::vector<uint8_t> hull_vertex = hull_vertices(result.mesh);
    for (std::size_t v = 0; v < n; ++v) {
      if (result.marked[v]) {
        constraints.role[v] = targets ? targets->role(static_cast<int32_t>(v)) : VertexRole::surface;
        constraints.pending[v] = result.arrived[v] ? 0 : 1;
      } else if (hull_vertex[v]) {
        constraints.role[v] = VertexRole::fixed;
      } else if (targets && targets->between_labels(static_cast<int32_t>(v))) {
        // Its mark dropped by the labelling (it stayed put): placed on its target if the star allows.
        constraints.role[v] = targets->role(static_cast<int32_t>(v));
        constraints.pending[v] = 1;
      }
    }
    constraints.target = [&](int32_t, const Vec3& p) {
      const NearestResult nearest = hull_distance->closest(p);
      const Triangle& t = hull.triangles[static_cast<std::size_t>(nearest.triangle)];
      const auto& x = hull.vertices;
      return ConstraintPoint{nearest.closest,
                             normalized(triangle_area_vector(x[static_cast<std::size_t>(t[0])], x[static_cast<std::size_t>(t[1])],
                                                             x[static_cast<std::size_t>(t[2])]))};
    };
    if (targets) constraints.target = [&](int32_t v, const Vec3& p) { return targets->constraint(v, p); };
    ImproveParams params = options.improve;
    if (stats.multi_region) {
      params.last_pending_floor_deg = std::min(params.last_pending_floor_deg, options.multi_region_last_pending_floor_deg);
      constraints.label_volume = region_volumes(model);
    }
    const ImproveResult improved = improve_mesh(result.mesh, constraints, params);
    if (improved.stats.invalid_after > 0)
      throw MeshingFailed(fmt::format("the improvement stage left {} tets that are not positively oriented",
                                      improved.stats.invalid_after));
    for (std::size_t v = 0; v < n; ++v) result.arrived[v] = result.marked[v] && !improved.pending_left[v] ? 1 : 0;
    // Inserted vertices: on their target when constrained.
    for (std::size_t v = n; v < result.mesh.vertices.size(); ++v) {
      const uint8_t on_target = improved.roles[v] != VertexRole::free ? 1 : 0;
      result.marked.push_back(on_target);
      result.arrived.push_back(on_target);
    }
    drop_vertices(improved.contracted, result);
    stats.improved = true;
    stats.improve_target_deg = options.improve.target_quality_deg;
    stats.improve = improved.stats;
    const ImproveStats& s = improved.stats;
    int64_t removals = 0;
    for (const int64_t count : s.edge_removals) removals += count;
    for (const int64_t count : s.hull_edge_removals) removals += count;
    spdlog::info("improve: dihedral {:.2f}..{:.2f} -> {:.2f}..{:.2f} deg, {} tets below target -> {}, {} edge removals, "
                 "{} 2-3 flips, {} smoothing moves, {} contracted, {} of {} halted placed, {} rounds",
                 s.min_dihedral_before_deg, s.max_dihedral_before_deg, s.min_dihedral_after_deg, s.max_dihedral_after_deg,
                 s.worklist_before, s.worklist_after, removals, s.flips_23, s.smoothing_moves, s.edge_contractions, s.pending_placed, s.pending,
                 s.rounds);
    report(progress, "improve", 1.0);
  }
  finish_labels();
  return result;
}

}  // namespace tetpress
