// Lattice arithmetic of the BMT: packed keys, Maubach bisection, diamond classes, the tets
// and parents of a diamond derived from its spine midpoint alone (internal to src/bmt).
#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <vector>

#include "tetpress/bmt.hpp"

namespace tetpress::bmt {

constexpr int kKeyBits = 21;
constexpr uint64_t kKeyMask = (uint64_t{1} << kKeyBits) - 1;

inline uint64_t pack(const LatticePoint& p) {
  return static_cast<uint64_t>(p[0]) | (static_cast<uint64_t>(p[1]) << kKeyBits) |
         (static_cast<uint64_t>(p[2]) << (2 * kKeyBits));
}
inline LatticePoint unpack(uint64_t key) {
  return {static_cast<int32_t>(key & kKeyMask), static_cast<int32_t>((key >> kKeyBits) & kKeyMask),
          static_cast<int32_t>(key >> (2 * kKeyBits))};
}
// Slot of a key in the open-addressing table (size a power of two, 0 = empty), or npos.
// Locality: the 64 points of a 4x4x4 lattice block share one run of 64 slots (the two low
// bits of each coordinate, interleaved, pick the slot); a mixing hash scatters the blocks.
inline std::size_t hash_key(uint64_t key, std::size_t mask) {
  constexpr uint64_t kLow = 3 | (uint64_t{3} << kKeyBits) | (uint64_t{3} << (2 * kKeyBits));
  const uint64_t x = key & 3;
  const uint64_t y = (key >> kKeyBits) & 3;
  const uint64_t z = (key >> (2 * kKeyBits)) & 3;
  const uint64_t local = (x & 1) | ((y & 1) << 1) | ((z & 1) << 2) | ((x & 2) << 2) |
                         ((y & 2) << 3) | ((z & 2) << 4);
  uint64_t block = key & ~kLow;
  block ^= block >> 31;
  block *= 0x9E3779B97F4A7C15ull;
  block ^= block >> 29;
  return static_cast<std::size_t>((block << 6) | local) & mask;
}
inline std::size_t find_slot(const std::vector<uint64_t>& table, uint64_t key) {
  if (table.empty()) return BmtGrid::npos;
  const std::size_t mask = table.size() - 1;
  for (std::size_t i = hash_key(key, mask);; i = (i + 1) & mask) {
    const uint64_t k = table[i];
    if (k == key) return i;
    if (k == 0) return BmtGrid::npos;
  }
}

inline LatticePoint midpoint(const LatticePoint& a, const LatticePoint& b) {
  return {(a[0] + b[0]) >> 1, (a[1] + b[1]) >> 1, (a[2] + b[2]) >> 1};
}
inline LatticePoint add(const LatticePoint& a, int axis, int32_t d) {
  LatticePoint r = a;
  r[static_cast<std::size_t>(axis)] += d;
  return r;
}

// Maubach bisection of `t`; children in the order (x0..x(k-1), z, ...), (x1..xk, z, ...).
inline void bisect(const BmtTet& t, BmtTet& c1, BmtTet& c2) {
  const auto& x = t.v;
  c1.level = c2.level = t.level + 1;
  switch (t.tag()) {
    case 3: {
      const LatticePoint z = midpoint(x[0], x[3]);
      c1.v = {x[0], x[1], x[2], z};
      c2.v = {x[1], x[2], x[3], z};
      break;
    }
    case 2: {
      const LatticePoint z = midpoint(x[0], x[2]);
      c1.v = {x[0], x[1], z, x[3]};
      c2.v = {x[1], x[2], z, x[3]};
      break;
    }
    default: {
      const LatticePoint z = midpoint(x[0], x[1]);
      c1.v = {x[0], z, x[2], x[3]};
      c2.v = {x[1], z, x[2], x[3]};
      break;
    }
  }
}

// Six times the signed volume in lattice units (exact: coordinates stay below 2^21).
inline int64_t orientation6(const BmtTet& t) {
  int64_t d[3][3];
  for (int i = 0; i < 3; ++i) {
    for (int a = 0; a < 3; ++a) {
      d[i][a] = int64_t{t.v[static_cast<std::size_t>(i + 1)][static_cast<std::size_t>(a)]} -
                t.v[0][static_cast<std::size_t>(a)];
    }
  }
  return d[0][0] * (d[1][1] * d[2][2] - d[1][2] * d[2][1]) -
         d[0][1] * (d[1][0] * d[2][2] - d[1][2] * d[2][0]) +
         d[0][2] * (d[1][0] * d[2][1] - d[1][1] * d[2][0]);
}

// A diamond's class and scale from the trailing zero bits of its midpoint.
struct DiamondClass {
  int cls = 0;      // 0 cube diagonal, 1 face diagonal, 2 axis edge
  int32_t h = 1;    // half the cube side at this scale (2h = side)
  int level = 0;    // level of its tets
  int odd_axis = 0; // class 1: the face normal; class 2: the spine axis
};

inline DiamondClass classify(const LatticePoint& z, int lattice_shift) {
  int tz[3];
  for (int a = 0; a < 3; ++a) {
    const auto c = static_cast<uint32_t>(z[static_cast<std::size_t>(a)]);
    tz[a] = c == 0 ? 63 : std::countr_zero(c);
  }
  const int t = std::min({tz[0], tz[1], tz[2]});
  int count = 0;
  int lone = 0;      // the axis with tz == t when count == 1
  int other = 0;     // the axis with tz > t when count == 2
  for (int a = 0; a < 3; ++a) {
    if (tz[a] == t) {
      ++count;
      lone = a;
    } else {
      other = a;
    }
  }
  DiamondClass d;
  d.cls = 3 - count;
  d.h = int32_t{1} << t;
  d.level = 3 * (lattice_shift - (t + 1)) + d.cls;
  d.odd_axis = d.cls == 1 ? other : lone;
  return d;
}

// The diagonal (a -> b) of the cube of side 2h centred at c: the min corner for a level-0
// cube, otherwise the corner that is a multiple of 4h (the corner of the parent cube).
inline void cube_diagonal(const LatticePoint& c, int32_t h, int32_t cube_side, LatticePoint& a,
                          LatticePoint& b) {
  for (std::size_t i = 0; i < 3; ++i) {
    if (2 * h == cube_side) {
      a[i] = c[i] - h;
    } else {
      a[i] = ((c[i] + h) % (4 * h) == 0) ? c[i] + h : c[i] - h;
    }
    b[i] = 2 * c[i] - a[i];
  }
}

inline bool in_domain(const BmtGrid& g, const LatticePoint& p) {
  const int32_t s = g.cube_side();
  for (std::size_t a = 0; a < 3; ++a) {
    if (p[a] < 0 || p[a] > g.cells[a] * s) return false;
  }
  return true;
}

// The tets of the diamond with spine midpoint z (inside the domain), up to 8.
inline int diamond_tets(const BmtGrid& g, const LatticePoint& z, std::array<BmtTet, 8>& out) {
  const DiamondClass d = classify(z, g.lattice_shift);
  const int32_t h = d.h;
  const int32_t side = g.cube_side();
  int n = 0;
  if (d.cls == 0) {
    LatticePoint a{}, b{};
    cube_diagonal(z, h, side, a, b);
    static constexpr int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                        {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (const auto& p : perms) {
      BmtTet& t = out[static_cast<std::size_t>(n++)];
      t.level = d.level;
      t.v[0] = a;
      t.v[1] = a;
      t.v[1][static_cast<std::size_t>(p[0])] = b[static_cast<std::size_t>(p[0])];
      t.v[2] = t.v[1];
      t.v[2][static_cast<std::size_t>(p[1])] = b[static_cast<std::size_t>(p[1])];
      t.v[3] = b;
    }
  } else if (d.cls == 1) {
    const int nrm = d.odd_axis;
    const int u = (nrm + 1) % 3;
    const int v = (nrm + 2) % 3;
    for (const int sn : {-1, 1}) {
      const LatticePoint c = add(z, nrm, sn * h);
      if (!in_domain(g, c)) continue;
      LatticePoint a{}, b{};
      cube_diagonal(c, h, side, a, b);
      const LatticePoint& on_face = a[static_cast<std::size_t>(nrm)] ==
                                            z[static_cast<std::size_t>(nrm)]
                                        ? a
                                        : b;
      const LatticePoint far = {2 * z[0] - on_face[0], 2 * z[1] - on_face[1],
                                2 * z[2] - on_face[2]};
      // The two other face corners: flip one in-face coordinate of on_face.
      for (const int axis : {u, v}) {
        LatticePoint q = on_face;
        q[static_cast<std::size_t>(axis)] = far[static_cast<std::size_t>(axis)];
        BmtTet& t = out[static_cast<std::size_t>(n++)];
        t.level = d.level;
        t.v = {on_face, q, far, c};
      }
    }
  } else {
    const int ax = d.odd_axis;
    const int u = (ax + 1) % 3;
    const int v = (ax + 2) % 3;
    const LatticePoint p = add(z, ax, -h);
    const LatticePoint q = add(z, ax, h);
    for (const int su : {-1, 1}) {
      for (const int sv : {-1, 1}) {
        const LatticePoint c = add(add(z, u, su * h), v, sv * h);
        if (!in_domain(g, c)) continue;
        for (const LatticePoint& f : {add(z, u, su * h), add(z, v, sv * h)}) {
          BmtTet& t = out[static_cast<std::size_t>(n++)];
          t.level = d.level;
          t.v = {p, q, f, c};
        }
      }
    }
  }
  return n;
}

// Parent diamonds of z (the vertex each of its tets got last); none at level 0. Up to 4.
inline int diamond_parents(const BmtGrid& g, const LatticePoint& z,
                           std::array<LatticePoint, 4>& out) {
  const DiamondClass d = classify(z, g.lattice_shift);
  if (d.level == 0) return 0;
  std::array<BmtTet, 8> tets;
  const int nt = diamond_tets(g, z, tets);
  const int tag = 3 - d.level % 3;
  const auto parent_index = static_cast<std::size_t>(tag == 3 ? 1 : tag + 1);
  int n = 0;
  for (int i = 0; i < nt; ++i) {
    const LatticePoint& p = tets[static_cast<std::size_t>(i)].v[parent_index];
    bool seen = false;
    for (int j = 0; j < n; ++j) seen = seen || out[static_cast<std::size_t>(j)] == p;
    if (!seen) out[static_cast<std::size_t>(n++)] = p;
  }
  return n;
}

}  // namespace tetpress::bmt
