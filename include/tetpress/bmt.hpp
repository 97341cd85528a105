// The adaptive binary-bisection tetrahedral grid (BMT, DESIGN §4): Kuhn cubes refined by
// Maubach bisection, kept conforming by splitting whole diamonds, extracted as a TetMesh.
#pragma once

// How it works
// ------------
// Lattice coordinates. The grid lives on an integer lattice: every coarse (level-0) cube has
// side S = 2^m lattice units, with m = ceil(max_level / 3) (at least 1), so the midpoint of
// every edge down to the finest level is an integer point. Coordinates are non-negative and
// below 2^21 (three of them pack into one 64-bit key); lattice point p lies at
// origin + unit * p in model units, unit = coarse_cell / S.
//
// Levels. The level of a tet is the number of bisections from its root Kuhn tet (level 0).
// Every three bisections halve the lattice: a level-3j tet is a Kuhn tet of a cube of side
// coarse_cell / 2^j, and only 3 shapes occur (level mod 3). max_level counts bisections.
//
// Maubach bisection. A tet is an ordered tuple (x0, x1, x2, x3) with tag k = 3 - level % 3;
// its refinement edge is x0-xk with midpoint z; its children are (x0..x(k-1), z, x(k+1)..x3)
// and (x1..xk, z, x(k+1)..x3), one level deeper.
//
// Diamonds. The tets that share a refinement edge (the spine) form a diamond, identified by
// the spine midpoint. Its class follows from the trailing zero bits of the midpoint: with t
// the smallest count of trailing zeros over the three coordinates and h = 2^t, the cube side
// at that scale is 2h; three coordinates with t trailing zeros = a cube centre (class 0,
// 6 tets, 3 parents), two = a face centre (class 1, spine a face diagonal, 4 tets,
// 2 parents), one = an edge midpoint (class 2, spine an axis edge, 8 tets, 4 parents); fewer
// at the box boundary. The parents of a diamond are the diamonds whose splits create its
// tets (the vertex each of its tets got last). Splitting a diamond splits its parents first,
// then all its tets at once: no hanging vertex ever, and neighbours across a refinement edge
// differ by at most one level.
//
// Representation. The grid is only the set of split diamonds (a hash set of packed midpoint
// keys). Leaf tets come from descending each root Kuhn tet while the midpoint of its
// refinement edge is split; descending only while level < k gives the level-k mesh, nested
// in the level-(k+1) mesh (multi-resolution from one hierarchy).

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "tetpress/geometry.hpp"
#include "tetpress/tet_mesh.hpp"

namespace tetpress {

// "Some boundary triangle lies within `radius` of `centroid`" (model units): split the tet.
// Called concurrently from several threads; must be a pure function of its arguments.
using BmtCriterion = std::function<bool(const Vec3& centroid, double radius)>;

// Progress of a build: an estimate of the fraction done, in [0, 1), after each round (from
// the diamonds split so far and the growth from one round to the next).
using BmtProgressFn = std::function<void(double fraction)>;

struct BmtParams {
  double coarse_cell = 0.0;  // side of a level-0 cube, model units; <= 0: longest box side / 4
  int max_level = 12;        // bisections from the Kuhn tets; no tet is split at this level
  int min_level = 0;         // every tet below this level is split, whatever the criterion
  // The deepest level the lattice must hold (< max_level: max_level). A grid built for a
  // coarse level and refined later (refine_bmt) to a finer one needs the finer lattice: the
  // positions are the same (a lattice unit halves as its coordinates double).
  int lattice_level = 0;
};

using LatticePoint = std::array<int32_t, 3>;

// A tet of the hierarchy, vertices in Maubach order (not necessarily positively oriented).
struct BmtTet {
  std::array<LatticePoint, 4> v;
  int level = 0;
  int tag() const { return 3 - level % 3; }
  // The lattice midpoint of the refinement edge x0-x(tag).
  LatticePoint refinement_midpoint() const;
};

// The refined hierarchy: the lattice and the set of split diamonds.
class BmtGrid {
 public:
  Vec3 origin;                         // model position of lattice point (0, 0, 0)
  double unit = 1.0;                   // model units per lattice unit
  double coarse_cell = 1.0;            // side of a level-0 cube, model units
  std::array<int32_t, 3> cells{};      // level-0 cubes along x, y, z
  int lattice_shift = 1;               // m: a level-0 cube has side 2^m lattice units
  int max_level = 0;                   // the build's max_level (bisections)

  int32_t cube_side() const { return int32_t{1} << lattice_shift; }
  std::size_t root_count() const {
    return 6 * static_cast<std::size_t>(cells[0]) * static_cast<std::size_t>(cells[1]) *
           static_cast<std::size_t>(cells[2]);
  }
  BmtTet root_tet(std::size_t index) const;  // cube index * 6 + permutation
  Box3 domain() const;                       // the box the grid covers (input box + margin)
  Vec3 position(const LatticePoint& p) const;
  bool in_domain(const LatticePoint& p) const;  // inside the closed box

  bool is_split(const LatticePoint& midpoint) const;
  std::size_t split_count() const { return count_; }
  std::vector<LatticePoint> split_diamonds() const;  // sorted by packed key
  int refined_level() const { return refined_level_; }  // deepest leaf level

  // Inserts a diamond and (first, recursively) its parents; returns how many were added
  // and appends their midpoints to `added` (parents first) when given. Throws InvalidInput
  // when the point is not a diamond midpoint of this lattice.
  std::size_t split(const LatticePoint& midpoint, std::vector<LatticePoint>* added = nullptr);

  // Internal: open-addressing table of packed keys (0 = empty), for the implementation.
  const std::vector<uint64_t>& table() const { return table_; }
  std::size_t find_slot(uint64_t key) const;  // table index or npos
  static constexpr std::size_t npos = ~std::size_t{0};

 private:
  bool insert_key(uint64_t key);  // true when new
  void grow();
  std::vector<uint64_t> table_;
  std::size_t count_ = 0;
  int refined_level_ = 0;
};

// Refines the grid covering `box` (grown by one coarse cell on every side) until no leaf
// below max_level meets the criterion. Deterministic for any thread count (oneTBB).
// Throws InvalidInput on an empty or non-finite box, a bad level, or a level whose lattice
// does not fit in 21 bits per coordinate.
BmtGrid build_bmt(const Box3& box, const BmtParams& params, const BmtCriterion& criterion,
                  const BmtProgressFn& progress = {});

// Refines a grid further with a criterion that asks for at least what the grid's own did
// (e.g. the same criterion with a finer edge and params.max_level deeper): every leaf below
// params.max_level is evaluated and the rounds go on as in build_bmt. The split set is then
// the one build_bmt(box, params, criterion) makes, so the extracted mesh is the same, byte
// for byte. Throws InvalidInput when params.max_level exceeds what the lattice holds.
void refine_bmt(BmtGrid& grid, const BmtParams& params, const BmtCriterion& criterion,
                const BmtProgressFn& progress = {});

// The leaf tets of the hierarchy cut at `level` (-1 = the finest), in root order then depth
// first, positively oriented (two vertices swapped where the Maubach order is negative);
// vertices numbered by lattice key (z, then y, then x); tet_region = 1 for every tet;
// int_cell_data "level" = the level of each tet.
TetMesh extract_bmt_mesh(const BmtGrid& grid, int level = -1);

// The lattice coordinates of the vertices of extract_bmt_mesh(grid, level), same numbering.
std::vector<LatticePoint> bmt_vertex_lattice(const BmtGrid& grid, int level = -1);

// Visits every tet of the hierarchy cut at `level` (-1 = the finest) in root order then
// depth first (pre-order), sequentially; is_leaf is true for the tets of the extracted mesh.
void for_each_bmt_tet(const BmtGrid& grid, int level,
                      const std::function<void(const BmtTet& tet, bool is_leaf)>& visit);

// The tets around the spine with this midpoint (those inside the domain), and the midpoints
// of its parent diamonds (none for a level-0 diamond), computed from the lattice alone.
std::vector<BmtTet> bmt_diamond_tets(const BmtGrid& grid, const LatticePoint& midpoint);
std::vector<LatticePoint> bmt_diamond_parents(const BmtGrid& grid, const LatticePoint& midpoint);
// The level of the tets of that diamond (splitting it makes tets of level + 1).
int bmt_diamond_level(const BmtGrid& grid, const LatticePoint& midpoint);

// The default or given coarse cell for a box (see BmtParams::coarse_cell).
double bmt_coarse_cell(const Box3& box, const BmtParams& params);
// Mean edge length of a level-`level` tet for a coarse cell (all tets of a level are congruent).
double bmt_mean_edge_length(double coarse_cell, int level);
// The smallest level whose mean edge length is at most `edge_length`.
int bmt_level_for_edge_length(double coarse_cell, double edge_length);

}  // namespace tetpress
