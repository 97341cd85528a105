// Tests of the compression's CSR topology: two tets by hand (edges, vertex -> edges, hull and
// interface faces) and a Kuhn box of 9261 vertices (over several blocks of the edge pass)
// against brute-force edge and face sets.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <vector>

#include "compress/topology.hpp"

namespace tetpress {
namespace {

using namespace compress_detail;

using Edge = std::array<int32_t, 2>;
using Face = std::array<int32_t, 3>;

// Two positive tets on the face (1, 2, 3), labelled 1 and 2.
std::vector<Tet> two_tets() { return {Tet{0, 1, 2, 3}, Tet{4, 1, 3, 2}}; }

TEST(CompressTopology, TwoTetsByHand) {
  const MeshTopology topo = build_topology(5, two_tets(), {1, 2});
  const std::vector<Edge> edges{{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {1, 4}, {2, 3}, {2, 4}, {3, 4}};
  EXPECT_EQ(topo.edges, edges);
  // Vertex 2: edges (0,2) = 1 as its second end, (1,2) = 3 second, (2,3) = 6 first, (2,4) = 7 first.
  const std::vector<int32_t> of_2(topo.vertex_edges.item.begin() + topo.vertex_edges.begin(2),
                                  topo.vertex_edges.item.begin() + topo.vertex_edges.end(2));
  EXPECT_EQ(of_2, (std::vector<int32_t>{2 * 1 + 1, 2 * 3 + 1, 2 * 6, 2 * 7}));
  // Vertex 3's tets: corner 3 of tet 0, corner 2 of tet 1.
  const std::vector<int32_t> tets_of_3(topo.vertex_tets.item.begin() + topo.vertex_tets.begin(3),
                                       topo.vertex_tets.item.begin() + topo.vertex_tets.end(3));
  EXPECT_EQ(tets_of_3, (std::vector<int32_t>{3, 6}));
  // Six hull faces and the interface once, from the tet labelled 2, in (tet, k) order.
  ASSERT_EQ(topo.boundary_faces.size(), 7u);
  const std::vector<Edge> labels{{0, 1}, {0, 1}, {0, 1}, {1, 2}, {0, 2}, {0, 2}, {0, 2}};
  EXPECT_EQ(topo.boundary_face_labels, labels);
  EXPECT_EQ(topo.boundary_faces[3], outward_face(Tet{4, 1, 3, 2}, 0));
  // One label: the shared face is no surface face.
  EXPECT_EQ(build_topology(5, two_tets()).boundary_faces.size(), 6u);
}

// edge_order: each vertex's edges by increasing edge_order of the other end (the compression
// renumbers its vertices and sums a vertex's edge forces in the caller's order of them).
TEST(CompressTopology, EdgeOrderSortsEachVertexsEdges) {
  const std::vector<int32_t> reverse{4, 3, 2, 1, 0};
  const MeshTopology topo = build_topology(5, two_tets(), {1, 2}, reverse);
  EXPECT_EQ(topo.edges, build_topology(5, two_tets(), {1, 2}).edges);
  // Vertex 2: its other ends 4, 3, 1, 0 by edge_order 0, 1, 3, 4: (2,4) = 7 and (2,3) = 6 as the
  // first end, (1,2) = 3 and (0,2) = 1 as the second.
  const std::vector<int32_t> of_2(topo.vertex_edges.item.begin() + topo.vertex_edges.begin(2),
                                  topo.vertex_edges.item.begin() + topo.vertex_edges.end(2));
  EXPECT_EQ(of_2, (std::vector<int32_t>{2 * 7, 2 * 6, 2 * 3 + 1, 2 * 1 + 1}));
  // The identity order is the default one.
  const MeshTopology same = build_topology(5, two_tets(), {1, 2}, {0, 1, 2, 3, 4});
  EXPECT_EQ(same.vertex_edges.item, build_topology(5, two_tets(), {1, 2}).vertex_edges.item);
}

// n^3 cubes of 6 Kuhn tets each, labelled by the half of the box they lie in.
void kuhn_box(int n, std::vector<Tet>& tets, std::vector<int32_t>& labels) {
  const auto id = [&](int i, int j, int k) { return static_cast<int32_t>((i * (n + 1) + j) * (n + 1) + k); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const int32_t c0 = id(i, j, k), c7 = id(i + 1, j + 1, k + 1);
        const std::array<std::array<int32_t, 2>, 6> paths{{{id(i + 1, j, k), id(i + 1, j + 1, k)},
                                                           {id(i + 1, j, k), id(i + 1, j, k + 1)},
                                                           {id(i, j + 1, k), id(i + 1, j + 1, k)},
                                                           {id(i, j + 1, k), id(i, j + 1, k + 1)},
                                                           {id(i, j, k + 1), id(i + 1, j, k + 1)},
                                                           {id(i, j, k + 1), id(i, j + 1, k + 1)}}};
        for (const auto& p : paths) {
          tets.push_back(Tet{c0, p[0], p[1], c7});
          labels.push_back(i < n / 2 ? 1 : 2);
        }
      }
}

TEST(CompressTopology, KuhnBoxMatchesBruteForce) {
  const int n = 20;
  std::vector<Tet> tets;
  std::vector<int32_t> labels;
  kuhn_box(n, tets, labels);
  const std::size_t nv = static_cast<std::size_t>((n + 1) * (n + 1) * (n + 1));
  const MeshTopology topo = build_topology(nv, tets, labels);
  std::vector<Edge> edges;
  std::map<Face, std::vector<std::size_t>> faces;  // sorted corners -> tets
  for (std::size_t t = 0; t < tets.size(); ++t) {
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b)
        edges.push_back({std::min(tets[t][a], tets[t][b]), std::max(tets[t][a], tets[t][b])});
    for (int k = 0; k < 4; ++k) {
      Face f = outward_face(tets[t], k);
      std::sort(f.begin(), f.end());
      faces[f].push_back(t);
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  EXPECT_EQ(topo.edges, edges);
  for (std::size_t i = 0; i < nv; ++i) {
    for (int64_t s = topo.vertex_edges.begin(i); s < topo.vertex_edges.end(i); ++s) {
      const int32_t item = topo.vertex_edges.item[static_cast<std::size_t>(s)];
      EXPECT_EQ(topo.edges[static_cast<std::size_t>(item / 2)][static_cast<std::size_t>(item % 2)],
                static_cast<int32_t>(i));
      if (s > topo.vertex_edges.begin(i)) {
        EXPECT_LT(topo.vertex_edges.item[static_cast<std::size_t>(s) - 1], item);
      }
    }
  }
  std::size_t hull = 0, interface = 0;
  for (const auto& [face, around] : faces) {
    if (around.size() == 1) ++hull;
    if (around.size() == 2 && labels[around[0]] != labels[around[1]]) ++interface;
  }
  EXPECT_EQ(hull, static_cast<std::size_t>(12 * n * n));
  EXPECT_EQ(interface, static_cast<std::size_t>(2 * n * n));
  ASSERT_EQ(topo.boundary_faces.size(), hull + interface);
  for (std::size_t f = 0; f < topo.boundary_faces.size(); ++f) {
    Face sorted = topo.boundary_faces[f];
    std::sort(sorted.begin(), sorted.end());
    const auto& around = faces.at(sorted);
    const Edge expected = around.size() == 1 ? Edge{0, labels[around[0]]} : Edge{1, 2};
    EXPECT_EQ(topo.boundary_face_labels[f], expected) << f;
  }
}

}  // namespace
}  // namespace tetpress
