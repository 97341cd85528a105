// The subcommands of the tetpress program and their options, parsed by main.cpp with CLI11.
// Each returns the process exit status; errors are thrown as tetpress exceptions.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace tetpress::app {

class ProgressDisplay;

struct InfoOptions {
  std::vector<std::filesystem::path> inputs;
};

struct MeshCommandOptions {
  std::vector<std::filesystem::path> inputs;
  std::filesystem::path output;
  std::filesystem::path report;      // empty: no JSON report
  std::filesystem::path picture;     // empty: no picture (.png or .svg)
  std::string cut;                   // "x", "y", "z" or "z=0.25" (empty: the axis that shows most)
  std::vector<int> max_levels;           // -l 12 or -l 12,14,16 (one mesh per level)
  std::vector<std::string> edge_lengths;  // "0.01" (model units) or "1%" (of the bbox diagonal), or a list
  int min_level = 0;
  std::string tolerance;                  // "0.005" or "0.5%": the fidelity budget (empty: none)
  std::vector<std::string> region_edges;  // "REGION=LENGTH", REGION an id or a name
  double coarse_cell = 0.0;
  int feature_levels = 6;
  int focus_levels = 3;
  std::string stop_after = "finish";  // grid | dmesh | compress | finish
  std::string msh_version = "4.1";
  bool binary = false;
  bool allow_open = false;
  bool allow_self_intersections = false;
  bool finish = true;
  bool polish = true;
  bool quiet = false;
  ProgressDisplay* progress = nullptr;  // stderr is a terminal and not --quiet: the display
};

// Prints the model facts as JSON on stdout.
int run_info(const InfoOptions& options);

// Meshes the inputs and writes the mesh (and the report); prints a summary on stderr.
int run_mesh(const MeshCommandOptions& options);

}  // namespace tetpress::app
