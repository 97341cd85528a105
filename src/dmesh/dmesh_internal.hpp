// Internals of the d-mesh stage: the working mesh the passes modify, one evaluation of E, the
// d-mesh and its inadequacies, edge bisection, diamond spines, a deterministic parallel collector.
#pragma once

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tetpress/dmesh.hpp"
#include "tetpress/tet_mesh.hpp"

namespace tetpress::dmesh_detail {

// The grid as the passes modify it: tets are only ever split, vertices only appended.
struct WorkMesh {
  std::vector<Vec3> positions;
  std::vector<double> phi;             // per vertex
  std::vector<uint8_t> forced;         // per vertex: forced into E by a pass
  std::vector<uint8_t> barred;         // per vertex: kept out of E by the settling (unless forced)
  std::vector<Vec3> landing;           // per vertex: where the compression would put it if marked
  std::vector<uint8_t> grid_boundary;  // per vertex: may lie on the grid's boundary (superset)
  std::vector<Tet> tets;
  std::vector<int32_t> region;                   // per tet
  std::vector<std::vector<int32_t>> cell_data;   // per array, per tet
  std::size_t level_slot = 0;                    // which cell_data array is "level"
  std::size_t input_vertices = 0;
  // Per vertex, when not empty: the 25% rule's failures, given instead of found from the tets
  // (set once no bisection follows, when the tets and phi no longer change).
  std::vector<uint8_t> fixed_fails;
};

using Face = std::array<int32_t, 3>;  // sorted vertex indices

using tetpress::edge_hi;
using tetpress::edge_key;
using tetpress::edge_lo;

inline Face sorted_face(int32_t a, int32_t b, int32_t c) {
  if (a > b) std::swap(a, b);
  if (b > c) std::swap(b, c);
  if (a > b) std::swap(a, b);
  return {a, b, c};
}

// The faces of a tet: face i is opposite vertex i.
constexpr std::array<std::array<int, 3>, 4> kTetFaces = {{{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}}};
using tetpress::kTetEdges;

// The smallest vertex of the face of `tet` opposite its corner `opposite` (what the messages
// about a face shared by more than two tets name).
inline int32_t smallest_face_vertex(const Tet& tet, std::size_t opposite) {
  int32_t lowest = INT32_MAX;
  for (std::size_t j = 0; j < 4; ++j)
    if (j != opposite) lowest = std::min(lowest, tet[j]);
  return lowest;
}

// slot = max(slot, value), safe against other threads doing the same (a maximum does not
// depend on their order).
inline void atomic_max(double& slot, double value) {
  std::atomic_ref<double> ref(slot);
  double old = ref.load(std::memory_order_relaxed);
  while (value > old && !ref.compare_exchange_weak(old, value, std::memory_order_relaxed)) {
  }
}

// The squared length of the longest edge of `tet`.
inline double longest_edge_squared(const std::vector<Vec3>& positions, const Tet& tet) {
  double longest2 = 0.0;
  for (const auto& e : kTetEdges) {
    const Vec3& a = positions[static_cast<std::size_t>(tet[static_cast<std::size_t>(e[0])])];
    const Vec3& b = positions[static_cast<std::size_t>(tet[static_cast<std::size_t>(e[1])])];
    longest2 = std::max(longest2, squared_norm(a - b));
  }
  return longest2;
}

// Calls emit(i, out) for i in [0, n) in parallel, out a std::vector<T>; returns everything
// emitted, sorted (so the same for any thread count: T must be totally ordered by value).
template <class T, class Emit>
std::vector<T> collect_sorted(std::size_t n, const Emit& emit) {
  // Two passes over blocks of items: count, then write at exact offsets, so that no more than
  // the result is ever held (per-thread vectors would hold up to twice it while merged).
  constexpr std::size_t kBlock = 4096;
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<std::size_t> offset(blocks + 1, 0);
  const auto each_block = [&](auto&& use) {
    tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
      std::vector<T> out;
      for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) emit(i, out);
      use(b, out);
    });
  };
  each_block([&](std::size_t b, const std::vector<T>& out) { offset[b + 1] = out.size(); });
  for (std::size_t b = 0; b < blocks; ++b) offset[b + 1] += offset[b];
  std::vector<T> all(offset[blocks]);
  each_block([&](std::size_t b, const std::vector<T>& out) {
    std::copy(out.begin(), out.end(), all.begin() + static_cast<std::ptrdiff_t>(offset[b]));
  });
  tbb::parallel_sort(all.begin(), all.end());
  return all;
}

// E, the d-mesh and its inadequacies for the current working mesh.
struct Evaluation {
  std::vector<uint8_t> enveloped;  // per vertex
  std::vector<uint8_t> marked;     // per vertex
  std::vector<uint8_t> kept;       // per tet
  std::vector<Face> boundary_faces;                // sorted
  std::vector<uint64_t> internal_marked_edges;     // (a), sorted
  std::vector<uint64_t> nonmanifold_edges;         // (b), sorted
  std::vector<int32_t> nonmanifold_vertices;       // (c), sorted
  std::vector<uint64_t> collapsing_edges;          // (d), sorted
  DMeshPassCounts counts;
  bool adequate() const {
    return internal_marked_edges.empty() && nonmanifold_edges.empty() && nonmanifold_vertices.empty() &&
           collapsing_edges.empty();
  }
};

// ratio = (1 - f) / f of the 25% rule; collapse_ratio of DMeshParams (0: no (d) check).
// envelope() fills only enveloped, kept and marked (and the tets and enveloped counts).
Evaluation envelope(const WorkMesh& mesh, double ratio);
// Per vertex: 1 when phi < 0 and some neighbour has phi_j > -ratio * phi_i (the 25% rule fails).
std::vector<uint8_t> failing_vertices(const WorkMesh& mesh, double ratio);
Evaluation evaluate(const WorkMesh& mesh, double ratio, double collapse_ratio);

// The grid_boundary flags of the input grid: 1 on every vertex of a face owned by one tet.
// Throws InvalidInput when a face is shared by more than two tets.
std::vector<uint8_t> grid_boundary_vertices(const std::vector<Tet>& tets, std::size_t vertex_count);
// 1 on every vertex on the bounding box of `positions`: for a grid that tiles its box (a BMT
// grid), a superset of grid_boundary_vertices (lattice positions repeat their coordinates).
std::vector<uint8_t> box_boundary_vertices(const std::vector<Vec3>& positions);

// Splits every edge of `edges` (sorted, unique, edges of the mesh) at its midpoint in every
// tet around it; the midpoint of edges[k] gets index old vertex count + k, is forced into E
// when force[k], and gets phi from the callable.
void bisect_edges(WorkMesh& mesh, const std::vector<uint64_t>& edges, const std::vector<uint8_t>& force,
                  const SignedDistanceFn& phi);

// Where the compression would put vertex x: x - phi(x) * grad phi / |grad phi|, the gradient by
// central differences of step |phi(x)| / 64 (x itself where phi or the gradient vanishes).
Vec3 landing_point(const Vec3& x, double phi_x, const SignedDistanceFn& phi);
// Sets mesh.landing for the vertices from index `from` on (those too far from the surface to
// be marked keep their position).
void add_landing_points(WorkMesh& mesh, std::size_t from, const SignedDistanceFn& phi, const ClosestPointFn& landing);

// The smallest ratio, over the four heights of `tet`, of the height with its marked vertices at
// their landing points to the height at rest (<= 0: the landed tet is flat or inverted).
double landed_height_ratio(const WorkMesh& mesh, const Tet& tet, const std::vector<uint8_t>& marked);
// The enveloped vertex that alone anchors tet t (kept) when the tet's landed height ratio is
// below flatten_limit and the vertex, not forced, lies less than anchor_depth times the tet's
// longest edge deep; -1 otherwise.
int32_t flattening_anchor(const WorkMesh& mesh, const Evaluation& ev, std::size_t t, double flatten_limit,
                          double anchor_depth);
// The enveloped vertices that alone anchor a kept tet whose landed height ratio is below
// flatten_limit, lie less than anchor_depth times the tet's longest edge deep (not forced) and
// have a deeper enveloped neighbour that is no such anchor. Sorted, unique.
std::vector<int32_t> flattening_anchors(const WorkMesh& mesh, const Evaluation& ev, double flatten_limit,
                                        double anchor_depth);
// The tets around each vertex of a working mesh (compressed rows, each row increasing).
struct VertexStars {
  std::vector<std::size_t> start;  // vertex count + 1
  std::vector<int32_t> tets;
  VertexStars(const std::vector<Tet>& all, std::size_t vertex_count);
  template <class Fn>
  void each(int32_t v, Fn&& fn) const {
    const auto u = static_cast<std::size_t>(v);
    for (std::size_t s = start[u]; s < start[u + 1]; ++s) fn(static_cast<std::size_t>(tets[s]));
  }
};

// Bars flattening anchors from E (mesh.barred) and re-envelopes, up to params.settle_rounds
// times or until none is left; returns how many vertices it barred. The same bars as that loop
// over envelope() and flattening_anchors(), with the rounds after the first updated locally
// through `stars` (built here when empty; the caller resets it when the tets change).
int64_t settle(WorkMesh& mesh, double ratio, const DMeshParams& params, std::optional<VertexStars>& stars);

using tetpress::longest_edge;  // (tet_mesh.hpp) the refinement edge of a BMT tet

// Per edge of `edges` (sorted, unique, edges of `tets`): 1 when it is the longest edge of every
// tet around it, so that bisecting it splits a whole BMT diamond (children are BMT tets again).
std::vector<uint8_t> diamond_spines(const std::vector<Vec3>& positions, const std::vector<Tet>& tets,
                                    const std::vector<uint64_t>& edges);

}  // namespace tetpress::dmesh_detail
