// Small meshes for the improvement stage's tests (double cones, jittered Kuhn boxes) and the
// checks they share: positive tets, conformity, hull faces, total volume.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "tetpress/geometry.hpp"
#include "tetpress/tet_mesh.hpp"

namespace tetpress::improve_test {

inline std::size_t at(int32_t v) { return static_cast<std::size_t>(v); }

inline std::vector<Vec3> regular_ring(int n, double radius, double z = 0.0) {
  std::vector<Vec3> ring;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    ring.push_back({radius * std::cos(a), radius * std::sin(a), z});
  }
  return ring;
}

// The tets around the edge from vertex 0 (bottom, (0, 0, -h)) to vertex 1 (top, (0, 0, h)):
// ring vertices 2.. (counter-clockwise seen from the top), tets (0, 1, r_i, r_i+1).
inline TetMesh edge_star(const std::vector<Vec3>& ring, double h = 1.0) {
  TetMesh mesh;
  mesh.vertices = {{0, 0, -h}, {0, 0, h}};
  mesh.vertices.insert(mesh.vertices.end(), ring.begin(), ring.end());
  const auto n = static_cast<int32_t>(ring.size());
  for (int32_t i = 0; i < n; ++i) mesh.tets.push_back({0, 1, 2 + i, 2 + (i + 1) % n});
  mesh.tet_region.assign(mesh.tets.size(), 1);
  return mesh;
}

// A box of nx x ny x nz unit cubes, each split into the six Kuhn tets around its main diagonal
// (oriented on the lattice), interior vertices jittered by up to `jitter` per coordinate (the
// hull stays a box); a vertex keeps its jitter only where its tets stay 6V >= 0.02 (so every
// tet is positive, and many are thin for a jitter near 0.5).
inline TetMesh kuhn_box(int nx, int ny, int nz, double jitter, unsigned seed) {
  TetMesh mesh;
  auto index = [&](int i, int j, int k) { return static_cast<int32_t>((k * (ny + 1) + j) * (nx + 1) + i); };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) mesh.vertices.push_back({static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)});
  const std::array<std::array<int, 3>, 6> perms{{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        for (const auto& perm : perms) {
          std::array<int, 3> c{i, j, k};
          Tet t{};
          t[0] = index(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[static_cast<std::size_t>(perm[static_cast<std::size_t>(s)])];
            t[static_cast<std::size_t>(s + 1)] = index(c[0], c[1], c[2]);
          }
          const Vec3* p[4];
          for (int m = 0; m < 4; ++m) p[m] = &mesh.vertices[at(t[static_cast<std::size_t>(m)])];
          if (signed_volume6(*p[0], *p[1], *p[2], *p[3]) < 0.0) std::swap(t[2], t[3]);
          mesh.tets.push_back(t);
        }
  std::vector<std::vector<std::size_t>> star(mesh.vertices.size());
  for (std::size_t t = 0; t < mesh.tets.size(); ++t)
    for (const int32_t v : mesh.tets[t]) star[at(v)].push_back(t);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  for (int k = 1; k < nz; ++k)
    for (int j = 1; j < ny; ++j)
      for (int i = 1; i < nx; ++i) {
        const std::size_t v = at(index(i, j, k));
        const Vec3 old = mesh.vertices[v];
        mesh.vertices[v] += Vec3{u(rng), u(rng), u(rng)};
        for (const std::size_t t : star[v]) {
          const Tet& q = mesh.tets[t];
          if (signed_volume6(mesh.vertices[at(q[0])], mesh.vertices[at(q[1])], mesh.vertices[at(q[2])], mesh.vertices[at(q[3])]) < 0.02)
            mesh.vertices[v] = old;
        }
      }
  mesh.tet_region.assign(mesh.tets.size(), 1);
  return mesh;
}

inline double total_volume(const TetMesh& mesh) {
  double v = 0.0;
  for (const Tet& t : mesh.tets)
    v += signed_volume6(mesh.vertices[at(t[0])], mesh.vertices[at(t[1])], mesh.vertices[at(t[2])], mesh.vertices[at(t[3])]) / 6.0;
  return v;
}

// Every face (sorted vertex triple) with the labels of its tets (1 when the mesh has none).
inline std::map<std::array<int32_t, 3>, std::vector<int32_t>> labelled_faces(const TetMesh& mesh) {
  std::map<std::array<int32_t, 3>, std::vector<int32_t>> seen;
  for (std::size_t t = 0; t < mesh.tets.size(); ++t)
    for (int i = 0; i < 4; ++i) {
      std::array<int32_t, 3> f{};
      int m = 0;
      for (int k = 0; k < 4; ++k)
        if (k != i) f[static_cast<std::size_t>(m++)] = mesh.tets[t][static_cast<std::size_t>(k)];
      std::sort(f.begin(), f.end());
      seen[f].push_back(mesh.tet_region.empty() ? 1 : mesh.tet_region[t]);
    }
  return seen;
}

// Sorted hull faces (faces of one tet) with the label of their tet.
inline std::map<std::array<int32_t, 3>, int32_t> hull_faces(const TetMesh& mesh) {
  const auto seen = labelled_faces(mesh);
  std::map<std::array<int32_t, 3>, int32_t> hull;
  for (const auto& [f, labels] : seen) {
    EXPECT_LE(labels.size(), 2u) << "a face is shared by more than two tets";
    if (labels.size() == 1) hull[f] = labels[0];
  }
  return hull;
}

// Faces between two tets of different labels, sorted, each with its label pair (low, high).
inline std::map<std::array<int32_t, 3>, std::pair<int32_t, int32_t>> interface_faces(const TetMesh& mesh) {
  const auto seen = labelled_faces(mesh);
  std::map<std::array<int32_t, 3>, std::pair<int32_t, int32_t>> out;
  for (const auto& [f, labels] : seen)
    if (labels.size() == 2 && labels[0] != labels[1])
      out[f] = {std::min(labels[0], labels[1]), std::max(labels[0], labels[1])};
  return out;
}

// Every tet positive, no face shared by three tets, no duplicate tet, every vertex used.
inline void expect_valid(const TetMesh& mesh) {
  std::vector<uint8_t> used(mesh.vertices.size(), 0);
  std::map<std::array<int32_t, 4>, int> sets;
  for (const Tet& t : mesh.tets) {
    EXPECT_GT(signed_volume6(mesh.vertices[at(t[0])], mesh.vertices[at(t[1])], mesh.vertices[at(t[2])],
                             mesh.vertices[at(t[3])]),
              0.0);
    std::array<int32_t, 4> s = t;
    std::sort(s.begin(), s.end());
    EXPECT_EQ(++sets[s], 1) << "duplicate tet";
    for (const int32_t v : t) used[at(v)] = 1;
  }
  hull_faces(mesh);  // checks the face counts
  for (std::size_t v = 0; v < used.size(); ++v) EXPECT_EQ(used[v], 1) << "vertex " << v << " lost its tets";
}

}  // namespace tetpress::improve_test
