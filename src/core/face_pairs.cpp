// face_pairs: a counting sort of the tet face slots by their smallest vertex, then each small
// bucket sorted by the other two vertices and the slot and scanned for equal faces; in parallel.
#include "tetpress/face_pairs.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <utility>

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

// The three corners of face k of t (the one opposite corner k), increasing.
std::array<int32_t, 3> sorted_face(const Tet& t, int k) {
  int32_t a = t[static_cast<std::size_t>((k + 1) & 3)];
  int32_t b = t[static_cast<std::size_t>((k + 2) & 3)];
  int32_t c = t[static_cast<std::size_t>((k + 3) & 3)];
  if (a > b) std::swap(a, b);
  if (b > c) std::swap(b, c);
  if (a > b) std::swap(a, b);
  return {a, b, c};
}

// The smallest corner of each of t's four faces: the tet's smallest, but for the face opposite
// it, whose smallest is the tet's second smallest.
std::array<int32_t, 4> smallest_of_faces(const Tet& t) {
  int first = 0;
  for (int k = 1; k < 4; ++k)
    if (t[static_cast<std::size_t>(k)] < t[static_cast<std::size_t>(first)]) first = k;
  int32_t second = INT32_MAX;
  for (int k = 0; k < 4; ++k)
    if (k != first) second = std::min(second, t[static_cast<std::size_t>(k)]);
  const int32_t smallest = t[static_cast<std::size_t>(first)];
  std::array<int32_t, 4> out{smallest, smallest, smallest, smallest};
  out[static_cast<std::size_t>(first)] = second;
  return out;
}

}  // namespace

FacePairs face_pairs(const std::vector<Tet>& tets, std::size_t vertex_count) {
  const std::size_t slots = 4 * tets.size();
  // Bucket sizes and places by atomic counters: the order within a bucket depends on the
  // threads, the sort below makes it a total order.
  std::vector<uint32_t> start(vertex_count + 1, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tets.size(), 4096), [&](const auto& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t)
      for (const int32_t smallest : smallest_of_faces(tets[t]))
        std::atomic_ref<uint32_t>(start[static_cast<std::size_t>(smallest) + 1])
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
        const std::array<int32_t, 4> smallest = smallest_of_faces(tets[t]);
        for (int k = 0; k < 4; ++k) {
          const uint32_t place =
              std::atomic_ref<uint32_t>(fill[static_cast<std::size_t>(smallest[static_cast<std::size_t>(k)])])
                  .fetch_add(1, std::memory_order_relaxed);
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
