// The right panel of the picture: the histogram of per-tet min dihedral angles (2.5-degree
// bins, log counts, one series per region) and the colour key below it (regions or colour bar).
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <numeric>

#include "picture/drawing.hpp"
#include "tetpress/writers.hpp"

namespace tetpress::detail {

namespace {

constexpr double kBinDeg = 2.5;
constexpr double kAxisMaxDeg = 75.0;
constexpr std::size_t kBins = 30;  // kAxisMaxDeg / kBinDeg
static_assert(kBins * kBinDeg == kAxisMaxDeg);

constexpr Rgb kInk{0.15, 0.15, 0.15};
constexpr Rgb kMutedInk{0.4, 0.4, 0.4};
constexpr Rgb kGrid{0.88, 0.88, 0.88};

// The figures of one region for the histogram and the key.
struct RegionSeries {
  int32_t region = 0;
  std::size_t rank = 0;
  int64_t tets = 0;
  double min_dihedral_deg = INFINITY;
  std::array<int64_t, kBins> counts{};
};

std::vector<RegionSeries> region_series(const PictureContent& content) {
  std::vector<RegionSeries> series(content.regions.size());
  for (std::size_t rank = 0; rank < series.size(); ++rank) {
    series[rank].region = content.regions[rank];
    series[rank].rank = rank;
  }
  for (std::size_t t = 0; t < content.min_dihedral_deg.size(); ++t) {
    RegionSeries& s = series[static_cast<std::size_t>(content.region_rank[t])];
    const double angle = content.min_dihedral_deg[t];
    const double bin = std::floor(angle / kBinDeg);
    const std::size_t index = !(bin > 0.0) ? 0 : std::min(kBins - 1, static_cast<std::size_t>(bin));
    ++s.counts[index];
    ++s.tets;
    s.min_dihedral_deg = std::min(s.min_dihedral_deg, angle);
  }
  return series;
}

// "3  salt" for a named region, "region 3" otherwise.
std::string region_label(const TetMesh& mesh, int32_t region) {
  const auto it = mesh.region_names.find(region);
  return it != mesh.region_names.end() && !it->second.empty() ? fmt::format("{}  {}", region, it->second)
                                                              : region_name(mesh, region);
}

// 1, 10, 100, 1k, ..., 1M, ...
std::string power_of_ten_label(int exponent) {
  static constexpr std::array<const char*, 4> kSuffixes = {"", "k", "M", "G"};
  const int group = std::min(exponent / 3, 3);
  std::string digits = "1";
  for (int i = 0; i < exponent - 3 * group; ++i) digits.push_back('0');
  return digits + kSuffixes[static_cast<std::size_t>(group)];
}

// Maps histogram values to the plot: angle -> x, count -> y on a log scale whose bottom is 0.5
// (so a single tet still shows as a sliver).
struct HistogramAxes {
  Rect plot;
  double log_bottom = std::log10(0.5);
  int top_exponent = 1;
  double x(double degrees) const { return plot.x + plot.width * degrees / kAxisMaxDeg; }
  double y(double count) const {
    if (count <= 0.5) return plot.bottom();
    const double t = (std::log10(count) - log_bottom) / (top_exponent - log_bottom);
    return plot.bottom() - plot.height * t;
  }
};

void draw_axes(cairo_t* cr, const HistogramAxes& axes, double pixel_scale) {
  const Rect& plot = axes.plot;
  // Grid lines and y labels at the powers of ten, minor ticks between them.
  const Font tick_font{11.5 * pixel_scale};
  cairo_set_line_width(cr, 1.0 * pixel_scale);
  for (int exponent = 0; exponent <= axes.top_exponent; ++exponent) {
    const double y = axes.y(std::pow(10.0, exponent));
    set_colour(cr, kGrid);
    cairo_move_to(cr, plot.x, y);
    cairo_line_to(cr, plot.right(), y);
    cairo_stroke(cr);
    set_colour(cr, kInk);
    draw_text(cr, tick_font, power_of_ten_label(exponent), plot.x - 6.0 * pixel_scale, y + 4.0 * pixel_scale,
              Align::kRight);
    if (exponent == axes.top_exponent) break;
    for (int m = 2; m <= 9; ++m) {
      const double minor_y = axes.y(m * std::pow(10.0, exponent));
      cairo_move_to(cr, plot.x - 3.0 * pixel_scale, minor_y);
      cairo_line_to(cr, plot.x, minor_y);
      cairo_stroke(cr);
    }
  }
  // The frame's left and bottom sides.
  set_colour(cr, kInk);
  cairo_move_to(cr, plot.x, plot.y);
  cairo_line_to(cr, plot.x, plot.bottom());
  cairo_line_to(cr, plot.right(), plot.bottom());
  cairo_stroke(cr);
}

void draw_x_ticks(cairo_t* cr, const HistogramAxes& axes, double label_top, double pixel_scale) {
  const Font tick_font{11.5 * pixel_scale};
  set_colour(cr, kInk);
  cairo_set_line_width(cr, 1.0 * pixel_scale);
  for (int degrees = 0; degrees <= static_cast<int>(kAxisMaxDeg); degrees += 5) {
    const double x = axes.x(degrees);
    const bool major = degrees % 10 == 0;
    cairo_move_to(cr, x, label_top - (major ? 5.0 : 3.0) * pixel_scale);
    cairo_line_to(cr, x, label_top);
    cairo_stroke(cr);
    if (major) {
      draw_text(cr, tick_font, fmt::format("{}{}", degrees, kDegreeSign), x, label_top + 13.0 * pixel_scale,
                Align::kCentre);
    }
  }
  draw_text(cr, tick_font, "min dihedral angle per tet", axes.x(0.5 * kAxisMaxDeg),
            label_top + 31.0 * pixel_scale, Align::kCentre);
}

void draw_y_title(cairo_t* cr, const HistogramAxes& axes, double x, double pixel_scale) {
  set_colour(cr, kInk);
  cairo_save(cr);
  cairo_translate(cr, x, axes.plot.y + 0.5 * axes.plot.height);
  cairo_rotate(cr, -0.5 * std::numbers::pi);
  draw_text(cr, Font{11.5 * pixel_scale}, fmt::format("tets per {}{} bin (log scale)", kBinDeg, kDegreeSign),
            0.0, 0.0, Align::kCentre);
  cairo_restore(cr);
}

// One region: bars in the colour map's colour at the bin centre (the cut view's colours).
void draw_coloured_bars(cairo_t* cr, const HistogramAxes& axes, const RegionSeries& series,
                        double pixel_scale) {
  cairo_set_line_width(cr, 0.6 * pixel_scale);
  for (std::size_t bin = 0; bin < kBins; ++bin) {
    if (series.counts[bin] == 0) continue;
    const double left = axes.x(kBinDeg * static_cast<double>(bin));
    const double right = axes.x(kBinDeg * static_cast<double>(bin + 1));
    const double top = axes.y(static_cast<double>(series.counts[bin]));
    cairo_rectangle(cr, left, top, right - left, axes.plot.bottom() - top);
    const Rgb colour = min_dihedral_colour(kBinDeg * (static_cast<double>(bin) + 0.5));
    set_colour(cr, colour);
    cairo_fill_preserve(cr);
    set_colour(cr, scaled(colour, 0.55));
    cairo_stroke(cr);
  }
}

// Several regions: a step outline per region in its colour, one per run of non-empty bins.
void draw_region_steps(cairo_t* cr, const HistogramAxes& axes, const RegionSeries& series,
                       double pixel_scale) {
  const double base = axes.plot.bottom();
  for (std::size_t first = 0; first < kBins;) {
    if (series.counts[first] == 0) {
      ++first;
      continue;
    }
    std::size_t end = first;
    cairo_move_to(cr, axes.x(kBinDeg * static_cast<double>(first)), base);
    for (; end < kBins && series.counts[end] > 0; ++end) {
      const double y = axes.y(static_cast<double>(series.counts[end]));
      cairo_line_to(cr, axes.x(kBinDeg * static_cast<double>(end)), y);
      cairo_line_to(cr, axes.x(kBinDeg * static_cast<double>(end + 1)), y);
    }
    cairo_line_to(cr, axes.x(kBinDeg * static_cast<double>(end)), base);
    first = end;
  }
  set_colour(cr, region_colour(series.rank));
  cairo_set_line_width(cr, 1.7 * pixel_scale);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_MITER);
  cairo_stroke(cr);
}

// The colour map as a strip under the x axis, aligned with it.
void draw_colour_strip(cairo_t* cr, const HistogramAxes& axes, double top, double height) {
  cairo_pattern_t* gradient = cairo_pattern_create_linear(axes.x(0.0), 0.0, axes.x(kAxisMaxDeg), 0.0);
  for (double degrees = 0.0; degrees <= kAxisMaxDeg; degrees += 1.25) {
    const Rgb c = min_dihedral_colour(degrees);
    cairo_pattern_add_color_stop_rgb(gradient, degrees / kAxisMaxDeg, c.r, c.g, c.b);
  }
  cairo_rectangle(cr, axes.x(0.0), top, axes.plot.width, height);
  cairo_set_source(cr, gradient);
  cairo_fill(cr);
  cairo_pattern_destroy(gradient);
}

std::string share_below(const PictureContent& content, double degrees) {
  const auto below =
      static_cast<int64_t>(std::count_if(content.min_dihedral_deg.begin(), content.min_dihedral_deg.end(),
                                         [&](double a) { return a < degrees; }));
  const double percent =
      100.0 * static_cast<double>(below) / static_cast<double>(content.min_dihedral_deg.size());
  return fmt::format("< {}{}: {} ({:.2g}%)", degrees, kDegreeSign, grouped(below), percent);
}

// The key of a picture coloured by region: swatch, id and name, tets and min dihedral per row,
// in as many columns as needed (up to two; then the rest is counted).
void draw_region_key(cairo_t* cr, const Rect& area, double pixel_scale, const TetMesh& mesh,
                     const std::vector<RegionSeries>& series) {
  const double row_height = 20.0 * pixel_scale;
  set_colour(cr, kInk);
  draw_text(cr, Font{13.0 * pixel_scale, true}, "Regions (cut view colours, histogram lines)", area.x,
            area.y + 13.0 * pixel_scale);
  const double rows_top = area.y + 22.0 * pixel_scale;
  const auto rows_fit =
      static_cast<std::size_t>(std::max(1.0, std::floor((area.bottom() - rows_top) / row_height)));
  const std::size_t columns = series.size() <= rows_fit ? 1 : 2;
  const std::size_t capacity = columns * rows_fit;
  const bool truncated = series.size() > capacity;
  const std::size_t shown = truncated ? capacity - 1 : series.size();
  const double column_width = area.width / static_cast<double>(columns);
  const double swatch = 13.0 * pixel_scale;
  const Font row_font{12.5 * pixel_scale};
  for (std::size_t i = 0; i < shown; ++i) {
    const RegionSeries& s = series[i];
    const double x = area.x + column_width * static_cast<double>(i / rows_fit);
    const double y = rows_top + row_height * static_cast<double>(i % rows_fit);
    cairo_rectangle(cr, x, y + 0.5 * (row_height - swatch), swatch, swatch);
    set_colour(cr, region_colour(s.rank));
    cairo_fill_preserve(cr);
    set_colour(cr, scaled(region_colour(s.rank), 0.6));
    cairo_set_line_width(cr, 0.8 * pixel_scale);
    cairo_stroke(cr);
    const double baseline = y + 0.5 * row_height + 4.5 * pixel_scale;
    const double text_right = x + column_width - 10.0 * pixel_scale;
    const std::string figures =
        columns == 1 ? fmt::format("{} tets   min {:.1f}{}", grouped(s.tets), s.min_dihedral_deg, kDegreeSign)
                     : fmt::format("{:.1f}{}", s.min_dihedral_deg, kDegreeSign);
    set_colour(cr, kMutedInk);
    draw_text(cr, row_font, figures, text_right, baseline, Align::kRight);
    const double name_left = x + swatch + 7.0 * pixel_scale;
    const double name_room = text_right - text_width(row_font, figures) - 10.0 * pixel_scale - name_left;
    set_colour(cr, kInk);
    draw_text(cr, row_font, fitted_text(row_font, region_label(mesh, s.region), name_room), name_left,
              baseline);
  }
  if (truncated) {
    const double x = area.x + column_width * static_cast<double>(shown / rows_fit);
    const double y = rows_top + row_height * static_cast<double>(shown % rows_fit);
    set_colour(cr, kMutedInk);
    draw_text(cr, row_font, fmt::format("\u2026 and {} more regions", series.size() - shown), x,
              y + 0.5 * row_height + 4.5 * pixel_scale);
  }
}

// The key of a picture coloured by min dihedral: what the colour strip means, the region, and
// how many tets are poor.
void draw_single_region_key(cairo_t* cr, const Rect& area, double pixel_scale, const TetMesh& mesh,
                            const PictureContent& content, const RegionSeries& series) {
  set_colour(cr, kInk);
  draw_text(cr, Font{13.0 * pixel_scale, true}, "Colours: min dihedral angle per tet", area.x,
            area.y + 13.0 * pixel_scale);
  const Font line_font{12.5 * pixel_scale};
  const double line = 19.0 * pixel_scale;
  const std::array<std::string, 3> lines = {
      fmt::format("the cut view and the bars, as the strip under the axis (0{}..{:.0f}{})", kDegreeSign,
                  kColourMapMaxDeg, kDegreeSign),
      fmt::format("{}{}: {} tets, min {:.1f}{}", mesh.region_names.contains(series.region) ? "region " : "",
                  region_label(mesh, series.region), grouped(series.tets), series.min_dihedral_deg,
                  kDegreeSign),
      fmt::format("tets with min dihedral {}   {}", share_below(content, 10.0), share_below(content, 20.0)),
  };
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const double baseline = area.y + 13.0 * pixel_scale + line * static_cast<double>(i + 1);
    if (baseline > area.bottom()) break;
    set_colour(cr, i == 0 ? kMutedInk : kInk);
    draw_text(cr, line_font, fitted_text(line_font, lines[i], area.width), area.x, baseline);
  }
}

}  // namespace

void draw_quality_panel(cairo_t* cr, const Rect& panel, double pixel_scale, const TetMesh& mesh,
                        const PictureContent& content) {
  const std::vector<RegionSeries> series = region_series(content);
  int64_t max_count = 1;
  for (const RegionSeries& s : series) {
    max_count = std::max(max_count, *std::max_element(s.counts.begin(), s.counts.end()));
  }

  set_colour(cr, kInk);
  draw_text(cr, Font{15.0 * pixel_scale, true}, "Min dihedral angle per tet", panel.x,
            panel.y + 14.0 * pixel_scale);

  // Vertical budget: heading, plot, strip (one region), x labels and title, gap, key.
  const bool by_region = content.coloured_by_region;
  const double heading = 30.0 * pixel_scale;
  const double strip_height = by_region ? 0.0 : 12.0 * pixel_scale;
  const double below_plot = strip_height + 42.0 * pixel_scale;
  const double gap = 22.0 * pixel_scale;
  const double key_needed = by_region
                                ? 22.0 * pixel_scale + 20.0 * pixel_scale * static_cast<double>(series.size())
                                : 4.0 * 19.0 * pixel_scale;
  const double room = panel.height - heading - below_plot - gap;
  const double plot_height = std::clamp(room - key_needed, 0.42 * panel.height, 0.68 * panel.height);

  HistogramAxes axes;
  axes.plot = {panel.x + 62.0 * pixel_scale, panel.y + heading, panel.width - 70.0 * pixel_scale,
               plot_height};
  axes.top_exponent =
      std::max(1, static_cast<int>(std::ceil(std::log10(1.05 * static_cast<double>(max_count)))));

  draw_axes(cr, axes, pixel_scale);
  if (by_region) {
    // The largest region first, so the smaller ones stay visible on top.
    std::vector<std::size_t> order(series.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return series[a].tets > series[b].tets; });
    for (const std::size_t i : order) draw_region_steps(cr, axes, series[i], pixel_scale);
  } else {
    draw_coloured_bars(cr, axes, series.front(), pixel_scale);
    draw_colour_strip(cr, axes, axes.plot.bottom(), strip_height);
  }
  draw_x_ticks(cr, axes, axes.plot.bottom() + strip_height, pixel_scale);
  draw_y_title(cr, axes, panel.x + 12.0 * pixel_scale, pixel_scale);

  const double key_top = axes.plot.bottom() + below_plot + gap;
  const Rect key_area{panel.x, key_top, panel.width, panel.bottom() - key_top};
  if (by_region) {
    draw_region_key(cr, key_area, pixel_scale, mesh, series);
  } else {
    draw_single_region_key(cr, key_area, pixel_scale, mesh, content, series.front());
  }
}

}  // namespace tetpress::detail
