// The command-line input rule: one .msh file, one .json patch manifest, or one or more
// closed surface files (OBJ, OFF, STL, PLY) combined by nesting.
#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "tetpress/errors.hpp"
#include "tetpress/io.hpp"

namespace tetpress {

namespace {

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

BoundaryModel read_boundary_model(const std::vector<std::filesystem::path>& inputs) {
  if (inputs.empty()) throw InvalidInput("no input file");
  std::string source;
  std::size_t whole_models = 0;  // .msh and .json inputs
  for (const auto& input : inputs) {
    const std::string ext = lower_extension(input);
    if (ext == ".msh" || ext == ".json") ++whole_models;
    source += (source.empty() ? "" : ", ") + input.string();
  }
  if (whole_models > 0 && inputs.size() > 1) {
    throw InvalidInput(fmt::format("{}: a .msh or .json model must be the only input", source));
  }
  const std::string ext = lower_extension(inputs.front());
  if (ext == ".msh") return read_msh_surfaces(inputs.front());
  if (ext == ".json") return read_patch_manifest(inputs.front());

  std::vector<SurfaceMesh> surfaces;
  std::vector<std::string> names;
  surfaces.reserve(inputs.size());
  for (const auto& input : inputs) {
    surfaces.push_back(read_surface(input));
    names.push_back(input.stem().string());
  }
  BoundaryModel model = combine_closed_surfaces(surfaces, names);
  model.source = source;
  return model;
}

}  // namespace tetpress
