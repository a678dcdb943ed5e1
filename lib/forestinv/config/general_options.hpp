#pragma once
// Options shared by every stage (config section "general").
#include <cstdint>
#include <string>

namespace forestinv::config {

struct GeneralOptions {
  // Worker threads; 0 uses every core. Results do not depend on it.
  int threads = 0;
  // Seed for every random choice (RANSAC, sampling); same seed, same output.
  uint64_t seed = 1;

  template <class V>
  void Visit(V& v) {
    v("threads", threads, "worker threads; 0 = all cores (results do not depend on it)");
    v("seed", seed, "seed for every random choice");
  }
  bool Check(std::string* why) const {
    if (threads < 0) {
      *why = "threads: must be >= 0";
      return false;
    }
    return true;
  }
};

}  // namespace forestinv::config
