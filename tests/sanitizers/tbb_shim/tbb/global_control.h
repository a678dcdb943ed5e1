#pragma once
// TSan stand-in for TBB (see shim_pool.h).
#include <algorithm>
#include <cstddef>

#include "tbb/shim_pool.h"

namespace tbb {

class global_control {
 public:
  enum parameter { max_allowed_parallelism, thread_stack_size };
  global_control(parameter p, std::size_t value) : parameter_(p), value_(value) {
    if (p != max_allowed_parallelism) return;
    shim::Controls& c = shim::GlobalControls();
    std::lock_guard<std::mutex> lock(c.mutex);
    c.max_parallelism.push_back(value);
  }
  ~global_control() {
    if (parameter_ != max_allowed_parallelism) return;
    shim::Controls& c = shim::GlobalControls();
    std::lock_guard<std::mutex> lock(c.mutex);
    const auto it = std::find(c.max_parallelism.begin(), c.max_parallelism.end(), value_);
    if (it != c.max_parallelism.end()) c.max_parallelism.erase(it);
  }
  global_control(const global_control&) = delete;
  global_control& operator=(const global_control&) = delete;
  static std::size_t active_value(parameter p) { return p == max_allowed_parallelism ? shim::Parallelism() : 0; }

 private:
  parameter parameter_;
  std::size_t value_;
};

}  // namespace tbb
