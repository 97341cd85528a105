// Per-tet quality measures (dihedral angles, radius ratio, signed volume), a mesh summary,
// and the boundary/interface faces of a labelled tet mesh, grouped per region pair.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "tetpress/geometry.hpp"
#include "tetpress/tet_mesh.hpp"

namespace tetpress {

// The measures of one tetrahedron, with the definitions of ../shared/tools/tetquality:
// dihedral angle at edge e = (i, j) with the other vertices k, l:
//   atan2(|e| * |6V|, (e x (pk - pi)) . (e x (pl - pi)))   (robust near 0 and 180 degrees,
//   independent of the orientation); radius ratio 3 r_in / r_circ in [0, 1] (1 = regular,
//   0 = degenerate); zero volume: |6V| <= 1e-12 * longest_edge^3.
struct TetQuality {
  double volume6 = 0.0;           // signed_volume6(a, b, c, d) (6 times the signed volume)
  double min_dihedral_deg = 0.0;  // smallest of the 6 dihedral angles, degrees
  double max_dihedral_deg = 0.0;  // largest of the 6 dihedral angles, degrees
  double radius_ratio = 0.0;      // 3 * inradius / circumradius, clamped to [0, 1 + 1e-9]
  double longest_edge = 0.0;
  bool zero_volume = false;  // |volume6| <= 1e-12 * longest_edge^3
  bool inverted = false;     // volume6 < 0 and not zero_volume
};

TetQuality tet_quality(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

// Per-tet minimum dihedral angle (degrees), in tet order. Parallel (oneTBB).
std::vector<double> min_dihedral_per_tet(const TetMesh& mesh);

// The figures of the tets carrying one region label (tetquality gives tets, volume and min
// dihedral per region as "regions", "region_volumes", "region_min_dihedral_deg").
struct RegionQuality {
  int32_t region = 0;
  int64_t tets = 0;
  double volume = 0.0;  // sum of |V| of its tets
  double min_dihedral_deg = 0.0;
  double max_dihedral_deg = 0.0;
  double min_radius_ratio = 0.0;
  double mean_radius_ratio = 0.0;
};

struct QualitySummary {
  static constexpr int kBins = 18;  // 10-degree bins [0,10), [10,20), ..., [170,180]
  int64_t n_vertices = 0;
  int64_t n_tets = 0;
  double min_dihedral_deg = 0.0;  // over all tets (0 for an empty mesh)
  double max_dihedral_deg = 0.0;
  std::array<int64_t, kBins> dihedral_histogram{};      // all 6 angles of every tet
  std::array<int64_t, kBins> min_dihedral_histogram{};  // the per-tet minimum
  std::array<int64_t, 4> n_min_dihedral_below{};        // per-tet min < 5, 10, 15, 20 degrees
  int64_t n_max_dihedral_above_160 = 0;
  int64_t n_max_dihedral_above_170 = 0;
  double min_radius_ratio = 0.0;
  double mean_radius_ratio = 0.0;
  int64_t n_inverted = 0;     // volume6 < 0 beyond the zero tolerance (tetquality's definition
                              // with --orientation positive)
  int64_t n_zero_volume = 0;  // |6V| <= 1e-12 * longest edge^3
  int64_t n_nonpositive = 0;  // volume6 <= 0 exactly (the TetMesh invariant is volume6 > 0)
  double total_volume = 0.0;  // sum of |V|
  double min_volume = 0.0;    // min |V|
  double max_volume = 0.0;
  std::vector<RegionQuality> regions;  // ascending region id, only labels present
};

// Throws InvalidInput when a tet index is out of range or tet_region has the wrong size.
// Deterministic for any number of threads (fixed chunks, reduced in order).
QualitySummary summarize_quality(const TetMesh& mesh);

// One triangle patch of the boundary/interface surface: the faces between region `a` and
// region `b` (b = 0: the mesh hull). Always a > b. Every triangle is the face of a tet
// labelled `a`, ordered so that its right-hand-rule normal points out of that tet, i.e.
// from region a into region b -- the convention of the input boundary models ([a, b]).
struct FacePatch {
  int32_t a = 0;
  int32_t b = 0;
  std::vector<std::array<int32_t, 3>> triangles;
  std::vector<int32_t> tets;  // the tet (labelled a) each triangle is a face of
};

// Patches sorted by (b, a): hull patches (r, 0) first, then interfaces (s, r) with r < s.
// Inside a patch, triangles are in the order (tet index, local face index) of their tet.
// Throws InvalidInput when an index is out of range or a face is shared by more than 2 tets.
std::vector<FacePatch> boundary_faces(const TetMesh& mesh);

}  // namespace tetpress
