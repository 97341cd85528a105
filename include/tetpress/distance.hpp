// Distance stage (DESIGN §3): exact point-to-boundary distances through an octree, the side
// (region) of a point, per-region generalized winding numbers and self-intersection counts.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "tetpress/boundary_model.hpp"
#include "tetpress/geometry.hpp"

namespace tetpress {

// Where on a triangle a closest point lies. Edge k joins corners k and (k+1) % 3.
enum class FeatureKind : uint8_t { face, edge, vertex };
struct TriangleFeature {
  FeatureKind kind = FeatureKind::face;
  int8_t index = 0;  // edge k or vertex k (0 for a face)
  friend bool operator==(const TriangleFeature&, const TriangleFeature&) = default;
};

struct PointTriangleResult {
  double squared_distance = 0.0;
  Vec3 closest;
  TriangleFeature feature;
};

// Exact closest point of triangle (a, b, c) to p by the Voronoi region of p in the triangle's
// plane (Eberly / Ericson). Degenerate (needle, zero-area) triangles fall back to the nearest
// of their three edges, so the result is always finite for finite input.
PointTriangleResult closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                              const Vec3& c);

// (The signed solid angle of a triangle, solid_angle(), is in geometry.hpp.)

struct WindingParams {
  double beta = 4.0;         // a tree node is "far" when distance > beta * node radius (>0);
                             // beta <= 0 means exact evaluation everywhere. With the
                             // second-order far field, 4 keeps |fast - exact| < 1e-3.
  int max_leaf_triangles = 8;  // BVH leaf size (triangles)
};

// Per-region generalized winding numbers (Jacobson et al. 2013):
// w_r(p) = (sum of solid angles of triangles with from == r minus those with to == r) / 4 pi,
// evaluated exactly or hierarchically (Barill et al. 2018: dipole, first- and second-order far field).
// Immutable after construction; every query is const and thread-safe.
class WindingNumbers {
 public:
  explicit WindingNumbers(const BoundaryModel& model, const WindingParams& params = {});
  ~WindingNumbers();
  WindingNumbers(WindingNumbers&&) noexcept;
  WindingNumbers& operator=(WindingNumbers&&) noexcept;

  // Number of region slots: 1 + the largest region id (slot 0 = exterior, always ~0 or -1).
  int32_t region_slots() const;
  // Fill w (size region_slots()) with w_r(p) for every region id r.
  void exact(const Vec3& p, std::span<double> w) const;
  void fast(const Vec3& p, std::span<double> w) const;
  void fast(const Vec3& p, std::span<double> w, double beta) const;  // this beta instead of the params'
  // fast(p, w, beta)[region] (the same bits), at about the cost of one slot's far field.
  double fast_region(const Vec3& p, int32_t region, double beta) const;
  // fast_region(p, region, beta) (the same bits, exact when beta <= 0) and, in `gradient`, the
  // gradient of the terms it sums: each far node's expansion and each near triangle's solid
  // angle differentiated in p (the sum jumps where a node changes between far and near).
  double fast_region_gradient(const Vec3& p, int32_t region, double beta, Vec3& gradient) const;
  // The region r >= 1 with the largest w_r > 0.5, else 0 (exterior).
  int32_t region_of(const Vec3& p) const;        // hierarchical
  int32_t region_of_exact(const Vec3& p) const;  // direct sum over every triangle

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

enum class DistanceStructure : uint8_t { octree, bvh };

struct DistanceParams {
  // The paper's octree, or a BVH (default: measured 1.7-2.2x faster, bench/distance).
  DistanceStructure structure = DistanceStructure::bvh;
  int max_leaf_triangles = 8;  // octree: split a leaf holding more triangles than this
  int max_depth = 12;          // octree: maximum depth (root = 0), stops endless splitting
  double root_growth = 1e-3;   // octree root = cubified bbox grown by this fraction of its side
  int bvh_leaf_triangles = 4;  // BVH: leaf size (triangles)
  WindingParams winding;       // for ambiguous sides (non-manifold or pinched features)
  // false: closest points only (closest, closest_between, any_within). The pseudo-normals and
  // winding numbers are not built, which saves most of the memory; the queries that answer a
  // side (nearest, nearest_between, region_of, winding_numbers) throw std::logic_error.
  bool sides = true;
  // With sides, false leaves out the winding numbers that decide nearest()'s ambiguous sides:
  // nearest(), region_of() and winding_numbers() then throw std::logic_error, and
  // nearest_by_pseudo_normals() answers (region -1 where the pseudo-normals cannot tell).
  bool winding_numbers = true;
};

struct NearestResult {
  double distance = 0.0;  // +inf when there is no candidate triangle
  Vec3 closest;
  int32_t triangle = -1;
  TriangleFeature feature;
  // nearest(): the region containing p (0 = exterior). nearest_between(p, a, b): a or b, the
  // side of the a|b interface p lies on (-1 when p lies on it, exactly in the plane beyond an
  // open interface's boundary, or no such triangle exists).
  int32_t region = 0;
  // nearest(): true when the pseudo-normals left the side ambiguous (p on the surface, or a
  // non-manifold / pinched feature) and the region came from the winding numbers.
  bool region_from_winding = false;
};

struct DistanceStats {
  int64_t nodes = 0;
  int64_t leaves = 0;
  int64_t leaf_references = 0;  // sum of triangle counts over leaves (>= triangles)
  int32_t depth = 0;
  int32_t region_pairs = 0;
};

// A value per triangle and its minimum below every node of one BoundaryDistance's search
// structure (BoundaryDistance::minima): what any_within_below prunes the search by.
struct TriangleMinima {
  std::vector<double> per_triangle;
  std::vector<double> per_node;
};

// Distances to the triangles of a BoundaryModel (it copies what it needs from the model).
// Immutable after construction; every query is const and thread-safe.
class BoundaryDistance {
 public:
  explicit BoundaryDistance(const BoundaryModel& model, const DistanceParams& params = {});
  ~BoundaryDistance();
  BoundaryDistance(BoundaryDistance&&) noexcept;
  BoundaryDistance& operator=(BoundaryDistance&&) noexcept;

  // The nearest point on any triangle, and the region containing p. `hint`: a triangle that is
  // likely near (e.g. the last answer for a point close by) or -1; the answer is the same
  // with any hint (the least distance, then the least index), found sooner with a good one.
  NearestResult nearest(const Vec3& p, int32_t hint = -1) const;
  // nearest() and nearest_between() without the side: region is -1. For callers that need
  // only the closest point (projections), which the side test would cost several times over.
  NearestResult closest(const Vec3& p, int32_t hint = -1) const;
  // nearest() without the winding numbers: region -1 where the pseudo-normals leave it ambiguous.
  NearestResult nearest_by_pseudo_normals(const Vec3& p, int32_t hint = -1) const;
  NearestResult closest_between(const Vec3& p, int32_t a, int32_t b, int32_t hint = -1) const;
  // The nearest point on the triangles whose unordered region pair is {a, b} (`hint` as for
  // nearest(): a triangle of another pair is no hint).
  NearestResult nearest_between(const Vec3& p, int32_t a, int32_t b, int32_t hint = -1) const;
  // True when some triangle lies within `radius` of p (closed: distance <= radius).
  bool any_within(const Vec3& p, double radius) const;
  // The same answer, trying triangle `witness` first (-1: none); where the answer is true
  // and the BVH found it, `witness` becomes the triangle found (a query nearby is likely to
  // have it within too).
  bool any_within(const Vec3& p, double radius, int32_t& witness) const;
  // `values` (one per triangle, in the model's order) with their minima over this structure's
  // nodes, for any_within_below.
  TriangleMinima minima(std::vector<double> values) const;
  // True when some triangle t with values.per_triangle[t] < below lies within `radius` of p
  // (closed, as any_within); `values` from this object's minima().
  bool any_within_below(const Vec3& p, double radius, const TriangleMinima& values, double below) const;
  // Appends to `out` every triangle (of the unordered region pair {a, b}; a < 0: of any pair)
  // whose corners' box lies within `radius` of p, once each, in increasing index: a superset
  // of the triangles within `radius`, for callers that test many points near p against them.
  void triangles_near(const Vec3& p, double radius, int32_t a, int32_t b, std::vector<int32_t>& out) const;
  // The region containing p (nearest() without the rest).
  int32_t region_of(const Vec3& p) const { return nearest(p).region; }

  const WindingNumbers& winding_numbers() const;
  DistanceStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct SelfIntersectionReport {
  int64_t disjoint_pairs = 0;       // intersecting pairs that share no vertex
  int64_t vertex_sharing_pairs = 0;  // pairs sharing one vertex that meet elsewhere too
  std::vector<std::pair<int32_t, int32_t>> examples;  // up to max_examples pairs, sorted
  int64_t total() const { return disjoint_pairs + vertex_sharing_pairs; }
};

// Pairs of intersecting triangles (pairs sharing an edge are not tested), using a BVH for
// candidates and exact orientation predicates (filtered) for the triangle-triangle test.
SelfIntersectionReport count_self_intersections(const BoundaryModel& model,
                                                int max_examples = 10);

// ---------------------------------------------------------------- local feature size

struct FeatureSizeParams {
  int max_iterations = 30;            // most shrinking steps against one triangle (>= 1)
  double min_radius_fraction = 1e-4;  // floor of every radius, fraction of the bbox diagonal
  double max_radius_fraction = 0.5;   // the starting (largest) radius, fraction of the diagonal
  // Faceting / sharp-edge filter: a surface point p limits the ball at vertex v only when,
  // seen from the centre of the ball through v and p tangent at v, v and p lie at least this
  // far apart (degrees, in (0, 180]): p lies in the cone of half-angle 90 - angle/2 around
  // the inward normal at v. 120 lets a convex edge or corner of interior angle >= 60 degrees
  // (box edges and corners) keep the thickness behind it, while a sharper wedge shrinks to
  // about its local edge length (its own triangles never count); nearby facets of a curved
  // surface (separation ~ twice their tilt) never count.
  double min_separation_degrees = 120.0;
};

// Inner medial radius (local feature size from the inside) at every model vertex: the radius
// of the largest ball tangent at the vertex, its centre on the inward angle-weighted
// pseudo-normal, with no surface point strictly inside (points of the triangles incident to
// the vertex never count; others only within the separation filter above). Shrinking balls
// (Ma, Bae, Choi, Kim 2012): start at the max radius and replace the ball by the one through
// the vertex and an offending point p, r = |v - p|^2 / (2 (v - p).n), done as one branch and
// bound over an internal BVH (the balls are nested) instead of repeated nearest-point
// queries: measured 1.1-1.8x faster, so `distance` is not consulted (kept for the call sites).
// Multi-region models: computed into every non-exterior region bordering the vertex (its
// normal is that region's outward pseudo-normal there) and the minimum is returned. Clamped
// to [min, max]_radius_fraction * bbox diagonal; a vertex used by no triangle gets the max,
// a vertex whose pseudo-normal vanishes the min. Parallel (oneTBB), deterministic (any thread
// count). Throws InvalidInput on bad parameters or model indices.
std::vector<double> inner_medial_radius(const BoundaryModel& model,
                                        const BoundaryDistance& distance,
                                        const FeatureSizeParams& params = {});

// Outer medial radius: the same into the exterior (region 0), e.g. half the width of a thin
// gap between two parts; the max radius at vertices that do not border the exterior.
std::vector<double> outer_medial_radius(const BoundaryModel& model,
                                        const BoundaryDistance& distance,
                                        const FeatureSizeParams& params = {});

}  // namespace tetpress
