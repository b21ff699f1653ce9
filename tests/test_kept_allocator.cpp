// The threads' kept blocks (src/kept_allocator.hpp): what is kept and for whom, and that a kept
// block's old contents never reach the motion fit's results.
#include "kept_allocator.hpp"

#include "shipped.hpp"

#include <hexo/gait.hpp>
#include <hexo/motion_fit.hpp>

#include <catch2/catch.hpp>

#include <thread>
#include <vector>

using namespace hexo;
using detail::KeptAllocator;

namespace {
using Kept = std::vector<double, KeptAllocator<double>>;
}  // namespace

TEST_CASE("a freed block of a size is given to the next allocation of that size on the same thread", "[kept]") {
  std::thread([] {  // a thread of its own: nothing kept at its start
    const std::size_t n = (64 << 10) / sizeof(double);  // 64 KB
    REQUIRE(detail::keptBlocks() == 0);
    const double* first = nullptr;
    {
      Kept a(n, 1.0);
      first = a.data();
    }
    CHECK(detail::keptBlocks() == 1);
    CHECK(detail::keptBytes() == n * sizeof(double));
    {
      Kept b(n, 2.0);  // the same size: the kept block
      CHECK(b.data() == first);
      CHECK(detail::keptBlocks() == 0);
      Kept c(n + 1, 3.0);  // another size: a new one
      CHECK(c.data() != first);
    }
    CHECK(detail::keptBlocks() == 2);
    // on another thread nothing of this one's is kept
    std::size_t other = 99;
    std::thread([&] { other = detail::keptBlocks(); }).join();
    CHECK(other == 0);
  }).join();
}

TEST_CASE("what a thread keeps stays within its limits", "[kept]") {
  std::thread([] {
    {  // beyond the largest kept size, and below the smallest: freed
      Kept big(detail::kKeptMaxBytes / sizeof(double) + 1), small(8);
    }
    CHECK(detail::keptBlocks() == 0);
    {  // many blocks at once: at most kKeptBlocks kept, at most kKeptTotalBytes
      std::vector<Kept> many;
      for (int i = 0; i < 20; ++i) many.emplace_back((128 << 10) / sizeof(double) + static_cast<std::size_t>(i));
    }
    CHECK(detail::keptBlocks() <= detail::kKeptBlocks);
    CHECK(detail::keptBlocks() > 0);
    CHECK(detail::keptBytes() <= detail::kKeptTotalBytes);
    {
      std::vector<Kept> many;
      for (int i = 0; i < 20; ++i) many.emplace_back((700 << 10) / sizeof(double) + static_cast<std::size_t>(i));
    }
    CHECK(detail::keptBytes() <= detail::kKeptTotalBytes);
  }).join();
}

TEST_CASE("the motion fit gives the same bits with its arrays kept from an earlier fit, whatever they hold", "[kept][fit]") {
  // The fit's normal equations, the recording's table and the banded solve's factors come from
  // the thread's kept blocks on a second fit of the same gait: blocks filled with 0xff bytes
  // (NaN as doubles) between the fits must not change a bit. On a thread of its own, so that the
  // first fit finds nothing kept.
  std::thread([] {
    const System& sys = test::shipped();
    const Gait gait = defaultGait(1000);
    GaitOptions o;
    o.threads = o.fit.threads = 1;  // every block freed on this thread
    const GaitKinematics a = gaitKinematics(sys, gait, o);
    REQUIRE(a.fit.converged);
    REQUIRE(detail::keptBlocks() > 0);  // the fit's arrays were kept
    detail::scribbleKeptBlocks(0xff);
    const GaitKinematics b = gaitKinematics(sys, gait, o);
    CHECK(b.fit.converged);
    CHECK(a.fit.iterations == b.fit.iterations);
    CHECK(a.fit.cost == b.fit.cost);
    CHECK(a.q_h == b.q_h);
    CHECK(a.qd_h == b.qd_h);
    CHECK(a.qdd_h == b.qdd_h);
  }).join();
}
