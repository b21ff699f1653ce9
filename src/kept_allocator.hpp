// An allocator that keeps a thread's last few large blocks for its next call of the same size
// (docs/performance.md, "The fit's arrays kept between fits").
#pragma once

#include <cstddef>
#include <new>

namespace hexo::detail {

/// Each thread keeps up to kKeptBlocks freed blocks of kKeptMinBytes to kKeptMaxBytes, at most
/// kKeptTotalBytes of them, for the next allocation of exactly that size on the same thread. Why:
/// the motion fit's arrays (its normal equations, 225 KB each for the default cycle, and the
/// recording's table) are above glibc's mmap threshold, so every fit got them fresh from the kernel
/// and touched every page of them for the first time: 206 page faults a fit, 0.3-0.4 ms of a
/// 6 ms fitted cycle called in a loop (measured with getrusage and alternated timings,
/// docs/performance.md). A fit of the same gait asks for the same
/// sizes, so exact sizes are all that is matched. A block freed on another thread than the one that
/// made it is kept by the freeing thread (it is only memory). What a thread keeps is freed when it
/// ends.
constexpr std::size_t kKeptBlocks = 8;
constexpr std::size_t kKeptMinBytes = std::size_t{16} << 10;
constexpr std::size_t kKeptMaxBytes = std::size_t{1} << 20;
constexpr std::size_t kKeptTotalBytes = std::size_t{2} << 20;

/// A block of `bytes` this thread kept, or null.
void* takeKeptBlock(std::size_t bytes) noexcept;
/// Keeps the block when it is within the limits above, else frees it (::operator delete).
void keepOrFreeBlock(void* p, std::size_t bytes) noexcept;
/// What this thread keeps now: blocks and bytes (for the tests).
std::size_t keptBlocks() noexcept;
std::size_t keptBytes() noexcept;
/// Fills every block this thread keeps with `byte` (for the tests: a kept block's old contents
/// must never reach a result).
void scribbleKeptBlocks(unsigned char byte) noexcept;

template <class T>
struct KeptAllocator {
  static_assert(alignof(T) <= __STDCPP_DEFAULT_NEW_ALIGNMENT__, "KeptAllocator: ::operator new's alignment");
  using value_type = T;
  KeptAllocator() noexcept = default;
  template <class U>
  KeptAllocator(const KeptAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (void* p = takeKeptBlock(bytes)) return static_cast<T*>(p);
    return static_cast<T*>(::operator new(bytes));
  }
  void deallocate(T* p, std::size_t n) noexcept { keepOrFreeBlock(p, n * sizeof(T)); }
  template <class U>
  bool operator==(const KeptAllocator<U>&) const noexcept {
    return true;
  }
};

}  // namespace hexo::detail
