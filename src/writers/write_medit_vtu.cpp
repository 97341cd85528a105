// Medit .mesh (ASCII, MeshVersionFormatted 2) and VTK .vtu (XML UnstructuredGrid with
// appended raw binary arrays, UInt64 block headers) writers.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <string>
#include <vector>

#include "tetpress/quality.hpp"
#include "writers/formats.hpp"

namespace tetpress::detail {

void write_medit(OutputFile& out, const TetMesh& mesh, const std::vector<FacePatch>& patches) {
  out.print("MeshVersionFormatted 2\nDimension 3\nVertices\n{}\n", mesh.vertices.size());
  for (const Vec3& p : mesh.vertices) {
    out.fast(FMT_COMPILE("{} {} {} 0\n"), p.x, p.y, p.z);
  }
  std::size_t ntri = 0;
  for (const FacePatch& p : patches) {
    ntri += p.triangles.size();
  }
  if (ntri > 0) {
    out.print("Triangles\n{}\n", ntri);
    for (std::size_t p = 0; p < patches.size(); ++p) {
      for (const auto& tri : patches[p].triangles) {
        out.fast(FMT_COMPILE("{} {} {} {}\n"), tri[0] + 1, tri[1] + 1, tri[2] + 1, p + 1);
      }
    }
  }
  out.print("Tetrahedra\n{}\n", mesh.tets.size());
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    const Tet& tet = mesh.tets[t];
    out.fast(FMT_COMPILE("{} {} {} {} {}\n"), tet[0] + 1, tet[1] + 1, tet[2] + 1, tet[3] + 1,
             mesh.tet_region[t]);
  }
  out.text("End\n");
}

void write_vtu(OutputFile& out, const TetMesh& mesh) {
  const std::size_t nv = mesh.vertices.size();
  const std::size_t nt = mesh.tets.size();
  const std::vector<double> min_dihedral = min_dihedral_per_tet(mesh);

  struct Array {
    std::string header;  // the DataArray attributes before offset
    std::size_t bytes;
  };
  std::vector<Array> arrays;
  arrays.push_back({R"(type="Float64" Name="Points" NumberOfComponents="3")", nv * 24});
  arrays.push_back({R"(type="Int64" Name="connectivity")", nt * 4 * 8});
  arrays.push_back({R"(type="Int64" Name="offsets")", nt * 8});
  arrays.push_back({R"(type="UInt8" Name="types")", nt});
  arrays.push_back({R"(type="Int32" Name="region")", nt * 4});
  arrays.push_back({R"(type="Float64" Name="min_dihedral")", nt * 8});
  for (const auto& [name, values] : mesh.int_cell_data) {
    std::string escaped;
    for (const char c : name) {
      escaped += c == '"'   ? std::string("&quot;")
                 : c == '&' ? std::string("&amp;")
                 : c == '<' ? std::string("&lt;")
                            : std::string(1, c);
    }
    arrays.push_back({fmt::format(R"(type="Int32" Name="{}")", escaped), nt * 4});
  }
  std::vector<uint64_t> offset(arrays.size());
  uint64_t at = 0;
  for (std::size_t i = 0; i < arrays.size(); ++i) {
    offset[i] = at;
    at += 8 + arrays[i].bytes;
  }
  auto tag = [&](std::size_t i) {
    out.print("        <DataArray {} format=\"appended\" offset=\"{}\"/>\n", arrays[i].header, offset[i]);
  };
  out.print(
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"{}\" "
      "header_type=\"UInt64\">\n"
      "  <UnstructuredGrid>\n"
      "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n"
      "      <Points>\n",
      std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian", nv, nt);
  tag(0);
  out.text("      </Points>\n      <Cells>\n");
  tag(1);
  tag(2);
  tag(3);
  out.text("      </Cells>\n      <CellData Scalars=\"region\">\n");
  for (std::size_t i = 4; i < arrays.size(); ++i) {
    tag(i);
  }
  out.text(
      "      </CellData>\n    </Piece>\n  </UnstructuredGrid>\n"
      "  <AppendedData encoding=\"raw\">\n   _");

  out.value(uint64_t{arrays[0].bytes});
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  out.bytes(mesh.vertices.data(), nv * sizeof(Vec3));
  out.value(uint64_t{arrays[1].bytes});
  {
    std::vector<int64_t> buf;
    constexpr std::size_t kChunk = 1 << 16;
    buf.reserve(4 * kChunk);
    for (std::size_t s = 0; s < nt; s += kChunk) {
      buf.clear();
      for (std::size_t t = s; t < std::min(nt, s + kChunk); ++t) {
        for (const int32_t v : mesh.tets[t]) {
          buf.push_back(v);
        }
      }
      out.bytes(buf.data(), buf.size() * sizeof(int64_t));
    }
    out.value(uint64_t{arrays[2].bytes});
    for (std::size_t s = 0; s < nt; s += kChunk) {
      buf.clear();
      for (std::size_t t = s; t < std::min(nt, s + kChunk); ++t) {
        buf.push_back(static_cast<int64_t>(4 * (t + 1)));
      }
      out.bytes(buf.data(), buf.size() * sizeof(int64_t));
    }
  }
  out.value(uint64_t{arrays[3].bytes});
  {
    const std::vector<uint8_t> types(nt, uint8_t{10});  // VTK_TETRA
    out.bytes(types.data(), types.size());
  }
  out.value(uint64_t{arrays[4].bytes});
  out.bytes(mesh.tet_region.data(), nt * sizeof(int32_t));
  out.value(uint64_t{arrays[5].bytes});
  out.bytes(min_dihedral.data(), nt * sizeof(double));
  for (const auto& [name, values] : mesh.int_cell_data) {
    out.value(uint64_t{nt * 4});
    out.bytes(values.data(), nt * sizeof(int32_t));
  }
  out.text("\n  </AppendedData>\n</VTKFile>\n");
}

void write_tetgen_node(OutputFile& out, const TetMesh& mesh) {
  out.print("{}  3  0  0\n", mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vec3& p = mesh.vertices[i];
    out.fast(FMT_COMPILE("{:4d}    {}  {}  {}\n"), i + 1, p.x, p.y, p.z);
  }
  out.text("# Generated by tetpress\n");
}

void write_tetgen_ele(OutputFile& out, const TetMesh& mesh) {
  out.print("{}  4  1\n", mesh.tets.size());
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    const Tet& tet = mesh.tets[t];
    out.fast(FMT_COMPILE("{:5d}   {:5d} {:5d} {:5d} {:5d}    {}\n"), t + 1, tet[0] + 1, tet[1] + 1,
             tet[2] + 1, tet[3] + 1, mesh.tet_region[t]);
  }
  out.text("# Generated by tetpress\n");
}

void write_tetgen_face(OutputFile& out, const std::vector<FacePatch>& patches) {
  std::size_t ntri = 0;
  for (const FacePatch& p : patches) {
    ntri += p.triangles.size();
  }
  out.print("{}  1\n", ntri);
  std::size_t index = 1;
  for (std::size_t p = 0; p < patches.size(); ++p) {
    for (const auto& tri : patches[p].triangles) {
      out.fast(FMT_COMPILE("{:5d}   {:4d}  {:4d}  {:4d}  {}\n"), index++, tri[0] + 1, tri[1] + 1, tri[2] + 1,
               p + 1);
    }
  }
  out.text("# Generated by tetpress\n");
}

}  // namespace tetpress::detail
