// Test support: runs the tetpress program (or any command) with arguments and captures its
// exit status, stdout and stderr; plus a scratch directory that removes itself.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace tetpress::testing {

struct ProcessResult {
  int exit_status = -1;
  std::string out;
  std::string err;
};

inline std::string shell_quote(const std::string& arg) {
  std::string quoted = "'";
  for (const char c : arg) {
    if (c == '\'')
      quoted += "'\\''";
    else
      quoted += c;
  }
  return quoted + "'";
}

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag) {
    std::random_device device;
    path_ = std::filesystem::temp_directory_path() /
            ("tetpress-" + tag + "-" + std::to_string(device()) + std::to_string(device()));
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path file(const std::string& name) const { return path_ / name; }
  std::filesystem::path write(const std::string& name, const std::string& content) const {
    const std::filesystem::path target = path_ / name;
    std::ofstream(target, std::ios::binary) << content;
    return target;
  }

 private:
  std::filesystem::path path_;
};

// Runs `program args...` with stdin from /dev/null. Strings are built with append():
// GCC 12 warns falsely (-Wrestrict) on `"literal" + std::string&&` at -O3.
inline ProcessResult run_process(const std::string& program, const std::vector<std::string>& args) {
  static int counter = 0;
  std::string base = (std::filesystem::temp_directory_path() / "tetpress-run-").string();
  base.append(std::to_string(::getpid())).append("-").append(std::to_string(counter++));
  const std::string out_path = std::string(base).append(".out");
  const std::string err_path = std::string(base).append(".err");
  std::string command = shell_quote(program);
  for (const std::string& arg : args) command.append(" ").append(shell_quote(arg));
  command.append(" </dev/null >").append(shell_quote(out_path)).append(" 2>").append(shell_quote(err_path));
  const int raw = std::system(command.c_str());
  ProcessResult result;
  result.exit_status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + (WIFSIGNALED(raw) ? WTERMSIG(raw) : 0);
  result.out = slurp(out_path);
  result.err = slurp(err_path);
  std::filesystem::remove(out_path);
  std::filesystem::remove(err_path);
  return result;
}

inline ProcessResult run_tetpress(const std::vector<std::string>& args) {
  return run_process(TETPRESS_BINARY, args);
}

}  // namespace tetpress::testing
