// Self-intersection count of a boundary model: BVH box-overlap candidates, then a
// triangle-triangle test by exact orientation predicates (coplanar pairs in 2D).
#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "distance/bvh.hpp"
#include "tetpress/exact_orient.hpp"
#include "distance/model_check.hpp"
#include "tetpress/distance.hpp"

namespace tetpress {
namespace {

int orient3(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return detail::orient3d(a, b, c, d);
}

struct P2 {
  double x, y;
};
int orient2(const P2& a, const P2& b, const P2& c) {  // exact, as a lifted orient3d
  return detail::orient3d({a.x, a.y, 0.0}, {b.x, b.y, 0.0}, {c.x, c.y, 0.0}, {a.x, a.y, 1.0});
}
bool on_segment2(const P2& a, const P2& b, const P2& p) {  // p collinear with a, b
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}
bool segments_meet2(const P2& a, const P2& b, const P2& c, const P2& d) {
  const int o1 = orient2(a, b, c);
  const int o2 = orient2(a, b, d);
  const int o3 = orient2(c, d, a);
  const int o4 = orient2(c, d, b);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == 0 && on_segment2(a, b, c)) || (o2 == 0 && on_segment2(a, b, d)) ||
         (o3 == 0 && on_segment2(c, d, a)) || (o4 == 0 && on_segment2(c, d, b));
}
bool in_triangle2(const P2& p, const P2& a, const P2& b, const P2& c) {
  const int o1 = orient2(a, b, p);
  const int o2 = orient2(b, c, p);
  const int o3 = orient2(c, a, p);
  return (o1 >= 0 && o2 >= 0 && o3 >= 0) || (o1 <= 0 && o2 <= 0 && o3 <= 0);
}

// Projection dropping the dominant axis of normal n.
P2 project(const Vec3& p, int drop) {
  return drop == 0 ? P2{p.y, p.z} : (drop == 1 ? P2{p.z, p.x} : P2{p.x, p.y});
}
int dominant_axis(const Vec3& n) {
  const double ax = std::abs(n.x), ay = std::abs(n.y), az = std::abs(n.z);
  return ax >= ay && ax >= az ? 0 : (ay >= az ? 1 : 2);
}

// Closed segment [p, q] against closed triangle (a, b, c), given the sides of p and q of the
// triangle's plane (orient3d(a, b, c, .)).
bool segment_meets_triangle(const Vec3& p, const Vec3& q, int sp, int sq, const Vec3& a, const Vec3& b,
                            const Vec3& c) {
  if (sp * sq > 0) return false;
  if (sp == 0 && sq == 0) {  // coplanar: 2D
    const int drop = dominant_axis(triangle_area_vector(a, b, c));
    const P2 p2 = project(p, drop), q2 = project(q, drop);
    const P2 a2 = project(a, drop), b2 = project(b, drop), c2 = project(c, drop);
    return in_triangle2(p2, a2, b2, c2) || segments_meet2(p2, q2, a2, b2) ||
           segments_meet2(p2, q2, b2, c2) || segments_meet2(p2, q2, c2, a2);
  }
  const int o1 = orient3(p, q, a, b);
  const int o2 = orient3(p, q, b, c);
  const int o3 = orient3(p, q, c, a);
  return (o1 >= 0 && o2 >= 0 && o3 >= 0) || (o1 <= 0 && o2 <= 0 && o3 <= 0);
}

bool segment_meets_triangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  return segment_meets_triangle(p, q, orient3(a, b, c, p), orient3(a, b, c, q), a, b, c);
}

// The sides of t's corners of u's plane; false when all three are strictly on one side (then
// no edge of t meets u, nor any edge of u, in u's plane, meets t).
bool straddles(const std::array<Vec3, 3>& t, const std::array<Vec3, 3>& u, int (&side)[3]) {
  for (int i = 0; i < 3; ++i) side[i] = orient3(u[0], u[1], u[2], t[i]);
  return !((side[0] > 0 && side[1] > 0 && side[2] > 0) || (side[0] < 0 && side[1] < 0 && side[2] < 0));
}

bool triangles_meet(const std::array<Vec3, 3>& t, const std::array<Vec3, 3>& u) {
  int t_sides[3], u_sides[3];  // t's corners of u's plane, u's of t's
  if (!straddles(t, u, t_sides) || !straddles(u, t, u_sides)) return false;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    if (segment_meets_triangle(t[i], t[j], t_sides[i], t_sides[j], u[0], u[1], u[2])) return true;
    if (segment_meets_triangle(u[i], u[j], u_sides[i], u_sides[j], t[0], t[1], t[2])) return true;
  }
  return false;
}

}  // namespace

SelfIntersectionReport count_self_intersections(const BoundaryModel& model, int max_examples) {
  detail::check_model(model);
  const std::size_t n = model.triangles.size();
  std::vector<Box3> boxes(n);
  std::vector<std::array<Vec3, 3>> corners(n);
  for (std::size_t t = 0; t < n; ++t) {
    for (int k = 0; k < 3; ++k) {
      corners[t][k] = model.vertices[model.triangles[t][k]];
      boxes[t].extend(corners[t][k]);
    }
  }
  const detail::Bvh bvh = detail::build_bvh(boxes, 4);
  struct Found {
    int32_t t, u;
    bool shared;
  };
  tbb::enumerable_thread_specific<std::vector<Found>> local;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256), [&](const auto& range) {
    auto& out = local.local();
    int32_t stack[128];
    for (std::size_t ti = range.begin(); ti != range.end(); ++ti) {
      const auto t = static_cast<int32_t>(ti);
      const Box3& bt = boxes[ti];
      const auto& tt = model.triangles[ti];
      int top = 0;
      if (!bvh.nodes.empty()) stack[top++] = 0;
      while (top > 0) {
        const auto& node = bvh.nodes[stack[--top]];
        const Box3& b = node.box;
        if (b.min.x > bt.max.x || b.max.x < bt.min.x || b.min.y > bt.max.y ||
            b.max.y < bt.min.y || b.min.z > bt.max.z || b.max.z < bt.min.z) {
          continue;
        }
        if (node.first_child >= 0) {
          stack[top++] = node.first_child;
          stack[top++] = node.first_child + 1;
          continue;
        }
        for (int32_t i = node.begin; i < node.end; ++i) {
          const int32_t u = bvh.order[i];
          if (u <= t) continue;
          const auto& tu = model.triangles[u];
          int shared = 0;
          int ts = -1, us = -1;
          for (int a = 0; a < 3; ++a) {
            for (int c = 0; c < 3; ++c) {
              if (tt[a] == tu[c]) {
                ++shared;
                ts = a;
                us = c;
              }
            }
          }
          if (shared >= 2) continue;
          bool hit = false;
          if (shared == 0) {
            hit = triangles_meet(corners[t], corners[u]);
          } else {  // meet beyond the shared vertex: the opposite edges decide
            const auto& ct = corners[t];
            const auto& cu = corners[u];
            hit = segment_meets_triangle(ct[(ts + 1) % 3], ct[(ts + 2) % 3], cu[0], cu[1],
                                         cu[2]) ||
                  segment_meets_triangle(cu[(us + 1) % 3], cu[(us + 2) % 3], ct[0], ct[1],
                                         ct[2]);
          }
          if (hit) out.push_back({t, u, shared == 1});
        }
      }
    }
  });
  std::vector<Found> all;
  for (const auto& v : local) all.insert(all.end(), v.begin(), v.end());
  std::sort(all.begin(), all.end(),
            [](const Found& a, const Found& b) { return a.t < b.t || (a.t == b.t && a.u < b.u); });
  SelfIntersectionReport rep;
  for (const Found& f : all) {
    (f.shared ? rep.vertex_sharing_pairs : rep.disjoint_pairs) += 1;
    if (static_cast<int>(rep.examples.size()) < max_examples) rep.examples.emplace_back(f.t, f.u);
  }
  return rep;
}

}  // namespace tetpress
