// Counts heap allocations made through operator new while a guard is alive (the test binary
// replaces the global operator new; see alloc_counter.cpp).
#pragma once

#include <cstddef>

namespace hexo::test {
std::size_t allocationCount();
void setCountingAllocations(bool on);
/// False in sanitizer builds, where malloc cannot be interposed (the Release build runs the check).
bool allocationCounterAvailable();

struct CountAllocations {
  CountAllocations() : start(allocationCount()) { setCountingAllocations(true); }
  ~CountAllocations() { setCountingAllocations(false); }
  std::size_t count() const { return allocationCount() - start; }
  std::size_t start;
};
}  // namespace hexo::test
