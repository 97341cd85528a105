// The edge length the boundary asks for near a point: per-triangle finest edges (a region's own
// size, --region-edge) and a fidelity budget (--tolerance) measured as the input's deviation from a plane.
#pragma once

// How the grid uses it (DESIGN §4, sizing)
// -----------------------------------------
// Every input triangle carries two edge lengths: the finest edge allowed next to it (the
// global -e / -l, or the smaller size of a region it bounds) and the edge it requires (the
// finest edge without a tolerance; +infinity with one, until require() lowers it). A grid tet
// near the boundary is split while its mean edge exceeds the required edge of a triangle
// within its reach; else, with a tolerance H, while it exceeds the finest edge of such a
// triangle and the input inside a ball around the tet (radius reach_factor x its mean edge)
// deviates from a plane by more than deviation_factor x H: flat parts stay coarse, curved
// parts and creases refine. The pipeline then measures the mesh and, where its boundary is
// still farther than H from the input (halted vertices, creases), lowers the required edge
// there and meshes again. The BMT keeps neighbours within one level, so the transitions stay
// conforming and gradual.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "tetpress/boundary_model.hpp"
#include "tetpress/geometry.hpp"

namespace tetpress {

struct SizingParams {
  double tolerance = 0.0;         // H, model units; 0: no fidelity budget (finest edges everywhere)
  // A tet coarser than the finest edge is split where the deviation from a plane of the input in
  // its ball exceeds this times H. The chord error of a surface of curvature k under edges h is
  // h^2 k / 8 while the half spread in a ball of radius 2h is h^2 k: the factor leaves room for
  // the d-mesh's facets being larger than one grid edge and for the creases. Measured at
  // H = 0.5% on spot, fandisk, rocker-arm, homer: 2.0 left spot at 0.553%, 1.5 met H on all
  // four (with the pipeline's passes where a halted vertex stayed off), 1.0 gave 1.6x the tets.
  double deviation_factor = 1.5;
  double reach_factor = 2.0;      // ball radius = this times the tet's mean edge
};

class BoundarySizing {
 public:
  // `finest_edge[t]`: the finest edge wanted next to triangle t of `model` (> 0 each).
  // Throws InvalidInput on a size array of the wrong length, a non-positive size or bad params.
  BoundarySizing(const BoundaryModel& model, std::vector<double> finest_edge, const SizingParams& params = {});
  ~BoundarySizing();
  BoundarySizing(BoundarySizing&&) noexcept;
  BoundarySizing& operator=(BoundarySizing&&) noexcept;

  // True when a triangle within `radius` of p allows a finest edge below `edge`.
  bool finer_within(const Vec3& p, double radius, double edge) const;
  // True when a triangle within `radius` of p requires an edge below `edge`.
  bool required_within(const Vec3& p, double radius, double edge) const;
  // Every triangle within radius[i] of point[i] requires at most edge[i] from now on (never
  // below its finest edge). Returns how many triangles it lowered. Not thread-safe.
  int64_t require(std::span<const Vec3> points, std::span<const double> radii, std::span<const double> edges);
  // Half the spread of the heights of the input inside the ball (p, radius) along the mean
  // normal of the triangles meeting it (area-weighted): 0 for a plane; +infinity where their
  // normals cancel out (a thin part or a fold within the ball); 0 when no triangle meets it.
  double deviation_from_plane(const Vec3& p, double radius) const;
  // The tolerance's part of the grid criterion for a tet coarser than the finest edge nearby
  // (centroid, mean edge): the deviation test (true without a tolerance).
  bool wants_split(const Vec3& centroid, double mean_edge) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The half spread of the heights along unit `normal` of the part of triangle (a, b, c) inside
// the ball (center, radius): {min, max} of dot(normal, q - center) over that part. Exact: the
// extremes of a linear function over a triangle cut by a ball lie at its corners inside the
// ball, where its edges leave the ball, or at the extreme points of the cut disk.
// Precondition: the triangle meets the ball.
std::pair<double, double> height_range_in_ball(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& center,
                                               double radius, const Vec3& normal);

}  // namespace tetpress
