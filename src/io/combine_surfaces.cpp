// Several closed surfaces as one multi-region model: surface i bounds region i+1, nesting is
// found with winding numbers, each surface is oriented outward and faces its parent's region.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "tetpress/errors.hpp"
#include "tetpress/io.hpp"

namespace tetpress {

namespace {

// Winding number of p with respect to a surface (1 inside an outward closed surface).
double winding_number(const SurfaceMesh& s, const Vec3& p) {
  double total = 0.0;
  for (const Triangle& t : s.triangles) {
    total += solid_angle(p, s.vertices[static_cast<std::size_t>(t[0])],
                                     s.vertices[static_cast<std::size_t>(t[1])],
                                     s.vertices[static_cast<std::size_t>(t[2])]);
  }
  return total / (4.0 * std::numbers::pi);
}

double signed_volume(const SurfaceMesh& s) {
  double six = 0.0;
  const Vec3 origin = s.vertices.empty() ? Vec3{} : s.vertices.front();  // better conditioned than 0
  for (const Triangle& t : s.triangles) {
    six += signed_volume6(origin, s.vertices[static_cast<std::size_t>(t[0])],
                          s.vertices[static_cast<std::size_t>(t[1])],
                          s.vertices[static_cast<std::size_t>(t[2])]);
  }
  return six / 6.0;
}

// Up to 7 test points on surface `s`: centroids of triangles spread over its list.
std::vector<Vec3> sample_points(const SurfaceMesh& s) {
  std::vector<Vec3> points;
  const std::size_t n = s.triangles.size();
  const std::size_t samples = std::min<std::size_t>(n, 7);
  for (std::size_t k = 0; k < samples; ++k) {
    const Triangle& t = s.triangles[k * n / samples];
    points.push_back((s.vertices[static_cast<std::size_t>(t[0])] +
                      s.vertices[static_cast<std::size_t>(t[1])] +
                      s.vertices[static_cast<std::size_t>(t[2])]) /
                     3.0);
  }
  return points;
}

}  // namespace

BoundaryModel combine_closed_surfaces(const std::vector<SurfaceMesh>& surfaces,
                                      const std::vector<std::string>& names) {
  if (surfaces.empty()) throw InvalidInput("no surfaces to combine");
  if (!names.empty() && names.size() != surfaces.size()) {
    throw InvalidInput(fmt::format("{} surfaces but {} names", surfaces.size(), names.size()));
  }
  if (surfaces.size() >= static_cast<std::size_t>(std::numeric_limits<int32_t>::max())) {
    throw InvalidInput("too many surfaces");
  }
  const std::size_t n = surfaces.size();
  auto name_of = [&](std::size_t i) {
    return names.empty() || names[i].empty() ? fmt::format("region {}", i + 1) : names[i];
  };
  std::size_t total_vertices = 0;
  std::size_t total_triangles = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const SurfaceMesh& s = surfaces[i];
    if (s.triangles.empty()) throw InvalidInput(fmt::format("{}: no triangles", name_of(i)));
    for (const Triangle& t : s.triangles) {
      for (const int32_t v : t) {
        if (v < 0 || static_cast<std::size_t>(v) >= s.vertices.size()) {
          throw InvalidInput(fmt::format("{}: triangle vertex {} out of range ({} vertices)", name_of(i), v,
                                         s.vertices.size()));
        }
      }
    }
    total_vertices += s.vertices.size();
    total_triangles += s.triangles.size();
  }
  if (total_vertices >= static_cast<std::size_t>(std::numeric_limits<int32_t>::max()) ||
      total_triangles >= static_cast<std::size_t>(std::numeric_limits<int32_t>::max())) {
    throw InvalidInput("too many vertices or triangles");
  }

  // Orientation: an inside-out surface (negative volume) is flipped below.
  std::vector<double> volume(n);
  std::vector<double> orientation(n);
  for (std::size_t i = 0; i < n; ++i) {
    volume[i] = signed_volume(surfaces[i]);
    orientation[i] = volume[i] < 0.0 ? -1.0 : 1.0;
  }
  // Nesting: i is inside j when most of i's test points have |winding number| > 1/2 w.r.t. j.
  // The parent of i is the smallest (by enclosed volume) surface containing it.
  std::vector<int32_t> parent_region(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (n == 1) break;
    const std::vector<Vec3> points = sample_points(surfaces[i]);
    double best_volume = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      std::size_t inside = 0;
      for (const Vec3& p : points) {
        if (orientation[j] * winding_number(surfaces[j], p) > 0.5) ++inside;
      }
      if (2 * inside <= points.size()) continue;
      const double v = std::abs(volume[j]);
      if (v < best_volume) {
        best_volume = v;
        parent_region[i] = static_cast<int32_t>(j + 1);
      }
    }
  }

  BoundaryModel model;
  model.vertices.reserve(total_vertices);
  model.triangles.reserve(total_triangles);
  model.region_names[0] = "exterior";
  for (std::size_t i = 0; i < n; ++i) {
    const SurfaceMesh& s = surfaces[i];
    const auto offset = static_cast<int32_t>(model.vertices.size());
    model.vertices.insert(model.vertices.end(), s.vertices.begin(), s.vertices.end());
    const RegionPair pair{static_cast<int32_t>(i + 1), parent_region[i]};
    const auto patch = static_cast<int32_t>(model.patches.size());
    model.patches.push_back(Patch{name_of(i), pair});
    model.region_names[pair.from] = name_of(i);
    for (const Triangle& t : s.triangles) {
      if (orientation[i] < 0.0) {
        model.triangles.push_back({t[0] + offset, t[2] + offset, t[1] + offset});
      } else {
        model.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
      }
      model.triangle_regions.push_back(pair);
      model.triangle_patch.push_back(patch);
    }
  }
  return model;
}

}  // namespace tetpress
