// TetTopology: face adjacency from sorted face keys, breadth-first stars, edge rings by
// turning across the faces of the edge, and cavity replacement with re-linked neighbours.
#include "improve/tet_topology.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include "improve/grow.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/face_pairs.hpp"

namespace tetpress::improve_detail {

Face face_of(const Tet& t, int i) {
  Face f{};
  int m = 0;
  for (int k = 0; k < 4; ++k)
    if (k != i) f[static_cast<std::size_t>(m++)] = t[static_cast<std::size_t>(k)];
  std::sort(f.begin(), f.end());
  return f;
}

namespace {

int corner_of(const Tet& t, int32_t v) {
  for (int k = 0; k < 4; ++k)
    if (t[static_cast<std::size_t>(k)] == v) return k;
  return -1;
}

}  // namespace

TetTopology::TetTopology(const TetMesh& mesh) {
  const std::size_t nt = mesh.tets.size();
  const std::size_t nv = mesh.vertices.size();
  tets_ = mesh.tets;
  label_ = mesh.tet_region.empty() ? std::vector<int32_t>(nt, 1) : mesh.tet_region;
  if (label_.size() != nt)
    throw InvalidInput(fmt::format("improve: {} region labels for {} tets", label_.size(), nt));
  for (const auto& [name, values] : mesh.int_cell_data) {
    if (values.size() != nt)
      throw InvalidInput(fmt::format("improve: cell data \"{}\" has {} values for {} tets", name, values.size(), nt));
    cell_data_names_.push_back(name);
    cell_data_.push_back(values);
  }
  if (nt > static_cast<std::size_t>(INT32_MAX / 4)) throw InvalidInput("improve: too many tets");
  for (std::size_t t = 0; t < nt; ++t)
    for (const int32_t v : tets_[t])
      if (v < 0 || static_cast<std::size_t>(v) >= nv)
        throw InvalidInput(fmt::format("improve: tet {} has vertex index {} out of range ({} vertices)", t, v, nv));
  alive_.assign(nt, 1);
  neighbour_.assign(nt, {kNoTet, kNoTet, kNoTet, kNoTet});
  vertex_tet_.assign(nv, kNoTet);
  for (std::size_t t = nt; t-- > 0;)
    for (const int32_t v : tets_[t]) vertex_tet_[static_cast<std::size_t>(v)] = static_cast<int32_t>(t);

  const FacePairs pairs = face_pairs(tets_, nv);
  if (pairs.overfull_slot >= 0)
    throw InvalidInput(fmt::format("improve: a face of tet {} is shared by more than two tets (non-conforming mesh)",
                                   pairs.overfull_slot / 4));
  tbb::parallel_for(std::size_t{0}, nt, [&](std::size_t t) {
    for (std::size_t i = 0; i < 4; ++i) {
      const int32_t other = pairs.partner[4 * t + i];
      if (other >= 0) neighbour_[t][i] = other / 4;
    }
  });
}

namespace {

// The tets a star has reached: an open-addressing set of 256 slots on the stack (a star
// rarely holds over 100 tets), and a linear search of the list once it holds half as many.
class SeenTets {
 public:
  explicit SeenTets(const std::vector<int32_t>& list) : list_(list) { slots_.fill(kNoTet); }
  // Adds t; false when it was there already.
  bool insert(int32_t t) {
    if (list_.size() >= kSlots / 2) return std::find(list_.begin(), list_.end(), t) == list_.end();
    std::size_t slot = (static_cast<uint32_t>(t) * 2654435761u) >> 24;
    while (slots_[slot] != kNoTet) {
      if (slots_[slot] == t) return false;
      slot = (slot + 1) % kSlots;
    }
    slots_[slot] = t;
    return true;
  }

 private:
  static constexpr std::size_t kSlots = 256;
  const std::vector<int32_t>& list_;
  std::array<int32_t, kSlots> slots_;
};

}  // namespace

void TetTopology::star(int32_t v, std::vector<int32_t>& out) const {
  out.clear();
  const int32_t start = tet_of(v);
  if (start == kNoTet) return;
  SeenTets seen(out);
  seen.insert(start);
  out.push_back(start);
  for (std::size_t head = 0; head < out.size(); ++head) {
    const int32_t t = out[head];
    const Tet& tv = tet(t);
    for (int i = 0; i < 4; ++i) {
      if (tv[static_cast<std::size_t>(i)] == v) continue;  // the face opposite v does not contain it
      const int32_t n = neighbour(t, i);
      if (n == kNoTet || !seen.insert(n)) continue;
      out.push_back(n);
    }
  }
}

int32_t TetTopology::tet_with_edge(int32_t a, int32_t b) const {
  std::vector<int32_t> around;
  star(a, around);
  for (const int32_t t : around)
    if (corner_of(tet(t), b) >= 0) return t;
  return kNoTet;
}

void TetTopology::ring(int32_t a, int32_t b, int32_t t, EdgeRing& out) const {
  out.kind = RingKind::closed;
  out.tets.clear();
  out.apexes.clear();
  // The other two corners c, d of t ordered so that (a, b, c, d) is an even permutation of t.
  const Tet& first = tet(t);
  const int ia = corner_of(first, a), ib = corner_of(first, b);
  int others[2], m = 0;
  for (int k = 0; k < 4; ++k)
    if (k != ia && k != ib) others[m++] = k;
  const std::array<int, 4> perm{ia, ib, others[0], others[1]};
  int inversions = 0;
  for (int x = 0; x < 4; ++x)
    for (int y = x + 1; y < 4; ++y) inversions += perm[static_cast<std::size_t>(x)] > perm[static_cast<std::size_t>(y)] ? 1 : 0;
  int32_t c = first[static_cast<std::size_t>(others[0])], d = first[static_cast<std::size_t>(others[1])];
  if (inversions % 2 != 0) std::swap(c, d);
  const int32_t label0 = label(t);
  const auto third = [&](int32_t s, int32_t u) {  // the corner of s that is not a, b or u
    for (const int32_t w : tet(s))
      if (w != a && w != b && w != u) return w;
    return kNoTet;
  };
  // Forward: from (a, b, c, d) across face (a, b, d) (opposite c) to (a, b, d, e), and so on.
  const int32_t start_c = c, start_d = d;
  out.apexes.push_back(c);
  int32_t current = t;
  bool open = false;
  for (;;) {
    out.tets.push_back(current);
    out.apexes.push_back(d);
    const int32_t next = neighbour(current, corner_of(tet(current), c));
    if (next == kNoTet) {
      open = true;
      break;
    }
    if (label(next) != label0) out.kind = RingKind::interface;
    if (next == t) break;
    if (out.tets.size() > 64) throw std::logic_error("improve: edge ring does not close");
    const int32_t e = third(next, d);
    c = d;
    d = e;
    current = next;
  }
  if (!open) {
    out.apexes.pop_back();  // the last apex is the first again
    return;
  }
  // Backward from t across face (a, b, c) (opposite d) to the other hull face.
  std::vector<int32_t> back_tets, back_apexes;
  current = t;
  c = start_c;
  d = start_d;
  for (;;) {
    const int32_t previous = neighbour(current, corner_of(tet(current), d));
    if (previous == kNoTet) break;
    if (label(previous) != label0) out.kind = RingKind::interface;
    if (back_tets.size() + out.tets.size() > 64) throw std::logic_error("improve: edge ring does not close");
    const int32_t p = third(previous, c);
    back_tets.push_back(previous);
    back_apexes.push_back(p);
    d = c;
    c = p;
    current = previous;
  }
  out.tets.insert(out.tets.begin(), back_tets.rbegin(), back_tets.rend());
  out.apexes.insert(out.apexes.begin(), back_apexes.rbegin(), back_apexes.rend());
  if (out.kind == RingKind::closed) out.kind = RingKind::open;
}

int32_t TetTopology::add_vertex() {
  append(vertex_tet_, kNoTet);
  return static_cast<int32_t>(vertex_tet_.size() - 1);
}

void TetTopology::remove_last_vertex() {
  if (vertex_tet_.empty() || (vertex_tet_.back() != kNoTet && alive(vertex_tet_.back()) &&
                              corner_of(tet(vertex_tet_.back()), static_cast<int32_t>(vertex_tet_.size() - 1)) >= 0))
    throw std::logic_error("improve: removing a vertex that still has tets");
  vertex_tet_.pop_back();
}

std::vector<int32_t> TetTopology::replace(std::span<const int32_t> removed, std::span<const Tet> added, int32_t label,
                                          std::span<const std::array<int32_t, 3>> new_hull) {
  const std::vector<int32_t> labels(added.size(), label);
  return replace(removed, added, labels, new_hull);
}

std::vector<int32_t> TetTopology::replace(std::span<const int32_t> removed, std::span<const Tet> added,
                                          std::span<const int32_t> labels, std::span<const std::array<int32_t, 3>> new_hull,
                                          int32_t dropped) {
  if (labels.size() != added.size()) throw std::logic_error("improve: one label per new tet");
  // The faces of the cavity's boundary and the tets beyond them.
  struct Outside {
    Face face;
    int32_t beyond;  // tet across it (kNoTet on the hull)
    bool matched = false;
  };
  std::vector<Outside> boundary;
  std::vector<int32_t> data_max(cell_data_.size(), INT32_MIN);
  std::vector<int32_t> old_vertices;
  for (const int32_t r : removed) {
    if (!alive(r)) throw std::logic_error("improve: replacing a removed tet");
    old_vertices.insert(old_vertices.end(), tet(r).begin(), tet(r).end());
    for (int i = 0; i < 4; ++i) {
      const int32_t n = neighbour(r, i);
      if (n != kNoTet && std::find(removed.begin(), removed.end(), n) != removed.end()) continue;
      boundary.push_back({face_of(tet(r), i), n});
    }
    for (std::size_t d = 0; d < cell_data_.size(); ++d)
      data_max[d] = std::max(data_max[d], cell_data_[d][static_cast<std::size_t>(r)]);
  }
  for (const int32_t r : removed) {
    alive_[static_cast<std::size_t>(r)] = 0;
    free_.push_back(r);
  }
  std::vector<int32_t> slots;
  slots.reserve(added.size());
  for (const Tet& t : added) {
    int32_t s;
    if (!free_.empty()) {
      s = free_.back();
      free_.pop_back();
    } else {
      s = static_cast<int32_t>(tets_.size());
      append(tets_, Tet{});
      append(neighbour_, std::array<int32_t, 4>{});
      append(label_, 0);
      append(alive_, uint8_t{0});
      for (auto& data : cell_data_) append(data, 0);
    }
    const auto u = static_cast<std::size_t>(s);
    tets_[u] = t;
    neighbour_[u] = {kNoTet, kNoTet, kNoTet, kNoTet};
    label_[u] = labels[slots.size()];
    alive_[u] = 1;
    for (std::size_t d = 0; d < cell_data_.size(); ++d) cell_data_[d][u] = data_max[d];
    slots.push_back(s);
  }
  // Link every face of the new tets: to the outside across the cavity boundary, else to the
  // one other new tet with that face.
  for (std::size_t x = 0; x < slots.size(); ++x) {
    for (int i = 0; i < 4; ++i) {
      const Face f = face_of(added[x], i);
      auto out = std::find_if(boundary.begin(), boundary.end(), [&](const Outside& o) { return o.face == f; });
      if (out != boundary.end()) {
        if (out->matched) throw std::logic_error("improve: a cavity face is covered twice");
        out->matched = true;
        neighbour_[static_cast<std::size_t>(slots[x])][static_cast<std::size_t>(i)] = out->beyond;
        if (out->beyond != kNoTet) {
          const Tet& b = tet(out->beyond);
          for (int j = 0; j < 4; ++j)
            if (face_of(b, j) == f) neighbour_[static_cast<std::size_t>(out->beyond)][static_cast<std::size_t>(j)] = slots[x];
        }
        continue;
      }
      int32_t partner = kNoTet;
      for (std::size_t y = 0; y < slots.size() && partner == kNoTet; ++y) {
        if (y == x) continue;
        for (int j = 0; j < 4; ++j)
          if (face_of(added[y], j) == f) {
            if (partner != kNoTet) throw std::logic_error("improve: a new face is shared by three tets");
            partner = slots[y];
          }
      }
      if (partner == kNoTet && std::find(new_hull.begin(), new_hull.end(), f) == new_hull.end())
        throw std::logic_error("improve: the new tets do not fill the cavity");
      neighbour_[static_cast<std::size_t>(slots[x])][static_cast<std::size_t>(i)] = partner;
    }
  }
  for (const Outside& o : boundary)
    if (!o.matched && (o.beyond != kNoTet || new_hull.empty()))
      throw std::logic_error("improve: the new tets leave a cavity face uncovered");
  for (std::size_t x = 0; x < slots.size(); ++x)
    for (const int32_t v : added[x]) vertex_tet_[static_cast<std::size_t>(v)] = slots[x];
  // Every vertex of the cavity keeps a tet (a vertex with none would be lost), except a vertex
  // that the new tets leave out on purpose: the last one (the caller removes it with
  // remove_last_vertex) or `dropped`.
  for (const int32_t v : old_vertices)
    if (const int32_t t = vertex_tet_[static_cast<std::size_t>(v)]; t == kNoTet || !alive(t) || corner_of(tet(t), v) < 0) {
      if (static_cast<std::size_t>(v) + 1 != vertex_tet_.size() && v != dropped)
        throw std::logic_error("improve: a flip removed every tet of a vertex");
      vertex_tet_[static_cast<std::size_t>(v)] = kNoTet;
    }
  return slots;
}

void TetTopology::check() const {
  for (std::size_t t = 0; t < tets_.size(); ++t) {
    if (alive_[t] == 0) continue;
    for (int i = 0; i < 4; ++i) {
      const int32_t n = neighbour_[t][static_cast<std::size_t>(i)];
      if (n == kNoTet) continue;
      if (!alive(n)) throw std::logic_error(fmt::format("improve: tet {} has a removed neighbour {}", t, n));
      const Face f = face_of(tets_[t], i);
      bool back = false;
      for (int j = 0; j < 4; ++j)
        if (face_of(tet(n), j) == f && neighbour(n, j) == static_cast<int32_t>(t)) back = true;
      if (!back) throw std::logic_error(fmt::format("improve: tets {} and {} disagree on their face", t, n));
    }
  }
  for (std::size_t v = 0; v < vertex_tet_.size(); ++v) {
    const int32_t t = vertex_tet_[v];
    if (t != kNoTet && (!alive(t) || corner_of(tet(t), static_cast<int32_t>(v)) < 0))
      throw std::logic_error(fmt::format("improve: vertex {} points at tet {} without it", v, t));
  }
}

void TetTopology::write_to(TetMesh& mesh) const {
  mesh.tets.clear();
  mesh.tet_region.clear();
  mesh.tets.reserve(live_count());
  mesh.tet_region.reserve(live_count());
  std::vector<std::pair<std::string, std::vector<int32_t>>> data(cell_data_.size());
  for (std::size_t d = 0; d < data.size(); ++d) {
    data[d].first = cell_data_names_[d];
    data[d].second.reserve(live_count());
  }
  for (std::size_t t = 0; t < tets_.size(); ++t) {
    if (alive_[t] == 0) continue;
    mesh.tets.push_back(tets_[t]);
    mesh.tet_region.push_back(label_[t]);
    for (std::size_t d = 0; d < data.size(); ++d) data[d].second.push_back(cell_data_[d][t]);
  }
  mesh.int_cell_data = std::move(data);
}

}  // namespace tetpress::improve_detail
