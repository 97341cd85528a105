// Inline kernels of the compression stage: tet gradient geometry (area vectors, heights),
// edge and altitude spring forces. Shared by springs.cpp and the step loop.
#pragma once

#include <array>
#include <cmath>

#include "tetpress/geometry.hpp"

namespace tetpress::compress_detail {

// N[k] = gradient of vol6 with respect to p[k]: the area vector (twice the area) of the face
// opposite k, pointing from that face toward p[k] when the tet is positive; vol6 = 6 V.
struct TetGeometry {
  std::array<Vec3, 4> n;
  double vol6 = 0.0;
};

inline TetGeometry tet_geometry(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3) {
  const Vec3 e1 = p1 - p0, e2 = p2 - p0, e3 = p3 - p0;
  TetGeometry g;
  g.n[1] = cross(e2, e3);
  g.n[2] = cross(e3, e1);
  g.n[3] = cross(e1, e2);
  g.n[0] = -(g.n[1] + g.n[2] + g.n[3]);
  g.vol6 = dot(g.n[1], e1);
  return g;
}

// Force on xi of the edge spring (xi, vi)-(xj, vj), rest length x0.
inline Vec3 edge_force(const Vec3& xi, const Vec3& xj, const Vec3& vi, const Vec3& vj, double x0, double ks,
                       double kd) {
  const Vec3 dx = xi - xj;
  const double len = norm(dx);
  if (!(len > 0.0)) return {};
  const Vec3 u = dx / len;
  const double tension = ks * (len - x0) + kd * dot(vi - vj, u);
  return -tension * u;
}

// Altitude-spring forces on the 4 vertices of a tet with geometry g; h0[k] = 0: no spring at k.
// Spring k: f = ks (h0^2/h - h) n_k/|n_k| on vertex k; with reaction, vertex j != k gets
// -lambda_j f, lambda_j = -n_j.n_k/|n_k|^2 the barycentric weight of the foot of the altitude.
inline std::array<Vec3, 4> altitude_forces(const TetGeometry& g, const std::array<double, 4>& h0, double ks,
                                           bool reaction) {
  std::array<Vec3, 4> f{};
  for (int k = 0; k < 4; ++k) {
    if (h0[k] <= 0.0) continue;
    const double n2 = squared_norm(g.n[k]);
    const double nlen = std::sqrt(n2);
    const double h = g.vol6 / nlen;  // > 0 on a valid tet
    const double magnitude = ks * (h0[k] * h0[k] / h - h);
    const Vec3 fk = (magnitude / nlen) * g.n[k];
    f[k] += fk;
    if (reaction) {
      for (int j = 0; j < 4; ++j) {
        if (j != k) f[j] += (dot(g.n[j], g.n[k]) / n2) * fk;
      }
    }
  }
  return f;
}

}  // namespace tetpress::compress_detail
