// build_dmesh: validates the grid, samples phi, runs the bisection pass and the enveloping
// passes until the d-mesh is adequate, and compacts the kept tets into the result.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "dmesh/dmesh_internal.hpp"
#include "tetpress/dmesh.hpp"
#include "tetpress/errors.hpp"

namespace tetpress {
namespace {

using dmesh_detail::edge_hi;
using dmesh_detail::edge_lo;
using dmesh_detail::Evaluation;
using dmesh_detail::WorkMesh;

// Takes the grid's arrays (the caller's grid is consumed).
WorkMesh make_work_mesh(TetMesh&& grid, const SignedDistanceFn& phi, const DMeshParams& params) {
  const std::size_t nv = grid.vertices.size();
  const std::size_t nt = grid.tets.size();
  if (nv > static_cast<std::size_t>(std::numeric_limits<int32_t>::max() / 2)) {
    throw InvalidInput("dmesh: grid has too many vertices (" + std::to_string(nv) + ")");
  }
  for (std::size_t t = 0; t < nt; ++t) {
    for (const int32_t v : grid.tets[t]) {
      if (v < 0 || static_cast<std::size_t>(v) >= nv) {
        throw InvalidInput("dmesh: tet " + std::to_string(t) + " has vertex index " + std::to_string(v) +
                           " out of range (" + std::to_string(nv) + " vertices)");
      }
    }
  }
  if (!grid.tet_region.empty() && grid.tet_region.size() != nt) {
    throw InvalidInput("dmesh: tet_region has " + std::to_string(grid.tet_region.size()) + " entries for " +
                       std::to_string(nt) + " tets");
  }
  WorkMesh m;
  m.input_vertices = nv;
  m.positions = std::move(grid.vertices);
  m.tets = std::move(grid.tets);
  m.region = grid.tet_region.empty() ? std::vector<int32_t>(nt, 1) : std::move(grid.tet_region);
  bool has_level = false;
  for (auto& [name, values] : grid.int_cell_data) {
    if (values.size() != nt) {
      throw InvalidInput("dmesh: cell data \"" + name + "\" has " + std::to_string(values.size()) +
                         " entries for " + std::to_string(nt) + " tets");
    }
    if (name == "level" && !has_level) {
      has_level = true;
      m.level_slot = m.cell_data.size();
    }
    m.cell_data.push_back(std::move(values));
  }
  if (!has_level) {
    m.level_slot = m.cell_data.size();
    m.cell_data.emplace_back(nt, 0);
  }
  m.phi.assign(nv, 0.0);
  const std::vector<double>& known = params.known_phi;
  if (!known.empty() && known.size() != nv) {
    throw InvalidInput("dmesh: known_phi has " + std::to_string(known.size()) + " entries for " + std::to_string(nv) +
                       " vertices");
  }
  tbb::parallel_for(std::size_t{0}, nv, [&](std::size_t v) {
    m.phi[v] = !known.empty() && !std::isnan(known[v]) ? known[v] : phi(m.positions[v]);
  });
  for (std::size_t v = 0; v < nv; ++v) {
    if (!std::isfinite(m.phi[v])) {
      throw InvalidInput("dmesh: signed distance is not finite at grid vertex " + std::to_string(v));
    }
  }
  m.forced.assign(nv, 0);
  m.barred.assign(nv, 0);
  m.grid_boundary = params.grid_is_box ? dmesh_detail::box_boundary_vertices(m.positions)
                                : dmesh_detail::grid_boundary_vertices(m.tets, nv);
  dmesh_detail::add_landing_points(m, 0, phi, params.landing);
  return m;
}

// The end of each inadequate edge that joins E, and the non-manifold vertices; sorted, unique.
std::vector<int32_t> choose_enveloped(const WorkMesh& mesh, const Evaluation& ev, const SignedDistanceFn& phi,
                                      DMeshParams::EnvelopeRule rule) {
  std::vector<uint64_t> edges = ev.internal_marked_edges;
  edges.insert(edges.end(), ev.nonmanifold_edges.begin(), ev.nonmanifold_edges.end());
  std::vector<double> score;  // per vertex, for the Molino rule: max phi at excluded centroids
  if (rule == DMeshParams::EnvelopeRule::molino_excluded_centroid_phi) {
    std::vector<uint8_t> wanted(mesh.positions.size(), 0);
    for (const uint64_t e : edges) {
      wanted[static_cast<std::size_t>(edge_lo(e))] = 1;
      wanted[static_cast<std::size_t>(edge_hi(e))] = 1;
    }
    score.assign(mesh.positions.size(), -std::numeric_limits<double>::infinity());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.tets.size(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t t = r.begin(); t != r.end(); ++t) {
                          if (ev.kept[t] != 0) continue;
                          const Tet& tet = mesh.tets[t];
                          bool any = false;
                          for (const int32_t v : tet) any = any || wanted[static_cast<std::size_t>(v)] != 0;
                          if (!any) continue;
                          Vec3 c;
                          for (const int32_t v : tet) c += mesh.positions[static_cast<std::size_t>(v)];
                          const double value = phi(0.25 * c);
                          for (const int32_t v : tet) {
                            if (wanted[static_cast<std::size_t>(v)] != 0)
                              dmesh_detail::atomic_max(score[static_cast<std::size_t>(v)], value);
                          }
                        }
                      });
  }
  std::vector<int32_t> chosen(ev.nonmanifold_vertices.begin(), ev.nonmanifold_vertices.end());
  for (const uint64_t e : edges) {
    const int32_t a = edge_lo(e), b = edge_hi(e);  // a < b
    const double pa = mesh.phi[static_cast<std::size_t>(a)], pb = mesh.phi[static_cast<std::size_t>(b)];
    bool take_a = pa <= pb;
    if (!score.empty()) {
      const double sa = score[static_cast<std::size_t>(a)], sb = score[static_cast<std::size_t>(b)];
      take_a = sa < sb || (sa == sb && pa <= pb);
    }
    // A non-manifold edge may have one enveloped end (on the grid's boundary): take the other.
    if (ev.marked[static_cast<std::size_t>(a)] == 0) take_a = false;
    if (ev.marked[static_cast<std::size_t>(b)] == 0) take_a = true;
    chosen.push_back(take_a ? a : b);
  }
  // A collapsing edge: its deeper end (inside by construction), whatever the rule.
  for (const uint64_t e : ev.collapsing_edges) {
    const int32_t a = edge_lo(e), b = edge_hi(e);
    chosen.push_back(mesh.phi[static_cast<std::size_t>(a)] <= mesh.phi[static_cast<std::size_t>(b)] ? a : b);
  }
  std::sort(chosen.begin(), chosen.end());
  chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  return chosen;
}

// The inadequate edges (a) and (b) the first pass bisects: the diamond spines among them, whose
// bisection keeps the BMT shapes. Bisecting any other edge would make thin tets; those edges are
// left to the enveloping passes. Sorted.
std::vector<uint64_t> first_pass_edges(const WorkMesh& mesh, const Evaluation& ev) {
  std::vector<uint64_t> inadequate = ev.internal_marked_edges;
  inadequate.insert(inadequate.end(), ev.nonmanifold_edges.begin(), ev.nonmanifold_edges.end());
  std::sort(inadequate.begin(), inadequate.end());
  const std::vector<uint8_t> spine = dmesh_detail::diamond_spines(mesh.positions, mesh.tets, inadequate);
  std::vector<uint64_t> edges;
  for (std::size_t k = 0; k < inadequate.size(); ++k) {
    if (spine[k] != 0) edges.push_back(inadequate[k]);
  }
  return edges;
}

// The kept tets and their vertices, renumbered in their order: counts first, then every item
// written at its place in parallel.
DMesh compact(const WorkMesh& mesh, const Evaluation& ev, const std::vector<std::string>& data_names) {
  const std::size_t nv = mesh.positions.size();
  const std::size_t nt = mesh.tets.size();
  std::vector<uint8_t> used(nv, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      if (ev.kept[t] == 0) continue;
      for (const int32_t v : mesh.tets[t])
        std::atomic_ref<uint8_t>(used[static_cast<std::size_t>(v)]).store(1, std::memory_order_relaxed);
    }
  });
  std::vector<int32_t> new_index(nv, -1);
  int32_t next_vertex = 0;
  for (std::size_t v = 0; v < nv; ++v)
    if (used[v] != 0) new_index[v] = next_vertex++;
  std::vector<int32_t> tet_place(nt, -1);
  int32_t next_tet = 0;
  for (std::size_t t = 0; t < nt; ++t)
    if (ev.kept[t] != 0) tet_place[t] = next_tet++;

  DMesh out;
  const auto vertices = static_cast<std::size_t>(next_vertex);
  out.mesh.vertices.resize(vertices);
  out.phi.resize(vertices);
  out.enveloped.resize(vertices);
  out.marked.resize(vertices);
  out.source_vertex.resize(vertices);
  tbb::parallel_for(std::size_t{0}, nv, [&](std::size_t v) {
    if (new_index[v] < 0) return;
    const auto k = static_cast<std::size_t>(new_index[v]);
    out.mesh.vertices[k] = mesh.positions[v];
    out.phi[k] = mesh.phi[v];
    out.enveloped[k] = ev.enveloped[v];
    out.marked[k] = ev.marked[v];
    out.source_vertex[k] = v < mesh.input_vertices ? static_cast<int32_t>(v) : -1;
  });
  const auto tets = static_cast<std::size_t>(next_tet);
  out.mesh.tets.resize(tets);
  out.mesh.tet_region.resize(tets);
  for (const std::string& name : data_names) out.mesh.int_cell_data.emplace_back(name, std::vector<int32_t>(tets));
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      if (tet_place[t] < 0) continue;
      const auto k = static_cast<std::size_t>(tet_place[t]);
      Tet tet = mesh.tets[t];
      for (int32_t& v : tet) v = new_index[static_cast<std::size_t>(v)];
      out.mesh.tets[k] = tet;
      out.mesh.tet_region[k] = mesh.region[t];
      for (std::size_t d = 0; d < data_names.size(); ++d) out.mesh.int_cell_data[d].second[k] = mesh.cell_data[d][t];
    }
  });
  return out;
}

}  // namespace

DMesh build_dmesh(const TetMesh& grid, const SignedDistanceFn& phi, const DMeshParams& params) {
  return build_dmesh(TetMesh(grid), phi, params);
}

DMesh build_dmesh(TetMesh&& grid, const SignedDistanceFn& phi, const DMeshParams& params) {
  const double f = params.envelope_fraction;
  if (!(f > 0.0 && f < 1.0)) {
    throw InvalidInput("dmesh: envelope_fraction must lie in (0, 1), got " + std::to_string(f));
  }
  if (!(params.flatten_limit >= 0.0 && params.flatten_limit < 1.0) || !(params.anchor_depth >= 0.0) ||
      params.settle_rounds < 0) {
    throw InvalidInput("dmesh: flatten_limit must lie in [0, 1), anchor_depth be >= 0 and settle_rounds >= 0");
  }
  if (!(params.collapse_ratio >= 0.0 && params.collapse_ratio < 1.0)) {
    throw InvalidInput("dmesh: collapse_ratio must lie in [0, 1), got " + std::to_string(params.collapse_ratio));
  }
  if (params.max_passes < 0 || params.validity_passes < 0) {
    throw InvalidInput("dmesh: max_passes and validity_passes must be >= 0, got " + std::to_string(params.max_passes) +
                       " and " + std::to_string(params.validity_passes));
  }
  if (!phi) throw InvalidInput("dmesh: no signed distance function");
  const double ratio = (1.0 - f) / f;

  std::vector<std::string> data_names;
  for (const auto& entry : grid.int_cell_data) data_names.push_back(entry.first);
  const auto region_names = grid.region_names;
  WorkMesh mesh = make_work_mesh(std::move(grid), phi, params);
  const auto report_progress = [&](double fraction) {
    if (params.progress) params.progress(fraction);
  };
  report_progress(0.5);
  if (mesh.cell_data.size() > data_names.size()) data_names.emplace_back("level");

  DMeshStats stats;
  Evaluation ev;
  std::optional<dmesh_detail::VertexStars> stars;  // for the settling; reset when tets are split
  for (int pass = 0;; ++pass) {
    stats.vertices_settled_out += dmesh_detail::settle(mesh, ratio, params, stars);
    ev = dmesh_detail::evaluate(mesh, ratio, params.collapse_ratio);
    stats.evaluations.push_back(ev.counts);
    if (ev.adequate()) break;
    if (pass >= params.max_passes) {
      // Collapsing edges only: the d-mesh boundary is a closed 2-manifold already, and such an
      // edge costs quality, not validity (one end halts in the compression). Each pass forces
      // the deeper ends in, which can mark others next to them: on a thin part the chain may
      // outlast the passes (ogre -l 15: 1 left after 32), and failing there was worse.
      if (ev.counts.internal_marked_edges + ev.counts.nonmanifold_edges + ev.counts.nonmanifold_vertices ==
          0) {
        stats.collapsing_edges_left = ev.counts.collapsing_edges;
        break;
      }
    }
    // Inadequacies (a) to (c) go on being resolved past max_passes: ogre -l 13 --feature-levels
    // 9 had 17 (a) and 2 (b) left after 32 passes (it failed) and none after 64.
    if (pass >= std::max(params.max_passes, params.validity_passes)) {
      throw MeshingFailed("dmesh: still inadequate after " + std::to_string(pass) + " passes: " +
                          std::to_string(ev.counts.internal_marked_edges) + " internal edges with both ends marked, " +
                          std::to_string(ev.counts.nonmanifold_edges) + " non-manifold edges, " +
                          std::to_string(ev.counts.nonmanifold_vertices) + " non-manifold vertices, " +
                          std::to_string(ev.counts.collapsing_edges) + " collapsing edges");
    }
    stats.passes = pass + 1;
    report_progress(1.0 - 0.5 * std::pow(0.5, pass + 1));
    const std::vector<uint64_t> edges = pass == 0 ? first_pass_edges(mesh, ev) : std::vector<uint64_t>{};
    if (!edges.empty()) {
      std::vector<uint8_t> force(edges.size(), 0);
      for (std::size_t k = 0; k < edges.size(); ++k) {
        force[k] = std::binary_search(ev.internal_marked_edges.begin(), ev.internal_marked_edges.end(), edges[k]) ? 1 : 0;
      }
      stats.edges_bisected = static_cast<int64_t>(edges.size());
      for (std::size_t k = 0; k < edges.size(); ++k) stats.internal_edges_bisected += force[k];
      const std::size_t first_midpoint = mesh.positions.size();
      stars.reset();  // the split tets invalidate it; freed first, the bisection's arrays are the peak
      dmesh_detail::bisect_edges(mesh, edges, force, phi);
      for (std::size_t k = 0; k < edges.size(); ++k) {
        if (!std::isfinite(mesh.phi[first_midpoint + k])) {
          throw InvalidInput("dmesh: signed distance is not finite at a bisection midpoint");
        }
      }
      dmesh_detail::add_landing_points(mesh, first_midpoint, phi, params.landing);
    } else {
      const std::vector<int32_t> chosen = choose_enveloped(mesh, ev, phi, params.later_pass_rule);
      for (const int32_t v : chosen) mesh.forced[static_cast<std::size_t>(v)] = 1;
      stats.vertices_enveloped_later += static_cast<int64_t>(chosen.size());
      // No bisection follows: the tets and phi, so the 25% rule's failures, stay as they are.
      if (mesh.fixed_fails.empty()) mesh.fixed_fails = dmesh_detail::failing_vertices(mesh, ratio);
    }
  }

  DMesh out = compact(mesh, ev, data_names);
  stats.tets = static_cast<int64_t>(out.mesh.tets.size());
  stats.vertices = static_cast<int64_t>(out.mesh.vertices.size());
  for (std::size_t v = 0; v < out.enveloped.size(); ++v) {
    stats.enveloped += out.enveloped[v];
    stats.marked += out.marked[v];
  }
  stats.boundary_faces = ev.counts.boundary_faces;
  out.mesh.region_names = region_names;
  out.stats = std::move(stats);
  return out;
}

}  // namespace tetpress
