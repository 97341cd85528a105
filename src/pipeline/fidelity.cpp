// Two-sided sampled distances between a tet mesh's boundary faces and the input triangles,
// globally and per region pair in one pass: a parallel loop of exact nearest-point queries.
#include "tetpress/fidelity.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>
#include <vector>

#include <tbb/parallel_for.h>

#include "tetpress/distance.hpp"
#include "tetpress/quality.hpp"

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

// Distances to one side's triangles: closest points only (no side is decided, so the
// structure has no pseudo-normals or winding numbers). The nearest triangle of all tells
// whether the own pair's distance is the same, else a search restricted to the pair answers.
class Target {
 public:
  Target(const BoundaryModel& model, const std::vector<PairKey>& pairs)
      : distance_(model, closest_points_only()), pair_(model.triangles.size()), has_pair_(pairs.size(), false) {
    for (std::size_t t = 0; t < model.triangles.size(); ++t) {
      const PairKey key = key_of(model.triangle_regions[t]);
      pair_[t] = static_cast<int32_t>(std::lower_bound(pairs.begin(), pairs.end(), key) - pairs.begin());
      has_pair_[static_cast<std::size_t>(pair_[t])] = true;
    }
  }
  bool has_pair(int32_t pair) const { return has_pair_[static_cast<std::size_t>(pair)]; }

  TwoDistances distances(const Vec3& p, int32_t pair, const PairKey& key) const {
    const NearestResult any = distance_.closest(p);
    TwoDistances d{any.distance, kInf};
    if (any.triangle >= 0 && pair_[static_cast<std::size_t>(any.triangle)] == pair)
      d.own = any.distance;
    else if (has_pair(pair))
      d.own = distance_.closest_between(p, key.first, key.second).distance;
    return d;
  }

 private:
  static DistanceParams closest_points_only() {
    DistanceParams params;
    params.sides = false;
    return params;
  }
  BoundaryDistance distance_;
  std::vector<int32_t> pair_;  // per triangle, index into the pairs
  std::vector<bool> has_pair_;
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

// Distances from the samples of one triangle, as its plan says.
struct TriangleSamples {
  double max_all = 0.0;
  double mean_all = 0.0;
  double max_own = 0.0;
  double mean_own = 0.0;
  int64_t count = 0;
};

template <class DistancesTo>
TriangleSamples sample_triangle(const Vec3& a, const Vec3& b, const Vec3& c, const SamplePlan& plan,
                                const DistancesTo& distances_to) {
  TriangleSamples samples;
  double sum_all = 0.0;
  double sum_own = 0.0;
  const auto sample = [&](const Vec3& p) {
    const TwoDistances d = distances_to(p);
    samples.max_all = std::max(samples.max_all, d.all);
    samples.max_own = std::max(samples.max_own, d.own);
    sum_all += d.all;
    sum_own += d.own;
    ++samples.count;
  };
  if (plan.rows == 0) {
    const int n = plan.n;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j)
        sample(a + (static_cast<double>(i) / n) * (b - a) + (static_cast<double>(j) / n) * (c - a));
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
      for (int i = 0; i <= divisions; ++i) sample(from + (static_cast<double>(i) / divisions) * (to - from));
    }
    sample(q);
  }
  samples.mean_all = sum_all / static_cast<double>(samples.count);
  samples.mean_own = sum_own / static_cast<double>(samples.count);
  return samples;
}

// One direction: every source triangle to the whole target and to the target's triangles of
// its own pair.
struct OneSidedResult {
  OneSidedDistance all;
  std::vector<OneSidedDistance> per_pair;  // indexed like the pairs; +inf where unmeasured
};

// Samples every triangle of `source` on a barycentric grid (sub-edge <= spacing) and measures
// both distances to `target`. Then, as tetquality does, triangles whose samples could hide a
// larger distance (their max + sub-edge / sqrt 3 exceeds the max found -- overall, or of their
// pair -- by more than `tolerance`: the distance is 1-Lipschitz) are sampled again twice as
// finely, a few rounds, the largest excess first, within a budget of `refinement_budget`
// times the initial sample count for each of the two maxima.
OneSidedResult sample_distances(const BoundaryModel& source, const std::vector<PairKey>& pairs, const Target& target,
                                double spacing, double tolerance, double refinement_budget) {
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
  const auto measure = [&](std::size_t t) {
    const int32_t pair = pair_of[t];
    const PairKey& key = pairs[static_cast<std::size_t>(pair)];
    samples[t] = sample_triangle(corner(t, 0), corner(t, 1), corner(t, 2), plans[t],
                                 [&](const Vec3& p) { return target.distances(p, pair, key); });
  };
  tbb::parallel_for(std::size_t{0}, count, [&](std::size_t t) {
    const Vec3 a = corner(t, 0), b = corner(t, 1), c = corner(t, 2);
    plans[t] = sample_plan(a, b, c, spacing, 0);
    area[t] = 0.5 * norm(triangle_area_vector(a, b, c));
    measure(t);
  });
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
  }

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
    weighted += area[t] * samples[t].mean_all;
    total_area += area[t];
    weighted_own[pair] += area[t] * samples[t].mean_own;
    area_own[pair] += area[t];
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
  BoundaryModel surface;
  surface.vertices = mesh.vertices;
  surface.source = "mesh boundary";
  for (const FacePatch& patch : boundary_faces(mesh)) {
    for (const auto& triangle : patch.triangles) {
      surface.triangles.push_back(triangle);
      surface.triangle_regions.push_back({patch.a, patch.b});
    }
  }
  return surface;
}

FidelityReport measure_fidelity_report(const BoundaryModel& input, const TetMesh& mesh,
                                       const FidelityParams& params) {
  FidelityReport report;
  report.global.diagonal = bounding_box(input).diagonal();
  const BoundaryModel surface = mesh_boundary(mesh);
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
  const Target to_input(input, pairs);
  const Target to_mesh(surface, pairs);
  const OneSidedResult mesh_to_input =
      sample_distances(surface, pairs, to_input, spacing, tolerance, params.refinement_budget);
  const OneSidedResult input_to_mesh =
      sample_distances(input, pairs, to_mesh, spacing, tolerance, params.refinement_budget);
  report.global.mesh_to_input = mesh_to_input.all;
  report.global.input_to_mesh = input_to_mesh.all;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    PairFidelity& pair = report.pairs[k];
    if (!pair.measured()) continue;
    pair.mesh_to_input = mesh_to_input.per_pair[k];
    pair.input_to_mesh = input_to_mesh.per_pair[k];
  }
  return report;
}

Fidelity measure_fidelity(const BoundaryModel& input, const TetMesh& mesh, const FidelityParams& params) {
  return measure_fidelity_report(input, mesh, params).global;
}

std::vector<PairFidelity> measure_interface_fidelity(const BoundaryModel& input, const TetMesh& mesh,
                                                     const FidelityParams& params) {
  return measure_fidelity_report(input, mesh, params).pairs;
}

}  // namespace tetpress
