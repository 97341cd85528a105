// Growth of the improvement stage's per-slot and per-vertex arrays by an eighth at a time:
// push_back and resize double a full vector, and the stage adds only a few percent of tets.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace tetpress::improve_detail {

// Room for n values: none moves when there is; else an eighth more than now (or n).
template <class T>
void make_room(std::vector<T>& values, std::size_t n) {
  if (n > values.capacity()) values.reserve(std::max(n, values.capacity() + values.capacity() / 8 + 64));
}

template <class T>
void append(std::vector<T>& values, const T& value) {
  make_room(values, values.size() + 1);
  values.push_back(value);
}

template <class T>
void grow_to(std::vector<T>& values, std::size_t n, const T& fill) {
  make_room(values, n);
  values.resize(n, fill);
}

}  // namespace tetpress::improve_detail
