// A buffered output file written atomically: bytes go to a temporary file next to the target,
// which replaces the target only on commit(); otherwise the destructor removes it.
#pragma once

#include <fmt/compile.h>
#include <fmt/format.h>

#include <cstddef>
#include <filesystem>
#include <iterator>
#include <string>
#include <utility>

namespace tetpress::detail {

class OutputFile {
 public:
  // Creates the temporary file; throws IoError naming `target` when it cannot.
  explicit OutputFile(std::filesystem::path target);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  // Formatted text into the buffer (flushed to the file in large blocks).
  template <typename... Args>
  void print(fmt::format_string<Args...> format, Args&&... args) {
    fmt::format_to(std::back_inserter(buffer_), format, std::forward<Args>(args)...);
    if (buffer_.size() >= kFlushBytes) {
      flush();
    }
  }
  // The same with a compiled format (FMT_COMPILE), for the per-element lines.
  template <typename S, typename... Args>
  void fast(const S& format, const Args&... args) {
    fmt::format_to(std::back_inserter(buffer_), format, args...);
    if (buffer_.size() >= kFlushBytes) {
      flush();
    }
  }
  void text(std::string_view s) { bytes(s.data(), s.size()); }
  // Raw bytes (native byte order for numbers).
  void bytes(const void* data, std::size_t size);
  template <typename T>
  void value(const T& v) {
    bytes(&v, sizeof(T));
  }
  fmt::memory_buffer& buffer() { return buffer_; }
  void maybe_flush() {
    if (buffer_.size() >= kFlushBytes) {
      flush();
    }
  }

  // Writes what is buffered and closes the temporary file (throws IoError on failure).
  void close();
  // Renames the temporary file over the target (close() first if needed).
  void commit();
  const std::filesystem::path& target() const { return target_; }

 private:
  // Blocks of 1 MiB: large enough that the write calls cost nothing, small enough not to be a
  // run's peak (a buffer of the whole file of a small mesh was: spot -l 13, 8 MiB of 54 MB).
  static constexpr std::size_t kFlushBytes = std::size_t{1} << 20;
  void flush();
  [[noreturn]] void fail(const std::string& what, int err);

  std::filesystem::path target_;
  std::filesystem::path temp_;
  int fd_ = -1;
  bool committed_ = false;
  fmt::memory_buffer buffer_;
};

}  // namespace tetpress::detail
