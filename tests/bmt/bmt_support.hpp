// Test and bench support for the BMT: OBJ triangles, exact point-triangle
// distance, and a bucket grid answering "is some triangle within r of p" (no other stage used).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/obj_file.hpp"
#include "tetpress/distance.hpp"
#include "tetpress/geometry.hpp"

namespace tetpress::bmt_test {

struct Triangles {
  std::vector<Vec3> points;
  std::vector<std::array<int32_t, 3>> faces;
  Box3 box() const {
    Box3 b;
    for (const Vec3& p : points) b.extend(p);
    return b;
  }
};

// The triangles of an OBJ file (support/obj_file.hpp).
inline Triangles read_obj_triangles(const std::string& path) {
  const testing::ObjFile obj = testing::read_obj_file(path);
  Triangles t;
  for (const auto& p : obj.points) t.points.push_back({p[0], p[1], p[2]});
  t.faces = obj.triangles;
  return t;
}

// Squared distance from p to triangle (a, b, c): the library's exact closest-point query.
inline double point_triangle_distance2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return closest_point_on_triangle(p, a, b, c).squared_distance;
}

inline bool brute_force_within(const Triangles& t, const Vec3& p, double r) {
  for (const auto& f : t.faces) {
    if (point_triangle_distance2(p, t.points[static_cast<std::size_t>(f[0])],
                                 t.points[static_cast<std::size_t>(f[1])],
                                 t.points[static_cast<std::size_t>(f[2])]) <= r * r) {
      return true;
    }
  }
  return false;
}

// Uniform buckets over the triangles' box; each triangle in every bucket its box overlaps.
class BucketGrid {
 public:
  BucketGrid(const Triangles& t, int n) : tris_(&t), n_(n) {
    box_ = t.box();
    const Vec3 s = box_.size();
    cell_ = std::max({s.x, s.y, s.z}) / n + 1e-12;
    start_.assign(static_cast<std::size_t>(n) * n * n + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
      for (std::size_t f = 0; f < t.faces.size(); ++f) {
        Box3 fb;
        for (const int32_t v : t.faces[f]) fb.extend(t.points[static_cast<std::size_t>(v)]);
        const auto lo = cell_of(fb.min), hi = cell_of(fb.max);
        for (int z = lo[2]; z <= hi[2]; ++z)
          for (int y = lo[1]; y <= hi[1]; ++y)
            for (int x = lo[0]; x <= hi[0]; ++x) {
              const std::size_t c = index(x, y, z);
              if (pass == 0) ++start_[c + 1];
              else items_[fill[c]++] = static_cast<uint32_t>(f);
            }
      }
      if (pass == 0) {
        for (std::size_t i = 1; i < start_.size(); ++i) start_[i] += start_[i - 1];
        items_.resize(start_.back());
      }
    }
  }

  // Whether some triangle lies within r of p (exact distances, buckets only prune).
  bool within(const Vec3& p, double r) const {
    if (box_.squared_distance(p) > r * r) return false;
    const auto lo = cell_of(p - Vec3{r, r, r}), hi = cell_of(p + Vec3{r, r, r});
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) {
          const std::size_t c = index(x, y, z);
          if (start_[c] == start_[c + 1]) continue;
          Box3 cb;
          cb.min = box_.min + cell_ * Vec3{double(x), double(y), double(z)};
          cb.max = cb.min + Vec3{cell_, cell_, cell_};
          if (cb.squared_distance(p) > r * r) continue;
          for (uint32_t i = start_[c]; i < start_[c + 1]; ++i) {
            const auto& f = tris_->faces[items_[i]];
            if (point_triangle_distance2(p, tris_->points[static_cast<std::size_t>(f[0])],
                                         tris_->points[static_cast<std::size_t>(f[1])],
                                         tris_->points[static_cast<std::size_t>(f[2])]) <= r * r) {
              return true;
            }
          }
        }
    return false;
  }

 private:
  std::array<int, 3> cell_of(const Vec3& p) const {
    std::array<int, 3> c{};
    for (int a = 0; a < 3; ++a) {
      const double f = std::floor((p[a] - box_.min[a]) / cell_);
      c[static_cast<std::size_t>(a)] = static_cast<int>(std::clamp(f, 0.0, double(n_ - 1)));
    }
    return c;
  }
  std::size_t index(int x, int y, int z) const {
    return static_cast<std::size_t>(x) +
           static_cast<std::size_t>(n_) * (static_cast<std::size_t>(y) +
                                           static_cast<std::size_t>(n_) * static_cast<std::size_t>(z));
  }
  const Triangles* tris_;
  int n_;
  Box3 box_;
  double cell_ = 1.0;
  std::vector<uint32_t> start_;
  std::vector<uint32_t> items_;
};

}  // namespace tetpress::bmt_test
