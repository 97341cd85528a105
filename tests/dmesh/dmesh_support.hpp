// Test support for the d-mesh: analytic signed distances, a bucketed exact distance to a
// triangle mesh (sign from a clustered generalized winding number), and d-mesh checks.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/obj_file.hpp"
#include "tetpress/dmesh.hpp"
#include "tetpress/distance.hpp"
#include "tetpress/geometry.hpp"

namespace tetpress::dmesh_test {

inline double sphere_phi(const Vec3& p, const Vec3& c, double r) { return norm(p - c) - r; }

inline double torus_phi(const Vec3& p, const Vec3& c, double major, double minor) {
  const Vec3 q = p - c;
  const double ring = std::sqrt(q.x * q.x + q.y * q.y) - major;
  return std::sqrt(ring * ring + q.z * q.z) - minor;
}

// Exact signed distance to an axis-aligned box (negative inside).
inline double box_phi(const Vec3& p, const Box3& b) {
  const Vec3 c = b.center(), h = 0.5 * b.size();
  const Vec3 q{std::abs(p.x - c.x) - h.x, std::abs(p.y - c.y) - h.y, std::abs(p.z - c.z) - h.z};
  const Vec3 outside{std::max(q.x, 0.0), std::max(q.y, 0.0), std::max(q.z, 0.0)};
  return norm(outside) + std::min(std::max({q.x, q.y, q.z}), 0.0);
}

// Squared distance from p to triangle (a, b, c): the library's exact closest-point query.
inline double point_triangle_d2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return closest_point_on_triangle(p, a, b, c).squared_distance;
}

// A closed, outward triangle mesh and its exact signed distance: the magnitude from a uniform
// bucket grid (ring search, exact point-triangle distances), the sign from the generalized
// winding number, exact for near clusters of triangles and a dipole term for far ones.
class MeshDistance {
 public:
  MeshDistance(std::vector<Vec3> points, std::vector<std::array<int32_t, 3>> faces, int n)
      : points_(std::move(points)), faces_(std::move(faces)), n_(n) {
    for (const Vec3& p : points_) box_.extend(p);
    const Vec3 s = box_.size();
    cell_ = std::max({s.x, s.y, s.z}) / n + 1e-12;
    const std::size_t cells = static_cast<std::size_t>(n) * n * n;
    // Distance buckets: each triangle in every cell its box overlaps (counting sort).
    start_.assign(cells + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
      for (std::size_t f = 0; f < faces_.size(); ++f) {
        Box3 fb;
        for (const int32_t v : faces_[f]) fb.extend(points_[static_cast<std::size_t>(v)]);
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
    // Winding clusters: each triangle in the cell of its centroid.
    std::map<std::size_t, std::size_t> slot;
    for (std::size_t f = 0; f < faces_.size(); ++f) {
      const Vec3 c = centroid(f);
      const auto k = cell_of(c);
      const std::size_t key = index(k[0], k[1], k[2]);
      auto [it, added] = slot.try_emplace(key, clusters_.size());
      if (added) clusters_.emplace_back();
      clusters_[it->second].faces.push_back(static_cast<uint32_t>(f));
    }
    for (Cluster& cl : clusters_) {
      double area = 0.0;
      for (const uint32_t f : cl.faces) {
        const Vec3 av = 0.5 * triangle_area_vector(p(f, 0), p(f, 1), p(f, 2));
        cl.area_vector += av;
        area += norm(av);
        cl.center += norm(av) * centroid(f);
      }
      cl.center = area > 0 ? cl.center / area : centroid(cl.faces[0]);
      for (const uint32_t f : cl.faces)
        for (int i = 0; i < 3; ++i) cl.radius = std::max(cl.radius, norm(p(f, i) - cl.center));
    }
  }

  static MeshDistance from_obj(const std::string& path, int n) {
    testing::ObjFile obj = testing::read_obj_file(path);
    std::vector<Vec3> points;
    for (const auto& p : obj.points) points.push_back({p[0], p[1], p[2]});
    return MeshDistance(std::move(points), std::move(obj.triangles), n);
  }

  const Box3& box() const { return box_; }
  double area() const {
    double a = 0.0;
    for (uint32_t f = 0; f < faces_.size(); ++f) a += 0.5 * norm(triangle_area_vector(p(f, 0), p(f, 1), p(f, 2)));
    return a;
  }
  double volume() const {
    double v = 0.0;
    for (uint32_t f = 0; f < faces_.size(); ++f) v += dot(p(f, 0), cross(p(f, 1), p(f, 2))) / 6.0;
    return v;
  }
  std::size_t face_count() const { return faces_.size(); }

  double unsigned_distance(const Vec3& q) const {
    const auto c0 = cell_of(q);
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= n_; ++k) {
      const double reach = (k - 1) * cell_;
      if (k > 1 && best <= reach * reach) break;
      for (int z = c0[2] - k; z <= c0[2] + k; ++z)
        for (int y = c0[1] - k; y <= c0[1] + k; ++y)
          for (int x = c0[0] - k; x <= c0[0] + k; ++x) {
            if (std::max({std::abs(x - c0[0]), std::abs(y - c0[1]), std::abs(z - c0[2])}) != k) continue;
            if (x < 0 || y < 0 || z < 0 || x >= n_ || y >= n_ || z >= n_) continue;
            const std::size_t c = index(x, y, z);
            for (uint32_t i = start_[c]; i < start_[c + 1]; ++i) {
              best = std::min(best, point_triangle_d2(q, p(items_[i], 0), p(items_[i], 1), p(items_[i], 2)));
            }
          }
    }
    return std::sqrt(best);
  }

  double winding_number(const Vec3& q) const {
    double total = 0.0;
    for (const Cluster& cl : clusters_) {
      const Vec3 d = cl.center - q;
      const double dist = norm(d);
      if (dist > 3.0 * cl.radius) {
        total += dot(cl.area_vector, d) / (dist * dist * dist);
      } else {
        for (const uint32_t f : cl.faces) total += solid_angle(q, p(f, 0), p(f, 1), p(f, 2));
      }
    }
    return total / (4.0 * std::numbers::pi);
  }

  double signed_distance(const Vec3& q) const {
    const double d = unsigned_distance(q);
    return winding_number(q) > 0.5 ? -d : d;
  }

 private:
  struct Cluster {
    std::vector<uint32_t> faces;
    Vec3 area_vector;
    Vec3 center;
    double radius = 0.0;
  };
  const Vec3& p(uint32_t f, int i) const {
    return points_[static_cast<std::size_t>(faces_[f][static_cast<std::size_t>(i)])];
  }
  Vec3 centroid(std::size_t f) const {
    return (p(static_cast<uint32_t>(f), 0) + p(static_cast<uint32_t>(f), 1) + p(static_cast<uint32_t>(f), 2)) / 3.0;
  }
  std::array<int, 3> cell_of(const Vec3& q) const {
    std::array<int, 3> c{};
    for (int a = 0; a < 3; ++a) {
      const double f = std::floor((q[a] - box_.min[a]) / cell_);
      c[static_cast<std::size_t>(a)] = static_cast<int>(std::clamp(f, 0.0, double(n_ - 1)));
    }
    return c;
  }
  std::size_t index(int x, int y, int z) const {
    return static_cast<std::size_t>(x) +
           static_cast<std::size_t>(n_) * (static_cast<std::size_t>(y) + static_cast<std::size_t>(n_) * static_cast<std::size_t>(z));
  }
  std::vector<Vec3> points_;
  std::vector<std::array<int32_t, 3>> faces_;
  int n_;
  Box3 box_;
  double cell_ = 1.0;
  std::vector<uint32_t> start_;
  std::vector<uint32_t> items_;
  std::vector<Cluster> clusters_;
};

inline double tet_volume(const TetMesh& m, const Tet& t) {
  const auto& v = m.vertices;
  return signed_volume6(v[static_cast<std::size_t>(t[0])], v[static_cast<std::size_t>(t[1])],
                        v[static_cast<std::size_t>(t[2])], v[static_cast<std::size_t>(t[3])]) / 6.0;
}

// The smallest and largest dihedral angle (degrees) over the tets of `m`.
inline std::pair<double, double> dihedral_range(const TetMesh& m) {
  double lo = 180.0, hi = 0.0;
  constexpr std::array<std::array<int, 4>, 6> kPairs = {
      {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2}, {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}}};
  for (const Tet& t : m.tets) {
    for (const auto& p : kPairs) {
      // Edge (i, j); the angle between the faces (i, j, k) and (i, j, l) along it.
      const Vec3& a = m.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(p[0])])];
      const Vec3& b = m.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(p[1])])];
      const Vec3& c = m.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(p[2])])];
      const Vec3& e = m.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(p[3])])];
      const Vec3 axis = b - a;
      const Vec3 u = cross(axis, c - a), w = cross(axis, e - a);
      const double angle = std::atan2(norm(cross(u, w)), dot(u, w)) * 180.0 / std::numbers::pi;
      lo = std::min(lo, angle);
      hi = std::max(hi, angle);
    }
  }
  return {lo, hi};
}

// The boundary faces of the output mesh, oriented outward (found independently of the stage).
inline std::vector<std::array<int32_t, 3>> boundary_faces(const TetMesh& m) {
  std::map<std::array<int32_t, 3>, std::pair<int, std::array<int32_t, 3>>> faces;
  for (const Tet& t : m.tets) {
    // Outward faces of a positive tet (a, b, c, d): (b, c, d), (a, d, c), (a, b, d), (a, c, b).
    const std::array<std::array<int32_t, 3>, 4> fs = {{{t[1], t[2], t[3]}, {t[0], t[3], t[2]},
                                                       {t[0], t[1], t[3]}, {t[0], t[2], t[1]}}};
    for (const auto& f : fs) {
      std::array<int32_t, 3> key = f;
      std::sort(key.begin(), key.end());
      auto& entry = faces[key];
      ++entry.first;
      entry.second = f;
    }
  }
  std::vector<std::array<int32_t, 3>> out;
  for (const auto& [key, entry] : faces) {
    EXPECT_LE(entry.first, 2) << "face shared by more than two tets";
    if (entry.first == 1) out.push_back(entry.second);
  }
  return out;
}

struct CheckFigures {
  double volume = 0.0;
  std::size_t boundary_faces = 0;
  double max_marked_phi_over_edge = 0.0;  // max |phi| / longest edge of a tet around, over marked vertices
};

// The invariants of a d-mesh: array sizes, positive tets, an enveloped vertex in every tet
// (so never four marked), marked = not enveloped, boundary a closed oriented 2-manifold whose
// vertices are all marked (when the grid encloses E), no internal edge with both ends marked.
inline CheckFigures expect_valid_dmesh(const DMesh& d, bool boundary_all_marked = true) {
  CheckFigures fig;
  const TetMesh& m = d.mesh;
  const std::size_t nv = m.vertices.size();
  EXPECT_EQ(d.phi.size(), nv);
  EXPECT_EQ(d.enveloped.size(), nv);
  EXPECT_EQ(d.marked.size(), nv);
  EXPECT_EQ(d.source_vertex.size(), nv);
  EXPECT_EQ(m.tet_region.size(), m.tets.size());
  bool has_level = false;
  for (const auto& [name, values] : m.int_cell_data) {
    EXPECT_EQ(values.size(), m.tets.size()) << name;
    has_level = has_level || name == "level";
  }
  EXPECT_TRUE(has_level);
  for (std::size_t v = 0; v < nv; ++v) EXPECT_EQ(d.marked[v], d.enveloped[v] ? 0 : 1) << v;
  std::vector<int> used(nv, 0);
  std::vector<double> longest(nv, 0.0);
  std::size_t bad_tets = 0, all_marked = 0;
  for (const Tet& t : m.tets) {
    const double vol = tet_volume(m, t);
    if (!(vol > 0)) ++bad_tets;
    fig.volume += vol;
    int env = 0, marked = 0;
    for (int i = 0; i < 4; ++i) {
      const auto v = static_cast<std::size_t>(t[static_cast<std::size_t>(i)]);
      ++used[v];
      env += d.enveloped[v];
      marked += d.marked[v];
      for (int j = 0; j < 4; ++j)
        for (int k = j + 1; k < 4; ++k) {
          const auto a = static_cast<std::size_t>(t[static_cast<std::size_t>(j)]);
          const auto b = static_cast<std::size_t>(t[static_cast<std::size_t>(k)]);
          longest[v] = std::max(longest[v], norm(m.vertices[a] - m.vertices[b]));
        }
    }
    if (env == 0) ++bad_tets;
    if (marked == 4) ++all_marked;
  }
  EXPECT_EQ(bad_tets, 0u) << "tets not positive or without an enveloped vertex";
  EXPECT_EQ(all_marked, 0u) << "tets with four marked vertices";
  for (std::size_t v = 0; v < nv; ++v) EXPECT_GT(used[v], 0) << "unused vertex " << v;
  for (std::size_t v = 0; v < nv; ++v) {
    if (d.marked[v] && longest[v] > 0) fig.max_marked_phi_over_edge = std::max(fig.max_marked_phi_over_edge, std::abs(d.phi[v]) / longest[v]);
  }

  const auto faces = boundary_faces(m);
  fig.boundary_faces = faces.size();
  std::map<std::pair<int32_t, int32_t>, int> directed;
  std::map<int32_t, std::vector<std::pair<int32_t, int32_t>>> links;
  for (const auto& f : faces) {
    for (int i = 0; i < 3; ++i) {
      const int32_t a = f[static_cast<std::size_t>(i)], b = f[static_cast<std::size_t>((i + 1) % 3)];
      const int32_t c = f[static_cast<std::size_t>((i + 2) % 3)];
      ++directed[{a, b}];
      links[a].push_back({b, c});
    }
  }
  std::size_t bad_edges = 0;
  for (const auto& [e, count] : directed) {
    const auto back = directed.find({e.second, e.first});
    if (count != 1 || back == directed.end() || back->second != 1) ++bad_edges;
  }
  EXPECT_EQ(bad_edges, 0u) << "boundary edges not in exactly two consistently oriented faces";
  std::size_t bad_vertices = 0;
  for (const auto& [v, link] : links) {
    // One fan: following next(b) = c from any start visits every link edge once.
    std::map<int32_t, int32_t> next;
    for (const auto& [b, c] : link) next[b] = c;
    int32_t at = link.front().first;
    std::size_t steps = 0;
    do {
      const auto it = next.find(at);
      if (it == next.end()) break;
      at = it->second;
      ++steps;
    } while (at != link.front().first && steps <= link.size());
    if (steps != link.size() || next.size() != link.size()) ++bad_vertices;
    if (boundary_all_marked && !d.marked[static_cast<std::size_t>(v)]) ++bad_vertices;
  }
  EXPECT_EQ(bad_vertices, 0u) << "boundary vertices not one fan, or not marked";
  // No internal edge with both ends marked.
  std::map<std::pair<int32_t, int32_t>, int> marked_edges;
  for (const Tet& t : m.tets)
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        const int32_t a = std::min(t[static_cast<std::size_t>(i)], t[static_cast<std::size_t>(j)]);
        const int32_t b = std::max(t[static_cast<std::size_t>(i)], t[static_cast<std::size_t>(j)]);
        if (d.marked[static_cast<std::size_t>(a)] && d.marked[static_cast<std::size_t>(b)]) marked_edges[{a, b}] = 1;
      }
  std::size_t internal = 0;
  for (const auto& [e, one] : marked_edges) {
    if (!directed.count(e) && !directed.count({e.second, e.first})) ++internal;
  }
  EXPECT_EQ(internal, 0u) << "internal edges with both ends marked";
  const DMeshStats& s = d.stats;
  EXPECT_EQ(s.evaluations.size(), static_cast<std::size_t>(s.passes) + 1);
  EXPECT_EQ(s.tets, static_cast<int64_t>(m.tets.size()));
  EXPECT_EQ(s.boundary_faces, static_cast<int64_t>(faces.size()));
  return fig;
}

}  // namespace tetpress::dmesh_test
