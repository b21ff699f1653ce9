// The threads' kept blocks (kept_allocator.hpp).
#include "kept_allocator.hpp"

#include <array>
#include <cstring>

namespace hexo::detail {
namespace {

/// Trivially destructible, so that it can still be read after the thread's Reaper has run (a block
/// freed by a later destructor on the thread is then freed, not kept).
struct Kept {
  std::array<void*, kKeptBlocks> p;
  std::array<std::size_t, kKeptBlocks> bytes;
  std::size_t count, total;
  bool ended;
};
thread_local Kept t_kept{};

/// Frees what the thread keeps when it ends; made at the thread's first kept block.
struct Reaper {
  ~Reaper() {
    for (std::size_t i = 0; i < t_kept.count; ++i) ::operator delete(t_kept.p[i]);
    t_kept.count = t_kept.total = 0;
    t_kept.ended = true;
  }
};

}  // namespace

void* takeKeptBlock(std::size_t bytes) noexcept {
  Kept& k = t_kept;
  for (std::size_t i = k.count; i-- > 0;) {  // the last kept first
    if (k.bytes[i] != bytes) continue;
    void* block = k.p[i];
    --k.count, k.total -= bytes;
    k.p[i] = k.p[k.count], k.bytes[i] = k.bytes[k.count];
    return block;
  }
  return nullptr;
}

void keepOrFreeBlock(void* p, std::size_t bytes) noexcept {
  Kept& k = t_kept;
  if (!k.ended && bytes >= kKeptMinBytes && bytes <= kKeptMaxBytes && k.count < kKeptBlocks && k.total + bytes <= kKeptTotalBytes) {
    static thread_local Reaper reaper;  // its destructor registered now, with the thread's first kept block
    (void)reaper;
    k.p[k.count] = p, k.bytes[k.count] = bytes;
    ++k.count, k.total += bytes;
    return;
  }
  ::operator delete(p);
}

std::size_t keptBlocks() noexcept { return t_kept.count; }
std::size_t keptBytes() noexcept { return t_kept.total; }

void scribbleKeptBlocks(unsigned char byte) noexcept {
  for (std::size_t i = 0; i < t_kept.count; ++i) std::memset(t_kept.p[i], byte, t_kept.bytes[i]);
}

}  // namespace hexo::detail
