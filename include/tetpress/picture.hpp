// One picture of a tet mesh that a person reads at a glance (PNG or SVG by extension): a cut
// view coloured by region or min dihedral with its key, the min-dihedral histogram, a title line.
#pragma once

#include <filesystem>
#include <limits>
#include <optional>
#include <string>

#include "tetpress/tet_mesh.hpp"

namespace tetpress {

struct PictureOptions {
  int cut_axis = -1;                // 0 x, 1 y, 2 z; -1: default_cut_axis(mesh)
  std::optional<double> cut_value;  // model coordinate of the cut plane; default: bbox centre on that axis
  int width = 1600;                 // pixels for PNG (SVG: the same numbers, in points), 480..16000
  int height = 1000;                // 300..16000
  std::string title;                // first part of the title line (e.g. the model name), may be empty
  double hausdorff_over_finest_edge = std::numeric_limits<double>::quiet_NaN();  // in the title when finite
};

// Draws `mesh` to `path`, PNG or SVG by the extension (case-insensitive):
//  - left, the cut view: the tets whose centroid lies on the kept side of the cut plane
//    (coordinate <= cut value), seen from the cut side along a fixed oblique direction; the
//    boundary faces of that set (cut faces and outer surface), Lambert-shaded, edges drawn;
//    coloured by region when there are several (a region key), else by per-tet min dihedral
//    angle (a colour bar, 0..70 degrees);
//  - right, the histogram of per-tet min dihedral angles (2.5-degree bins, log counts), one
//    series per region in the key's colours;
//  - the title line: title, tets, dihedral min..max, Hausdorff/finest edge (when finite), cut.
// Throws InvalidInput naming the file for another extension, a bad option (axis out of range,
// cut value outside the mesh's bbox, size out of range), an empty or inconsistent mesh; IoError
// naming the file when it cannot be written. Atomic: a temporary file renamed over `path` on
// success, nothing left behind on failure.
void write_picture(const std::filesystem::path& path, const TetMesh& mesh, const PictureOptions& options);

// The axis write_picture cuts along when options.cut_axis is -1: the one whose plane through the
// bbox centre has the largest cross-section of the mesh (the sum of the plane-tet slice areas);
// ties (within 1e-9 relative) go to z, then y. Throws InvalidInput for an inconsistent mesh;
// 2 for a mesh without tets.
int default_cut_axis(const TetMesh& mesh);

}  // namespace tetpress
