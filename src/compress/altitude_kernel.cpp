// The vectorized altitude-spring kernel of the compression step loop: two tets at a time in
// vector registers, bitwise equal to the scalar kernels of springs.hpp.
#include "compress/altitude_kernel.hpp"

#include <algorithm>
#include <cmath>

#include "core/lanes.hpp"

namespace tetpress::compress_detail {
namespace {

// tet_geometry of two tets, one per lane: the same operations in the same order.
struct LaneTet {
  Lanes nx[4], ny[4], nz[4], vol6;
};

inline LaneTet lane_tet_geometry(const Tet& ta, const Tet& tb, const std::vector<Vec3>& x) {
  Lanes px[4], py[4], pz[4];
  for (std::size_t c = 0; c < 4; ++c) {
    const Vec3& pa = x[static_cast<std::size_t>(ta[c])];
    const Vec3& pb = x[static_cast<std::size_t>(tb[c])];
    px[c] = Lanes{pa.x, pb.x};
    py[c] = Lanes{pa.y, pb.y};
    pz[c] = Lanes{pa.z, pb.z};
  }
  const Lanes e1x = px[1] - px[0], e1y = py[1] - py[0], e1z = pz[1] - pz[0];
  const Lanes e2x = px[2] - px[0], e2y = py[2] - py[0], e2z = pz[2] - pz[0];
  const Lanes e3x = px[3] - px[0], e3y = py[3] - py[0], e3z = pz[3] - pz[0];
  LaneTet g;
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

}  // namespace

// See altitude_kernel.hpp. The min over k of vol6 / d_k is taken as vol6 / max d_k (vol6 > 0) or
// vol6 / min d_k (vol6 <= 0), exact since a correctly rounded division is monotone in its
// denominator.
double altitude_range(std::size_t t0, std::size_t t1, const std::vector<Tet>& tets, const std::vector<Vec3>& x,
                      const std::vector<std::array<double, 4>>& h0, double ks, std::size_t first, Vec3* corner_f,
                      double* tet_minh) {
  double rmin = 1.0e300;
  for (std::size_t b = t0; b < t1; b += kLanes) {
    const std::size_t lanes = std::min(kLanes, t1 - b);
    const std::size_t ta = b, tb = b + (lanes > 1 ? 1 : 0);  // a lone last tet is repeated
    const LaneTet g = lane_tet_geometry(tets[ta], tets[tb], x);
    const Lanes(&nx)[4] = g.nx;
    const Lanes(&ny)[4] = g.ny;
    const Lanes(&nz)[4] = g.nz;
    const Lanes vol6 = g.vol6;
    Lanes hh[4];
    for (std::size_t c = 0; c < 4; ++c) hh[c] = Lanes{h0[ta][c], h0[tb][c]};
    Lanes q[4], sq[4], gx[4], gy[4], gz[4];
    for (int k = 0; k < 4; ++k) {
      q[k] = nx[k] * nx[k] + ny[k] * ny[k] + nz[k] * nz[k];
      sq[k] = lane_sqrt(q[k]);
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
      for (std::size_t k = 0; k < 4; ++k)
        corner_f[(b + l - first) * 4 + k] = Vec3{gx[k][l], gy[k][l], gz[k][l]};
      tet_minh[b + l - first] = minh[l];
      rmin = std::min(rmin, ratio[l]);
    }
  }
  return rmin;
}

void below_floor_range(std::size_t t0, std::size_t t1, const std::vector<Tet>& tets, const std::vector<Vec3>& x,
                       const std::vector<std::array<double, 4>>& h0, double fraction, std::vector<uint8_t>& bad) {
  for (std::size_t b = t0; b < t1; b += kLanes) {
    const std::size_t lanes = std::min(kLanes, t1 - b);
    const std::size_t ta = b, tb = b + (lanes > 1 ? 1 : 0);  // a lone last tet is repeated
    const LaneTet g = lane_tet_geometry(tets[ta], tets[tb], x);
    const Lanes v2 = g.vol6 * g.vol6;
    auto below = !(g.vol6 > 0.0);  // lanes of all ones where true
    for (std::size_t k = 0; k < 4; ++k) {
      const Lanes floor_h = fraction * Lanes{h0[ta][k], h0[tb][k]};
      const Lanes n2 = g.nx[k] * g.nx[k] + g.ny[k] * g.ny[k] + g.nz[k] * g.nz[k];
      below = below | (v2 < floor_h * floor_h * n2);
    }
    for (std::size_t l = 0; l < lanes; ++l) bad[b + l] = below[l] != 0 ? 1 : 0;
  }
}

}  // namespace tetpress::compress_detail
