// Two-sided sampled distances between a tet mesh's boundary faces and the input triangles,
// globally and per region pair in one pass: a parallel loop of exact nearest-point queries.
#include "tetpress/fidelity.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <tuple>
#include <utility>
#include <vector>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "tetpress/distance.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/quality.hpp"
#include "tetpress/winding_solid.hpp"

namespace tetpress {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using PairKey = std::pair<int32_t, int32_t>;

PairKey key_of(const RegionPair& regions) {
  return {std::min(regions.from, regions.to), std::max(regions.from, regions.to)};
}

// A sample's distance to every target triangle ("all") and to the target triangles of the
// source triangle's own region pair ("own"; +inf when the target has none of that pair).
struct TwoDistances {
  double all = 0.0;
  double own = 0.0;
};

// The target triangles that can be nearest to a block of samples close together, found once
// for the block: its samples lie within `reach` of their centroid g, so the nearest triangle
// of each lies within d(g) + 2 reach of g (the distance is 1-Lipschitz). `own`: those of the
// source triangle's pair, found when a sample first needs them. Past Target::kMostNear
// triangles a set is not kept, and the block's samples search the whole target.
struct NearTriangles {
  Vec3 centroid;
  double reach = 0.0;
  // Nearest first: each triangle and the distance from the centroid to its corners' box.
  std::vector<std::pair<double, int32_t>> all, own;
  std::vector<int32_t> found;  // scratch of the search
  bool all_kept = false, own_found = false, own_kept = false;
  int32_t hint_all = -1, hint_own = -1;  // the nearest of the last sample
};

// Distances to one side's triangles: closest points only (no side is decided, so the
// structure has no pseudo-normals or winding numbers). The nearest triangle of all tells
// whether the own pair's distance is the same, else a search restricted to the pair answers.
class Target {
 public:
  static constexpr std::size_t kMostNear = 256;

  Target(const BoundaryModel& model, const std::vector<PairKey>& pairs, bool shared_searches)
      : distance_(model, closest_points_only()),
        shared_searches_(shared_searches),
        pair_(model.triangles.size()),
        has_pair_(pairs.size(), false),
        corners_(model.triangles.size()),
        boxes_(model.triangles.size()) {
    Box3 all;
    for (std::size_t t = 0; t < model.triangles.size(); ++t) {
      const PairKey key = key_of(model.triangle_regions[t]);
      pair_[t] = static_cast<int32_t>(std::lower_bound(pairs.begin(), pairs.end(), key) - pairs.begin());
      has_pair_[static_cast<std::size_t>(pair_[t])] = true;
      for (std::size_t k = 0; k < 3; ++k) {
        corners_[t][k] = model.vertices[static_cast<std::size_t>(model.triangles[t][k])];
        boxes_[t].extend(corners_[t][k]);
      }
      all.extend(boxes_[t]);
    }
    rounding_floor2_ = all.empty() ? 0.0 : 1e-16 * squared_norm(all.size());
  }
  bool has_pair(int32_t pair) const { return has_pair_[static_cast<std::size_t>(pair)]; }

  // The near set of the points within `reach` of `centroid` (the vectors keep their storage).
  void prepare(const Vec3& centroid, double reach, NearTriangles& near) const {
    near.centroid = centroid;
    near.reach = reach;
    near.all.clear();
    near.own.clear();
    near.own_found = near.own_kept = false;
    near.hint_own = -1;
    const NearestResult g = distance_.closest(near.centroid);
    near.hint_all = g.triangle;
    near.all_kept = collect(g.distance, -1, -1, near, near.all);
  }

  TwoDistances distances(const Vec3& p, int32_t pair, const PairKey& key, NearTriangles& near) const {
    const Nearest any = near.all_kept ? nearest_of(p, near.centroid, near.all, near.hint_all)
                                      : tree_nearest(p, near.hint_all);
    near.hint_all = any.triangle;
    TwoDistances d{any.distance, kInf};
    if (any.triangle >= 0 && pair_[static_cast<std::size_t>(any.triangle)] == pair) {
      d.own = any.distance;
    } else if (has_pair(pair)) {
      if (!near.own_found) {
        near.own_found = true;
        const NearestResult g = distance_.closest_between(near.centroid, key.first, key.second);
        near.hint_own = g.triangle;
        near.own_kept = collect(g.distance, key.first, key.second, near, near.own);
      }
      const Nearest own = near.own_kept ? nearest_of(p, near.centroid, near.own, near.hint_own)
                                        : tree_nearest_between(p, key, near.hint_own);
      near.hint_own = own.triangle;
      d.own = own.distance;
    }
    return d;
  }

 private:
  struct Nearest {
    double distance = kInf;
    int32_t triangle = -1;
  };
  static DistanceParams closest_points_only() {
    DistanceParams params;
    params.sides = false;
    return params;
  }
  // The triangles (of pair {a, b}, or all) that can be nearest to a point within reach of the
  // centroid, whose own distance is `centroid_distance`; false (none kept) past kMostNear.
  bool collect(double centroid_distance, int32_t a, int32_t b, NearTriangles& near,
               std::vector<std::pair<double, int32_t>>& out) const {
    if (!shared_searches_ || !std::isfinite(centroid_distance)) return false;
    // A margin for the rounding of the distances and of the samples' positions.
    const double radius = (centroid_distance + 2.0 * near.reach) * (1.0 + 1e-8) + std::sqrt(rounding_floor2_);
    std::vector<int32_t>& found = near.found;
    found.clear();
    distance_.triangles_near(near.centroid, radius, a, b, found);
    if (found.empty() || found.size() > kMostNear) return false;
    for (const int32_t t : found)
      out.emplace_back(std::sqrt(boxes_[static_cast<std::size_t>(t)].squared_distance(near.centroid)), t);
    std::sort(out.begin(), out.end());
    return true;
  }
  // The least (squared distance, index) over the near set from p, as the whole target's
  // search finds it. The set comes nearest box first (from the centroid): past a box farther
  // from the centroid than p is plus the best distance so far, so are the rest; a box farther
  // from p than the best is not tested. Both with a margin past the rounding of the exact
  // test. `hint` (one of the set, or -1) is tested first.
  Nearest nearest_of(const Vec3& p, const Vec3& centroid, const std::vector<std::pair<double, int32_t>>& near,
                     int32_t hint) const {
    double best = kInf;
    double beyond = kInf;  // from the centroid, where the boxes cannot hold a nearer triangle
    int32_t triangle = -1;
    const double offset = norm(p - centroid);
    const auto test = [&](int32_t t) {
      const auto& v = corners_[static_cast<std::size_t>(t)];
      const double d2 = closest_point_on_triangle(p, v[0], v[1], v[2]).squared_distance;
      if (d2 < best || (d2 == best && t < triangle)) {
        best = d2;
        triangle = t;
        beyond = offset + std::sqrt(best) * (1.0 + 1e-6) + std::sqrt(rounding_floor2_);
      }
    };
    if (hint >= 0) test(hint);
    for (const auto& [from_centroid, t] : near) {
      if (from_centroid > beyond) break;
      if (t == hint) continue;
      const double box = boxes_[static_cast<std::size_t>(t)].squared_distance(p);
      if (box > best * (1.0 + 1e-6) && box > rounding_floor2_) continue;
      test(t);
    }
    return {triangle < 0 ? kInf : std::sqrt(best), triangle};
  }
  Nearest tree_nearest(const Vec3& p, int32_t hint) const {
    const NearestResult r = distance_.closest(p, hint);
    return {r.distance, r.triangle};
  }
  Nearest tree_nearest_between(const Vec3& p, const PairKey& key, int32_t hint) const {
    const NearestResult r = distance_.closest_between(p, key.first, key.second, hint);
    return {r.distance, r.triangle};
  }

  BoundaryDistance distance_;
  bool shared_searches_;       // FidelityParams::shared_searches
  std::vector<int32_t> pair_;  // per triangle, index into the pairs
  std::vector<bool> has_pair_;
  std::vector<std::array<Vec3, 3>> corners_;
  std::vector<Box3> boxes_;
  // Below this squared distance (1e-8 bbox diagonals, squared) a box proves nothing against
  // closest_point_on_triangle's rounding.
  double rounding_floor2_ = 0.0;
};

// How one triangle is sampled at a spacing: an n-division barycentric grid (sub-edge <=
// spacing), or, for a sliver whose grid would hold far more points than its area needs
// (a long fan triangle: n^2 / 2 points on a strip one spacing wide), rows parallel to its
// longest edge, `rows` + 1 of them, each divided at most `spacing` apart. `cover`: every
// point of the triangle lies within it of a sample.
struct SamplePlan {
  int n = 1;
  int rows = 0;  // 0: the barycentric grid
  int64_t count = 0;
  double cover = 0.0;
  // The rows: the spacing, the longest edge's length and its first corner (the edge runs to
  // the next corner).
  double spacing = 0.0;
  double longest = 0.0;
  int edge = 0;
};

int64_t grid_points(int64_t n) {
  return (n + 1) * (n + 2) / 2;
}

// The divisions of row r of `rows` (r = 0 on the longest edge, rows at the opposite corner).
int row_divisions(double longest, double spacing, int r, int rows) {
  const double length = longest * (1.0 - static_cast<double>(r) / rows);
  return std::max(1, static_cast<int>(std::ceil(length / spacing)));
}

// The plan at `spacing` halved `halvings` times (the grid's divisions doubled as often).
SamplePlan sample_plan(const Vec3& a, const Vec3& b, const Vec3& c, double spacing, int halvings) {
  const std::array<double, 3> lengths{norm(b - a), norm(c - b), norm(a - c)};
  const int edge = static_cast<int>(std::max_element(lengths.begin(), lengths.end()) - lengths.begin());
  const double longest = lengths[static_cast<std::size_t>(edge)];
  SamplePlan plan;
  plan.n = std::max(1, static_cast<int>(std::ceil(longest / spacing))) << halvings;
  spacing = std::ldexp(spacing, -halvings);
  plan.count = grid_points(plan.n);
  plan.cover = longest / plan.n / std::sqrt(3.0);
  const double height = longest > 0.0 ? norm(triangle_area_vector(a, b, c)) / longest : 0.0;
  const int rows = std::max(1, static_cast<int>(std::ceil(height / spacing)));
  if (4 * rows >= plan.n) return plan;  // not a sliver: the grid
  int64_t count = 1;                    // the opposite corner
  for (int r = 0; r < rows; ++r) count += row_divisions(longest, spacing, r, rows) + 1;
  plan.rows = rows;
  plan.count = count;
  plan.spacing = spacing;
  plan.longest = longest;
  plan.edge = edge;
  // A point between two rows projects into the longer one (the longest edge's angles are
  // acute): within the row gap across and half a division along of one of its samples.
  plan.cover = std::sqrt(1.25) * spacing;
  return plan;
}

// Distances from the samples of one triangle, as its plan says (over those that count).
struct TriangleSamples {
  double max_all = 0.0;
  double mean_all = 0.0;
  double max_own = 0.0;
  double mean_own = 0.0;
  int64_t count = 0;  // the samples that count
  int64_t total = 0;  // all of them
};

// Whether a sample of a source triangle counts (SampleFilter::counts), on the flagged ones.
struct SampleFilter {
  const std::vector<uint8_t>* flagged = nullptr;
  const std::function<bool(std::size_t triangle, const Vec3& point)>* counts = nullptr;
  bool applies(std::size_t t) const { return flagged != nullptr && t < flagged->size() && (*flagged)[t] != 0; }
};

// A triangle's sample points in the plan's order, each with its block: the points of a block
// lie close together (kBlock x kBlock cells of the grid, or of the rows), so that they share
// one set of near target triangles.
constexpr int kBlock = 4;

struct SamplePoints {
  std::vector<Vec3> points;
  std::vector<std::pair<int64_t, int32_t>> by_block;  // (block, point), sorted
};

void sample_points(const Vec3& a, const Vec3& b, const Vec3& c, const SamplePlan& plan, SamplePoints& out) {
  out.points.clear();
  out.by_block.clear();
  const auto add = [&](const Vec3& p, int64_t row, int64_t column) {
    const auto index = static_cast<int32_t>(out.points.size());
    out.points.push_back(p);
    out.by_block.emplace_back((row / kBlock) * (int64_t{1} << 31) + column / kBlock, index);
  };
  if (plan.rows == 0) {
    const int n = plan.n;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j)
        add(a + (static_cast<double>(i) / n) * (b - a) + (static_cast<double>(j) / n) * (c - a), i, j);
  } else {
    // The longest edge p0 p1 and the opposite corner q.
    const std::array<Vec3, 3> corners{a, b, c};
    const auto k = static_cast<std::size_t>(plan.edge);
    const Vec3& p0 = corners[k];
    const Vec3& p1 = corners[(k + 1) % 3];
    const Vec3& q = corners[(k + 2) % 3];
    for (int r = 0; r < plan.rows; ++r) {
      const double t = static_cast<double>(r) / plan.rows;
      const Vec3 from = p0 + t * (q - p0), to = p1 + t * (q - p1);
      const int divisions = row_divisions(plan.longest, plan.spacing, r, plan.rows);
      for (int i = 0; i <= divisions; ++i)
        add(from + (static_cast<double>(i) / divisions) * (to - from), r, i);
    }
    add(q, plan.rows, 0);
  }
  std::sort(out.by_block.begin(), out.by_block.end());
}

// Per thread, the buffers of sample_triangle.
struct SampleScratch {
  SamplePoints points;
  std::vector<TwoDistances> distances;
  std::vector<uint8_t> counted;
  NearTriangles near;
};

// The distances of one triangle's samples, as its plan says: measured block by block (each
// block's near set once), then taken in the plan's order (the same sums in the same order).
// `counts` (or null: all do) tells which samples count; the others are not measured.
TriangleSamples sample_triangle(const Vec3& a, const Vec3& b, const Vec3& c, const SamplePlan& plan,
                                const Target& target, int32_t pair, const PairKey& key,
                                const std::function<bool(const Vec3&)>* counts, SampleScratch& scratch) {
  sample_points(a, b, c, plan, scratch.points);
  const std::vector<Vec3>& points = scratch.points.points;
  const auto& by_block = scratch.points.by_block;
  scratch.distances.resize(points.size());
  scratch.counted.assign(points.size(), 1);
  if (counts != nullptr)
    for (std::size_t i = 0; i < points.size(); ++i) scratch.counted[i] = (*counts)(points[i]) ? 1 : 0;
  for (std::size_t first = 0; first < by_block.size();) {
    std::size_t last = first;
    Vec3 sum;
    while (last < by_block.size() && by_block[last].first == by_block[first].first)
      sum += points[static_cast<std::size_t>(by_block[last++].second)];
    const Vec3 centroid = (1.0 / static_cast<double>(last - first)) * sum;
    double reach = 0.0;
    for (std::size_t k = first; k < last; ++k)
      reach = std::max(reach, norm(points[static_cast<std::size_t>(by_block[k].second)] - centroid));
    bool any = false;
    for (std::size_t k = first; k < last; ++k) any = any || scratch.counted[static_cast<std::size_t>(by_block[k].second)];
    if (any) target.prepare(centroid, reach, scratch.near);
    for (std::size_t k = first; k < last; ++k) {
      const auto i = static_cast<std::size_t>(by_block[k].second);
      if (scratch.counted[i]) scratch.distances[i] = target.distances(points[i], pair, key, scratch.near);
    }
    first = last;
  }
  TriangleSamples samples;
  double sum_all = 0.0;
  double sum_own = 0.0;
  for (std::size_t i = 0; i < scratch.distances.size(); ++i) {
    ++samples.total;
    if (!scratch.counted[i]) continue;
    const TwoDistances& d = scratch.distances[i];
    samples.max_all = std::max(samples.max_all, d.all);
    samples.max_own = std::max(samples.max_own, d.own);
    sum_all += d.all;
    sum_own += d.own;
    ++samples.count;
  }
  if (samples.count > 0) {
    samples.mean_all = sum_all / static_cast<double>(samples.count);
    samples.mean_own = sum_own / static_cast<double>(samples.count);
  }
  return samples;
}

// One direction: every source triangle to the whole target and to the target's triangles of
// its own pair.
struct OneSidedResult {
  OneSidedDistance all;
  std::vector<OneSidedDistance> per_pair;  // indexed like the pairs; +inf where unmeasured
  std::vector<int32_t> far;                // the triangles with a sample farther than `far_distance`
};

// Samples every triangle of `source` on a barycentric grid (sub-edge <= spacing) and measures
// both distances to `target`. Then, as tetquality does, triangles whose samples could hide a
// larger distance (their max + sub-edge / sqrt 3 exceeds the max found -- overall, or of their
// pair -- by more than `tolerance`: the distance is 1-Lipschitz) are sampled again twice as
// finely, a few rounds, the largest excess first, within a budget of `refinement_budget`
// times the initial sample count for each of the two maxima.
// `done(fraction)` (from the calling thread) after each sixteenth of the first pass (to 0.8),
// after each refinement round, and at the end (1).
// `filter`: the samples that count on its flagged triangles (the triangle's mean is then over
// them, weighted by its area times the share that counts).
OneSidedResult sample_distances(const BoundaryModel& source, const std::vector<PairKey>& pairs,
                                const Target& target, double spacing, double tolerance,
                                double refinement_budget, const SampleFilter& filter, double far_distance,
                                const std::function<void(double)>& done) {
  const std::size_t count = source.triangles.size();
  const std::size_t npairs = pairs.size();
  std::vector<int32_t> pair_of(count);
  for (std::size_t t = 0; t < count; ++t)
    pair_of[t] = static_cast<int32_t>(std::lower_bound(pairs.begin(), pairs.end(), key_of(source.triangle_regions[t])) -
                                      pairs.begin());
  std::vector<int> halvings(count, 0);  // of the spacing, where resampled
  std::vector<SamplePlan> plans(count);
  std::vector<TriangleSamples> samples(count);
  std::vector<double> area(count);
  const auto corner = [&](std::size_t t, int k) {
    return source.vertices[static_cast<std::size_t>(source.triangles[t][static_cast<std::size_t>(k)])];
  };
  tbb::enumerable_thread_specific<SampleScratch> scratch;
  const auto measure = [&](std::size_t t) {
    const int32_t pair = pair_of[t];
    const auto run = [&](const std::function<bool(const Vec3&)>* counts) {
      samples[t] = sample_triangle(corner(t, 0), corner(t, 1), corner(t, 2), plans[t], target, pair,
                                   pairs[static_cast<std::size_t>(pair)], counts, scratch.local());
    };
    if (!filter.applies(t)) return run(nullptr);
    const std::function<bool(const Vec3&)> counts = [&](const Vec3& p) { return (*filter.counts)(t, p); };
    run(&counts);
  };
  constexpr std::size_t kPieces = 16;
  for (std::size_t piece = 0; piece < kPieces; ++piece) {
    tbb::parallel_for(count * piece / kPieces, count * (piece + 1) / kPieces, [&](std::size_t t) {
      const Vec3 a = corner(t, 0), b = corner(t, 1), c = corner(t, 2);
      plans[t] = sample_plan(a, b, c, spacing, 0);
      area[t] = 0.5 * norm(triangle_area_vector(a, b, c));
      measure(t);
    });
    if (done) done(0.8 * static_cast<double>(piece + 1) / kPieces);
  }
  double max_all = 0.0;
  std::vector<double> max_own(npairs, 0.0);
  int64_t initial_samples = 0;
  const auto update_maxima = [&](std::size_t t) {
    max_all = std::max(max_all, samples[t].max_all);
    double& own = max_own[static_cast<std::size_t>(pair_of[t])];
    own = std::max(own, samples[t].max_own);
  };
  for (std::size_t t = 0; t < count; ++t) {
    update_maxima(t);
    initial_samples += samples[t].count;
  }
  const auto initial_budget = static_cast<int64_t>(refinement_budget * static_cast<double>(initial_samples));
  int64_t budget_all = initial_budget;
  int64_t budget_own = initial_budget;
  constexpr int kRefinementRounds = 4;
  for (int round = 0; round < kRefinementRounds; ++round) {
    // (excess, triangle), first those that could raise the overall max, then the others.
    std::vector<std::pair<double, std::size_t>> for_all;
    std::vector<std::pair<double, std::size_t>> for_own;
    for (std::size_t t = 0; t < count; ++t) {
      const double cover = plans[t].cover;
      const double excess_all = samples[t].max_all + cover - max_all;
      const double pair_max = max_own[static_cast<std::size_t>(pair_of[t])];
      const double excess_own = std::isfinite(samples[t].max_own) ? samples[t].max_own + cover - pair_max : 0.0;
      if (excess_all > tolerance)
        for_all.emplace_back(excess_all, t);
      else if (excess_own > tolerance)
        for_own.emplace_back(excess_own, t);
    }
    // The chosen triangles with their finer plans (the plan's count is the cost).
    std::vector<std::pair<std::size_t, SamplePlan>> chosen;
    for (auto* suspects : {&for_all, &for_own}) {
      int64_t& budget = suspects == &for_all ? budget_all : budget_own;
      std::sort(suspects->begin(), suspects->end(), [](const auto& x, const auto& y) {
        return x.first != y.first ? x.first > y.first : x.second < y.second;
      });
      for (const auto& [excess, t] : *suspects) {
        const SamplePlan finer =
            sample_plan(corner(t, 0), corner(t, 1), corner(t, 2), spacing, halvings[t] + 1);
        if (finer.count > budget) break;
        budget -= finer.count;
        chosen.emplace_back(t, finer);
      }
    }
    if (chosen.empty()) break;
    tbb::parallel_for(std::size_t{0}, chosen.size(), [&](std::size_t i) {
      const auto& [t, finer] = chosen[i];
      plans[t] = finer;
      ++halvings[t];
      measure(t);
    });
    for (const auto& [t, finer] : chosen) update_maxima(t);
    if (done) done(0.8 + 0.2 * (round + 1) / kRefinementRounds);
  }
  if (done) done(1.0);  // also when the rounds ended early

  OneSidedResult result;
  result.per_pair.assign(npairs, OneSidedDistance{});
  std::vector<double> weighted_own(npairs, 0.0);
  std::vector<double> area_own(npairs, 0.0);
  double weighted = 0.0;
  double total_area = 0.0;
  for (std::size_t t = 0; t < count; ++t) {
    const auto pair = static_cast<std::size_t>(pair_of[t]);
    result.all.samples += samples[t].count;
    result.per_pair[pair].samples += samples[t].count;
    // The share of the triangle that counts (all of it, 1 exactly, but where filtered).
    const double counted_area =
        samples[t].count == samples[t].total
            ? area[t]
            : area[t] * static_cast<double>(samples[t].count) / static_cast<double>(samples[t].total);
    weighted += counted_area * samples[t].mean_all;
    total_area += counted_area;
    weighted_own[pair] += counted_area * samples[t].mean_own;
    area_own[pair] += counted_area;
    if (samples[t].count > 0 && samples[t].max_all > far_distance) result.far.push_back(static_cast<int32_t>(t));
  }
  result.all.max = max_all;
  result.all.mean = total_area > 0.0 ? weighted / total_area : 0.0;
  for (std::size_t k = 0; k < npairs; ++k) {
    result.per_pair[k].max = max_own[k];
    result.per_pair[k].mean = area_own[k] > 0.0 ? weighted_own[k] / area_own[k] : 0.0;
  }
  return result;
}

}  // namespace

BoundaryModel mesh_boundary(const TetMesh& mesh) {
  return mesh_boundary(mesh, boundary_faces(mesh));
}

BoundaryModel mesh_boundary(const TetMesh& mesh, const std::vector<FacePatch>& faces) {
  BoundaryModel surface;
  surface.vertices = mesh.vertices;
  surface.source = "mesh boundary";
  for (const FacePatch& patch : faces) {
    for (const auto& triangle : patch.triangles) {
      surface.triangles.push_back(triangle);
      surface.triangle_regions.push_back({patch.a, patch.b});
    }
  }
  return surface;
}

FidelityReport measure_fidelity_report(const BoundaryModel& input, const TetMesh& mesh,
                                       const FidelityParams& params) {
  return measure_fidelity_report(input, mesh_boundary(mesh), params);
}

FidelityReport measure_fidelity_report(const BoundaryModel& input, const BoundaryModel& surface,
                                       const FidelityParams& params) {
  FidelityReport report;
  report.global.diagonal = bounding_box(input).diagonal();
  // The pairs of either side, sorted, and their counts.
  std::vector<PairKey> pairs;
  for (const RegionPair& regions : surface.triangle_regions) pairs.push_back(key_of(regions));
  for (const RegionPair& regions : input.triangle_regions) pairs.push_back(key_of(regions));
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  report.pairs.resize(pairs.size());
  const auto index_of = [&](const RegionPair& regions) {
    return static_cast<std::size_t>(std::lower_bound(pairs.begin(), pairs.end(), key_of(regions)) - pairs.begin());
  };
  for (std::size_t k = 0; k < pairs.size(); ++k) std::tie(report.pairs[k].a, report.pairs[k].b) = pairs[k];
  for (const RegionPair& regions : surface.triangle_regions) ++report.pairs[index_of(regions)].mesh_faces;
  for (const RegionPair& regions : input.triangle_regions) ++report.pairs[index_of(regions)].input_triangles;
  for (PairFidelity& pair : report.pairs) {
    pair.mesh_to_input = {kInf, kInf, 0};
    pair.input_to_mesh = {kInf, kInf, 0};
  }
  if (surface.triangles.empty() || input.triangles.empty()) return report;

  const double diagonal = report.global.diagonal;
  const double spacing = params.spacing_fraction * diagonal;
  const double tolerance = params.tolerance_fraction * diagonal;
  // With both directions, the first half of the progress is mesh -> input.
  const double first_share = params.measure_input_to_mesh ? 0.5 : 1.0;
  const double second_from = params.measure_mesh_to_input ? 0.5 : 0.0;
  OneSidedResult mesh_to_input;
  mesh_to_input.per_pair.assign(pairs.size(), OneSidedDistance{});
  if (params.measure_mesh_to_input) {
    const Target to_input(input, pairs, params.shared_searches);
    mesh_to_input =
        sample_distances(surface, pairs, to_input, spacing, tolerance, params.refinement_budget, SampleFilter{}, kInf,
                         [&](double f) {
                           if (params.progress) params.progress(first_share * f);
                         });
  }
  OneSidedResult input_to_mesh;
  input_to_mesh.per_pair.assign(pairs.size(), OneSidedDistance{});
  if (params.measure_input_to_mesh) {
    SampleFilter input_filter;
    if (!params.filtered_input.empty()) {
      if (!params.input_sample_counts) throw InvalidInput("fidelity: filtered_input without input_sample_counts");
      input_filter = {&params.filtered_input, &params.input_sample_counts};
    }
    const Target to_mesh(surface, pairs, params.shared_searches);
    input_to_mesh = sample_distances(input, pairs, to_mesh, spacing, tolerance, params.refinement_budget, input_filter,
                                     params.far_input_distance, [&](double f) {
                                       if (params.progress) params.progress(second_from + (1.0 - second_from) * f);
                                     });
  }
  report.global.mesh_to_input = mesh_to_input.all;
  report.global.input_to_mesh = input_to_mesh.all;
  report.global.far_input_triangles = input_to_mesh.far;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    PairFidelity& pair = report.pairs[k];
    if (!pair.measured()) continue;
    pair.mesh_to_input = mesh_to_input.per_pair[k];
    pair.input_to_mesh = input_to_mesh.per_pair[k];
  }
  return report;
}

Fidelity measure_solid_surface_fidelity(const BoundaryModel& input, const std::vector<uint8_t>& internal,
                                        const std::vector<uint8_t>& crossing, const WindingSolid* solid,
                                        const BoundaryModel& surface, FidelityParams params, int64_t* pointwise) {
  const auto crosses = [&](std::size_t t) { return t < crossing.size() && crossing[t] != 0; };
  const auto inside = [&](std::size_t t) { return t < internal.size() && internal[t] != 0; };
  BoundaryModel solid_surface = input;
  solid_surface.triangles.clear();
  solid_surface.triangle_regions.clear();
  solid_surface.triangle_patch.clear();
  std::vector<int32_t> input_index;  // per triangle of solid_surface
  std::vector<uint8_t> filtered;
  int64_t pointwise_count = 0;
  for (std::size_t t = 0; t < input.triangles.size(); ++t) {
    const bool by_points = crosses(t) && solid != nullptr;
    if (inside(t) && !by_points) continue;
    filtered.push_back(by_points ? 1 : 0);
    pointwise_count += by_points ? 1 : 0;
    input_index.push_back(static_cast<int32_t>(t));
    solid_surface.triangles.push_back(input.triangles[t]);
    solid_surface.triangle_regions.push_back(input.triangle_regions[t]);
    if (t < input.triangle_patch.size()) solid_surface.triangle_patch.push_back(input.triangle_patch[t]);
  }
  if (pointwise != nullptr) *pointwise = pointwise_count;
  params.filtered_input = std::move(filtered);
  // The two sides of a point: along the triangle's normal, 1e-4 of its longest edge off.
  params.input_sample_counts = [&](std::size_t t, const Vec3& p) {
    const Triangle& tri = solid_surface.triangles[t];
    const Vec3& a = solid_surface.vertices[static_cast<std::size_t>(tri[0])];
    const Vec3& b = solid_surface.vertices[static_cast<std::size_t>(tri[1])];
    const Vec3& c = solid_surface.vertices[static_cast<std::size_t>(tri[2])];
    return solid->separates(p, normalized(triangle_area_vector(a, b, c)), 1e-4 * longest_side(a, b, c));
  };
  Fidelity fidelity = measure_fidelity(solid_surface, surface, params);
  for (int32_t& t : fidelity.far_input_triangles) t = input_index[static_cast<std::size_t>(t)];
  return fidelity;
}

Fidelity measure_fidelity(const BoundaryModel& input, const TetMesh& mesh, const FidelityParams& params) {
  return measure_fidelity_report(input, mesh, params).global;
}

Fidelity measure_fidelity(const BoundaryModel& input, const BoundaryModel& surface,
                          const FidelityParams& params) {
  return measure_fidelity_report(input, surface, params).global;
}

std::vector<PairFidelity> measure_interface_fidelity(const BoundaryModel& input, const TetMesh& mesh,
                                                     const FidelityParams& params) {
  return measure_fidelity_report(input, mesh, params).pairs;
}

}  // namespace tetpress
