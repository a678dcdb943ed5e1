#include "forestinv/core/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "forestinv/core/logging.hpp"

namespace forestinv {
namespace {

std::string FormatDuration(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  char buf[32];
  if (s >= 3600) {
    std::snprintf(buf, sizeof(buf), "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%ld:%02ld", s / 60, s % 60);
  }
  return buf;
}

}  // namespace

Progress::Progress(std::string label, uint64_t total, std::string unit, double log_interval_s)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total), log_interval_s_(log_interval_s) {
  // A bar only makes sense on an interactive terminal the user is watching.
  tty_ = isatty(STDERR_FILENO) != 0 && ConsoleLevel() <= spdlog::level::info;
  start_ = last_report_ = std::chrono::steady_clock::now();
}

Progress::~Progress() { Finish(); }

std::string Progress::FormatLine(const std::string& label, uint64_t done, uint64_t total,
                                 const std::string& unit, double elapsed_s) {
  const double rate = elapsed_s > 0 ? done / elapsed_s : 0.0;
  std::string line = label + ": " + std::to_string(done);
  if (total > 0) line += "/" + std::to_string(total);
  line += " " + unit;
  char buf[64];
  std::snprintf(buf, sizeof(buf), "  %.1f %s/s", rate, unit.c_str());
  line += buf;
  if (total > 0 && done < total && rate > 0) {
    line += "  ETA " + FormatDuration((total - done) / rate);
  } else if (total > 0 && done >= total) {
    line += "  in " + FormatDuration(elapsed_s);
  }
  return line;
}

void Progress::Advance(uint64_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += n;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_report_).count();
  if ((tty_ && since > 0.1) || (!tty_ && since > log_interval_s_)) {
    last_report_ = now;
    Report(false);
  }
}

void Progress::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  Report(true);
}

void Progress::Report(bool final_line) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::string line = FormatLine(label_, done_, total_, unit_, elapsed);
  if (tty_) {
    std::string bar;
    if (total_ > 0) {
      const int width = 24;
      const int filled = static_cast<int>(width * std::min<double>(1.0, double(done_) / total_));
      bar = "[" + std::string(filled, '#') + std::string(width - filled, '.') + "] ";
    }
    std::cerr << "\r\033[K" << bar << line << (final_line ? "\n" : "") << std::flush;
    // The bar is for the eye; the stage log still gets the final figure.
    if (final_line) spdlog::debug("{}", line);
  } else {
    spdlog::info("{}", line);
  }
}

}  // namespace forestinv
