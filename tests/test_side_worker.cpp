// The process's side thread (src/side_worker.hpp) and the samples' halves on it (src/halves.hpp):
// each half runs once, on one thread or the other, what it throws reaches the caller, and nothing
// runs on after the call returns, whoever took the second half.
#include "halves.hpp"

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

using namespace hexo;
using namespace std::chrono_literals;

namespace {
/// overHalves over n samples, each sample's count raised by its part; the thread of part 1.
std::thread::id countHalves(std::vector<int>& count, int threads, std::chrono::microseconds first_takes = 0us) {
  std::thread::id second;
  detail::overHalves(static_cast<int>(count.size()), threads, [&](int part, int first, int last) {
    if (part == 0) std::this_thread::sleep_for(first_takes);
    else second = std::this_thread::get_id();
    for (int k = first; k < last; ++k) ++count[static_cast<size_t>(k)];
  });
  return second;
}
}  // namespace

TEST_CASE("the samples' halves: each sample once, the second half on the side thread when it is free") {
  const std::thread::id here = std::this_thread::get_id();
  int on_side = 0;
  for (int round = 0; round < 50; ++round) {
    std::vector<int> count(1000, 0);
    // the first half takes 2 ms: time for the side thread to take the second at once
    if (countHalves(count, 2, 2000us) != here) ++on_side;
    for (int c : count) REQUIRE(c == 1);
  }
  CHECK(on_side > 0);  // the side thread exists and takes work (every round, on a machine with a free core)
  // one thread, and fewer samples than a handover is worth: one part over all samples, here
  for (int n : {1000, 10}) {
    std::vector<int> count(static_cast<size_t>(n), 0);
    CHECK(countHalves(count, n == 10 ? 2 : 1) == std::thread::id());  // no part 1
    for (int c : count) REQUIRE(c == 1);
  }
}

TEST_CASE("the samples' halves: with the side thread held by another call, both halves run here") {
  // another thread's call whose second half runs on the side thread until we release it (its
  // first half waits for that, up to 10 s: the side thread takes an offer once it runs)
  std::atomic<bool> second_running{false}, release{false};
  std::thread::id other_second;
  std::thread other([&] {
    detail::overHalves(1000, 2, [&](int part, int, int) {
      if (part == 0) {
        for (int i = 0; i < 100000 && !second_running; ++i) std::this_thread::sleep_for(100us);
        return;
      }
      other_second = std::this_thread::get_id();
      second_running = true;
      while (!release) std::this_thread::sleep_for(100us);
    });
  });
  while (!second_running) std::this_thread::sleep_for(100us);
  if (other_second == other.get_id()) {  // the side thread did not take it within 10 s: say so
    release = true;
    other.join();
    FAIL("the side thread did not take the other call's second half");
  }
  std::vector<int> count(1000, 0);
  const std::thread::id second = countHalves(count, 2);
  release = true;
  other.join();
  CHECK(second == std::this_thread::get_id());
  for (int c : count) REQUIRE(c == 1);
}

TEST_CASE("the samples' halves: an offer the side thread never takes is taken back (a forked child, which has no side thread)") {
  {  // the side thread made in this process first
    std::vector<int> count(1000, 0);
    countHalves(count, 2);
  }
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    // the offer is made (the side thread's object says it is free) but nobody takes it: the
    // caller takes it back after its own half and runs it; exit 0 when each sample ran once, here
    std::vector<int> count(1000, 0);
    const bool here = countHalves(count, 2) == std::this_thread::get_id();
    bool once = true;
    for (int c : count) once = once && c == 1;
    _exit(here && once ? 0 : 1);
  }
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
}

TEST_CASE("the samples' halves: what either half throws reaches the caller, and nothing runs on after it") {
  for (int round = 0; round < 20; ++round) {
    // the second half throws, on the side thread (the first half gives it 1 ms to begin) or here
    CHECK_THROWS_WITH(detail::overHalves(1000, 2,
                                         [&](int part, int, int) {
                                           if (part == 0) std::this_thread::sleep_for(1ms);
                                           else throw std::runtime_error("second half");
                                         }),
                      "second half");
    // the first half throws while the second may be running on the side thread: the call returns
    // only when that one is done (or was taken back unrun)
    std::atomic<bool> started{false}, finished{false};
    CHECK_THROWS_WITH(detail::overHalves(1000, 2,
                                         [&](int part, int, int) {
                                           if (part == 0) {
                                             std::this_thread::sleep_for(500us);
                                             throw std::runtime_error("first half");
                                           }
                                           started = true;
                                           std::this_thread::sleep_for(3ms);
                                           finished = true;
                                         }),
                      "first half");
    CHECK(started == finished);
  }
}

TEST_CASE("the samples' halves: calls from several threads at once each get their own samples, once") {
  std::vector<std::thread> callers;
  std::atomic<int> wrong{0};
  for (int c = 0; c < 4; ++c)
    callers.emplace_back([&, c] {
      for (int round = 0; round < 200; ++round) {
        std::vector<int> count(100 + 50 * c + round, 0);
        countHalves(count, 2);
        for (int v : count) wrong += v != 1;
      }
    });
  for (std::thread& t : callers) t.join();
  CHECK(wrong == 0);
}
