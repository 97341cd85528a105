// Boundary and interface faces of a labelled tet mesh: faces are bucketed by their smallest
// vertex (CSR), matched inside each bucket, and gathered per region pair in tet order.
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <map>
#include <utility>

#include "tetpress/errors.hpp"
#include "tetpress/quality.hpp"
#include "writers/mesh_checks.hpp"

namespace tetpress {

namespace {

// Face f of a positively oriented tet (the face opposite vertex f), ordered so that its
// right-hand-rule normal points out of the tet.
constexpr int kOutwardFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

std::array<int32_t, 3> face_vertices(const Tet& tet, int f) {
  return {tet[static_cast<std::size_t>(kOutwardFace[f][0])],
          tet[static_cast<std::size_t>(kOutwardFace[f][1])],
          tet[static_cast<std::size_t>(kOutwardFace[f][2])]};
}

}  // namespace

std::vector<FacePatch> boundary_faces(const TetMesh& mesh) {
  detail::check_tet_mesh(mesh, "boundary_faces");
  const std::size_t nt = mesh.tets.size();
  const std::size_t nv = mesh.vertices.size();
  const std::size_t nf = 4 * nt;

  // Sorted vertex triple of every face; bucket (CSR) by the smallest vertex.
  struct Key {
    int32_t mid;
    int32_t hi;
    int32_t face;  // 4 * tet + local face
  };
  // Pass 1 counts the faces per smallest vertex, pass 2 scatters them (slot order within a
  // bucket may vary with threads; the per-bucket sort below makes the result deterministic).
  auto sorted_face = [&](std::size_t i) {
    auto v = face_vertices(mesh.tets[i / 4], static_cast<int>(i % 4));
    if (v[0] > v[1]) std::swap(v[0], v[1]);
    if (v[1] > v[2]) std::swap(v[1], v[2]);
    if (v[0] > v[1]) std::swap(v[0], v[1]);
    return v;
  };
  std::vector<std::atomic<int64_t>> fill(nv + 1);
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, nf, 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          fill[static_cast<std::size_t>(sorted_face(i)[0]) + 1].fetch_add(1, std::memory_order_relaxed);
        }
      });
  std::vector<int64_t> start(nv + 1, 0);
  for (std::size_t v = 0; v < nv; ++v) {
    start[v + 1] = start[v] + fill[v + 1].load(std::memory_order_relaxed);
    fill[v].store(start[v], std::memory_order_relaxed);
  }
  std::vector<Key> keys(nf);
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, nf, 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          const auto v = sorted_face(i);
          const int64_t slot = fill[static_cast<std::size_t>(v[0])].fetch_add(1, std::memory_order_relaxed);
          keys[static_cast<std::size_t>(slot)] = {v[1], v[2], static_cast<int32_t>(i)};
        }
      });

  // other[face] = the label on the far side of a face to be emitted (0 = hull), -1 otherwise.
  // A face between two labels is emitted once, by the tet with the larger label.
  std::vector<int32_t> other(nf, -1);
  std::vector<int32_t> bad(nv, -1);  // per bucket: a face shared by > 2 tets
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, nv, 1 << 10), [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t v = range.begin(); v != range.end(); ++v) {
          const auto first = keys.begin() + start[v];
          const auto last = keys.begin() + start[v + 1];
          std::sort(first, last, [](const Key& x, const Key& y) {
            return x.mid != y.mid ? x.mid < y.mid : (x.hi != y.hi ? x.hi < y.hi : x.face < y.face);
          });
          for (auto it = first; it != last;) {
            auto run_end = it + 1;
            while (run_end != last && run_end->mid == it->mid && run_end->hi == it->hi) {
              ++run_end;
            }
            const auto count = run_end - it;
            if (count == 1) {
              other[static_cast<std::size_t>(it->face)] = 0;
            } else if (count == 2) {
              const int32_t la = mesh.tet_region[static_cast<std::size_t>(it->face / 4)];
              const int32_t lb = mesh.tet_region[static_cast<std::size_t>((it + 1)->face / 4)];
              if (la > lb) {
                other[static_cast<std::size_t>(it->face)] = lb;
              } else if (lb > la) {
                other[static_cast<std::size_t>((it + 1)->face)] = la;
              }
            } else if (bad[v] < 0) {
              bad[v] = it->face;
            }
            it = run_end;
          }
        }
      });
  for (std::size_t v = 0; v < nv; ++v) {
    if (bad[v] >= 0) {
      const auto tri = face_vertices(mesh.tets[static_cast<std::size_t>(bad[v] / 4)], bad[v] % 4);
      throw InvalidInput(
          fmt::format("boundary_faces: face ({}, {}, {}) of tet {} is shared by more than two tets", tri[0],
                      tri[1], tri[2], bad[v] / 4));
    }
  }

  std::map<std::pair<int32_t, int32_t>, FacePatch> by_pair;  // key (b, a)
  for (std::size_t i = 0; i < nf; ++i) {
    if (other[i] < 0) {
      continue;
    }
    const std::size_t t = i / 4;
    const int32_t a = mesh.tet_region[t];
    FacePatch& patch = by_pair[{other[i], a}];
    patch.a = a;
    patch.b = other[i];
    patch.triangles.push_back(face_vertices(mesh.tets[t], static_cast<int>(i % 4)));
    patch.tets.push_back(static_cast<int32_t>(t));
  }
  std::vector<FacePatch> out;
  out.reserve(by_pair.size());
  for (auto& [key, patch] : by_pair) {
    out.push_back(std::move(patch));
  }
  return out;
}

}  // namespace tetpress
