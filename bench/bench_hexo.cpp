// Timings of the hot paths (Google Benchmark; never part of ctest). Run:
//   ./build/bench/hexo_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <hexo/gait.hpp>
#include <hexo/io.hpp>
#include <hexo/motion_fit.hpp>
#include <hexo/signal.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/rnea.hpp>
#include <hexo/rnea_batch.hpp>
#include <hexo/verify.hpp>

#include <hexo/plot.hpp>
#include <hexo/render.hpp>
#if HEXO_BENCH_FIGURES
#include "figures.hpp"
#endif

#include <benchmark/benchmark.h>

#include "bench_common.hpp"

#include <atomic>
#include <filesystem>
#include <thread>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace {
using namespace hexo;
using hexo_bench::shipped;
using hexo_bench::States;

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

// Both models as BM_RneaHumanExo (the same states), W samples a pass through the batch recursion
// (include/hexo/rnea_batch.hpp); ns_per_sample is the time of a pass over W.
template <int W> void BM_RneaHumanExoBatch(benchmark::State& st) {
  const System& sys = shipped();
  RneaBatch<W> bh(sys.human), be(sys.exo);
  const States s(sys.human.nv());
  const int nb = static_cast<int>(s.q.size()) / W, nv = sys.human.nv();
  std::vector<Eigen::MatrixXd> q(static_cast<size_t>(nb), Eigen::MatrixXd(nv, W)), v = q, a = q;
  for (int b = 0; b < nb; ++b)
    for (int k = 0; k < W; ++k) {
      const auto i = static_cast<size_t>(b * W + k), bi = static_cast<size_t>(b);
      q[bi].col(k) = s.q[i], v[bi].col(k) = s.v[i], a[bi].col(k) = s.a[i];
    }
  Eigen::MatrixXd th(nv, W), te(nv, W);
  size_t b = 0;
  for (auto _ : st) {
    bh.compute(q[b], v[b], a[b], th);
    be.compute(q[b], v[b], a[b], te);
    benchmark::DoNotOptimize(th.data());
    benchmark::DoNotOptimize(te.data());
    b = (b + 1) % q.size();
  }
  st.counters["ns_per_sample"] = benchmark::Counter(W, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK_TEMPLATE(BM_RneaHumanExoBatch, 2);
BENCHMARK_TEMPLATE(BM_RneaHumanExoBatch, 4);

// The same states in the tables' layout of a cycle (GaitKinematics: a sample a row, column-major),
// W rows a pass (RneaBatch::computeRows): each lane's pack one copy, no transposition.
template <int W> void BM_RneaHumanExoBatchRows(benchmark::State& st) {
  const System& sys = shipped();
  RneaBatch<W> bh(sys.human), be(sys.exo);
  const States s(sys.human.nv());
  const auto n = static_cast<Eigen::Index>(s.q.size()) / W * W;
  const int nv = sys.human.nv();
  Eigen::MatrixXd q(n, nv), v(n, nv), a(n, nv), th(n, nv), te(n, nv);
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto i = static_cast<size_t>(k);
    q.row(k) = s.q[i].transpose(), v.row(k) = s.v[i].transpose(), a.row(k) = s.a[i].transpose();
  }
  Eigen::Index first = 0;
  for (auto _ : st) {
    bh.computeRows(q, v, a, first, W, th);
    be.computeRows(q, v, a, first, W, te);
    benchmark::DoNotOptimize(th.data());
    benchmark::DoNotOptimize(te.data());
    first = (first + W) % n;
  }
  st.counters["ns_per_sample"] = benchmark::Counter(W, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK_TEMPLATE(BM_RneaHumanExoBatchRows, 4);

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
// (wall times, the CPU column the whole process's: the motion fit makes its rows on two threads)
BENCHMARK(BM_IdCycle)->Arg(250)->Arg(1000)->Arg(4000)->Unit(benchmark::kMillisecond)->Complexity()->UseRealTime()->MeasureProcessCPUTime();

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
// (wall times: inverseDynamics runs the samples' halves on two threads, IdOptions::threads)
BENCHMARK(BM_IdCycleUnfitted)->Arg(250)->Arg(1000)->Arg(4000)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

// The same cycle (fitted, 1000 samples) while the machine's two cores are busy with other work:
// two threads of this process spin all through it, so the cycle's threads share the cores with
// them. range(0) threads for the fit, the kinematics and the inverse dynamics (the options' 2, or
// 1). Wall times. What it shows: a second half handed to a thread that is not running, and then
// waited for, costs whole scheduler slices (docs/performance.md, "One side thread").
void BM_IdCycleBusyMachine(benchmark::State& st) {
  const System& sys = shipped();
  const Gait gait = defaultGait(1000);
  const int threads = static_cast<int>(st.range(0));
  GaitOptions g;
  g.threads = g.fit.threads = threads;
  IdOptions o;
  o.threads = threads;
  std::atomic<bool> stop{false};
  std::vector<std::thread> busy;
  for (int i = 0; i < 2; ++i)
    busy.emplace_back([&] {
      volatile double x = 1;
      while (!stop.load(std::memory_order_relaxed)) x = x * 1.0000001;
    });
  for (auto _ : st) {
    const GaitKinematics kin = gaitKinematics(sys, gait, g);
    const IdResult r = inverseDynamics(sys, kin, o);
    benchmark::DoNotOptimize(r.samples.data());
  }
  stop = true;
  for (std::thread& t : busy) t.join();
}
BENCHMARK(BM_IdCycleBusyMachine)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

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
BENCHMARK(BM_IdCycleStraps)->Arg(0)->Arg(4)->Arg(8)->Arg(16)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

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
BENCHMARK(BM_IdRecordingCycles)->Arg(1)->Arg(2)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN)->UseRealTime()
    ->MeasureProcessCPUTime();

// ---- the stages of a cycle, one at a time (1000 samples of the default gait), so that the costliest
// is visible: read (a gait CSV), splines (the seven angle splines, evaluated at the samples),
// kinematics unfitted (the splines, the contacts and the base path: gaitKinematics without the fit),
// fit (the motion fit alone, on that input), recursion (both models' two passes at every sample, no
// external force), inverse dynamics without straps (the recursion and the ground split) and with
// the shipped four (BM_IdCycleStraps/4). The split costs the difference of the last but one and
// the recursion; the straps, the difference of the last two.
std::filesystem::path defaultGaitCsv() {
  static const std::filesystem::path file = [] {
    const Gait g = defaultGait(1000);
    const auto f = std::filesystem::temp_directory_path() / "hexo_bench_default_gait.csv";
    std::string text = "time";
    for (const char* name : kAngleNames) text += std::string(",") + name + "_rad";
    text += "\n";
    char buf[64];
    for (size_t k = 0; k < g.t.size(); ++k) {
      std::snprintf(buf, sizeof buf, "%.17g", g.t[k]);
      text += buf;
      for (int c = 0; c < kNumAngles; ++c) std::snprintf(buf, sizeof buf, ",%.17g", g.angles(static_cast<Eigen::Index>(k), c)), text += buf;
      text += "\n";
    }
    writeFileAtomic(f, text);
    return f;
  }();
  return file;
}

void BM_StageRead(benchmark::State& st) {
  const std::string file = defaultGaitCsv().string();
  for (auto _ : st) benchmark::DoNotOptimize(readGaitCsv(file).angles.data());
}
BENCHMARK(BM_StageRead)->Unit(benchmark::kMillisecond);

void BM_StageSplines(benchmark::State& st) {
  const Gait g = defaultGait(1000);
  const auto n = static_cast<Eigen::Index>(g.t.size());
  Eigen::MatrixXd out(n, 3 * kNumAngles);
  for (auto _ : st) {
    std::vector<std::vector<double>> ys(kNumAngles, std::vector<double>(g.t.size()));
    for (int c = 0; c < kNumAngles; ++c)
      for (Eigen::Index k = 0; k < n; ++k) ys[static_cast<size_t>(c)][static_cast<size_t>(k)] = g.angles(k, c);
    const std::vector<CubicSpline> sp = sampledSplines(g.t, std::move(ys), g.period, std::vector<std::string>(kNumAngles, "angle"));
    for (Eigen::Index k = 0; k < n; ++k)
      for (int c = 0; c < kNumAngles; ++c) sp[static_cast<size_t>(c)].eval3AtKnot(static_cast<size_t>(k), out(k, 3 * c), out(k, 3 * c + 1), out(k, 3 * c + 2));
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_StageSplines)->Unit(benchmark::kMillisecond);

GaitOptions unfitted() {
  GaitOptions o;
  o.fit.mode = MotionFitOptions::Mode::Off;
  return o;
}

void BM_StageKinematicsUnfitted(benchmark::State& st) {
  const Gait g = defaultGait(1000);
  for (auto _ : st) benchmark::DoNotOptimize(gaitKinematics(shipped(), g, unfitted()).q_h.data());
}
// (wall times: the tables' halves and the rolling base path on two threads, GaitOptions::threads)
BENCHMARK(BM_StageKinematicsUnfitted)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

// the fit's input as gaitKinematics makes it (src/gait.cpp, step 3); range(1): its threads (the
// default 2, MotionFitOptions::threads): wall times, the CPU column the whole process's
void BM_StageFit(benchmark::State& st) {
  const Gait g = defaultGait(static_cast<int>(st.range(0)));
  const GaitKinematics kin = gaitKinematics(shipped(), g, unfitted());
  std::vector<std::array<bool, 2>> contact;
  for (const SupportState& s : kin.support) contact.push_back(s.contact);
  const MotionFitInput in{g.t, kin.period, kin.q_h, kin.qd_h, kin.qdd_h, g.has_base, contact};
  MotionFitOptions fo;
  fo.blend = GaitOptions{}.rolling_blend;
  fo.threads = static_cast<int>(st.range(1));
  int iterations = 0;
  for (auto _ : st) {
    const MotionFitResult r = fitMotion(shipped(), in, fo);
    iterations = r.report.iterations;
    benchmark::DoNotOptimize(r.q.data());
  }
  st.counters["gauss_newton_iterations"] = iterations;
}
BENCHMARK(BM_StageFit)->ArgNames({"samples", "threads"})->Args({250, 2})->Args({1000, 2})->Args({4000, 2})->Args({1000, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

// The motion fit's correction at 1000 times of a 20-interval periodic spline: one evaluation of the
// quintic B-spline basis (src/motion_fit.cpp, blend) and 54 products per call, the cost the fit pays
// each time it evaluates a sample's basis (docs/performance.md, "The motion fit after the memory change").
void BM_MotionCorrectionApply(benchmark::State& st) {
  const int segments = 20, n = 1000;
  Eigen::MatrixXd ctrl(segments, 9);
  for (Eigen::Index i = 0; i < ctrl.size(); ++i) ctrl.data()[i] = 1e-3 * std::sin(0.37 * static_cast<double>(i));
  const MotionCorrection corr(0.0, 1.0, segments, true, ctrl);
  double q[9] = {}, qd[9] = {}, qdd[9] = {};
  for (auto _ : st) {
    for (int k = 0; k < n; ++k) corr.apply(k * (1.0 / n), q, qd, qdd);
    benchmark::DoNotOptimize(q);
    benchmark::DoNotOptimize(qdd);
  }
  st.SetItemsProcessed(st.iterations() * n);
}
BENCHMARK(BM_MotionCorrectionApply)->Unit(benchmark::kMicrosecond);

void BM_StageRecursion(benchmark::State& st) {
  const System& sys = shipped();
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(1000));
  Workspace<double> wh(sys.human), we(sys.exo);
  for (auto _ : st) {
    for (Eigen::Index k = 0; k < kin.q_h.rows(); ++k) {
      benchmark::DoNotOptimize(rnea<double>(sys.human, wh, kin.q_h.row(k).transpose(), kin.qd_h.row(k).transpose(), kin.qdd_h.row(k).transpose()).data());
      benchmark::DoNotOptimize(rnea<double>(sys.exo, we, kin.q_e.row(k).transpose(), kin.qd_e.row(k).transpose(), kin.qdd_e.row(k).transpose()).data());
    }
  }
}
BENCHMARK(BM_StageRecursion)->Unit(benchmark::kMillisecond);

// The inverse dynamics stage of the cycle: inverseDynamics on the fitted default gait's 1000 samples
// (the pivot point placed from single support, then double support; straps, split, clip), on
// range(0) threads (IdOptions::threads, default 2): wall times, the CPU column the whole process's.
void BM_StageId(benchmark::State& st) {
  const System& sys = shipped();
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(1000));
  IdOptions o;
  o.threads = static_cast<int>(st.range(0));
  for (auto _ : st) {
    const IdResult r = inverseDynamics(sys, kin, o);
    benchmark::DoNotOptimize(r.samples.data());
  }
}
BENCHMARK(BM_StageId)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

// The same on the batch recursion: the cycle's tables four rows a pass (RneaBatch::computeTable).
void BM_StageRecursionBatch(benchmark::State& st) {
  const System& sys = shipped();
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(1000));
  RneaBatch<4> bh(sys.human), be(sys.exo);
  Eigen::MatrixXd th(kin.q_h.rows(), sys.human.nv()), te(kin.q_e.rows(), sys.exo.nv());
  for (auto _ : st) {
    bh.computeTable(kin.q_h, kin.qd_h, kin.qdd_h, th);
    be.computeTable(kin.q_e, kin.qd_e, kin.qdd_e, te);
    benchmark::DoNotOptimize(th.data());
    benchmark::DoNotOptimize(te.data());
  }
}
BENCHMARK(BM_StageRecursionBatch)->Unit(benchmark::kMillisecond);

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

// hexo verify's default: hexo id's torques (lever split, pivot point, the fitted motion: computed
// once, outside the timing) replayed: the placement, the DAE along it, the replay. The DAE and the
// replay run on two threads (VerifyOptions::parallel; range(1) 0: on one): the times are wall
// times, the CPU column the whole process's.
void BM_VerifyIdTorques(benchmark::State& st) {
  const System& sys = shipped();
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(static_cast<int>(st.range(0))));
  const ReplayTorques torques = replayTorques(inverseDynamics(sys, kin));  // IdOptions' defaults are hexo id's
  VerifyOptions o;
  o.parallel = st.range(1) != 0;
  for (auto _ : st) {
    const VerifyResult r = verifyTorques(sys, kin, torques, o);
    benchmark::DoNotOptimize(r.max_abs_error_deg);
  }
}
BENCHMARK(BM_VerifyIdTorques)->ArgNames({"samples", "threads2"})->Args({250, 1})->Args({250, 0})->Unit(benchmark::kMillisecond)
    ->Iterations(3)->UseRealTime()->MeasureProcessCPUTime();

}  // namespace

// ---- pictures (docs/pictures.md); the files go to a scratch folder under the system's temp dir
std::filesystem::path benchDir() {
  const auto d = std::filesystem::temp_directory_path() / "hexo_bench_pictures";
  std::filesystem::create_directories(d);
  return d;
}
const GaitKinematics& defaultKinematics(int samples) {
  static std::map<int, GaitKinematics> cache;
  auto it = cache.find(samples);
  if (it == cache.end()) it = cache.emplace(samples, gaitKinematics(shipped(), defaultGait(samples))).first;
  return it->second;
}

// One 960 x 540 side view (supersampled 2 x 2, marks and caption by cairo), in memory: no file.
void BM_RenderFrame(benchmark::State& st) {
  const GaitKinematics& kin = defaultKinematics(100);
  render::Renderer ren(shipped());
  render::Pose p;
  p.q_h = kin.q_h.row(30).transpose(), p.q_e = kin.q_e.row(30).transpose();
  p.caption = "t = 0.37 s";
  for (auto _ : st) benchmark::DoNotOptimize(ren.frame(p, 960, 540, 2).rgb.data());
}
BENCHMARK(BM_RenderFrame)->Unit(benchmark::kMillisecond);

// One plot like hexo id's torque figure (3 axes, two 1000-sample series each), written as PNG.
void BM_PlotPng(benchmark::State& st) {
  const IdResult r = inverseDynamics(shipped(), defaultKinematics(1000));
  plot::Figure fig("Wearer joint moments", 3, 1, 960, 780);
  for (int j = 0; j < 3; ++j)
    for (int side = 0; side < 2; ++side) {
      std::vector<double> y;
      for (const IdSample& s : r.samples) y.push_back(s.tau_h[static_cast<size_t>(3 * side + j)]);
      fig.at(j, 0).line(side ? "left" : "right", r.t, y, plot::colors::human, side ? plot::Dash::Dashed : plot::Dash::Solid);
      fig.at(j, 0).span(0, 0.17, "double support");
    }
  const auto file = benchDir() / "plot.png";
  for (auto _ : st) plot::save(fig, file);
}
BENCHMARK(BM_PlotPng)->Unit(benchmark::kMillisecond);

#if HEXO_BENCH_FIGURES
// Every picture of hexo id on the default 1000-sample cycle: 6 plots (PNG + SVG), strip, frame,
// 30-frame GIF, and index.html: what the pictures add to the command.
void BM_IdPictures(benchmark::State& st) {
  const GaitKinematics& kin = defaultKinematics(1000);
  const IdResult r = inverseDynamics(shipped(), kin);
  const auto dir = benchDir() / "id";
  std::filesystem::create_directories(dir);
  for (auto _ : st) {
    const auto pics = figures::idFigures(dir, shipped(), kin, r, SampleRange{0, r.t.size() - 1}, nullptr, true, std::nan(""));
    figures::writeIndexHtml(dir, "bench", nlohmann::json{{"command", "id"}}, {}, pics, {});
  }
}
BENCHMARK(BM_IdPictures)->Unit(benchmark::kMillisecond)->Iterations(5);

// Every picture of hexo verify on the default 250-sample cycle (the verification made before timing).
void BM_VerifyPictures(benchmark::State& st) {
  const GaitKinematics& kin = defaultKinematics(250);
  const VerifyResult r = verify(shipped(), kin);
  const auto dir = benchDir() / "verify";
  std::filesystem::create_directories(dir);
  for (auto _ : st) {
    const auto pics = figures::verifyFigures(dir, shipped(), kin, r, std::nan(""));
    figures::writeIndexHtml(dir, "bench", nlohmann::json{{"command", "verify"}}, {}, pics, {});
  }
}
BENCHMARK(BM_VerifyPictures)->Unit(benchmark::kMillisecond)->Iterations(5);
#endif

// ---- main: the benchmarks, then hexo's recursion against Pinocchio's (bench/pinocchio_side.cpp)
namespace {
/// The console report, keeping each benchmark's time per iteration (the median when repeated) so
/// that the ratio to Pinocchio can be printed at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> ns;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      const std::string name = r.run_name.function_name;
      const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      if (r.run_type == Run::RT_Iteration && r.repetitions > 1) continue;  // the median stands for them
      if (r.run_type == Run::RT_Aggregate && !median) continue;
      ns[name] = r.GetAdjustedCPUTime() * 1e9 / benchmark::GetTimeUnitMultiplier(r.time_unit);
    }
    ConsoleReporter::ReportRuns(runs);
  }
};
}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
#if HEXO_BENCH_PINOCCHIO
  const auto h = rep.ns.find("BM_RneaHumanExo"), p = rep.ns.find("BM_PinocchioRneaHumanExo");
  if (h != rep.ns.end() && p != rep.ns.end())
    std::printf("\nhexo against Pinocchio (CPU time, the same URDF and states; torques equal to %.1e N m): "
                "BM_RneaHumanExo %.0f ns / BM_PinocchioRneaHumanExo %.0f ns = %.3f\n",
                hexo_bench::pinocchioMaxTorqueDiff(), h->second, p->second, h->second / p->second);
#else
  std::printf("\nPinocchio side by side: skipped (this build found no Pinocchio; HEXO_PINOCCHIO=1 bash scripts/setup.sh installs it, bench/CMakeLists.txt)\n");
#endif
  benchmark::Shutdown();
  return 0;
}
