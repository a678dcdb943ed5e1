#pragma once
// TSan stand-in for TBB (see shim_pool.h).
#include <cstddef>

namespace tbb {

template <class Value>
class blocked_range {
 public:
  using const_iterator = Value;
  using size_type = std::size_t;
  blocked_range(Value begin, Value end, size_type grainsize = 1)
      : begin_(begin), end_(end), grainsize_(grainsize == 0 ? 1 : grainsize) {}
  const_iterator begin() const { return begin_; }
  const_iterator end() const { return end_; }
  size_type size() const { return static_cast<size_type>(end_ - begin_); }
  bool empty() const { return !(begin_ < end_); }
  size_type grainsize() const { return grainsize_; }
  bool is_divisible() const { return grainsize_ < size(); }

 private:
  Value begin_, end_;
  size_type grainsize_;
};

}  // namespace tbb
