// Per-tet quality measures with tetquality's exact definitions, and the mesh summary:
// fixed chunks evaluated in parallel (oneTBB) and reduced in chunk order (deterministic).
#include "tetpress/quality.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

#include "writers/mesh_checks.hpp"

namespace tetpress {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr std::size_t kChunk = 1 << 15;

// Edge (i, j) and the two other vertices (k, l), as tetquality lists them.
constexpr int kEdges[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                              {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};

// The six dihedral angles (radians) and the measures of one tet.
TetQuality measure(const std::array<Vec3, 4>& p, std::array<double, 6>* angles) {
  TetQuality q;
  const Vec3 a = p[1] - p[0];
  const Vec3 b = p[2] - p[0];
  const Vec3 c = p[3] - p[0];
  const Vec3 bxc = cross(b, c);
  const double det = dot(a, bxc);
  const double adet = std::abs(det);
  q.volume6 = det;
  double l2max = 0.0;
  double dmin = std::numeric_limits<double>::infinity();
  double dmax = -std::numeric_limits<double>::infinity();
  for (int e = 0; e < 6; ++e) {
    const auto& [i, j, k, l] = kEdges[e];
    const Vec3 edge = p[j] - p[i];
    const Vec3 n1 = cross(edge, p[k] - p[i]);
    const Vec3 n2 = cross(edge, p[l] - p[i]);
    const double le2 = dot(edge, edge);
    l2max = std::max(l2max, le2);
    const double angle = std::atan2(std::sqrt(le2) * adet, dot(n1, n2)) * kDeg;
    if (angles != nullptr) {
      (*angles)[e] = angle;
    }
    dmin = std::min(dmin, angle);
    dmax = std::max(dmax, angle);
  }
  q.min_dihedral_deg = dmin;
  q.max_dihedral_deg = dmax;
  q.longest_edge = std::sqrt(l2max);
  // Twice the face areas; S = sum of the four face areas.
  const double s =
      0.5 * (norm(cross(p[2] - p[1], p[3] - p[1])) + norm(bxc) + norm(cross(a, c)) + norm(cross(a, b)));
  const Vec3 num = dot(a, a) * bxc + dot(b, b) * cross(c, a) + dot(c, c) * cross(a, b);
  double r = 3.0 * det * det / (s * norm(num));
  if (!std::isfinite(r)) {
    r = 0.0;
  }
  q.radius_ratio = std::clamp(r, 0.0, 1.0 + 1e-9);
  q.zero_volume = adet <= 1e-12 * q.longest_edge * q.longest_edge * q.longest_edge;
  q.inverted = det < 0.0 && !q.zero_volume;
  return q;
}

std::array<Vec3, 4> corners(const TetMesh& mesh, std::size_t t) {
  const Tet& tet = mesh.tets[t];
  return {mesh.vertices[static_cast<std::size_t>(tet[0])], mesh.vertices[static_cast<std::size_t>(tet[1])],
          mesh.vertices[static_cast<std::size_t>(tet[2])], mesh.vertices[static_cast<std::size_t>(tet[3])]};
}

int bin_of(double deg) {
  return std::clamp(static_cast<int>(deg / 10.0), 0, QualitySummary::kBins - 1);
}

struct RegionPartial {
  int64_t tets = 0;
  double volume = 0.0;
  double min_dihedral = std::numeric_limits<double>::infinity();
  double max_dihedral = -std::numeric_limits<double>::infinity();
  double rr_min = std::numeric_limits<double>::infinity();
  double rr_sum = 0.0;
};

struct Partial {
  double dmin = std::numeric_limits<double>::infinity();
  double dmax = -std::numeric_limits<double>::infinity();
  std::array<int64_t, QualitySummary::kBins> hist{};
  std::array<int64_t, QualitySummary::kBins> min_hist{};
  std::array<int64_t, 4> below{};
  int64_t above160 = 0;
  int64_t above170 = 0;
  double rr_min = std::numeric_limits<double>::infinity();
  double rr_sum = 0.0;
  int64_t inverted = 0;
  int64_t zero = 0;
  int64_t nonpositive = 0;
  double vol_sum = 0.0;
  double vol_min = std::numeric_limits<double>::infinity();
  double vol_max = 0.0;
  std::map<int32_t, RegionPartial> regions;
};

}  // namespace

TetQuality tet_quality(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return measure({a, b, c, d}, nullptr);
}

std::vector<double> min_dihedral_per_tet(const TetMesh& mesh) {
  detail::check_tet_mesh(mesh, "min_dihedral_per_tet");
  std::vector<double> out(mesh.tets.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.tets.size(), kChunk),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t t = r.begin(); t != r.end(); ++t) {
                        out[t] = measure(corners(mesh, t), nullptr).min_dihedral_deg;
                      }
                    });
  return out;
}

QualitySummary summarize_quality(const TetMesh& mesh) {
  detail::check_tet_mesh(mesh, "summarize_quality");
  const std::size_t nt = mesh.tets.size();
  const std::size_t nchunks = (nt + kChunk - 1) / kChunk;
  std::vector<Partial> parts(nchunks);
  tbb::parallel_for(std::size_t{0}, nchunks, [&](std::size_t ci) {
    Partial& p = parts[ci];
    const std::size_t end = std::min(nt, (ci + 1) * kChunk);
    std::array<double, 6> angles{};
    int32_t last_region = 0;
    RegionPartial* rp = nullptr;
    for (std::size_t t = ci * kChunk; t < end; ++t) {
      const TetQuality q = measure(corners(mesh, t), &angles);
      for (const double ang : angles) {
        ++p.hist[static_cast<std::size_t>(bin_of(ang))];
      }
      ++p.min_hist[static_cast<std::size_t>(bin_of(q.min_dihedral_deg))];
      p.dmin = std::min(p.dmin, q.min_dihedral_deg);
      p.dmax = std::max(p.dmax, q.max_dihedral_deg);
      constexpr double kBelow[4] = {5.0, 10.0, 15.0, 20.0};
      for (int i = 0; i < 4; ++i) {
        p.below[static_cast<std::size_t>(i)] += q.min_dihedral_deg < kBelow[i] ? 1 : 0;
      }
      p.above160 += q.max_dihedral_deg > 160.0 ? 1 : 0;
      p.above170 += q.max_dihedral_deg > 170.0 ? 1 : 0;
      p.rr_min = std::min(p.rr_min, q.radius_ratio);
      p.rr_sum += q.radius_ratio;
      p.inverted += q.inverted ? 1 : 0;
      p.zero += q.zero_volume ? 1 : 0;
      p.nonpositive += q.volume6 <= 0.0 ? 1 : 0;
      const double vol = std::abs(q.volume6) / 6.0;
      p.vol_sum += vol;
      p.vol_min = std::min(p.vol_min, vol);
      p.vol_max = std::max(p.vol_max, vol);
      const int32_t region = mesh.tet_region[t];
      if (rp == nullptr || region != last_region) {
        rp = &p.regions[region];
        last_region = region;
      }
      ++rp->tets;
      rp->volume += vol;
      rp->min_dihedral = std::min(rp->min_dihedral, q.min_dihedral_deg);
      rp->max_dihedral = std::max(rp->max_dihedral, q.max_dihedral_deg);
      rp->rr_min = std::min(rp->rr_min, q.radius_ratio);
      rp->rr_sum += q.radius_ratio;
    }
  });

  QualitySummary s;
  s.n_vertices = static_cast<int64_t>(mesh.vertices.size());
  s.n_tets = static_cast<int64_t>(nt);
  Partial total;
  for (const Partial& p : parts) {
    total.dmin = std::min(total.dmin, p.dmin);
    total.dmax = std::max(total.dmax, p.dmax);
    for (int i = 0; i < QualitySummary::kBins; ++i) {
      s.dihedral_histogram[static_cast<std::size_t>(i)] += p.hist[static_cast<std::size_t>(i)];
      s.min_dihedral_histogram[static_cast<std::size_t>(i)] += p.min_hist[static_cast<std::size_t>(i)];
    }
    for (std::size_t i = 0; i < 4; ++i) {
      s.n_min_dihedral_below[i] += p.below[i];
    }
    s.n_max_dihedral_above_160 += p.above160;
    s.n_max_dihedral_above_170 += p.above170;
    total.rr_min = std::min(total.rr_min, p.rr_min);
    total.rr_sum += p.rr_sum;
    s.n_inverted += p.inverted;
    s.n_zero_volume += p.zero;
    s.n_nonpositive += p.nonpositive;
    total.vol_sum += p.vol_sum;
    total.vol_min = std::min(total.vol_min, p.vol_min);
    total.vol_max = std::max(total.vol_max, p.vol_max);
    for (const auto& [region, rq] : p.regions) {
      RegionPartial& acc = total.regions[region];
      acc.tets += rq.tets;
      acc.volume += rq.volume;
      acc.min_dihedral = std::min(acc.min_dihedral, rq.min_dihedral);
      acc.max_dihedral = std::max(acc.max_dihedral, rq.max_dihedral);
      acc.rr_min = std::min(acc.rr_min, rq.rr_min);
      acc.rr_sum += rq.rr_sum;
    }
  }
  if (nt > 0) {
    s.min_dihedral_deg = total.dmin;
    s.max_dihedral_deg = total.dmax;
    s.min_radius_ratio = total.rr_min;
    s.mean_radius_ratio = total.rr_sum / static_cast<double>(nt);
    s.min_volume = total.vol_min;
    s.max_volume = total.vol_max;
  }
  s.total_volume = total.vol_sum;
  for (const auto& [region, rq] : total.regions) {
    s.regions.push_back({region, rq.tets, rq.volume, rq.min_dihedral, rq.max_dihedral, rq.rr_min,
                         rq.rr_sum / static_cast<double>(rq.tets)});
  }
  return s;
}

}  // namespace tetpress
