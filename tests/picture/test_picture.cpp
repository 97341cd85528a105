// Unit tests of write_picture() and default_cut_axis() on hand-made box grids: PNG and SVG read
// back (size, colours in the cut view), the cut's kept side, the axis choice, errors, atomicity.
#include <cairo.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "picture/drawing.hpp"
#include "support/run_cli.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/picture.hpp"

namespace fs = std::filesystem;

namespace tetpress {
namespace {

// A fresh directory per test, removed afterwards (the CLI tests' ScratchDir).
using testing::ScratchDir;

// nx x ny x nz unit cubes from the origin, each cut into the 6 Kuhn tets (positively oriented);
// label 1 where x < split_x, else 2 (split_x <= 0: one region).
TetMesh box_grid(int nx, int ny, int nz, double split_x = 0.0) {
  TetMesh m;
  const auto id = [&](int i, int j, int k) {
    return static_cast<int32_t>((k * (ny + 1) + j) * (nx + 1) + i);
  };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) m.vertices.push_back({double(i), double(j), double(k)});
  const std::array<std::array<int, 3>, 6> orders = {
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        for (const auto& order : orders) {
          std::array<int, 3> c{i, j, k};
          Tet t{};
          t[0] = id(c[0], c[1], c[2]);
          for (std::size_t s = 0; s < 3; ++s) {
            ++c[static_cast<std::size_t>(order[s])];
            t[s + 1] = id(c[0], c[1], c[2]);
          }
          const auto& v = m.vertices;
          if (signed_volume6(v[t[0]], v[t[1]], v[t[2]], v[t[3]]) < 0) std::swap(t[2], t[3]);
          m.tets.push_back(t);
          m.tet_region.push_back(split_x > 0.0 && i + 0.5 >= split_x ? 2 : 1);
        }
      }
    }
  }
  return m;
}

struct SurfaceDestroyer {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
using Image = std::unique_ptr<cairo_surface_t, SurfaceDestroyer>;

Image read_png(const fs::path& path) {
  Image image(cairo_image_surface_create_from_png(path.c_str()));
  EXPECT_EQ(cairo_surface_status(image.get()), CAIRO_STATUS_SUCCESS) << path;
  cairo_surface_flush(image.get());
  return image;
}

detail::Rgb pixel(cairo_surface_t* image, int x, int y) {
  const unsigned char* row = cairo_image_surface_get_data(image) + y * cairo_image_surface_get_stride(image);
  uint32_t value = 0;
  std::memcpy(&value, row + 4 * x, 4);
  return {((value >> 16) & 0xff) / 255.0, ((value >> 8) & 0xff) / 255.0, (value & 0xff) / 255.0};
}

// Pixels left of x_end whose colour is `colour` shaded by some factor in [0.3, 1.05] (the cut
// view's Lambert shading and darker edges keep the hue).
int64_t count_shaded(cairo_surface_t* image, const detail::Rgb& colour, int x_end) {
  int64_t n = 0;
  const double cc = colour.r * colour.r + colour.g * colour.g + colour.b * colour.b;
  for (int y = 0; y < cairo_image_surface_get_height(image); ++y) {
    for (int x = 0; x < x_end; ++x) {
      const detail::Rgb p = pixel(image, x, y);
      const double k = (p.r * colour.r + p.g * colour.g + p.b * colour.b) / cc;
      if (k < 0.3 || k > 1.05) continue;
      const double off = std::max(
          {std::abs(p.r - k * colour.r), std::abs(p.g - k * colour.g), std::abs(p.b - k * colour.b)});
      n += off < 0.025 ? 1 : 0;
    }
  }
  return n;
}

int64_t count_not_white(cairo_surface_t* image) {
  int64_t n = 0;
  for (int y = 0; y < cairo_image_surface_get_height(image); ++y)
    for (int x = 0; x < cairo_image_surface_get_width(image); ++x) {
      const detail::Rgb p = pixel(image, x, y);
      n += (p.r < 0.99 || p.g < 0.99 || p.b < 0.99) ? 1 : 0;
    }
  return n;
}

std::string file_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Picture, PngOfTheAskedSizeShowsBothRegions) {
  const ScratchDir dir("picture");
  TetMesh mesh = box_grid(4, 4, 4, 2.0);
  mesh.region_names = {{1, "left"}, {2, "right"}};
  PictureOptions options;
  options.width = 800;
  options.height = 500;
  options.title = "two cubes";
  options.hausdorff_over_finest_edge = 0.25;
  const fs::path target = dir.path() / "cubes.png";
  write_picture(target, mesh, options);
  ASSERT_TRUE(fs::exists(target));
  const Image image = read_png(target);
  EXPECT_EQ(cairo_image_surface_get_width(image.get()), 800);
  EXPECT_EQ(cairo_image_surface_get_height(image.get()), 500);
  EXPECT_GT(count_not_white(image.get()), 800 * 500 / 20);
  // The cut view (left of the histogram panel) shows both regions in their key colours.
  const int cut_view_end = 480;
  EXPECT_GT(count_shaded(image.get(), detail::region_colour(0), cut_view_end), 2000);
  EXPECT_GT(count_shaded(image.get(), detail::region_colour(1), cut_view_end), 2000);
  // Only the picture is left in the folder (no temporary file).
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(Picture, OneRegionIsColouredByMinDihedral) {
  const ScratchDir dir("picture");
  const TetMesh mesh = box_grid(3, 3, 3);           // every Kuhn tet has a min dihedral angle of 45 degrees
  const fs::path target = dir.path() / "cube.PNG";  // the extension is case-insensitive
  write_picture(target, mesh, {});
  const Image image = read_png(target);
  EXPECT_EQ(cairo_image_surface_get_width(image.get()), 1600);
  EXPECT_EQ(cairo_image_surface_get_height(image.get()), 1000);
  const int cut_view_end = 950;
  EXPECT_GT(count_shaded(image.get(), detail::min_dihedral_colour(45.0), cut_view_end), 20000);
  EXPECT_EQ(count_shaded(image.get(), detail::region_colour(0), cut_view_end), 0);
}

TEST(Picture, CutKeepsTheTetsBelowTheCutValue) {
  const ScratchDir dir("picture");
  const TetMesh mesh = box_grid(4, 2, 2, 2.0);  // region 1 where x < 2
  PictureOptions options;
  options.width = 800;
  options.height = 500;
  options.cut_axis = 0;
  options.cut_value = 1.0;  // keeps region 1 only
  const fs::path target = dir.path() / "cut.png";
  write_picture(target, mesh, options);
  {
    const Image image = read_png(target);
    EXPECT_GT(count_shaded(image.get(), detail::region_colour(0), 480), 1000);
    EXPECT_EQ(count_shaded(image.get(), detail::region_colour(1), 480), 0);
  }
  options.cut_value = 3.0;  // both
  write_picture(target, mesh, options);
  {
    const Image image = read_png(target);
    EXPECT_GT(count_shaded(image.get(), detail::region_colour(0), 480), 1000);
    EXPECT_GT(count_shaded(image.get(), detail::region_colour(1), 480), 1000);
  }
  options.cut_value = 0.0;  // on the bbox: nothing kept, still a picture
  write_picture(target, mesh, options);
  const Image image = read_png(target);
  EXPECT_EQ(count_shaded(image.get(), detail::region_colour(0), 480), 0);
}

TEST(Picture, SvgIsWritten) {
  const ScratchDir dir("picture");
  TetMesh mesh = box_grid(2, 2, 2, 1.0);
  PictureOptions options;
  options.width = 640;
  options.height = 400;
  options.title = "svg \xff bad utf-8 is shown as ?";
  const fs::path target = dir.path() / "cubes.Svg";
  write_picture(target, mesh, options);
  const std::string text = file_text(target);
  EXPECT_EQ(text.rfind("<?xml", 0), 0u) << text.substr(0, 80);
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_NE(text.find("viewBox=\"0 0 640 400\""), std::string::npos);
  EXPECT_NE(text.find("</svg>"), std::string::npos);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(Picture, DefaultAxisHasTheLargestCrossSection) {
  // Cross-sections through the centre of an a x b x c box: a-plane b*c, b-plane a*c, c-plane a*b.
  EXPECT_EQ(default_cut_axis(box_grid(5, 1, 3)), 1);  // x: 3, y: 15, z: 5
  EXPECT_EQ(default_cut_axis(box_grid(1, 5, 3)), 0);  // x: 15, y: 3, z: 5
  EXPECT_EQ(default_cut_axis(box_grid(3, 1, 5)), 1);  // x: 5, y: 15, z: 3
  EXPECT_EQ(default_cut_axis(box_grid(3, 3, 1)), 2);  // x: 3, y: 3, z: 9
  EXPECT_EQ(default_cut_axis(box_grid(1, 1, 4)), 1);  // x = y = 4 > z = 1: the tie goes to y
  EXPECT_EQ(default_cut_axis(box_grid(2, 2, 2)), 2);  // all equal: z
  // Planes through grid faces (an even count of cubes): each face is counted exactly once.
  EXPECT_EQ(default_cut_axis(box_grid(4, 1, 2)), 1);  // x: 2, y: 8, z: 4 (8 if counted twice)
  EXPECT_EQ(default_cut_axis(box_grid(3, 4, 2)), 2);  // x: 8, y: 6, z: 12 (0 if missed)
  EXPECT_EQ(default_cut_axis(TetMesh{}), 2);
}

TEST(Picture, UnknownExtensionIsInvalidInputNamingTheFile) {
  const ScratchDir dir("picture");
  const TetMesh mesh = box_grid(2, 2, 2);
  const fs::path target = dir.path() / "x.jpg";
  try {
    write_picture(target, mesh, {});
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
  }
  EXPECT_THROW(write_picture(dir.path() / "x", mesh, {}), InvalidInput);
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(Picture, BadOptionsAreInvalidInput) {
  const ScratchDir dir("picture");
  const TetMesh mesh = box_grid(2, 2, 2);
  const fs::path target = dir.path() / "x.png";
  PictureOptions options;
  options.cut_axis = 2;
  options.cut_value = 2.5;  // z in [0, 2]
  try {
    write_picture(target, mesh, options);
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
  }
  options.cut_value = -0.001;
  EXPECT_THROW(write_picture(target, mesh, options), InvalidInput);
  options.cut_value = std::nan("");
  EXPECT_THROW(write_picture(target, mesh, options), InvalidInput);
  options.cut_value.reset();
  options.cut_axis = 3;
  EXPECT_THROW(write_picture(target, mesh, options), InvalidInput);
  options.cut_axis = -2;
  EXPECT_THROW(write_picture(target, mesh, options), InvalidInput);
  options.cut_axis = -1;
  options.width = 10;
  EXPECT_THROW(write_picture(target, mesh, options), InvalidInput);
  options.width = 1600;
  EXPECT_THROW(write_picture(target, TetMesh{}, options), InvalidInput);
  TetMesh broken = mesh;
  broken.tets[0][1] = 1000;
  EXPECT_THROW(write_picture(target, broken, options), InvalidInput);
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(Picture, UnwritableFolderIsIoErrorAndLeavesNothing) {
  const ScratchDir dir("picture");
  const TetMesh mesh = box_grid(2, 2, 2);
  const fs::path missing = dir.path() / "no_such_dir" / "x.png";
  try {
    write_picture(missing, mesh, {});
    FAIL() << "no exception";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  // A regular file where the folder should be (fails even for root, unlike permissions).
  { std::ofstream(dir.path() / "plain") << "not a folder\n"; }
  EXPECT_THROW(write_picture(dir.path() / "plain" / "x.svg", mesh, {}), IoError);
  // The rename fails (the target is a non-empty folder): no temporary file is left.
  fs::create_directories(dir.path() / "blocked.png" / "inside");
  EXPECT_THROW(write_picture(dir.path() / "blocked.png", mesh, {}), IoError);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 2);
}

TEST(Picture, ExistingFileIsReplacedOnlyOnSuccess) {
  const ScratchDir dir("picture");
  const TetMesh mesh = box_grid(2, 2, 2);
  const fs::path target = dir.path() / "x.png";
  { std::ofstream(target) << "old contents\n"; }
  PictureOptions options;
  options.cut_axis = 0;
  options.cut_value = 7.0;
  EXPECT_THROW(write_picture(target, mesh, options), InvalidInput);
  EXPECT_EQ(file_text(target), "old contents\n");
  write_picture(target, mesh, {});
  EXPECT_EQ(file_text(target).substr(1, 3), "PNG");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(Picture, TextIsMeasuredDrawnAndShortened) {
  const detail::Font font{20.0};
  EXPECT_EQ(detail::text_width(font, ""), 0.0);
  EXPECT_NEAR(detail::text_width(font, "ab"), detail::text_width(font, "a") + detail::text_width(font, "b"),
              1e-12);
  EXPECT_GT(detail::text_width(font, "W"), 2.0 * detail::text_width(font, "i"));
  EXPECT_NEAR(detail::text_width(font, "abc"), 2.0 * detail::text_width({10.0}, "abc"), 1e-12);
  EXPECT_GT(detail::text_width({20.0, true}, "abc"), detail::text_width(font, "abc"));
  // Bad UTF-8 is shown as '?'.
  EXPECT_DOUBLE_EQ(detail::text_width(font, "\xff"), detail::text_width(font, "?"));
  EXPECT_NE(detail::text_width(font, "\u00b0"), detail::text_width(font, "?"));

  const std::string shown = detail::fitted_text(font, "a region name far too long for its column", 100.0);
  EXPECT_LE(detail::text_width(font, shown), 100.0);
  EXPECT_GT(detail::text_width(font, shown), 60.0);
  EXPECT_EQ(shown.rfind("a regi", 0), 0u) << shown;
  EXPECT_EQ(shown.substr(shown.size() - 3), "\u2026") << shown;
  EXPECT_EQ(detail::fitted_text(font, "short", 1000.0), "short");

  // Drawn text leaves ink inside its advance box, none outside.
  const Image image(cairo_image_surface_create(CAIRO_FORMAT_RGB24, 200, 40));
  cairo_t* cr = cairo_create(image.get());
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  const std::string text = "min 45.0\u00b0 \u2264";
  detail::draw_text(cr, font, text, 10.0, 28.0);
  EXPECT_EQ(cairo_status(cr), CAIRO_STATUS_SUCCESS);
  cairo_destroy(cr);
  cairo_surface_flush(image.get());
  const int text_end = 10 + static_cast<int>(std::ceil(detail::text_width(font, text)));
  ASSERT_LT(text_end, 200);
  int64_t inside = 0;
  int64_t outside = 0;
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 200; ++x) {
      const detail::Rgb p = pixel(image.get(), x, y);
      if (p.r > 0.5) continue;
      (x >= 9 && x <= text_end ? inside : outside) += 1;
    }
  }
  EXPECT_GT(inside, 150);
  EXPECT_EQ(outside, 0);
}

}  // namespace
}  // namespace tetpress
