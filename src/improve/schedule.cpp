// Schedule: the worklist of tets below the target, rounds of pending placement, smoothing
// in colour batches (parallel, thread-count independent) and flips in quality order.
#include "improve/schedule.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "improve/grow.hpp"

namespace tetpress::improve_detail {
namespace {

std::size_t at(int32_t v) { return static_cast<std::size_t>(v); }

class Stopwatch {
 public:
  explicit Stopwatch(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~Stopwatch() { total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  Stopwatch(const Stopwatch&) = delete;
  Stopwatch& operator=(const Stopwatch&) = delete;

 private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

// A contraction whose merged tets start below this fraction of the worst quality around is not
// smoothed and measured (see try_contraction).
constexpr double kHopelessContraction = 0.2;

void sort_unique(std::vector<int32_t>& v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
}

}  // namespace

Schedule::Schedule(TetMesh& mesh, const ImproveConstraints& constraints, const ImproveParams& params,
                   ImproveStats& stats)
    : topology_(mesh),
      positions_(mesh.vertices),
      roles_(constraints.role.empty() ? std::vector<VertexRole>(mesh.vertices.size(), VertexRole::free) : constraints.role),
      pending_(constraints.pending.empty() ? std::vector<uint8_t>(mesh.vertices.size(), 0) : constraints.pending),
      user_target_(constraints.target),
      params_(params),
      stats_(stats) {
  input_vertices_ = positions_.size();
  target_deg_ = params.target_quality_deg;
  contraction_below_deg_ = params.contraction_below_deg;
  contracted_.assign(positions_.size(), 0);
  label_volume_ = constraints.label_volume;
  // A free vertex on the hull or on a face between two labels would move that surface: it
  // stays where it is.
  {
    std::vector<uint8_t> bounding(positions_.size(), 0);
    for (std::size_t t = 0; t < topology_.slot_count(); ++t) {
      if (!topology_.alive(static_cast<int32_t>(t))) continue;
      const Tet& k = topology_.tet(static_cast<int32_t>(t));
      for (int i = 0; i < 4; ++i)
        if (!topology_.interior_face(static_cast<int32_t>(t), i))
          for (int j = 1; j < 4; ++j) bounding[at(k[static_cast<std::size_t>((i + j) % 4)])] = 1;
    }
    for (std::size_t v = 0; v < roles_.size(); ++v)
      if (roles_[v] == VertexRole::free && bounding[v] != 0) {
        roles_[v] = VertexRole::fixed;
        ++stats_.free_vertices_fixed;
      }
  }
  if (user_target_) target_ = [this](int32_t v, const Vec3& p) { return user_target_(origin(v), p); };
  weights_ = {params.max_angle_weight, params.radius_ratio_weight};
  smoothing_.weight = weights_;
  smoothing_.iterations = params.smoothing_iterations;
  smoothing_.line_search_steps = params.line_search_steps;
  smoothing_.feature_tolerance = params.feature_tolerance;
  smoothing_.min_improvement = params.min_improvement_deg;
  smoothing_.active_window = params.active_window_deg;
  vertex_changed_.assign(positions_.size(), 1);
  vertex_tried_.assign(positions_.size(), 0);
  quality_.resize(topology_.slot_count());
  std::vector<int32_t> all(quality_.size());
  std::iota(all.begin(), all.end(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, all.size(), 4096),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      set_qualities(std::span<const int32_t>(all).subspan(r.begin(), r.size()));
                    });
  worklist_below_target();
}

void Schedule::worklist_below_target() {
  worklist_.clear();
  for (std::size_t t = 0; t < std::min(topology_.slot_count(), quality_.size()); ++t)
    if (topology_.alive(static_cast<int32_t>(t)) && quality_[t] < target_deg_)
      worklist_.push_back(static_cast<int32_t>(t));
}

double Schedule::quality_of_slot(int32_t t) const {
  const Tet& k = topology_.tet(t);
  return tet_quality(positions_[at(k[0])], positions_[at(k[1])], positions_[at(k[2])], positions_[at(k[3])],
                     weights_);
}

void Schedule::set_qualities(std::span<const int32_t> slots) {
  const auto corners = [&](int32_t t) {
    const Tet& k = topology_.tet(t);
    return std::array<Vec3, 4>{positions_[at(k[0])], positions_[at(k[1])], positions_[at(k[2])],
                               positions_[at(k[3])]};
  };
  std::size_t i = 0;
  for (; i + 3 < slots.size(); i += 4) {
    const auto four = tet_quality_quad(
        {corners(slots[i]), corners(slots[i + 1]), corners(slots[i + 2]), corners(slots[i + 3])}, weights_);
    for (std::size_t j = 0; j < 4; ++j) quality_[at(slots[i + j])] = four[j];
  }
  for (; i < slots.size(); ++i) quality_[at(slots[i])] = quality_of_slot(slots[i]);
}

void Schedule::refresh(int32_t t) {
  if (at(t) >= quality_.size()) grow_to(quality_, topology_.slot_count(), kInvalidQuality);
  if (at(t) >= tet_tried_.size()) grow_to(tet_tried_, topology_.slot_count(), uint64_t{0});
  if (at(t) >= contraction_tried_.size()) grow_to(contraction_tried_, topology_.slot_count(), uint64_t{0});
  quality_[at(t)] = quality_of_slot(t);
}

uint64_t Schedule::last_change(int32_t t) const {
  uint64_t changed = 0;
  for (const int32_t v : topology_.tet(t)) changed = std::max(changed, vertex_changed_[at(v)]);
  return changed;
}

void Schedule::stamp_star(const std::vector<int32_t>& star, uint64_t tick) {
  for (const int32_t t : star)
    for (const int32_t u : topology_.tet(t)) vertex_changed_[at(u)] = std::max(vertex_changed_[at(u)], tick);
}

std::vector<std::vector<int32_t>> Schedule::colour(const std::vector<int32_t>& vertices,
                                                   std::vector<std::vector<int32_t>>& stars) const {
  stars.assign(vertices.size(), {});
  tbb::parallel_for(std::size_t{0}, vertices.size(), [&](std::size_t i) { topology_.star(vertices[i], stars[i]); });
  // Greedy colouring: the colour of a tet's vertices is recorded per tet slot, so a vertex takes
  // the smallest colour that no tet of its star has seen.
  std::vector<std::vector<int32_t>> batches;
  std::vector<uint64_t> seen(topology_.slot_count(), 0);  // bit c: colour c uses this tet (c < 64)
  std::vector<int32_t> overflow;                          // vertices beyond 64 colours: one batch each
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    uint64_t used = 0;
    for (const int32_t t : stars[i]) used |= seen[at(t)];
    if (used == ~uint64_t{0}) {
      overflow.push_back(static_cast<int32_t>(i));
      continue;
    }
    const int c = __builtin_ctzll(~used);
    if (static_cast<std::size_t>(c) >= batches.size()) batches.resize(static_cast<std::size_t>(c) + 1);
    batches[static_cast<std::size_t>(c)].push_back(static_cast<int32_t>(i));
    for (const int32_t t : stars[i]) seen[at(t)] |= uint64_t{1} << c;
  }
  for (const int32_t i : overflow) batches.push_back({i});
  return batches;
}

std::vector<uint8_t> Schedule::late_placement_vertices(double& worst_error) const {
  worst_error = 0.0;
  std::vector<uint8_t> eligible;
  if (label_volume_.empty()) {
    eligible.assign(pending_.size(), 0);
    for (std::size_t v = 0; v < pending_.size(); ++v) eligible[v] = pending_[v];
    return eligible;
  }
  auto tet_volume = [&](const Tet& k, int32_t moved, const Vec3& to) {
    auto p = [&](int32_t u) -> const Vec3& { return u == moved ? to : positions_[at(u)]; };
    return signed_volume6(p(k[0]), p(k[1]), p(k[2]), p(k[3])) / 6.0;
  };
  std::vector<double> volume(label_volume_.size(), 0.0);
  for (std::size_t t = 0; t < topology_.slot_count(); ++t) {
    if (!topology_.alive(static_cast<int32_t>(t))) continue;
    const auto label = static_cast<std::size_t>(topology_.label(static_cast<int32_t>(t)));
    if (label < volume.size())
      volume[label] += tet_volume(topology_.tet(static_cast<int32_t>(t)), -1, Vec3{});
  }
  // Per label: its relative volume error where that is off by more than the tolerance, else 0.
  std::vector<double> error(volume.size(), 0.0);
  for (std::size_t l = 0; l < volume.size(); ++l) {
    if (!(label_volume_[l] > 0.0)) continue;
    const double e = volume[l] / label_volume_[l] - 1.0;
    if (std::abs(e) > params_.volume_tolerance) error[l] = e;
    worst_error = std::max(worst_error, std::abs(error[l]));
  }
  if (worst_error == 0.0) return eligible;
  // A pending vertex of an off label is placed when the whole way to its target (a tet's volume
  // is linear in one corner: any part of the way goes the same direction) takes some off label
  // towards its volume and none away from it. Where an interface between a thin region short of
  // volume and its neighbour is pushed into the thin one, placement would make it shorter still.
  eligible.assign(pending_.size(), 0);
  std::vector<int32_t> star;
  std::vector<double> change(volume.size(), 0.0);
  bool any = false;
  for (std::size_t v = 0; v < pending_.size(); ++v) {
    if (pending_[v] == 0) continue;
    const auto vertex = static_cast<int32_t>(v);
    topology_.star(vertex, star);
    if (std::none_of(star.begin(), star.end(), [&](int32_t t) {
          const auto l = static_cast<std::size_t>(topology_.label(t));
          return l < error.size() && error[l] != 0.0;
        }))
      continue;
    const Vec3 goal = target_(vertex, positions_[v]).closest;
    std::fill(change.begin(), change.end(), 0.0);
    for (const int32_t t : star) {
      const auto l = static_cast<std::size_t>(topology_.label(t));
      if (l >= change.size()) continue;
      const Tet& k = topology_.tet(t);
      change[l] += tet_volume(k, vertex, goal) - tet_volume(k, -1, Vec3{});
    }
    bool towards = false, away = false;
    for (std::size_t l = 0; l < error.size(); ++l) {
      towards = towards || error[l] * change[l] < 0.0;
      away = away || error[l] * change[l] > 0.0;
    }
    if (towards && !away) {
      eligible[v] = 1;
      any = true;
    }
  }
  if (!any) eligible.clear();
  return eligible;
}

int64_t Schedule::place_pending_vertices(double floor_deg, const std::vector<uint8_t>* eligible) {
  if (!target_) return 0;
  std::vector<int32_t> waiting;
  for (std::size_t v = 0; v < pending_.size(); ++v)
    if (pending_[v] != 0 && (eligible == nullptr || (v < eligible->size() && (*eligible)[v] != 0)))
      waiting.push_back(static_cast<int32_t>(v));
  if (waiting.empty()) return 0;
  std::vector<std::vector<int32_t>> stars;
  const auto batches = colour(waiting, stars);
  const SmoothingWorld world{topology_, positions_, roles_, pending_, target_};
  std::vector<uint8_t> outcome(waiting.size(), 0);
  for (const auto& batch : batches)
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, batch.size(), 8), [&](const tbb::blocked_range<std::size_t>& r) {
      SmoothingScratch scratch;
      for (std::size_t b = r.begin(); b != r.end(); ++b) {
        const auto i = at(batch[b]);
        const int32_t v = waiting[i];
        outcome[i] = static_cast<uint8_t>(
            place_pending(world, v, roles_[at(v)], stars[i], smoothing_, floor_deg, 6, scratch));
      }
    });
  int64_t changes = 0;
  for (std::size_t i = 0; i < waiting.size(); ++i) {
    if (outcome[i] == 0) continue;
    ++changes;
    if (outcome[i] == 2) {
      pending_[at(waiting[i])] = 0;
      ++stats_.pending_placed;
    }
    for (const int32_t t : stars[i]) {
      refresh(t);
      touched_.push_back(t);
    }
    stamp_star(stars[i], clock_);
  }
  ++clock_;
  return changes;
}

int64_t Schedule::smooth_worklist() {
  // The movable vertices of the worklist tets, worst incident quality first.
  std::vector<std::pair<double, int32_t>> ranked;
  for (const int32_t t : worklist_) {
    if (!topology_.alive(t) || quality_[at(t)] >= target_deg_) continue;
    for (const int32_t v : topology_.tet(t))
      if (roles_[at(v)] != VertexRole::fixed) ranked.emplace_back(quality_[at(t)], v);
  }
  std::sort(ranked.begin(), ranked.end());
  std::vector<uint8_t> listed(positions_.size(), 0);
  std::vector<int32_t> vertices;
  for (const auto& [q, v] : ranked)
    if (listed[at(v)] == 0) {
      listed[at(v)] = 1;
      if (vertex_changed_[at(v)] > vertex_tried_[at(v)]) vertices.push_back(v);
    }
  if (vertices.empty()) return 0;
  std::vector<std::vector<int32_t>> stars;
  const auto batches = colour(vertices, stars);
  const SmoothingWorld world{topology_, positions_, roles_, pending_, target_};
  std::vector<int32_t> moves(vertices.size(), 0);
  for (const auto& batch : batches) {
    const uint64_t tick = clock_++;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, batch.size(), 8), [&](const tbb::blocked_range<std::size_t>& r) {
      SmoothingScratch scratch;
      for (std::size_t b = r.begin(); b != r.end(); ++b) {
        const auto i = at(batch[b]);
        const int32_t v = vertices[i];
        const SmoothingVertex sv{v, roles_[at(v)], pending_[at(v)] != 0};
        moves[i] = smooth_vertex(world, sv, stars[i], smoothing_, scratch).moves;
        if (moves[i] > 0) set_qualities(stars[i]);
      }
    });
    // Stamps after the batch: the neighbours of different vertices of a batch may coincide.
    for (const int32_t b : batch) {
      const auto i = at(b);
      vertex_tried_[at(vertices[i])] = tick;
      if (moves[i] == 0) continue;
      stamp_star(stars[i], tick);
      vertex_changed_[at(vertices[i])] = tick + 1;  // it may go on climbing next round
    }
  }
  int64_t changes = 0;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (moves[i] == 0) continue;
    changes += moves[i];
    ++stats_.vertices_smoothed;
    touched_.insert(touched_.end(), stars[i].begin(), stars[i].end());
  }
  stats_.smoothing_moves += changes;
  return changes;
}

FlipPlan Schedule::best_flip(int32_t t, EdgeRemovalScratch& scratch, std::vector<int32_t>* read) const {
  FlipPlan plan, best;
  auto consider = [&](const FlipPlan& p) {
    if (p.quality_after <= p.quality_before + params_.min_improvement_deg) return;
    if (best.kind == FlipKind::none || p.quality_after > best.quality_after) best = p;
  };
  const Tet tet = topology_.tet(t);
  for (const auto& e : kEdgeWings) {
    // The bar of `consider`: plans below it are not worked out.
    const RemovalBar bar{best.kind == FlipKind::none ? kInvalidQuality : best.quality_after, params_.min_improvement_deg};
    const bool planned = plan_edge_removal(topology_, positions_, tet[at(e[0])], tet[at(e[1])], t, params_.max_ring,
                                           params_.boundary_flatness, weights_, scratch, plan, bar);
    if (read != nullptr) read->insert(read->end(), scratch.ring.apexes.begin(), scratch.ring.apexes.end());
    if (planned) consider(plan);
  }
  for (int corner = 0; corner < 4; ++corner)
    if (plan_face_flip(topology_, positions_, t, corner, weights_, plan)) consider(plan);
  if (read != nullptr) {
    read->insert(read->end(), tet.begin(), tet.end());
    for (int corner = 0; corner < 4; ++corner)
      if (const int32_t n = topology_.neighbour(t, corner); n != kNoTet)
        read->insert(read->end(), topology_.tet(n).begin(), topology_.tet(n).end());
  }
  return best;
}

bool Schedule::would_try(double q0, int32_t t) const {
  return topology_.alive(t) && quality_[at(t)] == q0 && last_change(t) > tet_tried_[at(t)];
}

void Schedule::plan_ahead(int32_t t, PlannedFlip& out, EdgeRemovalScratch& scratch) const {
  out.made = true;
  out.tet = topology_.tet(t);
  out.read.clear();
  out.plan = best_flip(t, scratch, &out.read);
  out.removed_tets.clear();
  out.removed_labels.clear();
  for (const int32_t r : out.plan.removed) {
    out.removed_tets.push_back(topology_.tet(r));
    out.removed_labels.push_back(topology_.label(r));
  }
}

bool Schedule::still_holds(const PlannedFlip& planned, int32_t t, uint64_t planned_at) const {
  if (!planned.made || topology_.tet(t) != planned.tet) return false;
  for (const int32_t v : planned.read)
    if (vertex_changed_[at(v)] > planned_at) return false;
  // An undone insertion puts the same tets back, possibly in other slots.
  for (std::size_t k = 0; k < planned.plan.removed.size(); ++k) {
    const int32_t r = planned.plan.removed[k];
    if (!topology_.alive(r) || topology_.tet(r) != planned.removed_tets[k] || topology_.label(r) != planned.removed_labels[k])
      return false;
  }
  return true;
}

void Schedule::apply(const FlipPlan& plan) {
  const std::vector<int32_t> added = apply_flip(topology_, plan);
  ++clock_;
  for (const int32_t n : added) {
    refresh(n);
    touched_.push_back(n);
    tet_tried_[at(n)] = 0;
    contraction_tried_[at(n)] = 0;
    for (const int32_t v : topology_.tet(n)) vertex_changed_[at(v)] = clock_;
  }
  if (plan.kind == FlipKind::edge_removal)
    ++(plan.on_hull ? stats_.hull_edge_removals : stats_.edge_removals)[static_cast<std::size_t>(std::min(plan.ring_size, 15))];
  else
    ++stats_.flips_23;
}

bool Schedule::try_relabel_flip(int32_t t, EdgeRemovalScratch& scratch) {
  const Tet tet = topology_.tet(t);
  for (const int32_t v : tet)
    if (roles_[at(v)] == VertexRole::free) return false;  // pending corners are fine
  const int32_t own = topology_.label(t);
  std::vector<int32_t> labels;
  for (int i = 0; i < 4; ++i)
    if (const int32_t n = topology_.neighbour(t, i); n != kNoTet && topology_.label(n) != own) labels.push_back(topology_.label(n));
  sort_unique(labels);
  // Every corner must already have a tet of the new label around it: no vertex joins a
  // surface its constraint does not follow (a corner may leave one: it stays constrained).
  std::vector<int32_t> star;
  const auto corners_have = [&](int32_t label) {
    for (const int32_t v : tet) {
      topology_.star(v, star);
      if (std::none_of(star.begin(), star.end(), [&](int32_t s) { return s != t && topology_.label(s) == label; }))
        return false;
    }
    return true;
  };
  for (const int32_t label : labels) {
    if (!corners_have(label)) continue;
    topology_.set_label(t, label);
    const FlipPlan plan = best_flip(t, scratch);
    if (plan.kind != FlipKind::none) {
      apply(plan);
      ++stats_.relabelled;
      return true;
    }
    topology_.set_label(t, own);
  }
  return false;
}

int64_t Schedule::flip_worklist() {
  std::vector<std::pair<double, int32_t>> ranked;
  for (const int32_t t : worklist_)
    if (topology_.alive(t) && quality_[at(t)] < target_deg_) ranked.emplace_back(quality_[at(t)], t);
  std::sort(ranked.begin(), ranked.end());
  EdgeRemovalScratch scratch;
  int64_t flips = 0;
  if (tet_tried_.size() < topology_.slot_count()) grow_to(tet_tried_, topology_.slot_count(), uint64_t{0});
  // The tets are tried one by one in quality order, as below; their flips are worked out ahead
  // for a chunk at a time in parallel, and one is redone at its turn only where an earlier flip
  // of the chunk changed what it read (so the result is that of the plain loop, any threads).
  const auto chunk = static_cast<std::size_t>(std::max(params_.flip_chunk, 1));
  std::vector<PlannedFlip> planned(std::min(chunk, ranked.size()));
  for (std::size_t c0 = 0; c0 < ranked.size(); c0 += chunk) {
    const std::size_t c1 = std::min(ranked.size(), c0 + chunk);
    const uint64_t planned_at = clock_;
    const auto plan_range = [&](const tbb::blocked_range<std::size_t>& r) {
      EdgeRemovalScratch local;
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        PlannedFlip& p = planned[i - c0];
        p.made = false;
        if (would_try(ranked[i].first, ranked[i].second)) plan_ahead(ranked[i].second, p, local);
      }
    };
    if (params_.flip_chunk > 0) tbb::parallel_for(tbb::blocked_range<std::size_t>(c0, c1, 16), plan_range);
    for (std::size_t i = c0; i < c1; ++i) {
      const auto& [q0, t] = ranked[i];
      // Not when removed or changed by an earlier flip, or when nothing around it changed since its last try.
      if (!would_try(q0, t)) continue;
      tet_tried_[at(t)] = clock_;
      ++stats_.flip_attempts;
      PlannedFlip& p = planned[i - c0];
      const FlipPlan best = still_holds(p, t, planned_at) ? std::move(p.plan) : best_flip(t, scratch);
      if (best.kind != FlipKind::none) {
        apply(best);
        ++flips;
        continue;
      }
      if (q0 < params_.insertion_below_deg && try_relabel_flip(t, scratch)) {
        ++flips;
        continue;
      }
      if (params_.insertion && !late_rounds_ && q0 < params_.insertion_below_deg && try_insertion(t)) ++flips;
    }
  }
  ++clock_;
  return flips;
}

std::vector<int32_t> Schedule::stars_of(const std::vector<int32_t>& vertices) const {
  std::vector<int32_t> region, star;
  for (const int32_t u : vertices) {
    topology_.star(u, star);
    region.insert(region.end(), star.begin(), star.end());
  }
  sort_unique(region);
  return region;
}

double Schedule::lowest_quality(const std::vector<int32_t>& slots, bool stored) const {
  double lowest = std::numeric_limits<double>::infinity();
  if (stored) {
    for (const int32_t r : slots) lowest = std::min(lowest, quality_[at(r)]);
    return lowest;
  }
  const auto corners = [&](int32_t r) {
    const Tet& k = topology_.tet(r);
    return std::array<Vec3, 4>{positions_[at(k[0])], positions_[at(k[1])], positions_[at(k[2])], positions_[at(k[3])]};
  };
  std::size_t i = 0;
  for (; i + 3 < slots.size(); i += 4) {
    const auto four = tet_quality_quad(
        {corners(slots[i]), corners(slots[i + 1]), corners(slots[i + 2]), corners(slots[i + 3])}, weights_);
    lowest = std::min(std::min(lowest, four[0]), four[1]);
    lowest = std::min(std::min(lowest, four[2]), four[3]);
  }
  for (; i + 1 < slots.size(); i += 2) {
    const auto pair = tet_quality_pair(corners(slots[i]), corners(slots[i + 1]), weights_);
    lowest = std::min(std::min(lowest, pair[0]), pair[1]);
  }
  if (i < slots.size()) lowest = std::min(lowest, quality_of_slot(slots[i]));
  return lowest;
}

std::vector<std::pair<int32_t, Vec3>> Schedule::smooth_edit(int32_t centre, const std::vector<int32_t>& around) {
  const SmoothingWorld world{topology_, positions_, roles_, pending_, target_};
  SmoothingScratch scratch;
  std::vector<int32_t> star;
  std::vector<std::pair<int32_t, Vec3>> moved;
  const auto smooth = [&](int32_t v) {
    if (roles_[at(v)] == VertexRole::fixed) return;
    topology_.star(v, star);
    const Vec3 old = positions_[at(v)];
    if (smooth_vertex(world, {v, roles_[at(v)], pending_[at(v)] != 0}, star, smoothing_, scratch).moves > 0)
      moved.emplace_back(v, old);
  };
  smooth(centre);
  for (const int32_t u : around) smooth(u);
  smooth(centre);
  return moved;
}

void Schedule::keep_edit(const std::vector<int32_t>& region, const std::vector<int32_t>& around) {
  ++clock_;
  for (const int32_t r : region) {
    refresh(r);
    touched_.push_back(r);
  }
  std::vector<int32_t> star;
  for (const int32_t u : around) {
    topology_.star(u, star);
    stamp_star(star, clock_);
  }
}

bool Schedule::try_insertion(int32_t t) {
  // Edges longest first.
  const Tet tet = topology_.tet(t);
  std::array<std::pair<double, int>, 6> edges;
  for (int e = 0; e < 6; ++e) {
    const auto& w = kEdgeWings[static_cast<std::size_t>(e)];
    edges[static_cast<std::size_t>(e)] = {-squared_norm(positions_[at(tet[at(w[0])])] - positions_[at(tet[at(w[1])])]), e};
  }
  std::sort(edges.begin(), edges.end());
  EdgeRing ring;
  SplitPlan plan;
  for (const auto& [length, e] : edges) {
    const auto& w = kEdgeWings[static_cast<std::size_t>(e)];
    const int32_t a = tet[at(w[0])], b = tet[at(w[1])];
    const int32_t m = static_cast<int32_t>(positions_.size());
    // An undone split may have put t's tets back in other slots: find the edge again.
    const int32_t holder = topology_.alive(t) && topology_.tet(t) == tet ? t : topology_.tet_with_edge(a, b);
    if (holder == kNoTet) continue;
    if (!plan_edge_split(topology_, positions_, roles_, pending_, target_, a, b, holder, m, ring, plan)) continue;
    // The vertices whose stars the edit touches and the worst quality around them before it.
    std::vector<int32_t> around{a, b};
    for (const int32_t r : plan.removed)
      for (const int32_t u : topology_.tet(r)) around.push_back(u);
    sort_unique(around);
    const double before = lowest_quality(stars_of(around), true);
    std::vector<Tet> old_tets;
    std::vector<int32_t> old_labels;
    for (const int32_t r : plan.removed) {
      old_tets.push_back(topology_.tet(r));
      old_labels.push_back(topology_.label(r));
    }
    // Apply: the new vertex, its tets, then smooth it and its neighbours.
    topology_.add_vertex();
    append(positions_, plan.point);
    append(roles_, plan.role);
    append(pending_, uint8_t{0});
    append(parent_, plan.parent < 0 ? -1 : origin(plan.parent));
    append(contracted_, uint8_t{0});
    append(vertex_changed_, clock_);
    append(vertex_tried_, uint64_t{0});
    const std::vector<int32_t> slots = topology_.replace(plan.removed, plan.added, plan.labels, plan.new_hull);
    const std::vector<std::pair<int32_t, Vec3>> moved = smooth_edit(m, around);
    around.push_back(m);
    const std::vector<int32_t> region_after = stars_of(around);
    if (lowest_quality(region_after, false) > before + params_.min_improvement_deg) {
      keep_edit(region_after, around);
      for (const int32_t n : slots) tet_tried_[at(n)] = 0;
      ++stats_.edge_splits[plan.role == VertexRole::free ? 0 : 1];
      return true;
    }
    // Undo: positions, tets, the vertex.
    for (auto it = moved.rbegin(); it != moved.rend(); ++it) positions_[at(it->first)] = it->second;
    std::vector<std::array<int32_t, 3>> old_hull;
    if (!plan.new_hull.empty()) {
      for (const int32_t apex : {ring.apexes.front(), ring.apexes.back()}) {
        std::array<int32_t, 3> f{a, b, apex};
        std::sort(f.begin(), f.end());
        old_hull.push_back(f);
      }
    }
    const std::vector<int32_t> restored = topology_.replace(slots, old_tets, old_labels, old_hull);
    for (const int32_t r : restored) {
      refresh(r);
      touched_.push_back(r);
    }
    topology_.remove_last_vertex();
    positions_.pop_back();
    roles_.pop_back();
    pending_.pop_back();
    parent_.pop_back();
    contracted_.pop_back();
    vertex_changed_.pop_back();
    vertex_tried_.pop_back();
  }
  return false;
}

bool Schedule::try_contraction(int32_t t) {
  // Edges shortest first.
  const Tet tet = topology_.tet(t);
  std::array<std::pair<double, int>, 6> edges;
  for (int e = 0; e < 6; ++e) {
    const auto& w = kEdgeWings[static_cast<std::size_t>(e)];
    edges[static_cast<std::size_t>(e)] = {squared_norm(positions_[at(tet[at(w[0])])] - positions_[at(tet[at(w[1])])]), e};
  }
  std::sort(edges.begin(), edges.end());
  ContractionPlan plan;
  for (const auto& [length, e] : edges) {
    const auto& w = kEdgeWings[static_cast<std::size_t>(e)];
    for (const auto& [gone, kept] : {std::pair{tet[at(w[0])], tet[at(w[1])]}, std::pair{tet[at(w[1])], tet[at(w[0])]}}) {
      if (!plan_edge_contraction(topology_, positions_, roles_, pending_, target_, gone, kept, plan)) continue;
      // The vertices whose stars the edit touches and the worst quality around them before it.
      std::vector<int32_t> around;
      for (const int32_t r : plan.removed)
        for (const int32_t u : topology_.tet(r)) around.push_back(u);
      sort_unique(around);
      const double before = lowest_quality(stars_of(around), true);
      // Hopeless before smoothing: a merged tet far below the worst quality around. Measured on
      // saltdome -l 12: below 0.2 of it, 653 of 2443 undone tries and 13 of 557 kept ones.
      double merged = std::numeric_limits<double>::infinity();
      for (const Tet& k : plan.added)
        merged = std::min(merged, tet_quality(positions_[at(k[0])], positions_[at(k[1])], positions_[at(k[2])],
                                              positions_[at(k[3])], weights_));
      if (merged < kHopelessContraction * before) continue;
      std::vector<Tet> old_tets;
      std::vector<int32_t> old_labels;
      std::vector<std::pair<uint64_t, uint64_t>> old_stamps;  // flip and contraction tries
      for (const int32_t r : plan.removed) {
        old_tets.push_back(topology_.tet(r));
        old_labels.push_back(topology_.label(r));
        old_stamps.emplace_back(tet_tried_[at(r)], contraction_tried_[at(r)]);
      }
      const std::vector<int32_t> slots = topology_.replace(plan.removed, plan.added, plan.labels, plan.new_hull, gone);
      around.erase(std::find(around.begin(), around.end(), gone));
      const std::vector<std::pair<int32_t, Vec3>> moved = smooth_edit(kept, around);
      const std::vector<int32_t> region_after = stars_of(around);
      if (lowest_quality(region_after, false) > before + params_.min_improvement_deg) {
        contracted_[at(gone)] = 1;
        pending_[at(gone)] = 0;  // gone, not short of its target
        keep_edit(region_after, around);
        for (const int32_t n : slots) tet_tried_[at(n)] = contraction_tried_[at(n)] = 0;
        ++stats_.edge_contractions;
        return true;
      }
      // Undo: positions, then the tets (which may come back in other slots: their stamps follow).
      for (auto it = moved.rbegin(); it != moved.rend(); ++it) positions_[at(it->first)] = it->second;
      const std::vector<int32_t> restored = topology_.replace(slots, old_tets, old_labels, plan.old_hull);
      for (std::size_t i = 0; i < restored.size(); ++i) {
        refresh(restored[i]);
        touched_.push_back(restored[i]);
        std::tie(tet_tried_[at(restored[i])], contraction_tried_[at(restored[i])]) = old_stamps[i];
      }
    }
  }
  return false;
}

int64_t Schedule::contract_worklist() {
  std::vector<std::pair<double, int32_t>> ranked;
  for (const int32_t t : worklist_)
    if (topology_.alive(t) && quality_[at(t)] < contraction_below_deg_)
      ranked.emplace_back(quality_[at(t)], t);
  std::sort(ranked.begin(), ranked.end());
  int64_t contractions = 0;
  if (contraction_tried_.size() < topology_.slot_count())
    grow_to(contraction_tried_, topology_.slot_count(), uint64_t{0});
  int64_t tries = 0;
  for (const auto& [q0, t] : ranked) {
    if (!topology_.alive(t) || quality_[at(t)] != q0) continue;  // removed or changed by an earlier edit
    if (last_change(t) <= contraction_tried_[at(t)]) continue;  // nothing around it changed since its last try
    // Worst first: where the tries so far have rarely contracted, the better tets left will not
    // do better (a plate one tet thick, polish: 93K tets at 28.0..28.5 degrees, 10K tries and
    // 0.5 ms each per round, 40 then 3, 2, 1 contractions).
    if (tries >= params_.contraction_probe_tries &&
        static_cast<double>(contractions) < params_.contraction_min_success * static_cast<double>(tries))
      break;
    contraction_tried_[at(t)] = clock_;
    ++tries;
    if (try_contraction(t)) ++contractions;
  }
  stats_.contraction_attempts += tries;
  ++clock_;
  return contractions;
}

void Schedule::rebuild_worklist(const std::vector<int32_t>& touched) {
  std::vector<int32_t> next;
  for (const int32_t t : worklist_)
    if (topology_.alive(t) && quality_[at(t)] < target_deg_) next.push_back(t);
  for (const int32_t t : touched)
    if (topology_.alive(t) && quality_[at(t)] < target_deg_) next.push_back(t);
  sort_unique(next);
  worklist_ = std::move(next);
}

void Schedule::smoothing_step(ImproveRound& round) {
  if (!params_.smoothing) return;
  const Stopwatch watch(stats_.smoothing_seconds);
  round.smoothing_moves += smooth_worklist();
  rebuild_worklist(touched_);
}

void Schedule::flip_step(ImproveRound& round) {
  if (!params_.flips) return;
  const Stopwatch watch(stats_.flip_seconds);
  round.flips += flip_worklist();
  rebuild_worklist(touched_);
}

ImproveRound Schedule::open_round() {
  touched_.clear();
  round_start_ = std::chrono::steady_clock::now();
  return ImproveRound{};
}

double Schedule::lowest_worklist_quality() const {
  double lowest = target_deg_;
  for (const int32_t t : worklist_) lowest = std::min(lowest, quality_[at(t)]);
  return lowest;
}

void Schedule::close_round(ImproveRound& round) {
  round.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - round_start_).count();
  round.worklist = static_cast<int64_t>(worklist_.size());
  round.min_quality = lowest_worklist_quality();
  stats_.history.push_back(round);
}

int Schedule::improvement_rounds(double floor_deg, double progress_from, double progress_span) {
  int rounds = 0;
  double best_min = -std::numeric_limits<double>::infinity();
  int64_t best_worklist = std::numeric_limits<int64_t>::max();
  int stalled = 0;
  for (; rounds < params_.max_rounds; ++rounds) {
    ImproveRound round = open_round();
    {
      const Stopwatch watch(stats_.placement_seconds);
      round.placed = place_pending_vertices(floor_deg);
    }
    rebuild_worklist(touched_);
    if (rounds < params_.flips_first_rounds) {
      flip_step(round);
      smoothing_step(round);
    } else {
      smoothing_step(round);
      flip_step(round);
    }
    close_round(round);
    if (params_.progress)
      params_.progress(progress_from + progress_span * (rounds + 1) / std::max(1, params_.max_rounds));
    if (round.placed + round.smoothing_moves + round.flips == 0) break;
    // Stop when neither the worst quality nor the worklist has improved for a while.
    const bool better = round.min_quality > best_min + params_.stall_quality_deg || round.worklist < best_worklist;
    best_min = std::max(best_min, round.min_quality);
    best_worklist = std::min(best_worklist, round.worklist);
    stalled = better ? 0 : stalled + 1;
    if (stalled >= params_.stall_rounds) {
      ++rounds;
      break;
    }
  }
  return rounds;
}

int Schedule::late_placement_rounds() {
  // The vertices still short of their target in a region whose volume is off go as far as
  // the last floor allows, in a few rounds of their own (placement, smoothing, flips), until
  // every region's volume is within the tolerance (checked before each round).
  const int late_rounds =
      params_.last_pending_floor_deg < params_.pending_floor_deg ? params_.last_rounds : 0;
  int rounds = 0;
  double last_error = std::numeric_limits<double>::infinity();
  for (int last = 0; last < late_rounds; ++last) {
    double worst_error = 0.0;
    const std::vector<uint8_t> eligible = late_placement_vertices(worst_error);
    // Stop where the last round brought the worst off label no closer to its volume (0: no
    // label volumes, every pending vertex placed).
    if (eligible.empty() || (worst_error > 0.0 && !(worst_error < last_error))) break;
    last_error = worst_error;
    late_rounds_ = true;  // no vertex insertion: too dear for the tets placement makes
    ImproveRound round = open_round();
    {
      const Stopwatch watch(stats_.placement_seconds);
      round.placed = place_pending_vertices(params_.last_pending_floor_deg, &eligible);
    }
    if (round.placed == 0) break;
    rebuild_worklist(touched_);
    smoothing_step(round);
    flip_step(round);
    close_round(round);
    ++rounds;
  }
  late_rounds_ = false;
  return rounds;
}

int Schedule::last_resort_rounds() {
  // Last resort for the tets still below contraction_below_deg: contraction, then a round of
  // smoothing and flips (vertex insertion again) around what it changed and over the worklist.
  // The rounds stop after two in a row that neither contract an edge nor raise the worst quality.
  if (!params_.contraction || !params_.flips) return 0;
  int rounds = 0;
  double best_last = lowest_worklist_quality();
  int idle = 0;  // rounds in a row that neither contracted nor raised the worst quality
  for (int c = 0; c < params_.contraction_rounds; ++c) {
    ImproveRound round = open_round();
    {
      const Stopwatch watch(stats_.contraction_seconds);
      round.flips = contract_worklist();
    }
    const int64_t contracted = round.flips;
    rebuild_worklist(touched_);
    smoothing_step(round);
    flip_step(round);  // params_.flips holds here
    close_round(round);
    ++rounds;
    idle = contracted == 0 && !(round.min_quality > best_last + params_.stall_quality_deg) ? idle + 1 : 0;
    if (idle >= 2) break;
    best_last = std::max(best_last, round.min_quality);
  }
  return rounds;
}

int Schedule::run() {
  const bool polish = params_.polish_target_deg > target_deg_;
  int rounds = improvement_rounds(params_.pending_floor_deg, 0.0, polish ? 0.6 : 0.9);
  rounds += late_placement_rounds();
  rounds += last_resort_rounds();
  if (!polish) return rounds;
  // The polish: the same rounds and last resort again for every tet below the higher target.
  // Placement may no longer lower a star (its floor is the star's own quality), and every
  // other edit keeps the worst quality around it or raises it: the worst tet stays as good.
  // What was tried and has not changed since is not tried again. Trying everything again (the
  // stamps cleared) was no better over 24 one-region cases: 18 within 0.1 degree, 5 lower (homer
  // -e 1% 27.77 -> 26.71, cow 27.07 -> 26.60, fandisk -l 14 28.27 -> 27.76, cheburashka -e 0.5%
  // 28.28 -> 28.07, tangent spheres 28.45 -> 28.31), ogre higher (25.12 -> 26.13).
  target_deg_ = params_.polish_target_deg;
  contraction_below_deg_ = std::max(contraction_below_deg_, target_deg_);
  stats_.polish_target_deg = target_deg_;
  worklist_below_target();
  rounds += improvement_rounds(std::numeric_limits<double>::infinity(), 0.6, 0.3);
  rounds += last_resort_rounds();
  return rounds;
}

}  // namespace tetpress::improve_detail
