// compress_to_boundary: the mass-spring step loop (forces, marked-vertex motion, surface
// arrival, strain-limit halting as a Jacobi fixed point), parallel and deterministic.
#include <algorithm>
#include <cmath>
#include <string>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "compress/springs.hpp"
#include "compress/topology.hpp"
#include "tetpress/compress.hpp"
#include "tetpress/errors.hpp"

namespace tetpress {
namespace {

using namespace compress_detail;

constexpr std::size_t kGrain = 1024;
constexpr double kClamp = 0.95;  // clamp_steps: a long step is shortened to this * the limit

template <class Fn>
void parallel_each(std::size_t count, Fn&& fn) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, kGrain), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) fn(i);
  });
}

template <class Fn>
double parallel_min(std::size_t count, Fn&& fn) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, count, kGrain), 1.0e300,
      [&](const auto& r, double m) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) m = std::min(m, fn(i));
        return m;
      },
      [](double a, double b) { return std::min(a, b); });
}

// The altitude-spring force on one tet corner and the tet's current smallest height, stored
// at the corner's slot of the vertex->tets CSR so that the per-vertex gather reads memory in
// order.
struct CornerForce {
  Vec3 f;
  double minh = 0.0;
};

constexpr std::size_t kLanes = 2;  // the loads below fill exactly two lanes
// kLanes doubles, element-wise arithmetic (GCC/Clang vector extension; IEEE per lane).
typedef double Lanes __attribute__((vector_size(kLanes * sizeof(double))));

// std::max and std::min per lane.
inline Lanes lane_max(Lanes a, Lanes b) {
  return a < b ? b : a;
}
inline Lanes lane_min(Lanes a, Lanes b) {
  return b < a ? b : a;
}

// Altitude springs (4 per tet, reaction on the face), smallest current height and the min
// height ratio of tets [t0, t1), kLanes tets at a time in vector registers. The arithmetic is that of
// tet_geometry + altitude_forces and of the height loops, operation by operation in the same order, so the
// results are bitwise the same; the min over k of vol6 / d_k is taken as vol6 / max d_k (vol6 > 0) or vol6 /
// min d_k (vol6 <= 0), exact since a correctly rounded division is monotone in its denominator.
double altitude_range(std::size_t t0, std::size_t t1, const std::vector<Tet>& tets,
                      const std::vector<Vec3>& x, const std::vector<std::array<double, 4>>& h0, double ks,
                      const std::vector<int32_t>& corner_slot, std::vector<CornerForce>& corner) {
  double rmin = 1.0e300;
  for (std::size_t b = t0; b < t1; b += kLanes) {
    const std::size_t lanes = std::min(kLanes, t1 - b);
    const std::size_t ta = b, tb = b + (lanes > 1 ? 1 : 0);  // a lone last tet is repeated
    Lanes px[4], py[4], pz[4], hh[4];
    for (std::size_t c = 0; c < 4; ++c) {
      const Vec3& pa = x[static_cast<std::size_t>(tets[ta][c])];
      const Vec3& pb = x[static_cast<std::size_t>(tets[tb][c])];
      px[c] = Lanes{pa.x, pb.x};
      py[c] = Lanes{pa.y, pb.y};
      pz[c] = Lanes{pa.z, pb.z};
      hh[c] = Lanes{h0[ta][c], h0[tb][c]};
    }
    const Lanes e1x = px[1] - px[0], e1y = py[1] - py[0], e1z = pz[1] - pz[0];
    const Lanes e2x = px[2] - px[0], e2y = py[2] - py[0], e2z = pz[2] - pz[0];
    const Lanes e3x = px[3] - px[0], e3y = py[3] - py[0], e3z = pz[3] - pz[0];
    Lanes nx[4], ny[4], nz[4];
    nx[1] = e2y * e3z - e2z * e3y;
    ny[1] = e2z * e3x - e2x * e3z;
    nz[1] = e2x * e3y - e2y * e3x;
    nx[2] = e3y * e1z - e3z * e1y;
    ny[2] = e3z * e1x - e3x * e1z;
    nz[2] = e3x * e1y - e3y * e1x;
    nx[3] = e1y * e2z - e1z * e2y;
    ny[3] = e1z * e2x - e1x * e2z;
    nz[3] = e1x * e2y - e1y * e2x;
    nx[0] = -((nx[1] + nx[2]) + nx[3]);
    ny[0] = -((ny[1] + ny[2]) + ny[3]);
    nz[0] = -((nz[1] + nz[2]) + nz[3]);
    const Lanes vol6 = nx[1] * e1x + ny[1] * e1y + nz[1] * e1z;
    Lanes q[4], sq[4], gx[4], gy[4], gz[4];
    for (int k = 0; k < 4; ++k) {
      q[k] = nx[k] * nx[k] + ny[k] * ny[k] + nz[k] * nz[k];
      for (std::size_t l = 0; l < kLanes; ++l) sq[k][l] = std::sqrt(q[k][l]);
      gx[k] = Lanes{};
      gy[k] = gx[k];
      gz[k] = gx[k];
    }
    for (int k = 0; k < 4; ++k) {
      const Lanes h = vol6 / sq[k];
      const Lanes magnitude = ks * (hh[k] * hh[k] / h - h);
      const Lanes c = magnitude / sq[k];
      const Lanes fkx = c * nx[k], fky = c * ny[k], fkz = c * nz[k];
      for (int j = 0; j < 4; ++j) {
        if (j == k) {
          gx[j] = gx[j] + fkx;
          gy[j] = gy[j] + fky;
          gz[j] = gz[j] + fkz;
        } else {
          const Lanes w = (nx[j] * nx[k] + ny[j] * ny[k] + nz[j] * nz[k]) / q[k];
          gx[j] = gx[j] + w * fkx;
          gy[j] = gy[j] + w * fky;
          gz[j] = gz[j] + w * fkz;
        }
      }
    }
    Lanes smax = sq[0], dmax = sq[0] * hh[0], dmin = dmax;
    for (int k = 1; k < 4; ++k) {
      const Lanes d = sq[k] * hh[k];
      smax = lane_max(smax, sq[k]);
      dmax = lane_max(dmax, d);
      dmin = lane_min(dmin, d);
    }
    const Lanes minh = vol6 / smax;
    const Lanes ratio = vol6 / (vol6 > 0.0 ? dmax : dmin);
    for (std::size_t l = 0; l < lanes; ++l) {
      for (std::size_t k = 0; k < 4; ++k) {
        CornerForce& c = corner[static_cast<std::size_t>(corner_slot[(b + l) * 4 + k])];
        c.f = Vec3{gx[k][l], gy[k][l], gz[k][l]};
        c.minh = minh[l];
      }
      rmin = std::min(rmin, ratio[l]);
    }
  }
  return rmin;
}

// Edge spring forces of edges [e0, e1), two at a time: edge_force's arithmetic per lane, in
// the same order (bitwise the same), stored at both endpoints' vertex->edges slots.
void edge_range(std::size_t e0, std::size_t e1, const std::vector<std::array<int32_t, 2>>& edges,
                const std::vector<Vec3>& x, const std::vector<Vec3>& v, const std::vector<double>& rest,
                double ks, double kd, const std::vector<int32_t>& edge_slot, std::vector<Vec3>& edge_f) {
  for (std::size_t b = e0; b < e1; b += kLanes) {
    const std::size_t lanes = std::min(kLanes, e1 - b);
    const std::size_t ea = b, eb = b + (lanes > 1 ? 1 : 0);
    const auto ia = static_cast<std::size_t>(edges[ea][0]), ja = static_cast<std::size_t>(edges[ea][1]);
    const auto ib = static_cast<std::size_t>(edges[eb][0]), jb = static_cast<std::size_t>(edges[eb][1]);
    const Lanes dx = Lanes{x[ia].x, x[ib].x} - Lanes{x[ja].x, x[jb].x};
    const Lanes dy = Lanes{x[ia].y, x[ib].y} - Lanes{x[ja].y, x[jb].y};
    const Lanes dz = Lanes{x[ia].z, x[ib].z} - Lanes{x[ja].z, x[jb].z};
    const Lanes len2 = dx * dx + dy * dy + dz * dz;
    const Lanes len = Lanes{std::sqrt(len2[0]), std::sqrt(len2[1])};
    const Lanes ux = dx / len, uy = dy / len, uz = dz / len;
    const Lanes wx = Lanes{v[ia].x, v[ib].x} - Lanes{v[ja].x, v[jb].x};
    const Lanes wy = Lanes{v[ia].y, v[ib].y} - Lanes{v[ja].y, v[jb].y};
    const Lanes wz = Lanes{v[ia].z, v[ib].z} - Lanes{v[ja].z, v[jb].z};
    const Lanes tension = ks * (len - Lanes{rest[ea], rest[eb]}) + kd * (wx * ux + wy * uy + wz * uz);
    const Lanes zero{};
    const Lanes fx = len > 0.0 ? -tension * ux : zero;
    const Lanes fy = len > 0.0 ? -tension * uy : zero;
    const Lanes fz = len > 0.0 ? -tension * uz : zero;
    for (std::size_t l = 0; l < lanes; ++l) {
      const Vec3 f{fx[l], fy[l], fz[l]};
      edge_f[static_cast<std::size_t>(edge_slot[2 * (b + l)])] = f;
      edge_f[static_cast<std::size_t>(edge_slot[2 * (b + l) + 1])] = -f;
    }
  }
}

void check_params(const CompressParams& p) {
  auto fail = [](const char* what) { throw InvalidInput(std::string("compress: bad parameter: ") + what); };
  if (!(p.ks > 0.0)) fail("ks must be > 0");
  if (!(p.kd >= 0.0)) fail("kd must be >= 0");
  if (!(p.dt > 0.0)) fail("dt must be > 0");
  if (!(p.speed > 0.0)) fail("speed must be > 0");
  if (!(p.min_height_fraction > 0.0 && p.min_height_fraction < 1.0)) {
    fail("min_height_fraction must be in (0, 1)");
  }
  if (!(p.max_step_fraction > 0.0)) fail("max_step_fraction must be > 0");
  if (p.max_steps < 0) fail("max_steps must be >= 0");
  if (p.halt_patience < 1) fail("halt_patience must be >= 1");
  if (!(p.arrival_tolerance >= 0.0)) fail("arrival_tolerance must be >= 0");
  if (p.altitude_springs_per_tet != 3 && p.altitude_springs_per_tet != 4) {
    fail("altitude_springs_per_tet must be 3 or 4");
  }
}

const std::vector<int32_t>* find_levels(const TetMesh& mesh) {
  for (const auto& [name, data] : mesh.int_cell_data) {
    if (name == "level") return &data;
  }
  return nullptr;
}

// Per marked vertex (compact index).
struct MarkedState {
  std::vector<int32_t> vertex;      // the mesh vertex
  std::vector<int8_t> side;         // +1 outside the model, -1 inside (at the current position)
  std::vector<double> abs_dist;     // |signed distance| at the last query
  std::vector<Vec3> closest;        // closest point at the last query
  std::vector<double> travel;       // path length since the last query
  std::vector<int32_t> halt_count;  // consecutive halted steps
  std::vector<Vec3> dir;            // unit direction of this step
  std::vector<uint8_t> no_normal;   // no boundary face / null normal: head for `closest`
  std::vector<uint8_t> point_target;  // the last query said: head for `closest`
  // This step's query at the trial position.
  std::vector<uint8_t> queried;
  std::vector<double> pending_dist;
  std::vector<Vec3> pending_closest;
};

}  // namespace

CompressResult compress_to_boundary(const TetMesh& mesh, const std::vector<uint8_t>& marked, int max_level,
                                    const BoundaryQueryFn& boundary, const CompressParams& params,
                                    const std::function<void(int, int, int)>& progress) {
  check_params(params);
  const std::size_t n = mesh.vertices.size();
  const std::size_t nt = mesh.tets.size();
  if (marked.size() != n) {
    throw InvalidInput(fmt::format("compress: marked has {} entries for {} vertices", marked.size(), n));
  }
  if (max_level < 0) throw InvalidInput("compress: max_level must be >= 0");
  if (!boundary) throw InvalidInput("compress: no boundary query");
  const std::vector<int32_t>* levels = find_levels(mesh);
  if (levels && levels->size() != nt) {
    throw InvalidInput(fmt::format("compress: \"level\" has {} entries for {} tets", levels->size(), nt));
  }
  for (std::size_t t = 0; t < nt; ++t) {
    const Tet& tet = mesh.tets[t];
    int marked_corners = 0;
    for (int32_t v : tet) {
      if (v < 0 || static_cast<std::size_t>(v) >= n) {
        throw InvalidInput(
            fmt::format("compress: tet {}: vertex index {} out of range ({} vertices)", t, v, n));
      }
      marked_corners += marked[static_cast<std::size_t>(v)] ? 1 : 0;
    }
    if (marked_corners == 4) throw InvalidInput(fmt::format("compress: tet {} has 4 marked vertices", t));
    const auto& x = mesh.vertices;
    if (!(signed_volume6(x[static_cast<std::size_t>(tet[0])], x[static_cast<std::size_t>(tet[1])],
                         x[static_cast<std::size_t>(tet[2])], x[static_cast<std::size_t>(tet[3])]) > 0.0)) {
      throw InvalidInput(fmt::format("compress: tet {} is not positively oriented", t));
    }
    if (levels) {
      const int32_t level = (*levels)[t];
      if (level < 0 || level > max_level) {
        throw InvalidInput(fmt::format("compress: tet {} has level {} outside [0, {}]", t, level, max_level));
      }
    }
  }

  if (!mesh.tet_region.empty()) {
    if (mesh.tet_region.size() != nt)
      throw InvalidInput(fmt::format("compress: tet_region has {} entries for {} tets", mesh.tet_region.size(), nt));
    for (std::size_t t = 0; t < nt; ++t)
      if (mesh.tet_region[t] < 1)
        throw InvalidInput(fmt::format("compress: tet {} has label {} (labels start at 1)", t, mesh.tet_region[t]));
  }
  const MeshTopology topo = build_topology(n, mesh.tets, mesh.tet_region);
  const auto& tets = mesh.tets;
  const auto& vt_csr = topo.vertex_tets;
  const auto& ve_csr = topo.vertex_edges;
  const auto& vb_csr = topo.vertex_boundary_faces;
  const std::size_t ne = topo.edges.size();

  // Rest state: edge lengths, tet heights (all four; the springs' copy may drop one).
  std::vector<Vec3> x = mesh.vertices;
  std::vector<double> rest(ne);
  parallel_each(ne, [&](std::size_t e) {
    rest[e] =
        norm(x[static_cast<std::size_t>(topo.edges[e][0])] - x[static_cast<std::size_t>(topo.edges[e][1])]);
  });
  std::vector<std::array<double, 4>> h0_all(nt), h0_spring(nt);
  auto corner = [&](const std::vector<Vec3>& pos, std::size_t t, int k) -> const Vec3& {
    return pos[static_cast<std::size_t>(tets[t][static_cast<std::size_t>(k)])];
  };
  parallel_each(nt, [&](std::size_t t) {
    const auto g = tet_geometry(corner(x, t, 0), corner(x, t, 1), corner(x, t, 2), corner(x, t, 3));
    int longest = 0;
    for (int k = 0; k < 4; ++k) {
      h0_all[t][static_cast<std::size_t>(k)] = g.vol6 / norm(g.n[static_cast<std::size_t>(k)]);
      if (h0_all[t][static_cast<std::size_t>(k)] > h0_all[t][static_cast<std::size_t>(longest)]) longest = k;
    }
    h0_spring[t] = h0_all[t];
    if (params.altitude_springs_per_tet == 3) h0_spring[t][static_cast<std::size_t>(longest)] = 0.0;
  });

  // Masses and local edge lengths.
  std::vector<double> inv_mass(n, 0.0), ell(n, 0.0);
  std::vector<uint8_t> fixed(n, 0);
  parallel_each(n, [&](std::size_t i) {
    const int64_t deg = vt_csr.end(i) - vt_csr.begin(i);
    if (deg == 0) {
      fixed[i] = 1;
      return;
    }
    double mass = 0.0;
    for (int64_t s = vt_csr.begin(i); s < vt_csr.end(i); ++s) {
      const auto t = static_cast<std::size_t>(vt_csr.item[static_cast<std::size_t>(s)] / 4);
      mass +=
          levels ? (static_cast<double>((*levels)[t]) + 1.0) / (static_cast<double>(max_level) + 1.0) : 1.0;
    }
    inv_mass[i] = static_cast<double>(deg) / mass;
    double len = 0.0;
    for (int64_t s = ve_csr.begin(i); s < ve_csr.end(i); ++s) {
      len += rest[static_cast<std::size_t>(ve_csr.item[static_cast<std::size_t>(s)] / 2)];
    }
    ell[i] = len / static_cast<double>(ve_csr.end(i) - ve_csr.begin(i));
  });

  // Marked vertices.
  MarkedState ms;
  std::vector<int32_t> slot(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (!marked[i]) continue;
    if (fixed[i]) throw InvalidInput(fmt::format("compress: marked vertex {} is in no tet", i));
    slot[i] = static_cast<int32_t>(ms.vertex.size());
    ms.vertex.push_back(static_cast<int32_t>(i));
  }
  const std::size_t nm = ms.vertex.size();
  ms.side.assign(nm, 1);
  ms.abs_dist.assign(nm, 0.0);
  ms.closest.assign(nm, Vec3{});
  ms.travel.assign(nm, 0.0);
  ms.halt_count.assign(nm, 0);
  ms.dir.assign(nm, Vec3{});
  ms.no_normal.assign(nm, 0);
  ms.point_target.assign(nm, 0);
  ms.queried.assign(nm, 0);
  ms.pending_dist.assign(nm, 0.0);
  ms.pending_closest.assign(nm, Vec3{});
  parallel_each(nm, [&](std::size_t m) {
    const auto i = static_cast<std::size_t>(ms.vertex[m]);
    const BoundaryTarget b = boundary(static_cast<int32_t>(i), x[i]);
    ms.side[m] = b.signed_distance > 0.0 ? 1 : -1;
    ms.abs_dist[m] = std::abs(b.signed_distance);
    ms.closest[m] = b.closest;
    ms.point_target[m] = b.point_target ? 1 : 0;
  });

  const double ks = params.ks, kd = params.kd, dt = params.dt;
  const double hfrac = params.min_height_fraction, sfrac = params.max_step_fraction;
  const bool semi = params.integrator == CompressIntegrator::semi_implicit_euler;

  const bool fast_altitude = params.altitude_springs_per_tet == 4 && params.reaction_to_face;
  std::vector<Vec3> v(n, Vec3{}), xt(n), vtr(n);
  // Per-step spring results at their CSR slots (gathered in order): edge forces at the
  // vertex->edges slots (negated for the second endpoint: x + (-f) == x - f exactly), altitude
  // forces and smallest heights at the vertex->tets slots.
  std::vector<int32_t> corner_slot(nt * 4), edge_slot(ne * 2);
  for (std::size_t s = 0; s < vt_csr.item.size(); ++s) {
    corner_slot[static_cast<std::size_t>(vt_csr.item[s])] = static_cast<int32_t>(s);
  }
  for (std::size_t s = 0; s < ve_csr.item.size(); ++s) {
    edge_slot[static_cast<std::size_t>(ve_csr.item[s])] = static_cast<int32_t>(s);
  }
  std::vector<Vec3> edge_f(ve_csr.item.size());
  std::vector<CornerForce> corner_f(vt_csr.item.size());
  std::vector<double> step_limit2(n, 0.0);
  std::vector<uint8_t> moving(n, 0), halted(n, 0), arriving(n, 0), bad(nt, 0), newly(n, 0);
  std::vector<int64_t> tet_stamp(nt, -1);
  int64_t stamp = 0;  // one per fixed-point round, never reused
  std::vector<uint8_t> arrived(n, 0);

  auto tet_is_bad = [&](std::size_t t) {
    const auto g = tet_geometry(corner(xt, t, 0), corner(xt, t, 1), corner(xt, t, 2), corner(xt, t, 3));
    if (!(g.vol6 > 0.0)) return true;
    for (int k = 0; k < 4; ++k) {
      const double floor_h = hfrac * h0_all[t][static_cast<std::size_t>(k)];
      if (g.vol6 * g.vol6 < floor_h * floor_h * squared_norm(g.n[static_cast<std::size_t>(k)])) return true;
    }
    return false;
  };
  auto height_ratio = [&](const std::vector<Vec3>& pos, std::size_t t) {
    const auto g = tet_geometry(corner(pos, t, 0), corner(pos, t, 1), corner(pos, t, 2), corner(pos, t, 3));
    double r = 1.0e300;
    for (int k = 0; k < 4; ++k) {
      r = std::min(
          r, g.vol6 / (norm(g.n[static_cast<std::size_t>(k)]) * h0_all[t][static_cast<std::size_t>(k)]));
    }
    return r;
  };

  CompressResult result;
  result.marked_count = static_cast<int>(nm);
  int arrived_count = 0;
  double min_ratio = 1.0;
  int step = 0;
  auto all_done = [&] {
    for (std::size_t m = 0; m < nm; ++m) {
      if (!arrived[static_cast<std::size_t>(ms.vertex[m])] && ms.halt_count[m] < params.halt_patience)
        return false;
    }
    return true;
  };

  while (step < params.max_steps && !all_done()) {
    // 1. Edge spring forces, at both endpoints' slots.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ne, kGrain), [&](const auto& r) {
      edge_range(r.begin(), r.end(), topo.edges, x, v, rest, ks, kd, edge_slot, edge_f);
    });
    // 2. Altitude spring forces and current smallest heights.
    // The ratio height / initial height of this state is reduced on the way (min is exact in
    // any order, so this stays deterministic). Default springs: the vectorized kernel.
    const double ratio =
        fast_altitude
            ? tbb::parallel_reduce(
                  tbb::blocked_range<std::size_t>(0, nt, kGrain), 1.0e300,
                  [&](const auto& r, double m) {
                    return std::min(
                        m, altitude_range(r.begin(), r.end(), tets, x, h0_all, ks, corner_slot, corner_f));
                  },
                  [](double a, double b) { return std::min(a, b); })
            : parallel_min(nt, [&](std::size_t t) {
                const auto g =
                    tet_geometry(corner(x, t, 0), corner(x, t, 1), corner(x, t, 2), corner(x, t, 3));
                const auto f = altitude_forces(g, h0_spring[t], ks, params.reaction_to_face);
                double nmax = 0.0, r = 1.0e300;
                for (int k = 0; k < 4; ++k) {
                  const double n2 = squared_norm(g.n[static_cast<std::size_t>(k)]);
                  nmax = std::max(nmax, n2);
                  r = std::min(r, g.vol6 / (std::sqrt(n2) * h0_all[t][static_cast<std::size_t>(k)]));
                }
                const double minh = g.vol6 / std::sqrt(nmax);
                for (std::size_t k = 0; k < 4; ++k) {
                  corner_f[static_cast<std::size_t>(corner_slot[t * 4 + k])] = {f[k], minh};
                }
                return r;
              });
    min_ratio = std::min(min_ratio, ratio);
    // 3. Directions of the marked vertices.
    parallel_each(nm, [&](std::size_t m) {
      const auto i = static_cast<std::size_t>(ms.vertex[m]);
      if (arrived[i]) return;
      Vec3 sum{};
      bool one_pair = true;  // a vertex on surfaces of several label pairs heads for `closest`
      for (int64_t s = vb_csr.begin(i); s < vb_csr.end(i); ++s) {
        const auto face = static_cast<std::size_t>(vb_csr.item[static_cast<std::size_t>(s)]);
        const auto& f = topo.boundary_faces[face];
        one_pair = one_pair && topo.boundary_face_labels[face] ==
                                   topo.boundary_face_labels[static_cast<std::size_t>(
                                       vb_csr.item[static_cast<std::size_t>(vb_csr.begin(i))])];
        sum += triangle_area_vector(x[static_cast<std::size_t>(f[0])], x[static_cast<std::size_t>(f[1])],
                                    x[static_cast<std::size_t>(f[2])]);
      }
      const double len = one_pair && !ms.point_target[m] ? norm(sum) : 0.0;
      if (len > 0.0) {
        ms.no_normal[m] = 0;
        ms.dir[m] = (ms.side[m] > 0 ? -1.0 / len : 1.0 / len) * sum;
      } else {
        ms.no_normal[m] = 1;
        ms.dir[m] = normalized(ms.closest[m] - x[i]);
      }
    });
    // 4. Trial positions and velocities.
    parallel_each(n, [&](std::size_t i) {
      halted[i] = 0;
      arriving[i] = 0;
      newly[i] = 0;
      if (fixed[i]) {
        xt[i] = x[i];
        vtr[i] = Vec3{};
        moving[i] = 0;
        return;
      }
      Vec3 force{};
      for (int64_t s = ve_csr.begin(i); s < ve_csr.end(i); ++s) force += edge_f[static_cast<std::size_t>(s)];
      double minh = 1.0e300;
      for (int64_t s = vt_csr.begin(i); s < vt_csr.end(i); ++s) {
        const CornerForce& c = corner_f[static_cast<std::size_t>(s)];
        force += c.f;
        minh = std::min(minh, c.minh);
      }
      const double limit = sfrac * minh;
      step_limit2[i] = limit * limit;
      const int32_t m = slot[i];
      if (m >= 0) {
        const Vec3& d = ms.dir[static_cast<std::size_t>(m)];
        const Vec3 w = v[i] - dot(v[i], d) * d;
        const Vec3 w1 = w + (dt * inv_mass[i]) * (force - dot(force, d) * d);
        const double s = params.speed * ell[i] * dt;
        xt[i] = x[i] + s * d + dt * (semi ? w1 : w);
        vtr[i] = (s / dt) * d + w1;
      } else {
        const Vec3 a = inv_mass[i] * force;
        if (semi) {
          vtr[i] = v[i] + dt * a;
          xt[i] = x[i] + dt * vtr[i];
        } else {
          xt[i] = x[i] + dt * v[i];
          vtr[i] = v[i] + dt * a;
        }
      }
      if (params.clamp_steps) {
        const double len = norm(xt[i] - x[i]);
        if (len > kClamp * limit) {
          const double c = kClamp * limit / len;
          xt[i] = x[i] + c * (xt[i] - x[i]);
          vtr[i] *= c;
        }
      }
      moving[i] = xt[i] == x[i] ? 0 : 1;
    });
    // 5. Surface queries where the 1-Lipschitz bound allows an arrival; placement.
    parallel_each(nm, [&](std::size_t m) {
      const auto i = static_cast<std::size_t>(ms.vertex[m]);
      ms.queried[m] = 0;
      if (arrived[i]) return;
      const double tol = params.arrival_tolerance * ell[i];
      const double travel = ms.travel[m] + norm(xt[i] - x[i]);
      if (!ms.no_normal[m] && ms.abs_dist[m] - travel > tol) return;
      const BoundaryTarget b = boundary(static_cast<int32_t>(i), xt[i]);
      ms.queried[m] = 1;
      ms.pending_dist[m] = b.signed_distance;
      ms.pending_closest[m] = b.closest;
      ms.point_target[m] = b.point_target ? 1 : 0;
      // Heading straight for `closest`, a vertex that would reach it this step arrives.
      const bool reaches = ms.no_normal[m] && norm(ms.closest[m] - x[i]) <= params.speed * ell[i] * dt + tol;
      if (reaches || b.signed_distance * ms.side[m] <= 0.0 || std::abs(b.signed_distance) <= tol) {
        arriving[i] = 1;
        xt[i] = b.closest;
        moving[i] = xt[i] == x[i] ? 0 : 1;
      }
    });
    // 6. Step rule (not for a placement on the surface).
    parallel_each(n, [&](std::size_t i) {
      if (moving[i] && !arriving[i] && squared_norm(xt[i] - x[i]) > step_limit2[i]) {
        halted[i] = 1;
        xt[i] = x[i];
      }
    });
    // 7. Height floor: Jacobi fixed point over the tets.
    std::vector<int32_t> round_halted;
    parallel_each(nt, [&](std::size_t t) { bad[t] = tet_is_bad(t) ? 1 : 0; });
    parallel_each(n, [&](std::size_t i) {
      if (!moving[i] || halted[i]) return;
      for (int64_t s = vt_csr.begin(i); s < vt_csr.end(i); ++s) {
        if (bad[static_cast<std::size_t>(vt_csr.item[static_cast<std::size_t>(s)] >> 2)]) {
          newly[i] = 1;
          return;
        }
      }
    });
    for (std::size_t i = 0; i < n; ++i) {
      if (newly[i]) round_halted.push_back(static_cast<int32_t>(i));
    }
    std::vector<int32_t> candidates, next;
    while (!round_halted.empty()) {
      for (int32_t i : round_halted) {
        const auto u = static_cast<std::size_t>(i);
        halted[u] = 2;  // by the height floor
        xt[u] = x[u];
      }
      candidates.clear();
      for (int32_t i : round_halted) {
        const auto u = static_cast<std::size_t>(i);
        for (int64_t s = vt_csr.begin(u); s < vt_csr.end(u); ++s) {
          const auto t = static_cast<std::size_t>(vt_csr.item[static_cast<std::size_t>(s)] >> 2);
          if (tet_stamp[t] != stamp) {
            tet_stamp[t] = stamp;
            candidates.push_back(static_cast<int32_t>(t));
          }
        }
      }
      ++stamp;
      next.clear();
      for (int32_t t : candidates) {
        const auto u = static_cast<std::size_t>(t);
        if (!tet_is_bad(u)) continue;
        for (int32_t c : tets[u]) {
          const auto cu = static_cast<std::size_t>(c);
          if (moving[cu] && !halted[cu]) next.push_back(c);
        }
      }
      std::sort(next.begin(), next.end());
      next.erase(std::unique(next.begin(), next.end()), next.end());
      round_halted.swap(next);
    }
    // 8. Commit.
    parallel_each(n, [&](std::size_t i) {
      if (fixed[i]) return;
      if (halted[i]) {
        v[i] = Vec3{};
      } else {
        v[i] = vtr[i];
      }
      const int32_t m = slot[i];
      if (m < 0) {
        if (!halted[i]) x[i] = xt[i];
        return;
      }
      const auto mu = static_cast<std::size_t>(m);
      if (halted[i]) {
        ++ms.halt_count[mu];
        return;
      }
      ms.halt_count[mu] = 0;
      if (ms.queried[mu]) {
        ms.abs_dist[mu] = std::abs(ms.pending_dist[mu]);
        ms.closest[mu] = ms.pending_closest[mu];
        ms.travel[mu] = 0.0;
      } else {
        ms.travel[mu] += norm(xt[i] - x[i]);
      }
      x[i] = xt[i];
      if (arriving[i]) {
        fixed[i] = 1;
        arrived[i] = 1;
        v[i] = Vec3{};
      }
    });
    CompressStepStats stats;
    for (std::size_t i = 0; i < n; ++i) stats.halted += halted[i] ? 1 : 0;
    for (std::size_t m = 0; m < nm; ++m) {
      const auto i = static_cast<std::size_t>(ms.vertex[m]);
      stats.marked_halted_by_step += halted[i] == 1 ? 1 : 0;
      stats.marked_halted_by_floor += halted[i] == 2 ? 1 : 0;
      stats.failed_placements += halted[i] && arriving[i] ? 1 : 0;
    }
    arrived_count = 0;
    for (std::size_t m = 0; m < nm; ++m) arrived_count += arrived[static_cast<std::size_t>(ms.vertex[m])];
    ++step;
    if (params.record_history) {
      const double after = parallel_min(nt, [&](std::size_t t) { return height_ratio(x, t); });
      stats.arrived = arrived_count;
      stats.min_height_ratio = after;
      result.history.push_back(stats);
    }
    if (progress) progress(step, arrived_count, static_cast<int>(nm));
  }

  // Summary.
  if (nt)
    min_ratio = std::min(min_ratio, parallel_min(nt, [&](std::size_t t) { return height_ratio(x, t); }));
  result.steps = step;
  result.arrived_count = arrived_count;
  result.min_height_ratio = min_ratio;
  result.halted_at_end.assign(n, 0);
  std::vector<double> left(nm, 0.0);
  parallel_each(nm, [&](std::size_t m) {
    const auto i = static_cast<std::size_t>(ms.vertex[m]);
    if (!arrived[i]) left[m] = std::abs(boundary(static_cast<int32_t>(i), x[i]).signed_distance);
  });
  double sum_left = 0.0;
  for (std::size_t m = 0; m < nm; ++m) {
    const auto i = static_cast<std::size_t>(ms.vertex[m]);
    if (arrived[i]) continue;
    result.max_distance_left = std::max(result.max_distance_left, left[m]);
    sum_left += left[m];
    if (step > 0 && halted[i]) result.halted_at_end[i] = 1;
    if (ms.halt_count[m] >= params.halt_patience) {
      ++result.stuck_count;
    } else {
      ++result.moving_count;
    }
  }
  const int not_arrived = result.stuck_count + result.moving_count;
  result.mean_distance_left = not_arrived ? sum_left / not_arrived : 0.0;
  result.positions = std::move(x);
  result.arrived = std::move(arrived);
  return result;
}

}  // namespace tetpress
