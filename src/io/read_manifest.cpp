// Patch-complex JSON manifest reader: one surface file per patch with its region pair,
// merged into one canonical model whose vertices are shared across patches.
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "io/text_reader.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/io.hpp"

// Regions used by a patch but missing from "regions" are accepted and named "region N".

namespace tetpress {

namespace {

using nlohmann::json;

std::string one_line(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return text;
}

int32_t region_id(const json& value, const std::string& file, std::size_t patch) {
  if (!value.is_number_integer()) {
    throw InvalidInput(fmt::format("{}: patch {}: region ids must be integers, found {}", file, patch,
                                   one_line(value.dump()).substr(0, 40)));
  }
  const int64_t id = value.get<int64_t>();
  if (id < 0) throw InvalidInput(fmt::format("{}: patch {}: negative region id {}", file, patch, id));
  if (id > std::numeric_limits<int32_t>::max()) {
    throw InvalidInput(fmt::format("{}: patch {}: region id {} too large", file, patch, id));
  }
  return static_cast<int32_t>(id);
}

}  // namespace

BoundaryModel read_patch_manifest(const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string text = io::read_file_bytes(path);
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InvalidInput(fmt::format("{}: bad JSON: {}", file, one_line(e.what())));
  }
  if (!doc.is_object()) throw InvalidInput(fmt::format("{}: the manifest is not a JSON object", file));

  std::map<int32_t, std::string> names;
  if (!doc.contains("regions")) throw InvalidInput(fmt::format("{}: missing key \"regions\"", file));
  const json& regions = doc["regions"];
  if (!regions.is_object())
    throw InvalidInput(fmt::format("{}: \"regions\" must be an object id -> name", file));
  for (const auto& [key, value] : regions.items()) {
    bool ok = false;
    const int64_t id = io::TextReader::parse_int(key, ok);
    if (!ok || id < 0 || id > std::numeric_limits<int32_t>::max()) {
      throw InvalidInput(
          fmt::format("{}: region id '{}' is not a non-negative integer", file, key.substr(0, 40)));
    }
    if (!value.is_string())
      throw InvalidInput(fmt::format("{}: the name of region {} is not a string", file, id));
    names[static_cast<int32_t>(id)] = value.get<std::string>();
  }

  if (!doc.contains("patches")) throw InvalidInput(fmt::format("{}: missing key \"patches\"", file));
  const json& patches = doc["patches"];
  if (!patches.is_array()) throw InvalidInput(fmt::format("{}: \"patches\" must be an array", file));
  if (patches.empty()) throw InvalidInput(fmt::format("{}: no patches", file));

  BoundaryModel model;
  model.source = file;
  model.region_names[0] = "exterior";
  const std::filesystem::path folder = path.parent_path();
  for (std::size_t i = 0; i < patches.size(); ++i) {
    const json& entry = patches[i];
    if (!entry.is_object()) throw InvalidInput(fmt::format("{}: patch {} is not an object", file, i));
    if (!entry.contains("file") || !entry["file"].is_string()) {
      throw InvalidInput(fmt::format("{}: patch {}: missing string key \"file\"", file, i));
    }
    if (!entry.contains("regions") || !entry["regions"].is_array() || entry["regions"].size() != 2) {
      throw InvalidInput(fmt::format("{}: patch {}: \"regions\" must be an array [a, b]", file, i));
    }
    const std::string patch_file = entry["file"].get<std::string>();
    const RegionPair pair{region_id(entry["regions"][0], file, i), region_id(entry["regions"][1], file, i)};
    if (pair.from == pair.to) {
      throw InvalidInput(
          fmt::format("{}: patch {} ({}): region {} on both sides", file, i, patch_file, pair.from));
    }
    const std::filesystem::path patch_path = folder / patch_file;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(patch_path, ec)) {
      throw InvalidInput(fmt::format("{}: patch {}: file {} not found", file, i, patch_path.string()));
    }
    const SurfaceMesh mesh = read_surface(patch_path);

    if (model.vertices.size() + mesh.vertices.size() >=
            static_cast<std::size_t>(std::numeric_limits<int32_t>::max()) ||
        model.triangles.size() + mesh.triangles.size() >=
            static_cast<std::size_t>(std::numeric_limits<int32_t>::max())) {
      throw InvalidInput(fmt::format("{}: too many vertices or triangles", file));
    }
    // Vertices shared with other patches are joined by canonicalize_boundary_model below.
    const auto offset = static_cast<int32_t>(model.vertices.size());
    model.vertices.insert(model.vertices.end(), mesh.vertices.begin(), mesh.vertices.end());
    const auto patch = static_cast<int32_t>(model.patches.size());
    model.patches.push_back(Patch{patch_file, pair});
    for (const Triangle& t : mesh.triangles) {
      Triangle merged{};
      for (std::size_t k = 0; k < 3; ++k) {
        const int32_t v = t[k];
        if (v < 0 || static_cast<std::size_t>(v) >= mesh.vertices.size()) {
          throw InvalidInput(fmt::format("{}: vertex index {} out of range", patch_path.string(), v));
        }
        merged[k] = offset + v;
      }
      model.triangles.push_back(merged);
      model.triangle_regions.push_back(pair);
      model.triangle_patch.push_back(patch);
    }
    for (const int32_t r : {pair.from, pair.to}) {
      if (r == 0 || model.region_names.contains(r)) continue;
      const auto named = names.find(r);
      model.region_names[r] = named != names.end() ? named->second : fmt::format("region {}", r);
    }
  }
  canonicalize_boundary_model(model);
  return model;
}

}  // namespace tetpress
