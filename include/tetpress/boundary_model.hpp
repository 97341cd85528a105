// The input of the mesher: triangles, each separating an ordered pair of regions.
// Plain index-based arrays (struct of arrays); region 0 is the exterior.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "tetpress/geometry.hpp"

namespace tetpress {

using Triangle = std::array<int32_t, 3>;

// A triangle's regions: its right-hand-rule normal points from region `from` into region `to`.
struct RegionPair {
  int32_t from = 1;
  int32_t to = 0;
  friend bool operator==(const RegionPair&, const RegionPair&) = default;
};

// One triangulated surface as a single-surface file gives it (OBJ, OFF, STL, PLY).
struct SurfaceMesh {
  std::vector<Vec3> vertices;
  std::vector<Triangle> triangles;
};

// A surface patch: a group of triangles that came together from the input
// (an OFF file of a patch complex, a Gmsh surface entity, one surface file).
struct Patch {
  std::string name;       // file name or "surface 7"
  RegionPair regions;     // as stated by the input (orientation of its triangles)
};

struct BoundaryModel {
  std::vector<Vec3> vertices;
  std::vector<Triangle> triangles;
  std::vector<RegionPair> triangle_regions;  // one per triangle
  std::vector<int32_t> triangle_patch;       // one per triangle, index into patches
  std::vector<Patch> patches;
  std::map<int32_t, std::string> region_names;  // every region in use, 0 = "exterior"
  std::string source;                           // file name(s), for messages

  std::size_t triangle_count() const { return triangles.size(); }
};

// Bounding box of the referenced vertices.
Box3 bounding_box(const BoundaryModel& model);

// Whether a triangle with these regions has the exterior on one side (is on the outer boundary).
inline bool faces_exterior(const RegionPair& regions) {
  return regions.from == 0 || regions.to == 0;
}
// The triangles of `model` with the exterior on one side (faces_exterior), in their order, as
// one region 1 (outward normals): the boundary of the union of its regions.
BoundaryModel outer_boundary(const BoundaryModel& model);
// The triangles with region r on one side, as the boundary of one region 1 (outward normals).
BoundaryModel region_boundary(const BoundaryModel& model, int32_t r);

}  // namespace tetpress
