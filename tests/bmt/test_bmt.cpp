// Tests of the BMT grid: hand-checked counts, conformity, volumes, angles and shapes,
// gradation, the criterion at every leaf, diamonds, determinism, nesting; sphere and spot.obj.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include "bmt/bmt_support.hpp"
#include "tetpress/bmt.hpp"
#include "tetpress/errors.hpp"

namespace tetpress {
namespace {

uint64_t key(const LatticePoint& p) {
  return static_cast<uint64_t>(p[0]) | (static_cast<uint64_t>(p[1]) << 21) |
         (static_cast<uint64_t>(p[2]) << 42);
}

BmtCriterion sphere_criterion(const Vec3& c, double radius) {
  return [c, radius](const Vec3& p, double r) { return std::abs(norm(p - c) - radius) <= r; };
}

// Every face of the mesh shared by two tets or lying on the domain boundary (which the
// boundary faces cover exactly); no vertex at the midpoint of a leaf edge; volumes add up.
void expect_conforming(const BmtGrid& grid, const TetMesh& mesh, const std::vector<LatticePoint>& lat) {
  ASSERT_EQ(lat.size(), mesh.vertices.size());
  for (std::size_t i = 0; i < lat.size(); ++i) ASSERT_EQ(grid.position(lat[i]), mesh.vertices[i]);
  const Box3 dom = grid.domain();
  const Vec3 ds = dom.size();
  const int32_t side = grid.cube_side();
  const LatticePoint top = {grid.cells[0] * side, grid.cells[1] * side, grid.cells[2] * side};

  std::vector<std::array<int32_t, 3>> faces;
  faces.reserve(4 * mesh.tets.size());
  double volume = 0.0;
  std::unordered_set<uint64_t> vertex_keys;
  for (const auto& p : lat) vertex_keys.insert(key(p));
  for (const Tet& t : mesh.tets) {
    const auto& v = mesh.vertices;
    const double v6 = signed_volume6(v[t[0]], v[t[1]], v[t[2]], v[t[3]]);
    ASSERT_GT(v6, 0.0);
    volume += v6 / 6.0;
    for (int i = 0; i < 4; ++i) {
      std::array<int32_t, 3> f = {t[(i + 1) % 4], t[(i + 2) % 4], t[(i + 3) % 4]};
      std::sort(f.begin(), f.end());
      faces.push_back(f);
      for (int j = i + 1; j < 4; ++j) {
        const LatticePoint& a = lat[static_cast<std::size_t>(t[i])];
        const LatticePoint& b = lat[static_cast<std::size_t>(t[j])];
        if ((a[0] + b[0]) % 2 == 0 && (a[1] + b[1]) % 2 == 0 && (a[2] + b[2]) % 2 == 0) {
          const LatticePoint m = {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2};
          ASSERT_FALSE(vertex_keys.count(key(m))) << "hanging vertex";
        }
      }
    }
  }
  const double box_volume = ds.x * ds.y * ds.z;
  EXPECT_NEAR(volume, box_volume, 1e-12 * box_volume);

  std::sort(faces.begin(), faces.end());
  double boundary_area = 0.0;
  for (std::size_t i = 0; i < faces.size();) {
    std::size_t j = i;
    while (j < faces.size() && faces[j] == faces[i]) ++j;
    ASSERT_LE(j - i, 2u) << "face shared by more than two tets";
    if (j - i == 1) {
      bool on_box_face = false;
      for (std::size_t a = 0; a < 3; ++a) {
        for (const int32_t plane : {0, top[a]}) {
          bool all = true;
          for (const int32_t vi : faces[i]) all = all && lat[static_cast<std::size_t>(vi)][a] == plane;
          on_box_face = on_box_face || all;
        }
      }
      ASSERT_TRUE(on_box_face) << "a boundary face inside the box";
      const auto& f = faces[i];
      boundary_area += 0.5 * norm(triangle_area_vector(mesh.vertices[f[0]], mesh.vertices[f[1]],
                                                       mesh.vertices[f[2]]));
    }
    i = j;
  }
  const double box_area = 2.0 * (ds.x * ds.y + ds.y * ds.z + ds.z * ds.x);
  EXPECT_NEAR(boundary_area, box_area, 1e-12 * box_area);
}

// Dihedral angles in {45, 60, 90, 120} degrees; at most 3 shapes up to similarity.
void expect_three_shapes(const TetMesh& mesh) {
  std::set<std::array<long, 6>> shapes;
  for (const Tet& t : mesh.tets) {
    std::array<Vec3, 4> p;
    for (int i = 0; i < 4; ++i) p[static_cast<std::size_t>(i)] = mesh.vertices[t[i]];
    std::array<double, 6> len{};
    int e = 0;
    for (int i = 0; i < 4; ++i) {
      for (int j = i + 1; j < 4; ++j) {
        len[static_cast<std::size_t>(e++)] = norm(p[static_cast<std::size_t>(i)] - p[static_cast<std::size_t>(j)]);
        // Dihedral angle at edge ij between the faces containing it.
        int others[2], n = 0;
        for (int m = 0; m < 4; ++m) {
          if (m != i && m != j) others[n++] = m;
        }
        const Vec3 a = p[static_cast<std::size_t>(i)], b = p[static_cast<std::size_t>(j)];
        const Vec3 axis = normalized(b - a);
        Vec3 u = p[static_cast<std::size_t>(others[0])] - a;
        Vec3 w = p[static_cast<std::size_t>(others[1])] - a;
        u = u - dot(u, axis) * axis;
        w = w - dot(w, axis) * axis;
        const double angle = std::acos(std::clamp(dot(normalized(u), normalized(w)), -1.0, 1.0)) *
                             180.0 / std::numbers::pi;
        bool ok = false;
        for (const double allowed : {45.0, 60.0, 90.0, 120.0}) ok = ok || std::abs(angle - allowed) < 1e-9;
        ASSERT_TRUE(ok) << "dihedral angle " << angle;
      }
    }
    std::sort(len.begin(), len.end());
    std::array<long, 6> sig{};
    for (std::size_t i = 0; i < 6; ++i) sig[i] = std::lround(1e6 * len[i] / len[5]);
    shapes.insert(sig);
  }
  EXPECT_LE(shapes.size(), 3u);
}

// Gradual transitions: face-adjacent leaves differ by at most one level. Across a leaf's
// refinement edge no tet is finer than the leaf (coarser ones occur: up to 3 levels measured,
// where a diamond is only partly present, so the edge bound of DESIGN §4 holds per face).
void expect_graded(const BmtGrid& grid) {
  std::vector<BmtTet> leaves;
  for_each_bmt_tet(grid, -1, [&](const BmtTet& t, bool leaf) {
    if (leaf) leaves.push_back(t);
  });
  struct PairHash {
    std::size_t operator()(const std::pair<uint64_t, uint64_t>& p) const {
      return std::hash<uint64_t>()(p.first * 0x9E3779B97F4A7C15ull ^ p.second);
    }
  };
  std::unordered_map<std::pair<uint64_t, uint64_t>, int, PairHash> finest_at_edge;
  auto edge_key = [](const LatticePoint& a, const LatticePoint& b) {
    const uint64_t ka = key(a), kb = key(b);
    return std::pair<uint64_t, uint64_t>(std::min(ka, kb), std::max(ka, kb));
  };
  std::vector<std::pair<std::array<uint64_t, 3>, int>> faces;
  for (const BmtTet& t : leaves) {
    for (int i = 0; i < 4; ++i) {
      for (int j = i + 1; j < 4; ++j) {
        int& l = finest_at_edge.try_emplace(edge_key(t.v[i], t.v[j]), t.level).first->second;
        l = std::max(l, t.level);
      }
      std::array<uint64_t, 3> f{};
      for (int j = 0, n = 0; j < 4; ++j) {
        if (j != i) f[static_cast<std::size_t>(n++)] = key(t.v[j]);
      }
      std::sort(f.begin(), f.end());
      faces.emplace_back(f, t.level);
    }
  }
  for (const BmtTet& t : leaves) {
    ASSERT_EQ(finest_at_edge.at(edge_key(t.v[0], t.v[static_cast<std::size_t>(t.tag())])), t.level);
  }
  std::sort(faces.begin(), faces.end());
  for (std::size_t i = 0; i + 1 < faces.size(); ++i) {
    if (faces[i].first == faces[i + 1].first) {
      ASSERT_LE(std::abs(faces[i].second - faces[i + 1].second), 1) << "face neighbours 2+ levels apart";
    }
  }
}

// Leaves below max level fail the criterion; every split diamond was wanted by one of its
// tets (criterion or min level) or is a parent of a split diamond.
void expect_criterion(const BmtGrid& grid, const BmtParams& params, const BmtCriterion& criterion) {
  std::unordered_set<uint64_t> wanted, needed, internal;
  std::vector<double> mean_edge;
  for (int l = 0; l <= params.max_level; ++l) mean_edge.push_back(bmt_mean_edge_length(grid.coarse_cell, l));
  for_each_bmt_tet(grid, -1, [&](const BmtTet& t, bool leaf) {
    Vec3 c;
    for (const auto& v : t.v) c += 0.25 * grid.position(v);
    if (leaf) {
      EXPECT_GE(t.level, params.min_level);
      if (t.level < params.max_level) {
        EXPECT_FALSE(criterion(c, mean_edge[static_cast<std::size_t>(t.level)]));
      }
      return;
    }
    ASSERT_LT(t.level, params.max_level);
    const uint64_t z = key(t.refinement_midpoint());
    internal.insert(z);
    if (t.level < params.min_level || criterion(c, mean_edge[static_cast<std::size_t>(t.level)])) wanted.insert(z);
    if (t.level > 0) {
      const int tag = t.tag();
      needed.insert(key(t.v[static_cast<std::size_t>(tag == 3 ? 1 : tag + 1)]));
    }
  });
  EXPECT_EQ(internal.size(), grid.split_count());
  for (const LatticePoint& z : grid.split_diamonds()) {
    EXPECT_TRUE(internal.count(key(z)));
    EXPECT_TRUE(wanted.count(key(z)) || needed.count(key(z))) << "diamond split for no reason";
  }
}

// The tets the lattice formula gives for each split diamond are those of the hierarchy.
void expect_diamonds_match(const BmtGrid& grid) {
  std::map<uint64_t, std::set<std::array<uint64_t, 4>>> from_tree;
  auto sorted_keys = [](const BmtTet& t) {
    std::array<uint64_t, 4> k = {key(t.v[0]), key(t.v[1]), key(t.v[2]), key(t.v[3])};
    std::sort(k.begin(), k.end());
    return k;
  };
  for_each_bmt_tet(grid, -1, [&](const BmtTet& t, bool leaf) {
    if (!leaf) from_tree[key(t.refinement_midpoint())].insert(sorted_keys(t));
  });
  std::map<std::pair<std::size_t, std::size_t>, int> classes;  // (tets, parents) of interior ones
  for (const LatticePoint& z : grid.split_diamonds()) {
    const auto tets = bmt_diamond_tets(grid, z);
    std::set<std::array<uint64_t, 4>> from_formula;
    for (const BmtTet& t : tets) {
      EXPECT_EQ(t.refinement_midpoint(), z);
      EXPECT_EQ(t.level, bmt_diamond_level(grid, z));
      from_formula.insert(sorted_keys(t));
    }
    ASSERT_EQ(from_formula, from_tree[key(z)]);
    const auto parents = bmt_diamond_parents(grid, z);
    for (const auto& p : parents) {
      EXPECT_TRUE(grid.is_split(p));
      EXPECT_EQ(bmt_diamond_level(grid, p) + 1, bmt_diamond_level(grid, z));
    }
    if (bmt_diamond_level(grid, z) > 0) ++classes[{tets.size(), parents.size()}];
  }
  // Away from the box boundary: 6 tets with 3 parents, 4 with 2, 8 with 4.
  for (const auto& [shape, count] : classes) {
    const bool interior = shape == std::make_pair<std::size_t, std::size_t>(6, 3) ||
                          shape == std::make_pair<std::size_t, std::size_t>(4, 2) ||
                          shape == std::make_pair<std::size_t, std::size_t>(8, 4);
    const bool boundary = shape.first < 8 && shape.second < 4;
    EXPECT_TRUE(interior || boundary) << shape.first << " tets, " << shape.second << " parents";
    (void)count;
  }
}

void expect_all(const BmtGrid& grid, const BmtParams& params, const BmtCriterion& criterion) {
  const TetMesh mesh = extract_bmt_mesh(grid);
  expect_conforming(grid, mesh, bmt_vertex_lattice(grid));
  expect_three_shapes(mesh);
  expect_graded(grid);
  expect_criterion(grid, params, criterion);
  expect_diamonds_match(grid);
}

Box3 unit_box() {
  Box3 b;
  b.extend(Vec3{0, 0, 0});
  b.extend(Vec3{1, 1, 1});
  return b;
}

TEST(Bmt, UniformCountsByHand) {
  Box3 point;
  point.extend(Vec3{0.5, 0.5, 0.5});  // zero size: the two margin cells per axis remain
  for (const int level : {0, 1, 2, 3, 4, 6}) {
    const BmtParams params{1.0, level, level};
    const BmtGrid grid = build_bmt(point, params, [](const Vec3&, double) { return false; });
    EXPECT_EQ(grid.cells, (std::array<int32_t, 3>{2, 2, 2}));
    const TetMesh mesh = extract_bmt_mesh(grid);
    EXPECT_EQ(mesh.tets.size(), 48u << level) << level;
    const std::size_t expected_vertices[] = {27, 35, 71, 125, 0, 0, 729};
    if (level != 4) {
      EXPECT_EQ(mesh.vertices.size(), expected_vertices[level]);
    }
    ASSERT_EQ(mesh.int_cell_data.size(), 1u);
    EXPECT_EQ(mesh.int_cell_data[0].first, "level");
    for (const int32_t l : mesh.int_cell_data[0].second) EXPECT_EQ(l, level);
    EXPECT_EQ(mesh.tet_region, std::vector<int32_t>(mesh.tets.size(), 1));
    EXPECT_NEAR(grid.domain().min.x, -0.5, 1e-15);
    EXPECT_NEAR(grid.domain().max.z, 1.5, 1e-15);
    expect_all(grid, params, [](const Vec3&, double) { return false; });
  }
}

TEST(Bmt, LevelsAndEdgeLengths) {
  const double kuhn = (3.0 + 2.0 * std::sqrt(2.0) + std::sqrt(3.0)) / 6.0;
  EXPECT_NEAR(bmt_mean_edge_length(2.0, 0), 2.0 * kuhn, 1e-12);
  EXPECT_NEAR(bmt_mean_edge_length(2.0, 3), kuhn, 1e-12);
  EXPECT_NEAR(bmt_mean_edge_length(2.0, 1), 2.0 * (3.0 * std::sqrt(3.0) / 2.0 + 2.0 + std::sqrt(2.0)) / 6.0, 1e-12);
  for (int l = 0; l < 20; ++l) {
    EXPECT_GT(bmt_mean_edge_length(1.0, l), bmt_mean_edge_length(1.0, l + 1));
    EXPECT_EQ(bmt_level_for_edge_length(1.0, bmt_mean_edge_length(1.0, l)), l);
    EXPECT_EQ(bmt_level_for_edge_length(1.0, 0.999 * bmt_mean_edge_length(1.0, l)), l + 1);
  }
  EXPECT_NEAR(bmt_coarse_cell(unit_box(), BmtParams{}), 0.25, 1e-15);
  EXPECT_THROW(bmt_level_for_edge_length(1.0, 0.0), InvalidInput);
}

TEST(Bmt, RejectsBadInput) {
  const auto never = [](const Vec3&, double) { return false; };
  EXPECT_THROW(build_bmt(Box3{}, BmtParams{}, never), InvalidInput);
  EXPECT_THROW(build_bmt(unit_box(), BmtParams{0.0, 61, 0}, never), InvalidInput);
  EXPECT_THROW(build_bmt(unit_box(), BmtParams{0.0, 5, 6}, never), InvalidInput);
  EXPECT_THROW(build_bmt(unit_box(), BmtParams{0.0, -1, 0}, never), InvalidInput);
  // 6 cells of 2^20 lattice units do not fit in 21 bits; 6 cells of 2^18 do.
  EXPECT_THROW(build_bmt(unit_box(), BmtParams{0.0, 60, 0}, never), InvalidInput);
  EXPECT_NO_THROW(build_bmt(unit_box(), BmtParams{0.0, 54, 0}, never));
  EXPECT_THROW(build_bmt(unit_box(), BmtParams{1e-4, 3, 0}, never), InvalidInput);  // 1e12 cubes
  BmtGrid grid = build_bmt(unit_box(), BmtParams{0.0, 6, 0}, never);
  EXPECT_THROW(grid.split({4, 4, 4}), InvalidInput);       // a level-0 corner, no midpoint
  EXPECT_THROW(grid.split({-2, 2, 2}), InvalidInput);      // outside the lattice
  EXPECT_THROW(extract_bmt_mesh(grid, -2), InvalidInput);
}

TEST(Bmt, SingleSplitClosesByHand) {
  // One cube, all levels: splitting one finest diamond pulls in exactly its ancestors.
  Box3 point;
  point.extend(Vec3{0.5, 0.5, 0.5});
  BmtGrid grid = build_bmt(point, BmtParams{1.0, 3, 0}, [](const Vec3&, double) { return false; });
  ASSERT_EQ(grid.cube_side(), 2);
  ASSERT_EQ(grid.split_count(), 0u);
  // The axis edge (2,2,0)-(2,2,2) at the centre of the 2x2x2-cube block: class 2, level 2.
  EXPECT_EQ(bmt_diamond_level(grid, {2, 2, 1}), 2);
  EXPECT_EQ(bmt_diamond_tets(grid, {2, 2, 1}).size(), 8u);
  EXPECT_EQ(bmt_diamond_parents(grid, {2, 2, 1}).size(), 4u);
  std::vector<LatticePoint> added;
  grid.split({2, 2, 1}, &added);
  // Parents: 4 face centres (level 1), each needs its 2 cube centres (level 0): 4 cubes.
  EXPECT_EQ(added.size(), 1u + 4u + 4u);
  EXPECT_EQ(added.back(), (LatticePoint{2, 2, 1}));
  const TetMesh mesh = extract_bmt_mesh(grid);
  // 4 cubes split (+6 each), 4 face diamonds (+4 each), one edge diamond (+8).
  EXPECT_EQ(mesh.tets.size(), 48u + 24u + 16u + 8u);
  expect_conforming(grid, mesh, bmt_vertex_lattice(grid));
  expect_graded(grid);
  expect_diamonds_match(grid);
}

TEST(Bmt, SphereAdaptive) {
  const BmtParams params{0.0, 11, 2};
  const auto criterion = sphere_criterion(Vec3{0.5, 0.5, 0.5}, 0.4);
  const BmtGrid grid = build_bmt(unit_box(), params, criterion);
  EXPECT_EQ(grid.refined_level(), 11);
  expect_all(grid, params, criterion);
  const TetMesh mesh = extract_bmt_mesh(grid);
  EXPECT_GT(mesh.tets.size(), 20000u);
  // Finest tets hug the sphere.
  const auto& levels = mesh.int_cell_data[0].second;
  for (std::size_t i = 0; i < mesh.tets.size(); ++i) {
    if (levels[i] != 11) continue;
    Vec3 c;
    for (const int32_t v : mesh.tets[i]) c += 0.25 * mesh.vertices[static_cast<std::size_t>(v)];
    EXPECT_LT(std::abs(norm(c - Vec3{0.5, 0.5, 0.5}) - 0.4), 2.0 * bmt_mean_edge_length(grid.coarse_cell, 10));
  }
}

// Several resolutions from one hierarchy: a grid built at level 8 on the lattice of level 11,
// then refined to 11, is the grid built at 11 (same split set, same mesh); the coarse grid on
// the finer lattice gives the mesh of a plain level-8 build (the same positions).
TEST(Bmt, RefiningACoarseGridGivesTheFinerBuild) {
  const auto criterion = sphere_criterion(Vec3{0.45, 0.5, 0.55}, 0.3);
  const BmtParams coarse{0.0, 8, 1, 11};
  BmtGrid grid = build_bmt(unit_box(), coarse, criterion);
  const TetMesh plain_coarse = extract_bmt_mesh(build_bmt(unit_box(), BmtParams{0.0, 8, 1}, criterion));
  const TetMesh coarse_mesh = extract_bmt_mesh(grid);
  EXPECT_EQ(coarse_mesh.vertices, plain_coarse.vertices);
  EXPECT_EQ(coarse_mesh.tets, plain_coarse.tets);
  std::vector<double> fractions;
  refine_bmt(grid, BmtParams{0.0, 11, 1}, criterion, [&](double f) { fractions.push_back(f); });
  const BmtGrid fine = build_bmt(unit_box(), BmtParams{0.0, 11, 1}, criterion);
  EXPECT_EQ(grid.split_diamonds(), fine.split_diamonds());
  const TetMesh refined = extract_bmt_mesh(grid);
  const TetMesh built = extract_bmt_mesh(fine);
  EXPECT_EQ(refined.vertices, built.vertices);
  EXPECT_EQ(refined.tets, built.tets);
  EXPECT_GT(refined.tets.size(), 2 * coarse_mesh.tets.size());
  ASSERT_FALSE(fractions.empty());
  for (const double f : fractions) {
    EXPECT_GT(f, 0.0);
    EXPECT_LT(f, 1.0);
  }
  // Deeper than the lattice holds: refused.
  BmtGrid shallow = build_bmt(unit_box(), BmtParams{0.0, 6, 0}, criterion);
  EXPECT_THROW(refine_bmt(shallow, BmtParams{0.0, 11, 0}, criterion), InvalidInput);
}

TEST(Bmt, SameResultForOneAndTwoThreads) {
  const BmtParams params{0.0, 10, 0};
  const auto criterion = sphere_criterion(Vec3{0.3, 0.6, 0.5}, 0.35);
  TetMesh meshes[2];
  for (const int threads : {1, 2}) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    meshes[threads - 1] = extract_bmt_mesh(build_bmt(unit_box(), params, criterion));
  }
  EXPECT_EQ(meshes[0].vertices, meshes[1].vertices);
  EXPECT_EQ(meshes[0].tets, meshes[1].tets);
  EXPECT_EQ(meshes[0].int_cell_data, meshes[1].int_cell_data);
  EXPECT_GT(meshes[0].tets.size(), 1000u);
}

// build_bmt skips evaluating a leaf whose diamond is already wanted: it must still give the
// split set of the plain rounds (evaluate every leaf below max level, split what is wanted).
TEST(Bmt, SameSplitsAsEvaluatingEveryLeaf) {
  const BmtParams params{0.0, 9, 2};
  const auto criterion = sphere_criterion(Vec3{0.45, 0.55, 0.5}, 0.3);
  std::size_t calls = 0;
  const BmtCriterion counted = [&](const Vec3& p, double r) {
    ++calls;
    return criterion(p, r);
  };
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const BmtGrid built = build_bmt(unit_box(), params, counted);
  BmtGrid grid = build_bmt(unit_box(), BmtParams{0.0, 9, 0}, [](const Vec3&, double) { return false; });
  ASSERT_EQ(grid.split_count(), 0u);
  std::size_t evaluations = 0;  // each leaf once, as the plain rounds do (false stays false)
  std::set<std::array<LatticePoint, 4>> evaluated;
  for (;;) {
    std::set<std::array<int32_t, 3>> wanted;
    for_each_bmt_tet(grid, -1, [&](const BmtTet& t, bool is_leaf) {
      if (!is_leaf || t.level >= params.max_level) return;
      bool split = t.level < params.min_level;
      if (!split) {
        if (!evaluated.insert(t.v).second) return;
        ++evaluations;
        LatticePoint sum{0, 0, 0};
        for (const LatticePoint& p : t.v) {
          for (std::size_t a = 0; a < 3; ++a) sum[a] += p[a];
        }
        const Vec3 c = grid.origin + (0.25 * grid.unit) * Vec3{static_cast<double>(sum[0]), static_cast<double>(sum[1]), static_cast<double>(sum[2])};
        split = criterion(c, bmt_mean_edge_length(grid.coarse_cell, t.level));
      }
      if (split) wanted.insert(t.refinement_midpoint());
    });
    if (wanted.empty()) break;
    for (const auto& z : wanted) grid.split(z);
  }
  EXPECT_EQ(built.split_diamonds(), grid.split_diamonds());
  EXPECT_EQ(built.refined_level(), grid.refined_level());
  EXPECT_GT(grid.split_count(), 1000u);
  EXPECT_LT(calls, evaluations);  // fewer criterion calls than leaves evaluated
}

TEST(Bmt, LevelsAreNested) {
  const BmtParams params{0.0, 9, 0};
  const BmtGrid grid = build_bmt(unit_box(), params, sphere_criterion(Vec3{0.5, 0.4, 0.5}, 0.3));
  for (int k = 0; k < 9; ++k) {
    const TetMesh coarse = extract_bmt_mesh(grid, k);
    const TetMesh fine = extract_bmt_mesh(grid, k + 1);
    for (const int32_t l : coarse.int_cell_data[0].second) ASSERT_LE(l, k);
    // Same order: each coarse tet is one fine tet or its two children, in place.
    std::size_t j = 0;
    for (std::size_t i = 0; i < coarse.tets.size(); ++i) {
      const Tet& t = coarse.tets[i];
      const auto& cv = coarse.vertices;
      const double vol = signed_volume6(cv[t[0]], cv[t[1]], cv[t[2]], cv[t[3]]);
      const int take = fine.int_cell_data[0].second[j] == coarse.int_cell_data[0].second[i] ? 1 : 2;
      double sum = 0.0;
      for (int c = 0; c < take; ++c, ++j) {
        ASSERT_LT(j, fine.tets.size());
        const Tet& f = fine.tets[j];
        const auto& fv = fine.vertices;
        sum += signed_volume6(fv[f[0]], fv[f[1]], fv[f[2]], fv[f[3]]);
        // Each fine vertex lies in the coarse tet (barycentric coordinates >= 0).
        for (const int32_t vi : f) {
          const Vec3 p = fv[static_cast<std::size_t>(vi)];
          for (int face = 0; face < 4; ++face) {
            std::array<Vec3, 4> q = {cv[t[0]], cv[t[1]], cv[t[2]], cv[t[3]]};
            q[static_cast<std::size_t>(face)] = p;
            ASSERT_GE(signed_volume6(q[0], q[1], q[2], q[3]), -1e-12 * vol);
          }
        }
      }
      ASSERT_NEAR(sum, vol, 1e-12 * vol);
    }
    EXPECT_EQ(j, fine.tets.size());
    expect_conforming(grid, coarse, bmt_vertex_lattice(grid, k));
  }
}

TEST(Bmt, SpotModel) {
  const bmt_test::Triangles spot = bmt_test::read_obj_triangles(std::string(TETPRESS_DATA_DIR) + "/single/spot.obj");
  ASSERT_EQ(spot.faces.size(), 5856u);
  const bmt_test::BucketGrid buckets(spot, 32);
  // The bucket grid agrees with a brute-force scan.
  const Box3 box = spot.box();
  for (int i = 0; i < 300; ++i) {
    const Vec3 t{std::fmod(i * 0.618034, 1.0), std::fmod(i * 0.414214, 1.0), std::fmod(i * 0.732051, 1.0)};
    const Vec3 p = box.min - 0.2 * box.size() + 1.4 * Vec3{t.x * box.size().x, t.y * box.size().y, t.z * box.size().z};
    for (const double r : {0.01, 0.05, 0.2}) ASSERT_EQ(buckets.within(p, r), bmt_test::brute_force_within(spot, p, r));
  }
  const BmtParams params{0.0, 10, 0};
  const BmtCriterion criterion = [&](const Vec3& p, double r) { return buckets.within(p, r); };
  const BmtGrid grid = build_bmt(box, params, criterion);
  EXPECT_EQ(grid.refined_level(), 10);
  expect_all(grid, params, criterion);
}

}  // namespace
}  // namespace tetpress
