// The bodies of the compression's vectorized kernels (altitude springs, height floor, edge
// springs) for a vector width W (V: W doubles, a GCC vector type; Ops: its square root).
#pragma once

// Only built-in types here: a kernel file may be compiled for another instruction set, and
// nothing it instantiates may be shared with the rest of the program (the functions below have
// internal linkage). Positions are 3 doubles per vertex, tets 4 vertex indices, h0 4 heights
// per tet, forces 12 doubles per tet (corner by corner).
#include <cstddef>
#include <cstdint>

namespace tetpress::compress_detail {

#if defined(TETPRESS_AVX2_KERNELS)
// The four-lane kernels (kernels_avx2.cpp); call them only where the processor has AVX2.
double altitude_range_avx2(std::size_t t0, std::size_t t1, const int32_t* tets, const double* x,
                           const double* h0, double ks, std::size_t first, double* corner_f,
                           double* tet_minh);
void below_floor_avx2(std::size_t t0, std::size_t t1, const int32_t* tets, const double* x, const double* h0,
                      double fraction, uint8_t* bad);
void edge_springs_avx2(std::size_t i0, std::size_t i1, const int64_t* start, const int32_t* items,
                       const int32_t* edges, const double* x, const double* v, const double* rest, double ks,
                       double kd, const uint8_t* fixed, double* force);
#endif

template <class V>
struct LaneTet {
  V nx[4], ny[4], nz[4], vol6;
};

// The tets of the W lanes: lane l takes tet first + l, or the last one past `count` (repeated).
template <class V, std::size_t W>
static inline void lane_tets(std::size_t first, std::size_t count, std::size_t (&tet)[W]) {
  for (std::size_t l = 0; l < W; ++l) tet[l] = first + (l < count ? l : count - 1);
}

// A vector of W values.
template <class V, std::size_t W>
static inline V make_lanes(const double (&v)[W]) {
  static_assert(W == 2 || W == 4);
  if constexpr (W == 2) {
    return V{v[0], v[1]};
  } else {
    return V{v[0], v[1], v[2], v[3]};
  }
}

// tet_geometry per lane: the same operations in the same order.
template <class V, std::size_t W>
static inline LaneTet<V> lane_tet_geometry(const std::size_t (&tet)[W], const int32_t* tets,
                                           const double* x) {
  V px[4], py[4], pz[4];
  for (std::size_t c = 0; c < 4; ++c) {
    double cx[W], cy[W], cz[W];
    for (std::size_t l = 0; l < W; ++l) {
      const double* p = x + 3 * static_cast<std::size_t>(tets[4 * tet[l] + c]);
      cx[l] = p[0];
      cy[l] = p[1];
      cz[l] = p[2];
    }
    px[c] = make_lanes<V, W>(cx);
    py[c] = make_lanes<V, W>(cy);
    pz[c] = make_lanes<V, W>(cz);
  }
  const V e1x = px[1] - px[0], e1y = py[1] - py[0], e1z = pz[1] - pz[0];
  const V e2x = px[2] - px[0], e2y = py[2] - py[0], e2z = pz[2] - pz[0];
  const V e3x = px[3] - px[0], e3y = py[3] - py[0], e3z = pz[3] - pz[0];
  LaneTet<V> g;
  g.nx[1] = e2y * e3z - e2z * e3y;
  g.ny[1] = e2z * e3x - e2x * e3z;
  g.nz[1] = e2x * e3y - e2y * e3x;
  g.nx[2] = e3y * e1z - e3z * e1y;
  g.ny[2] = e3z * e1x - e3x * e1z;
  g.nz[2] = e3x * e1y - e3y * e1x;
  g.nx[3] = e1y * e2z - e1z * e2y;
  g.ny[3] = e1z * e2x - e1x * e2z;
  g.nz[3] = e1x * e2y - e1y * e2x;
  g.nx[0] = -((g.nx[1] + g.nx[2]) + g.nx[3]);
  g.ny[0] = -((g.ny[1] + g.ny[2]) + g.ny[3]);
  g.nz[0] = -((g.nz[1] + g.nz[2]) + g.nz[3]);
  g.vol6 = g.nx[1] * e1x + g.ny[1] * e1y + g.nz[1] * e1z;
  return g;
}

// std::max and std::min per lane.
template <class V>
static inline V lanes_max(V a, V b) {
  return a < b ? b : a;
}
template <class V>
static inline V lanes_min(V a, V b) {
  return b < a ? b : a;
}

// altitude_range (altitude_kernel.hpp) W tets at a time. The min over k of vol6 / d_k is taken
// as vol6 / max d_k (vol6 > 0) or vol6 / min d_k (vol6 <= 0), exact since a correctly rounded
// division is monotone in its denominator.
template <class V, std::size_t W, class Ops>
static double altitude_range_body(std::size_t t0, std::size_t t1, const int32_t* tets, const double* x,
                                  const double* h0, double ks, std::size_t first, double* corner_f,
                                  double* tet_minh) {
  double rmin = 1.0e300;
  for (std::size_t b = t0; b < t1; b += W) {
    const std::size_t lanes = t1 - b < W ? t1 - b : W;
    std::size_t tet[W];
    lane_tets<V, W>(b, lanes, tet);
    const LaneTet<V> g = lane_tet_geometry<V, W>(tet, tets, x);
    const V(&nx)[4] = g.nx;
    const V(&ny)[4] = g.ny;
    const V(&nz)[4] = g.nz;
    const V vol6 = g.vol6;
    V hh[4];
    for (std::size_t c = 0; c < 4; ++c) {
      double v[W];
      for (std::size_t l = 0; l < W; ++l) v[l] = h0[4 * tet[l] + c];
      hh[c] = make_lanes<V, W>(v);
    }
    V q[4], sq[4], gx[4], gy[4], gz[4];
    for (int k = 0; k < 4; ++k) {
      q[k] = nx[k] * nx[k] + ny[k] * ny[k] + nz[k] * nz[k];
      sq[k] = Ops::sqrt(q[k]);
      gx[k] = V{};
      gy[k] = gx[k];
      gz[k] = gx[k];
    }
    for (int k = 0; k < 4; ++k) {
      const V h = vol6 / sq[k];
      const V magnitude = ks * (hh[k] * hh[k] / h - h);
      const V c = magnitude / sq[k];
      const V fkx = c * nx[k], fky = c * ny[k], fkz = c * nz[k];
      for (int j = 0; j < 4; ++j) {
        if (j == k) {
          gx[j] = gx[j] + fkx;
          gy[j] = gy[j] + fky;
          gz[j] = gz[j] + fkz;
        } else {
          const V w = (nx[j] * nx[k] + ny[j] * ny[k] + nz[j] * nz[k]) / q[k];
          gx[j] = gx[j] + w * fkx;
          gy[j] = gy[j] + w * fky;
          gz[j] = gz[j] + w * fkz;
        }
      }
    }
    V smax = sq[0], dmax = sq[0] * hh[0], dmin = dmax;
    for (int k = 1; k < 4; ++k) {
      const V d = sq[k] * hh[k];
      smax = lanes_max(smax, sq[k]);
      dmax = lanes_max(dmax, d);
      dmin = lanes_min(dmin, d);
    }
    const V minh = vol6 / smax;
    const V ratio = vol6 / (vol6 > 0.0 ? dmax : dmin);
    for (std::size_t l = 0; l < lanes; ++l) {
      double* f = corner_f + 12 * (b + l - first);
      for (std::size_t k = 0; k < 4; ++k) {
        f[3 * k] = gx[k][l];
        f[3 * k + 1] = gy[k][l];
        f[3 * k + 2] = gz[k][l];
      }
      tet_minh[b + l - first] = minh[l];
      rmin = ratio[l] < rmin ? ratio[l] : rmin;  // std::min(rmin, ratio[l])
    }
  }
  return rmin;
}

// below_floor_range (altitude_kernel.hpp) W tets at a time.
template <class V, std::size_t W>
static void below_floor_body(std::size_t t0, std::size_t t1, const int32_t* tets, const double* x,
                             const double* h0, double fraction, uint8_t* bad) {
  for (std::size_t b = t0; b < t1; b += W) {
    const std::size_t lanes = t1 - b < W ? t1 - b : W;
    std::size_t tet[W];
    lane_tets<V, W>(b, lanes, tet);
    const LaneTet<V> g = lane_tet_geometry<V, W>(tet, tets, x);
    const V v2 = g.vol6 * g.vol6;
    auto below = !(g.vol6 > 0.0);  // lanes of all ones where true
    for (std::size_t k = 0; k < 4; ++k) {
      double v[W];
      for (std::size_t l = 0; l < W; ++l) v[l] = h0[4 * tet[l] + k];
      const V floor_h = fraction * make_lanes<V, W>(v);
      const V n2 = g.nx[k] * g.nx[k] + g.ny[k] * g.ny[k] + g.nz[k] * g.nz[k];
      below = below | (v2 < floor_h * floor_h * n2);
    }
    for (std::size_t l = 0; l < lanes; ++l) bad[b + l] = below[l] != 0 ? 1 : 0;
  }
}

// edge_force_sum (edge_kernel.hpp) W edges at a time, the last count % W one by one: each
// edge's force has the same bits in a lane as alone (edge_force), and they are added in item
// order, so any width gives the same sum. out: 3 doubles.
template <class V, std::size_t W, class Ops>
static inline void edge_force_sum_body(const int32_t* items, std::size_t count, const int32_t* edges,
                                       const double* x, const double* v, const double* rest, double ks,
                                       double kd, double* out) {
  double fx_sum = 0.0, fy_sum = 0.0, fz_sum = 0.0;
  const auto add = [&](int32_t item, double fx, double fy, double fz) {
    if ((item & 1) != 0) {
      fx = -fx;
      fy = -fy;
      fz = -fz;
    }
    fx_sum = fx_sum + fx;
    fy_sum = fy_sum + fy;
    fz_sum = fz_sum + fz;
  };
  std::size_t s = 0;
  for (; s + W <= count; s += W) {
    double dx[W], dy[W], dz[W], dvx[W], dvy[W], dvz[W], x0[W];
    for (std::size_t l = 0; l < W; ++l) {
      const auto e = static_cast<std::size_t>(items[s + l] >> 1);
      const double* a = x + 3 * static_cast<std::size_t>(edges[2 * e]);
      const double* b = x + 3 * static_cast<std::size_t>(edges[2 * e + 1]);
      const double* va = v + 3 * static_cast<std::size_t>(edges[2 * e]);
      const double* vb = v + 3 * static_cast<std::size_t>(edges[2 * e + 1]);
      dx[l] = a[0] - b[0];
      dy[l] = a[1] - b[1];
      dz[l] = a[2] - b[2];
      dvx[l] = va[0] - vb[0];
      dvy[l] = va[1] - vb[1];
      dvz[l] = va[2] - vb[2];
      x0[l] = rest[e];
    }
    const V lx = make_lanes<V, W>(dx), ly = make_lanes<V, W>(dy), lz = make_lanes<V, W>(dz);
    const V len = Ops::sqrt(lx * lx + ly * ly + lz * lz);
    const V ux = lx / len, uy = ly / len, uz = lz / len;
    const V tension =
        ks * (len - make_lanes<V, W>(x0)) +
        kd * (make_lanes<V, W>(dvx) * ux + make_lanes<V, W>(dvy) * uy + make_lanes<V, W>(dvz) * uz);
    const V minus = -tension;
    const V zero{};
    const V fx = len > 0.0 ? minus * ux : zero;  // edge_force: no force on a null edge
    const V fy = len > 0.0 ? minus * uy : zero;
    const V fz = len > 0.0 ? minus * uz : zero;
    for (std::size_t l = 0; l < W; ++l) add(items[s + l], fx[l], fy[l], fz[l]);
  }
  for (; s < count; ++s) {  // edge_force, operation by operation
    const auto e = static_cast<std::size_t>(items[s] >> 1);
    const double* a = x + 3 * static_cast<std::size_t>(edges[2 * e]);
    const double* b = x + 3 * static_cast<std::size_t>(edges[2 * e + 1]);
    const double* va = v + 3 * static_cast<std::size_t>(edges[2 * e]);
    const double* vb = v + 3 * static_cast<std::size_t>(edges[2 * e + 1]);
    const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    const double len = __builtin_sqrt(dx * dx + dy * dy + dz * dz);
    if (!(len > 0.0)) {
      add(items[s], 0.0, 0.0, 0.0);
      continue;
    }
    const double ux = dx / len, uy = dy / len, uz = dz / len;
    const double tension =
        ks * (len - rest[e]) + kd * ((va[0] - vb[0]) * ux + (va[1] - vb[1]) * uy + (va[2] - vb[2]) * uz);
    add(items[s], -tension * ux, -tension * uy, -tension * uz);
  }
  out[0] = fx_sum;
  out[1] = fy_sum;
  out[2] = fz_sum;
}

// The edge-spring force of every vertex of [i0, i1) that is not fixed (vertex_edges as CSR:
// start, items), into force (3 doubles per vertex).
template <class V, std::size_t W, class Ops>
static void edge_springs_body(std::size_t i0, std::size_t i1, const int64_t* start, const int32_t* items,
                              const int32_t* edges, const double* x, const double* v, const double* rest,
                              double ks, double kd, const uint8_t* fixed, double* force) {
  for (std::size_t i = i0; i < i1; ++i) {
    if (fixed[i] != 0) continue;
    edge_force_sum_body<V, W, Ops>(items + start[i], static_cast<std::size_t>(start[i + 1] - start[i]), edges,
                                   x, v, rest, ks, kd, force + 3 * i);
  }
}

}  // namespace tetpress::compress_detail
