// hexo sweep's throughput: cases per second of an inverse-dynamics sweep on 1 and 2 threads
// (docs/design_studies.md, "Speed"). Each iteration runs the same 8 cases (strap stiffness x exo mode)
// of the default gait at 250 samples, without the motion fit and with it; and a verifying sweep
// (--verify) of 4 cases (exo delay 0, 5, 10, 15 ms) at 250 samples without the fit.
#include "sweep.hpp"

#include <benchmark/benchmark.h>

#include <cstddef>
#include <numeric>
#include <string>
#include <vector>

namespace {
void sweepCases(benchmark::State& state, const std::vector<std::string>& fixed, bool verify = false) {
  hexo::cli::Sweep s;
  if (verify) {
    s.params.push_back(hexo::cli::parseVary("exo-delay=0:0.015:4"));
  } else {
    s.params.push_back(hexo::cli::parseVary("strap-stiffness=1000:4000:4"));
    s.params.push_back(hexo::cli::parseVary("exo-mode=kinematic,passive"));
  }
  s.fixed = fixed;
  s.verify = verify;
  std::vector<std::size_t> cases(s.cases());
  std::iota(cases.begin(), cases.end(), std::size_t{0});
  const auto threads = static_cast<unsigned>(state.range(0));
  std::size_t bad = 0;
  for (auto _ : state)
    hexo::cli::runSweepCases(s, cases, threads, [&](std::size_t, const std::string& row) { bad += row.find(",ok,") == std::string::npos; });
  if (bad) state.SkipWithError("a case failed");
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * cases.size()));  // items/s = cases per second
}
void BM_SweepIdNoFit(benchmark::State& state) { sweepCases(state, {"--samples", "250", "--fit", "none"}); }
void BM_SweepIdFit(benchmark::State& state) { sweepCases(state, {"--samples", "250"}); }
void BM_SweepVerify(benchmark::State& state) { sweepCases(state, {"--samples", "250", "--fit", "none"}, true); }
}  // namespace

BENCHMARK(BM_SweepIdNoFit)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SweepIdFit)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SweepVerify)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
