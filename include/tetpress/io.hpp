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

// Gmsh MSH 4.1 (ASCII or binary) surface mesh: triangles of each surface entity get their
// region pair from the signed bounding-surface lists of the volumes in $Entities;
// region names from the dimension-3 physical groups.
BoundaryModel read_msh_surfaces(const std::filesystem::path& path);

// Patch-complex manifest (see ../shared/data/README.md): {"regions": {...}, "patches":
// [{"file": ..., "regions": [a, b]}, ...]}, patch files relative to the manifest.
BoundaryModel read_patch_manifest(const std::filesystem::path& path);

// Closed surfaces, one region each (ids 1..n in the given order, named after the files);
// nesting is decided geometrically (a surface inside another bounds a region inside it).
BoundaryModel combine_closed_surfaces(const std::vector<SurfaceMesh>& surfaces,
                                      const std::vector<std::string>& names);

// The command-line input rule: one .msh or .json file, or one or more surface files.
BoundaryModel read_boundary_model(const std::vector<std::filesystem::path>& inputs);

}  // namespace tetpress
