#pragma once
// A growing array kept in fixed chunks: push_back never moves what is already
// held, so growing costs no copy of the whole (and no moment with the old and
// the new buffer both allocated, as a std::vector's doubling has) — for
// arrays of millions of elements that grow all through a run, such as the
// odometry's output map.
#include <cstddef>
#include <memory>
#include <vector>

namespace forestinv {

template <class T, size_t kChunkBits = 16>
class ChunkedVector {
 public:
  static constexpr size_t kChunk = size_t{1} << kChunkBits;

  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  T& operator[](size_t i) { return chunks_[i >> kChunkBits][i & (kChunk - 1)]; }
  const T& operator[](size_t i) const { return chunks_[i >> kChunkBits][i & (kChunk - 1)]; }
  void push_back(const T& value) {
    if ((size_ & (kChunk - 1)) == 0 && (size_ >> kChunkBits) == chunks_.size()) {
      chunks_.push_back(std::make_unique<T[]>(kChunk));
    }
    (*this)[size_++] = value;
  }

 private:
  std::vector<std::unique_ptr<T[]>> chunks_;
  size_t size_ = 0;
};

}  // namespace forestinv
