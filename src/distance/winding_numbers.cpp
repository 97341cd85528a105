// Per-region generalized winding numbers: exact sums of solid angles, and a hierarchical
// evaluation over a BVH with per-region dipole, first- and second-order moments far away
// (Barill et al. 2018).
#include <algorithm>
#include <cmath>
#include <numbers>

#include <tbb/parallel_for.h>

#include "distance/bvh.hpp"
#include "distance/model_check.hpp"
#include "tetpress/distance.hpp"

namespace tetpress {

struct WindingNumbers::Impl {
  WindingParams params;
  int32_t slots = 1;
  // Triangles in BVH order.
  std::vector<std::array<Vec3, 3>> corners;
  std::vector<RegionPair> regions;
  // Nodes.
  std::vector<int32_t> first_child;  // -1 for a leaf
  std::vector<int32_t> begin, end;
  std::vector<Vec3> center;
  std::vector<double> radius;
  std::vector<Vec3> dipole;  // node * slots + region: sum of signed half area vectors
  // node * slots + region: first moment M_ij = sum of signed av_i (centroid - center)_j.
  std::vector<std::array<double, 9>> moment;
  // node * slots + region: second moment N_i,jk = sum of signed av_i times the mean of
  // (x - center)_j (x - center)_k over the triangle; per i the 6 entries jk = xx yy zz xy xz yz.
  std::vector<std::array<double, 18>> moment2;

  template <class Far, class Leaf>
  void traverse(const Vec3& p, double beta, Far&& far, Leaf&& leaf) const;
  template <bool kGradient>
  double region_sum(const Vec3& p, int32_t region, double beta, Vec3* gradient) const;

  void add_exact(const Vec3& p, int32_t b, int32_t e, std::span<double> w) const {
    for (int32_t i = b; i < e; ++i) {
      const auto& c = corners[i];
      const double om = solid_angle(p, c[0], c[1], c[2]);
      w[regions[i].from] += om;
      w[regions[i].to] -= om;
    }
  }
};

WindingNumbers::WindingNumbers(const BoundaryModel& model, const WindingParams& params)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.params = params;
  m.slots = detail::check_model(model);
  const std::size_t n = model.triangles.size();
  std::vector<Box3> boxes(n);
  for (std::size_t t = 0; t < n; ++t) {
    for (const int32_t v : model.triangles[t]) boxes[t].extend(model.vertices[v]);
  }
  const detail::Bvh bvh = detail::build_bvh(boxes, params.max_leaf_triangles);
  m.corners.resize(n);
  m.regions.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& tri = model.triangles[bvh.order[i]];
    m.corners[i] = {model.vertices[tri[0]], model.vertices[tri[1]], model.vertices[tri[2]]};
    m.regions[i] = model.triangle_regions[bvh.order[i]];
  }
  const std::size_t nn = bvh.nodes.size();
  m.first_child.resize(nn);
  m.begin.resize(nn);
  m.end.resize(nn);
  m.center.resize(nn);
  m.radius.resize(nn);
  m.dipole.assign(nn * static_cast<std::size_t>(m.slots), Vec3{});
  m.moment.assign(nn * static_cast<std::size_t>(m.slots), std::array<double, 9>{});
  m.moment2.assign(nn * static_cast<std::size_t>(m.slots), std::array<double, 18>{});
  // Each node sums its own triangles into its own slots: nodes in parallel, the same bits for
  // any thread count.
  tbb::parallel_for(std::size_t{0}, nn, [&](std::size_t k) {
    const auto& node = bvh.nodes[k];
    m.first_child[k] = node.first_child;
    m.begin[k] = node.begin;
    m.end[k] = node.end;
    Vec3 weighted;
    double area = 0.0;
    Vec3* dip = &m.dipole[k * static_cast<std::size_t>(m.slots)];
    for (int32_t i = node.begin; i < node.end; ++i) {
      const auto& c = m.corners[i];
      const Vec3 av = 0.5 * triangle_area_vector(c[0], c[1], c[2]);
      const double a = norm(av);
      weighted += (a / 3.0) * (c[0] + c[1] + c[2]);
      area += a;
      dip[m.regions[i].from] += av;
      dip[m.regions[i].to] -= av;
    }
    const Vec3 ctr = area > 0.0 ? weighted / area : node.box.center();
    auto* mom = &m.moment[k * static_cast<std::size_t>(m.slots)];
    auto* mom2 = &m.moment2[k * static_cast<std::size_t>(m.slots)];
    for (int32_t i = node.begin; i < node.end; ++i) {
      const auto& c = m.corners[i];
      const Vec3 av = 0.5 * triangle_area_vector(c[0], c[1], c[2]);
      const Vec3 g = (c[0] + c[1] + c[2]) / 3.0 - ctr;
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) {
          mom[m.regions[i].from][3 * a + b] += av[a] * g[b];
          mom[m.regions[i].to][3 * a + b] -= av[a] * g[b];
        }
      }
      // Mean of u u^T over the triangle, u = x - ctr: (sum_m u_m u_m^T + s s^T) / 12, s = sum_m u_m.
      const std::array<Vec3, 3> u = {c[0] - ctr, c[1] - ctr, c[2] - ctr};
      const Vec3 sum = u[0] + u[1] + u[2];
      constexpr int kJ[6] = {0, 1, 2, 0, 0, 1}, kK[6] = {0, 1, 2, 1, 2, 2};
      std::array<double, 6> cov{};
      for (int e = 0; e < 6; ++e) {
        double v = sum[kJ[e]] * sum[kK[e]];
        for (const Vec3& um : u) v += um[kJ[e]] * um[kK[e]];
        cov[static_cast<std::size_t>(e)] = v / 12.0;
      }
      for (int a = 0; a < 3; ++a) {
        for (int e = 0; e < 6; ++e) {
          mom2[m.regions[i].from][static_cast<std::size_t>(6 * a + e)] += av[a] * cov[static_cast<std::size_t>(e)];
          mom2[m.regions[i].to][static_cast<std::size_t>(6 * a + e)] -= av[a] * cov[static_cast<std::size_t>(e)];
        }
      }
    }
    double r2 = 0.0;
    for (int32_t i = node.begin; i < node.end; ++i) {
      for (const Vec3& v : m.corners[i]) r2 = std::max(r2, squared_norm(v - ctr));
    }
    m.center[k] = ctr;
    m.radius[k] = std::sqrt(r2);
  });
}

WindingNumbers::~WindingNumbers() = default;
WindingNumbers::WindingNumbers(WindingNumbers&&) noexcept = default;
WindingNumbers& WindingNumbers::operator=(WindingNumbers&&) noexcept = default;

int32_t WindingNumbers::region_slots() const { return impl_->slots; }

void WindingNumbers::exact(const Vec3& p, std::span<double> w) const {
  std::fill(w.begin(), w.end(), 0.0);
  impl_->add_exact(p, 0, static_cast<int32_t>(impl_->corners.size()), w);
  for (double& x : w) x *= 0.25 * std::numbers::inv_pi;
}

void WindingNumbers::fast(const Vec3& p, std::span<double> w) const { fast(p, w, impl_->params.beta); }

namespace {

// 1 / |d|^3, 1 / |d|^5, 1 / |d|^7 and 1 / |d|^9 of a node's centre seen from the point.
struct FarPowers {
  double inv3, inv5, inv7, inv9;
};

// The far field of one node and region (its dipole, first and second moments) seen from
// d = center - p: Omega ~ G(d).D + sum_ij J_ij(d) M_ij + 1/2 sum_ijk H_ijk(d) N_ijk with
// G(r) = r/|r|^3, J = I/|r|^3 - 3 r r^T/|r|^5 and H_ijk = -3 (d_ij r_k + d_ik r_j + d_jk r_i)/|r|^5
// + 15 r_i r_j r_k/|r|^7: dipole, first- and second-order corrections.

double far_field(const Vec3& dip, const std::array<double, 9>& mm, const std::array<double, 18>& n2,
                 const Vec3& d, const FarPowers& f) {
  const double trace = mm[0] + mm[4] + mm[8];
  const double dmd = d.x * (mm[0] * d.x + mm[1] * d.y + mm[2] * d.z) +
                     d.y * (mm[3] * d.x + mm[4] * d.y + mm[5] * d.z) +
                     d.z * (mm[6] * d.x + mm[7] * d.y + mm[8] * d.z);
  // Per i, N_i = [xx xy xz; xy yy yz; xz yz zz]: sum_i (N_i d)_i, sum_i d_i tr N_i and
  // sum_i d_i d^T N_i d.
  double row = 0.0, dtrace = 0.0, ddnd = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double* q = &n2[static_cast<std::size_t>(6 * a)];
    const Vec3 nd{q[0] * d.x + q[3] * d.y + q[4] * d.z, q[3] * d.x + q[1] * d.y + q[5] * d.z,
                  q[4] * d.x + q[5] * d.y + q[2] * d.z};
    row += nd[a];
    dtrace += d[a] * (q[0] + q[1] + q[2]);
    ddnd += d[a] * dot(d, nd);
  }
  const double second = 0.5 * (-3.0 * (2.0 * row + dtrace) * f.inv5 + 15.0 * ddnd * f.inv7);
  return dot(d, dip) * f.inv3 + trace * f.inv3 - 3.0 * dmd * f.inv5 + second;
}

// The gradient of far_field in d, term by term (grad |d|^-n = -n d |d|^-(n+2)); the gradient
// in the point p is its negative, since d = center - p.
Vec3 far_field_gradient(const Vec3& dip, const std::array<double, 9>& mm, const std::array<double, 18>& n2,
                        const Vec3& d, const FarPowers& f) {
  const double trace = mm[0] + mm[4] + mm[8];
  const Vec3 md{mm[0] * d.x + mm[1] * d.y + mm[2] * d.z, mm[3] * d.x + mm[4] * d.y + mm[5] * d.z,
                mm[6] * d.x + mm[7] * d.y + mm[8] * d.z};
  const Vec3 mtd{mm[0] * d.x + mm[3] * d.y + mm[6] * d.z, mm[1] * d.x + mm[4] * d.y + mm[7] * d.z,
                 mm[2] * d.x + mm[5] * d.y + mm[8] * d.z};
  const double dmd = dot(d, md);
  // row = sum_a (N_a d)_a, dtrace = sum_a d_a tr N_a, ddnd = sum_a d_a d^T N_a d and their
  // gradients: sum_a (row a of N_a), (tr N_j)_j, (d^T N_j d + 2 sum_a d_a (N_a d)_j)_j.
  double row = 0.0, dtrace = 0.0, ddnd = 0.0;
  Vec3 grad_row, grad_dtrace, grad_ddnd;
  for (int a = 0; a < 3; ++a) {
    const double* q = &n2[static_cast<std::size_t>(6 * a)];
    const Vec3 nd{q[0] * d.x + q[3] * d.y + q[4] * d.z, q[3] * d.x + q[1] * d.y + q[5] * d.z,
                  q[4] * d.x + q[5] * d.y + q[2] * d.z};
    const Vec3 row_a = a == 0 ? Vec3{q[0], q[3], q[4]} : a == 1 ? Vec3{q[3], q[1], q[5]} : Vec3{q[4], q[5], q[2]};
    const double tr = q[0] + q[1] + q[2];
    const double dnd = dot(d, nd);
    row += nd[a];
    dtrace += d[a] * tr;
    ddnd += d[a] * dnd;
    grad_row += row_a;
    grad_dtrace[a] = tr;
    grad_ddnd[a] += dnd;
    grad_ddnd += (2.0 * d[a]) * nd;
  }
  const Vec3 second = 0.5 * ((-3.0 * f.inv5) * (2.0 * grad_row + grad_dtrace) +
                             (15.0 * (2.0 * row + dtrace) * f.inv7) * d + (15.0 * f.inv7) * grad_ddnd -
                             (105.0 * ddnd * f.inv9) * d);
  return f.inv3 * dip - (3.0 * dot(d, dip) * f.inv5) * d - (3.0 * trace * f.inv5) * d -
         (3.0 * f.inv5) * (md + mtd) + (15.0 * dmd * f.inv7) * d + second;
}

}  // namespace

// The hierarchical sum: far(node, d, powers) for a node farther than beta times its radius,
// leaf(begin, end) for the triangles of a near leaf, depth first, first child first.
template <class Far, class Leaf>
void WindingNumbers::Impl::traverse(const Vec3& p, double beta, Far&& far, Leaf&& leaf) const {
  const double beta2 = beta * beta;
  int32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const int32_t k = stack[--top];
    const Vec3 d = center[k] - p;
    const double d2 = squared_norm(d);
    const double r = radius[k];
    if (d2 > beta2 * r * r) {
      const double inv3 = 1.0 / (d2 * std::sqrt(d2));
      const double inv5 = inv3 / d2;
      const double inv7 = inv5 / d2;
      far(static_cast<std::size_t>(k), d, FarPowers{inv3, inv5, inv7, inv7 / d2});
    } else if (first_child[k] < 0) {
      leaf(begin[k], end[k]);
    } else {
      stack[top++] = first_child[k] + 1;
      stack[top++] = first_child[k];
    }
  }
}

void WindingNumbers::fast(const Vec3& p, std::span<double> w, double beta) const {
  const Impl& m = *impl_;
  if (beta <= 0.0 || m.first_child.empty()) {
    exact(p, w);
    return;
  }
  std::fill(w.begin(), w.end(), 0.0);
  const auto slots = static_cast<std::size_t>(m.slots);
  m.traverse(
      p, beta,
      [&](std::size_t k, const Vec3& d, const FarPowers& f) {
        for (std::size_t s = 0; s < slots; ++s) {
          const std::size_t at = k * slots + s;
          w[s] += far_field(m.dipole[at], m.moment[at], m.moment2[at], d, f);
        }
      },
      [&](int32_t b, int32_t e) { m.add_exact(p, b, e, w); });
  for (double& x : w) x *= 0.25 * std::numbers::inv_pi;
}

// One region's sum, and with kGradient its gradient in `gradient`: the far nodes' expansions
// and the near triangles' solid angles in fast()'s order (at beta <= 0, or without a tree,
// every triangle in exact()'s order), so that the value has fast()'s bits for that slot.
template <bool kGradient>
double WindingNumbers::Impl::region_sum(const Vec3& p, int32_t region, double beta, Vec3* gradient) const {
  if (region < 0 || region >= slots) throw InvalidInput("winding numbers: no region slot " + std::to_string(region));
  double sum = 0.0;
  Vec3 g;
  const auto leaf = [&](int32_t b, int32_t e) {
    for (int32_t i = b; i < e; ++i) {
      const RegionPair& pair = regions[static_cast<std::size_t>(i)];
      if (pair.from != region && pair.to != region) continue;
      const auto& c = corners[static_cast<std::size_t>(i)];
      const double om = solid_angle(p, c[0], c[1], c[2]);
      if (pair.from == region) sum += om;
      if (pair.to == region) sum -= om;
      if constexpr (kGradient) {
        const Vec3 dom = solid_angle_gradient(p, c[0], c[1], c[2]);
        if (pair.from == region) g += dom;
        if (pair.to == region) g -= dom;
      }
    }
  };
  if (beta <= 0.0 || first_child.empty()) {
    leaf(0, static_cast<int32_t>(corners.size()));
  } else {
    const auto n = static_cast<std::size_t>(slots);
    const auto r = static_cast<std::size_t>(region);
    traverse(
        p, beta,
        [&](std::size_t k, const Vec3& d, const FarPowers& f) {
          const std::size_t at = k * n + r;
          sum += far_field(dipole[at], moment[at], moment2[at], d, f);
          if constexpr (kGradient) g -= far_field_gradient(dipole[at], moment[at], moment2[at], d, f);
        },
        leaf);
  }
  if constexpr (kGradient) *gradient = (0.25 * std::numbers::inv_pi) * g;
  return sum * (0.25 * std::numbers::inv_pi);
}

double WindingNumbers::fast_region(const Vec3& p, int32_t region, double beta) const {
  return impl_->region_sum<false>(p, region, beta, nullptr);
}

double WindingNumbers::fast_region_gradient(const Vec3& p, int32_t region, double beta, Vec3& gradient) const {
  return impl_->region_sum<true>(p, region, beta, &gradient);
}

namespace {
int32_t pick_region(std::span<const double> w) {
  int32_t best = 0;
  double best_w = 0.5;
  for (std::size_t r = 1; r < w.size(); ++r) {
    if (w[r] > best_w) {
      best_w = w[r];
      best = static_cast<int32_t>(r);
    }
  }
  return best;
}
}  // namespace

int32_t WindingNumbers::region_of(const Vec3& p) const {
  std::vector<double> w(static_cast<std::size_t>(impl_->slots));
  fast(p, w);
  return pick_region(w);
}

int32_t WindingNumbers::region_of_exact(const Vec3& p) const {
  std::vector<double> w(static_cast<std::size_t>(impl_->slots));
  exact(p, w);
  return pick_region(w);
}

}  // namespace tetpress
