// A tet mesh that flips can change: tets with face adjacency (index based, a free list for
// removed slots), labels and cell data, edge rings, vertex stars and cavity replacement.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "tetpress/tet_mesh.hpp"

namespace tetpress::improve_detail {

constexpr int32_t kNoTet = -1;

using Face = std::array<int32_t, 3>;
// The face of t opposite its corner i, as a sorted vertex triple.
Face face_of(const Tet& t, int i);

// How the tets around an edge close up.
enum class RingKind : uint8_t {
  closed,     // a closed ring of tets of one label: the edge may be removed
  open,       // the edge lies on the hull, its tets of one label
  interface,  // two labels meet at a face of the edge
};

// The tets around edge (a, b) and their apexes: tet[i] = (a, b, apex[i], apex[i+1]) up to an
// even permutation, so orient(a, b, apex[i], apex[i+1]) > 0 (the ring turns counter-clockwise
// seen from b); apex indices wrap around for a closed ring (as many apexes as tets); an open
// ring has one apex more than tets, from one hull face (a, b, apex[0]) to the other.
struct EdgeRing {
  RingKind kind = RingKind::open;
  std::vector<int32_t> tets;
  std::vector<int32_t> apexes;
};

class TetTopology {
 public:
  // Takes the tets (positively oriented), one label per tet and the int_cell_data arrays of
  // `mesh`; vertex_count = mesh.vertices.size(). Throws InvalidInput when a face is shared by
  // more than two tets or an index is out of range.
  explicit TetTopology(const TetMesh& mesh);

  std::size_t slot_count() const { return tets_.size(); }  // live and free slots
  std::size_t live_count() const { return tets_.size() - free_.size(); }
  bool alive(int32_t t) const { return alive_[static_cast<std::size_t>(t)] != 0; }
  const Tet& tet(int32_t t) const { return tets_[static_cast<std::size_t>(t)]; }
  int32_t label(int32_t t) const { return label_[static_cast<std::size_t>(t)]; }
  // The tet across the face opposite corner i (kNoTet on the hull).
  int32_t neighbour(int32_t t, int i) const { return neighbour_[static_cast<std::size_t>(t)][static_cast<std::size_t>(i)]; }
  // Some live tet incident to v (kNoTet for a vertex of no tet).
  int32_t tet_of(int32_t v) const { return vertex_tet_[static_cast<std::size_t>(v)]; }
  std::size_t vertex_count() const { return vertex_tet_.size(); }

  // The live tets incident to v, in breadth-first order from tet_of(v) across faces through v
  // (deterministic). Thread-safe (const).
  void star(int32_t v, std::vector<int32_t>& out) const;
  // A live tet with both a and b, found in the star of a (kNoTet when the edge does not exist).
  int32_t tet_with_edge(int32_t a, int32_t b) const;
  // The ring of edge (a, b) starting from tet t (which must contain both).
  void ring(int32_t a, int32_t b, int32_t t, EdgeRing& out) const;
  // Whether the face of t opposite corner i separates two tets of one label (not hull, not
  // interface).
  bool interior_face(int32_t t, int i) const {
    const int32_t n = neighbour(t, i);
    return n != kNoTet && label(n) == label(t);
  }

  // Replaces the live tets `removed` by `added` (positive tets that fill the same cavity: the
  // faces on the cavity's boundary are exactly the unmatched faces of `added`, except that
  // hull faces of the cavity may give way to the faces of `new_hull`, sorted vertex triples,
  // as a hull flip does). The new tets take `label` and, per cell data array, the largest
  // value of the removed tets. Returns the new tets' slots (removed slots are reused first, in
  // a fixed order). Throws std::logic_error when `added` does not tile the cavity.
  std::vector<int32_t> replace(std::span<const int32_t> removed, std::span<const Tet> added, int32_t label,
                               std::span<const std::array<int32_t, 3>> new_hull = {});
  // The same with one label per added tet. A vertex of the cavity that no added tet uses
  // throws, except the last vertex (taken back by remove_last_vertex) and `dropped` (an edge
  // contraction's vanishing end: it is left with no tet).
  std::vector<int32_t> replace(std::span<const int32_t> removed, std::span<const Tet> added,
                               std::span<const int32_t> labels, std::span<const std::array<int32_t, 3>> new_hull,
                               int32_t dropped = -1);

  // Gives tet t another label (the faces around it may become or stop being interfaces).
  void set_label(int32_t t, int32_t label) { label_[static_cast<std::size_t>(t)] = label; }

  // A new vertex (no tet yet; give it tets with replace) and its index; the last one added
  // and no longer used may be taken back.
  int32_t add_vertex();
  void remove_last_vertex();

  // Throws std::logic_error unless every live tet's neighbours are live, share the face and
  // point back, and every vertex's tet_of holds it (for tests; O(tets)).
  void check() const;

  // The live tets, in slot order, as `mesh`'s tets, tet_region and int_cell_data.
  void write_to(TetMesh& mesh) const;

 private:
  std::vector<Tet> tets_;
  std::vector<std::array<int32_t, 4>> neighbour_;
  std::vector<int32_t> label_;
  std::vector<std::vector<int32_t>> cell_data_;
  std::vector<std::string> cell_data_names_;
  std::vector<uint8_t> alive_;
  std::vector<int32_t> free_;  // free slots (used from the back)
  std::vector<int32_t> vertex_tet_;
};

}  // namespace tetpress::improve_detail
