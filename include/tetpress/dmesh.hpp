// The d-mesh (paper §4, DESIGN §5, single region): the enveloped set of a grid under a
// signed distance, the tets incident to it, the marked vertices, and the inadequate-edge passes.
#pragma once

// How it works
// ------------
// Enveloped set E. A grid vertex i is enveloped when phi_i < 0 and every edge neighbour j has
// phi_j <= -((1 - f) / f) * phi_i, f = envelope_fraction (f = 0.25: phi_j <= -3 phi_i, so with
// linear interpolation every incident edge is at least 25% inside the model), and the settling
// below has not barred it. Vertices forced into E by the passes stay in E (barred or not).
//
// d-mesh. Every tet with a vertex in E is kept; all other tets are discarded. A vertex of a
// kept tet that is not in E is *marked* (it will be pushed onto the model's surface). So no
// kept tet has four marked vertices.
//
// Landing points. Where the compression will put a marked vertex: its nearest surface point
// x - phi(x) grad phi / |grad phi|, the gradient by central differences of phi itself (step
// |phi| / 64), computed once for every vertex within a tet's longest edge of the surface.
//
// Settling (why: the 25% rule bounds the compression of edges, the compression halts a vertex
// when a tet keeps less than 40% of a height; on spot at level 13, 93% of the halted vertices
// were held by a tet with a single, shallow enveloped vertex). Before each
// evaluation: a vertex e that is the only enveloped vertex of a kept tet whose heights, with
// the tet's three marked vertices at their landing points, fall below flatten_limit times the
// rest heights, is barred from E when it lies less than anchor_depth times the tet's longest
// edge deep and has a deeper enveloped neighbour that is not barred in the same round (so the
// deepest vertex of each part of E stays and no thin part loses its d-mesh). The tet is then
// discarded or e itself marked; repeated until none is left (at most settle_rounds rounds).
//
// Inadequate. (a) an internal edge of the d-mesh (on no d-mesh boundary face, so its whole
// star is kept) with both ends marked; (b) a d-mesh boundary edge with more than two d-mesh
// boundary faces; (c) a d-mesh boundary vertex whose boundary faces form more than one
// edge-connected fan; (d) a *collapsing* edge: both ends marked, one inside, their landing
// points closer than collapse_ratio times its length (it stands across the surface; the
// compression would crush it, and one end halts: measured, half of the ends of such edges
// halted). The d-mesh boundary includes faces of kept tets on the grid's own boundary.
//
// Passes. The first pass bisects the edges of kind (a) and (b) that are diamond spines: the
// longest edge of every tet around them, which for a BMT grid is their refinement edge, so the
// split is a diamond split and the pieces are BMT tets (dihedral angles in [45, 120] degrees;
// bisecting any other edge makes thin tets, down to 18 degrees, that freeze their neighbours).
// Each tet (a, b, c, d) around edge a-b becomes (m, b, c, d) and (a, m, c, d) (positive and
// conforming); the midpoint of an edge of kind (a) is forced into E. Each later pass forces one
// end of every remaining edge of kind (a) and (b) into E (see EnvelopeRule), the deeper end of
// every collapsing edge and every non-manifold vertex itself. After each pass the settling, E,
// the d-mesh and the marks are recomputed; the loop ends when nothing is inadequate, or from
// max_passes on when only collapsing edges are left (DMeshStats::collapsing_edges_left). Then
// the d-mesh boundary is a closed 2-manifold surface.
//
// Everything is index based (no per-tet heap object) and runs on oneTBB; the result is the
// same for any thread count.

#include <cstdint>
#include <functional>
#include <vector>

#include "tetpress/geometry.hpp"
#include "tetpress/tet_mesh.hpp"

namespace tetpress {

// phi_M: signed distance to the model's boundary, model units, negative inside the model.
// Called concurrently from several threads; must be a pure function of its argument.
using SignedDistanceFn = std::function<double(const Vec3&)>;

// The nearest point of the model's boundary to a point (same calling rules as phi).
using ClosestPointFn = std::function<Vec3(const Vec3&)>;

struct DMeshParams {
  // Called with an estimate of the fraction done (after the distances at the grid vertices,
  // then after each pass); not part of the result.
  std::function<void(double fraction)> progress;
  // Where the compression will land a vertex near the boundary: this function when set (the
  // point its boundary queries give), else x - phi(x) grad phi / |grad phi| by central differences.
  ClosestPointFn landing;
  // f in (0, 1): every edge from an enveloped vertex lies at least this fraction inside the
  // model (in linear interpolation of phi along the edge). Dimensionless. Paper: 25%.
  double envelope_fraction = 0.25;
  // Passes (the bisection pass included) after which collapsing edges alone are accepted.
  int max_passes = 32;
  // Passes allowed while inadequacies of kinds (a) to (c) are left (the d-mesh boundary is not
  // a 2-manifold yet): the loop goes on for them past max_passes, then gives up with
  // MeshingFailed. Each pass forces more vertices into E, so the chain ends; ogre -l 13
  // --feature-levels 9 (both flags) needed 64 passes.
  int validity_passes = 256;
  // Which end of an inadequate edge a later pass puts into E.
  enum class EnvelopeRule {
    smaller_distance,             // the end with the smaller phi (paper §4); ties: lower index
    molino_excluded_centroid_phi  // the end whose discarded incident tets have the smaller
                                  // maximum phi at their centroids (Molino et al. 2003);
                                  // an end with no discarded tet wins; ties: smaller phi
  };
  EnvelopeRule later_pass_rule = EnvelopeRule::smaller_distance;
  // Inadequate (d): an edge of the d-mesh with both ends marked, one of them inside, whose two
  // landing points (where the compression puts its ends) are closer than this fraction of its
  // length: it crosses the surface steeply and would be crushed. Dimensionless; 0 turns the
  // check off. Measured: 0.5 (see "How it works").
  double collapse_ratio = 0.5;
  // Settling: an enveloped vertex that is the only enveloped vertex of a kept tet whose heights,
  // with its marked vertices at their landing points, would fall below flatten_limit times their
  // rest heights leaves E, when it lies less than anchor_depth times the tet's longest edge
  // deep; repeated up to settle_rounds times per pass. Defaults: the compression's height floor
  // (CompressParams::min_height_fraction), 0.8 and 8, measured (see "How it works");
  // flatten_limit = 0 turns it off.
  double flatten_limit = 0.4;
  double anchor_depth = 0.8;
  int settle_rounds = 8;
  // The grid tiles the bounding box of its vertices (a BMT grid does): its boundary vertices
  // are then those on that box, found by their coordinates instead of from the faces (0.4 s
  // on a 2.7M-tet grid). False: from the faces, which also checks that no face has three tets.
  bool grid_is_box = false;
  // phi at the grid's vertices where the caller has it already (NaN where not; empty: none),
  // taken as given: it must be what `phi` gives there.
  std::vector<double> known_phi;
};

// What one evaluation of the d-mesh found (evaluation 0 is on the input grid; each pass is
// followed by one more evaluation, the last one finds nothing).
struct DMeshPassCounts {
  int64_t tets = 0;                   // kept tets
  int64_t enveloped = 0;              // |E| (grid vertices)
  int64_t marked = 0;                 // marked vertices
  int64_t boundary_faces = 0;         // d-mesh boundary faces
  int64_t internal_marked_edges = 0;  // inadequate (a)
  int64_t nonmanifold_edges = 0;      // inadequate (b)
  int64_t nonmanifold_vertices = 0;   // inadequate (c)
  int64_t collapsing_edges = 0;       // inadequate (d)
};

struct DMeshStats {
  int passes = 0;                       // passes run (0 when the input was adequate)
  int64_t edges_bisected = 0;           // in the first pass: diamond spines of kind (a) or (b)
  int64_t internal_edges_bisected = 0;  // of which (a): their midpoints were forced into E
  int64_t vertices_enveloped_later = 0; // vertices forced into E by the later passes
  int64_t vertices_settled_out = 0;     // vertices kept out of E by the settling
  // Collapsing edges (d) still there after max_passes, when nothing else was inadequate: the
  // d-mesh is then taken as it is (without (a)-(c) it is adequate but for its quality).
  int64_t collapsing_edges_left = 0;
  std::vector<DMeshPassCounts> evaluations;  // passes + 1 entries
  // The final d-mesh (= evaluations.back() without the zero inadequacy counts).
  int64_t tets = 0;
  int64_t vertices = 0;
  int64_t enveloped = 0;
  int64_t marked = 0;
  int64_t boundary_faces = 0;
};

struct DMesh {
  // The kept tets only, positively oriented; vertices compacted (input order, then the
  // bisection vertices); tet_region and every int_cell_data array carried from the parent
  // tet, "level" (added when the grid has none, 0 for input tets) = parent level + 1 for
  // each bisection a tet went through.
  TetMesh mesh;
  std::vector<double> phi;             // per vertex of `mesh`: phi_M
  std::vector<uint8_t> enveloped;      // per vertex: 1 when in E
  std::vector<uint8_t> marked;         // per vertex: 1 when marked (= not in E)
  std::vector<int32_t> source_vertex;  // per vertex: index in the input grid, -1 if made by bisection
  DMeshStats stats;
};

// Builds the d-mesh of `grid` (positively oriented tets; int_cell_data "level" optional) for
// the model with signed distance `phi`. An empty result (no tet kept) means no grid vertex is
// enveloped: the grid is too coarse for the model. Deterministic for any thread count.
// Throws InvalidInput on a bad parameter, a tet index out of range, an int_cell_data array of
// the wrong size, or a non-finite phi; MeshingFailed when inadequate edges of kind (a) or (b)
// or vertices of kind (c) remain after validity_passes (the message gives the counts left).
DMesh build_dmesh(const TetMesh& grid, const SignedDistanceFn& phi, const DMeshParams& params = {});
// The same, taking the grid's arrays instead of a copy of them (the grid is left empty).
DMesh build_dmesh(TetMesh&& grid, const SignedDistanceFn& phi, const DMeshParams& params = {});

// ---------------------------------------------------------------- several regions (DESIGN §5)
//
// label_regions labels the tets of a d-mesh built on phi_M (the union of the regions) with
// the model's regions and marks the vertices of the delimiting surfaces:
//  - per region r the enveloped set E_r is the 25% rule on phi_r (the signed distance to the
//    boundary of r): a vertex in r, not marked in the d-mesh, whose every edge neighbour j has
//    phi_r(j) <= -((1 - f) / f) phi_r(i); for j in r that always holds, for j outside r it
//    takes the distance from j to the boundary of r. The sets are disjoint;
//  - a tet takes the smallest r among the E_r of its vertices ("the smaller id solves the
//    interface"); a tet touching no E_r takes the region of its centroid (else the smallest
//    region of its vertices, else the smallest region of the model);
//  - the labels around a vertex form its label set (bit 0: it lies on the d-mesh boundary or
//    was marked in the d-mesh); a vertex with two or more labels is marked: its target is the
//    interface between its two labels, or the junction of its three or more;
//  - an edge with both ends marked on no surface face (a face with one tet or between two
//    labels) is bisected when it is a diamond spine (the longest edge of every tet around it,
//    so the pieces are BMT tets); its midpoint keeps the label around it and is not marked
//    (labels travel to the pieces, and every new edge has an unmarked end). Any other such
//    edge keeps its tets: its end farther from the input boundary loses its mark and stays put
//    (measured on nested_spheres at level 13: bisecting those edges too made thin tets, down to
//    18 degrees, that froze the compression around them: 46% of the interface vertices halted,
//    13% with the mark dropped, and the interfaces' Hausdorff distance no larger);
//  - a tet whose four vertices are still marked (all its edges on surfaces, as where three
//    labels meet) takes the label of the rest of the star of one of its vertices when that
//    rest has one label and the vertex is not on the hull (the vertex is then unmarked);
//    failing that, its vertex farthest from the input boundary loses its mark (it stays put).
// So no tet has four marked vertices.
// Deterministic for any thread count.

// The region containing p (0 = exterior) and its distance to the nearest input triangle.
struct RegionSample {
  int32_t region = 0;
  double distance = 0.0;
};
using RegionSampleFn = std::function<RegionSample(const Vec3&)>;
// Unsigned distance from p to the boundary of region r (thread-safe).
using RegionBoundaryDistanceFn = std::function<double(const Vec3&, int32_t region)>;

struct RegionLabelStats {
  int64_t enveloped = 0;              // vertices in some E_r
  int64_t centroid_labelled = 0;      // tets touching no E_r
  int64_t interface_vertices = 0;     // marked, two labels
  int64_t junction_vertices = 0;      // marked, three or more labels
  int64_t edges_bisected = 0;         // internal edges with both ends marked: diamond spines, bisected
  int64_t unmarked_internal_edge_ends = 0;  // the others: an end's mark dropped
  int64_t relabelled_four_marked = 0; // tets with four marked vertices relabelled (see above)
  int64_t unmarked_four_marked = 0;   // marks dropped so that no tet has four marked vertices
  int64_t boundary_distance_queries = 0;
};

struct RegionLabels {
  // Per vertex: bit r set when a tet labelled r is incident (bit 0: on the d-mesh boundary or
  // marked in the d-mesh). Region ids must be < 64.
  std::vector<uint64_t> vertex_labels;
  RegionLabelStats stats;
};

// Relabels `dmesh` in place (tet_region = region ids, marked updated; vertices appended and
// tets split by the bisections, phi / enveloped / source_vertex extended alike). Throws
// InvalidInput for a region id outside [0, 63] or mismatched sizes.
RegionLabels label_regions(DMesh& dmesh, const RegionSampleFn& sample, const RegionBoundaryDistanceFn& boundary_distance,
                           const DMeshParams& params = {});

}  // namespace tetpress
