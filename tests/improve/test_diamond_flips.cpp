// Tests of the diamond flips of the grid: a hand-made four-tet diamond (the spine of a cube
// face, the two cube centres its apexes) and uniform BMT grids at the three level shapes.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <iostream>

#include "improve_support.hpp"
#include "tetpress/bmt.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/improve.hpp"
#include "tetpress/quality.hpp"

namespace tetpress {
namespace {

using improve_test::at;
using improve_test::expect_valid;
using improve_test::hull_faces;
using improve_test::total_volume;

Tet positive(const std::vector<Vec3>& x, Tet t) {
  if (signed_volume6(x[at(t[0])], x[at(t[1])], x[at(t[2])], x[at(t[3])]) < 0) std::swap(t[0], t[1]);
  return t;
}

// The diamond around the face diagonal (0,0,0)-(1,1,0): the ring (1,0,0), the centre above,
// (0,1,0), the centre below; every tet at level 1, label 1.
TetMesh hand_made_diamond() {
  TetMesh m;
  m.vertices = {{0, 0, 0}, {1, 1, 0}, {1, 0, 0}, {0.5, 0.5, 0.5}, {0, 1, 0}, {0.5, 0.5, -0.5}};
  for (int i = 0; i < 4; ++i) m.tets.push_back(positive(m.vertices, {0, 1, 2 + i, 2 + (i + 1) % 4}));
  m.tet_region.assign(4, 1);
  m.int_cell_data.emplace_back("level", std::vector<int32_t>(4, 1));
  return m;
}

bool has_edge(const Tet& t, int32_t a, int32_t b) {
  return std::find(t.begin(), t.end(), a) != t.end() && std::find(t.begin(), t.end(), b) != t.end();
}

TEST(DiamondFlips, HandMadeDiamondBecomesBodyCentredCubic) {
  TetMesh m = hand_made_diamond();
  for (const Tet& t : m.tets) {
    const TetQuality q = tet_quality(m.vertices[at(t[0])], m.vertices[at(t[1])], m.vertices[at(t[2])], m.vertices[at(t[3])]);
    EXPECT_NEAR(q.min_dihedral_deg, 45.0, 1e-9);
    EXPECT_NEAR(q.max_dihedral_deg, 120.0, 1e-9);
  }
  const DiamondFlipStats s = flip_diamonds(m, 1);
  EXPECT_EQ(s.diamonds, 1);
  EXPECT_EQ(s.flipped, 1);
  ASSERT_EQ(m.tets.size(), 4u);
  for (const Tet& t : m.tets) {
    // Every new tet has the centre-to-centre edge, none the old face diagonal.
    EXPECT_TRUE(has_edge(t, 3, 5));
    EXPECT_FALSE(has_edge(t, 0, 1));
    const TetQuality q = tet_quality(m.vertices[at(t[0])], m.vertices[at(t[1])], m.vertices[at(t[2])], m.vertices[at(t[3])]);
    EXPECT_GT(q.volume6, 0.0);
    EXPECT_NEAR(q.min_dihedral_deg, 60.0, 1e-9);
    EXPECT_NEAR(q.max_dihedral_deg, 90.0, 1e-9);
  }
  EXPECT_NEAR(total_volume(m), 1.0 / 3.0, 1e-12);  // two pyramids of height 1/2 on a unit square
  // The new tets have two longest edges (a tie): no diamond any more.
  const TetMesh once = m;
  EXPECT_EQ(flip_diamonds(m, 1).diamonds, 0);
  EXPECT_EQ(m.tets, once.tets);
}

TEST(DiamondFlips, LeavesOtherLevelsLabelsAndOpenRings) {
  {
    TetMesh m = hand_made_diamond();
    EXPECT_EQ(flip_diamonds(m, 2).diamonds, 0);  // the tets are at level 1
    EXPECT_EQ(m.tets, hand_made_diamond().tets);
    EXPECT_EQ(flip_diamonds(m, -1).flipped, 1);  // any level
  }
  {
    TetMesh m = hand_made_diamond();
    m.tet_region[2] = 2;  // an interface through the diamond
    EXPECT_EQ(flip_diamonds(m).diamonds, 0);
    EXPECT_EQ(m.tets, hand_made_diamond().tets);
  }
  {
    TetMesh m = hand_made_diamond();
    m.int_cell_data[0].second[3] = 4;  // not one level
    EXPECT_EQ(flip_diamonds(m).diamonds, 0);
  }
  {
    TetMesh m = hand_made_diamond();
    m.tets.pop_back();  // three tets: the ring is open (the diamond on a hull)
    m.tet_region.pop_back();
    m.int_cell_data[0].second.pop_back();
    EXPECT_EQ(flip_diamonds(m).diamonds, 0);
  }
  {
    // The flip raises the worst quality q from 30 (the 120 degree angle) to 45 (the 90 degree
    // one): asked for a larger gain, it is not made.
    TetMesh m = hand_made_diamond();
    ImproveParams params;
    params.min_improvement_deg = 15.5;
    DiamondFlipStats s = flip_diamonds(m, -1, params);
    EXPECT_EQ(s.diamonds, 1);
    EXPECT_EQ(s.flipped, 0);
    EXPECT_EQ(m.tets, hand_made_diamond().tets);
    params.min_improvement_deg = 14.5;
    s = flip_diamonds(m, -1, params);
    EXPECT_EQ(s.flipped, 1);
  }
}

TEST(DiamondFlips, NewEdgeVetoLeavesTheDiamond) {
  TetMesh m = hand_made_diamond();
  std::vector<std::pair<int32_t, int32_t>> asked;
  DiamondFlipStats s = flip_diamonds(m, 1, {}, [&](int32_t p, int32_t q) {
    asked.emplace_back(std::min(p, q), std::max(p, q));
    return false;
  });
  EXPECT_EQ(s.diamonds, 1);
  EXPECT_EQ(s.flipped, 0);
  EXPECT_EQ(m.tets, hand_made_diamond().tets);
  // Only the improving diagonal is asked: the centres (the other diagonal gives the same shapes).
  EXPECT_EQ(asked, (std::vector<std::pair<int32_t, int32_t>>{{3, 5}}));
  s = flip_diamonds(m, 1, {}, [](int32_t, int32_t) { return true; });
  EXPECT_EQ(s.flipped, 1);
}

TEST(DiamondFlips, NoFlipWhereTheNewTetsWouldOverlap) {
  // A ring bent so that the better diagonal (q 3.1 -> 8.8 degrees) passes beside the spine: its
  // four tets, each positive on its own, overlap (total volume 0.48 -> 0.67, in 6V units).
  TetMesh m;
  m.vertices = {{0, 0, 0}, {1, 1, 0}, {0.6, 0.2098, -0.3067}, {0.788, 0.8881, -0.1308}, {-0.0522, 0.4446, -0.0262},
                {0.8147, 0.0181, 0.1262}};
  for (int i = 0; i < 4; ++i) m.tets.push_back(positive(m.vertices, {0, 1, 2 + i, 2 + (i + 1) % 4}));
  m.tet_region.assign(4, 1);
  const double volume = total_volume(m);
  const DiamondFlipStats s = flip_diamonds(m);
  EXPECT_EQ(s.diamonds, 1);
  expect_valid(m);
  EXPECT_NEAR(total_volume(m), volume, 1e-12);
}

TEST(DiamondFlips, RejectsBadInput) {
  TetMesh m = hand_made_diamond();
  m.tet_region.pop_back();
  EXPECT_THROW(flip_diamonds(m), InvalidInput);
  m = hand_made_diamond();
  m.tets[0][0] = 17;
  EXPECT_THROW(flip_diamonds(m), InvalidInput);
  m = hand_made_diamond();
  m.int_cell_data.clear();
  EXPECT_THROW(flip_diamonds(m, 1), InvalidInput);
  EXPECT_NO_THROW(flip_diamonds(m, -1));
}

TetMesh uniform_grid(int level) {
  Box3 box;
  box.extend(Vec3{0, 0, 0});
  box.extend(Vec3{1, 1, 1});
  const BmtParams params{0.5, level, level};
  return extract_bmt_mesh(build_bmt(box, params, [](const Vec3&, double) { return false; }));
}

// Faces shared by one tet must lie on the grid's box; every other face by exactly two.
void expect_conforming_box(const TetMesh& m) {
  Box3 box;
  for (const Vec3& p : m.vertices) box.extend(p);
  for (const auto& [f, label] : hull_faces(m)) {  // (it checks that no face has three tets)
    bool on_box = false;
    for (int axis = 0; axis < 3; ++axis)
      for (const double side : {box.min[axis], box.max[axis]})
        on_box = on_box || (m.vertices[at(f[0])][axis] == side && m.vertices[at(f[1])][axis] == side &&
                            m.vertices[at(f[2])][axis] == side);
    EXPECT_TRUE(on_box);
  }
}

TEST(DiamondFlips, UniformGridOfTheFaceDiagonalLevelBecomesBodyCentredCubic) {
  TetMesh m = uniform_grid(4);  // 4 = 1 mod 3: the tets of every cube have 45..120 degrees
  const double volume = total_volume(m);
  const DiamondFlipStats s = flip_diamonds(m, 4);
  EXPECT_GT(s.diamonds, 0);
  EXPECT_EQ(s.flipped, s.diamonds);
  expect_conforming_box(m);
  EXPECT_NEAR(total_volume(m), volume, 1e-12 * volume);
  // What is left at 120 degrees lies in the diamonds the box cuts (two tets each).
  int64_t bcc = 0, left = 0;
  for (const Tet& t : m.tets) {
    const TetQuality q = tet_quality(m.vertices[at(t[0])], m.vertices[at(t[1])], m.vertices[at(t[2])], m.vertices[at(t[3])]);
    EXPECT_GT(q.volume6, 0.0);
    if (q.max_dihedral_deg < 90.0 + 1e-9) {
      EXPECT_NEAR(q.min_dihedral_deg, 60.0, 1e-9);
      ++bcc;
    } else {
      EXPECT_NEAR(q.max_dihedral_deg, 120.0, 1e-9);
      ++left;
    }
  }
  EXPECT_EQ(bcc, 4 * s.flipped);
  EXPECT_LT(left, bcc / 2);
}

// Jittered interior vertices: some rings are no longer convex where the better diagonal runs.
// Every flip made must still fill its diamond: positive tets, conforming, the same volume.
TEST(DiamondFlips, JitteredGridStaysAValidMesh) {
  int ran = 0;
  for (const double jitter : {0.1, 0.2, 0.3}) {
    TetMesh m = uniform_grid(4);
    Box3 box;
    for (const Vec3& p : m.vertices) box.extend(p);
    const double spacing = 0.5 / 4;  // the coarse cell over 2^(4/3) ~ the finest vertex spacing, roughly
    uint64_t state = 12345;
    const auto next = [&] {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      return static_cast<double>(state >> 11) / static_cast<double>(uint64_t{1} << 53) - 0.5;
    };
    std::vector<Vec3> jittered = m.vertices;
    for (Vec3& p : jittered) {
      bool inner = true;
      for (int axis = 0; axis < 3; ++axis) inner = inner && p[axis] != box.min[axis] && p[axis] != box.max[axis];
      if (inner) p = p + Vec3{next(), next(), next()} * (2 * jitter * spacing);
    }
    // Keep only a jitter that leaves every tet positive.
    bool valid = true;
    for (const Tet& t : m.tets) valid = valid && signed_volume6(jittered[at(t[0])], jittered[at(t[1])], jittered[at(t[2])], jittered[at(t[3])]) > 0;
    if (!valid) continue;
    ++ran;
    m.vertices = jittered;
    const double volume = total_volume(m);
    const DiamondFlipStats s = flip_diamonds(m, -1);
    EXPECT_GT(s.flipped, 0) << jitter;
    expect_conforming_box(m);
    expect_valid(m);
    EXPECT_NEAR(total_volume(m), volume, 1e-9 * volume) << jitter;
    std::cout << "jitter " << jitter << ": " << s.flipped << " of " << s.diamonds << " diamonds flipped\n";
  }
  EXPECT_GE(ran, 1);
}

TEST(DiamondFlips, OtherLevelShapesHaveNoFourTetDiamonds) {
  for (const int level : {3, 5}) {
    TetMesh m = uniform_grid(level);
    const auto before = m.tets;
    EXPECT_EQ(flip_diamonds(m, level).diamonds, 0) << level;
    EXPECT_EQ(m.tets, before);
  }
}

TEST(DiamondFlips, SameTetsForAnyThreadCount) {
  TetMesh one = uniform_grid(7);
  TetMesh many = one;
  {
    const tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
    flip_diamonds(one, 7);
  }
  flip_diamonds(many, 7);
  EXPECT_EQ(one.tets, many.tets);
}

}  // namespace
}  // namespace tetpress
