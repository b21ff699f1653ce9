// The process's one side thread: the second of two pieces of work, taken by whichever thread is
// free for it first (docs/performance.md, "One side thread, taken by whoever is free").
#pragma once

#include <exception>
#include <type_traits>
#include <utility>

namespace hexo::detail {

/// A piece of work offered to the process's side thread, for this thread to take back when the
/// side thread has not begun it by the time finish() is called: the side thread only ever takes
/// work it can start on at once, and nobody waits for a thread that was not running (on a machine
/// whose cores are all busy, a woken or new thread can wait milliseconds for its turn: the samples'
/// halves on two threads then took ten times one thread's time, measured). Whichever thread runs
/// it, it is the same call, so the results do not depend on who ran it.
///
/// One offer at a time in the process: an offer made while the side thread holds another one is
/// not made, and finish() runs the work here. Not made either with `offer` false.
class SideTask {
 public:
  template <class F>
  SideTask(F& work, bool offer) : work_(&work), run_(&call<F>) {
    static_assert(std::is_invocable_v<F&>);
    if (offer) offered_ = offerToSide(run_, work_);
  }
  SideTask(const SideTask&) = delete;
  SideTask& operator=(const SideTask&) = delete;
  /// Without finish() (the owner's own work threw): the work is taken back unrun, or waited for if
  /// the side thread has begun it, so that nothing runs on after what it uses is gone.
  ~SideTask() {
    if (!done_ && offered_) withdraw(false);
  }
  /// Returns when the work has run: here, now, unless the side thread had begun it, which is then
  /// waited for. Rethrows what it threw.
  void finish() {
    done_ = true;
    if (offered_ && withdraw(true)) return;  // the side thread ran it
    run_(work_);
  }

 private:
  template <class F>
  static void call(void* f) {
    (*static_cast<F*>(f))();
  }
  using Run = void (*)(void*);
  /// Whether the side thread took the offer (it was free); it then starts the work when it can.
  static bool offerToSide(Run run, void* work);
  /// Ends the offer: true when the side thread had begun the work (then waited for, and what it
  /// threw rethrown when `rethrow`), false when it is taken back unrun.
  static bool withdraw(bool rethrow);

  void* work_;
  Run run_;
  bool offered_ = false, done_ = false;
};

}  // namespace hexo::detail
