// The progress display on a terminal: one line per stage that updates in place (a bar, the
// percentage, the time spent and the time left), with the log lines printed above it.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <spdlog/sinks/sink.h>

namespace tetpress::app {

class ProgressDisplay {
 public:
  // `out` must be a terminal (the caller checks): the display writes control sequences.
  explicit ProgressDisplay(std::FILE* out);
  ~ProgressDisplay();  // ends the current line
  ProgressDisplay(const ProgressDisplay&) = delete;
  ProgressDisplay& operator=(const ProgressDisplay&) = delete;

  // The stage's fraction done in [0, 1]; another stage name ends the line of the one before,
  // 1 ends the stage's line with its time. Safe from any thread.
  void update(const std::string& stage, double fraction);
  // Ends the current stage's line where it stands.
  void finish();
  // Prints a line (with its newline) above the progress line.
  void print_above(const std::string& text);
  // A spdlog sink that prints through print_above.
  std::shared_ptr<spdlog::sinks::sink> log_sink();

 private:
  using Clock = std::chrono::steady_clock;
  std::string line(Clock::time_point now) const;  // the progress line, fitted to the width
  void draw(Clock::time_point now);               // under mutex_
  void end_line(Clock::time_point now);           // under mutex_
  void tick();                                    // the thread that keeps the times moving

  std::FILE* out_;
  bool unicode_ = false;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  bool active_ = false;  // a stage's line is on the screen, unfinished
  std::string stage_;
  double fraction_ = 0.0;
  Clock::time_point stage_start_;
  Clock::time_point last_draw_;
  std::thread ticker_;
};

}  // namespace tetpress::app
