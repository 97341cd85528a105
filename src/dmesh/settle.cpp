// Settling of the enveloped set: a shallow vertex that alone anchors a tet which the compression
// would flatten (its marked vertices moved to their landing points) is kept out of E.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>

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

std::vector<int32_t> flattening_anchors(const WorkMesh& mesh, const Evaluation& ev, double flatten_limit,
                                        double anchor_depth) {
  const std::size_t nt = mesh.tets.size();
  std::vector<int32_t> anchors = collect_sorted<int32_t>(nt, [&](std::size_t t, std::vector<int32_t>& out) {
    if (ev.kept[t] == 0) return;
    const Tet& tet = mesh.tets[t];
    int32_t anchor = -1;
    int enveloped = 0;
    for (const int32_t v : tet) {
      if (ev.enveloped[static_cast<std::size_t>(v)] != 0) {
        anchor = v;
        ++enveloped;
      }
    }
    if (enveloped != 1) return;
    const auto a = static_cast<std::size_t>(anchor);
    if (mesh.forced[a] != 0) return;
    double longest2 = 0.0;
    for (const auto& e : kTetEdges) {
      longest2 = std::max(longest2, squared_norm(mesh.positions[static_cast<std::size_t>(tet[static_cast<std::size_t>(e[0])])] -
                                                 mesh.positions[static_cast<std::size_t>(tet[static_cast<std::size_t>(e[1])])]));
    }
    if (mesh.phi[a] * mesh.phi[a] > anchor_depth * anchor_depth * longest2) return;  // deep: keep it
    if (landed_height_ratio(mesh, tet, ev.marked) < flatten_limit) out.push_back(anchor);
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

int64_t settle(WorkMesh& mesh, double ratio, const DMeshParams& params) {
  if (!(params.flatten_limit > 0.0)) return 0;
  int64_t barred = 0;
  for (int round = 0; round < params.settle_rounds; ++round) {
    const Evaluation ev = envelope(mesh, ratio);
    const std::vector<int32_t> anchors = flattening_anchors(mesh, ev, params.flatten_limit, params.anchor_depth);
    if (anchors.empty()) break;
    for (const int32_t v : anchors) mesh.barred[static_cast<std::size_t>(v)] = 1;
    barred += static_cast<int64_t>(anchors.size());
  }
  return barred;
}

}  // namespace tetpress::dmesh_detail
