// The subcommands of the tetpress program and their options, parsed by main.cpp with CLI11.
// Each returns the process exit status; errors are thrown as tetpress exceptions.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace tetpress::app {

struct InfoOptions {
  std::vector<std::filesystem::path> inputs;
};

// Prints the model facts as JSON on stdout.
int run_info(const InfoOptions& options);

}  // namespace tetpress::app
