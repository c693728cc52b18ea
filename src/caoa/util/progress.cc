#include "caoa/util/progress.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>

namespace caoa {
namespace {
std::atomic<bool> g_progress_enabled{true};

std::string FormatSeconds(double seconds) {
  if (!(seconds >= 0.0) || seconds > 1e7) return "?";
  char buffer[32];
  const int s = static_cast<int>(seconds + 0.5);
  if (s >= 3600) {
    std::snprintf(buffer, sizeof(buffer), "%dh%02dm", s / 3600, (s / 60) % 60);
  } else if (s >= 60) {
    std::snprintf(buffer, sizeof(buffer), "%dm%02ds", s / 60, s % 60);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%ds", s);
  }
  return buffer;
}
}  // namespace

void Progress::SetEnabled(bool enabled) { g_progress_enabled = enabled; }

Progress::Progress(std::string label, size_t total, double log_interval_s)
    : label_(std::move(label)),
      total_(total),
      log_interval_s_(log_interval_s),
      tty_(isatty(fileno(stderr)) == 1),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

Progress::~Progress() {
  if (!finished_ && done_ > 0) Finish();
}

void Progress::Advance(size_t count, const std::string& status) {
  done_ += count;
  const auto now = std::chrono::steady_clock::now();
  const double since_print = std::chrono::duration<double>(now - last_print_).count();
  const double due = tty_ ? 0.2 : log_interval_s_;
  if (since_print >= due || done_ == total_) {
    last_print_ = now;
    Print(false, status);
  }
}

void Progress::Finish(const std::string& status) {
  if (finished_) return;
  finished_ = true;
  Print(true, status);
}

void Progress::Print(bool final_line, const std::string& status) {
  if (!g_progress_enabled) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? done_ / elapsed : 0.0;
  const double eta = rate > 0 && total_ >= done_ ? (total_ - done_) / rate : -1.0;
  char line[512];
  const double percent = total_ > 0 ? 100.0 * done_ / total_ : 100.0;
  std::snprintf(line, sizeof(line), "%s: %zu/%zu (%.0f%%) %.2f/s elapsed %s ETA %s%s%s",
                label_.c_str(), done_, total_, percent, rate, FormatSeconds(elapsed).c_str(),
                final_line ? "0s" : FormatSeconds(eta).c_str(), status.empty() ? "" : "  ",
                status.c_str());
  if (tty_) {
    std::fprintf(stderr, "\r\033[K%s%s", line, final_line ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s\n", line);
  }
  std::fflush(stderr);
}

}  // namespace caoa
