// write_picture(): checks the options, computes what the panels show, lays out the title line,
// the cut view and the quality panel, and writes the PNG or SVG atomically through OutputFile.
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cairo-svg.h>
#include <cairo.h>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>
#include <memory>
#include <string>

#include "picture/drawing.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/picture.hpp"
#include "tetpress/quality.hpp"
#include "writers/mesh_checks.hpp"
#include "writers/output_file.hpp"

namespace tetpress {

namespace {

constexpr int kMinWidth = 480;
constexpr int kMinHeight = 300;
constexpr int kMaxSide = 16000;

enum class PictureFormat { kPng, kSvg };

struct SurfaceDestroyer {
  void operator()(cairo_surface_t* surface) const { cairo_surface_destroy(surface); }
};
struct ContextDestroyer {
  void operator()(cairo_t* context) const { cairo_destroy(context); }
};
using SurfaceHandle = std::unique_ptr<cairo_surface_t, SurfaceDestroyer>;
using ContextHandle = std::unique_ptr<cairo_t, ContextDestroyer>;

// Where cairo's stream writers put their bytes; an exception from the file is kept here
// (it cannot cross cairo's C frames) and rethrown once cairo returns.
struct StreamSink {
  detail::OutputFile* file = nullptr;
  std::exception_ptr failure;
};

cairo_status_t write_to_sink(void* closure, const unsigned char* data, unsigned int length) {
  auto* sink = static_cast<StreamSink*>(closure);
  if (sink->failure) return CAIRO_STATUS_WRITE_ERROR;
  try {
    sink->file->bytes(data, length);
  } catch (...) {
    sink->failure = std::current_exception();
    return CAIRO_STATUS_WRITE_ERROR;
  }
  return CAIRO_STATUS_SUCCESS;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// `value` with the decimals that resolve about 1/1000 of `extent` ("-0.000" shown as "0.000").
std::string coordinate_text(double value, double extent) {
  const double resolution = 1e-3 * (extent > 0.0 ? extent : std::max(std::abs(value), 1.0));
  const int decimals = std::clamp(static_cast<int>(std::ceil(-std::log10(resolution))), 0, 12);
  std::string text = fmt::format("{:.{}f}", value, decimals);
  if (text.front() == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

// The extremes of the title line.
struct DihedralRange {
  double min_deg = 0.0;
  double max_deg = 0.0;
};

detail::PictureContent picture_content(const TetMesh& mesh, const Box3& box, int cut_axis, double cut_value,
                                       DihedralRange& range) {
  const std::size_t n_tets = mesh.tets.size();
  detail::PictureContent content;
  content.cut_axis = cut_axis;
  content.cut_value = cut_value;
  content.cut_value_text = coordinate_text(cut_value, box.size()[cut_axis]);
  content.min_dihedral_deg.resize(n_tets);
  std::vector<double> max_dihedral_deg(n_tets);
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, n_tets, 1 << 12), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t t = r.begin(); t != r.end(); ++t) {
          const Tet& tet = mesh.tets[t];
          const auto& v = mesh.vertices;
          const TetQuality q =
              tet_quality(v[static_cast<std::size_t>(tet[0])], v[static_cast<std::size_t>(tet[1])],
                          v[static_cast<std::size_t>(tet[2])], v[static_cast<std::size_t>(tet[3])]);
          content.min_dihedral_deg[t] = q.min_dihedral_deg;
          max_dihedral_deg[t] = q.max_dihedral_deg;
        }
      });
  range.min_deg = *std::min_element(content.min_dihedral_deg.begin(), content.min_dihedral_deg.end());
  range.max_deg = *std::max_element(max_dihedral_deg.begin(), max_dihedral_deg.end());

  content.regions = mesh.tet_region;
  std::sort(content.regions.begin(), content.regions.end());
  content.regions.erase(std::unique(content.regions.begin(), content.regions.end()), content.regions.end());
  content.coloured_by_region = content.regions.size() > 1;
  content.region_rank.resize(n_tets);
  content.tet_colour.resize(n_tets);
  for (std::size_t t = 0; t < n_tets; ++t) {
    const auto rank = static_cast<std::size_t>(
        std::lower_bound(content.regions.begin(), content.regions.end(), mesh.tet_region[t]) -
        content.regions.begin());
    content.region_rank[t] = static_cast<int32_t>(rank);
    content.tet_colour[t] = content.coloured_by_region
                                ? detail::region_colour(rank)
                                : detail::min_dihedral_colour(content.min_dihedral_deg[t]);
  }
  return content;
}

// The title line: the title in bold, then the figures and the cut; shrunk to fit the width.
void draw_title_line(cairo_t* cr, const detail::Rect& area, double pixel_scale, const TetMesh& mesh,
                     const PictureOptions& options, const detail::PictureContent& content,
                     const DihedralRange& range) {
  std::string figures =
      fmt::format("{} tets   dihedral {:.1f}{}..{:.1f}{}", detail::grouped(static_cast<int64_t>(mesh.tets.size())),
                  range.min_deg, detail::kDegreeSign, range.max_deg, detail::kDegreeSign);
  if (std::isfinite(options.hausdorff_over_finest_edge)) {
    figures += fmt::format("   Hausdorff/finest edge {:.2f}", options.hausdorff_over_finest_edge);
  }
  figures += fmt::format("   cut {} = {}", detail::kAxisNames[static_cast<std::size_t>(content.cut_axis)],
                         content.cut_value_text);
  const std::string title = options.title.empty() ? std::string() : options.title + "   ";
  double size = 20.0 * pixel_scale;
  for (int attempt = 0; attempt < 40; ++attempt) {
    const double title_width = detail::text_width({size, true}, title);
    if (title_width + detail::text_width({size}, figures) <= area.width || size < 7.0 * pixel_scale) break;
    size *= 0.95;
  }
  const double baseline = area.y + 0.5 * area.height + 0.35 * size;
  detail::set_colour(cr, {0.1, 0.1, 0.1});
  const detail::Font title_font{size, true};
  const detail::Font figures_font{size};
  const std::string shown_title = detail::fitted_text(title_font, title, area.width);
  detail::draw_text(cr, title_font, shown_title, area.x, baseline);
  const double figures_left = area.x + detail::text_width(title_font, shown_title);
  detail::draw_text(cr, figures_font, detail::fitted_text(figures_font, figures, area.right() - figures_left),
                    figures_left, baseline);
  // A hairline under the title.
  cairo_set_line_width(cr, 1.0 * pixel_scale);
  detail::set_colour(cr, {0.8, 0.8, 0.8});
  cairo_move_to(cr, area.x, area.bottom());
  cairo_line_to(cr, area.right(), area.bottom());
  cairo_stroke(cr);
}

void draw_picture(cairo_t* cr, int width, int height, const TetMesh& mesh, const PictureOptions& options,
                  const detail::PictureContent& content, const DihedralRange& range) {
  // Sizes are designed for 1600 x 1000; smaller pictures keep text of at least 60% of that.
  const double pixel_scale = std::max(0.6, std::min(width / 1600.0, height / 1000.0));
  const double margin = 16.0 * pixel_scale;
  cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
  cairo_paint(cr);
  const detail::Rect title{margin, margin * 0.5, width - 2 * margin, 42.0 * pixel_scale};
  draw_title_line(cr, title, pixel_scale, mesh, options, content, range);
  const double body_top = title.bottom() + 12.0 * pixel_scale;
  const double body_height = height - margin - body_top;
  const double quality_width = std::max(0.31 * width, std::min(width - 2 * margin, 430.0 * pixel_scale));
  const double gap = 24.0 * pixel_scale;
  const detail::Rect cut_panel{margin, body_top, width - 2 * margin - gap - quality_width, body_height};
  const detail::Rect quality_panel{cut_panel.right() + gap, body_top, quality_width, body_height};
  detail::draw_cut_view(cr, cut_panel, pixel_scale, mesh, content);
  detail::draw_quality_panel(cr, quality_panel, pixel_scale, mesh, content);
}

void check_cairo(cairo_status_t status, const std::string& file, const char* what) {
  if (status != CAIRO_STATUS_SUCCESS) {
    throw IoError(
        fmt::format("{}: cannot {} the picture (cairo: {})", file, what, cairo_status_to_string(status)));
  }
}

}  // namespace

void write_picture(const std::filesystem::path& path, const TetMesh& mesh, const PictureOptions& options) {
  const std::string file = path.string();
  const std::string extension = lower(path.extension().string());
  PictureFormat format;
  if (extension == ".png") {
    format = PictureFormat::kPng;
  } else if (extension == ".svg") {
    format = PictureFormat::kSvg;
  } else {
    throw InvalidInput(
        fmt::format("{}: unknown picture format \"{}\" (supported: .png .svg)", file, extension));
  }
  if (options.width < kMinWidth || options.width > kMaxSide || options.height < kMinHeight ||
      options.height > kMaxSide) {
    throw InvalidInput(fmt::format("{}: picture size {} x {} out of range ({}..{} x {}..{})", file,
                                   options.width, options.height, kMinWidth, kMaxSide, kMinHeight, kMaxSide));
  }
  if (options.cut_axis < -1 || options.cut_axis > 2) {
    throw InvalidInput(
        fmt::format("{}: cut axis {} out of range (0 x, 1 y, 2 z, -1 default)", file, options.cut_axis));
  }
  detail::check_tet_mesh(mesh, file);
  if (mesh.tets.empty()) {
    throw InvalidInput(fmt::format("{}: the mesh has no tets to draw", file));
  }
  const Box3 box = detail::tet_vertex_box(mesh);
  if (!is_finite(box.min) || !is_finite(box.max)) {
    throw InvalidInput(fmt::format("{}: the mesh has a vertex with a non-finite coordinate", file));
  }
  const int axis = options.cut_axis >= 0 ? options.cut_axis : default_cut_axis(mesh);
  const double cut_value = options.cut_value.value_or(box.center()[axis]);
  if (!(cut_value >= box.min[axis] && cut_value <= box.max[axis])) {
    throw InvalidInput(fmt::format("{}: cut value {} = {} outside the mesh's range [{}, {}]", file,
                                   detail::kAxisNames[static_cast<std::size_t>(axis)], cut_value,
                                   box.min[axis], box.max[axis]));
  }

  DihedralRange range;
  const detail::PictureContent content = picture_content(mesh, box, axis, cut_value, range);

  detail::OutputFile output(path);
  StreamSink sink{&output, nullptr};
  if (format == PictureFormat::kPng) {
    const SurfaceHandle surface(
        cairo_image_surface_create(CAIRO_FORMAT_RGB24, options.width, options.height));
    check_cairo(cairo_surface_status(surface.get()), file, "create");
    {
      const ContextHandle cr(cairo_create(surface.get()));
      draw_picture(cr.get(), options.width, options.height, mesh, options, content, range);
      check_cairo(cairo_status(cr.get()), file, "draw");
    }
    cairo_surface_flush(surface.get());
    const cairo_status_t status = cairo_surface_write_to_png_stream(surface.get(), write_to_sink, &sink);
    if (sink.failure) std::rethrow_exception(sink.failure);
    check_cairo(status, file, "write");
  } else {
    const SurfaceHandle surface(
        cairo_svg_surface_create_for_stream(write_to_sink, &sink, options.width, options.height));
    check_cairo(cairo_surface_status(surface.get()), file, "create");
    {
      const ContextHandle cr(cairo_create(surface.get()));
      draw_picture(cr.get(), options.width, options.height, mesh, options, content, range);
      check_cairo(cairo_status(cr.get()), file, "draw");
    }
    cairo_surface_finish(surface.get());
    if (sink.failure) std::rethrow_exception(sink.failure);
    check_cairo(cairo_surface_status(surface.get()), file, "write");
  }
  output.commit();
}

}  // namespace tetpress
