// The tetpress command line: parses options with CLI11, runs a subcommand and maps
// exceptions to exit status (2 bad usage or input, 1 internal failure).
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <exception>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "heap_settings.hpp"
#include "progress_display.hpp"
#include "tetpress/errors.hpp"

namespace {

void report_error(const std::string& message) { std::cerr << "tetpress: error: " << message << '\n'; }

}  // namespace

int main(int argc, char** argv) {
  tetpress::app::keep_large_blocks_on_the_heap();
  CLI::App app{"tetpress: tetrahedral meshes of single- and multi-region boundary models",
               "tetpress"};
  app.set_version_flag("--version", "tetpress 0.1.0");
  app.require_subcommand(0, 1);
  bool quiet = false;
  bool verbose = false;
  int threads = 0;
  app.add_flag("-q,--quiet", quiet, "Print errors only");
  app.add_flag("-v,--verbose", verbose, "Print debugging detail");
  app.add_option("-j,--threads", threads, "Worker threads (default: all cores)")->check(CLI::NonNegativeNumber);

  tetpress::app::MeshCommandOptions mesh;
  app.add_option("INPUT", mesh.inputs,
                 "Boundary model: one or more closed surfaces (.obj .off .stl .ply), or one .msh or .json");
  app.add_option("-o,--output", mesh.output, "Output mesh: .msh | .mesh | .vtu | .node (by extension)");
  app.add_option("-l,--max-level", mesh.max_levels,
                 "Finest bisection level; several (12,14,16) write OUT once per level as OUT.l12.msh, ... from one "
                 "hierarchy")
      ->check(CLI::Range(0, 60))
      ->delimiter(',');
  app.add_option("-e,--edge-length", mesh.edge_lengths,
                 "Finest edge length: absolute, or a percentage of the bbox diagonal (\"1%\"); default 1%; several "
                 "(2%,1%,0.5%) write one mesh per level as for -l")
      ->delimiter(',');
  app.add_option("--min-level", mesh.min_level, "Refine every tet at least this far")->check(CLI::Range(0, 60));
  app.add_option("--tolerance", mesh.tolerance,
                 "Fidelity budget H (absolute or \"0.5%\" of the diagonal): near the boundary, refine past the "
                 "coarse levels only where the input deviates from a plane by more than about H; -e / -l is then "
                 "the finest limit (default: H)");
  app.add_option("--region-edge", mesh.region_edges,
                 "REGION=LENGTH (repeatable): finest edge next to that region's boundary, interfaces included "
                 "(REGION an id or a name, LENGTH as for -e); elsewhere -e / -l");
  app.add_option("--coarse-cell", mesh.coarse_cell, "Side of a level-0 cube (default: longest bbox side / 4)")
      ->check(CLI::PositiveNumber);
  app.add_option("--feature-levels", mesh.feature_levels,
                 "Extra bisection levels allowed where the model is thinner than the finest edge (0: off)")
      ->check(CLI::Range(0, 12));
  app.add_option("--focus-levels", mesh.focus_levels,
                 "Open or self-intersecting models: where the solid's surface ends up farther than a finest edge "
                 "from the mesh, mesh again with this many more feature levels near it (0: off)")
      ->check(CLI::Range(0, 12));
  app.add_option("--report", mesh.report, "Write the JSON report to this file");
  app.add_option("--picture", mesh.picture,
                 "Draw the mesh to this .png or .svg: a cut view coloured by region (or by min dihedral for one "
                 "region), the min-dihedral histogram per region, a title with the figures");
  app.add_option("--cut", mesh.cut,
                 "The picture's cut plane: x, y or z, through the centre, or at a coordinate (z=0.25); default: the "
                 "axis whose centre plane cuts the most");
  app.add_option("--stop-after", mesh.stop_after, "Write the mesh of this stage and stop: grid | dmesh | compress")
      ->check(CLI::IsMember({"grid", "dmesh", "compress", "finish"}));
  app.add_option("--msh-version", mesh.msh_version, "MSH version for .msh output: 4.1 or 2.2")
      ->check(CLI::IsMember({"4.1", "2.2"}));
  app.add_flag("--binary", mesh.binary, "Binary MSH output");
  app.add_flag("--allow-open", mesh.allow_open, "Mesh models whose regions are not closed (winding numbers)");
  app.add_flag("--allow-self-intersections", mesh.allow_self_intersections,
               "Mesh a boundary that intersects itself (inside/outside then come from winding numbers)");
  app.add_flag("!--no-finish", mesh.finish, "Skip the quality-improving finishing stage");
  app.add_flag(
      "!--no-polish", mesh.polish,
      "One region: skip the finishing stage's polish (its rounds again on the tets below 28.5 degrees, "
      "which takes the max dihedral from about 125 to 123; about 8% of the run)");
  app.get_option("--max-level")->excludes(app.get_option("--edge-length"));

  tetpress::app::InfoOptions info;
  CLI::App* info_command = app.add_subcommand("info", "Print the facts of a boundary model as JSON");
  info_command->add_option("INPUT", info.inputs, "Boundary model: .obj .off .stl .ply (one or more), .msh or .json")
      ->required();

  try {
    app.parse(argc, argv);
    if (!info_command->parsed()) {
      if (mesh.inputs.empty()) throw CLI::RequiredError("INPUT");
      if (mesh.output.empty()) throw CLI::RequiredError("--output");
    }
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    report_error(e.what());
    return 2;
  }

  // On a terminal (and not --quiet) a progress display, the log lines above it; elsewhere
  // plain lines on stderr (no control characters).
  const bool show_progress = !quiet && !info_command->parsed() && ::isatty(STDERR_FILENO) == 1;
  std::unique_ptr<tetpress::app::ProgressDisplay> display;
  if (show_progress) display = std::make_unique<tetpress::app::ProgressDisplay>(stderr);
  auto logger = display ? std::make_shared<spdlog::logger>("tetpress", display->log_sink())
                        : spdlog::stderr_color_mt("tetpress");
  logger->set_pattern("tetpress: %l: %v");
  logger->set_level(quiet ? spdlog::level::err : (verbose ? spdlog::level::debug : spdlog::level::info));
  spdlog::set_default_logger(logger);
  std::optional<tbb::global_control> thread_limit;
  if (threads > 0) thread_limit.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));

  try {
    if (info_command->parsed()) return tetpress::app::run_info(info);
    mesh.quiet = quiet;
    mesh.progress = display.get();
    return tetpress::app::run_mesh(mesh);
  } catch (const tetpress::InvalidInput& e) {
    if (display) display->finish();
    report_error(e.what());
    return 2;
  } catch (const tetpress::IoError& e) {
    if (display) display->finish();
    report_error(e.what());
    return 2;
  } catch (const std::exception& e) {
    if (display) display->finish();
    report_error(std::string("internal failure: ") + e.what());
    return 1;
  }
}
