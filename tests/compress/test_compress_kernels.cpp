// The vectorized kernels of the compression step loop (altitude springs, the height-floor test,
// the edge-spring sum) against the scalar code they replace, bit for bit, on random tets.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <random>
#include <vector>

#include "compress/altitude_kernel.hpp"
#include "compress/edge_kernel.hpp"
#include "compress/springs.hpp"

namespace tetpress {
namespace {

using namespace compress_detail;

uint64_t bits(double d) { return std::bit_cast<uint64_t>(d); }

void expect_same_bits(const Vec3& a, const Vec3& b) {
  EXPECT_EQ(bits(a.x), bits(b.x));
  EXPECT_EQ(bits(a.y), bits(b.y));
  EXPECT_EQ(bits(a.z), bits(b.z));
}

struct RandomTets {
  std::vector<Vec3> x;
  std::vector<Tet> tets;
  std::vector<std::array<double, 4>> h0;
};

// Jittered tets: positive ones around random centres, then (when `all_kinds`) inverted, flat
// (a repeated corner) and nearly flat ones among them. An odd count leaves a lone last tet.
RandomTets random_tets(std::size_t count, bool all_kinds, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RandomTets r;
  for (std::size_t t = 0; t < count; ++t) {
    const Vec3 c{3 * u(rng), 3 * u(rng), 3 * u(rng)};
    const double s = 0.1 + 0.5 * (u(rng) + 1.0);
    std::array<Vec3, 4> p{c, c + Vec3{s, 0, 0}, c + Vec3{0, s, 0}, c + Vec3{0, 0, s}};
    for (Vec3& q : p) q += 0.3 * s * Vec3{u(rng), u(rng), u(rng)};
    const int kind = all_kinds ? static_cast<int>(t % 4) : 0;
    if (kind == 1) std::swap(p[2], p[3]);                           // inverted
    if (kind == 2) p[3] = p[1];                                     // flat: a repeated corner
    if (kind == 3) p[3] = p[0] + 0.5 * (p[1] - p[0]) + 1e-3 * s * Vec3{0, 0, 1};  // nearly flat
    Tet tet;
    for (std::size_t k = 0; k < 4; ++k) {
      tet[k] = static_cast<int32_t>(r.x.size());
      r.x.push_back(p[k]);
    }
    r.tets.push_back(tet);
    // Initial heights: the tet's own (of its positive twin) times 1 to 3, so that each floor
    // fraction finds both answers.
    const TetGeometry g = tet_geometry(p[0], p[1], p[2], p[3]);
    std::array<double, 4> h0;
    for (std::size_t k = 0; k < 4; ++k) {
      const double nk = norm(g.n[k]);
      h0[k] = (nk > 0.0 ? std::abs(g.vol6) / nk : s) * (2.0 + u(rng));
      if (!(h0[k] > 0.0)) h0[k] = s;
    }
    r.h0.push_back(h0);
  }
  return r;
}

// Both widths: two lanes, and four where the processor has AVX2 (else two again).
constexpr KernelWidth kWidths[] = {KernelWidth::two, KernelWidth::widest};

TEST(CompressKernels, AltitudeRangeEqualsTheScalarSprings) {
  for (const KernelWidth width : kWidths)
    for (const std::size_t count :
         {std::size_t{1}, std::size_t{2}, std::size_t{3}, std::size_t{5}, std::size_t{301}}) {
      const RandomTets r = random_tets(count, false, 7);
      const double ks = 1.3;
      // The whole range into a buffer from tet 0, and a part of it into a buffer from its first.
      for (const std::size_t t0 : {std::size_t{0}, count / 3}) {
        std::vector<Vec3> corner_f(4 * (count - t0));
        std::vector<double> tet_minh(count - t0);
        const double ratio =
            altitude_range(t0, count, r.tets, r.x, r.h0, ks, t0, corner_f.data(), tet_minh.data(), width);
        double expected_ratio = 1.0e300;
        for (std::size_t t = t0; t < count; ++t) {
          const auto& c = r.tets[t];
          const auto at = [&](int k) {
            return r.x[static_cast<std::size_t>(c[static_cast<std::size_t>(k)])];
          };
          const TetGeometry g = tet_geometry(at(0), at(1), at(2), at(3));
          ASSERT_GT(g.vol6, 0.0);
          const auto f = altitude_forces(g, r.h0[t], ks, true);
          double nmax = 0.0;
          for (std::size_t k = 0; k < 4; ++k) {
            expect_same_bits(corner_f[4 * (t - t0) + k], f[k]);
            const double n2 = squared_norm(g.n[k]);
            nmax = std::max(nmax, n2);
            expected_ratio = std::min(expected_ratio, g.vol6 / (std::sqrt(n2) * r.h0[t][k]));
          }
          EXPECT_EQ(bits(tet_minh[t - t0]), bits(g.vol6 / std::sqrt(nmax)));
        }
        EXPECT_EQ(bits(ratio), bits(expected_ratio));
      }
    }
}

TEST(CompressKernels, FloorTestEqualsTheScalarTest) {
  for (const KernelWidth width : kWidths)
    for (const double fraction : {0.3, 0.4, 0.5}) {
      const std::size_t count = 401;
      const RandomTets r = random_tets(count, true, 11);
      std::vector<uint8_t> bad(count, 7);
      below_floor_range(0, count, r.tets, r.x, r.h0, fraction, bad, width);
      int flagged = 0;
      for (std::size_t t = 0; t < count; ++t) {
        const auto& c = r.tets[t];
        const auto at = [&](int k) { return r.x[static_cast<std::size_t>(c[static_cast<std::size_t>(k)])]; };
        const TetGeometry g = tet_geometry(at(0), at(1), at(2), at(3));
        bool expected = !(g.vol6 > 0.0);
        for (std::size_t k = 0; k < 4; ++k) {
          const double floor_h = fraction * r.h0[t][k];
          expected = expected || g.vol6 * g.vol6 < floor_h * floor_h * squared_norm(g.n[k]);
        }
        EXPECT_EQ(bad[t], expected ? 1 : 0) << "tet " << t;
        flagged += expected ? 1 : 0;
      }
      // Both answers occur often (flat and inverted tets are always below).
      EXPECT_GT(flagged, 100);
      EXPECT_LT(flagged, 390);
    }
}

TEST(CompressKernels, EdgeForceSumEqualsTheScalarSum) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::size_t n = 40;
  std::vector<Vec3> x(n), v(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = {u(rng), u(rng), u(rng)};
    v[i] = {0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)};
  }
  x[7] = x[3];  // a null edge (3, 7)
  std::vector<std::array<int32_t, 2>> edges;
  std::vector<double> rest;
  for (int32_t a = 0; a < static_cast<int32_t>(n); ++a) {
    for (int32_t b = a + 1; b < static_cast<int32_t>(n); ++b) {
      if ((a * 7 + b * 3) % 5 != 0 && !(a == 3 && b == 7)) continue;
      edges.push_back({a, b});
      rest.push_back(0.5 + 0.5 * (u(rng) + 1.0));
    }
  }
  const double ks = 1.7, kd = 0.3;
  bool null_edge_seen = false;
  for (int32_t vertex = 0; vertex < static_cast<int32_t>(n); ++vertex) {
    std::vector<int32_t> items;
    for (std::size_t e = 0; e < edges.size(); ++e) {
      if (edges[e][0] == vertex) items.push_back(static_cast<int32_t>(2 * e));
      if (edges[e][1] == vertex) items.push_back(static_cast<int32_t>(2 * e + 1));
    }
    for (std::size_t count = 0; count <= items.size(); ++count) {  // every length: odd tails too
      Vec3 expected{};
      for (std::size_t s = 0; s < count; ++s) {
        const auto e = static_cast<std::size_t>(items[s] >> 1);
        const auto a = static_cast<std::size_t>(edges[e][0]), b = static_cast<std::size_t>(edges[e][1]);
        const Vec3 f = edge_force(x[a], x[b], v[a], v[b], rest[e], ks, kd);
        expected += (items[s] & 1) != 0 ? -f : f;
        null_edge_seen = null_edge_seen || (a == 3 && b == 7);
      }
      for (const KernelWidth width : kWidths)
        expect_same_bits(edge_force_sum(items.data(), count, edges, x, v, rest, ks, kd, width), expected);
    }
  }
  EXPECT_TRUE(null_edge_seen);
  // The range form over every vertex (their CSR lists as above), fixed ones left alone.
  Csr vertex_edges;
  vertex_edges.start.push_back(0);
  for (int32_t vertex = 0; vertex < static_cast<int32_t>(n); ++vertex) {
    for (std::size_t e = 0; e < edges.size(); ++e) {
      if (edges[e][0] == vertex) vertex_edges.item.push_back(static_cast<int32_t>(2 * e));
      if (edges[e][1] == vertex) vertex_edges.item.push_back(static_cast<int32_t>(2 * e + 1));
    }
    vertex_edges.start.push_back(static_cast<int64_t>(vertex_edges.item.size()));
  }
  std::vector<uint8_t> fixed(n, 0);
  fixed[5] = 1;
  for (const KernelWidth width : kWidths) {
    std::vector<Vec3> force(n, Vec3{9, 9, 9});
    edge_springs_range(1, n, vertex_edges, edges, x, v, rest, ks, kd, fixed, force, width);
    for (std::size_t i = 0; i < n; ++i) {
      if (i == 0 || i == 5) {
        expect_same_bits(force[i], Vec3{9, 9, 9});
        continue;
      }
      const auto b = static_cast<std::size_t>(vertex_edges.start[i]);
      const auto count = static_cast<std::size_t>(vertex_edges.start[i + 1]) - b;
      expect_same_bits(force[i], edge_force_sum(vertex_edges.item.data() + b, count, edges, x, v, rest, ks,
                                                kd, KernelWidth::two));
    }
  }
}

}  // namespace
}  // namespace tetpress
