// The connected parts of the input surface with no mesh vertex near them (lost_parts.hpp).
#include "tetpress/lost_parts.hpp"

#include <algorithm>
#include <vector>

#include "tetpress/geometry.hpp"
#include "tetpress/union_find.hpp"

namespace tetpress {

LostParts find_lost_parts(const BoundaryModel& input, const TetMesh& mesh, double margin) {
  LostParts result;
  const auto at = [](int32_t i) { return static_cast<std::size_t>(i); };
  UnionFind sets(input.vertices.size());
  for (const Triangle& tri : input.triangles) {
    sets.unite(tri[0], tri[1]);
    sets.unite(tri[0], tri[2]);
  }
  // Per part (numbered by first appearance): its box and triangles.
  std::vector<int32_t> part_of_root(input.vertices.size(), -1);
  std::vector<Box3> boxes;
  std::vector<int64_t> triangles;
  for (const Triangle& tri : input.triangles) {
    const int32_t root = sets.find(tri[0]);
    if (part_of_root[at(root)] < 0) {
      part_of_root[at(root)] = static_cast<int32_t>(boxes.size());
      boxes.emplace_back();
      triangles.push_back(0);
    }
    const auto part = at(part_of_root[at(root)]);
    for (const int32_t v : tri) boxes[part].extend(input.vertices[at(v)]);
    ++triangles[part];
  }
  result.parts = static_cast<int64_t>(boxes.size());
  // The vertices of the mesh's tets, by x, so that each box scans only its slab.
  std::vector<uint8_t> used(mesh.vertices.size(), 0);
  for (const Tet& tet : mesh.tets)
    for (const int32_t v : tet) used[at(v)] = 1;
  std::vector<Vec3> points;
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    if (used[v]) points.push_back(mesh.vertices[v]);
  std::sort(points.begin(), points.end(), [](const Vec3& a, const Vec3& b) { return a.x < b.x; });
  for (std::size_t part = 0; part < boxes.size(); ++part) {
    const Vec3 lo = boxes[part].min - Vec3{margin, margin, margin};
    const Vec3 hi = boxes[part].max + Vec3{margin, margin, margin};
    auto it =
        std::lower_bound(points.begin(), points.end(), lo.x, [](const Vec3& p, double x) { return p.x < x; });
    bool near = false;
    for (; it != points.end() && it->x <= hi.x && !near; ++it)
      near = it->y >= lo.y && it->y <= hi.y && it->z >= lo.z && it->z <= hi.z;
    if (near) continue;
    ++result.lost;
    result.lost_triangles += triangles[part];
    result.largest_lost_extent = std::max(result.largest_lost_extent, boxes[part].diagonal());
  }
  return result;
}

}  // namespace tetpress
