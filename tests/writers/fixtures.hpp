// Test meshes for the writers and quality tests: single tets and n x n x n grids of cubes,
// each cut into the 6 Kuhn tets around the main diagonal, labelled 1 (x < n/2) or 2 (n > 1).
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <utility>

#include "tetpress/tet_mesh.hpp"

namespace tetpress::test {

// The 6 Kuhn tets of the unit cube: 0 -> e_p1 -> e_p1 + e_p2 -> (1,1,1), positively ordered.
inline TetMesh kuhn_grid(int n, double perturb = 0.0, uint32_t seed = 1) {
  TetMesh m;
  auto id = [n](int i, int j, int k) { return static_cast<int32_t>((k * (n + 1) + j) * (n + 1) + i); };
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-perturb, perturb);
  for (int k = 0; k <= n; ++k) {
    for (int j = 0; j <= n; ++j) {
      for (int i = 0; i <= n; ++i) {
        Vec3 p{double(i), double(j), double(k)};
        const bool interior = i > 0 && i < n && j > 0 && j < n && k > 0 && k < n;
        if (perturb > 0.0 && interior) {
          p += Vec3{u(rng), u(rng), u(rng)};
        }
        m.vertices.push_back(p);
      }
    }
  }
  const std::array<std::array<int, 3>, 6> perms = {
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        for (const auto& pi : perms) {
          std::array<int, 3> c{i, j, k};
          Tet t{};
          t[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[static_cast<std::size_t>(pi[static_cast<std::size_t>(s)])];
            t[static_cast<std::size_t>(s + 1)] = id(c[0], c[1], c[2]);
          }
          const auto& v = m.vertices;
          if (signed_volume6(v[t[0]], v[t[1]], v[t[2]], v[t[3]]) < 0) {
            std::swap(t[2], t[3]);
          }
          m.tets.push_back(t);
          m.tet_region.push_back(n == 1 || 2 * i + 1 < n ? 1 : 2);  // one cube: all 1
        }
      }
    }
  }
  return m;
}

}  // namespace tetpress::test
