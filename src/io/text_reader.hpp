// A whole file in memory with a cursor for the text readers: whitespace-separated tokens,
// numbers parsed with std::from_chars, errors that name the file and the line.
#pragma once

#include <charconv>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

#include "tetpress/errors.hpp"

namespace tetpress::io {

// Reads the whole file; throws IoError when it cannot be opened or read.
std::string read_file_bytes(const std::filesystem::path& path);

class TextReader {
 public:
  TextReader(std::string_view text, std::string file_name) : text_(text), file_(std::move(file_name)) {}

  bool at_end() const { return pos_ >= text_.size(); }
  std::size_t line() const;  // 1-based line of the cursor (computed on demand, for messages)
  const std::string& file_name() const { return file_; }

  // Skips spaces and tabs (not newlines).
  void skip_blanks() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\r')) ++pos_;
  }
  // Skips all whitespace including newlines.
  void skip_whitespace() {
    while (pos_ < text_.size() && is_space(text_[pos_])) ++pos_;
  }
  // The rest of the current line (without the newline); the cursor moves past the newline.
  std::string_view next_line();
  // The next whitespace-delimited token (may cross newlines); empty at the end of the text.
  std::string_view next_token();
  // The next token on the current line only; empty when the line has no more tokens.
  std::string_view next_token_on_line();

  double next_double(std::string_view what);   // throws InvalidInput naming `what`
  int64_t next_int(std::string_view what);

  [[noreturn]] void fail(std::string_view message) const;

  // Byte offset of the cursor, and moving it (clamped to the end of the text).
  std::size_t position() const { return pos_; }
  void set_position(std::size_t pos) { pos_ = pos < text_.size() ? pos : text_.size(); }
  std::string_view text() const { return text_; }
  // Like skip_whitespace / next_token, but a `comment` character starts a comment that runs
  // to the end of its line and counts as whitespace.
  void skip_whitespace_and_comments(char comment);
  std::string_view next_token(char comment);
  // The next line that is neither blank nor (after blanks) starting with `comment`, without
  // its newline and trailing comment; empty at the end of the text.
  std::string_view next_content_line(char comment);
  // Throws InvalidInput "file:line: message" for the line holding byte `offset`.
  [[noreturn]] void fail_at(std::size_t offset, std::string_view message) const;
  // 1-based line of byte `offset` in `text`.
  static std::size_t line_of(std::string_view text, std::size_t offset);

  static double parse_double(std::string_view token, bool& ok);
  static int64_t parse_int(std::string_view token, bool& ok);
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

 private:
  std::string_view text_;
  std::string file_;
  std::size_t pos_ = 0;
};

}  // namespace tetpress::io
