// write_tet_mesh(): checks the mesh, picks the format from the extension, extracts the
// boundary/interface patches and commits the temporary file(s) only when all were written.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "tetpress/errors.hpp"
#include "tetpress/writers.hpp"
#include "writers/formats.hpp"
#include "writers/mesh_checks.hpp"

namespace tetpress {

namespace detail {

std::vector<int32_t> regions_present(const TetMesh& mesh) {
  std::vector<int32_t> r = mesh.tet_region;
  std::sort(r.begin(), r.end());
  r.erase(std::unique(r.begin(), r.end()), r.end());
  return r;
}

std::string quoted_name(std::string name) {
  std::replace(name.begin(), name.end(), '"', '\'');
  std::replace(name.begin(), name.end(), '\n', ' ');
  return name;
}

}  // namespace detail

std::string region_name(const TetMesh& mesh, int32_t region) {
  if (region == 0) {
    return "exterior";
  }
  const auto it = mesh.region_names.find(region);
  if (it != mesh.region_names.end() && !it->second.empty()) {
    return it->second;
  }
  return fmt::format("region {}", region);
}

std::string patch_name(const TetMesh& mesh, const FacePatch& patch) {
  // Lower id first, as the shared models name their pairs ("exterior|salt"); the triangles
  // themselves stay oriented out of patch.a.
  return region_name(mesh, std::min(patch.a, patch.b)) + "|" + region_name(mesh, std::max(patch.a, patch.b));
}

namespace {

enum class Format { kMsh, kMedit, kVtu, kTetgen };

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

void write_tet_mesh(const std::filesystem::path& path, const TetMesh& mesh, const WriteOptions& options) {
  const std::string ext = lower(path.extension().string());
  Format format;
  if (ext == ".msh") {
    format = Format::kMsh;
  } else if (ext == ".mesh") {
    format = Format::kMedit;
  } else if (ext == ".vtu") {
    format = Format::kVtu;
  } else if (ext == ".node" || ext == ".ele") {
    format = Format::kTetgen;
  } else {
    throw InvalidInput(fmt::format("{}: unknown output format \"{}\" (supported: .msh .mesh .vtu .node .ele)",
                                   path.string(), ext));
  }
  if (format == Format::kMsh && options.msh_version != "4.1" && options.msh_version != "2.2") {
    throw InvalidInput(fmt::format("{}: unknown MSH version \"{}\" (supported: 4.1, 2.2)", path.string(),
                                   options.msh_version));
  }
  detail::check_tet_mesh(mesh, path.string());
  if (mesh.tets.empty()) {
    throw InvalidInput(fmt::format("{}: the mesh has no tetrahedra", path.string()));
  }
  std::vector<FacePatch> found;
  const std::vector<FacePatch>* boundary = &found;  // none for .vtu or without write_boundary
  if (options.write_boundary && format != Format::kVtu) {
    if (options.boundary != nullptr) {
      boundary = options.boundary;
    } else {
      found = boundary_faces(mesh);
    }
  }
  const std::vector<FacePatch>& patches = *boundary;

  std::vector<std::filesystem::path> targets;
  if (format == Format::kTetgen) {
    std::filesystem::path base = path;
    base.replace_extension();
    for (const char* e : {".node", ".ele", ".face"}) {
      if (std::string(e) == ".face" && !options.write_boundary) {
        continue;
      }
      std::filesystem::path p = base;
      p += e;
      targets.push_back(p);
    }
  } else {
    targets.push_back(path);
  }

  std::size_t current = 0;
  try {
    std::vector<std::unique_ptr<detail::OutputFile>> files;
    for (current = 0; current < targets.size(); ++current) {
      files.push_back(std::make_unique<detail::OutputFile>(targets[current]));
      detail::OutputFile& out = *files.back();
      switch (format) {
        case Format::kMsh:
          if (options.msh_version == "4.1") {
            detail::write_msh41(out, mesh, patches, options.binary);
          } else {
            detail::write_msh22(out, mesh, patches, options.binary);
          }
          break;
        case Format::kMedit:
          detail::write_medit(out, mesh, patches);
          break;
        case Format::kVtu:
          detail::write_vtu(out, mesh);
          break;
        case Format::kTetgen:
          if (current == 0) {
            detail::write_tetgen_node(out, mesh);
          } else if (current == 1) {
            detail::write_tetgen_ele(out, mesh);
          } else {
            detail::write_tetgen_face(out, patches);
          }
          break;
      }
      out.close();
    }
    for (auto& f : files) {
      f->commit();
    }
  } catch (const IoError&) {
    throw;
  } catch (const InvalidInput&) {
    throw;
  } catch (const std::exception& e) {
    throw IoError(fmt::format("{}: cannot write: {}", targets[std::min(current, targets.size() - 1)].string(),
                              e.what()));
  }
}

}  // namespace tetpress
