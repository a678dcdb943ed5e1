#pragma once
// A fixed-size array of a trivially copyable type whose memory, when it is
// large, the kernel is asked to back with transparent huge pages
// (madvise(MADV_HUGEPAGE); a no-op where THP is off). For big tables read and
// written at random — a hash table of millions of slots: 512 times fewer page
// faults when it is allocated and far fewer TLB misses when it is used.
#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>

namespace forestinv {

template <class T>
class HugePageArray {
  static_assert(std::is_trivially_copyable_v<T>, "HugePageArray holds trivially copyable values");

 public:
  static constexpr size_t kHugePage = size_t{2} << 20;

  HugePageArray() = default;
  // n values, all bytes zero. A large array is mapped afresh (zero pages
  // without a pass to fill them, faulted in as they are first written).
  explicit HugePageArray(size_t n) : size_(n) {
    if (n == 0) return;
    const size_t bytes = n * sizeof(T);
    if (bytes >= kHugePage) {
      mapped_ = (bytes + kHugePage - 1) / kHugePage * kHugePage;
      void* p = mmap(nullptr, mapped_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (p == MAP_FAILED) throw std::bad_alloc();
      madvise(p, mapped_, MADV_HUGEPAGE);  // advice only: ignored where THP is off
      data_ = static_cast<T*>(p);
    } else {
      data_ = static_cast<T*>(std::calloc(n, sizeof(T)));
      if (data_ == nullptr) throw std::bad_alloc();
    }
  }
  HugePageArray(const HugePageArray&) = delete;
  HugePageArray& operator=(const HugePageArray&) = delete;
  HugePageArray(HugePageArray&& other) noexcept { swap(other); }
  HugePageArray& operator=(HugePageArray&& other) noexcept {
    HugePageArray(std::move(other)).swap(*this);
    return *this;
  }
  ~HugePageArray() {
    if (mapped_ > 0) {
      munmap(data_, mapped_);
    } else {
      std::free(data_);
    }
  }

  void swap(HugePageArray& other) noexcept {
    std::swap(data_, other.data_);
    std::swap(size_, other.size_);
    std::swap(mapped_, other.mapped_);
  }
  size_t size() const { return size_; }
  T& operator[](size_t i) { return data_[i]; }
  const T& operator[](size_t i) const { return data_[i]; }

 private:
  T* data_ = nullptr;
  size_t size_ = 0;
  size_t mapped_ = 0;  // bytes mapped (0: from calloc)
};

}  // namespace forestinv
