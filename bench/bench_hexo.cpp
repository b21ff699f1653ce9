// Timings of the hot paths (Google Benchmark; never part of ctest). Run:
//   ./build/bench/hexo_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/rnea.hpp>
#include <hexo/verify.hpp>

#include <benchmark/benchmark.h>

#include <random>

namespace {
using namespace hexo;

const System& shipped() {
  static const System sys = loadSystem(defaultModelPath());
  return sys;
}

/// Random states, made before timing.
struct States {
  std::vector<VecX<double>> q, v, a;
  explicit States(int nv, int n = 64) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int k = 0; k < n; ++k) {
      VecX<double> x(nv), y(nv), z(nv);
      for (int i = 0; i < nv; ++i) x[i] = 0.5 * u(rng), y[i] = 2 * u(rng), z[i] = 10 * u(rng);
      q.push_back(x), v.push_back(y), a.push_back(z);
    }
  }
};

/// The same model with its root welded to the world (upper body held still): q holds the six leg joints.
Model fixedBase(const Model& m) {
  std::vector<Body> b = m.bodies();
  b[0].joint = JointType::Fixed;
  return Model(std::move(b), m.name() + " (fixed base)", m.gravity());
}

/// Newton-Euler calls on each of `models` in turn (each its own workspace), on random states.
void runRnea(benchmark::State& st, const std::vector<const Model*>& models) {
  std::vector<Workspace<double>> ws;
  for (const Model* m : models) ws.emplace_back(*m);
  const States s(models.front()->nv());
  size_t k = 0;
  for (auto _ : st) {
    for (size_t i = 0; i < models.size(); ++i) benchmark::DoNotOptimize(rnea<double>(*models[i], ws[i], s.q[k], s.v[k], s.a[k]).data());
    k = (k + 1) % s.q.size();
  }
}

// One Newton-Euler call on one 7-link model (the wearer), floating base.
void BM_RneaHuman(benchmark::State& st) { runRnea(st, {&shipped().human}); }
BENCHMARK(BM_RneaHuman);

// Both models: the full human-exo Newton-Euler (two recursions).
void BM_RneaHumanExo(benchmark::State& st) { runRnea(st, {&shipped().human, &shipped().exo}); }
BENCHMARK(BM_RneaHumanExo);

// One Newton-Euler call on the wearer's model with a fixed base.
void BM_RneaHumanFixed(benchmark::State& st) {
  const Model h = fixedBase(shipped().human);
  runRnea(st, {&h});
}
BENCHMARK(BM_RneaHumanFixed);

// Both models with fixed bases.
void BM_RneaHumanExoFixed(benchmark::State& st) {
  const Model h = fixedBase(shipped().human), e = fixedBase(shipped().exo);
  runRnea(st, {&h, &e});
}
BENCHMARK(BM_RneaHumanExoFixed);

// One inverse-dynamics sample: kinematics of both, straps, ground-reaction split, two backward passes each.
void BM_IdSample(benchmark::State& st) {
  const System& sys = shipped();
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(1000));
  InverseDynamics id(sys);
  IdSample out = id.makeSample();
  int k = 0;
  for (auto _ : st) {
    id.compute(kin.q_h.row(k).transpose(), kin.qd_h.row(k).transpose(), kin.qdd_h.row(k).transpose(), kin.q_e.row(k).transpose(),
               kin.qd_e.row(k).transpose(), kin.qdd_e.row(k).transpose(), kin.support[static_cast<size_t>(k)], out);
    benchmark::DoNotOptimize(out.tau_h.data());
    k = (k + 1) % 1000;
  }
}
BENCHMARK(BM_IdSample);

// Inverse dynamics over one cycle of N samples, derivatives (splines, base path) included.
void BM_IdCycle(benchmark::State& st) {
  const System& sys = shipped();
  const Gait gait = defaultGait(static_cast<int>(st.range(0)));
  for (auto _ : st) {
    const GaitKinematics kin = gaitKinematics(sys, gait);
    const IdResult r = inverseDynamics(sys, kin);
    benchmark::DoNotOptimize(r.samples.data());
  }
  st.SetComplexityN(st.range(0));
}
BENCHMARK(BM_IdCycle)->Arg(250)->Arg(1000)->Arg(4000)->Unit(benchmark::kMillisecond)->Complexity();

// The same without the motion fit (GaitOptions::fit off: the recorded angles on the rolling base
// path): the difference to BM_IdCycle is the fit's cost.
void BM_IdCycleUnfitted(benchmark::State& st) {
  const System& sys = shipped();
  const Gait gait = defaultGait(static_cast<int>(st.range(0)));
  GaitOptions o;
  o.fit.mode = MotionFitOptions::Mode::Off;
  for (auto _ : st) {
    const GaitKinematics kin = gaitKinematics(sys, gait, o);
    const IdResult r = inverseDynamics(sys, kin);
    benchmark::DoNotOptimize(r.samples.data());
  }
}
BENCHMARK(BM_IdCycleUnfitted)->Arg(250)->Arg(1000)->Arg(4000)->Unit(benchmark::kMillisecond);

// How the cost grows with the number of straps: the shipped four, none, and the four repeated
// (8 and 16; a repeated strap is a stiffer one, which does not change the work per strap).
void BM_IdCycleStraps(benchmark::State& st) {
  System sys = shipped();
  const std::vector<Strap> four = sys.straps;
  sys.straps.clear();
  for (int k = 0; k < st.range(0); ++k) sys.straps.push_back(four[static_cast<size_t>(k) % four.size()]);
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(1000));
  for (auto _ : st) {
    const IdResult r = inverseDynamics(sys, kin);
    benchmark::DoNotOptimize(r.samples.data());
  }
}
BENCHMARK(BM_IdCycleStraps)->Arg(0)->Arg(4)->Arg(8)->Arg(16)->Unit(benchmark::kMillisecond);

// How the cost grows with the number of cycles in a recording: the default cycle repeated N
// times as a plain (non-periodic) recording of 1000 samples per cycle, contacts from the events.
void BM_IdRecordingCycles(benchmark::State& st) {
  const System& sys = shipped();
  const Gait one = defaultGait(1000);
  const int cycles = static_cast<int>(st.range(0)), n = 1000 * cycles;
  Gait g;
  g.name = "repeated default cycle";
  g.t.resize(static_cast<size_t>(n));
  g.angles.resize(n, kNumAngles);
  g.contact.resize(static_cast<size_t>(n));
  const GaitKinematics kin1 = gaitKinematics(sys, one);
  for (int k = 0; k < n; ++k) {
    g.t[static_cast<size_t>(k)] = one.period * k / 1000.0;
    g.angles.row(k) = one.angles.row(k % 1000);
    g.contact[static_cast<size_t>(k)] = kin1.support[static_cast<size_t>(k % 1000)].contact;
  }
  for (auto _ : st) {
    const GaitKinematics kin = gaitKinematics(sys, g);
    const IdResult r = inverseDynamics(sys, kin);
    benchmark::DoNotOptimize(r.samples.data());
  }
  st.SetComplexityN(n);
}
BENCHMARK(BM_IdRecordingCycles)->Arg(1)->Arg(2)->Arg(4)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);

// One whole verification (reference, Newton-Euler, replay of the exo) of one cycle.
void BM_VerifyExo(benchmark::State& st) {
  const System& sys = shipped();
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(static_cast<int>(st.range(0))));
  VerifyOptions o;
  for (auto& j : o.replay_torque[0]) j = false;
  for (auto _ : st) {
    const VerifyResult r = verify(sys, kin, o);
    benchmark::DoNotOptimize(r.max_abs_error_deg);
  }
}
BENCHMARK(BM_VerifyExo)->Arg(100)->Arg(250)->Arg(1000)->Unit(benchmark::kMillisecond)->Iterations(3);

// The same with wearer and exo torque-driven (the default scenario, `hexo verify`).
void BM_VerifyBoth(benchmark::State& st) {
  const System& sys = shipped();
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(static_cast<int>(st.range(0))));
  for (auto _ : st) {
    const VerifyResult r = verify(sys, kin, VerifyOptions{});
    benchmark::DoNotOptimize(r.max_abs_error_deg);
  }
}
BENCHMARK(BM_VerifyBoth)->Arg(100)->Arg(250)->Arg(1000)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
