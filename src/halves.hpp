// Work over a range of independent samples split in two halves, the second offered to the side thread.
#pragma once

#include "side_worker.hpp"

namespace hexo::detail {

/// part(0, first, last) over the samples [0, n), or with two threads part(0, ...) over the first
/// half here and part(1, ...) over the second offered to the process's side thread (SideTask: it
/// runs there when the side thread is free to begin it at once, else here after the first half);
/// what either threw is rethrown. Below kMinSamples a handover costs more than it saves. Each part
/// must write only its own samples' results (and its own scratch: the part index says which).
template <class Part>
void overHalves(int n, int threads, Part&& part) {
  constexpr int kMinSamples = 64;
  if (threads < 2 || n < kMinSamples) {
    part(0, 0, n);
    return;
  }
  const int cut = n / 2;
  auto second = [&] { part(1, cut, n); };
  SideTask side(second, true);
  part(0, 0, cut);
  side.finish();
}

}  // namespace hexo::detail
