// The solid of an open or self-intersecting surface: triangle roles from the winding numbers
// of their sides, the union of the winding solid and the sheets' plates, caps over holes.
#include "tetpress/winding_solid.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "tetpress/errors.hpp"
#include "tetpress/union_find.hpp"

namespace tetpress {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kCoarseBeta = 2.0;
constexpr double kCoarseMargin = 0.1;

BoundaryModel subset(const BoundaryModel& surface, const std::vector<int32_t>& triangles) {
  BoundaryModel part;
  part.vertices = surface.vertices;
  part.source = surface.source;
  part.region_names = surface.region_names;
  part.patches = {{"part", {1, 0}}};
  for (const int32_t t : triangles) {
    part.triangles.push_back(surface.triangles[static_cast<std::size_t>(t)]);
    part.triangle_regions.push_back({1, 0});
    part.triangle_patch.push_back(0);
  }
  return part;
}

Vec3 unit_normal(const BoundaryModel& surface, std::size_t t) {
  const Triangle& tri = surface.triangles[t];
  return normalized(triangle_area_vector(surface.vertices[static_cast<std::size_t>(tri[0])],
                                         surface.vertices[static_cast<std::size_t>(tri[1])],
                                         surface.vertices[static_cast<std::size_t>(tri[2])]));
}

// Per triangle, bit k set when its edge k (corners k, k+1) belongs to no other triangle.
std::vector<uint8_t> open_edge_bits(const BoundaryModel& surface) {
  struct EdgeUse {
    int32_t a, b, triangle, edge;
  };
  std::vector<EdgeUse> uses;
  uses.reserve(3 * surface.triangles.size());
  for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
    const Triangle& tri = surface.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const int32_t u = tri[static_cast<std::size_t>(k)], v = tri[static_cast<std::size_t>((k + 1) % 3)];
      uses.push_back({std::min(u, v), std::max(u, v), static_cast<int32_t>(t), k});
    }
  }
  std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return x.a != y.a ? x.a < y.a : (x.b != y.b ? x.b < y.b : x.triangle < y.triangle);
  });
  std::vector<uint8_t> bits(surface.triangles.size(), 0);
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    while (j < uses.size() && uses[j].a == uses[i].a && uses[j].b == uses[i].b) ++j;
    if (j - i == 1) bits[static_cast<std::size_t>(uses[i].triangle)] |= static_cast<uint8_t>(1u << uses[i].edge);
    i = j;
  }
  return bits;
}

// Per surface triangle: 1 when it crosses another one.
std::vector<uint8_t> crossing_triangles(const BoundaryModel& surface) {
  std::vector<uint8_t> crossing(surface.triangles.size(), 0);
  const SelfIntersectionReport crossings = count_self_intersections(surface, std::numeric_limits<int>::max());
  for (const auto& [a, b] : crossings.examples) {
    crossing[static_cast<std::size_t>(a)] = 1;
    crossing[static_cast<std::size_t>(b)] = 1;
  }
  return crossing;
}

// Per bounding triangle (`bounding`, from `surface`'s triangles `from`): 1 when it crosses no
// triangle of the surface (`crossing`, per surface triangle) and has no open edge among the
// bounding ones.
std::vector<uint8_t> clean_triangles(const std::vector<uint8_t>& crossing, const BoundaryModel& bounding,
                                     const std::vector<int32_t>& from) {
  const std::vector<uint8_t> open = open_edge_bits(bounding);
  std::vector<uint8_t> clean(from.size(), 0);
  for (std::size_t k = 0; k < from.size(); ++k) clean[k] = open[k] == 0 && !crossing[static_cast<std::size_t>(from[k])];
  return clean;
}

}  // namespace

namespace {

// The mean winding number of the two sides of surface triangle t, at this beta (just off its
// centroid).
double side_mean(const WindingNumbers& winding, const BoundaryModel& surface, std::size_t t, double beta) {
  const Triangle& tri = surface.triangles[t];
  const Vec3& a = surface.vertices[static_cast<std::size_t>(tri[0])];
  const Vec3& b = surface.vertices[static_cast<std::size_t>(tri[1])];
  const Vec3& c = surface.vertices[static_cast<std::size_t>(tri[2])];
  const Vec3 area = triangle_area_vector(a, b, c);
  const double len = norm(area);
  if (!(len > 0.0)) return 0.5;  // no sides: as a closed surface's triangle
  const Vec3 offset = (1e-4 * longest_side(a, b, c) / len) * area;
  const Vec3 centroid = (a + b + c) / 3.0;
  // Across the triangle w jumps by 1 (its own solid angle goes from -2 pi to 2 pi), so the
  // mean of the two sides is the inner side's value less 1/2, up to O(offset).
  return winding.fast_region(centroid - offset, 1, beta) - 0.5;
}

}  // namespace

std::vector<double> mean_side_winding(const BoundaryModel& surface, const WindingParams& params) {
  const WindingNumbers winding(surface, params);
  std::vector<double> mean(surface.triangles.size(), 0.0);
  tbb::parallel_for(std::size_t{0}, surface.triangles.size(),
                    [&](std::size_t t) { mean[t] = side_mean(winding, surface, t, params.beta); });
  return mean;
}

struct WindingSolid::Impl {
  WindingSolidParams params;
  std::vector<TriangleRole> roles;
  std::vector<uint8_t> crossing;  // per surface triangle: it crosses another
  WindingSolidStats stats;
  std::optional<WindingNumbers> winding;     // bounding + internal triangles
  std::optional<BoundaryDistance> bounding;  // the targets
  std::vector<int32_t> bounding_triangle;    // its triangles in the surface
  std::vector<uint8_t> rim_edges;            // per bounding triangle: open_edge_bits
  std::vector<uint8_t> rim_corners;          // per bounding triangle: bit k when corner k is on an open edge
  std::vector<Vec3> bounding_normal;
  // Clean boundary: a bounding triangle that crosses no other and has no open edge among the
  // bounding ones; a vertex whose triangles are all clean bounding ones. The side of a point
  // whose nearest bounding point lies inside a clean triangle, or on an edge or corner of
  // clean vertices, is that of the pseudo-normals there: the segment to that point meets no
  // other part of the solid's boundary, and the boundary is a clean surface around it.
  std::vector<uint8_t> clean_triangle;   // per bounding triangle
  std::vector<uint8_t> clean_vertex;     // per surface vertex
  std::vector<Triangle> bounding_corners;  // per bounding triangle
  bool clean_feature(std::size_t k, const TriangleFeature& feature) const {
    const Triangle& t = bounding_corners[k];
    const auto vertex_ok = [&](int corner) { return clean_vertex[static_cast<std::size_t>(t[static_cast<std::size_t>(corner)])] != 0; };
    switch (feature.kind) {
      case FeatureKind::face: return clean_triangle[k] != 0;
      case FeatureKind::edge: return vertex_ok(feature.index) && vertex_ok((feature.index + 1) % 3);
      case FeatureKind::vertex: return vertex_ok(feature.index);
    }
    return false;
  }
  std::optional<BoundaryDistance> sheets;
  std::vector<Vec3> sheet_normal;

  // w of the solid (region 1): at this beta, and at the set one.
  double w_beta(const Vec3& p, double beta) const { return winding ? winding->fast_region(p, 1, beta) : 0.0; }
  double w(const Vec3& p) const { return w_beta(p, params.winding.beta); }
  // w(p) >= 1/2, first at a coarse beta (the second-order field at beta = 2 is within 8e-3
  // of the exact sums on the shared models' test points), at the set beta only near 1/2.
  bool inside_winding(const Vec3& p) const {
    if (!winding) return false;
    const double coarse = w_beta(p, kCoarseBeta);
    if (std::abs(coarse - 0.5) > kCoarseMargin) return coarse > 0.5;
    return w(p) >= 0.5;
  }
  // w at the set beta and its gradient (the hierarchical sum's terms differentiated: one
  // traversal, where central differences took six). It replaced differences of a quarter
  // finest edge (ogre -l 13 focused, with nearest_point's hint: 51.8 -> 37.6 s, the
  // improvement 33.3 -> 21.9 s; -l 14 117 -> 39 s). Minimum angles moved about as much as a 4%
  // change of that step moved them (the own torus-and-ball -l 12 / 14: 25.82 / 26.01 degrees
  // at 0.24, 26.08 / 25.79 at 0.25, 25.53 / 24.32 at 0.26; 25.11 / 25.38 with the gradient;
  // homer with 3 holes 28.04 / 28.19 / 28.17 and 28.04).
  double w_and_gradient(const Vec3& p, Vec3& g) const {
    if (!winding) {
      g = Vec3{};
      return 0.0;
    }
    return winding->fast_region_gradient(p, 1, params.winding.beta, g);
  }
  // Newton steps from p to the w = 1/2 level set, each at most max_step long; nullopt when
  // they do not get there. A step that does not reduce |w - 1/2| ends the search: near the
  // level set Newton's steps shrink it, so the level set is out of reach from here (a step
  // crossed the input surface, where w jumps by 1, or the field is too flat). The point before
  // that step is taken when it is within 1e-3, as after the last step. On ogre -e 1% 72% of
  // the searches failed, most after all 8 steps. A step that takes the search farther than
  // `reach` from p ends it too (the caller takes no point that far). The normal is that of the
  // gradient found; central differences of a quarter finest edge for it instead (the field
  // averaged) gave ogre -l 15 22.99 / 134.02 degrees against 23.82 / 132.29.
  std::optional<std::pair<Vec3, Vec3>> onto_level_set(const Vec3& p, double max_step, double reach) const {
    Vec3 q = p, previous_q;
    Vec3 previous_g;
    double previous_f = std::numeric_limits<double>::infinity();
    for (int iteration = 0; iteration < 8; ++iteration) {
      Vec3 g;
      const double f = w_and_gradient(q, g) - 0.5;
      if (!(std::abs(f) < std::abs(previous_f))) {
        if (std::abs(previous_f) < 1e-3) return std::pair{previous_q, -1.0 * normalized(previous_g)};
        return std::nullopt;
      }
      const double g2 = squared_norm(g);
      if (!(g2 > 0.0)) return std::nullopt;
      if (std::abs(f) < 1e-4) return std::pair{q, (-1.0 / std::sqrt(g2)) * g};
      previous_q = q;
      previous_g = g;
      previous_f = f;
      Vec3 step = (f / g2) * g;
      const double len = norm(step);
      if (len > max_step) step = (max_step / len) * step;
      q -= step;
      if (squared_norm(q - p) > reach * reach) return std::nullopt;
    }
    Vec3 g;
    return std::abs(w_and_gradient(q, g) - 0.5) < 1e-3 ? std::optional(std::pair{q, -1.0 * normalized(g)}) : std::nullopt;
  }
  SolidTarget target(const Vec3& p, bool side, int32_t hint) const;
  bool on_rim(std::size_t k, const TriangleFeature& feature) const {
    switch (feature.kind) {
      case FeatureKind::face: return false;
      case FeatureKind::edge: return (rim_edges[k] >> feature.index) & 1;
      case FeatureKind::vertex: return (rim_corners[k] >> feature.index) & 1;
    }
    return false;
  }
};

WindingSolid::WindingSolid(const BoundaryModel& surface, const WindingSolidParams& params)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.params = params;
  if (params.sheet_half_thickness < 0.0 || !std::isfinite(params.sheet_half_thickness))
    throw InvalidInput("winding solid: sheet_half_thickness must be >= 0");
  for (const RegionPair& pair : surface.triangle_regions)
    if (pair.from != 1 || pair.to != 0) throw InvalidInput("winding solid: the surface must separate region 1 from 0");
  // The means at a coarse beta, again at the set one where they come near a threshold.
  const WindingNumbers all(surface, params.winding);
  std::vector<double> mean(surface.triangles.size());
  tbb::parallel_for(std::size_t{0}, surface.triangles.size(), [&](std::size_t t) {
    mean[t] = side_mean(all, surface, t, std::min(kCoarseBeta, params.winding.beta));
    if (std::abs(mean[t] - params.sheet_below) < kCoarseMargin || std::abs(mean[t] - params.internal_from) < kCoarseMargin)
      mean[t] = side_mean(all, surface, t, params.winding.beta);
  });
  m.roles.resize(surface.triangles.size());
  std::vector<int32_t> solid, sheet;
  for (std::size_t t = 0; t < mean.size(); ++t) {
    const TriangleRole role = mean[t] < params.sheet_below     ? TriangleRole::sheet
                              : mean[t] >= params.internal_from ? TriangleRole::internal
                                                                : TriangleRole::bounding;
    m.roles[t] = role;
    if (role == TriangleRole::bounding) m.bounding_triangle.push_back(static_cast<int32_t>(t));
    if (role != TriangleRole::sheet) solid.push_back(static_cast<int32_t>(t));
    if (role == TriangleRole::sheet) sheet.push_back(static_cast<int32_t>(t));
    ++(role == TriangleRole::bounding ? m.stats.bounding : role == TriangleRole::internal ? m.stats.internal : m.stats.sheet);
  }
  m.crossing = crossing_triangles(surface);
  const std::vector<uint8_t> open = open_edge_bits(surface);
  std::vector<uint8_t> rim_vertex(surface.vertices.size(), 0);
  for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      if (!((open[t] >> k) & 1)) continue;
      ++m.stats.open_edges;
      rim_vertex[static_cast<std::size_t>(surface.triangles[t][static_cast<std::size_t>(k)])] = 1;
      rim_vertex[static_cast<std::size_t>(surface.triangles[t][static_cast<std::size_t>((k + 1) % 3)])] = 1;
    }
  }
  if (!solid.empty()) m.winding.emplace(subset(surface, solid), params.winding);
  if (!m.bounding_triangle.empty()) {
    const BoundaryModel bounding = subset(surface, m.bounding_triangle);
    // The pseudo-normals give the side where the surface is clean, w elsewhere: no winding
    // numbers of the bounding triangles alone.
    DistanceParams bounding_params;
    bounding_params.winding_numbers = false;
    m.bounding.emplace(bounding, bounding_params);
    m.clean_triangle = clean_triangles(m.crossing, bounding, m.bounding_triangle);
    m.clean_vertex.assign(surface.vertices.size(), 1);
    for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
      if (m.roles[t] == TriangleRole::bounding) continue;
      for (const int32_t v : surface.triangles[t]) m.clean_vertex[static_cast<std::size_t>(v)] = 0;
    }
    for (std::size_t k = 0; k < bounding.triangles.size(); ++k) {
      if (m.clean_triangle[k]) continue;
      for (const int32_t v : bounding.triangles[k]) m.clean_vertex[static_cast<std::size_t>(v)] = 0;
    }
    m.bounding_corners = bounding.triangles;
    for (const int32_t t : m.bounding_triangle) {
      const auto u = static_cast<std::size_t>(t);
      m.rim_edges.push_back(open[u]);
      uint8_t corners = 0;
      for (int k = 0; k < 3; ++k)
        if (rim_vertex[static_cast<std::size_t>(surface.triangles[u][static_cast<std::size_t>(k)])]) corners |= static_cast<uint8_t>(1u << k);
      m.rim_corners.push_back(corners);
      m.bounding_normal.push_back(unit_normal(surface, u));
    }
  }
  if (!sheet.empty() && params.sheet_half_thickness > 0.0) {
    DistanceParams closest_only;  // closest points: no side
    closest_only.sides = false;
    m.sheets.emplace(subset(surface, sheet), closest_only);
    for (const int32_t t : sheet) m.sheet_normal.push_back(unit_normal(surface, static_cast<std::size_t>(t)));
  }
}

WindingSolid::~WindingSolid() = default;
WindingSolid::WindingSolid(WindingSolid&&) noexcept = default;
WindingSolid& WindingSolid::operator=(WindingSolid&&) noexcept = default;

double WindingSolid::winding_number(const Vec3& p) const { return impl_->w(p); }

bool WindingSolid::inside(const Vec3& p) const {
  const Impl& m = *impl_;
  if (m.inside_winding(p)) return true;
  return m.sheets && m.sheets->any_within(p, m.params.sheet_half_thickness);
}

SolidTarget WindingSolid::target(const Vec3& p) const { return impl_->target(p, true, -1); }
SolidTarget WindingSolid::nearest_point(const Vec3& p, int32_t hint) const { return impl_->target(p, false, hint); }

SolidTarget WindingSolid::Impl::target(const Vec3& p, bool side, int32_t hint) const {
  const Impl& m = *this;
  // The nearest plate's boundary point (a plate: a sheet thickened by sheet_half_thickness
  // each way) and its signed distance.
  std::optional<SolidTarget> plate;
  if (m.sheets) {
    const NearestResult r = m.sheets->closest(p);
    if (r.triangle >= 0) {
      const double half = m.params.sheet_half_thickness;
      Vec3 out = p - r.closest;
      const double len = norm(out);
      out = len > 0.0 ? (1.0 / len) * out : m.sheet_normal[static_cast<std::size_t>(r.triangle)];
      plate = SolidTarget{r.distance - half, r.closest + half * out, out, false};
    }
  }
  SolidTarget best;
  best.signed_distance = kInf;
  if (m.bounding) {
    NearestResult r = side ? m.bounding->nearest_by_pseudo_normals(p, hint) : m.bounding->closest(p, hint);
    // Without `side` the side decides only between the solid and a plate that could be nearer
    // than the bounding point (the signed distance is then at most the unsigned one).
    if (!side && plate && plate->signed_distance < r.distance && r.triangle >= 0) {
      side = true;
      r = m.bounding->nearest_by_pseudo_normals(p, r.triangle);
    }
    if (r.triangle >= 0) {
      const auto k = static_cast<std::size_t>(r.triangle);
      bool inside = false;
      if (side) inside = m.clean_feature(k, r.feature) && r.region >= 0 ? r.region != 0 : m.inside_winding(p);
      const double sign = inside ? -1.0 : 1.0;
      best = {sign * r.distance, r.closest, m.bounding_normal[k], false, r.triangle};
      if (m.params.cap_step > 0.0 && m.on_rim(k, r.feature)) {
        // Only a cap point nearer than the bounding one is taken: a search that wanders
        // twice as far is given up.
        if (const auto cap = m.onto_level_set(p, std::max(r.distance, m.params.cap_step), 2.0 * r.distance)) {
          const double d = norm(cap->first - p);
          if (d < r.distance) best = {sign * d, cap->first, cap->second, true, r.triangle};
        }
      }
    }
  }
  if (plate && plate->signed_distance < best.signed_distance) {
    const int32_t nearest_bounding = best.bounding_triangle;
    best = *plate;
    best.bounding_triangle = nearest_bounding;
  }
  return best;
}

HoleFacts hole_facts(const BoundaryModel& surface) {
  const std::vector<uint8_t> open = open_edge_bits(surface);
  UnionFind loops(surface.vertices.size());
  std::vector<std::pair<int32_t, double>> edges;  // (a vertex, length) per open edge
  for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      if (!((open[t] >> k) & 1)) continue;
      const int32_t a = surface.triangles[t][static_cast<std::size_t>(k)];
      const int32_t b = surface.triangles[t][static_cast<std::size_t>((k + 1) % 3)];
      loops.unite(a, b);
      edges.emplace_back(a, norm(surface.vertices[static_cast<std::size_t>(a)] - surface.vertices[static_cast<std::size_t>(b)]));
    }
  }
  std::map<int32_t, double> perimeter;
  for (const auto& [a, length] : edges) perimeter[loops.find(a)] += length;
  HoleFacts facts;
  for (const auto& [root, length] : perimeter) facts.perimeters.push_back(length);
  std::sort(facts.perimeters.begin(), facts.perimeters.end(), std::greater<>());
  return facts;
}

double winding_volume(const WindingSolid& solid, const Box3& box, int cells) {
  if (cells < 1) throw InvalidInput("winding volume: cells must be >= 1");
  if (box.empty()) return 0.0;
  const Vec3 size = box.size();
  const auto n = static_cast<std::size_t>(cells);
  const int64_t inside = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n * n * n, 1024), int64_t{0},
      [&](const auto& r, int64_t count) {
        for (std::size_t c = r.begin(); c < r.end(); ++c) {
          const Vec3 p = box.min + Vec3{size.x * ((static_cast<double>(c % n) + 0.5) / cells),
                                        size.y * ((static_cast<double>((c / n) % n) + 0.5) / cells),
                                        size.z * ((static_cast<double>(c / (n * n)) + 0.5) / cells)};
          count += solid.inside(p) ? 1 : 0;
        }
        return count;
      },
      [](int64_t a, int64_t b) { return a + b; });
  return static_cast<double>(inside) * (size.x * size.y * size.z) / static_cast<double>(n * n * n);
}

const std::vector<TriangleRole>& WindingSolid::roles() const { return impl_->roles; }
WindingSolidStats WindingSolid::stats() const { return impl_->stats; }

const std::vector<uint8_t>& WindingSolid::crossing() const { return impl_->crossing; }

bool WindingSolid::separates(const Vec3& p, const Vec3& unit_normal, double offset) const {
  const Impl& m = *impl_;
  return m.inside_winding(p + offset * unit_normal) != m.inside_winding(p - offset * unit_normal);
}

}  // namespace tetpress
