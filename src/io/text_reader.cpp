// Implementation of the in-memory text cursor shared by the OBJ, OFF, PLY, STL and MSH readers.
#include "io/text_reader.hpp"

#include <algorithm>
#include <fstream>

#include <fmt/format.h>

namespace tetpress::io {

std::string read_file_bytes(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IoError(fmt::format("{}: is a directory", path.string()));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("{}: cannot open file", path.string()));
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw IoError(fmt::format("{}: cannot read file size", path.string()));
  in.seekg(0, std::ios::beg);
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (size > 0 && !in.read(bytes.data(), size)) throw IoError(fmt::format("{}: read error", path.string()));
  return bytes;
}

std::size_t TextReader::line() const {
  const std::size_t end = std::min(pos_, text_.size());
  return 1 + static_cast<std::size_t>(std::count(text_.begin(), text_.begin() + static_cast<std::ptrdiff_t>(end), '\n'));
}

std::string_view TextReader::next_line() {
  const std::size_t start = pos_;
  const std::size_t newline = text_.find('\n', pos_);
  const std::size_t end = newline == std::string_view::npos ? text_.size() : newline;
  pos_ = newline == std::string_view::npos ? text_.size() : newline + 1;
  std::string_view result = text_.substr(start, end - start);
  if (!result.empty() && result.back() == '\r') result.remove_suffix(1);
  return result;
}

std::string_view TextReader::next_token() {
  skip_whitespace();
  const std::size_t start = pos_;
  while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
  return text_.substr(start, pos_ - start);
}

std::string_view TextReader::next_token_on_line() {
  skip_blanks();
  const std::size_t start = pos_;
  while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
  return text_.substr(start, pos_ - start);
}

double TextReader::parse_double(std::string_view token, bool& ok) {
  double value = 0.0;
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  ok = !token.empty() && ec == std::errc() && end == token.data() + token.size();
  if (!ok && ec == std::errc::result_out_of_range) ok = false;
  return value;
}

int64_t TextReader::parse_int(std::string_view token, bool& ok) {
  int64_t value = 0;
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  ok = !token.empty() && ec == std::errc() && end == token.data() + token.size();
  return value;
}

double TextReader::next_double(std::string_view what) {
  const std::string_view token = next_token();
  if (token.empty()) fail(fmt::format("unexpected end of file, expected {}", what));
  bool ok = false;
  const double value = parse_double(token, ok);
  if (!ok) fail(fmt::format("expected {}, found '{}'", what, token.substr(0, 40)));
  return value;
}

int64_t TextReader::next_int(std::string_view what) {
  const std::string_view token = next_token();
  if (token.empty()) fail(fmt::format("unexpected end of file, expected {}", what));
  bool ok = false;
  const int64_t value = parse_int(token, ok);
  if (!ok) fail(fmt::format("expected {}, found '{}'", what, token.substr(0, 40)));
  return value;
}

void TextReader::fail(std::string_view message) const {
  throw InvalidInput(fmt::format("{}:{}: {}", file_, line(), message));
}

std::size_t TextReader::line_of(std::string_view text, std::size_t offset) {
  const std::size_t end = std::min(offset, text.size());
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(end), '\n'));
}

void TextReader::fail_at(std::size_t offset, std::string_view message) const {
  throw InvalidInput(fmt::format("{}:{}: {}", file_, line_of(text_, offset), message));
}

void TextReader::skip_whitespace_and_comments(char comment) {
  while (pos_ < text_.size()) {
    const char c = text_[pos_];
    if (is_space(c)) {
      ++pos_;
    } else if (c == comment) {
      const std::size_t newline = text_.find('\n', pos_);
      pos_ = newline == std::string_view::npos ? text_.size() : newline + 1;
    } else {
      break;
    }
  }
}

std::string_view TextReader::next_token(char comment) {
  skip_whitespace_and_comments(comment);
  const std::size_t start = pos_;
  while (pos_ < text_.size() && !is_space(text_[pos_]) && text_[pos_] != comment) ++pos_;
  return text_.substr(start, pos_ - start);
}

std::string_view TextReader::next_content_line(char comment) {
  while (!at_end()) {
    std::string_view line_text = next_line();
    const std::size_t hash = line_text.find(comment);
    if (hash != std::string_view::npos) line_text = line_text.substr(0, hash);
    while (!line_text.empty() && is_space(line_text.back())) line_text.remove_suffix(1);
    while (!line_text.empty() && is_space(line_text.front())) line_text.remove_prefix(1);
    if (!line_text.empty()) return line_text;
  }
  return {};
}

}  // namespace tetpress::io
