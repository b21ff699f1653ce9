// Work over a range of independent samples split in two halves, the second on a thread of its own.
#pragma once

#include <exception>
#include <thread>

namespace hexo::detail {

/// part(0, first, last) over the samples [0, n), or with two threads part(0, ...) over the first
/// half here and part(1, ...) over the second on a thread of its own; what either threw is
/// rethrown. Below kMinSamples a thread costs more than it saves. Each part must write only its
/// own samples' results (and its own scratch: the part index says which).
template <class Part>
void overHalves(int n, int threads, Part&& part) {
  constexpr int kMinSamples = 64;
  if (threads < 2 || n < kMinSamples) {
    part(0, 0, n);
    return;
  }
  const int cut = n / 2;
  std::exception_ptr error;
  std::thread side([&] {
    try {
      part(1, cut, n);
    } catch (...) {
      error = std::current_exception();
    }
  });
  try {
    part(0, 0, cut);
  } catch (...) {
    side.join();
    throw;
  }
  side.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace hexo::detail
