// Internals of the picture writer shared by its parts: colours, rectangles, text on a cairo
// context, what the panels show (computed once) and the two panels' drawing functions.
#pragma once

#include <cairo.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "tetpress/geometry.hpp"
#include "tetpress/tet_mesh.hpp"

namespace tetpress::detail {

struct Rgb {
  double r = 0.0;
  double g = 0.0;
  double b = 0.0;
};

struct Rect {
  double x = 0.0;
  double y = 0.0;
  double width = 0.0;
  double height = 0.0;
  double right() const { return x + width; }
  double bottom() const { return y + height; }
};

// The min-dihedral colour map spans [0, kColourMapMaxDeg] degrees (the regular tet has 70.5).
inline constexpr double kColourMapMaxDeg = 70.0;
inline constexpr std::string_view kDegreeSign = "\u00b0";
inline constexpr std::string_view kAxisNames = "xyz";

// The colour of the region ranked `rank` among those present (qualitative, 20 before repeating).
Rgb region_colour(std::size_t rank);
// A sequential map from dark red (0 degrees) through yellow to blue (70 and above).
Rgb min_dihedral_colour(double degrees);
Rgb scaled(const Rgb& colour, double factor);
void set_colour(cairo_t* cr, const Rgb& colour, double alpha = 1.0);

// A size and weight of the picture's typeface (cairo's "sans-serif", through fontconfig).
struct Font {
  double size = 12.0;
  bool bold = false;
};
enum class Align { kLeft, kCentre, kRight };
// The advance width of `text` (bad UTF-8 bytes count as '?').
double text_width(const Font& font, std::string_view text);
// Fills `text` in the current source colour with its baseline at y, anchored at x.
void draw_text(cairo_t* cr, const Font& font, std::string_view text, double x, double baseline_y,
               Align align = Align::kLeft);
// `text` shortened with a trailing ellipsis until it is at most max_width wide.
std::string fitted_text(const Font& font, std::string_view text, double max_width);
// A number with thousands separators: 1234567 -> "1,234,567".
std::string grouped(int64_t value);

// Everything the panels show, computed once from the mesh and the options.
struct PictureContent {
  std::vector<double> min_dihedral_deg;  // per tet
  std::vector<int32_t> regions;          // the labels present, ascending
  std::vector<int32_t> region_rank;      // per tet: the index of its label in `regions`
  std::vector<Rgb> tet_colour;           // per tet, unshaded
  bool coloured_by_region = false;       // several regions; otherwise by min dihedral
  int cut_axis = 2;
  double cut_value = 0.0;
  std::string cut_value_text;  // rounded to about 1/1000 of the mesh's extent on the cut axis
};

// The box of the vertices that tets use (empty when there is no tet).
Box3 tet_vertex_box(const TetMesh& mesh);

// The cut view: kept tets' boundary faces, shaded, painter's order, fitted to `panel`.
// `pixel_scale` is the picture's size relative to 1600 x 1000 (line widths, fonts).
void draw_cut_view(cairo_t* cr, const Rect& panel, double pixel_scale, const TetMesh& mesh,
                   const PictureContent& content);
// The histogram of per-tet min dihedral angles and, below it, the colour key.
void draw_quality_panel(cairo_t* cr, const Rect& panel, double pixel_scale, const TetMesh& mesh,
                        const PictureContent& content);

}  // namespace tetpress::detail
