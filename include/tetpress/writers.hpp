// Tet-mesh writers: Gmsh MSH 4.1 (ASCII/binary) and 2.2, Medit .mesh, VTK .vtu (appended raw),
// TetGen .node/.ele/.face; the format follows the extension, every write is atomic.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "tetpress/quality.hpp"
#include "tetpress/tet_mesh.hpp"

namespace tetpress {

struct WriteOptions {
  std::string msh_version = "4.1";  // MSH only: "4.1" or "2.2"
  bool binary = false;              // MSH only (4.1 and 2.2): binary instead of ASCII
  bool write_boundary = true;       // also write the boundary/interface triangles (not .vtu)
  // The mesh's boundary_faces() where the caller has them (nullptr: found here).
  const std::vector<FacePatch>* boundary = nullptr;
};

// Writes `mesh` to `path`; the format is chosen by the extension (case-insensitive):
//   .msh         Gmsh MSH 4.1 (or 2.2). 4.1: $Entities with one volume entity per region
//                (tag = region id, physical group dim 3 with the same tag, named after
//                region_names or "region N") listing its bounding surfaces signed (+s: the
//                triangles of s point out of the volume); one surface entity per region pair
//                (tag = pair index, 1-based in boundary_faces() order; physical group dim 2,
//                same tag, named "nameA|nameB", region 0 named "exterior"). All nodes in one
//                block on the first volume entity, node tag = vertex index + 1; tet element
//                tag = tet index + 1, triangle tags follow. 2.2: same tags, per element
//                "physical elementary" (2 tags), $PhysicalNames.
//   .mesh        Medit, MeshVersionFormatted 2 (double): vertices with ref 0, triangles with
//                ref = pair index (one triangle per face, as above), tetrahedra with ref = region.
//   .vtu         VTK XML UnstructuredGrid, appended raw little-endian data, UInt64 headers:
//                Float64 points, Int64 connectivity/offsets, UInt8 types (10); CellData Int32
//                "region", Float64 "min_dihedral" (degrees), every int_cell_data array as Int32.
//                Tets only.
//   .node, .ele  TetGen: writes base.node, base.ele (region as the one attribute) and, when
//                write_boundary, base.face (boundary marker = pair index); 1-based indices.
// Every format keeps each tet's vertex order, so signed_volume6 > 0 after read-back (VTK and
// Gmsh reference order; TetGen's own output may use the opposite sign). Triangle normals
// point from the pair's larger label a into the smaller b (see FacePatch).
// The write goes to a temporary file in the same directory, renamed over `path` only on
// success. Throws IoError naming the file when anything fails (no file is left behind and an
// existing file is untouched), InvalidInput for an unknown extension (listing the supported
// ones), an unknown msh_version, or an inconsistent mesh.
void write_tet_mesh(const std::filesystem::path& path, const TetMesh& mesh, const WriteOptions& options = {});

// The name of the surface patch between labels a and b as written to the files ("x|y" from
// region_names, the lower id first; "region N" for an unnamed label, "exterior" for 0).
std::string region_name(const TetMesh& mesh, int32_t region);
std::string patch_name(const TetMesh& mesh, const FacePatch& patch);

}  // namespace tetpress
