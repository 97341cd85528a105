// The per-format writers behind write_tet_mesh(): each streams one already-checked mesh
// (and its boundary patches, in boundary_faces() order) into an OutputFile.
#pragma once

#include <vector>

#include "tetpress/quality.hpp"
#include "tetpress/tet_mesh.hpp"
#include "writers/output_file.hpp"

namespace tetpress::detail {

void write_msh41(OutputFile& out, const TetMesh& mesh, const std::vector<FacePatch>& patches, bool binary);
void write_msh22(OutputFile& out, const TetMesh& mesh, const std::vector<FacePatch>& patches, bool binary);
void write_medit(OutputFile& out, const TetMesh& mesh, const std::vector<FacePatch>& patches);
void write_vtu(OutputFile& out, const TetMesh& mesh);
void write_tetgen_node(OutputFile& out, const TetMesh& mesh);
void write_tetgen_ele(OutputFile& out, const TetMesh& mesh);
void write_tetgen_face(OutputFile& out, const std::vector<FacePatch>& patches);

// Region ids present in tet_region, ascending.
std::vector<int32_t> regions_present(const TetMesh& mesh);
// A name safe inside double quotes (MSH $PhysicalNames): '"' replaced by '\''.
std::string quoted_name(std::string name);

}  // namespace tetpress::detail
