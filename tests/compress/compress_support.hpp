// Test support for the compression stage: analytic shapes (sphere, box, torus) as boundary
// queries, a graded BMT grid around them, the 25% enveloped d-mesh rule, and tet quality.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "tetpress/bmt.hpp"
#include "tetpress/compress.hpp"
#include "tetpress/geometry.hpp"
#include "tetpress/tet_mesh.hpp"

namespace tetpress::compress_test {

inline const Vec3& at(const std::vector<Vec3>& p, int32_t i) {
  return p[static_cast<std::size_t>(i)];
}

inline BoundaryTarget sphere_target(const Vec3& p, const Vec3& c, double r) {
  const Vec3 d = p - c;
  const double len = norm(d);
  const Vec3 u = len > 0.0 ? d / len : Vec3{1, 0, 0};
  return {c + r * u, len - r};
}

inline BoundaryTarget box_target(const Vec3& p, const Box3& b) {
  Vec3 clamped = component_max(b.min, component_min(p, b.max));
  if (!(clamped == p)) return {clamped, norm(p - clamped)};
  int best_axis = 0;
  double best = 1e300, best_value = 0.0;
  for (int a = 0; a < 3; ++a) {
    for (const double wall : {b.min[a], b.max[a]}) {
      const double gap = std::abs(p[a] - wall);
      if (gap < best) best = gap, best_axis = a, best_value = wall;
    }
  }
  Vec3 q = p;
  q[best_axis] = best_value;
  return {q, -best};
}

// Torus around the z axis through c: major radius big, minor radius small.
inline BoundaryTarget torus_target(const Vec3& p, const Vec3& c, double big, double small) {
  const Vec3 d = p - c;
  const double rho = std::hypot(d.x, d.y);
  const Vec3 ring = rho > 0 ? c + Vec3{big * d.x / rho, big * d.y / rho, 0} : c + Vec3{big, 0, 0};
  return sphere_target(p, ring, small);
}

// The d-mesh of a graded grid by the 25% enveloped rule, compacted.
// A target surface that does not depend on the vertex, and its per-vertex query form.
using ShapeFn = std::function<BoundaryTarget(const Vec3&)>;
inline BoundaryQueryFn per_vertex(ShapeFn shape) {
  return [shape = std::move(shape)](int32_t, const Vec3& p) { return shape(p); };
}

struct DMeshCase {
  TetMesh mesh;
  std::vector<uint8_t> marked;
  int max_level = 0;
  double finest_edge = 0.0;  // mean edge length at max_level
};

inline DMeshCase make_case(const ShapeFn& shape, double coarse_cell, int max_level,
                           int min_level = 0) {
  Box3 unit;
  unit.extend(Vec3{0, 0, 0});
  unit.extend(Vec3{1, 1, 1});
  const auto grid =
      build_bmt(unit, BmtParams{coarse_cell, max_level, min_level},
                [&](const Vec3& c, double r) { return std::abs(shape(c).signed_distance) <= r; });
  const TetMesh full = extract_bmt_mesh(grid);
  const std::size_t n = full.vertices.size();
  std::vector<double> phi(n);
  for (std::size_t i = 0; i < n; ++i) phi[i] = shape(full.vertices[i]).signed_distance;
  std::vector<uint8_t> enveloped(n, 0);
  for (std::size_t i = 0; i < n; ++i) enveloped[i] = phi[i] < 0 ? 1 : 0;
  for (const Tet& t : full.tets) {  // phi_j <= -3 phi_i over every edge neighbour j
    for (int32_t a : t) {
      for (int32_t b : t) {
        if (phi[static_cast<std::size_t>(b)] > -3.0 * phi[static_cast<std::size_t>(a)]) {
          enveloped[static_cast<std::size_t>(a)] = 0;
        }
      }
    }
  }
  DMeshCase out;
  out.max_level = max_level;
  out.finest_edge = bmt_mean_edge_length(grid.coarse_cell, max_level);
  std::vector<int32_t> remap(n, -1);
  const auto& levels = full.int_cell_data.at(0).second;
  std::vector<int32_t> kept_levels;
  for (std::size_t t = 0; t < full.tets.size(); ++t) {
    const Tet& tet = full.tets[t];
    int env = 0;
    for (int32_t v : tet) env += enveloped[static_cast<std::size_t>(v)];
    if (env == 0) continue;
    Tet mapped;
    for (int k = 0; k < 4; ++k) {
      const auto v = static_cast<std::size_t>(tet[static_cast<std::size_t>(k)]);
      if (remap[v] < 0) {
        remap[v] = static_cast<int32_t>(out.mesh.vertices.size());
        out.mesh.vertices.push_back(full.vertices[v]);
        out.marked.push_back(enveloped[v] ? 0 : 1);
      }
      mapped[static_cast<std::size_t>(k)] = remap[v];
    }
    out.mesh.tets.push_back(mapped);
    out.mesh.tet_region.push_back(1);
    kept_levels.push_back(levels[t]);
  }
  out.mesh.int_cell_data.emplace_back("level", std::move(kept_levels));
  return out;
}

// Min and max dihedral angle (degrees) over all tets.
struct Dihedral {
  double min = 180.0, max = 0.0;
};
inline Dihedral dihedral_range(const std::vector<Vec3>& x, const std::vector<Tet>& tets) {
  Dihedral d;
  for (const Tet& t : tets) {
    const Vec3 &p0 = at(x, t[0]), &p1 = at(x, t[1]), &p2 = at(x, t[2]), &p3 = at(x, t[3]);
    const Vec3 e1 = p1 - p0, e2 = p2 - p0, e3 = p3 - p0;
    std::array<Vec3, 4> nrm{Vec3{}, cross(e2, e3), cross(e3, e1), cross(e1, e2)};
    nrm[0] = -(nrm[1] + nrm[2] + nrm[3]);  // inward face normals, face k opposite vertex k
    for (auto& v : nrm) v = normalized(v);
    for (int k = 0; k < 4; ++k) {
      for (int l = k + 1; l < 4; ++l) {
        const double c =
            std::clamp(-dot(nrm[static_cast<std::size_t>(k)], nrm[static_cast<std::size_t>(l)]), -1.0, 1.0);
        const double deg = std::acos(c) * 180.0 / M_PI;
        d.min = std::min(d.min, deg);
        d.max = std::max(d.max, deg);
      }
    }
  }
  return d;
}

inline double min_signed_volume6(const std::vector<Vec3>& x, const std::vector<Tet>& tets) {
  double m = 1e300;
  for (const Tet& t : tets)
    m = std::min(m, signed_volume6(at(x, t[0]), at(x, t[1]), at(x, t[2]), at(x, t[3])));
  return m;
}

}  // namespace tetpress::compress_test
