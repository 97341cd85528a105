// Validation of a boundary model before meshing (DESIGN §2): closedness and orientation per
// region, non-finite coordinates, zero-area triangles, region-pair sanity, topological defects.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tetpress/boundary_model.hpp"

namespace tetpress {

struct ModelCheckOptions {
  // Accept regions whose boundary does not close (the mesher then classifies with winding
  // numbers); otherwise an open region is an InvalidInput error.
  bool allow_open = false;
  // Flip closed surfaces that are inside out (negative enclosed volume), with a warning.
  bool fix_orientation = true;
  // A triangle is zero-area when |twice its area| <= this times the bbox diagonal squared.
  double zero_area_tolerance = 1e-14;
};

struct RegionFacts {
  int32_t id = 0;
  std::string name;
  int64_t boundary_triangles = 0;   // triangles with this region on one side
  int64_t patches = 0;              // patches bounding it
  int64_t open_edges = 0;           // edges used an odd number of times by its boundary
  int64_t unbalanced_edges = 0;     // edges whose two directions are not used equally often
  int64_t pinched_vertices = 0;     // vertices where its boundary is not one fan of triangles
  double enclosed_volume = 0.0;     // of its boundary oriented outward (exterior: negative)
  bool closed() const { return open_edges == 0; }
  bool oriented() const { return unbalanced_edges == 0; }
};

struct PairFacts {
  RegionPair regions;               // from < to is not implied: the pair as stored (from, to)
  int64_t triangles = 0;
};

struct ModelDefects {
  int64_t zero_area_triangles_dropped = 0;
  int64_t duplicate_triangles = 0;       // same vertex set as another triangle
  int64_t unreferenced_vertices = 0;
  int64_t duplicate_vertex_positions = 0;  // vertices at bit-identical positions (after the first)
  int64_t boundary_edges = 0;            // edges with one triangle
  int64_t non_manifold_edges = 0;        // edges with more than two triangles (junctions included)
  int64_t pinched_vertices = 0;          // vertices pinched in some region's boundary
  int64_t flipped_surfaces = 0;          // inside-out surfaces fixed
};

struct ModelCheck {
  std::vector<RegionFacts> regions;      // every region including the exterior 0, by id
  std::vector<PairFacts> pairs;          // triangles per ordered region pair, sorted
  ModelDefects defects;
  std::vector<std::string> warnings;     // one line each, for the log
  Box3 bbox;
  bool closed() const;
};

// Checks `model`, drops zero-area triangles and (with fix_orientation) flips inside-out
// surfaces in place. Throws InvalidInput (naming model.source) for non-finite coordinates,
// out-of-range indices, a region on both sides of a triangle, negative region ids, no
// triangle left, and (without allow_open) open or inconsistently oriented regions.
ModelCheck check_model(BoundaryModel& model, const ModelCheckOptions& options = {});

}  // namespace tetpress
