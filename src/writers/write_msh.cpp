// Gmsh MSH writers: 4.1 (ASCII or binary) with $Entities and physical groups per region and
// per region pair, and the legacy 2.2 (ASCII or binary) with two tags per element.
#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tetpress/geometry.hpp"
#include "tetpress/writers.hpp"
#include "writers/formats.hpp"

namespace tetpress::detail {

namespace {

constexpr int kTriangle = 2;
constexpr int kTetrahedron = 4;

void write_physical_names(OutputFile& out, const TetMesh& mesh, const std::vector<int32_t>& regions,
                          const std::vector<FacePatch>& patches) {
  out.print("$PhysicalNames\n{}\n", regions.size() + patches.size());
  for (std::size_t p = 0; p < patches.size(); ++p) {
    out.print("2 {} \"{}\"\n", p + 1, quoted_name(patch_name(mesh, patches[p])));
  }
  for (const int32_t r : regions) {
    out.print("3 {} \"{}\"\n", r, quoted_name(region_name(mesh, r)));
  }
  out.text("$EndPhysicalNames\n");
}

// Tet indices per region (ascending), in the order of `regions`.
std::vector<std::vector<int32_t>> tets_by_region(const TetMesh& mesh, const std::vector<int32_t>& regions) {
  std::vector<std::vector<int32_t>> out(regions.size());
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    const auto it = std::lower_bound(regions.begin(), regions.end(), mesh.tet_region[t]);
    out[static_cast<std::size_t>(it - regions.begin())].push_back(static_cast<int32_t>(t));
  }
  return out;
}

template <typename T>
void put(std::vector<char>& buf, const T& v) {
  const char* p = reinterpret_cast<const char*>(&v);
  buf.insert(buf.end(), p, p + sizeof(T));
}

}  // namespace

void write_msh41(OutputFile& out, const TetMesh& mesh, const std::vector<FacePatch>& patches, bool binary) {
  const std::vector<int32_t> regions = regions_present(mesh);
  const std::vector<std::vector<int32_t>> region_tets = tets_by_region(mesh, regions);
  const auto nv = static_cast<uint64_t>(mesh.vertices.size());
  const auto nt = static_cast<uint64_t>(mesh.tets.size());
  uint64_t ntri = 0;
  for (const FacePatch& p : patches) {
    ntri += p.triangles.size();
  }

  out.print("$MeshFormat\n4.1 {} 8\n", binary ? 1 : 0);
  if (binary) {
    out.value(int32_t{1});
    out.text("\n");
  }
  out.text("$EndMeshFormat\n");
  write_physical_names(out, mesh, regions, patches);

  // Entities: bounding boxes, physical tags, signed bounding surfaces.
  std::vector<Box3> patch_box(patches.size());
  for (std::size_t p = 0; p < patches.size(); ++p) {
    for (const auto& tri : patches[p].triangles) {
      for (const int32_t v : tri) {
        patch_box[p].extend(mesh.vertices[static_cast<std::size_t>(v)]);
      }
    }
  }
  std::vector<Box3> region_box(regions.size());
  for (std::size_t r = 0; r < regions.size(); ++r) {
    for (const int32_t t : region_tets[r]) {
      for (const int32_t v : mesh.tets[static_cast<std::size_t>(t)]) {
        region_box[r].extend(mesh.vertices[static_cast<std::size_t>(v)]);
      }
    }
  }
  std::vector<std::vector<int32_t>> bounding(regions.size());
  for (std::size_t p = 0; p < patches.size(); ++p) {
    const auto tag = static_cast<int32_t>(p + 1);
    for (std::size_t r = 0; r < regions.size(); ++r) {
      if (patches[p].a == regions[r]) {
        bounding[r].push_back(tag);  // normals point out of region a
      } else if (patches[p].b == regions[r]) {
        bounding[r].push_back(-tag);
      }
    }
  }
  out.text("$Entities\n");
  if (binary) {
    for (const uint64_t n : {uint64_t{0}, uint64_t{0}, uint64_t{patches.size()}, uint64_t{regions.size()}}) {
      out.value(n);
    }
    auto entity = [&](int32_t tag, const Box3& box, int32_t physical, const std::vector<int32_t>& bound) {
      out.value(tag);
      for (const double x : {box.min.x, box.min.y, box.min.z, box.max.x, box.max.y, box.max.z}) {
        out.value(x);
      }
      out.value(uint64_t{1});
      out.value(physical);
      out.value(static_cast<uint64_t>(bound.size()));
      for (const int32_t b : bound) {
        out.value(b);
      }
    };
    for (std::size_t p = 0; p < patches.size(); ++p) {
      entity(static_cast<int32_t>(p + 1), patch_box[p], static_cast<int32_t>(p + 1), {});
    }
    for (std::size_t r = 0; r < regions.size(); ++r) {
      entity(regions[r], region_box[r], regions[r], bounding[r]);
    }
    out.text("\n");
  } else {
    out.print("0 0 {} {}\n", patches.size(), regions.size());
    for (std::size_t p = 0; p < patches.size(); ++p) {
      const Box3& b = patch_box[p];
      out.print("{} {} {} {} {} {} {} 1 {} 0\n", p + 1, b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z,
                p + 1);
    }
    for (std::size_t r = 0; r < regions.size(); ++r) {
      const Box3& b = region_box[r];
      out.print("{} {} {} {} {} {} {} 1 {} {}", regions[r], b.min.x, b.min.y, b.min.z, b.max.x, b.max.y,
                b.max.z, regions[r], bounding[r].size());
      for (const int32_t s : bounding[r]) {
        out.print(" {}", s);
      }
      out.text("\n");
    }
  }
  out.text("$EndEntities\n");

  // Nodes: one block on the first volume entity, tag = index + 1.
  out.text("$Nodes\n");
  if (binary) {
    for (const uint64_t n : {uint64_t{1}, nv, uint64_t{1}, nv}) {
      out.value(n);
    }
    for (const int32_t n : {3, regions.front(), 0}) {
      out.value(n);
    }
    out.value(nv);
    std::vector<uint64_t> tags(nv);
    for (uint64_t i = 0; i < nv; ++i) {
      tags[i] = i + 1;
    }
    out.bytes(tags.data(), tags.size() * sizeof(uint64_t));
    static_assert(sizeof(Vec3) == 3 * sizeof(double));
    out.bytes(mesh.vertices.data(), mesh.vertices.size() * sizeof(Vec3));
    out.text("\n");
  } else {
    out.print("1 {} 1 {}\n3 {} 0 {}\n", nv, nv, regions.front(), nv);
    for (uint64_t i = 0; i < nv; ++i) {
      out.fast(FMT_COMPILE("{}\n"), i + 1);
    }
    for (const Vec3& p : mesh.vertices) {
      out.fast(FMT_COMPILE("{} {} {}\n"), p.x, p.y, p.z);
    }
  }
  out.text("$EndNodes\n");

  // Elements: tets (tag = tet index + 1) per region, then triangles per patch.
  out.text("$Elements\n");
  const uint64_t nblocks = regions.size() + patches.size();
  const uint64_t nelem = nt + ntri;
  if (binary) {
    for (const uint64_t n : {nblocks, nelem, uint64_t{1}, nelem}) {
      out.value(n);
    }
  } else {
    out.print("{} {} 1 {}\n", nblocks, nelem, nelem);
  }
  std::vector<uint64_t> block;
  for (std::size_t r = 0; r < regions.size(); ++r) {
    const auto& tets = region_tets[r];
    if (binary) {
      for (const int32_t n : {3, regions[r], kTetrahedron}) {
        out.value(n);
      }
      out.value(static_cast<uint64_t>(tets.size()));
      constexpr std::size_t kChunk = 1 << 16;
      for (std::size_t s = 0; s < tets.size(); s += kChunk) {
        const std::size_t e = std::min(tets.size(), s + kChunk);
        block.clear();
        for (std::size_t i = s; i < e; ++i) {
          const auto t = static_cast<std::size_t>(tets[i]);
          const Tet& tet = mesh.tets[t];
          block.insert(block.end(),
                       {t + 1, static_cast<uint64_t>(tet[0]) + 1, static_cast<uint64_t>(tet[1]) + 1,
                        static_cast<uint64_t>(tet[2]) + 1, static_cast<uint64_t>(tet[3]) + 1});
        }
        out.bytes(block.data(), block.size() * sizeof(uint64_t));
      }
    } else {
      out.print("3 {} {} {}\n", regions[r], kTetrahedron, tets.size());
      for (const int32_t t : tets) {
        const Tet& tet = mesh.tets[static_cast<std::size_t>(t)];
        out.fast(FMT_COMPILE("{} {} {} {} {}\n"), t + 1, tet[0] + 1, tet[1] + 1, tet[2] + 1, tet[3] + 1);
      }
    }
  }
  uint64_t tag = nt + 1;
  for (std::size_t p = 0; p < patches.size(); ++p) {
    const auto& tris = patches[p].triangles;
    if (binary) {
      for (const int32_t n : {2, static_cast<int32_t>(p + 1), kTriangle}) {
        out.value(n);
      }
      out.value(static_cast<uint64_t>(tris.size()));
      block.clear();
      for (const auto& tri : tris) {
        block.insert(block.end(), {tag++, static_cast<uint64_t>(tri[0]) + 1,
                                   static_cast<uint64_t>(tri[1]) + 1, static_cast<uint64_t>(tri[2]) + 1});
      }
      out.bytes(block.data(), block.size() * sizeof(uint64_t));
    } else {
      out.print("2 {} {} {}\n", p + 1, kTriangle, tris.size());
      for (const auto& tri : tris) {
        out.fast(FMT_COMPILE("{} {} {} {}\n"), tag++, tri[0] + 1, tri[1] + 1, tri[2] + 1);
      }
    }
  }
  if (binary) {
    out.text("\n");
  }
  out.text("$EndElements\n");
}

void write_msh22(OutputFile& out, const TetMesh& mesh, const std::vector<FacePatch>& patches, bool binary) {
  const std::vector<int32_t> regions = regions_present(mesh);
  const std::size_t nv = mesh.vertices.size();
  const std::size_t nt = mesh.tets.size();
  std::size_t ntri = 0;
  for (const FacePatch& p : patches) {
    ntri += p.triangles.size();
  }
  out.print("$MeshFormat\n2.2 {} 8\n", binary ? 1 : 0);
  if (binary) {
    out.value(int32_t{1});
    out.text("\n");
  }
  out.text("$EndMeshFormat\n");
  write_physical_names(out, mesh, regions, patches);

  out.print("$Nodes\n{}\n", nv);
  if (binary) {
    std::vector<char> buf;
    buf.reserve(std::min<std::size_t>(nv, 1 << 16) * 28);
    for (std::size_t i = 0; i < nv; ++i) {
      put(buf, static_cast<int32_t>(i + 1));
      put(buf, mesh.vertices[i]);
      if (buf.size() >= (std::size_t{1} << 20)) {
        out.bytes(buf.data(), buf.size());
        buf.clear();
      }
    }
    out.bytes(buf.data(), buf.size());
    out.text("\n");
  } else {
    for (std::size_t i = 0; i < nv; ++i) {
      const Vec3& p = mesh.vertices[i];
      out.fast(FMT_COMPILE("{} {} {} {}\n"), i + 1, p.x, p.y, p.z);
    }
  }
  out.text("$EndNodes\n");

  // Elements: tets in mesh order (tag = index + 1), then triangles per patch; tags
  // "physical elementary" = region region, or pair index pair index.
  out.print("$Elements\n{}\n", nt + ntri);
  if (binary) {
    std::vector<char> buf;
    auto drain = [&]() {
      out.bytes(buf.data(), buf.size());
      buf.clear();
    };
    if (nt > 0) {
      for (const int32_t h : {kTetrahedron, static_cast<int32_t>(nt), 2}) {
        put(buf, h);
      }
      for (std::size_t t = 0; t < nt; ++t) {
        const Tet& tet = mesh.tets[t];
        const int32_t r = mesh.tet_region[t];
        for (const int32_t v :
             {static_cast<int32_t>(t + 1), r, r, tet[0] + 1, tet[1] + 1, tet[2] + 1, tet[3] + 1}) {
          put(buf, v);
        }
        if (buf.size() >= (std::size_t{1} << 20)) {
          drain();
        }
      }
    }
    if (ntri > 0) {
      for (const int32_t h : {kTriangle, static_cast<int32_t>(ntri), 2}) {
        put(buf, h);
      }
      auto tag = static_cast<int32_t>(nt + 1);
      for (std::size_t p = 0; p < patches.size(); ++p) {
        const auto pi = static_cast<int32_t>(p + 1);
        for (const auto& tri : patches[p].triangles) {
          for (const int32_t v : {tag++, pi, pi, tri[0] + 1, tri[1] + 1, tri[2] + 1}) {
            put(buf, v);
          }
        }
        if (buf.size() >= (std::size_t{1} << 20)) {
          drain();
        }
      }
    }
    drain();
    out.text("\n");
  } else {
    for (std::size_t t = 0; t < nt; ++t) {
      const Tet& tet = mesh.tets[t];
      const int32_t r = mesh.tet_region[t];
      out.fast(FMT_COMPILE("{} {} 2 {} {} {} {} {} {}\n"), t + 1, kTetrahedron, r, r, tet[0] + 1, tet[1] + 1,
               tet[2] + 1, tet[3] + 1);
    }
    std::size_t tag = nt + 1;
    for (std::size_t p = 0; p < patches.size(); ++p) {
      for (const auto& tri : patches[p].triangles) {
        out.fast(FMT_COMPILE("{} {} 2 {} {} {} {} {}\n"), tag++, kTriangle, p + 1, p + 1, tri[0] + 1,
                 tri[1] + 1, tri[2] + 1);
      }
    }
  }
  out.text("$EndElements\n");
}

}  // namespace tetpress::detail
