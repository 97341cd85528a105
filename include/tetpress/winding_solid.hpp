// The solid that an open or self-intersecting surface evidently encloses, from its winding
// numbers: the side, the distance to that solid's boundary and the point there to aim for.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "tetpress/boundary_model.hpp"
#include "tetpress/distance.hpp"

namespace tetpress {

// What a triangle of the surface is to the solid, by the mean winding number of its two sides
// (w beside the triangle is that mean -+ 1/2 on its outer / inner side):
//   bounding: the 1/2 level lies between its sides (a closed surface's triangle: mean 1/2);
//   internal: both sides are inside (mean >= internal_from: a part of a self-intersecting
//             surface inside another part, mean 3/2);
//   sheet:    it encloses nothing (mean < sheet_below: a stray or flat sheet, mean 0).
enum class TriangleRole : uint8_t { bounding, internal, sheet };

struct WindingSolidParams {
  double sheet_below = 0.2;     // a mean winding number below this makes a sheet
  double internal_from = 0.95;  // ... from this on, an internal triangle
  // Sheets are meshed as plates of this half thickness (model units; > 0), since a user who
  // gives a sheet wants it covered; the plates join the solid.
  double sheet_half_thickness = 0.0;
  // Over a hole (the nearest bounding point on an open edge) the target is the w = 1/2 level
  // set, reached by Newton steps on w (its gradient from the hierarchical sum), each at most
  // the bounding point's distance or this long, whichever is longer; 0: no caps.
  double cap_step = 0.0;
  WindingParams winding;
};

struct WindingSolidStats {
  int64_t bounding = 0, internal = 0, sheet = 0;
  int64_t open_edges = 0;  // edges of one triangle (hole rims)
};

struct SolidTarget {
  double signed_distance = 0.0;  // < 0 inside the solid
  Vec3 closest;                  // the nearest point found on the solid's boundary
  Vec3 normal;                   // the boundary's outward unit normal there
  bool on_cap = false;           // closest lies on a hole's w = 1/2 cap
  // The nearest bounding triangle (an index among the bounding ones; -1: none): a hint for
  // the next query near p.
  int32_t bounding_triangle = -1;
};

// Built from a one-region surface (region pair {1, 0}, outward normals, as outer_boundary()
// gives). Immutable after construction; every query is const and thread-safe.
class WindingSolid {
 public:
  WindingSolid(const BoundaryModel& surface, const WindingSolidParams& params);
  ~WindingSolid();
  WindingSolid(WindingSolid&&) noexcept;
  WindingSolid& operator=(WindingSolid&&) noexcept;

  // The nearest boundary point found and the side of p: from the pseudo-normals of the
  // bounding triangles where they are clean (no crossing, no open edge, no other role around),
  // else from w >= 1/2.
  SolidTarget target(const Vec3& p) const;
  // target() without the side where it needs none: signed_distance >= 0 then (the side is
  // found only where a plate's boundary could be nearer than the bounding triangles').
  // `hint`: a bounding_triangle of an earlier answer near p, or -1; the answer is the same with
  // any hint (BoundaryDistance::closest), found sooner with a good one.
  SolidTarget nearest_point(const Vec3& p, int32_t hint = -1) const;
  bool inside(const Vec3& p) const;  // w >= 1/2, or within a plate
  double winding_number(const Vec3& p) const;  // of the bounding and internal triangles
  const std::vector<TriangleRole>& roles() const;  // per surface triangle
  // Per surface triangle: 1 where it crosses another triangle of the surface, so that its role
  // (read beside its centroid) may not hold all along it.
  const std::vector<uint8_t>& crossing() const;
  // The role at a point p of a surface triangle with this unit normal: whether p lies on the
  // solid's boundary, inside (w >= 1/2) on exactly one side (at p -+ offset normal).
  bool separates(const Vec3& p, const Vec3& unit_normal, double offset) const;
  WindingSolidStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The holes of a surface: the loops of its open edges (edges of one triangle), as connected
// sets of such edges, with their perimeters, longest first.
struct HoleFacts {
  std::vector<double> perimeters;
};
HoleFacts hole_facts(const BoundaryModel& surface);

// The volume inside `solid`, estimated by its cells^3 cell centres over `box` (a cell centre
// stands for its cell; the error is about the boundary area times a cell side).
double winding_volume(const WindingSolid& solid, const Box3& box, int cells);

// Per triangle of a one-region surface: the mean of the winding numbers of all its triangles
// on its two sides (evaluated just off its centroid), as the roles above read it.
std::vector<double> mean_side_winding(const BoundaryModel& surface, const WindingParams& params = {});

}  // namespace tetpress
