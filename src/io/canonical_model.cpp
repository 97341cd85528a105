// The canonical form of a boundary model: coordinates rounded to 16 significant digits and
// welded, triangles and patches in a geometric order, so every input form gives one model.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>

#include "tetpress/errors.hpp"
#include "tetpress/io.hpp"

// Why 16 digits: Gmsh writes node coordinates with 16 significant digits ("%.16g"), the
// shared patch OFF files hold the same doubles with 17 (exact). Rounding both to 16 digits
// (correctly rounded from the exact binary value) gives the same double from either file,
// moves a coordinate by at most half a unit of the 16th digit (about one ulp) and leaves
// any value read from a decimal of 16 or fewer digits unchanged.

namespace tetpress {

namespace {

// An unsigned key whose order is the numeric order of the doubles (total: NaNs sort last
// or first by sign, -0.0 was already turned into +0.0).
uint64_t ordered_bits(double c) {
  uint64_t u = 0;
  std::memcpy(&u, &c, sizeof(double));
  return (u >> 63) != 0 ? ~u : (u | (uint64_t{1} << 63));
}

using PositionKey = std::array<uint64_t, 3>;

struct PositionKeyHash {
  std::size_t operator()(const PositionKey& k) const {
    uint64_t h = 0x9e3779b97f4a7c15ULL;
    for (const uint64_t b : k) h = (h ^ b) * 0x100000001b3ULL + (h >> 29);
    return static_cast<std::size_t>(h);
  }
};

PositionKey key_of(const Vec3& p) {
  return {ordered_bits(p.x), ordered_bits(p.y), ordered_bits(p.z)};
}

// A triangle by the ranks of its vertices (rotated to the smallest rotation) and regions.
using TriangleKey = std::array<int64_t, 5>;

}  // namespace

double canonical_coordinate(double c) {
  if (!std::isfinite(c)) return c;
  std::array<char, 40> text{};
  const auto written =
      std::to_chars(text.data(), text.data() + text.size(), c, std::chars_format::scientific, 15);
  double rounded = c;
  std::from_chars(text.data(), written.ptr, rounded);
  return rounded + 0.0;  // -0.0 -> +0.0
}

void canonicalize_boundary_model(BoundaryModel& model) {
  const std::size_t n_triangles = model.triangles.size();
  const std::size_t n_vertices = model.vertices.size();
  if (model.triangle_regions.size() != n_triangles) {
    throw InvalidInput(fmt::format("{}: {} region pairs for {} triangles", model.source,
                                   model.triangle_regions.size(), n_triangles));
  }
  const bool has_patches = !model.triangle_patch.empty();
  if (has_patches && model.triangle_patch.size() != n_triangles) {
    throw InvalidInput(fmt::format("{}: {} patch indices for {} triangles", model.source,
                                   model.triangle_patch.size(), n_triangles));
  }
  for (std::size_t t = 0; t < n_triangles; ++t) {
    for (const int32_t v : model.triangles[t]) {
      if (v < 0 || static_cast<std::size_t>(v) >= n_vertices) {
        throw InvalidInput(fmt::format("{}: triangle {} vertex {} out of range ({} vertices)", model.source,
                                       t, v, n_vertices));
      }
    }
    if (has_patches) {
      const int32_t p = model.triangle_patch[t];
      if (p < 0 || static_cast<std::size_t>(p) >= model.patches.size()) {
        throw InvalidInput(fmt::format("{}: triangle {} patch {} out of range ({} patches)", model.source, t,
                                       p, model.patches.size()));
      }
    }
  }

  // 1. Round and weld: `unique_of[v]` indexes the distinct rounded positions.
  std::vector<Vec3> unique;
  std::vector<int32_t> unique_of(n_vertices);
  {
    std::unordered_map<PositionKey, int32_t, PositionKeyHash> index_of;
    index_of.reserve(n_vertices);
    for (std::size_t v = 0; v < n_vertices; ++v) {
      Vec3 p = model.vertices[v];
      for (int axis = 0; axis < 3; ++axis) p[axis] = canonical_coordinate(p[axis]);
      const auto [it, inserted] = index_of.emplace(key_of(p), static_cast<int32_t>(unique.size()));
      if (inserted) unique.push_back(p);
      unique_of[v] = it->second;
    }
  }
  // Rank of each distinct position in lexicographic (x, y, z) order.
  std::vector<int32_t> rank(unique.size());
  {
    std::vector<int32_t> order(unique.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int32_t a, int32_t b) {
      return key_of(unique[static_cast<std::size_t>(a)]) < key_of(unique[static_cast<std::size_t>(b)]);
    });
    for (std::size_t i = 0; i < order.size(); ++i)
      rank[static_cast<std::size_t>(order[i])] = static_cast<int32_t>(i);
  }

  // 2. Each triangle as its smallest rotation (orientation kept), by position ranks.
  std::vector<Triangle> rotated(n_triangles);
  std::vector<TriangleKey> key(n_triangles);
  for (std::size_t t = 0; t < n_triangles; ++t) {
    Triangle u{};
    for (std::size_t k = 0; k < 3; ++k) u[k] = unique_of[static_cast<std::size_t>(model.triangles[t][k])];
    auto ranks_of = [&](const Triangle& tri) {
      return std::array<int32_t, 3>{rank[static_cast<std::size_t>(tri[0])],
                                    rank[static_cast<std::size_t>(tri[1])],
                                    rank[static_cast<std::size_t>(tri[2])]};
    };
    Triangle best = u;
    for (int turn = 1; turn < 3; ++turn) {
      std::rotate(u.begin(), u.begin() + 1, u.end());
      if (ranks_of(u) < ranks_of(best)) best = u;
    }
    rotated[t] = best;
    const auto r = ranks_of(best);
    key[t] = {r[0], r[1], r[2], model.triangle_regions[t].from, model.triangle_regions[t].to};
  }

  // 3. Patches ordered by their sorted triangle keys (empty patches last, in their order).
  std::vector<int32_t> patch_rank;
  if (has_patches) {
    const std::size_t n_patches = model.patches.size();
    std::vector<std::vector<TriangleKey>> keys(n_patches);
    for (std::size_t t = 0; t < n_triangles; ++t)
      keys[static_cast<std::size_t>(model.triangle_patch[t])].push_back(key[t]);
    for (auto& k : keys) std::sort(k.begin(), k.end());
    std::vector<int32_t> order(n_patches);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int32_t a, int32_t b) {
      const auto& ka = keys[static_cast<std::size_t>(a)];
      const auto& kb = keys[static_cast<std::size_t>(b)];
      if (ka.empty() != kb.empty()) return kb.empty();
      if (ka != kb) return ka < kb;
      const RegionPair& ra = model.patches[static_cast<std::size_t>(a)].regions;
      const RegionPair& rb = model.patches[static_cast<std::size_t>(b)].regions;
      return std::make_pair(ra.from, ra.to) < std::make_pair(rb.from, rb.to);
    });
    patch_rank.resize(n_patches);
    std::vector<Patch> patches;
    patches.reserve(n_patches);
    for (std::size_t i = 0; i < n_patches; ++i) {
      patch_rank[static_cast<std::size_t>(order[i])] = static_cast<int32_t>(i);
      patches.push_back(std::move(model.patches[static_cast<std::size_t>(order[i])]));
    }
    model.patches = std::move(patches);
  }

  // 4. Triangles by (patch, key); vertices numbered in order of first use.
  std::vector<int32_t> order(n_triangles);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int32_t a, int32_t b) {
    const auto ia = static_cast<std::size_t>(a);
    const auto ib = static_cast<std::size_t>(b);
    if (has_patches && model.triangle_patch[ia] != model.triangle_patch[ib]) {
      return patch_rank[static_cast<std::size_t>(model.triangle_patch[ia])] <
             patch_rank[static_cast<std::size_t>(model.triangle_patch[ib])];
    }
    return key[ia] < key[ib];
  });
  std::vector<int32_t> number(unique.size(), -1);
  BoundaryModel out;
  out.vertices.reserve(unique.size());
  out.triangles.reserve(n_triangles);
  out.triangle_regions.reserve(n_triangles);
  if (has_patches) out.triangle_patch.reserve(n_triangles);
  for (const int32_t t : order) {
    const auto it = static_cast<std::size_t>(t);
    Triangle tri = rotated[it];
    for (int32_t& v : tri) {
      int32_t& n = number[static_cast<std::size_t>(v)];
      if (n < 0) {
        n = static_cast<int32_t>(out.vertices.size());
        out.vertices.push_back(unique[static_cast<std::size_t>(v)]);
      }
      v = n;
    }
    out.triangles.push_back(tri);
    out.triangle_regions.push_back(model.triangle_regions[it]);
    if (has_patches)
      out.triangle_patch.push_back(patch_rank[static_cast<std::size_t>(model.triangle_patch[it])]);
  }
  model.vertices = std::move(out.vertices);
  model.triangles = std::move(out.triangles);
  model.triangle_regions = std::move(out.triangle_regions);
  model.triangle_patch = std::move(out.triangle_patch);
}

}  // namespace tetpress
