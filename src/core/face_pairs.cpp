// face_pairs: a counting sort of the tet face slots by their smallest vertex, then each small
// bucket sorted by the other two vertices and the slot and scanned for equal faces; in parallel.
#include "tetpress/face_pairs.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>

namespace tetpress {
namespace {

// A face seen from its smallest vertex: the two others (increasing) and the face's slot.
struct BucketEntry {
  int32_t middle;
  int32_t largest;
  int32_t slot;
  friend bool operator<(const BucketEntry& a, const BucketEntry& b) {
    return a.middle != b.middle ? a.middle < b.middle : a.largest != b.largest ? a.largest < b.largest : a.slot < b.slot;
  }
};

std::array<int32_t, 3> sorted_face(const Tet& t, int k) {
  std::array<int32_t, 3> f{};
  int m = 0;
  for (int j = 0; j < 4; ++j)
    if (j != k) f[static_cast<std::size_t>(m++)] = t[static_cast<std::size_t>(j)];
  std::sort(f.begin(), f.end());
  return f;
}

}  // namespace

FacePairs face_pairs(const std::vector<Tet>& tets, std::size_t vertex_count) {
  const std::size_t slots = 4 * tets.size();
  // Bucket sizes and places by atomic counters: the order within a bucket depends on the
  // threads, the sort below makes it a total order.
  std::vector<uint32_t> start(vertex_count + 1, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tets.size(), 4096), [&](const auto& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t)
      for (int k = 0; k < 4; ++k)
        std::atomic_ref<uint32_t>(start[static_cast<std::size_t>(sorted_face(tets[t], k)[0]) + 1])
            .fetch_add(1, std::memory_order_relaxed);
  });
  for (std::size_t v = 0; v < vertex_count; ++v) start[v + 1] += start[v];
  // Each bucket holds its faces' slots only (4 bytes a face instead of 12: this array is the
  // function's peak); the faces are read back from the tets when the bucket is sorted.
  std::vector<int32_t> bucketed(slots);
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tets.size(), 4096), [&](const auto& r) {
      for (std::size_t t = r.begin(); t != r.end(); ++t) {
        for (int k = 0; k < 4; ++k) {
          const int32_t smallest = sorted_face(tets[t], k)[0];
          const uint32_t place =
              std::atomic_ref<uint32_t>(fill[static_cast<std::size_t>(smallest)]).fetch_add(1, std::memory_order_relaxed);
          bucketed[place] = static_cast<int32_t>(4 * t) + k;
        }
      }
    });
  }
  FacePairs out;
  out.partner.assign(slots, -1);
  std::vector<int32_t> overfull(vertex_count, -1);  // per bucket: a slot of its first overfull face
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, vertex_count, 1024), [&](const auto& r) {
    std::vector<BucketEntry> entries;
    for (std::size_t v = r.begin(); v != r.end(); ++v) {
      entries.clear();
      for (uint32_t i = start[v]; i < start[v + 1]; ++i) {
        const int32_t slot = bucketed[i];
        const std::array<int32_t, 3> f = sorted_face(tets[static_cast<std::size_t>(slot / 4)], slot % 4);
        entries.push_back({f[1], f[2], slot});
      }
      const auto begin = entries.begin(), end = entries.end();
      std::sort(begin, end);
      for (auto it = begin; it != end;) {
        auto next = it + 1;
        while (next != end && next->middle == it->middle && next->largest == it->largest) ++next;
        if (next - it == 2) {
          out.partner[static_cast<std::size_t>(it->slot)] = (it + 1)->slot;
          out.partner[static_cast<std::size_t>((it + 1)->slot)] = it->slot;
        } else if (next - it > 2 && overfull[v] < 0) {
          overfull[v] = it->slot;
        }
        it = next;
      }
    }
  });
  const auto first = std::find_if(overfull.begin(), overfull.end(), [](int32_t slot) { return slot >= 0; });
  if (first != overfull.end()) out.overfull_slot = *first;
  return out;
}

std::vector<uint8_t> unshared_face_vertices(const std::vector<Tet>& tets, std::size_t vertex_count,
                                            const FacePairs& pairs) {
  std::vector<uint8_t> flags(vertex_count, 0);
  for (std::size_t slot = 0; slot < pairs.partner.size(); ++slot) {
    if (pairs.partner[slot] >= 0) continue;
    const Tet& tet = tets[slot / 4];
    for (std::size_t j = 0; j < 4; ++j)
      if (j != slot % 4) flags[static_cast<std::size_t>(tet[j])] = 1;
  }
  return flags;
}

}  // namespace tetpress
