// Diamond flips of the grid: the four-tet BMT diamonds (levels = 1 mod 3) flipped to the
// body-centred cubic tets where that raises their worst quality.
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <utility>
#include <vector>

#include "improve/tet_quality.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/improve.hpp"

namespace tetpress {
namespace {

using improve_detail::kInvalidQuality;
using improve_detail::QualityWeights;
using improve_detail::tet_quality;

constexpr uint64_t kNoSpine = std::numeric_limits<uint64_t>::max();

std::size_t at(int32_t v) { return static_cast<std::size_t>(v); }

// The key of the unique longest edge of a tet (kNoSpine on a tie).
uint64_t spine_of(const std::vector<Vec3>& x, const Tet& t) {
  const int e = longest_edge(x, t);
  if (e < 0) return kNoSpine;
  const auto& ends = kTetEdges[at(e)];
  return edge_key(t[at(ends[0])], t[at(ends[1])]);
}

double volume6(const std::vector<Vec3>& x, const Tet& t) {
  return signed_volume6(x[at(t[0])], x[at(t[1])], x[at(t[2])], x[at(t[3])]);
}

Tet oriented(const std::vector<Vec3>& x, Tet t) {
  if (volume6(x, t) < 0.0) std::swap(t[0], t[1]);
  return t;
}

// The ring of apexes around edge (a, b) of four tets, in cyclic order; false unless closed.
bool closed_ring(const std::array<Tet, 4>& tets, int32_t a, int32_t b, std::array<int32_t, 4>& ring) {
  std::array<std::array<int32_t, 2>, 4> wings{};
  for (std::size_t i = 0; i < 4; ++i) {
    int n = 0;
    for (const int32_t v : tets[i])
      if (v != a && v != b) {
        if (n == 2) return false;
        wings[i][static_cast<std::size_t>(n++)] = v;
      }
    if (n != 2) return false;
  }
  std::array<bool, 4> used{true, false, false, false};
  ring[0] = wings[0][0];
  ring[1] = wings[0][1];
  for (std::size_t k = 2; k < 4; ++k) {
    bool found = false;
    for (std::size_t i = 1; i < 4 && !found; ++i) {
      if (used[i]) continue;
      for (int s = 0; s < 2; ++s)
        if (wings[i][static_cast<std::size_t>(s)] == ring[k - 1]) {
          ring[k] = wings[i][static_cast<std::size_t>(1 - s)];
          used[i] = found = true;
          break;
        }
    }
    if (!found) return false;
  }
  // The last tet closes the ring from ring[3] back to ring[0].
  std::size_t last = 0;
  while (used[last]) ++last;
  const auto& w = wings[last];
  if (!((w[0] == ring[3] && w[1] == ring[0]) || (w[1] == ring[3] && w[0] == ring[0]))) return false;
  return ring[0] != ring[2] && ring[1] != ring[3];
}

}  // namespace

DiamondFlipStats flip_diamonds(TetMesh& mesh, int level, const ImproveParams& params,
                               const std::function<bool(int32_t, int32_t)>& new_edge_allowed) {
  const std::size_t nt = mesh.tets.size();
  if (mesh.tet_region.size() != nt) throw InvalidInput("flip_diamonds: tet_region must have one entry per tet");
  for (const auto& [name, values] : mesh.int_cell_data)
    if (values.size() != nt) throw InvalidInput("flip_diamonds: cell data \"" + name + "\" must have one entry per tet");
  const auto nv = static_cast<int64_t>(mesh.vertices.size());
  for (const Tet& t : mesh.tets)
    for (const int32_t v : t)
      if (v < 0 || v >= nv) throw InvalidInput("flip_diamonds: tet vertex index out of range");
  const std::vector<int32_t>* levels = nullptr;
  for (const auto& [name, values] : mesh.int_cell_data)
    if (name == "level") levels = &values;
  if (level >= 0 && levels == nullptr) throw InvalidInput("flip_diamonds: a level is given but the mesh has no \"level\" cell data");
  const std::vector<Vec3>& x = mesh.vertices;
  const QualityWeights weights{params.max_angle_weight, params.radius_ratio_weight};

  // (spine, tet) for every tet with a unique longest edge, sorted: a diamond is a run.
  std::vector<std::pair<uint64_t, int32_t>> spines(nt);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      const bool wanted = level < 0 || (*levels)[t] == level;
      spines[t] = {wanted ? spine_of(x, mesh.tets[t]) : kNoSpine, static_cast<int32_t>(t)};
    }
  });
  tbb::parallel_sort(spines.begin(), spines.end());
  std::vector<std::size_t> runs;  // starts of the runs of exactly four
  for (std::size_t i = 0; i < nt && spines[i].first != kNoSpine;) {
    std::size_t j = i + 1;
    while (j < nt && spines[j].first == spines[i].first) ++j;
    if (j - i == 4) runs.push_back(i);
    i = j;
  }

  std::atomic<int64_t> diamonds{0}, flipped{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, runs.size(), 256), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      const std::size_t s = runs[k];
      const int32_t a = edge_lo(spines[s].first), b = edge_hi(spines[s].first);
      std::array<int32_t, 4> slot{};
      std::array<Tet, 4> old{};
      for (std::size_t i = 0; i < 4; ++i) {
        slot[i] = spines[s + i].second;
        old[i] = mesh.tets[at(slot[i])];
      }
      bool same = true;
      for (std::size_t i = 1; i < 4; ++i) {
        same = same && mesh.tet_region[at(slot[i])] == mesh.tet_region[at(slot[0])];
        for (const auto& [name, values] : mesh.int_cell_data) same = same && values[at(slot[i])] == values[at(slot[0])];
      }
      std::array<int32_t, 4> ring{};
      if (!same || !closed_ring(old, a, b, ring)) continue;
      diamonds.fetch_add(1, std::memory_order_relaxed);
      double before = std::numeric_limits<double>::infinity();
      double old_volume = 0.0;
      for (const Tet& t : old) {
        before = std::min(before, tet_quality(x[at(t[0])], x[at(t[1])], x[at(t[2])], x[at(t[3])], weights));
        old_volume += std::abs(volume6(x, t));
      }
      // The two 4-4 flips: the ring's diagonal (ring[d], ring[d + 2]) replaces edge (a, b).
      double best = before + params.min_improvement_deg;
      std::array<Tet, 4> chosen{};
      bool found = false;
      for (std::size_t d = 0; d < 2; ++d) {
        const int32_t p = ring[d], q = ring[d + 2], u = ring[d + 1], w = ring[(d + 3) % 4];
        const std::array<Tet, 4> made{oriented(x, {a, p, q, u}), oriented(x, {b, p, q, u}), oriented(x, {a, p, q, w}),
                                      oriented(x, {b, p, q, w})};
        double after = std::numeric_limits<double>::infinity();
        for (const Tet& t : made) after = std::min(after, tet_quality(x[at(t[0])], x[at(t[1])], x[at(t[2])], x[at(t[3])], weights));
        if (after == kInvalidQuality || !(after > best)) continue;
        // The new tets fill the diamond only where the diagonal passes through it (a ring that
        // is not convex there would give overlapping tets of a larger total volume).
        double new_volume = 0.0;
        for (const Tet& t : made) new_volume += volume6(x, t);
        if (std::abs(new_volume - old_volume) > 1e-9 * old_volume) continue;
        if (new_edge_allowed && !new_edge_allowed(p, q)) continue;
        best = after;
        chosen = made;
        found = true;
      }
      if (!found) continue;
      std::sort(slot.begin(), slot.end());
      for (std::size_t i = 0; i < 4; ++i) mesh.tets[at(slot[i])] = chosen[i];
      flipped.fetch_add(1, std::memory_order_relaxed);
    }
  });
  return {diamonds.load(), flipped.load()};
}

}  // namespace tetpress
