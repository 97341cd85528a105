// Seeded fuzz of the winding-number path: a closed model damaged at random (holes, flipped
// patches, duplicated and shifted sheets, all at once) is meshed with both flags; every run
// ends with a mesh (no crash, no refusal), valid and with no inverted tet.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "support/obj_file.hpp"
#include "support/run_cli.hpp"

namespace tetpress::testing {
namespace {

const std::string data_dir = TETPRESS_DATA_DIR;

using Surface = ObjFile;

double distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

std::array<double, 3> centroid(const Surface& s, const std::array<int32_t, 3>& t) {
  std::array<double, 3> c{};
  for (const int i : t)
    for (int k = 0; k < 3; ++k) c[static_cast<std::size_t>(k)] += s.points[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] / 3.0;
  return c;
}

// One seeded damage of `base`: what it did goes to `log`.
Surface damage(const Surface& base, unsigned seed, double diagonal, std::string& log) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto pick = [&] { return base.points[random() % base.points.size()]; };
  Surface s = base;
  const int holes = static_cast<int>(random() % 4), flips = static_cast<int>(random() % 3),
            sheets = static_cast<int>(random() % 3);
  log = std::to_string(holes) + " holes, " + std::to_string(flips) + " flipped patches, " + std::to_string(sheets) +
        " sheets";
  for (int h = 0; h < holes; ++h) {
    const auto at = pick();
    const double r = (0.01 + 0.04 * unit(random)) * diagonal;
    std::erase_if(s.triangles, [&](const auto& t) { return distance(centroid(s, t), at) < r; });
  }
  for (int p = 0; p < flips; ++p) {
    const auto at = pick();
    const double r = (0.02 + 0.05 * unit(random)) * diagonal;
    for (auto& t : s.triangles)
      if (distance(centroid(s, t), at) < r) std::swap(t[1], t[2]);
  }
  for (int k = 0; k < sheets; ++k) {
    // A patch copied, shifted by up to 3% of the diagonal, either orientation.
    const auto at = pick();
    const double r = (0.03 + 0.05 * unit(random)) * diagonal;
    const std::array<double, 3> shift = {(unit(random) - 0.5) * 0.06 * diagonal, (unit(random) - 0.5) * 0.06 * diagonal,
                                         (unit(random) - 0.5) * 0.06 * diagonal};
    const bool flip = random() % 2 == 1;
    const std::size_t count = s.triangles.size();
    for (std::size_t t = 0; t < count; ++t) {
      if (distance(centroid(s, s.triangles[t]), at) >= r) continue;
      std::array<int32_t, 3> copy{};
      for (int c = 0; c < 3; ++c) {
        auto p = s.points[static_cast<std::size_t>(s.triangles[t][static_cast<std::size_t>(c)])];
        for (int d = 0; d < 3; ++d) p[static_cast<std::size_t>(d)] += shift[static_cast<std::size_t>(d)];
        s.points.push_back(p);
        copy[static_cast<std::size_t>(c)] = static_cast<int>(s.points.size()) - 1;
      }
      if (flip) std::swap(copy[1], copy[2]);
      s.triangles.push_back(copy);
    }
  }
  return s;
}

std::string obj_text(const Surface& s) {
  std::ostringstream out;
  out.precision(17);
  for (const auto& p : s.points) out << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  for (const auto& t : s.triangles) out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  return out.str();
}

// One case per seed (12 ctest entries: they run side by side).
class FuzzDirtyModels : public ::testing::TestWithParam<unsigned> {};

TEST_P(FuzzDirtyModels, EveryDamagedSpotIsMeshedValid) {
  const Surface base = read_obj_file(data_dir + "/single/spot.obj");
  ASSERT_GT(base.triangles.size(), 1000u);
  std::array<double, 3> lo = base.points[0], hi = base.points[0];
  for (const auto& p : base.points)
    for (std::size_t k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  const double diagonal = distance(lo, hi);
  const ScratchDir dir("fuzz_dirty");
  {
    const unsigned seed = GetParam();
    std::string what;
    const Surface s = damage(base, seed, diagonal, what);
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + what);
    const auto input = dir.write("damaged.obj", obj_text(s));
    const auto out = dir.file("mesh.mesh");
    const auto report_path = dir.file("report.json");
    const ProcessResult run = run_tetpress({input.string(), "-o", out.string(), "--report", report_path.string(), "-q",
                                            "-e", "3%", "--allow-open", "--allow-self-intersections"});
    ASSERT_EQ(run.exit_status, 0) << run.err;
    const nlohmann::json report = nlohmann::json::parse(slurp(report_path));
    EXPECT_EQ(report["quality"]["inverted"].get<int64_t>(), 0);
    EXPECT_GT(report["quality"]["tets"].get<int64_t>(), 1000);
    EXPECT_GT(report["quality"]["min_dihedral_deg"].get<double>(), 15.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, FuzzDirtyModels, ::testing::Range(1u, 13u));

}  // namespace
}  // namespace tetpress::testing
