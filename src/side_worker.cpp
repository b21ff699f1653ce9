// The process's one side thread (side_worker.hpp).
#include "side_worker.hpp"

#include <atomic>
#include <chrono>
#include <exception>
#include <thread>

namespace hexo::detail {
namespace {

/// Until `a` holds a value other than `old` (changed) or equal to `target`: spinning for up to
/// kSpin, then sleeping. The spin is for the handovers of one call, which follow each other within
/// a few hundred microseconds (a futex's wake-up took 25-40 us each way on the 2-core test machine,
/// docs/motion_fit.md, "Two threads"); the yields give the core to whatever else the machine runs.
constexpr auto kSpin = std::chrono::microseconds(500);
template <class Done>
void await(const std::atomic<unsigned>& a, Done done) {
  const auto until = std::chrono::steady_clock::now() + kSpin;
  for (int i = 0;; ++i) {
    const unsigned v = a.load(std::memory_order_acquire);
    if (done(v)) return;
    if (i % 64 != 63) continue;
    if (std::chrono::steady_clock::now() > until) {
      for (unsigned w = a.load(std::memory_order_acquire); !done(w); w = a.load(std::memory_order_acquire))
        a.wait(w, std::memory_order_acquire);
      return;
    }
    std::this_thread::yield();
  }
}

/// The offer's state: kIdle (none, or its owner has it back), kOffered (the side thread may take
/// it), kTaken (the side thread runs it), kDone (it ran; its owner reads the error and sets kIdle).
enum : unsigned { kIdle, kOffered, kTaken, kDone };

struct Worker {
  std::atomic<bool> held{false};    // an offer is out: its owner's until withdraw()
  std::atomic<unsigned> state{kIdle};
  std::atomic<unsigned> posted{0};  // offers made, for the side thread to wake on
  void (*run)(void*) = nullptr;     // the offer's work: written before kOffered, read after taking it
  void* work = nullptr;
  std::exception_ptr error;         // what the work threw on the side thread
  std::thread thread;

  Worker() : thread([this] { loop(); }) {}
  void loop() {
    for (unsigned seen = 0;;) {
      await(posted, [&](unsigned v) { return v != seen; });
      seen = posted.load(std::memory_order_acquire);
      unsigned offered = kOffered;
      if (!state.compare_exchange_strong(offered, kTaken, std::memory_order_acq_rel)) continue;  // taken back already
      try {
        run(work);
      } catch (...) {
        error = std::current_exception();
      }
      state.store(kDone, std::memory_order_release);
      state.notify_all();
    }
  }
};

/// Made at the first offer and never destroyed: the thread sleeps when there is nothing to do and
/// ends with the process (a child of fork() has the object without the thread: its offers are
/// never taken, and their owners run them). Null when no thread could be started: then no offer
/// is made, and every owner runs its work itself.
Worker* worker() {
  static Worker* const w = []() -> Worker* {
    try {
      return new Worker;
    } catch (const std::exception&) {  // std::system_error (no more threads), std::bad_alloc
      return nullptr;
    }
  }();
  return w;
}

}  // namespace

bool SideTask::offerToSide(Run run, void* work) {
  Worker* side = worker();
  if (!side) return false;
  Worker& w = *side;
  if (w.held.exchange(true, std::memory_order_acquire)) return false;  // another offer is out
  w.run = run, w.work = work, w.error = nullptr;
  w.state.store(kOffered, std::memory_order_release);
  w.posted.fetch_add(1, std::memory_order_release);
  w.posted.notify_one();
  return true;
}

bool SideTask::withdraw(bool rethrow) {
  Worker& w = *worker();  // an offer was made, so there is one
  unsigned offered = kOffered;
  const bool ran = !w.state.compare_exchange_strong(offered, kIdle, std::memory_order_acq_rel);
  if (ran) {
    await(w.state, [](unsigned v) { return v == kDone; });
    w.state.store(kIdle, std::memory_order_relaxed);
  }
  std::exception_ptr error = std::exchange(w.error, nullptr);
  w.held.store(false, std::memory_order_release);
  if (rethrow && error) std::rethrow_exception(error);
  return ran;
}

}  // namespace hexo::detail
