// label_regions on two unit cubes sharing the face x = 1 (regions 1 and 2) and on two nested
// balls in BMT grids: labels on the right side, marks on the interface, no four-marked tet, the
// internal doubly-marked edges split as diamonds or unmarked, thread determinism.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "dmesh/dmesh_support.hpp"
#include "dmesh/regions_internal.hpp"
#include "tetpress/bmt.hpp"
#include "tetpress/dmesh.hpp"
#include "tetpress/errors.hpp"

namespace tetpress {
namespace {

using dmesh_test::box_phi;

const Box3 kUnion{{0, 0, 0}, {2, 1, 1}};
const Box3 kLeft{{0, 0, 0}, {1, 1, 1}};   // region 1
const Box3 kRight{{1, 0, 0}, {2, 1, 1}};  // region 2

double union_phi(const Vec3& p) { return box_phi(p, kUnion); }

// The region of p and its distance to the nearest input triangle (the union's six faces and
// the interface square x = 1).
RegionSample two_cubes_sample(const Vec3& p) {
  const double phi = union_phi(p);
  if (phi >= 0.0) return {0, phi};
  return {p.x < 1.0 ? 1 : 2, std::min(-phi, std::abs(p.x - 1.0))};
}

double two_cubes_boundary_distance(const Vec3& p, int32_t region) {
  return std::abs(box_phi(p, region == 1 ? kLeft : kRight));
}

struct Labelled {
  DMesh dmesh;
  RegionLabels labels;
};

Labelled label_two_cubes(int max_level) {
  const BmtGrid grid = build_bmt(Box3{{-0.3, -0.3, -0.3}, {2.3, 1.3, 1.3}}, BmtParams{0.0, max_level, 0},
                                 [](const Vec3& c, double r) {
                                   return std::abs(union_phi(c)) <= r || std::abs(c.x - 1.0) <= r;
                                 });
  Labelled out;
  out.dmesh = build_dmesh(extract_bmt_mesh(grid), union_phi);
  out.labels = label_regions(out.dmesh, two_cubes_sample, two_cubes_boundary_distance);
  return out;
}

// Per vertex, its longest incident edge.
std::vector<double> longest_incident_edge(const TetMesh& mesh) {
  std::vector<double> h(mesh.vertices.size(), 0.0);
  for (const Tet& t : mesh.tets)
    for (const int32_t a : t)
      for (const int32_t b : t) {
        const auto i = static_cast<std::size_t>(a);
        h[i] = std::max(h[i], norm(mesh.vertices[i] - mesh.vertices[static_cast<std::size_t>(b)]));
      }
  return h;
}

// Edges with both ends marked whose every face is inside one label (no hull, no interface face).
int64_t internal_marked_edges(const TetMesh& mesh, const std::vector<uint8_t>& marked) {
  std::map<std::array<int32_t, 3>, std::pair<int, int32_t>> faces;  // count, label of the first tet
  std::set<std::array<int32_t, 3>> surface;
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    const Tet& tet = mesh.tets[t];
    for (int skip = 0; skip < 4; ++skip) {
      std::array<int32_t, 3> f{};
      int k = 0;
      for (int i = 0; i < 4; ++i)
        if (i != skip) f[static_cast<std::size_t>(k++)] = tet[static_cast<std::size_t>(i)];
      std::sort(f.begin(), f.end());
      auto& entry = faces[f];
      if (entry.first == 1 && entry.second != mesh.tet_region[t]) surface.insert(f);
      ++entry.first;
      entry.second = mesh.tet_region[t];
    }
  }
  std::set<std::pair<int32_t, int32_t>> surface_edges;
  for (const auto& [f, entry] : faces) {
    EXPECT_LE(entry.first, 2);
    if (entry.first == 1 || surface.count(f) != 0) {
      surface_edges.insert({f[0], f[1]});
      surface_edges.insert({f[0], f[2]});
      surface_edges.insert({f[1], f[2]});
    }
  }
  int64_t internal_marked = 0;
  for (const auto& [f, entry] : faces)
    for (const auto& e : {std::pair{f[0], f[1]}, std::pair{f[0], f[2]}, std::pair{f[1], f[2]}})
      if (surface_edges.count(e) == 0 && marked[static_cast<std::size_t>(e.first)] &&
          marked[static_cast<std::size_t>(e.second)])
        ++internal_marked;
  return internal_marked;
}

TEST(LabelRegions, TwoCubesAreLabelledAndTheirInterfaceMarked) {
  const Labelled run = label_two_cubes(12);
  const TetMesh& mesh = run.dmesh.mesh;
  const std::size_t nv = mesh.vertices.size();
  ASSERT_EQ(mesh.tet_region.size(), mesh.tets.size());
  ASSERT_EQ(run.labels.vertex_labels.size(), nv);
  ASSERT_EQ(run.dmesh.marked.size(), nv);
  const std::vector<double> edge = longest_incident_edge(mesh);

  // Labels: 1 or 2, and a tet wholly on one side of x = 1 has that side's label.
  std::array<double, 3> volume{};
  std::vector<uint64_t> incident(nv, 0);
  int64_t four_marked = 0;
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    const int32_t label = mesh.tet_region[t];
    ASSERT_TRUE(label == 1 || label == 2) << t;
    double min_x = std::numeric_limits<double>::infinity(), max_x = -min_x;
    int marked = 0;
    for (const int32_t v : mesh.tets[t]) {
      const Vec3& p = mesh.vertices[static_cast<std::size_t>(v)];
      min_x = std::min(min_x, p.x);
      max_x = std::max(max_x, p.x);
      marked += run.dmesh.marked[static_cast<std::size_t>(v)];
      incident[static_cast<std::size_t>(v)] |= uint64_t{1} << label;
    }
    if (max_x < 1.0) {
      EXPECT_EQ(label, 1) << t;
    }
    if (min_x > 1.0) {
      EXPECT_EQ(label, 2) << t;
    }
    four_marked += marked == 4 ? 1 : 0;
    volume[static_cast<std::size_t>(label)] += dmesh_test::tet_volume(mesh, mesh.tets[t]);
  }
  EXPECT_EQ(four_marked, 0);
  // Each region has its cube give or take the half of the d-mesh's shell on its side (the
  // shell lies within an edge (< 0.1) of the union's faces, inside where the settling kept
  // shallow vertices out of E): the two are alike (the smaller id only wins tets at the interface).
  for (const int r : {1, 2}) {
    EXPECT_GT(volume[static_cast<std::size_t>(r)], 0.9) << r;
    EXPECT_LT(volume[static_cast<std::size_t>(r)], 1.25) << r;
  }
  EXPECT_NEAR(volume[1], volume[2], 0.03);

  // Vertex labels: bits 1.. are the labels of the incident tets; two labels make a marked
  // interface vertex, which lies within an edge of the plane x = 1.
  int64_t interface_vertices = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    const uint64_t labels = run.labels.vertex_labels[v];
    EXPECT_EQ(labels & ~uint64_t{1}, incident[v]) << v;
    if ((incident[v] & 0b110) == 0b110) {
      ++interface_vertices;
      EXPECT_EQ(run.dmesh.marked[v], 1) << v;
      EXPECT_LE(std::abs(mesh.vertices[v].x - 1.0), edge[v]) << v;
      EXPECT_LT(edge[v], 0.1) << v;
    }
  }
  // The interface square (1 x 1) holds about (1 / edge)^2 vertices.
  EXPECT_GT(interface_vertices, 100);
  // The stats count the marked vertices by their number of labels (bit 0 included): two
  // for the interface and the hull, three or more for the hull's edges on the interface.
  int64_t two_labels = 0, more_labels = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    const int count = std::popcount(run.labels.vertex_labels[v]);
    EXPECT_EQ(run.dmesh.marked[v], count >= 2 ? 1 : 0) << v;
    two_labels += count == 2 ? 1 : 0;
    more_labels += count >= 3 ? 1 : 0;
  }
  EXPECT_EQ(run.labels.stats.interface_vertices, two_labels);
  EXPECT_EQ(run.labels.stats.junction_vertices, more_labels);
  EXPECT_GT(more_labels, 0);
  EXPECT_GT(run.labels.stats.enveloped, 0);

  // No internal edge with both ends marked: an edge whose every face is inside one label.
  EXPECT_EQ(internal_marked_edges(mesh, run.dmesh.marked), 0);
}

// A ball (region 1, radius 0.3) inside a ball (region 2, radius 0.45): a curved interface, so
// the internal edges with both ends marked are of every kind.
const Vec3 kInner{0.52, 0.49, 0.51}, kOuter{0.5, 0.5, 0.5};
double outer_phi(const Vec3& p) { return norm(p - kOuter) - 0.45; }
double inner_phi(const Vec3& p) { return norm(p - kInner) - 0.3; }
RegionSample balls_sample(const Vec3& p) {
  const double outer = outer_phi(p);
  if (outer >= 0.0) return {0, outer};
  return {inner_phi(p) < 0.0 ? 1 : 2, std::min(-outer, std::abs(inner_phi(p)))};
}
double balls_boundary_distance(const Vec3& p, int32_t region) {
  return region == 1 ? std::abs(inner_phi(p)) : std::min(std::abs(inner_phi(p)), std::abs(outer_phi(p)));
}

TEST(LabelRegions, InternalEdgesAreSplitAsDiamondsOrLoseAMark) {
  int64_t bisected = 0, unmarked = 0;
  for (const int level : {10, 11, 12}) {
    SCOPED_TRACE("level " + std::to_string(level));
    const BmtGrid grid = build_bmt(Box3{{0, 0, 0}, {1, 1, 1}}, BmtParams{0.0, level, 0}, [](const Vec3& c, double r) {
      return std::abs(outer_phi(c)) <= r || std::abs(inner_phi(c)) <= r;
    });
    DMesh d = build_dmesh(extract_bmt_mesh(grid), outer_phi);
    const RegionLabels labels = label_regions(d, balls_sample, balls_boundary_distance);
    bisected += labels.stats.edges_bisected;
    unmarked += labels.stats.unmarked_internal_edge_ends;
    // Only diamond splits: every tet is still a BMT tet (a midpoint split of another edge goes
    // below 45 degrees, down to 18).
    const auto [lo, hi] = dmesh_test::dihedral_range(d.mesh);
    EXPECT_GT(lo, 45.0 - 1e-6);
    EXPECT_LT(hi, 120.0 + 1e-6);
    EXPECT_EQ(internal_marked_edges(d.mesh, d.marked), 0);
    int64_t four_marked = 0;
    for (const Tet& t : d.mesh.tets) {
      int marked = 0;
      for (const int32_t v : t) marked += d.marked[static_cast<std::size_t>(v)];
      four_marked += marked == 4 ? 1 : 0;
    }
    EXPECT_EQ(four_marked, 0);
  }
  // Both repairs were exercised.
  EXPECT_GT(bisected, 0);
  EXPECT_GT(unmarked, 0);
}

TEST(LabelRegions, SameResultForAnyThreadCount) {
  Labelled one;
  {
    const tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
    one = label_two_cubes(10);
  }
  const Labelled many = label_two_cubes(10);
  EXPECT_EQ(one.dmesh.mesh.vertices, many.dmesh.mesh.vertices);
  EXPECT_EQ(one.dmesh.mesh.tets, many.dmesh.mesh.tets);
  EXPECT_EQ(one.dmesh.mesh.tet_region, many.dmesh.mesh.tet_region);
  EXPECT_EQ(one.dmesh.marked, many.dmesh.marked);
  EXPECT_EQ(one.labels.vertex_labels, many.labels.vertex_labels);
}

TEST(LabelRegions, RejectsBadInput) {
  const BmtGrid grid = build_bmt(Box3{{-0.3, -0.3, -0.3}, {2.3, 1.3, 1.3}}, BmtParams{0.0, 8, 0},
                                 [](const Vec3& c, double r) { return std::abs(union_phi(c)) <= r; });
  const DMesh base = build_dmesh(extract_bmt_mesh(grid), union_phi);
  {
    DMesh d = base;
    EXPECT_THROW(label_regions(
                     d, [](const Vec3& p) { return RegionSample{union_phi(p) < 0 ? 64 : 0, 0.0}; },
                     two_cubes_boundary_distance),
                 InvalidInput);
  }
  {
    DMesh d = base;
    EXPECT_THROW(label_regions(d, {}, two_cubes_boundary_distance), InvalidInput);
  }
  {
    DMesh d = base;
    d.marked.pop_back();
    EXPECT_THROW(label_regions(d, two_cubes_sample, two_cubes_boundary_distance), InvalidInput);
  }
}

// evaluate_marks by hand: four tets of label 1 around the edge (0, 1) from z = -1 to z = 1,
// both ends marked by the d-mesh. Every vertex is on the hull (bit 0) and in label 1, so all
// are marked; the only edge on no hull face is (0, 1). Labelling one tet 2 puts (0, 1) on the
// interfaces; a fifth tet on a face already shared is refused.
TEST(LabelRegions, MarksByHandOnARingOfTets) {
  dmesh_detail::WorkMesh mesh;
  mesh.positions = {{0, 0, -1}, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  for (int32_t k = 0; k < 4; ++k) mesh.tets.push_back({0, 1, 2 + k, 2 + (k + 1) % 4});
  mesh.region.assign(4, 1);
  const std::vector<uint8_t> dmesh_marked{1, 1, 0, 0, 0, 0};
  const dmesh_detail::Marks marks = dmesh_detail::evaluate_marks(mesh, dmesh_marked);
  EXPECT_EQ(marks.labels, std::vector<uint64_t>(6, 0b11));
  EXPECT_EQ(marks.marked, std::vector<uint8_t>(6, 1));
  EXPECT_EQ(marks.internal_marked_edges, std::vector<uint64_t>{edge_key(0, 1)});

  mesh.region[2] = 2;  // tet (0, 1, 4, 5)
  const dmesh_detail::Marks two = dmesh_detail::evaluate_marks(mesh, dmesh_marked);
  EXPECT_EQ(two.labels, (std::vector<uint64_t>{0b111, 0b111, 0b11, 0b11, 0b111, 0b111}));
  EXPECT_TRUE(two.internal_marked_edges.empty());

  mesh.positions.push_back({0.2, 0.2, 0.0});
  mesh.tets.push_back({0, 1, 2, 6});  // shares the face (0, 1, 2) with two tets already
  mesh.region.push_back(1);
  try {
    dmesh_detail::evaluate_marks(mesh, dmesh_marked);
    ADD_FAILURE() << "a face of three tets was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("shared by more than two tets"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tetpress
