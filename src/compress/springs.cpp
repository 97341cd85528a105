// Public wrappers of the spring kernels (edge spring, altitude springs, tet heights),
// exposed so the tests can check them against hand values and finite differences.
#include "compress/springs.hpp"

#include "tetpress/compress.hpp"

namespace tetpress {

Vec3 edge_spring_force(const Vec3& xi, const Vec3& xj, const Vec3& vi, const Vec3& vj, double x0, double ks,
                       double kd) {
  return compress_detail::edge_force(xi, xj, vi, vj, x0, ks, kd);
}

std::array<Vec3, 4> tet_altitude_forces(const std::array<Vec3, 4>& p, const std::array<double, 4>& h0,
                                        double ks, bool reaction_to_face) {
  const auto g = compress_detail::tet_geometry(p[0], p[1], p[2], p[3]);
  return compress_detail::altitude_forces(g, h0, ks, reaction_to_face);
}

std::array<double, 4> tet_heights(const std::array<Vec3, 4>& p) {
  const auto g = compress_detail::tet_geometry(p[0], p[1], p[2], p[3]);
  std::array<double, 4> h{};
  for (int k = 0; k < 4; ++k) {
    const double len = norm(g.n[k]);
    h[static_cast<std::size_t>(k)] = len > 0.0 ? g.vol6 / len : 0.0;
  }
  return h;
}

}  // namespace tetpress
