// `tetpress INPUT... -o OUT`: reads and checks the model, runs the pipeline, writes the mesh
// and the JSON report (both atomically) and prints a short summary on stderr.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "progress_display.hpp"
#include "tetpress/distance.hpp"
#include "tetpress/errors.hpp"
#include "tetpress/fidelity.hpp"
#include "tetpress/io.hpp"
#include "tetpress/mesh_job.hpp"
#include "tetpress/model_check.hpp"
#include "tetpress/picture.hpp"
#include "tetpress/pipeline.hpp"
#include "tetpress/quality.hpp"
#include "tetpress/writers.hpp"

namespace tetpress::app {
namespace {

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

void require_known_output(const std::filesystem::path& output) {
  const std::string ext = lower_extension(output);
  if (ext != ".msh" && ext != ".mesh" && ext != ".vtu" && ext != ".node" && ext != ".ele")
    throw InvalidInput(fmt::format("{}: unsupported output format '{}' (supported: .msh, .mesh, .vtu, .node/.ele)",
                                   output.string(), ext));
  const std::filesystem::path folder = output.has_parent_path() ? output.parent_path() : ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
    throw IoError(fmt::format("{}: the folder {} does not exist", output.string(), folder.string()));
}

void write_text_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path temporary = path.string() + ".tmp-tetpress";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(temporary, ec);
      throw IoError(fmt::format("{}: cannot write file", path.string()));
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    throw IoError(fmt::format("{}: cannot write file", path.string()));
  }
}

// 1234567 -> "1,234,567".
std::string with_thousands(int64_t value) {
  std::string digits = std::to_string(value < 0 ? -value : value);
  std::string out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return value < 0 ? "-" + out : out;
}

// The picture's file and cut, checked before any meshing: .png or .svg in a folder that
// exists; "x", "y", "z" or "axis=value".
PictureOptions picture_options(const MeshCommandOptions& options) {
  PictureOptions picture;
  const std::string ext = lower_extension(options.picture);
  if (ext != ".png" && ext != ".svg")
    throw InvalidInput(fmt::format("--picture {}: unsupported picture format '{}' (supported: .png, .svg)",
                                   options.picture.string(), ext));
  const std::filesystem::path folder = options.picture.has_parent_path() ? options.picture.parent_path() : ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
    throw IoError(fmt::format("{}: the folder {} does not exist", options.picture.string(), folder.string()));
  if (!options.cut.empty()) {
    const std::string& cut = options.cut;
    const char axis = static_cast<char>(std::tolower(static_cast<unsigned char>(cut.front())));
    const bool valued = cut.size() > 2 && cut[1] == '=';
    if ((axis != 'x' && axis != 'y' && axis != 'z') || (cut.size() > 1 && !valued))
      throw InvalidInput(fmt::format("--cut {}: expected x, y or z, or an axis and a coordinate like z=0.25", cut));
    picture.cut_axis = axis - 'x';
    if (valued) {
      std::size_t used = 0;
      double value = 0.0;
      try {
        value = std::stod(cut.substr(2), &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != cut.size() - 2 || !std::isfinite(value))
        throw InvalidInput(fmt::format("--cut {}: '{}' is not a coordinate", cut, cut.substr(2)));
      picture.cut_value = value;
    }
  }
  return picture;
}

// OUT with the level before the extension: out.msh -> out.l14.msh (several resolutions).
std::filesystem::path level_path(const std::filesystem::path& path, int level, bool several) {
  if (!several) return path;
  std::filesystem::path out = path;
  out.replace_filename(fmt::format("{}.l{}{}", path.stem().string(), level, path.extension().string()));
  return out;
}

// The summary of one level on stderr.
void print_summary(const MeshJob& job, const MeshJobLevel& level, const std::filesystem::path& output, double seconds) {
  const BoundaryModel& model = job.model();
  const QualitySummary& quality = level.quality;
  const PipelineStats& stats = level.result.stats;
  const Fidelity& fidelity = level.fidelity.global;
  std::cerr << fmt::format("tetpress: wrote {} ({} tets, {} vertices) in {:.2f} s\n", output.string(), quality.n_tets,
                           quality.n_vertices, seconds);
  if (stats.improved) {
    const ImproveStats& s = stats.improve;
    int64_t removals = 0;
    for (const int64_t count : s.edge_removals) removals += count;
    for (const int64_t count : s.hull_edge_removals) removals += count;
    std::cerr << fmt::format("tetpress: improvement {:.2f}..{:.2f} -> {:.2f}..{:.2f} deg in {:.2f} s: {} edge removals, "
                             "{} 2-3 flips, {} smoothing moves, {} vertices inserted, {} contracted, {} of {} halted placed, "
                             "{} rounds\n",
                             s.min_dihedral_before_deg, s.max_dihedral_before_deg, s.min_dihedral_after_deg,
                             s.max_dihedral_after_deg, s.seconds, with_thousands(removals), with_thousands(s.flips_23),
                             with_thousands(s.smoothing_moves), with_thousands(s.edge_splits[0] + s.edge_splits[1]),
                             with_thousands(s.edge_contractions), with_thousands(s.pending_placed), with_thousands(s.pending), s.rounds);
  }
  std::cerr << fmt::format("tetpress: dihedral angles {:.2f}..{:.2f} deg, radius ratio min {:.3f}, inverted {}\n",
                           quality.min_dihedral_deg, quality.max_dihedral_deg, quality.min_radius_ratio, quality.n_inverted);
  const double volume_input = input_volume(job.check());
  if (level.fitted)
    std::cerr << fmt::format("tetpress: boundary distance to the input: Hausdorff {:.4g} ({:.3f}% of the diagonal, "
                             "{:.2f} x finest edge), mean {:.3g}; volume {:+.3f}%\n",
                             fidelity.hausdorff(), 100.0 * fidelity.hausdorff() / fidelity.diagonal,
                             fidelity.hausdorff() / stats.finest_edge_length, fidelity.mean_symmetric(),
                             100.0 * (quality.total_volume / volume_input - 1.0));
  if (level.fitted && level.internal_triangles > 0) {
    const Fidelity& solid = level.solid_fidelity;
    std::cerr << fmt::format(
        "tetpress: to the solid's surface (the input without the {} triangles inside it, and point by point on "
        "the {} that cross others): Hausdorff {:.4g} ({:.3f}% of the diagonal, {:.2f} x finest edge), mean {:.3g}; "
        "the volume above is against the sum of the parts' volumes, which overlap\n",
        with_thousands(level.internal_triangles), with_thousands(level.pointwise_triangles), solid.hausdorff(),
        100.0 * solid.hausdorff() / solid.diagonal, solid.hausdorff() / stats.finest_edge_length,
        solid.mean_symmetric());
  }
  if (level.fitted && stats.tolerance > 0.0)
    std::cerr << fmt::format("tetpress: tolerance {:.4g} ({:.3f}% of the diagonal): {}\n", stats.tolerance,
                             100.0 * stats.tolerance / fidelity.diagonal,
                             fidelity.hausdorff() <= stats.tolerance ? "met" : "NOT met (the Hausdorff above exceeds it)");
  // Per region and the worst interface, only for several regions (else the lines above say it).
  const std::vector<RegionRow> rows = region_rows(quality, job.check());
  if (stats.multi_region)
    std::cerr << fmt::format("tetpress: marked vertices aimed at an interface {}, a junction curve {}, a junction "
                             "point {}, the nearest interface among their labels (fallback) {}\n",
                             with_thousands(stats.interface_targets), with_thousands(stats.junction_targets),
                             with_thousands(stats.junction_point_targets), with_thousands(stats.target_fallbacks));
  if (rows.size() > 1) {
    for (const RegionRow& row : rows) {
      const std::string volume =
          std::isfinite(row.volume_error_rel()) ? fmt::format("volume {:+.2f}%", 100.0 * row.volume_error_rel())
                                                : std::string(row.in_input ? "volume n/a" : "not in the input");
      const std::string angles =
          row.mesh != nullptr ? fmt::format(", {:.1f}..{:.1f} deg", row.mesh->min_dihedral_deg, row.mesh->max_dihedral_deg)
                              : std::string();
      std::cerr << fmt::format("tetpress: region {} {}: {} tets, {}{}\n", row.id, region_name(model, row.id),
                               with_thousands(row.mesh != nullptr ? row.mesh->tets : 0), volume, angles);
    }
  }
  const std::vector<PairFidelity>& pairs = level.fidelity.pairs;
  if (pairs.size() > 1) {
    const auto worst = std::max_element(pairs.begin(), pairs.end(), [](const PairFidelity& x, const PairFidelity& y) {
      return x.hausdorff() < y.hausdorff();
    });
    const std::string what =
        worst->measured() ? fmt::format("Hausdorff {:.2f} x finest edge", worst->hausdorff() / stats.finest_edge_length)
                          : fmt::format("{} mesh faces, {} input triangles", worst->mesh_faces, worst->input_triangles);
    std::cerr << fmt::format("tetpress: worst interface {}|{} {}|{}: {}\n", worst->a, worst->b,
                             region_name(model, worst->a), region_name(model, worst->b), what);
  }
}

}  // namespace

int run_mesh(const MeshCommandOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  require_known_output(options.output);

  MeshJobOptions job_options;
  job_options.max_levels = options.max_levels;
  job_options.edge_lengths = options.edge_lengths;
  job_options.min_level = options.min_level;
  job_options.tolerance = options.tolerance;
  job_options.region_edges = options.region_edges;
  job_options.coarse_cell = options.coarse_cell;
  job_options.feature_levels = options.feature_levels;
  job_options.focus_levels = options.focus_levels;
  job_options.stop_after = options.stop_after;
  job_options.allow_open = options.allow_open;
  job_options.allow_self_intersections = options.allow_self_intersections;
  job_options.finish = options.finish;
  job_options.polish = options.polish;
  // Measured for the report and the summary; a quiet run without a report shows neither.
  job_options.measure_fidelity = !options.report.empty() || !options.quiet || !options.picture.empty();
  const std::optional<PictureOptions> picture =
      options.picture.empty() ? std::nullopt : std::optional<PictureOptions>(picture_options(options));
  const MeshJob job(read_boundary_model(options.inputs), job_options);
  const bool several = job.resolutions() > 1;

  ProgressFn progress;
  if (options.progress != nullptr)
    progress = [display = options.progress](const std::string& stage, double fraction) { display->update(stage, fraction); };
  WriteOptions write_options;
  write_options.msh_version = options.msh_version;
  write_options.binary = options.binary;
  std::vector<nlohmann::json> reports;
  double evaluate_seconds = 0.0, picture_seconds = 0.0;  // not part of the meshing time
  auto level_start = start;
  job.run(progress, [&](MeshJobLevel& level) {
    const std::filesystem::path output = level_path(options.output, level.result.stats.global_level, several);
    if (progress) progress(several ? fmt::format("write l{}", level.result.stats.global_level) : "write", 0.0);
    write_options.boundary = level.boundary ? &*level.boundary : nullptr;
    write_tet_mesh(output, level.result.mesh, write_options);
    if (progress) progress(several ? fmt::format("write l{}", level.result.stats.global_level) : "write", 1.0);
    evaluate_seconds += level.evaluate_seconds;
    const auto now = std::chrono::steady_clock::now();
    // One level: from the start (reading the input included) to the file written, less the
    // fidelity measurement; several: each level from the end of the one before.
    const double seconds = std::chrono::duration<double>(now - level_start).count() - level.evaluate_seconds;
    level_start = now;
    if (!options.report.empty()) reports.push_back(job.level_report(level, output.string(), seconds));
    if (!options.quiet) print_summary(job, level, output, seconds);
    if (picture) {  // after the time is taken: not part of the meshing
      PictureOptions drawn = *picture;
      drawn.title = options.inputs.front().stem().string();
      if (level.fitted && job_options.measure_fidelity)
        drawn.hausdorff_over_finest_edge = level.fidelity.global.hausdorff() / level.result.stats.finest_edge_length;
      const std::string stage = several ? fmt::format("picture l{}", level.result.stats.global_level) : "picture";
      if (progress) progress(stage, 0.0);
      write_picture(level_path(options.picture, level.result.stats.global_level, several), level.result.mesh, drawn);
      if (progress) progress(stage, 1.0);
      level_start = std::chrono::steady_clock::now();
      picture_seconds += std::chrono::duration<double>(level_start - now).count();
    }
  });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() - evaluate_seconds - picture_seconds;
  if (!options.report.empty())
    write_text_atomically(options.report, (several ? job.levels_report(reports, seconds) : reports.front()).dump(1) + "\n");
  if (several && !options.quiet)
    std::cerr << fmt::format("tetpress: {} levels in {:.2f} s\n", job.resolutions(), seconds);
  return 0;
}

}  // namespace tetpress::app
