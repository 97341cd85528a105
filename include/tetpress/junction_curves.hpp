// Junction curves of a multi-region boundary model (edges where >= 3 regions meet) and the
// junction points where >= 4 meet, with nearest-point queries restricted to a region set.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "tetpress/boundary_model.hpp"
#include "tetpress/geometry.hpp"

namespace tetpress {

// A set of region ids as a bitmask: bit r set for region r (ids 0..63; 0 = exterior).
using RegionMask = uint64_t;

// The mask of region r alone; 0 when r is outside [0, 64).
constexpr RegionMask region_bit(int32_t r) {
  return r >= 0 && r < 64 ? RegionMask{1} << static_cast<unsigned>(r) : RegionMask{0};
}

// The closest point of segment [a, b] to p (clamped projection; a zero-length segment gives a).
Vec3 closest_point_on_segment(const Vec3& p, const Vec3& a, const Vec3& b);

// The nearest point on a junction segment; distance +inf (segment -1) when none qualified.
struct JunctionNearest {
  double distance = std::numeric_limits<double>::infinity();
  Vec3 closest;
  int32_t segment = -1;   // index into the segments
  RegionMask regions = 0;  // that segment's region set
};

// The nearest junction point; distance +inf (point -1) when none qualified.
struct JunctionPointNearest {
  double distance = std::numeric_limits<double>::infinity();
  Vec3 closest;
  int32_t point = -1;     // index into the junction points
  int32_t vertex = -1;    // its model vertex
  RegionMask regions = 0;  // union of the region sets of its incident segments
};

// Built once from a model, then queried concurrently: every const member is thread-safe and
// deterministic (ties go to the lower segment / point index).
//
// Vertices at bit-identical positions are welded (the lowest index represents them), so
// duplicated vertices between patches do not hide a junction. An edge's region set is the
// union of the `from` and `to` ids of its incident triangles; an edge with >= 3 regions in
// its set is a junction segment. Segments are ordered by their (lower, higher) vertex index.
class JunctionCurves {
 public:
  // Throws InvalidInput when a triangle's vertex index is out of range or a referenced vertex
  // is not finite.
  explicit JunctionCurves(const BoundaryModel& model);

  // false when some region id is outside [0, 64): then there are no segments and no points,
  // and every query returns distance +inf.
  bool supported() const { return supported_; }

  std::size_t segment_count() const { return segment_regions_.size(); }
  RegionMask segment_regions(std::size_t s) const { return segment_regions_[s]; }
  // The two model vertices (welded representatives, first < second).
  std::array<int32_t, 2> segment_vertices(std::size_t s) const { return segment_vertices_[s]; }
  // The distinct region sets of the segments, ascending.
  std::span<const RegionMask> region_sets() const { return segment_sets_; }

  // Nearest point of p on the segments whose region set S satisfies S ⊆ mask.
  JunctionNearest nearest(const Vec3& p, RegionMask mask) const;

  // Junction points: the vertices of segments where the union U of the region sets of the
  // incident segments has >= 4 regions (segments of two different sets meet there, or a
  // segment's own set has >= 4 regions). Ordered by vertex index.
  std::size_t point_count() const { return point_vertex_.size(); }
  int32_t point_vertex(std::size_t i) const { return point_vertex_[i]; }
  RegionMask point_regions(std::size_t i) const { return point_regions_[i]; }
  // The distinct region sets U of the junction points, ascending.
  std::span<const RegionMask> point_region_sets() const { return point_sets_; }

  // Nearest junction point of p among those whose U ⊆ mask.
  JunctionPointNearest nearest_point(const Vec3& p, RegionMask mask) const;

 private:
  // Primitives (segments or points, a point being a zero-length segment) grouped by region
  // set, one bounding-volume tree per group.
  struct Node {
    Box3 box;
    int32_t first_child = -1;  // -1: leaf over items [begin, end); else children c, c + 1
    int32_t begin = 0;
    int32_t end = 0;
  };
  struct Group {
    RegionMask mask = 0;
    int32_t root = -1;  // into nodes_
  };
  struct Forest {
    std::vector<Group> groups;       // ascending mask
    std::vector<Node> nodes;
    std::vector<int32_t> items;      // primitive ids, every subtree contiguous
    std::vector<Vec3> a, b;          // per item position (end points, in item order)
  };
  struct Hit {
    double squared_distance = std::numeric_limits<double>::infinity();
    Vec3 closest;
    int32_t id = -1;
  };

  static Forest build_forest(std::span<const RegionMask> masks, std::span<const Vec3> a,
                             std::span<const Vec3> b);
  static Hit search(const Forest& forest, const Vec3& p, RegionMask mask);

  bool supported_ = true;
  std::vector<std::array<int32_t, 2>> segment_vertices_;
  std::vector<RegionMask> segment_regions_;
  std::vector<RegionMask> segment_sets_;
  std::vector<int32_t> point_vertex_;
  std::vector<RegionMask> point_regions_;
  std::vector<RegionMask> point_sets_;
  Forest segment_forest_;
  Forest point_forest_;
};

}  // namespace tetpress
