// The tetpress command line: parses options with CLI11, runs a subcommand and maps
// exceptions to exit status (2 bad usage or input, 1 internal failure).
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <exception>
#include <iostream>

#include "commands.hpp"
#include "tetpress/errors.hpp"

namespace {

void report_error(const std::string& message) { std::cerr << "tetpress: error: " << message << '\n'; }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tetpress: tetrahedral meshes of single- and multi-region boundary models"};
  app.set_version_flag("--version", "tetpress 0.1.0");
  app.require_subcommand(1);
  bool quiet = false;
  bool verbose = false;
  app.add_flag("-q,--quiet", quiet, "Print errors only");
  app.add_flag("-v,--verbose", verbose, "Print debugging detail");

  tetpress::app::InfoOptions info;
  CLI::App* info_command = app.add_subcommand("info", "Print the facts of a boundary model as JSON");
  info_command->add_option("INPUT", info.inputs, "Boundary model: .obj .off .stl .ply (one or more), .msh or .json")
      ->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    report_error(e.what());
    std::cerr << "Run 'tetpress --help' for usage.\n";
    return 2;
  }

  auto logger = spdlog::stderr_color_mt("tetpress");
  logger->set_pattern("tetpress: %l: %v");
  logger->set_level(quiet ? spdlog::level::err : (verbose ? spdlog::level::debug : spdlog::level::info));
  spdlog::set_default_logger(logger);

  try {
    if (info_command->parsed()) return tetpress::app::run_info(info);
  } catch (const tetpress::InvalidInput& e) {
    report_error(e.what());
    return 2;
  } catch (const tetpress::IoError& e) {
    report_error(e.what());
    return 2;
  } catch (const std::exception& e) {
    report_error(std::string("internal failure: ") + e.what());
    return 1;
  }
  return 1;
}
