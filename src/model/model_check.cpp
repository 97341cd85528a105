// Checks a boundary model: per-region closedness, orientation, pinched vertices, volumes,
// zero-area triangles and other defects; fixes inside-out closed surfaces.
#include "tetpress/model_check.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include <fmt/format.h>

#include "tetpress/edge_key.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/union_find.hpp"

namespace tetpress {
namespace {

constexpr std::size_t idx(int32_t i) { return static_cast<std::size_t>(i); }

// One use of an undirected edge by a triangle: direction +1 when the triangle runs lo -> hi.
struct EdgeUse {
  uint64_t key;
  int32_t triangle;
  int8_t direction;
};


std::vector<EdgeUse> sorted_edge_uses(const BoundaryModel& model) {
  std::vector<EdgeUse> uses;
  uses.reserve(model.triangles.size() * 3);
  for (std::size_t t = 0; t < model.triangles.size(); ++t) {
    const Triangle& tri = model.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const int32_t a = tri[idx(k)];
      const int32_t b = tri[idx((k + 1) % 3)];
      uses.push_back({edge_key(a, b), static_cast<int32_t>(t), static_cast<int8_t>(a < b ? 1 : -1)});
    }
  }
  std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return x.key != y.key ? x.key < y.key : x.triangle < y.triangle;
  });
  return uses;
}

// Sign of triangle t in region r's outward boundary: +1 (from == r), -1 (to == r), 0 (not in it).
int orientation_in(const RegionPair& pair, int32_t region) {
  if (pair.from == region) return 1;
  if (pair.to == region) return -1;
  return 0;
}

void require_valid_indices_and_pairs(const BoundaryModel& model) {
  const auto vertex_count = static_cast<int64_t>(model.vertices.size());
  if (model.triangle_regions.size() != model.triangles.size())
    throw InvalidInput(fmt::format("{}: {} region pairs for {} triangles", model.source,
                                   model.triangle_regions.size(), model.triangles.size()));
  for (std::size_t t = 0; t < model.triangles.size(); ++t) {
    for (const int32_t v : model.triangles[t]) {
      if (v < 0 || v >= vertex_count)
        throw InvalidInput(fmt::format("{}: triangle {} uses vertex {} out of range ({} vertices)",
                                       model.source, t, v, vertex_count));
    }
    const RegionPair& pair = model.triangle_regions[t];
    if (pair.from < 0 || pair.to < 0)
      throw InvalidInput(fmt::format("{}: triangle {} has a negative region id ({}, {})", model.source, t,
                                     pair.from, pair.to));
    if (pair.from == pair.to)
      throw InvalidInput(fmt::format("{}: triangle {} has region {} on both sides", model.source, t,
                                     pair.from));
  }
  for (std::size_t t = 0; t < model.triangles.size(); ++t) {
    for (const int32_t v : model.triangles[t]) {
      if (!is_finite(model.vertices[idx(v)]))
        throw InvalidInput(
            fmt::format("{}: vertex {} (counting from 0) has a non-finite coordinate", model.source, v));
    }
  }
}

bool is_zero_area(const BoundaryModel& model, const Triangle& tri, double threshold) {
  if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) return true;
  const Vec3 area = triangle_area_vector(model.vertices[idx(tri[0])], model.vertices[idx(tri[1])],
                                         model.vertices[idx(tri[2])]);
  return norm(area) <= threshold;
}

double zero_area_threshold(const BoundaryModel& model, double tolerance) {
  const double diagonal = bounding_box(model).diagonal();
  return tolerance * diagonal * diagonal;
}

std::vector<int32_t> sorted_regions(const BoundaryModel& model) {
  std::vector<int32_t> regions{0};
  for (const RegionPair& pair : model.triangle_regions) {
    regions.push_back(pair.from);
    regions.push_back(pair.to);
  }
  for (const auto& [id, name] : model.region_names) regions.push_back(id);
  std::sort(regions.begin(), regions.end());
  regions.erase(std::unique(regions.begin(), regions.end()), regions.end());
  return regions;
}

std::string region_label(const BoundaryModel& model, int32_t region) {
  const auto it = model.region_names.find(region);
  if (it != model.region_names.end() && !it->second.empty())
    return fmt::format("region {} ({})", region, it->second);
  return fmt::format("region {}", region);
}

// Vertices where region r's boundary triangles around the vertex form more than one fan.
std::vector<std::vector<int32_t>> pinched_vertices_per_region(const BoundaryModel& model,
                                                              const std::vector<int32_t>& regions) {
  const std::size_t n = model.vertices.size();
  std::vector<int32_t> offsets(n + 1, 0);
  for (const Triangle& tri : model.triangles)
    for (const int32_t v : tri) ++offsets[idx(v) + 1];
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  std::vector<int32_t> incident(idx(offsets.back()));
  std::vector<int32_t> fill(offsets.begin(), offsets.end() - 1);
  for (std::size_t t = 0; t < model.triangles.size(); ++t)
    for (const int32_t v : model.triangles[t]) incident[idx(fill[idx(v)]++)] = static_cast<int32_t>(t);

  std::vector<std::vector<int32_t>> pinched(regions.size());
  std::vector<int32_t> fan;
  for (std::size_t v = 0; v < n; ++v) {
    const auto begin = incident.begin() + offsets[v];
    const auto end = incident.begin() + offsets[v + 1];
    for (std::size_t r = 0; r < regions.size(); ++r) {
      fan.clear();
      for (auto it = begin; it != end; ++it)
        if (orientation_in(model.triangle_regions[idx(*it)], regions[r]) != 0) fan.push_back(*it);
      if (fan.size() < 2) continue;
      UnionFind components(fan.size());
      for (std::size_t i = 0; i < fan.size(); ++i) {
        for (std::size_t j = i + 1; j < fan.size(); ++j) {
          int shared = 0;
          for (const int32_t a : model.triangles[idx(fan[i])])
            for (const int32_t b : model.triangles[idx(fan[j])]) shared += (a == b) ? 1 : 0;
          if (shared >= 2) components.unite(static_cast<int32_t>(i), static_cast<int32_t>(j));
        }
      }
      if (!components.one_set()) pinched[r].push_back(static_cast<int32_t>(v));
    }
  }
  return pinched;
}

// Six times the signed volume of the tetrahedron from `centre` to the triangle: summed over a
// closed surface, its enclosed volume. The centre of the model's box keeps the terms small,
// so that no cancellation loses the volume of a model far from the origin.
double volume6_from(const BoundaryModel& model, const Triangle& tri, const Vec3& centre) {
  return dot(model.vertices[idx(tri[0])] - centre,
             cross(model.vertices[idx(tri[1])] - centre, model.vertices[idx(tri[2])] - centre));
}

ModelCheck describe(const BoundaryModel& model, int64_t dropped) {
  ModelCheck check;
  check.bbox = bounding_box(model);
  const Vec3 centre = check.bbox.center();
  check.defects.zero_area_triangles_dropped = dropped;
  const std::vector<int32_t> regions = sorted_regions(model);
  std::unordered_map<int32_t, std::size_t> slot;
  for (std::size_t r = 0; r < regions.size(); ++r) {
    slot[regions[r]] = r;
    RegionFacts facts;
    facts.id = regions[r];
    const auto it = model.region_names.find(regions[r]);
    facts.name = it != model.region_names.end() ? it->second : (regions[r] == 0 ? "exterior" : "");
    check.regions.push_back(facts);
  }

  // Triangles, patches and volume per region; triangles per ordered pair.
  std::vector<std::vector<int32_t>> region_patches(regions.size());
  std::map<std::pair<int32_t, int32_t>, int64_t> pair_counts;
  for (std::size_t t = 0; t < model.triangles.size(); ++t) {
    const RegionPair& pair = model.triangle_regions[t];
    ++pair_counts[{pair.from, pair.to}];
    const Triangle& tri = model.triangles[t];
    const double volume6 = volume6_from(model, tri, centre);
    for (const int32_t region : {pair.from, pair.to}) {
      RegionFacts& facts = check.regions[slot[region]];
      ++facts.boundary_triangles;
      facts.enclosed_volume += orientation_in(pair, region) * volume6 / 6.0;
      if (t < model.triangle_patch.size()) region_patches[slot[region]].push_back(model.triangle_patch[t]);
    }
  }
  for (std::size_t r = 0; r < regions.size(); ++r) {
    std::vector<int32_t>& patches = region_patches[r];
    std::sort(patches.begin(), patches.end());
    check.regions[r].patches = std::unique(patches.begin(), patches.end()) - patches.begin();
  }
  for (const auto& [key, count] : pair_counts) check.pairs.push_back({{key.first, key.second}, count});

  // Edges: manifoldness over all triangles, closedness and balance per region.
  const std::vector<EdgeUse> uses = sorted_edge_uses(model);
  std::vector<std::pair<int32_t, int32_t>> per_region;  // (region slot, count) and balance below
  for (std::size_t begin = 0; begin < uses.size();) {
    std::size_t end = begin;
    while (end < uses.size() && uses[end].key == uses[begin].key) ++end;
    const std::size_t valence = end - begin;
    if (valence == 1) ++check.defects.boundary_edges;
    if (valence > 2) ++check.defects.non_manifold_edges;
    std::map<std::size_t, std::pair<int64_t, int64_t>> count_and_balance;
    for (std::size_t u = begin; u < end; ++u) {
      const RegionPair& pair = model.triangle_regions[idx(uses[u].triangle)];
      for (const int32_t region : {pair.from, pair.to}) {
        auto& [count, balance] = count_and_balance[slot[region]];
        ++count;
        balance += orientation_in(pair, region) * uses[u].direction;
      }
    }
    for (const auto& [r, count_balance] : count_and_balance) {
      if (count_balance.first % 2 != 0) ++check.regions[r].open_edges;
      if (count_balance.second != 0) ++check.regions[r].unbalanced_edges;
    }
    begin = end;
  }

  const auto pinched = pinched_vertices_per_region(model, regions);
  std::vector<int32_t> all_pinched;
  for (std::size_t r = 0; r < regions.size(); ++r) {
    check.regions[r].pinched_vertices = static_cast<int64_t>(pinched[r].size());
    all_pinched.insert(all_pinched.end(), pinched[r].begin(), pinched[r].end());
  }
  std::sort(all_pinched.begin(), all_pinched.end());
  check.defects.pinched_vertices = std::unique(all_pinched.begin(), all_pinched.end()) - all_pinched.begin();

  // Duplicate triangles, unreferenced vertices, duplicate positions.
  std::vector<Triangle> sorted_triangles = model.triangles;
  for (Triangle& tri : sorted_triangles) std::sort(tri.begin(), tri.end());
  std::sort(sorted_triangles.begin(), sorted_triangles.end());
  for (std::size_t t = 1; t < sorted_triangles.size(); ++t)
    if (sorted_triangles[t] == sorted_triangles[t - 1]) ++check.defects.duplicate_triangles;
  std::vector<char> referenced(model.vertices.size(), 0);
  for (const Triangle& tri : model.triangles)
    for (const int32_t v : tri) referenced[idx(v)] = 1;
  check.defects.unreferenced_vertices = std::count(referenced.begin(), referenced.end(), 0);
  std::vector<std::array<double, 3>> positions;
  positions.reserve(model.vertices.size());
  for (std::size_t v = 0; v < model.vertices.size(); ++v)
    if (referenced[v]) positions.push_back({model.vertices[v].x, model.vertices[v].y, model.vertices[v].z});
  std::sort(positions.begin(), positions.end());
  for (std::size_t i = 1; i < positions.size(); ++i)
    if (positions[i] == positions[i - 1]) ++check.defects.duplicate_vertex_positions;
  return check;
}

// Winding number of p with respect to the given triangles (brute force, exact).
double winding_number(const BoundaryModel& model, const std::vector<int32_t>& triangles, const Vec3& p) {
  double total = 0.0;
  for (const int32_t t : triangles) {
    const Triangle& tri = model.triangles[idx(t)];
    total += solid_angle(p, model.vertices[idx(tri[0])], model.vertices[idx(tri[1])], model.vertices[idx(tri[2])]);
  }
  return total / (4.0 * std::numbers::pi);
}

// Flips the closed, consistently oriented surfaces of region r (bordering only the exterior)
// whose orientation disagrees with their nesting: outward at even depth, inward in a cavity.
int64_t fix_inside_out_surfaces(BoundaryModel& model, int32_t region, std::vector<std::string>& warnings) {
  std::vector<int32_t> members;
  for (std::size_t t = 0; t < model.triangles.size(); ++t) {
    const RegionPair& pair = model.triangle_regions[t];
    if (orientation_in(pair, region) == 0) continue;
    if (!faces_exterior(pair)) return 0;  // touches another region: not a lone surface
    members.push_back(static_cast<int32_t>(t));
  }
  // Edge-connected components of the region's boundary.
  std::unordered_map<int32_t, int32_t> local;
  for (std::size_t i = 0; i < members.size(); ++i) local[members[i]] = static_cast<int32_t>(i);
  UnionFind components(members.size());
  std::unordered_map<uint64_t, int32_t> first_on_edge;
  for (std::size_t i = 0; i < members.size(); ++i) {
    const Triangle& tri = model.triangles[idx(members[i])];
    for (int k = 0; k < 3; ++k) {
      const uint64_t key = edge_key(tri[idx(k)], tri[idx((k + 1) % 3)]);
      const auto [it, inserted] = first_on_edge.try_emplace(key, static_cast<int32_t>(i));
      if (!inserted) components.unite(it->second, static_cast<int32_t>(i));
    }
  }
  std::map<int32_t, std::vector<int32_t>> by_component;
  for (std::size_t i = 0; i < members.size(); ++i) by_component[components.find(static_cast<int32_t>(i))].push_back(members[i]);
  struct Surface {
    std::vector<int32_t> triangles;
    double volume = 0.0;  // outward from `region`
    Box3 box;
  };
  const Vec3 centre = bounding_box(model).center();
  std::vector<Surface> surfaces;
  for (auto& [root, triangles] : by_component) {
    Surface surface{std::move(triangles), 0.0, {}};
    for (const int32_t t : surface.triangles) {
      const Triangle& tri = model.triangles[idx(t)];
      surface.volume +=
          orientation_in(model.triangle_regions[idx(t)], region) * volume6_from(model, tri, centre) / 6.0;
      for (const int32_t v : tri) surface.box.extend(model.vertices[idx(v)]);
    }
    surfaces.push_back(std::move(surface));
  }
  // Surface s lies inside `other` when its box does and so do the first corners of up to
  // kProbes of its triangles spread over it; where they disagree the two surfaces cross (a
  // self-intersecting model: the solid is their union, and s is no cavity of `other`).
  constexpr std::size_t kProbes = 16;
  const auto inside = [&](const Surface& s, const Surface& other) {
    const bool box_inside = other.box.min.x <= s.box.min.x && other.box.min.y <= s.box.min.y &&
                            other.box.min.z <= s.box.min.z && s.box.max.x <= other.box.max.x &&
                            s.box.max.y <= other.box.max.y && s.box.max.z <= other.box.max.z;
    if (!box_inside) return false;
    const std::size_t probes = std::min(kProbes, s.triangles.size());
    for (std::size_t k = 0; k < probes; ++k) {
      const int32_t t = s.triangles[k * s.triangles.size() / probes];
      const Vec3& probe = model.vertices[idx(model.triangles[idx(t)][0])];
      if (std::abs(winding_number(model, other.triangles, probe)) <= 0.5) return false;
    }
    return true;
  };
  int64_t flipped = 0;
  for (std::size_t s = 0; s < surfaces.size(); ++s) {
    int depth = 0;
    for (std::size_t other = 0; other < surfaces.size(); ++other) {
      if (other == s || std::abs(surfaces[other].volume) <= std::abs(surfaces[s].volume)) continue;
      if (inside(surfaces[s], surfaces[other])) ++depth;
    }
    const bool want_positive = depth % 2 == 0;
    if ((surfaces[s].volume > 0.0) == want_positive || surfaces[s].volume == 0.0) continue;
    for (const int32_t t : surfaces[s].triangles) std::swap(model.triangles[idx(t)][1], model.triangles[idx(t)][2]);
    ++flipped;
    warnings.push_back(fmt::format("{}: a closed surface of {} ({} triangles) was inside out; flipped",
                                   model.source, region_label(model, region), surfaces[s].triangles.size()));
  }
  return flipped;
}

}  // namespace

bool ModelCheck::closed() const {
  return std::all_of(regions.begin(), regions.end(), [](const RegionFacts& r) { return r.closed(); });
}

ModelCheck check_model(BoundaryModel& model, const ModelCheckOptions& options) {
  require_valid_indices_and_pairs(model);
  if (model.triangles.empty()) throw InvalidInput(fmt::format("{}: no triangles", model.source));

  // Drop zero-area triangles (and their pairs/patch entries), keeping the order of the rest.
  const double threshold = zero_area_threshold(model, options.zero_area_tolerance);
  std::size_t kept = 0;
  const bool has_patches = model.triangle_patch.size() == model.triangles.size();
  for (std::size_t t = 0; t < model.triangles.size(); ++t) {
    if (is_zero_area(model, model.triangles[t], threshold)) continue;
    model.triangles[kept] = model.triangles[t];
    model.triangle_regions[kept] = model.triangle_regions[t];
    if (has_patches) model.triangle_patch[kept] = model.triangle_patch[t];
    ++kept;
  }
  const auto dropped = static_cast<int64_t>(model.triangles.size() - kept);
  model.triangles.resize(kept);
  model.triangle_regions.resize(kept);
  if (has_patches) model.triangle_patch.resize(kept);
  if (kept == 0) throw InvalidInput(fmt::format("{}: every triangle has zero area", model.source));

  std::vector<std::string> warnings;
  if (dropped > 0)
    warnings.push_back(fmt::format("{}: dropped {} zero-area triangle(s)", model.source, dropped));

  int64_t flipped = 0;
  if (options.fix_orientation) {
    const ModelCheck before = describe(model, dropped);
    for (const RegionFacts& region : before.regions) {
      if (region.id == 0 || !region.closed() || !region.oriented()) continue;
      flipped += fix_inside_out_surfaces(model, region.id, warnings);
    }
  }

  ModelCheck check = describe(model, dropped);
  check.defects.flipped_surfaces = flipped;
  check.warnings = std::move(warnings);
  if (check.defects.pinched_vertices > 0)
    check.warnings.push_back(fmt::format("{}: {} pinched (non-manifold) vertex(es)", model.source,
                                         check.defects.pinched_vertices));
  if (check.defects.duplicate_triangles > 0)
    check.warnings.push_back(
        fmt::format("{}: {} duplicate triangle(s)", model.source, check.defects.duplicate_triangles));

  if (options.allow_open) {
    // Not refused here, but said: the winding numbers of a surface take its orientation as given.
    for (const RegionFacts& region : check.regions) {
      if (region.id == 0 || region.oriented()) continue;
      check.warnings.push_back(fmt::format(
          "{}: the boundary of {} is not consistently oriented: {} edge(s) used twice in one direction (a "
          "flipped patch?); its winding numbers take each triangle as it is oriented",
          model.source, region_label(model, region.id), region.unbalanced_edges));
    }
  } else {
    // Name a real region before the exterior, whose boundary is the union of theirs.
    std::vector<RegionFacts> by_blame(check.regions.begin(), check.regions.end());
    std::stable_partition(by_blame.begin(), by_blame.end(), [](const RegionFacts& r) { return r.id != 0; });
    for (const RegionFacts& region : by_blame) {
      if (!region.closed())
        throw InvalidInput(fmt::format("{}: the boundary of {} is not closed: {} open edge(s); pass --allow-open to "
                                       "mesh the solid its winding numbers give",
                                       model.source, region_label(model, region.id), region.open_edges));
    }
    for (const RegionFacts& region : by_blame) {
      if (!region.oriented())
        throw InvalidInput(fmt::format(
            "{}: the boundary of {} is not consistently oriented: {} edge(s) used twice in one direction "
            "(region pairs swapped or a patch flipped?)",
            model.source, region_label(model, region.id), region.unbalanced_edges));
    }
    for (const RegionFacts& region : check.regions) {
      const bool wrong_sign = region.id == 0 ? region.enclosed_volume > 0.0 : region.enclosed_volume <= 0.0;
      if (wrong_sign)
        throw InvalidInput(fmt::format("{}: the boundary of {} encloses a volume of {:.6g} (wrong sign: its "
                                       "triangles' region pairs look swapped)",
                                       model.source, region_label(model, region.id), region.enclosed_volume));
    }
  }
  return check;
}

}  // namespace tetpress
