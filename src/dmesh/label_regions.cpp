// label_regions: the per-region enveloped sets of a d-mesh, its tet labels ("the smaller id
// solves the interface"), the marks of the delimiting surfaces and their inadequate edges.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <iterator>
#include <limits>
#include <string>

#include "dmesh/dmesh_internal.hpp"
#include "dmesh/regions_internal.hpp"
#include "tetpress/dmesh.hpp"
#include "tetpress/errors.hpp"

namespace tetpress {
namespace {

using dmesh_detail::collect_sorted;
using dmesh_detail::Marks;
using dmesh_detail::edge_hi;
using dmesh_detail::edge_key;
using dmesh_detail::edge_lo;
using dmesh_detail::kTetEdges;
using dmesh_detail::WorkMesh;

constexpr int32_t kMaxRegion = 63;

}  // namespace

RegionLabels label_regions(DMesh& dmesh, const RegionSampleFn& sample, const RegionBoundaryDistanceFn& boundary_distance,
                           const DMeshParams& params) {
  TetMesh& mesh = dmesh.mesh;
  const std::size_t nv = mesh.vertices.size();
  const std::size_t nt = mesh.tets.size();
  if (dmesh.marked.size() != nv || dmesh.phi.size() != nv || dmesh.enveloped.size() != nv ||
      dmesh.source_vertex.size() != nv)
    throw InvalidInput("label_regions: per-vertex arrays do not match the d-mesh's " + std::to_string(nv) + " vertices");
  if (!sample || !boundary_distance) throw InvalidInput("label_regions: missing a distance function");
  const double f = params.envelope_fraction;
  if (!(f > 0.0 && f < 1.0)) throw InvalidInput("label_regions: envelope_fraction must lie in (0, 1)");
  const double ratio = (1.0 - f) / f;
  RegionLabels result;
  RegionLabelStats& stats = result.stats;

  // 1. Region and depth of every vertex.
  std::vector<int32_t> region(nv, 0);
  std::vector<double> depth(nv, 0.0);
  tbb::parallel_for(std::size_t{0}, nv, [&](std::size_t v) {
    const RegionSample s = sample(mesh.vertices[v]);
    region[v] = s.region;
    depth[v] = s.distance;
  });
  int32_t smallest_region = std::numeric_limits<int32_t>::max();
  for (std::size_t v = 0; v < nv; ++v) {
    if (region[v] < 0 || region[v] > kMaxRegion)
      throw InvalidInput("label_regions: region id " + std::to_string(region[v]) + " outside [0, 63]");
    if (region[v] > 0) smallest_region = std::min(smallest_region, region[v]);
  }
  if (smallest_region == std::numeric_limits<int32_t>::max()) smallest_region = 1;

  // 2. E_r: only neighbours in another region can break the 25% rule.
  std::vector<uint8_t> candidate(nv, 0);
  for (std::size_t v = 0; v < nv; ++v) candidate[v] = region[v] >= 1 && dmesh.marked[v] == 0 ? 1 : 0;
  std::vector<uint64_t> cross = collect_sorted<uint64_t>(nt, [&](std::size_t t, std::vector<uint64_t>& out) {
    const Tet& tet = mesh.tets[t];
    for (const auto& k : kTetEdges) {
      const auto a = static_cast<std::size_t>(tet[k[0]]), b = static_cast<std::size_t>(tet[k[1]]);
      if (region[a] != region[b] && (candidate[a] != 0 || candidate[b] != 0)) out.push_back(edge_key(tet[k[0]], tet[k[1]]));
    }
  });
  std::vector<uint64_t> cross_edges = std::move(cross);
  cross_edges.erase(std::unique(cross_edges.begin(), cross_edges.end()), cross_edges.end());
  std::vector<uint8_t> fails(nv, 0);
  std::atomic<int64_t> queries{0};
  tbb::parallel_for(std::size_t{0}, cross_edges.size(), [&](std::size_t e) {
    const int32_t ends[2] = {edge_lo(cross_edges[e]), edge_hi(cross_edges[e])};
    for (int side = 0; side < 2; ++side) {
      const auto i = static_cast<std::size_t>(ends[side]), j = static_cast<std::size_t>(ends[1 - side]);
      if (candidate[i] == 0) continue;
      const double threshold = ratio * depth[i];  // phi_r(j) <= -ratio phi_r(i), phi_r(i) = -depth
      bool fail = depth[j] > threshold;            // distance to the boundary of r >= depth[j]
      if (!fail) {
        fail = boundary_distance(mesh.vertices[j], region[i]) > threshold;
        queries.fetch_add(1, std::memory_order_relaxed);
      }
      if (fail) std::atomic_ref<uint8_t>(fails[i]).store(1, std::memory_order_relaxed);
    }
  });
  stats.boundary_distance_queries = queries.load();
  std::vector<int32_t> enveloped_in(nv, 0);
  for (std::size_t v = 0; v < nv; ++v) {
    if (candidate[v] != 0 && fails[v] == 0) {
      enveloped_in[v] = region[v];
      ++stats.enveloped;
    }
  }

  // 3. Tet labels.
  std::vector<int32_t> label(nt, 0);
  std::vector<uint8_t> by_centroid(nt, 0);
  tbb::parallel_for(std::size_t{0}, nt, [&](std::size_t t) {
    const Tet& tet = mesh.tets[t];
    int32_t best = 0;
    for (const int32_t v : tet) {
      const int32_t r = enveloped_in[static_cast<std::size_t>(v)];
      if (r > 0 && (best == 0 || r < best)) best = r;
    }
    if (best == 0) {
      by_centroid[t] = 1;
      Vec3 c;
      for (const int32_t v : tet) c += mesh.vertices[static_cast<std::size_t>(v)];
      best = sample(0.25 * c).region;
      if (best == 0) {  // else the smallest region of its vertices
        for (const int32_t v : tet) {
          const int32_t r = region[static_cast<std::size_t>(v)];
          if (r > 0 && (best == 0 || r < best)) best = r;
        }
      }
      if (best == 0) best = smallest_region;
    }
    label[t] = best;
  });
  for (std::size_t t = 0; t < nt; ++t) stats.centroid_labelled += by_centroid[t];

  // 4. Marks, and the bisection of internal edges with both ends marked.
  // The d-mesh's arrays move into the work mesh (and back in step 6): no copy of them is held.
  for (const auto& [name, values] : mesh.int_cell_data)
    if (values.size() != nt) throw InvalidInput("label_regions: cell data \"" + name + "\" has the wrong size");
  WorkMesh work;
  work.positions = std::move(mesh.vertices);
  work.phi = std::move(dmesh.phi);
  work.forced.assign(nv, 0);
  work.grid_boundary.assign(nv, 0);
  work.tets = std::move(mesh.tets);
  work.region = std::move(label);
  work.input_vertices = nv;
  bool has_level = false;
  for (auto& [name, values] : mesh.int_cell_data) {
    if (name == "level" && !has_level) {
      has_level = true;
      work.level_slot = work.cell_data.size();
    }
    work.cell_data.push_back(std::move(values));
  }
  if (!has_level) work.level_slot = work.cell_data.size() + 1;  // no level array: nothing counts splits
  std::vector<uint8_t> dmesh_marked = dmesh.marked;
  Marks marks = dmesh_detail::evaluate_marks(work, dmesh_marked);
  // The diamond spines among them are bisected: a diamond split keeps the BMT shapes; the
  // midpoints keep the label around them, so they are not marked and every new edge has an
  // unmarked end.
  {
    const std::vector<uint8_t> spine = dmesh_detail::diamond_spines(work.positions, work.tets, marks.internal_marked_edges);
    std::vector<uint64_t> split;
    for (std::size_t k = 0; k < spine.size(); ++k)
      if (spine[k] != 0) split.push_back(marks.internal_marked_edges[k]);
    if (!split.empty()) {
      stats.edges_bisected = static_cast<int64_t>(split.size());
      dmesh_detail::bisect_edges(work, split, std::vector<uint8_t>(split.size(), 1), [](const Vec3&) { return 0.0; });
      for (std::size_t k = 0; k < split.size(); ++k) {
        const auto a = static_cast<std::size_t>(edge_lo(split[k])), b = static_cast<std::size_t>(edge_hi(split[k]));
        work.phi[nv + k] = 0.5 * (work.phi[a] + work.phi[b]);
      }
      dmesh_marked.resize(work.positions.size(), 0);
      marks = dmesh_detail::evaluate_marks(work, dmesh_marked);
    }
  }
  // Any other: its end farther from the input boundary loses its mark and stays put (bisecting
  // the edge would make thin tets, which freeze the compression around them).
  depth.resize(work.positions.size(), 0.0);
  for (const uint64_t e : marks.internal_marked_edges) {
    const auto a = static_cast<std::size_t>(edge_lo(e)), b = static_cast<std::size_t>(edge_hi(e));
    if (marks.marked[a] == 0 || marks.marked[b] == 0) continue;  // an earlier edge unmarked an end
    marks.marked[depth[a] >= depth[b] ? a : b] = 0;
    ++stats.unmarked_internal_edge_ends;
  }

  // 5. No tet with four marked vertices (all its edges lie on surfaces, e.g. where three
  // labels meet). Such a tet takes the label of the rest of the star of one of its vertices
  // when that star has a single label (and the vertex is not on the hull): that vertex is then
  // no longer marked. Otherwise the vertex farthest from the input boundary loses its mark.
  {
    const std::size_t n_now = work.positions.size();
    std::vector<int64_t> start(n_now + 1, 0);
    for (const Tet& tet : work.tets)
      for (const int32_t v : tet) ++start[static_cast<std::size_t>(v) + 1];
    for (std::size_t v = 0; v < n_now; ++v) start[v + 1] += start[v];
    std::vector<int32_t> star(static_cast<std::size_t>(start[n_now]));
    {
      std::vector<int64_t> fill(start.begin(), start.end() - 1);
      for (std::size_t t = 0; t < work.tets.size(); ++t)
        for (const int32_t v : work.tets[t]) star[static_cast<std::size_t>(fill[static_cast<std::size_t>(v)]++)] = static_cast<int32_t>(t);
    }
    const auto star_labels = [&](int32_t v, std::size_t except) {
      uint64_t mask = marks.labels[static_cast<std::size_t>(v)] & 1;  // hull / d-mesh mark
      for (int64_t s = start[static_cast<std::size_t>(v)]; s < start[static_cast<std::size_t>(v) + 1]; ++s) {
        const auto t = static_cast<std::size_t>(star[static_cast<std::size_t>(s)]);
        if (t != except) mask |= uint64_t{1} << work.region[t];
      }
      return mask;
    };
    for (std::size_t t = 0; t < work.tets.size(); ++t) {
      const Tet& tet = work.tets[t];
      int count = 0;
      for (const int32_t v : tet) count += marks.marked[static_cast<std::size_t>(v)];
      if (count < 4) continue;
      int32_t relabel = -1;
      for (const int32_t v : tet) {
        const uint64_t rest = star_labels(v, t);
        if (std::popcount(rest) == 1 && (rest & 1) == 0) {
          relabel = std::countr_zero(rest);
          break;
        }
      }
      if (relabel > 0) {
        work.region[t] = relabel;
        for (const int32_t v : tet) {
          const uint64_t mask = star_labels(v, work.tets.size());
          marks.labels[static_cast<std::size_t>(v)] = mask;
          marks.marked[static_cast<std::size_t>(v)] = std::popcount(mask) >= 2 ? 1 : 0;
        }
        ++stats.relabelled_four_marked;
        continue;
      }
      int32_t far = tet[0];
      for (const int32_t v : tet)
        if (depth[static_cast<std::size_t>(v)] > depth[static_cast<std::size_t>(far)]) far = v;
      marks.marked[static_cast<std::size_t>(far)] = 0;
      ++stats.unmarked_four_marked;
    }
  }

  // 6. Back into the d-mesh.
  const std::size_t n_after = work.positions.size();
  mesh.vertices = std::move(work.positions);
  mesh.tets = std::move(work.tets);
  mesh.tet_region = std::move(work.region);
  for (std::size_t d = 0; d < mesh.int_cell_data.size(); ++d) mesh.int_cell_data[d].second = std::move(work.cell_data[d]);
  dmesh.phi = std::move(work.phi);
  dmesh.enveloped.resize(n_after, 1);
  dmesh.source_vertex.resize(n_after, -1);
  dmesh.marked = marks.marked;
  for (std::size_t v = 0; v < n_after; ++v) {
    if (marks.marked[v] == 0) continue;
    if (std::popcount(marks.labels[v]) == 2) ++stats.interface_vertices;
    else ++stats.junction_vertices;
  }
  result.vertex_labels = std::move(marks.labels);
  return result;
}

}  // namespace tetpress
