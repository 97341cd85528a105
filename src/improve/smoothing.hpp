// Smoothing of one vertex of the improvement stage: an active-set ascent of the minimum
// quality of its star (free, on a surface, on a curve), and placement of a halted vertex.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "improve/tet_quality.hpp"
#include "improve/tet_topology.hpp"
#include "tetpress/improve.hpp"

namespace tetpress::improve_detail {

struct SmoothingParams {
  QualityWeights weight;           // of q's terms
  int iterations = 6;              // ascent steps
  int line_search_steps = 8;       // halvings per step
  double feature_tolerance = 0.2;  // surface-edge midpoint gap allowed, times edge length
  double min_improvement = 1e-4;   // degrees
  double active_window = 0.5;      // degrees: tets within this of the minimum steer the step
};

// One vertex and what constrains it.
struct SmoothingVertex {
  int32_t vertex = -1;
  VertexRole role = VertexRole::free;
  bool pending = false;  // not yet on its target: may move, but never farther from it
};

// Everything a smoothing call reads; positions are written only at `vertex` (the caller
// guarantees that no other vertex of its star moves meanwhile).
struct SmoothingWorld {
  const TetTopology& topology;
  std::vector<Vec3>& positions;
  const std::vector<VertexRole>& roles;
  const std::vector<uint8_t>& pending;
  const ConstraintFn& target;
};

struct SmoothingScratch {
  std::vector<int32_t> neighbours;
  std::vector<int32_t> surface;  // neighbours across a hull or interface face
  std::vector<double> edge_gap;
  std::vector<double> quality;
  std::vector<Vec3> gradient;
  std::vector<int32_t> order;
  std::vector<int32_t> ordered;  // the star's tets, worst first
};

struct SmoothingOutcome {
  int moves = 0;                            // accepted steps
  double quality_before = kInvalidQuality;  // min q of the star
  double quality_after = kInvalidQuality;
};

// Raises the minimum quality of the star (tets `star`, all containing the vertex) by at
// least min_improvement per accepted step, never lowering it.
SmoothingOutcome smooth_vertex(const SmoothingWorld& world, const SmoothingVertex& vertex, std::span<const int32_t> star,
                               const SmoothingParams& params, SmoothingScratch& scratch);

// Moves a pending vertex toward its target: the whole way (then, for a surface or curve
// vertex, smoothed on its target from there), else 1/2, 1/4, ... of the way (`fractions` tries
// in all), the first position whose star quality is at least min(its quality now, floor).
// Returns 2 when it reached the target, 1 when it moved part of the way, 0 otherwise.
int place_pending(const SmoothingWorld& world, int32_t vertex, VertexRole role, std::span<const int32_t> star,
                  const SmoothingParams& params, double floor, int fractions, SmoothingScratch& scratch);

// The point of the convex hull of `points` (at most 6 are used) nearest to the origin.
Vec3 min_norm_point(std::span<const Vec3> points);

}  // namespace tetpress::improve_detail
