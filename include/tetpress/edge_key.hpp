// An edge of a mesh (two vertex indices >= 0) as one 64-bit number, and back: the key of the
// stages' sorted edge lists and maps.
#pragma once

#include <cstdint>
#include <utility>

namespace tetpress {

// The smaller vertex index in the high half: keys sort as (smaller, larger) pairs.
inline uint64_t edge_key(int32_t a, int32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b);
}
// The smaller and the larger vertex of an edge_key.
inline int32_t edge_lo(uint64_t key) { return static_cast<int32_t>(key >> 32); }
inline int32_t edge_hi(uint64_t key) { return static_cast<int32_t>(key & 0xffffffffu); }

}  // namespace tetpress
