// What the benchmark files share: the shipped model and random states made before timing.
#pragma once

#include <hexo/model.hpp>
#include <hexo/system.hpp>

#include <random>
#include <vector>

namespace hexo_bench {

inline const hexo::System& shipped() {
  static const hexo::System sys = hexo::loadSystem(hexo::defaultModelPath());
  return sys;
}

/// Random states (q in [-0.5, 0.5], qd in [-2, 2], qdd in [-10, 10]), made before timing.
struct States {
  std::vector<hexo::VecX<double>> q, v, a;
  explicit States(int nv, int n = 64) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int k = 0; k < n; ++k) {
      hexo::VecX<double> x(nv), y(nv), z(nv);
      for (int i = 0; i < nv; ++i) x[i] = 0.5 * u(rng), y[i] = 2 * u(rng), z[i] = 10 * u(rng);
      q.push_back(x), v.push_back(y), a.push_back(z);
    }
  }
};

#if HEXO_BENCH_PINOCCHIO
/// The largest difference between hexo's and Pinocchio's torques over BM_PinocchioRneaHumanExo's
/// states (N, N m; bench/pinocchio_side.cpp).
double pinocchioMaxTorqueDiff();
#endif

}  // namespace hexo_bench
