// Progress reporting for long jobs: count, rate and ETA. On a terminal it redraws one line on
// stderr; otherwise (logs, CI) it prints a line at most every `log_interval_s` seconds.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace caoa {

class Progress {
 public:
  Progress(std::string label, size_t total, double log_interval_s = 10.0);
  ~Progress();
  // Adds `count` finished items and redraws when due. `status` is appended (e.g. "loss 0.12").
  void Advance(size_t count = 1, const std::string& status = "");
  void Finish(const std::string& status = "");
  size_t done() const { return done_; }

  // Global switch, for tests and --quiet.
  static void SetEnabled(bool enabled);

 private:
  void Print(bool final_line, const std::string& status);

  std::string label_;
  size_t total_;
  size_t done_ = 0;
  double log_interval_s_;
  bool tty_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
};

}  // namespace caoa
