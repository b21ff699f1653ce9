// Interposes malloc and friends (glibc): operator new, Eigen's aligned_malloc and std containers
// all end up here, so every heap allocation of the code under test is counted.
#include "alloc_counter.hpp"

#include <atomic>
#include <cstddef>

// (GCC defines __SANITIZE_ADDRESS__ under -fsanitize=address; clang 14 answers __has_feature)
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define HEXO_TEST_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(HEXO_TEST_ASAN)
// AddressSanitizer owns malloc: no interposition, and the counter reports itself unavailable
namespace hexo::test {
std::size_t allocationCount() { return 0; }
void setCountingAllocations(bool) {}
bool allocationCounterAvailable() { return false; }
}  // namespace hexo::test
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
}

namespace {
std::atomic<std::size_t> g_count{0};
std::atomic<bool> g_on{false};
inline void tick() {
  if (g_on.load(std::memory_order_relaxed)) g_count.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

namespace hexo::test {
std::size_t allocationCount() { return g_count.load(); }
void setCountingAllocations(bool on) { g_on.store(on); }
bool allocationCounterAvailable() { return true; }
}  // namespace hexo::test

extern "C" {
void* malloc(std::size_t n) {
  tick();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  tick();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  tick();
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t al, std::size_t n) {
  tick();
  return __libc_memalign(al, n);
}
int posix_memalign(void** out, std::size_t al, std::size_t n) {
  tick();
  *out = __libc_memalign(al, n);
  return *out ? 0 : 12;
}
}
#endif
