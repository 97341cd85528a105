// Settling of the enveloped set: a shallow vertex that alone anchors a tet which the compression
// would flatten (its marked vertices moved to their landing points) is kept out of E.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>

#include "dmesh/dmesh_internal.hpp"

namespace tetpress::dmesh_detail {

double landed_height_ratio(const WorkMesh& mesh, const Tet& tet, const std::vector<uint8_t>& marked) {
  std::array<Vec3, 4> rest, landed;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto v = static_cast<std::size_t>(tet[i]);
    rest[i] = mesh.positions[v];
    landed[i] = marked[v] != 0 ? mesh.landing[v] : rest[i];
  }
  const double rest_volume6 = signed_volume6(rest[0], rest[1], rest[2], rest[3]);
  const double landed_volume6 = signed_volume6(landed[0], landed[1], landed[2], landed[3]);
  const double sign = rest_volume6 < 0.0 ? -1.0 : 1.0;  // input tets are positive; be safe
  double ratio = std::numeric_limits<double>::infinity();
  for (const auto& face : kTetFaces) {
    const auto corner = [&](const std::array<Vec3, 4>& x, int k) -> const Vec3& { return x[static_cast<std::size_t>(face[static_cast<std::size_t>(k)])]; };
    // Twice the face areas; a height is 6 V / (2 A).
    const double rest_area = norm(cross(corner(rest, 1) - corner(rest, 0), corner(rest, 2) - corner(rest, 0)));
    const double landed_area = norm(cross(corner(landed, 1) - corner(landed, 0), corner(landed, 2) - corner(landed, 0)));
    if (!(landed_area > 0.0)) return 0.0;  // a face collapses onto a segment
    ratio = std::min(ratio, (sign * landed_volume6 / landed_area) / (std::abs(rest_volume6) / rest_area));
  }
  return ratio;
}

int32_t flattening_anchor(const WorkMesh& mesh, const Evaluation& ev, std::size_t t, double flatten_limit,
                          double anchor_depth) {
  if (ev.kept[t] == 0) return -1;
  const Tet& tet = mesh.tets[t];
  int32_t anchor = -1;
  int enveloped = 0;
  for (const int32_t v : tet) {
    if (ev.enveloped[static_cast<std::size_t>(v)] != 0) {
      anchor = v;
      ++enveloped;
    }
  }
  if (enveloped != 1) return -1;
  const auto a = static_cast<std::size_t>(anchor);
  if (mesh.forced[a] != 0) return -1;
  const double longest2 = longest_edge_squared(mesh.positions, tet);
  if (mesh.phi[a] * mesh.phi[a] > anchor_depth * anchor_depth * longest2) return -1;  // deep: keep it
  return landed_height_ratio(mesh, tet, ev.marked) < flatten_limit ? anchor : -1;
}

std::vector<int32_t> flattening_anchors(const WorkMesh& mesh, const Evaluation& ev, double flatten_limit,
                                        double anchor_depth) {
  const std::size_t nt = mesh.tets.size();
  std::vector<int32_t> anchors = collect_sorted<int32_t>(nt, [&](std::size_t t, std::vector<int32_t>& out) {
    const int32_t anchor = flattening_anchor(mesh, ev, t, flatten_limit, anchor_depth);
    if (anchor >= 0) out.push_back(anchor);
  });
  anchors.erase(std::unique(anchors.begin(), anchors.end()), anchors.end());
  // Only an anchor with a deeper enveloped neighbour that stays in E leaves: the deepest vertex
  // of every part of E stays, so no part of the model loses its d-mesh (a thin part would).
  std::vector<uint8_t> candidate(mesh.positions.size(), 0), backed(mesh.positions.size(), 0);
  for (const int32_t a : anchors) candidate[static_cast<std::size_t>(a)] = 1;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      const Tet& tet = mesh.tets[t];
      for (const int32_t a : tet) {
        const auto u = static_cast<std::size_t>(a);
        if (candidate[u] == 0) continue;
        for (const int32_t b : tet) {
          const auto w = static_cast<std::size_t>(b);
          if (ev.enveloped[w] != 0 && candidate[w] == 0 && mesh.phi[w] < mesh.phi[u]) {
            std::atomic_ref<uint8_t>(backed[u]).store(1, std::memory_order_relaxed);
          }
        }
      }
    }
  });
  std::erase_if(anchors, [&](int32_t a) { return backed[static_cast<std::size_t>(a)] == 0; });
  return anchors;
}

VertexStars::VertexStars(const std::vector<Tet>& all, std::size_t vertex_count) : start(vertex_count + 1, 0) {
  // A counting sort in tet order: each row comes out increasing. (Measured: on 2.7M tets a
  // parallel fill with atomic cursors and a sort of each row takes longer than this.)
  for (const Tet& tet : all)
    for (const int32_t v : tet) ++start[static_cast<std::size_t>(v) + 1];
  for (std::size_t v = 0; v < vertex_count; ++v) start[v + 1] += start[v];
  tets.resize(start[vertex_count]);
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (std::size_t t = 0; t < all.size(); ++t)
    for (const int32_t v : all[t]) tets[fill[static_cast<std::size_t>(v)]++] = static_cast<int32_t>(t);
}

namespace {

// The settling rounds with the state kept between them: barring a few vertices changes E, the
// d-mesh and the marks only around them, so each round after the first re-tests only the tets
// whose inputs changed. The anchors of every round equal flattening_anchors() of that round's
// envelope() (the test suite checks it against that loop).
class Settling {
 public:
  Settling(WorkMesh& mesh, double ratio, const DMeshParams& params, std::optional<VertexStars>& stars)
      : mesh_(mesh), params_(params), stars_(stars), ev_(envelope(mesh, ratio)), tet_anchor_(mesh.tets.size(), -1),
        anchor_count_(mesh.positions.size(), 0) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh_.tets.size(), 4096), [&](const auto& r) {
      for (std::size_t t = r.begin(); t != r.end(); ++t) tet_anchor_[t] = anchor_of(t);
    });
    for (const int32_t a : tet_anchor_) {
      if (a >= 0 && anchor_count_[static_cast<std::size_t>(a)]++ == 0) candidates_.push_back(a);
    }
    std::sort(candidates_.begin(), candidates_.end());
  }

  int64_t run() {
    if (candidates_.empty()) return 0;
    if (!stars_) stars_.emplace(mesh_.tets, mesh_.positions.size());
    tet_stamp_.assign(mesh_.tets.size(), 0);
    vertex_stamp_.assign(mesh_.positions.size(), 0);
    int64_t barred = 0;
    for (int round = 0; round < params_.settle_rounds; ++round) {
      const std::vector<int32_t> anchors = backed_candidates();
      if (anchors.empty()) break;
      for (const int32_t v : anchors) {
        mesh_.barred[static_cast<std::size_t>(v)] = 1;
        ev_.enveloped[static_cast<std::size_t>(v)] = 0;  // an anchor is never forced
      }
      barred += static_cast<int64_t>(anchors.size());
      if (round + 1 < params_.settle_rounds) update_after_barring(anchors);
    }
    return barred;
  }

 private:
  int32_t anchor_of(std::size_t t) const {
    return flattening_anchor(mesh_, ev_, t, params_.flatten_limit, params_.anchor_depth);
  }

  // flattening_anchors()' backing rule over the current candidates (sorted, so is the result).
  std::vector<int32_t> backed_candidates() const {
    std::vector<int32_t> backed;
    for (const int32_t u : candidates_) {
      bool found = false;
      stars_->each(u, [&](std::size_t t) {
        for (const int32_t w : mesh_.tets[t]) {
          const auto wu = static_cast<std::size_t>(w);
          found = found || (ev_.enveloped[wu] != 0 && anchor_count_[wu] == 0 &&
                            mesh_.phi[wu] < mesh_.phi[static_cast<std::size_t>(u)]);
        }
      });
      if (found) backed.push_back(u);
    }
    return backed;
  }

  // The tets around `vertices`, each once, in the order met.
  std::vector<std::size_t> stars_around(const std::vector<int32_t>& vertices) {
    ++stamp_;
    std::vector<std::size_t> out;
    for (const int32_t v : vertices) {
      stars_->each(v, [&](std::size_t t) {
        if (tet_stamp_[t] == stamp_) return;
        tet_stamp_[t] = stamp_;
        out.push_back(t);
      });
    }
    return out;
  }

  // E lost `anchors`: kept tets, marks and the per-tet anchors where they can have changed.
  void update_after_barring(const std::vector<int32_t>& anchors) {
    const auto enveloped_corner = [&](std::size_t t) {
      for (const int32_t v : mesh_.tets[t])
        if (ev_.enveloped[static_cast<std::size_t>(v)] != 0) return true;
      return false;
    };
    const std::vector<std::size_t> around = stars_around(anchors);
    for (const std::size_t t : around) ev_.kept[t] = enveloped_corner(t) ? 1 : 0;
    // Only a corner of those tets can have changed its mark: an anchor may become marked, a
    // corner whose kept tets were all among them loses its mark.
    ++stamp_;
    for (const std::size_t t : around) {
      for (const int32_t v : mesh_.tets[t]) {
        const auto u = static_cast<std::size_t>(v);
        if (vertex_stamp_[u] == stamp_) continue;
        vertex_stamp_[u] = stamp_;
        bool in_dmesh = false;
        stars_->each(v, [&](std::size_t s) { in_dmesh = in_dmesh || ev_.kept[s] != 0; });
        ev_.marked[u] = in_dmesh && ev_.enveloped[u] == 0 ? 1 : 0;
      }
    }
    // A tet's anchor depends on its kept flag and its corners' E and marks. Outside `around`
    // no kept flag or E changed, and a tet there with a corner that lost its mark is not kept
    // (that corner is in no kept tet any more), before and after: so only `around` is retested.
    const std::vector<std::size_t>& retest = around;
    std::vector<int32_t> fresh(retest.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, retest.size(), 1024), [&](const auto& r) {
      for (std::size_t k = r.begin(); k != r.end(); ++k) fresh[k] = anchor_of(retest[k]);
    });
    for (std::size_t k = 0; k < retest.size(); ++k) {
      int32_t& old = tet_anchor_[retest[k]];
      if (old == fresh[k]) continue;
      if (old >= 0) --anchor_count_[static_cast<std::size_t>(old)];
      if (fresh[k] >= 0 && anchor_count_[static_cast<std::size_t>(fresh[k])]++ == 0) candidates_.push_back(fresh[k]);
      old = fresh[k];
    }
    std::erase_if(candidates_, [&](int32_t v) { return anchor_count_[static_cast<std::size_t>(v)] == 0; });
    std::sort(candidates_.begin(), candidates_.end());
    candidates_.erase(std::unique(candidates_.begin(), candidates_.end()), candidates_.end());
  }

  WorkMesh& mesh_;
  const DMeshParams& params_;
  std::optional<VertexStars>& stars_;  // built when a first round bars anything
  Evaluation ev_;
  std::vector<int32_t> tet_anchor_;    // per tet: the vertex it would bar, before backing (-1: none)
  std::vector<int32_t> anchor_count_;  // per vertex: how many tets name it
  std::vector<int32_t> candidates_;    // sorted: the vertices some tet names
  std::vector<uint32_t> tet_stamp_, vertex_stamp_;
  uint32_t stamp_ = 0;
};

}  // namespace

int64_t settle(WorkMesh& mesh, double ratio, const DMeshParams& params, std::optional<VertexStars>& stars) {
  if (!(params.flatten_limit > 0.0) || params.settle_rounds <= 0) return 0;
  return Settling(mesh, ratio, params, stars).run();
}

}  // namespace tetpress::dmesh_detail
