// Readers of boundary models: single surfaces (OBJ, OFF, STL, PLY), Gmsh MSH 4.1 surface
// meshes with $Entities, patch-complex JSON manifests, and several closed surfaces nested.
#pragma once

#include <filesystem>
#include <vector>

#include "tetpress/boundary_model.hpp"

namespace tetpress {

// Each reader throws InvalidInput (with the file name and line or byte offset) on malformed
// content and IoError when the file cannot be read. Polygons are fan-triangulated.
SurfaceMesh read_obj(const std::filesystem::path& path);
SurfaceMesh read_off(const std::filesystem::path& path);
SurfaceMesh read_stl(const std::filesystem::path& path);  // ASCII or binary, detected
SurfaceMesh read_ply(const std::filesystem::path& path);  // ascii, binary_little/big_endian
// Dispatches on the extension (case-insensitive): .obj .off .stl .ply.
SurfaceMesh read_surface(const std::filesystem::path& path);

// The canonical form of a model, which read_msh_surfaces and read_patch_manifest both return
// so that one model given in either form is the same BoundaryModel (same vertices, triangles,
// pairs, patches in the same order; only `source` and the patch names, labels, differ):
// * every coordinate rounded to 16 significant digits (canonical_coordinate; Gmsh writes 16,
//   the OFF files 17), -0.0 made +0.0; vertices at the same rounded position welded;
// * each triangle rotated (cyclically: orientation kept) to the rotation whose vertices come
//   first in lexicographic (x, y, z) order;
// * patches ordered by their sorted triangles (empty patches last), triangles by patch and
//   then by their vertices' (x, y, z) order; vertices numbered in order of first use by the
//   triangles (unreferenced ones dropped).
// Throws InvalidInput when a triangle's vertex or patch index is out of range.
void canonicalize_boundary_model(BoundaryModel& model);
// `c` rounded to 16 significant digits (correctly, from its exact value), -0.0 as +0.0;
// NaN and infinities unchanged.
double canonical_coordinate(double c);

// Gmsh MSH 4.1 (ASCII or binary) surface mesh: triangles of each surface entity get their
// region pair from the signed bounding-surface lists of the volumes in $Entities;
// region names from the dimension-3 physical groups. Returned in canonical form.
BoundaryModel read_msh_surfaces(const std::filesystem::path& path);

// Patch-complex manifest (see ../shared/data/README.md): {"regions": {...}, "patches":
// [{"file": ..., "regions": [a, b]}, ...]}, patch files relative to the manifest.
// Returned in canonical form (vertices of different patches joined where they round alike).
BoundaryModel read_patch_manifest(const std::filesystem::path& path);

// Closed surfaces, one region each (ids 1..n in the given order, named after the files);
// nesting is decided geometrically (a surface inside another bounds a region inside it).
BoundaryModel combine_closed_surfaces(const std::vector<SurfaceMesh>& surfaces,
                                      const std::vector<std::string>& names);

// The command-line input rule: one .msh or .json file, or one or more surface files.
BoundaryModel read_boundary_model(const std::vector<std::filesystem::path>& inputs);

}  // namespace tetpress
