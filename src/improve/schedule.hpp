// The worklist schedule of the improvement stage: rounds of placement, coloured parallel
// smoothing and sequential flips over the tets below the quality target.
#pragma once

#include <chrono>
#include <cstdint>
#include <span>
#include <vector>

#include "improve/contraction.hpp"
#include "improve/flips.hpp"
#include "improve/insertion.hpp"
#include "improve/smoothing.hpp"
#include "improve/tet_topology.hpp"
#include "tetpress/improve.hpp"

namespace tetpress::improve_detail {

class Schedule {
 public:
  // The mesh's positions are modified in place; its tets are read once (write_to gives them back).
  Schedule(TetMesh& mesh, const ImproveConstraints& constraints, const ImproveParams& params, ImproveStats& stats);

  // Runs the rounds (improvement_rounds, late_placement_rounds, last_resort_rounds; then, with
  // a polish target above the target, improvement_rounds and last_resort_rounds again at it);
  // returns the rounds run.
  int run();
  // The tets (and labels, cell data) after the flips, and the pending flags left.
  void write_to(TetMesh& mesh) const { topology_.write_to(mesh); }
  const std::vector<uint8_t>& pending() const { return pending_; }
  const std::vector<VertexRole>& roles() const { return roles_; }
  // Per vertex added by insertion (index input vertex count + i): the vertex whose target it
  // follows (-1 for a free vertex).
  const std::vector<int32_t>& parents() const { return parent_; }
  // Per vertex: 1 when contracted into a neighbour (it is in no tet).
  const std::vector<uint8_t>& contracted() const { return contracted_; }

 private:
  // The stages of run(), each returning the rounds it ran: rounds of placement (at floor_deg),
  // smoothing and flips until one improves nothing, a stall or max_rounds (reporting progress
  // from progress_from over progress_span); the late placement rounds of last_pending_floor_deg;
  // the last resort's contraction rounds.
  int improvement_rounds(double floor_deg, double progress_from, double progress_span);
  int late_placement_rounds();
  int last_resort_rounds();
  // Each returns how many changes it made.
  // Places the pending vertices (those with eligible[v] != 0 when eligible is given).
  int64_t place_pending_vertices(double floor_deg, const std::vector<uint8_t>* eligible = nullptr);
  // The pending vertices of the labels whose volume is off by more than the tolerance whose
  // placement takes those labels towards their volumes (every pending vertex without label
  // volumes); empty when there is none. worst_error: the largest such relative error (0: none off).
  std::vector<uint8_t> late_placement_vertices(double& worst_error) const;
  int64_t smooth_worklist();
  // The steps of a round, each counted into `round` (smoothing and flips when enabled, the
  // worklist rebuilt after each), and its close: the worklist's size and lowest quality recorded.
  void smoothing_step(ImproveRound& round);
  void flip_step(ImproveRound& round);
  ImproveRound open_round();  // touched_ cleared, the round's clock started
  void close_round(ImproveRound& round);
  double lowest_worklist_quality() const;  // the worst quality of the worklist (the target when empty)
  int64_t flip_worklist();
  // Splits an edge of t where that, with the new vertex and its neighbours smoothed, raises the
  // worst quality around it; undone otherwise. Returns whether it kept one.
  bool try_insertion(int32_t t);
  // Merges an end of one of t's edges (shortest first, either end) into the other where that,
  // with the kept end and its neighbours smoothed, raises the worst quality around it; undone
  // otherwise. Returns whether it kept one.
  bool try_contraction(int32_t t);
  int64_t contract_worklist();  // try_contraction for the worklist tets below contraction_below_deg
  // The pieces of a tried local edit (insertion, contraction): the tets around some vertices
  // (sorted slots), their lowest quality (stored, or computed from the positions now), the
  // smoothing of the edit's centre and its neighbours (centre, each of `around`, centre again;
  // returns the moved vertices with their old positions, to undo), and the bookkeeping of a
  // kept edit (qualities refreshed, the tets touched, the stars of `around` stamped).
  std::vector<int32_t> stars_of(const std::vector<int32_t>& vertices) const;
  double lowest_quality(const std::vector<int32_t>& slots, bool stored) const;
  std::vector<std::pair<int32_t, Vec3>> smooth_edit(int32_t centre, const std::vector<int32_t>& around);
  void keep_edit(const std::vector<int32_t>& region, const std::vector<int32_t>& around);
  // A tet whose four vertices all lie on junction curves or points sits where three or more
  // regions meet: it may take the label of a face neighbour when that lets a flip improve it
  // (its faces keep their vertices on the curves). Returns whether it did.
  bool try_relabel_flip(int32_t t, EdgeRemovalScratch& scratch);
  // The best improving flip of t's edges and faces, or kind none. With `read`, the vertices of
  // every tet it looked at are appended there (t's, the apexes of its edge rings, those of its
  // face neighbours): while none of them changes, neither does the answer.
  FlipPlan best_flip(int32_t t, EdgeRemovalScratch& scratch, std::vector<int32_t>* read = nullptr) const;
  // A flip worked out ahead, in parallel, for a worklist tet, and whether the mesh still gives
  // it: best_flip would answer the same as long as t holds the same tet, no vertex it read has
  // changed since `planned_at`, and the slots the plan removes still hold the same tets.
  struct PlannedFlip {
    bool made = false;
    Tet tet{};
    FlipPlan plan;
    std::vector<int32_t> read;
    std::vector<Tet> removed_tets;
    std::vector<int32_t> removed_labels;
  };
  void plan_ahead(int32_t t, PlannedFlip& out, EdgeRemovalScratch& scratch) const;
  bool still_holds(const PlannedFlip& planned, int32_t t, uint64_t planned_at) const;
  bool would_try(double q0, int32_t t) const;  // flip_worklist's test: t is tried now
  void apply(const FlipPlan& plan);
  int32_t origin(int32_t v) const {  // the vertex whose target v follows
    return static_cast<std::size_t>(v) < input_vertices_ ? v : parent_[static_cast<std::size_t>(v) - input_vertices_];
  }

  double quality_of_slot(int32_t t) const;
  // quality_[t] = quality_of_slot(t) for each of `slots`, four at a time (tet_quality_quad).
  void set_qualities(std::span<const int32_t> slots);
  void refresh(int32_t t);  // q_ of slot t (growing q_ for new slots)
  // Stars of `vertices` (one vector each) and a greedy colouring in the given order: vertices
  // of one colour share no tet.
  std::vector<std::vector<int32_t>> colour(const std::vector<int32_t>& vertices,
                                           std::vector<std::vector<int32_t>>& stars) const;
  void rebuild_worklist(const std::vector<int32_t>& touched);
  void worklist_below_target();  // every live slot below target_deg_, ascending

  TetTopology topology_;
  std::vector<Vec3>& positions_;
  std::vector<VertexRole> roles_;
  std::vector<uint8_t> pending_;
  const ConstraintFn& user_target_;
  ConstraintFn target_;  // user_target_ seen through origin()
  std::size_t input_vertices_ = 0;
  std::vector<int32_t> parent_;
  std::vector<uint8_t> contracted_;
  const ImproveParams& params_;
  // The worklist's target and the last resort's threshold: those of params_, then the polish's.
  double target_deg_ = 0.0;
  double contraction_below_deg_ = 0.0;
  bool late_rounds_ = false;  // in the rounds of last_pending_floor_deg
  std::vector<double> label_volume_;
  ImproveStats& stats_;
  SmoothingParams smoothing_;
  QualityWeights weights_;
  std::vector<double> quality_;    // per slot (dead slots: stale)
  std::vector<int32_t> worklist_;  // slots with q < target, ascending
  std::vector<int32_t> touched_;   // slots changed this round
  std::chrono::steady_clock::time_point round_start_;  // open_round
  // Work is skipped where nothing changed since the last try. A tick counts every smoothing
  // batch and every flip; a vertex is stamped with the tick of any change of its position, of
  // a neighbour's position or of its incident tets.
  uint64_t clock_ = 1;
  std::vector<uint64_t> vertex_changed_;
  std::vector<uint64_t> vertex_tried_;  // tick of its last smoothing
  std::vector<uint64_t> tet_tried_;     // per slot: tick of its last flip attempt (0: never)
  std::vector<uint64_t> contraction_tried_;  // per slot: tick of its last contraction attempt
  void stamp_star(const std::vector<int32_t>& star, uint64_t tick);
  uint64_t last_change(int32_t t) const;  // the latest stamp of t's vertices
};

}  // namespace tetpress::improve_detail
