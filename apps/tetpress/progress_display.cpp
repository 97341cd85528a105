// ProgressDisplay: draws "tetpress: grid   [#####.....]  45.2%  2.1 s, about 2.6 s left" in
// place with \r and erase-line, and keeps it below the log lines; a thread refreshes the times.
#include "progress_display.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string_view>

#include <fmt/format.h>
#include <spdlog/details/null_mutex.h>
#include <spdlog/sinks/base_sink.h>

namespace tetpress::app {
namespace {

constexpr auto kRedrawEvery = std::chrono::milliseconds(100);  // at most this often on updates
constexpr auto kTickEvery = std::chrono::milliseconds(250);    // the clock moves without updates
constexpr int kBarWidth = 24;
constexpr const char* kEraseLine = "\r\033[2K";

bool utf8_locale() {
  for (const char* name : {"LC_ALL", "LC_CTYPE", "LANG"}) {
    const char* value = std::getenv(name);
    if (value != nullptr && *value != '\0') {
      const std::string_view text(value);
      return text.find("UTF-8") != std::string_view::npos || text.find("utf8") != std::string_view::npos ||
             text.find("UTF8") != std::string_view::npos || text.find("utf-8") != std::string_view::npos;
    }
  }
  return false;
}

int terminal_columns(std::FILE* out) {
  winsize size{};
  if (::ioctl(::fileno(out), TIOCGWINSZ, &size) == 0 && size.ws_col > 0) return size.ws_col;
  return 80;
}

std::string duration_text(double seconds) {
  if (seconds < 60.0) return fmt::format("{:.1f} s", seconds);
  const auto whole = static_cast<long>(std::lround(seconds));
  return fmt::format("{} min {:02d} s", whole / 60, static_cast<int>(whole % 60));
}

// Log lines through the display (the logger's pattern formats them).
class DisplaySink final : public spdlog::sinks::base_sink<spdlog::details::null_mutex> {
 public:
  explicit DisplaySink(ProgressDisplay& display) : display_(display) {}

 protected:
  void sink_it_(const spdlog::details::log_msg& message) override {
    spdlog::memory_buf_t formatted;
    formatter_->format(message, formatted);
    display_.print_above(fmt::to_string(formatted));
  }
  void flush_() override {}

 private:
  ProgressDisplay& display_;
};

}  // namespace

ProgressDisplay::ProgressDisplay(std::FILE* out) : out_(out), unicode_(utf8_locale()), ticker_([this] { tick(); }) {}

ProgressDisplay::~ProgressDisplay() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  ticker_.join();
  finish();
}

std::shared_ptr<spdlog::sinks::sink> ProgressDisplay::log_sink() { return std::make_shared<DisplaySink>(*this); }

std::string ProgressDisplay::line(Clock::time_point now) const {
  const double elapsed = std::chrono::duration<double>(now - stage_start_).count();
  const double fraction = std::clamp(fraction_, 0.0, 1.0);
  const int filled = static_cast<int>(std::floor(fraction * kBarWidth));
  std::string bar;
  for (int i = 0; i < kBarWidth; ++i) bar += i < filled ? (unicode_ ? "\u2588" : "#") : (unicode_ ? "\u2591" : ".");
  std::string timing = duration_text(elapsed);
  if (fraction >= 1.0) {
    timing = "done in " + timing;
  } else if (fraction >= 0.02 && elapsed >= 0.5) {
    timing += ", about " + duration_text(elapsed * (1.0 - fraction) / fraction) + " left";
  }
  std::string text = fmt::format("tetpress: {:<12} {} {:5.1f}%  {}", stage_, bar, 100.0 * fraction, timing);
  // Never wider than the terminal (a wrapped line would not be erased by the next draw);
  // the bar's characters are 3 bytes in UTF-8 but one column.
  const std::size_t columns = static_cast<std::size_t>(std::max(20, terminal_columns(out_) - 1));
  const std::size_t extra_bytes = unicode_ ? 2 * kBarWidth : 0;
  if (text.size() > columns + extra_bytes) text.resize(columns + extra_bytes);
  return text;
}

void ProgressDisplay::draw(Clock::time_point now) {
  std::fputs(kEraseLine, out_);
  std::fputs(line(now).c_str(), out_);
  std::fflush(out_);
  last_draw_ = now;
}

void ProgressDisplay::end_line(Clock::time_point now) {
  if (!active_) return;
  draw(now);
  std::fputc('\n', out_);
  std::fflush(out_);
  active_ = false;
}

void ProgressDisplay::update(const std::string& stage, double fraction) {
  const std::lock_guard lock(mutex_);
  const Clock::time_point now = Clock::now();
  if (stage != stage_ || !active_) {
    if (stage == stage_ && fraction >= 1.0) return;  // a stage told twice that it is done
    end_line(now);
    stage_ = stage;
    stage_start_ = now;
    active_ = true;
    fraction_ = fraction;
    draw(now);
  } else {
    fraction_ = std::max(fraction_, fraction);  // never backwards
    if (now - last_draw_ >= kRedrawEvery) draw(now);
  }
  if (fraction >= 1.0) end_line(now);
}

void ProgressDisplay::finish() {
  const std::lock_guard lock(mutex_);
  end_line(Clock::now());
}

void ProgressDisplay::print_above(const std::string& text) {
  const std::lock_guard lock(mutex_);
  if (active_) std::fputs(kEraseLine, out_);
  std::fputs(text.c_str(), out_);
  if (text.empty() || text.back() != '\n') std::fputc('\n', out_);
  if (active_) draw(Clock::now());
  std::fflush(out_);
}

void ProgressDisplay::tick() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    wake_.wait_for(lock, kTickEvery);
    if (!stopping_ && active_ && Clock::now() - last_draw_ >= kTickEvery) draw(Clock::now());
  }
}

}  // namespace tetpress::app
