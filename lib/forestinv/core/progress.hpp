#pragma once
// Progress of long work: on a terminal, a bar redrawn in place with rate and
// ETA; otherwise (logs, CI) one info line every `log_interval_s` seconds.
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace forestinv {

class Progress {
 public:
  // `total` may be 0 when unknown (then no ETA). `unit` names what is counted ("scans").
  Progress(std::string label, uint64_t total, std::string unit, double log_interval_s = 10.0);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Thread-safe.
  void Advance(uint64_t n = 1);
  void Finish();
  uint64_t done() const { return done_; }

  // "123/456 scans  45.6 scans/s  ETA 0:12" — exposed for tests.
  static std::string FormatLine(const std::string& label, uint64_t done, uint64_t total,
                                const std::string& unit, double elapsed_s);

 private:
  void Report(bool final_line);

  std::string label_, unit_;
  uint64_t total_ = 0, done_ = 0;
  double log_interval_s_;
  bool tty_ = false, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_report_;
  std::mutex mutex_;
};

}  // namespace forestinv
