// compress_to_boundary: the mass-spring step loop (forces, marked-vertex motion, surface
// arrival, strain-limit halting as a Jacobi fixed point), parallel and deterministic.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "compress/altitude_kernel.hpp"
#include "compress/edge_kernel.hpp"
#include "compress/springs.hpp"
#include "compress/topology.hpp"
#include "tetpress/compress.hpp"
#include "tetpress/errors.hpp"

namespace tetpress {
namespace {

using namespace compress_detail;

constexpr std::size_t kGrain = 1024;
constexpr double kClamp = 0.95;  // clamp_steps: a long step is shortened to this * the limit

template <class Fn>
void parallel_each(std::size_t count, Fn&& fn) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, kGrain), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) fn(i);
  });
}

template <class Fn>
double parallel_min(std::size_t count, Fn&& fn) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, count, kGrain), 1.0e300,
      [&](const auto& r, double m) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) m = std::min(m, fn(i));
        return m;
      },
      [](double a, double b) { return std::min(a, b); });
}

void check_params(const CompressParams& p) {
  auto fail = [](const char* what) { throw InvalidInput(std::string("compress: bad parameter: ") + what); };
  if (!(p.ks > 0.0)) fail("ks must be > 0");
  if (!(p.kd >= 0.0)) fail("kd must be >= 0");
  if (!(p.dt > 0.0)) fail("dt must be > 0");
  if (!(p.speed > 0.0)) fail("speed must be > 0");
  if (!(p.min_height_fraction > 0.0 && p.min_height_fraction < 1.0)) {
    fail("min_height_fraction must be in (0, 1)");
  }
  if (!(p.max_step_fraction > 0.0)) fail("max_step_fraction must be > 0");
  if (p.max_steps < 0) fail("max_steps must be >= 0");
  if (p.halt_patience < 1) fail("halt_patience must be >= 1");
  if (p.altitude_phase_tets < 1) fail("altitude_phase_tets must be >= 1");
  if (p.stall_steps < 0) fail("stall_steps must be >= 0");
  if (!(p.stall_arrival_fraction >= 0.0)) fail("stall_arrival_fraction must be >= 0");
  if (!(p.arrival_tolerance >= 0.0)) fail("arrival_tolerance must be >= 0");
  if (p.altitude_springs_per_tet != 3 && p.altitude_springs_per_tet != 4) {
    fail("altitude_springs_per_tet must be 3 or 4");
  }
}


const std::vector<int32_t>* find_levels(const TetMesh& mesh) {
  for (const auto& [name, data] : mesh.int_cell_data) {
    if (name == "level") return &data;
  }
  return nullptr;
}

// Every input the step loop relies on: sizes, indices, orientation, levels, labels.
void check_input(const TetMesh& mesh, const std::vector<uint8_t>& marked, int max_level,
                 const BoundaryQueryFn& boundary, const std::vector<int32_t>* levels) {
  const std::size_t n = mesh.vertices.size();
  const std::size_t nt = mesh.tets.size();
  if (marked.size() != n) {
    throw InvalidInput(fmt::format("compress: marked has {} entries for {} vertices", marked.size(), n));
  }
  if (max_level < 0) throw InvalidInput("compress: max_level must be >= 0");
  if (!boundary) throw InvalidInput("compress: no boundary query");
  if (levels && levels->size() != nt) {
    throw InvalidInput(fmt::format("compress: \"level\" has {} entries for {} tets", levels->size(), nt));
  }
  for (std::size_t t = 0; t < nt; ++t) {
    const Tet& tet = mesh.tets[t];
    int marked_corners = 0;
    for (int32_t v : tet) {
      if (v < 0 || static_cast<std::size_t>(v) >= n) {
        throw InvalidInput(
            fmt::format("compress: tet {}: vertex index {} out of range ({} vertices)", t, v, n));
      }
      marked_corners += marked[static_cast<std::size_t>(v)] ? 1 : 0;
    }
    if (marked_corners == 4) throw InvalidInput(fmt::format("compress: tet {} has 4 marked vertices", t));
    const auto& x = mesh.vertices;
    if (!(signed_volume6(x[static_cast<std::size_t>(tet[0])], x[static_cast<std::size_t>(tet[1])],
                         x[static_cast<std::size_t>(tet[2])], x[static_cast<std::size_t>(tet[3])]) > 0.0)) {
      throw InvalidInput(fmt::format("compress: tet {} is not positively oriented", t));
    }
    if (levels) {
      const int32_t level = (*levels)[t];
      if (level < 0 || level > max_level) {
        throw InvalidInput(fmt::format("compress: tet {} has level {} outside [0, {}]", t, level, max_level));
      }
    }
  }
  if (!mesh.tet_region.empty()) {
    if (mesh.tet_region.size() != nt)
      throw InvalidInput(fmt::format("compress: tet_region has {} entries for {} tets", mesh.tet_region.size(), nt));
    for (std::size_t t = 0; t < nt; ++t)
      if (mesh.tet_region[t] < 1)
        throw InvalidInput(fmt::format("compress: tet {} has label {} (labels start at 1)", t, mesh.tet_region[t]));
  }
}

// Per marked vertex (compact index).
struct MarkedState {
  std::vector<int32_t> vertex;      // the mesh vertex
  std::vector<int8_t> side;         // +1 outside the model, -1 inside (at the current position)
  std::vector<double> abs_dist;     // |signed distance| at the last query
  std::vector<Vec3> closest;        // closest point at the last query
  std::vector<double> travel;       // path length since the last query
  std::vector<int32_t> halt_count;  // consecutive halted steps
  std::vector<Vec3> dir;            // unit direction of this step
  std::vector<uint8_t> no_normal;   // no boundary face / null normal: head for `closest`
  std::vector<uint8_t> point_target;  // the last query said: head for `closest`
  // This step's query at the trial position.
  std::vector<uint8_t> queried;
  std::vector<double> pending_dist;
  std::vector<Vec3> pending_closest;
};

// The particle system and its step loop; each step is a sequence of named passes. It runs on
// the vertices renumbered (see compress_to_boundary): original[i] is vertex i's number in the
// caller's mesh, and every sum over a vertex's edges or over the marked vertices goes in the
// order of those numbers, so the bits do not depend on the renumbering.
class Compression {
 public:
  Compression(std::vector<Vec3> positions, const std::vector<Tet>& tets, const std::vector<int32_t>& tet_region,
              const std::vector<uint8_t>& marked, int max_level, const std::vector<int32_t>* levels,
              const BoundaryQueryFn& boundary, const CompressParams& params, const std::vector<int32_t>& original);
  CompressResult run(const std::function<void(int, int, int, int)>& progress);
  int steps_left() const;  // the estimate of compress_to_boundary's progress

 private:
  const Vec3& corner(const std::vector<Vec3>& pos, std::size_t t, int k) const {
    return pos[static_cast<std::size_t>(tets_[t][static_cast<std::size_t>(k)])];
  }
  void rest_state();
  void masses(int max_level, const std::vector<int32_t>* levels);
  void init_marked(const std::vector<uint8_t>& marked);
  bool all_done() const;
  void phases();
  // The passes of one step, in order.
  void edge_springs();
  double altitude_springs();  // returns this state's min height ratio
  double phase_altitude_springs(std::size_t t0, std::size_t t1);
  void marked_directions();
  void trial_positions();
  void arrival_queries();
  void step_rule();
  void height_floor();
  void commit();
  CompressStepStats step_stats() const;
  bool tet_is_bad(std::size_t t) const;  // at the trial positions
  double height_ratio(const std::vector<Vec3>& pos, std::size_t t) const;
  CompressResult summary(int steps, double min_ratio);

  const std::vector<Tet>& tets_;
  const BoundaryQueryFn& boundary_;
  const CompressParams& params_;
  const std::vector<int32_t>& original_;
  const std::size_t n_, nt_;
  const MeshTopology topo_;
  const std::size_t phase_tets_;  // CompressParams::altitude_phase_tets
  // Rest state: edge lengths, tet heights (all four; the springs' copy may drop one, and is
  // kept only when it does).
  std::vector<double> rest_;
  std::vector<std::array<double, 4>> h0_all_, h0_spring_;
  std::vector<double> inv_mass_, ell_;
  std::vector<uint8_t> fixed_;
  MarkedState ms_;
  std::vector<int32_t> slot_;  // per vertex: its marked index, -1 when not marked
  // Positions and velocities; trial ones of this step.
  std::vector<Vec3> x_, v_, xt_, vtr_;
  // The altitude springs are computed by phases of phase_tets_ consecutive tets: the force on
  // corner k of tet t of the phase at 4 (t - first) + k, and each of its tets' current smallest
  // height, then added to the forces of the vertices that phase touches (their tets come in
  // increasing order, so each vertex adds its corners in the order of a single pass).
  std::vector<Vec3> corner_f_;
  std::vector<double> tet_minh_;
  std::vector<int64_t> phase_start_;     // per phase + 1, into phase_vertices_
  std::vector<int32_t> phase_vertices_;  // per phase: the vertices of its tets, increasing
  // Per vertex during a step: the spring forces so far, the smallest height of its tets so
  // far, and how many of its vertex_tets items have been added.
  std::vector<Vec3> force_;
  std::vector<double> minh_;
  std::vector<int32_t> added_;
  std::vector<double> step_limit2_;
  std::vector<uint8_t> moving_, halted_, arriving_, bad_, newly_, arrived_;
  std::vector<int32_t> tet_stamp_;
  int32_t stamp_ = 0;  // one per fixed-point round (all reset before it would wrap)
};

Compression::Compression(std::vector<Vec3> positions, const std::vector<Tet>& tets,
                         const std::vector<int32_t>& tet_region, const std::vector<uint8_t>& marked, int max_level,
                         const std::vector<int32_t>* levels, const BoundaryQueryFn& boundary,
                         const CompressParams& params, const std::vector<int32_t>& original)
    : tets_(tets),
      boundary_(boundary),
      params_(params),
      original_(original),
      n_(positions.size()),
      nt_(tets.size()),
      topo_(build_topology(n_, tets, tet_region, original)),
      phase_tets_(params.altitude_phase_tets),
      x_(std::move(positions)) {
  rest_state();
  masses(max_level, levels);
  init_marked(marked);
  v_.assign(n_, Vec3{});
  xt_.resize(n_);
  vtr_.resize(n_);
  phases();
  force_.resize(n_);
  minh_.resize(n_);
  added_.resize(n_);
  step_limit2_.assign(n_, 0.0);
  moving_.assign(n_, 0);
  halted_.assign(n_, 0);
  arriving_.assign(n_, 0);
  newly_.assign(n_, 0);
  arrived_.assign(n_, 0);
  bad_.assign(nt_, 0);
  tet_stamp_.assign(nt_, -1);

}

// The vertices of each phase's tets (vertex_tets lists each vertex's tets in increasing order,
// so its phases come in order too).
void Compression::phases() {
  const std::size_t count = nt_ == 0 ? 0 : (nt_ - 1) / phase_tets_ + 1;
  const auto& vt = topo_.vertex_tets;
  const std::size_t size = std::min(nt_, phase_tets_);
  corner_f_.resize(4 * size);
  tet_minh_.resize(size);
  phase_start_.assign(count + 1, 0);
  const auto each_phase = [&](std::size_t i, auto&& fn) {
    std::size_t last = count;
    for (int64_t s = vt.begin(i); s < vt.end(i); ++s) {
      const std::size_t phase = static_cast<std::size_t>(vt.item[static_cast<std::size_t>(s)] >> 2) / phase_tets_;
      if (phase != last) fn(phase);
      last = phase;
    }
  };
  for (std::size_t i = 0; i < n_; ++i) each_phase(i, [&](std::size_t phase) { ++phase_start_[phase + 1]; });
  for (std::size_t p = 0; p < count; ++p) phase_start_[p + 1] += phase_start_[p];
  phase_vertices_.resize(static_cast<std::size_t>(phase_start_[count]));
  std::vector<int64_t> fill(phase_start_.begin(), phase_start_.end() - 1);
  for (std::size_t i = 0; i < n_; ++i) {
    each_phase(i, [&](std::size_t phase) {
      phase_vertices_[static_cast<std::size_t>(fill[phase]++)] = static_cast<int32_t>(i);
    });
  }
}

void Compression::rest_state() {
  const std::size_t ne = topo_.edges.size();
  rest_.resize(ne);
  parallel_each(ne, [&](std::size_t e) {
    rest_[e] = norm(x_[static_cast<std::size_t>(topo_.edges[e][0])] - x_[static_cast<std::size_t>(topo_.edges[e][1])]);
  });
  const bool drop_longest = params_.altitude_springs_per_tet == 3;
  h0_all_.resize(nt_);
  if (drop_longest || !params_.reaction_to_face) h0_spring_.resize(nt_);
  parallel_each(nt_, [&](std::size_t t) {
    const auto g = tet_geometry(corner(x_, t, 0), corner(x_, t, 1), corner(x_, t, 2), corner(x_, t, 3));
    int longest = 0;
    for (int k = 0; k < 4; ++k) {
      h0_all_[t][static_cast<std::size_t>(k)] = g.vol6 / norm(g.n[static_cast<std::size_t>(k)]);
      if (h0_all_[t][static_cast<std::size_t>(k)] > h0_all_[t][static_cast<std::size_t>(longest)]) longest = k;
    }
    if (h0_spring_.empty()) return;
    h0_spring_[t] = h0_all_[t];
    if (drop_longest) h0_spring_[t][static_cast<std::size_t>(longest)] = 0.0;
  });
}

// Masses by level and the mean incident edge length of every vertex; a vertex in no tet is fixed.
void Compression::masses(int max_level, const std::vector<int32_t>* levels) {
  const auto& vt = topo_.vertex_tets;
  const auto& ve = topo_.vertex_edges;
  inv_mass_.assign(n_, 0.0);
  ell_.assign(n_, 0.0);
  fixed_.assign(n_, 0);
  parallel_each(n_, [&](std::size_t i) {
    const int64_t deg = vt.end(i) - vt.begin(i);
    if (deg == 0) {
      fixed_[i] = 1;
      return;
    }
    double mass = 0.0;
    for (int64_t s = vt.begin(i); s < vt.end(i); ++s) {
      const auto t = static_cast<std::size_t>(vt.item[static_cast<std::size_t>(s)] / 4);
      mass += levels ? (static_cast<double>((*levels)[t]) + 1.0) / (static_cast<double>(max_level) + 1.0) : 1.0;
    }
    inv_mass_[i] = static_cast<double>(deg) / mass;
    double len = 0.0;
    for (int64_t s = ve.begin(i); s < ve.end(i); ++s) len += rest_[static_cast<std::size_t>(ve.item[static_cast<std::size_t>(s)] / 2)];
    ell_[i] = len / static_cast<double>(ve.end(i) - ve.begin(i));
  });
}

void Compression::init_marked(const std::vector<uint8_t>& marked) {
  slot_.assign(n_, -1);
  for (std::size_t i = 0; i < n_; ++i) {
    if (!marked[i]) continue;
    if (fixed_[i]) throw InvalidInput(fmt::format("compress: marked vertex {} is in no tet", original_[i]));
    slot_[i] = static_cast<int32_t>(ms_.vertex.size());
    ms_.vertex.push_back(static_cast<int32_t>(i));
  }
  const std::size_t nm = ms_.vertex.size();
  ms_.side.assign(nm, 1);
  ms_.abs_dist.assign(nm, 0.0);
  ms_.closest.assign(nm, Vec3{});
  ms_.travel.assign(nm, 0.0);
  ms_.halt_count.assign(nm, 0);
  ms_.dir.assign(nm, Vec3{});
  ms_.no_normal.assign(nm, 0);
  ms_.point_target.assign(nm, 0);
  ms_.queried.assign(nm, 0);
  ms_.pending_dist.assign(nm, 0.0);
  ms_.pending_closest.assign(nm, Vec3{});
  parallel_each(nm, [&](std::size_t m) {
    const auto i = static_cast<std::size_t>(ms_.vertex[m]);
    const BoundaryTarget b = boundary_(static_cast<int32_t>(i), x_[i]);
    ms_.side[m] = b.signed_distance > 0.0 ? 1 : -1;
    ms_.abs_dist[m] = std::abs(b.signed_distance);
    ms_.closest[m] = b.closest;
    ms_.point_target[m] = b.point_target ? 1 : 0;
  });
}

bool Compression::tet_is_bad(std::size_t t) const {
  const auto g = tet_geometry(corner(xt_, t, 0), corner(xt_, t, 1), corner(xt_, t, 2), corner(xt_, t, 3));
  if (!(g.vol6 > 0.0)) return true;
  for (int k = 0; k < 4; ++k) {
    const double floor_h = params_.min_height_fraction * h0_all_[t][static_cast<std::size_t>(k)];
    if (g.vol6 * g.vol6 < floor_h * floor_h * squared_norm(g.n[static_cast<std::size_t>(k)])) return true;
  }
  return false;
}

double Compression::height_ratio(const std::vector<Vec3>& pos, std::size_t t) const {
  const auto g = tet_geometry(corner(pos, t, 0), corner(pos, t, 1), corner(pos, t, 2), corner(pos, t, 3));
  double r = 1.0e300;
  for (int k = 0; k < 4; ++k)
    r = std::min(r, g.vol6 / (norm(g.n[static_cast<std::size_t>(k)]) * h0_all_[t][static_cast<std::size_t>(k)]));
  return r;
}

bool Compression::all_done() const {
  for (std::size_t m = 0; m < ms_.vertex.size(); ++m)
    if (!arrived_[static_cast<std::size_t>(ms_.vertex[m])] && ms_.halt_count[m] < params_.halt_patience) return false;
  return true;
}

// 1. The edge springs of every vertex (an edge's force is computed from its first vertex, and
// negated for the second: x + (-f) == x - f exactly, so both ends see the same bits): each
// vertex's force starts with their sum.
void Compression::edge_springs() {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_, kGrain), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      added_[i] = 0;
      minh_[i] = 1.0e300;
    }
    edge_springs_range(r.begin(), r.end(), topo_.vertex_edges, topo_.edges, x_, v_, rest_, params_.ks,
                       params_.kd, fixed_, force_);
  });
}

// 2. Altitude spring forces, phase by phase, added to the vertex forces; the current smallest
// height of the tets of every vertex. The ratio height / initial height of this state is
// reduced on the way (min is exact in any order, so this stays deterministic).
double Compression::altitude_springs() {
  const auto& vt = topo_.vertex_tets;
  double ratio = 1.0e300;
  for (std::size_t p = 0; p + 1 < phase_start_.size(); ++p) {
    const std::size_t t0 = p * phase_tets_, t1 = std::min(nt_, t0 + phase_tets_);
    ratio = std::min(ratio, phase_altitude_springs(t0, t1));
    const auto first = static_cast<std::size_t>(phase_start_[p]);
    // Into locals and through raw pointers (no reload of the vectors after each store): the
    // same additions in the same order, so the same bits.
    const Vec3* const corner_f = corner_f_.data();
    const double* const tet_minh = tet_minh_.data();
    parallel_each(static_cast<std::size_t>(phase_start_[p + 1]) - first, [&](std::size_t k) {
      const auto i = static_cast<std::size_t>(phase_vertices_[first + k]);
      if (fixed_[i]) return;
      const int64_t end = vt.end(i);
      int64_t s = vt.begin(i) + added_[i];
      Vec3 force = force_[i];
      double minh = minh_[i];
      for (; s < end; ++s) {
        const auto corner = static_cast<std::size_t>(vt.item[static_cast<std::size_t>(s)]);
        if ((corner >> 2) >= t1) break;
        force += corner_f[corner - 4 * t0];
        minh = std::min(minh, tet_minh[(corner >> 2) - t0]);
      }
      force_[i] = force;
      minh_[i] = minh;
      added_[i] = static_cast<int32_t>(s - vt.begin(i));
    });
  }
  return ratio;
}

// The altitude springs of tets [t0, t1) into the phase buffers (default springs: the
// vectorized kernel); returns their min height ratio.
double Compression::phase_altitude_springs(std::size_t t0, std::size_t t1) {
  const double ks = params_.ks;
  if (h0_spring_.empty()) {
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(t0, t1, kGrain), 1.0e300,
        [&](const auto& r, double m) {
          return std::min(m, altitude_range(r.begin(), r.end(), tets_, x_, h0_all_, ks, t0, corner_f_.data(),
                                            tet_minh_.data()));
        },
        [](double a, double b) { return std::min(a, b); });
  }
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(t0, t1, kGrain), 1.0e300,
      [&](const auto& range, double m) {
        for (std::size_t t = range.begin(); t < range.end(); ++t) {
          const auto g = tet_geometry(corner(x_, t, 0), corner(x_, t, 1), corner(x_, t, 2), corner(x_, t, 3));
          const auto f = altitude_forces(g, h0_spring_[t], ks, params_.reaction_to_face);
          double nmax = 0.0;
          for (int k = 0; k < 4; ++k) {
            const double n2 = squared_norm(g.n[static_cast<std::size_t>(k)]);
            nmax = std::max(nmax, n2);
            m = std::min(m, g.vol6 / (std::sqrt(n2) * h0_all_[t][static_cast<std::size_t>(k)]));
          }
          tet_minh_[t - t0] = g.vol6 / std::sqrt(nmax);
          for (std::size_t k = 0; k < 4; ++k) corner_f_[(t - t0) * 4 + k] = f[k];
        }
        return m;
      },
      [](double a, double b) { return std::min(a, b); });
}

// 3. The direction of every marked vertex still on its way.
void Compression::marked_directions() {
  const auto& vb = topo_.vertex_boundary_faces;
  parallel_each(ms_.vertex.size(), [&](std::size_t m) {
    const auto i = static_cast<std::size_t>(ms_.vertex[m]);
    if (arrived_[i]) return;
    Vec3 sum{};
    bool one_pair = true;  // a vertex on surfaces of several label pairs heads for `closest`
    for (int64_t s = vb.begin(i); s < vb.end(i); ++s) {
      const auto face = static_cast<std::size_t>(vb.item[static_cast<std::size_t>(s)]);
      const auto& f = topo_.boundary_faces[face];
      one_pair = one_pair && topo_.boundary_face_labels[face] ==
                                 topo_.boundary_face_labels[static_cast<std::size_t>(vb.item[static_cast<std::size_t>(vb.begin(i))])];
      sum += triangle_area_vector(x_[static_cast<std::size_t>(f[0])], x_[static_cast<std::size_t>(f[1])],
                                  x_[static_cast<std::size_t>(f[2])]);
    }
    const double len = one_pair && !ms_.point_target[m] ? norm(sum) : 0.0;
    if (len > 0.0) {
      ms_.no_normal[m] = 0;
      ms_.dir[m] = (ms_.side[m] > 0 ? -1.0 / len : 1.0 / len) * sum;
    } else {
      ms_.no_normal[m] = 1;
      ms_.dir[m] = normalized(ms_.closest[m] - x_[i]);
    }
  });
}

// 4. Trial positions and velocities from the forces of 1-2.
void Compression::trial_positions() {
  const double dt = params_.dt;
  const bool semi = params_.integrator == CompressIntegrator::semi_implicit_euler;
  parallel_each(n_, [&](std::size_t i) {
    halted_[i] = 0;
    arriving_[i] = 0;
    newly_[i] = 0;
    if (fixed_[i]) {
      xt_[i] = x_[i];
      vtr_[i] = Vec3{};
      moving_[i] = 0;
      return;
    }
    const Vec3& force = force_[i];
    const double limit = params_.max_step_fraction * minh_[i];
    step_limit2_[i] = limit * limit;
    const int32_t m = slot_[i];
    if (m >= 0) {
      const Vec3& d = ms_.dir[static_cast<std::size_t>(m)];
      const Vec3 w = v_[i] - dot(v_[i], d) * d;
      const Vec3 w1 = w + (dt * inv_mass_[i]) * (force - dot(force, d) * d);
      const double s = params_.speed * ell_[i] * dt;
      xt_[i] = x_[i] + s * d + dt * (semi ? w1 : w);
      vtr_[i] = (s / dt) * d + w1;
    } else {
      const Vec3 a = inv_mass_[i] * force;
      if (semi) {
        vtr_[i] = v_[i] + dt * a;
        xt_[i] = x_[i] + dt * vtr_[i];
      } else {
        xt_[i] = x_[i] + dt * v_[i];
        vtr_[i] = v_[i] + dt * a;
      }
    }
    if (params_.clamp_steps) {
      const double len = norm(xt_[i] - x_[i]);
      if (len > kClamp * limit) {
        const double c = kClamp * limit / len;
        xt_[i] = x_[i] + c * (xt_[i] - x_[i]);
        vtr_[i] *= c;
      }
    }
    moving_[i] = xt_[i] == x_[i] ? 0 : 1;
  });
}

// 5. Surface queries where the 1-Lipschitz bound allows an arrival; placement.
void Compression::arrival_queries() {
  parallel_each(ms_.vertex.size(), [&](std::size_t m) {
    const auto i = static_cast<std::size_t>(ms_.vertex[m]);
    ms_.queried[m] = 0;
    if (arrived_[i]) return;
    const double tol = params_.arrival_tolerance * ell_[i];
    const double travel = ms_.travel[m] + norm(xt_[i] - x_[i]);
    if (!ms_.no_normal[m] && ms_.abs_dist[m] - travel > tol) return;
    const BoundaryTarget b = boundary_(static_cast<int32_t>(i), xt_[i]);
    ms_.queried[m] = 1;
    ms_.pending_dist[m] = b.signed_distance;
    ms_.pending_closest[m] = b.closest;
    ms_.point_target[m] = b.point_target ? 1 : 0;
    // Heading straight for `closest`, a vertex that would reach it this step arrives.
    const bool reaches = ms_.no_normal[m] && norm(ms_.closest[m] - x_[i]) <= params_.speed * ell_[i] * params_.dt + tol;
    if (reaches || b.signed_distance * ms_.side[m] <= 0.0 || std::abs(b.signed_distance) <= tol) {
      arriving_[i] = 1;
      xt_[i] = b.closest;
      moving_[i] = xt_[i] == x_[i] ? 0 : 1;
    }
  });
}

// 6. Step rule (not for a placement on the surface).
void Compression::step_rule() {
  parallel_each(n_, [&](std::size_t i) {
    if (moving_[i] && !arriving_[i] && squared_norm(xt_[i] - x_[i]) > step_limit2_[i]) {
      halted_[i] = 1;
      xt_[i] = x_[i];
    }
  });
}

// 7. Height floor: Jacobi fixed point over the tets.
void Compression::height_floor() {
  const auto& vt = topo_.vertex_tets;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt_, kGrain), [&](const auto& r) {
    below_floor_range(r.begin(), r.end(), tets_, xt_, h0_all_, params_.min_height_fraction, bad_);
  });
  parallel_each(n_, [&](std::size_t i) {
    if (!moving_[i] || halted_[i]) return;
    for (int64_t s = vt.begin(i); s < vt.end(i); ++s) {
      if (bad_[static_cast<std::size_t>(vt.item[static_cast<std::size_t>(s)] >> 2)]) {
        newly_[i] = 1;
        return;
      }
    }
  });
  std::vector<int32_t> round_halted;
  for (std::size_t i = 0; i < n_; ++i)
    if (newly_[i]) round_halted.push_back(static_cast<int32_t>(i));
  std::vector<int32_t> candidates, next;
  while (!round_halted.empty()) {
    for (int32_t i : round_halted) {
      const auto u = static_cast<std::size_t>(i);
      halted_[u] = 2;  // by the height floor
      xt_[u] = x_[u];
    }
    candidates.clear();
    for (int32_t i : round_halted) {
      const auto u = static_cast<std::size_t>(i);
      for (int64_t s = vt.begin(u); s < vt.end(u); ++s) {
        const auto t = static_cast<std::size_t>(vt.item[static_cast<std::size_t>(s)] >> 2);
        if (tet_stamp_[t] != stamp_) {
          tet_stamp_[t] = stamp_;
          candidates.push_back(static_cast<int32_t>(t));
        }
      }
    }
    if (++stamp_ == std::numeric_limits<int32_t>::max()) {
      std::fill(tet_stamp_.begin(), tet_stamp_.end(), -1);
      stamp_ = 0;
    }
    next.clear();
    for (int32_t t : candidates) {
      const auto u = static_cast<std::size_t>(t);
      if (!tet_is_bad(u)) continue;
      for (int32_t c : tets_[u]) {
        const auto cu = static_cast<std::size_t>(c);
        if (moving_[cu] && !halted_[cu]) next.push_back(c);
      }
    }
    std::sort(next.begin(), next.end());
    next.erase(std::unique(next.begin(), next.end()), next.end());
    round_halted.swap(next);
  }
}

// 8. Commit the trial state (halted vertices keep their position and lose their velocity).
void Compression::commit() {
  parallel_each(n_, [&](std::size_t i) {
    if (fixed_[i]) return;
    v_[i] = halted_[i] ? Vec3{} : vtr_[i];
    const int32_t m = slot_[i];
    if (m < 0) {
      if (!halted_[i]) x_[i] = xt_[i];
      return;
    }
    const auto mu = static_cast<std::size_t>(m);
    if (halted_[i]) {
      ++ms_.halt_count[mu];
      return;
    }
    ms_.halt_count[mu] = 0;
    if (ms_.queried[mu]) {
      ms_.abs_dist[mu] = std::abs(ms_.pending_dist[mu]);
      ms_.closest[mu] = ms_.pending_closest[mu];
      ms_.travel[mu] = 0.0;
    } else {
      ms_.travel[mu] += norm(xt_[i] - x_[i]);
    }
    x_[i] = xt_[i];
    if (arriving_[i]) {
      fixed_[i] = 1;
      arrived_[i] = 1;
      v_[i] = Vec3{};
    }
  });
}

CompressStepStats Compression::step_stats() const {
  CompressStepStats stats;
  for (std::size_t i = 0; i < n_; ++i) stats.halted += halted_[i] ? 1 : 0;
  for (const int32_t vertex : ms_.vertex) {
    const auto i = static_cast<std::size_t>(vertex);
    stats.marked_halted_by_step += halted_[i] == 1 ? 1 : 0;
    stats.marked_halted_by_floor += halted_[i] == 2 ? 1 : 0;
    stats.failed_placements += halted_[i] && arriving_[i] ? 1 : 0;
    stats.arrived += arrived_[i];
  }
  return stats;
}

// For the progress only (not part of the result): see compress_to_boundary.
int Compression::steps_left() const {
  const std::size_t nm = ms_.vertex.size();
  const double per_step = params_.speed * params_.dt;
  double most = 0.0;
  for (std::size_t m = 0; m < nm; ++m) {
    const auto i = static_cast<std::size_t>(ms_.vertex[m]);
    if (arrived_[i] || ms_.halt_count[m] >= params_.halt_patience) continue;
    const double steps = ms_.halt_count[m] > 0 ? static_cast<double>(params_.halt_patience - ms_.halt_count[m])
                                               : std::max(0.0, ms_.abs_dist[m] - ms_.travel[m]) / (per_step * ell_[i]);
    most = std::max(most, std::max(1.0, steps));
  }
  return static_cast<int>(std::min(most, static_cast<double>(params_.max_steps)));
}

CompressResult Compression::run(const std::function<void(int, int, int, int)>& progress) {
  const std::size_t nm = ms_.vertex.size();
  std::vector<CompressStepStats> history;
  std::vector<int> arrived_after;  // per step
  const double stall_arrivals = params_.stall_arrival_fraction * static_cast<double>(nm);
  double min_ratio = 1.0;
  int step = 0, arrived = 0;
  bool stalled = false;
  while (step < params_.max_steps && !all_done() && !stalled) {
    edge_springs();
    min_ratio = std::min(min_ratio, altitude_springs());
    marked_directions();
    trial_positions();
    arrival_queries();
    step_rule();
    height_floor();
    commit();
    CompressStepStats stats = step_stats();
    arrived = stats.arrived;
    ++step;
    if (params_.record_history) {
      stats.min_height_ratio = parallel_min(nt_, [&](std::size_t t) { return height_ratio(x_, t); });
      history.push_back(stats);
    }
    if (progress) progress(step, arrived, static_cast<int>(nm), std::min(steps_left(), params_.max_steps - step));
    arrived_after.push_back(arrived);
    const auto window = static_cast<std::size_t>(params_.stall_steps);
    stalled = window > 0 && arrived_after.size() > window &&
              static_cast<double>(arrived - arrived_after[arrived_after.size() - 1 - window]) < stall_arrivals;
  }
  CompressResult result = summary(step, min_ratio);
  result.marked_count = static_cast<int>(nm);
  result.arrived_count = arrived;
  result.history = std::move(history);
  result.stalled = stalled;
  return result;
}

CompressResult Compression::summary(int steps, double min_ratio) {
  CompressResult result;
  const std::size_t nm = ms_.vertex.size();
  if (nt_) min_ratio = std::min(min_ratio, parallel_min(nt_, [&](std::size_t t) { return height_ratio(x_, t); }));
  result.steps = steps;
  result.min_height_ratio = min_ratio;
  result.halted_at_end.assign(n_, 0);
  result.on_hull.assign(n_, 0);
  for (std::size_t f = 0; f < topo_.boundary_faces.size(); ++f)
    if (topo_.boundary_face_labels[f][0] == 0)  // the label pair {0, the tet's}: no tet beyond
      for (const int32_t v : topo_.boundary_faces[f]) result.on_hull[static_cast<std::size_t>(v)] = 1;
  std::vector<double> left(nm, 0.0);
  parallel_each(nm, [&](std::size_t m) {
    const auto i = static_cast<std::size_t>(ms_.vertex[m]);
    if (!arrived_[i]) left[m] = std::abs(boundary_(static_cast<int32_t>(i), x_[i]).signed_distance);
  });
  // The marked vertices in the caller's order, for the sum.
  std::vector<int32_t> in_order(nm);
  for (std::size_t m = 0; m < nm; ++m) in_order[m] = static_cast<int32_t>(m);
  std::sort(in_order.begin(), in_order.end(), [&](int32_t a, int32_t b) {
    return original_[static_cast<std::size_t>(ms_.vertex[static_cast<std::size_t>(a)])] <
           original_[static_cast<std::size_t>(ms_.vertex[static_cast<std::size_t>(b)])];
  });
  double sum_left = 0.0;
  for (const int32_t marked_index : in_order) {
    const auto m = static_cast<std::size_t>(marked_index);
    const auto i = static_cast<std::size_t>(ms_.vertex[m]);
    if (arrived_[i]) continue;
    result.max_distance_left = std::max(result.max_distance_left, left[m]);
    sum_left += left[m];
    if (steps > 0 && halted_[i]) result.halted_at_end[i] = 1;
    if (ms_.halt_count[m] >= params_.halt_patience) {
      ++result.stuck_count;
    } else {
      ++result.moving_count;
    }
  }
  const int not_arrived = result.stuck_count + result.moving_count;
  result.mean_distance_left = not_arrived ? sum_left / not_arrived : 0.0;
  result.positions = std::move(x_);
  result.arrived = std::move(arrived_);
  return result;
}

// The vertices in the order the tets first use them (those of no tet last, in their order):
// the old number of each new one; renumbered: the new number of each old one.
std::vector<int32_t> first_use_numbering(const std::vector<Tet>& tets, std::size_t vertex_count,
                                         std::vector<int32_t>& renumbered) {
  renumbered.assign(vertex_count, -1);
  std::vector<int32_t> original;
  original.reserve(vertex_count);
  const auto take = [&](int32_t v) {
    int32_t& slot = renumbered[static_cast<std::size_t>(v)];
    if (slot >= 0) return;
    slot = static_cast<int32_t>(original.size());
    original.push_back(v);
  };
  for (const Tet& tet : tets)
    for (const int32_t v : tet) take(v);
  for (std::size_t v = 0; v < vertex_count; ++v) take(static_cast<int32_t>(v));
  return original;
}

}  // namespace

CompressResult compress_to_boundary(const TetMesh& mesh, const std::vector<uint8_t>& marked, int max_level,
                                    const BoundaryQueryFn& boundary, const CompressParams& params,
                                    const std::function<void(int, int, int, int)>& progress) {
  check_params(params);
  const std::vector<int32_t>* levels = find_levels(mesh);
  check_input(mesh, marked, max_level, boundary, levels);
  // The step loop runs on the vertices numbered in the order the tets first use them: a run of
  // tets then touches a run of vertices, and the per-vertex arrays are walked with far fewer
  // cache misses than in the caller's numbering (spot -e 0.5%, 2 cores: 2.12 -> 1.92 s; the
  // gather of the altitude forces did not scale with threads before). The same bits.
  const std::size_t n = mesh.vertices.size();
  std::vector<int32_t> renumbered;
  const std::vector<int32_t> original = first_use_numbering(mesh.tets, n, renumbered);
  std::vector<Tet> tets(mesh.tets.size());
  parallel_each(tets.size(), [&](std::size_t t) {
    for (std::size_t k = 0; k < 4; ++k) tets[t][k] = renumbered[static_cast<std::size_t>(mesh.tets[t][k])];
  });
  std::vector<Vec3> positions(n);
  std::vector<uint8_t> renumbered_marked(n);
  parallel_each(n, [&](std::size_t i) {
    positions[i] = mesh.vertices[static_cast<std::size_t>(original[i])];
    renumbered_marked[i] = marked[static_cast<std::size_t>(original[i])];
  });
  const BoundaryQueryFn renumbered_boundary = [&](int32_t v, const Vec3& p) {
    return boundary(original[static_cast<std::size_t>(v)], p);
  };
  CompressResult result = Compression(std::move(positions), tets, mesh.tet_region, renumbered_marked, max_level,
                                      levels, renumbered_boundary, params, original)
                              .run(progress);
  // Back to the caller's numbering.
  const auto back = [&](auto& per_vertex) {
    auto copy = per_vertex;
    parallel_each(n, [&](std::size_t i) { per_vertex[static_cast<std::size_t>(original[i])] = copy[i]; });
  };
  back(result.positions);
  back(result.arrived);
  back(result.halted_at_end);
  back(result.on_hull);
  return result;
}

}  // namespace tetpress
