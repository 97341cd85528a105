// The vectorized kernels of the compression step loop (altitude springs, height floor, edge
// springs): two tets or edges at a time in SSE2 registers, or four in AVX2 ones where the
// processor has them; bitwise equal to the scalar kernels of springs.hpp either way.
#include "compress/altitude_kernel.hpp"

#include "compress/edge_kernel.hpp"

#include <type_traits>

#include "compress/kernel_body.hpp"
#include "core/lanes.hpp"

namespace tetpress::compress_detail {
namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double) && std::is_standard_layout_v<Vec3>);
static_assert(sizeof(Tet) == 4 * sizeof(int32_t));
static_assert(sizeof(std::array<double, 4>) == 4 * sizeof(double));

struct TwoLaneOps {
  static Lanes sqrt(Lanes a) { return lane_sqrt(a); }
};

const double* flat(const std::vector<Vec3>& x) {
  return reinterpret_cast<const double*>(x.data());
}
const double* flat(const std::vector<std::array<double, 4>>& h0) {
  return reinterpret_cast<const double*>(h0.data());
}
const int32_t* flat(const std::vector<Tet>& tets) {
  return reinterpret_cast<const int32_t*>(tets.data());
}
const int32_t* flat(const std::vector<std::array<int32_t, 2>>& edges) {
  return reinterpret_cast<const int32_t*>(edges.data());
}
double* flat(std::vector<Vec3>& x) {
  return reinterpret_cast<double*>(x.data());
}

}  // namespace

bool wide_kernels_available() {
#if defined(TETPRESS_AVX2_KERNELS)
  return cpu_has_avx2();
#else
  return false;
#endif
}

double altitude_range(std::size_t t0, std::size_t t1, const std::vector<Tet>& tets,
                      const std::vector<Vec3>& x, const std::vector<std::array<double, 4>>& h0, double ks,
                      std::size_t first, Vec3* corner_f, double* tet_minh, KernelWidth width) {
  double* f = reinterpret_cast<double*>(corner_f);
#if defined(TETPRESS_AVX2_KERNELS)
  if (width != KernelWidth::two && wide_kernels_available())
    return altitude_range_avx2(t0, t1, flat(tets), flat(x), flat(h0), ks, first, f, tet_minh);
#endif
  (void)width;
  return altitude_range_body<Lanes, kLanes, TwoLaneOps>(t0, t1, flat(tets), flat(x), flat(h0), ks, first, f,
                                                        tet_minh);
}

void below_floor_range(std::size_t t0, std::size_t t1, const std::vector<Tet>& tets,
                       const std::vector<Vec3>& x, const std::vector<std::array<double, 4>>& h0,
                       double fraction, std::vector<uint8_t>& bad, KernelWidth width) {
#if defined(TETPRESS_AVX2_KERNELS)
  if (width != KernelWidth::two && wide_kernels_available()) {
    below_floor_avx2(t0, t1, flat(tets), flat(x), flat(h0), fraction, bad.data());
    return;
  }
#endif
  (void)width;
  below_floor_body<Lanes, kLanes>(t0, t1, flat(tets), flat(x), flat(h0), fraction, bad.data());
}

Vec3 edge_force_sum(const int32_t* items, std::size_t count, const std::vector<std::array<int32_t, 2>>& edges,
                    const std::vector<Vec3>& x, const std::vector<Vec3>& v, const std::vector<double>& rest,
                    double ks, double kd, KernelWidth width) {
  Vec3 force;
  const int64_t start[2] = {0, static_cast<int64_t>(count)};
  const uint8_t moving = 0;
#if defined(TETPRESS_AVX2_KERNELS)
  if (width != KernelWidth::two && wide_kernels_available()) {
    edge_springs_avx2(0, 1, start, items, flat(edges), flat(x), flat(v), rest.data(), ks, kd, &moving,
                      &force.x);
    return force;
  }
#endif
  (void)width;
  edge_springs_body<Lanes, kLanes, TwoLaneOps>(0, 1, start, items, flat(edges), flat(x), flat(v), rest.data(),
                                               ks, kd, &moving, &force.x);
  return force;
}

void edge_springs_range(std::size_t i0, std::size_t i1, const Csr& vertex_edges,
                        const std::vector<std::array<int32_t, 2>>& edges, const std::vector<Vec3>& x,
                        const std::vector<Vec3>& v, const std::vector<double>& rest, double ks, double kd,
                        const std::vector<uint8_t>& fixed, std::vector<Vec3>& force, KernelWidth width) {
  const int64_t* start = vertex_edges.start.data();
  const int32_t* items = vertex_edges.item.data();
#if defined(TETPRESS_AVX2_KERNELS)
  if (width != KernelWidth::two && wide_kernels_available()) {
    edge_springs_avx2(i0, i1, start, items, flat(edges), flat(x), flat(v), rest.data(), ks, kd, fixed.data(),
                      flat(force));
    return;
  }
#endif
  (void)width;
  edge_springs_body<Lanes, kLanes, TwoLaneOps>(i0, i1, start, items, flat(edges), flat(x), flat(v),
                                               rest.data(), ks, kd, fixed.data(), flat(force));
}

}  // namespace tetpress::compress_detail
