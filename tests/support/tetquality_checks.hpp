// Test support: the checks every tetpress output must pass in ../shared/tools/tetquality's
// JSON: no inverted or zero-volume tet, and a conforming mesh (faces, tets, vertices, hull).
#pragma once

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace tetpress::testing {

inline void expect_valid_and_conforming(const nlohmann::json& q) {
  EXPECT_EQ(q["n_inverted"], 0);
  EXPECT_EQ(q["n_zero_volume"], 0);
  EXPECT_EQ(q["n_folded_faces"], 0);
  EXPECT_EQ(q["n_faces_shared_by_more_than_two_tets"], 0);
  EXPECT_EQ(q["n_duplicate_tets"], 0);
  EXPECT_EQ(q["n_unreferenced_vertices"], 0);
  EXPECT_EQ(q["n_exterior_boundary_edges_not_shared_by_two_faces"], 0);
}

}  // namespace tetpress::testing
