// Tests of TetTopology: face adjacency, stars, closed / open / interface edge rings with
// their orientation, cavity replacement (a 3-2 flip by hand) and its refusals.
#include <gtest/gtest.h>

#include <stdexcept>

#include "improve/grow.hpp"
#include "improve/tet_topology.hpp"
#include "improve_support.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/face_pairs.hpp"

namespace tetpress::improve_detail {
namespace {

using improve_test::at;
using improve_test::edge_star;
using improve_test::expect_valid;
using improve_test::kuhn_box;
using improve_test::regular_ring;

TEST(TetTopology, NeighboursAcrossFaces) {
  const TetMesh mesh = edge_star(regular_ring(3, 1.0));  // tets (0,1,2,3) (0,1,3,4) (0,1,4,2)
  const TetTopology topology(mesh);
  EXPECT_EQ(topology.live_count(), 3u);
  // Tet 0 = (0, 1, 2, 3): across the face opposite corner 2 (vertex 2) lies tet 1 (0, 1, 3, 4);
  // opposite corner 3 lies tet 2; the faces opposite vertices 0 and 1 are on the hull.
  EXPECT_EQ(topology.neighbour(0, 2), 1);
  EXPECT_EQ(topology.neighbour(0, 3), 2);
  EXPECT_EQ(topology.neighbour(0, 0), kNoTet);
  EXPECT_EQ(topology.neighbour(0, 1), kNoTet);
  EXPECT_TRUE(topology.interior_face(0, 2));
  EXPECT_FALSE(topology.interior_face(0, 0));
}

TEST(TetTopology, StarHasEveryIncidentTetOnce) {
  const TetMesh mesh = kuhn_box(3, 3, 3, 0.0, 1);
  const TetTopology topology(mesh);
  std::vector<int32_t> star;
  for (int32_t v = 0; v < static_cast<int32_t>(mesh.vertices.size()); ++v) {
    topology.star(v, star);
    std::vector<int32_t> expected;
    for (std::size_t t = 0; t < mesh.tets.size(); ++t)
      if (std::find(mesh.tets[t].begin(), mesh.tets[t].end(), v) != mesh.tets[t].end()) expected.push_back(static_cast<int32_t>(t));
    std::sort(star.begin(), star.end());
    EXPECT_EQ(star, expected) << "vertex " << v;
  }
}

// Stars past the 128 tets where the star's seen-set turns to a linear search (a ring of n tets
// around the edge (0, 1): vertex 0's star is every tet), each tet once, in breadth-first order
// from tet_of (both ways around the ring, so consecutive tets are neighbours of earlier ones).
TEST(TetTopology, LargeStarsHaveEveryTetOnce) {
  for (const int n : {3, 127, 128, 129, 130, 300}) {
    const TetMesh mesh = edge_star(regular_ring(n, 1.0));
    const TetTopology topology(mesh);
    std::vector<int32_t> star;
    topology.star(0, star);
    ASSERT_EQ(star.size(), static_cast<std::size_t>(n)) << n;
    EXPECT_EQ(star.front(), topology.tet_of(0));
    std::vector<int32_t> sorted = star;
    std::sort(sorted.begin(), sorted.end());
    for (int t = 0; t < n; ++t) EXPECT_EQ(sorted[static_cast<std::size_t>(t)], t) << n;
    for (std::size_t i = 1; i < star.size(); ++i) {
      bool next_to_earlier = false;
      for (std::size_t j = 0; j < i; ++j)
        for (int k = 0; k < 4; ++k)
          next_to_earlier = next_to_earlier || topology.neighbour(star[j], k) == star[i];
      EXPECT_TRUE(next_to_earlier) << n << " " << i;
    }
  }
}

TEST(TetTopology, ClosedRingInOrder) {
  TetMesh mesh = edge_star(regular_ring(5, 1.0));
  const TetTopology topology(mesh);
  EdgeRing ring;
  topology.ring(0, 1, 3, ring);
  EXPECT_EQ(ring.kind, RingKind::closed);
  ASSERT_EQ(ring.tets.size(), 5u);
  ASSERT_EQ(ring.apexes.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    const Vec3& a = mesh.vertices[0];
    const Vec3& b = mesh.vertices[1];
    EXPECT_GT(signed_volume6(a, b, mesh.vertices[at(ring.apexes[i])], mesh.vertices[at(ring.apexes[(i + 1) % 5])]), 0.0);
    const Tet& t = mesh.tets[at(ring.tets[i])];
    EXPECT_NE(std::find(t.begin(), t.end(), ring.apexes[i]), t.end());
    EXPECT_NE(std::find(t.begin(), t.end(), ring.apexes[(i + 1) % 5]), t.end());
  }
  // The same ring from the other direction of the edge turns the other way.
  topology.ring(1, 0, 0, ring);
  EXPECT_EQ(ring.kind, RingKind::closed);
  EXPECT_GT(signed_volume6(mesh.vertices[1], mesh.vertices[0], mesh.vertices[at(ring.apexes[0])],
                           mesh.vertices[at(ring.apexes[1])]),
            0.0);
}

TEST(TetTopology, OpenRingFromHullFaceToHullFace) {
  TetMesh mesh = edge_star(regular_ring(6, 1.0));
  mesh.tets.erase(mesh.tets.begin() + 2);  // (0, 1, 4, 5) gone: the edge is on the hull now
  mesh.tet_region.pop_back();
  const TetTopology topology(mesh);
  EdgeRing ring;
  for (int32_t start = 0; start < 5; ++start) {
    topology.ring(0, 1, start, ring);
    EXPECT_EQ(ring.kind, RingKind::open);
    ASSERT_EQ(ring.tets.size(), 5u);
    ASSERT_EQ(ring.apexes.size(), 6u);
    EXPECT_EQ(ring.apexes.front(), 5);  // vertex of ring position 3: the hull face (0, 1, 5)
    EXPECT_EQ(ring.apexes.back(), 4);   // ... and (0, 1, 4)
    for (std::size_t i = 0; i + 1 < 6; ++i)
      EXPECT_GT(signed_volume6(mesh.vertices[0], mesh.vertices[1], mesh.vertices[at(ring.apexes[i])],
                               mesh.vertices[at(ring.apexes[i + 1])]),
                0.0);
  }
}

TEST(TetTopology, RingAcrossTwoLabelsIsAnInterface) {
  TetMesh mesh = edge_star(regular_ring(4, 1.0));
  mesh.tet_region = {1, 1, 2, 2};
  const TetTopology topology(mesh);
  EdgeRing ring;
  topology.ring(0, 1, 0, ring);
  EXPECT_EQ(ring.kind, RingKind::interface);
  EXPECT_FALSE(topology.interior_face(0, 3));  // tets 0 and 3 have labels 1 and 2
}

TEST(TetTopology, ReplaceDoesAThreeTwoFlip) {
  TetMesh mesh = edge_star(regular_ring(3, 1.0));
  mesh.int_cell_data.push_back({"level", {4, 7, 5}});
  TetTopology topology(mesh);
  // The ring triangle (2, 3, 4) with the edge's ends: (r0, r1, r2, top) and (r0, r2, r1, bottom).
  const std::vector<Tet> added{{2, 3, 4, 1}, {2, 4, 3, 0}};
  const std::vector<int32_t> removed{0, 1, 2};
  const std::vector<int32_t> slots = topology.replace(removed, added, 1);
  EXPECT_EQ(slots.size(), 2u);
  EXPECT_EQ(topology.live_count(), 2u);
  TetMesh out = mesh;
  topology.write_to(out);
  ASSERT_EQ(out.tets.size(), 2u);
  expect_valid(out);
  EXPECT_NEAR(improve_test::total_volume(out), improve_test::total_volume(mesh), 1e-12);
  EXPECT_EQ(improve_test::hull_faces(out).size(), 6u);
  ASSERT_EQ(out.int_cell_data.size(), 1u);
  EXPECT_EQ(out.int_cell_data[0].second, (std::vector<int32_t>{7, 7}));  // the largest of the removed
  // Adjacency: the two new tets face each other across (2, 3, 4).
  EXPECT_TRUE(topology.interior_face(slots[0], 3));
  EXPECT_EQ(topology.tet_with_edge(0, 1), kNoTet);
  EXPECT_NE(topology.tet_with_edge(2, 4), kNoTet);
}

TEST(TetTopology, ReplaceRefusesWhatDoesNotTileTheCavity) {
  const TetMesh mesh = edge_star(regular_ring(3, 1.0));
  {
    TetTopology topology(mesh);
    const std::vector<Tet> added{{2, 3, 4, 1}};  // half of it
    EXPECT_THROW(topology.replace(std::vector<int32_t>{0, 1, 2}, added, 1), std::logic_error);
  }
  {
    TetTopology topology(mesh);
    const std::vector<Tet> added{{2, 3, 4, 1}, {2, 4, 3, 0}};
    EXPECT_THROW(topology.replace(std::vector<int32_t>{0, 1}, added, 1), std::logic_error);  // tet 2 left
  }
}

TEST(TetTopology, RejectsNonConformingInput) {
  TetMesh mesh = edge_star(regular_ring(3, 1.0));
  mesh.vertices.push_back({0, 0, 3});
  mesh.tets.push_back({0, 1, 3, 5});  // a third tet on face (0, 1, 3)
  mesh.tet_region.push_back(1);
  EXPECT_THROW(TetTopology{mesh}, InvalidInput);
  TetMesh bad = edge_star(regular_ring(3, 1.0));
  bad.tets[0][0] = 99;
  EXPECT_THROW(TetTopology{bad}, InvalidInput);
}

// face_pairs against a quadratic search over all faces, on a jittered Kuhn box (every face
// of every tet either glued to exactly one other or on the hull).
// The stage's arrays grow by an eighth when full (push_back would double them), keep their
// values, and never move when there is room.
TEST(ImproveGrowth, AnEighthMoreWhenFull) {
  std::vector<int32_t> values(8000);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = static_cast<int32_t>(i);
  values.shrink_to_fit();
  append(values, int32_t{-1});
  EXPECT_EQ(values.capacity(), 8000u + 1000u + 64u);
  EXPECT_EQ(values.size(), 8001u);
  EXPECT_EQ(values[7999], 7999);
  EXPECT_EQ(values.back(), -1);
  const int32_t* data = values.data();
  grow_to(values, 9000, int32_t{7});  // within the room: no move
  EXPECT_EQ(values.data(), data);
  EXPECT_EQ(values.back(), 7);
  grow_to(values, 20000, int32_t{3});  // more than an eighth: exactly what is asked
  EXPECT_EQ(values.capacity(), 20000u);
  EXPECT_EQ(values[8000], -1);
}

TEST(FacePairs, EqualsTheQuadraticMatching) {
  const TetMesh mesh = kuhn_box(3, 4, 2, 0.1, 7);
  const FacePairs pairs = face_pairs(mesh.tets, mesh.vertices.size());
  ASSERT_EQ(pairs.partner.size(), 4 * mesh.tets.size());
  EXPECT_EQ(pairs.overfull_slot, -1);
  std::size_t glued = 0;
  for (std::size_t s = 0; s < pairs.partner.size(); ++s) {
    const Face f = face_of(mesh.tets[s / 4], static_cast<int>(s % 4));
    int32_t expected = -1;
    for (std::size_t o = 0; o < pairs.partner.size(); ++o)
      if (o / 4 != s / 4 && face_of(mesh.tets[o / 4], static_cast<int>(o % 4)) == f) expected = static_cast<int32_t>(o);
    EXPECT_EQ(pairs.partner[s], expected) << "slot " << s;
    glued += expected >= 0 ? 1 : 0;
  }
  // A 3 x 4 x 2 box of 6-tet cubes: 24 cubes, 2 * (12 + 6 + 8) = 52 hull squares of 2 faces.
  EXPECT_EQ(pairs.partner.size() - glued, 104u);
  EXPECT_TRUE(face_pairs({}, 0).partner.empty());
}

TEST(FacePairs, NamesAFaceOfThreeTets) {
  TetMesh mesh = edge_star(regular_ring(3, 1.0));
  mesh.vertices.push_back({0, 0, 3});
  mesh.tets.push_back({0, 1, 3, 5});  // a third tet on face (0, 1, 3)
  const FacePairs pairs = face_pairs(mesh.tets, mesh.vertices.size());
  ASSERT_GE(pairs.overfull_slot, 0);
  const auto slot = static_cast<std::size_t>(pairs.overfull_slot);
  EXPECT_EQ(face_of(mesh.tets[slot / 4], static_cast<int>(slot % 4)), (Face{0, 1, 3}));
}

}  // namespace
}  // namespace tetpress::improve_detail
