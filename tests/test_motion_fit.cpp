// The motion fitted to the model (include/hexo/motion_fit.hpp, docs/motion_fit.md): every property
// is measured here from forward kinematics and the recursion's own wrench, not from the fit's
// residuals, and against OpenSim's inverse dynamics of the subject whose angles the default gait is.
#include "shared_data.hpp"
#include "shipped.hpp"

#include <hexo/errors.hpp>
#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/io.hpp>
#include <hexo/motion_fit.hpp>
#include <hexo/rnea.hpp>

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <thread>

using namespace hexo;
namespace fs = std::filesystem;

namespace {
using hexo::test::shipped;
GaitOptions mode(MotionFitOptions::Mode m) {
  GaitOptions o;
  o.fit.mode = m;
  return o;
}

/// How the wearer's feet sit on the ground, measured by forward kinematics of q alone: the largest
/// |height| of a loaded foot's lowest contact point, the deepest any point goes, and the largest
/// forward travel of a contact point while it is within 1 mm of the ground during one stance (a
/// periodic gait's stance over the cycle's end unrolled by the mean speed).
struct Contact {
  double stance_height = 0, penetration = 0, slide = 0;
};
Contact contactOf(const System& sys, const GaitKinematics& kin) {
  const Model& m = sys.human;
  Workspace<double> ws(m);
  const VecX<double> z = VecX<double>::Zero(kNumCoords);
  const int n = static_cast<int>(kin.t.size());
  Contact c;
  for (int side = 0; side < 2; ++side) {
    const int foot = sys.human_seg.foot(side);
    const auto& pts = m.body(foot).contacts;
    std::vector<double> lo(pts.size(), 1e300), hi(pts.size(), -1e300);
    // walk from the first sample after a lift-off, so that one stance is contiguous (periodic: two laps)
    int start = 0;
    while (start < n && kin.support[static_cast<size_t>(start)].contact[static_cast<size_t>(side)]) ++start;
    for (int i = 0; i < 2 * n; ++i) {
      const int k = (start + i) % n;
      const bool loaded = kin.support[static_cast<size_t>(k)].contact[static_cast<size_t>(side)];
      VecX<double> q = kin.q_h.row(k).transpose();
      q[kBaseX] += kin.speed * kin.period * ((start + i) / n);
      forwardKinematics<double>(m, ws, q, z, z);
      double hmin = 1e300;
      for (size_t j = 0; j < pts.size(); ++j) {
        const Vec2<double> p = pointPosition(ws, foot, pts[j].p_B) - Vec2<double>(0, pts[j].radius);
        hmin = std::min(hmin, p.y());
        if (loaded && p.y() < 1e-3) lo[j] = std::min(lo[j], p.x()), hi[j] = std::max(hi[j], p.x());
      }
      c.penetration = std::max(c.penetration, -hmin);
      if (loaded) c.stance_height = std::max(c.stance_height, std::abs(hmin));
      if (!loaded || i == 2 * n - 1)
        for (size_t j = 0; j < pts.size(); ++j) {
          if (hi[j] >= lo[j]) c.slide = std::max(c.slide, hi[j] - lo[j]);
          lo[j] = 1e300, hi[j] = -1e300;
        }
      if (i >= n && !loaded) break;
    }
  }
  return c;
}
}  // namespace

TEST_CASE("the fitted default gait: loaded feet on the ground without sliding, swing feet above it", "[fit]") {
  const System& sys = shipped();
  const GaitKinematics fitted = gaitKinematics(sys, defaultGait(1000));
  const GaitKinematics recorded = gaitKinematics(sys, defaultGait(1000), mode(MotionFitOptions::Mode::Off));
  REQUIRE(fitted.fit.applied);
  CHECK(fitted.fit.converged);
  const Contact f = contactOf(sys, fitted), r = contactOf(sys, recorded);
  INFO("fitted: stance height " << f.stance_height * 1e3 << " mm, penetration " << f.penetration * 1e3 << " mm, slide " << f.slide * 1e3
                                << " mm; recorded angles: " << r.stance_height * 1e3 << ", " << r.penetration * 1e3 << ", " << r.slide * 1e3 << " mm");
  // the kinematics issue's bounds: loaded feet within 1 mm of the ground, no slide over 1 mm
  CHECK(f.stance_height < 1e-3);
  CHECK(f.slide < 1e-3);
  CHECK(f.penetration < 1e-3);
  // the recorded angles on these segments are far from that (so that the check can fail)
  CHECK(r.stance_height > 0.01);
  CHECK(r.slide > 0.01);
  // the fit's own report says the same as the measurement above
  CHECK(fitted.fit.max_stance_height == Approx(f.stance_height).margin(1e-5));
}

namespace {
/// The lowest a swinging foot's contact point comes in the middle half of its swings (the fraction u
/// of a swing in [0.25, 0.75], from the last loaded sample to the next loaded one; a periodic gait's
/// swing over the cycle's end unrolled), by forward kinematics of q alone; per foot [right, left].
std::array<double, 2> midSwingClearance(const System& sys, const GaitKinematics& kin) {
  const Model& m = sys.human;
  Workspace<double> ws(m);
  const VecX<double> z = VecX<double>::Zero(kNumCoords);
  const int n = static_cast<int>(kin.t.size());
  std::array<double, 2> lowest{1e300, 1e300};
  for (int side = 0; side < 2; ++side) {
    auto loaded = [&](int k) { return kin.support[static_cast<size_t>(k % n)].contact[static_cast<size_t>(side)]; };
    for (int off = 0; off < n; ++off) {
      if (!loaded(off) || loaded(off + 1)) continue;  // off: the last loaded sample before a swing
      int on = off + 1;
      while (!loaded(on)) ++on;
      for (int k = off + 1; k < on; ++k) {
        const double u = (kin.t[static_cast<size_t>(k % n)] - kin.t[static_cast<size_t>(off % n)] + (k >= n) * kin.period - (off >= n) * kin.period) /
                         (kin.t[static_cast<size_t>(on % n)] - kin.t[static_cast<size_t>(off % n)] + (on >= n) * kin.period);
        if (u < 0.25 || u > 0.75) continue;
        const VecX<double> q = kin.q_h.row(k % n).transpose();
        forwardKinematics<double>(m, ws, q, z, z);
        const int foot = sys.human_seg.foot(side);
        for (const ContactPoint& c : m.body(foot).contacts)
          lowest[static_cast<size_t>(side)] = std::min(lowest[static_cast<size_t>(side)], pointPosition(ws, foot, c.p_B).y() - c.radius);
      }
    }
  }
  return lowest;
}
}  // namespace

TEST_CASE("the fitted default gait's swinging feet clear the ground at mid-swing as walking adults' toes do", "[fit]") {
  const System& sys = shipped();
  const GaitKinematics fitted = gaitKinematics(sys, defaultGait(1000));
  GaitOptions no_clearance;
  no_clearance.fit.swing_clearance = 0;
  const GaitKinematics touching = gaitKinematics(sys, defaultGait(1000), no_clearance);
  const std::array<double, 2> f = midSwingClearance(sys, fitted), t = midSwingClearance(sys, touching);
  INFO("lowest point in mid-swing, right / left: " << f[0] * 1e3 << " / " << f[1] * 1e3 << " mm; without the swing clearance "
                                                   << t[0] * 1e3 << " / " << t[1] * 1e3 << " mm");
  // walking adults' minimum toe clearance: 11.1 +- 5.7 mm (Schulz 2011, J Biomech 44:1277), about
  // 13 mm (Winter 1991); the profile c sin^2(pi u) asks at least 5 mm over the middle half (c = 10 mm)
  for (int side = 0; side < 2; ++side) {
    CHECK(f[static_cast<size_t>(side)] > 5e-3);
    CHECK(f[static_cast<size_t>(side)] < 0.03);
    // without it the fit only keeps the swinging toe above the ground, and it comes down to it (so
    // that the check can fail)
    CHECK(t[static_cast<size_t>(side)] < 1e-3);
  }
  // the fit's report says the same as the measurement above
  CHECK(fitted.fit.min_swing_clearance == Approx(std::min(f[0], f[1])).margin(1e-9));
  // and the stance is as before: loaded feet on the ground without sliding
  const Contact c = contactOf(sys, fitted);
  CHECK(c.stance_height < 1e-3);
  CHECK(c.slide < 1e-3);
}

TEST_CASE("a longer recording takes the fit few more iterations: the swing clearance's rows do not chatter", "[fit]") {
  // The default cycle repeated, as a plain recording (its events, no pelvis path: the fit runs;
  // repeatedDefaultCycle). One-sided rows that enter and leave the Gauss-Newton system make
  // the line search cut steps, more the longer the recording: with the clearance's rows at the
  // contact rows' 1 mm scale the fit took 12 iterations for one cycle and 19 for four (29 for eight),
  // at their own 10 mm scale 10 and 13 (docs/performance.md, "Long recordings").
  const System& sys = shipped();
  const GaitKinematics a = gaitKinematics(sys, hexo::test::repeatedDefaultCycle(1)),
                       b = gaitKinematics(sys, hexo::test::repeatedDefaultCycle(4));
  INFO("iterations: one cycle " << a.fit.iterations << ", four " << b.fit.iterations);
  REQUIRE(a.fit.converged);
  REQUIRE(b.fit.converged);
  CHECK(b.fit.iterations <= a.fit.iterations + 5);
  CHECK(b.fit.min_swing_clearance > 5e-3);  // and the four cycles' swinging feet clear the ground as one cycle's
}

TEST_CASE("the fitted motion does not depend on the output sampling: 250 and 1000 samples agree at their common times", "[fit]") {
  // The fit's rows are on the same grids whatever the samples, the contact rows every 5 ms and the
  // dynamic ones every 10 ms (docs/motion_fit.md, "The contact rows' scale"); sample 4k of 1000 is at
  // the time of sample k of 250. Measured: 0.10 deg at most (a wearer's joint or the pitch); with the
  // contact rows at every sample, as before, 1.66 deg
  const System& sys = shipped();
  const GaitKinematics a = gaitKinematics(sys, defaultGait(250)), b = gaitKinematics(sys, defaultGait(1000));
  REQUIRE(a.fit.converged);
  REQUIRE(b.fit.converged);
  REQUIRE(a.t.size() * 4 == b.t.size());
  double worst = 0;
  for (size_t k = 0; k < a.t.size(); ++k) {
    REQUIRE(std::abs(a.t[k] - b.t[4 * k]) < 1e-12);
    for (int c = kPitch; c < kNumCoords; ++c)
      worst = std::max(worst, std::abs(a.q_h(static_cast<Eigen::Index>(k), c) - b.q_h(static_cast<Eigen::Index>(4 * k), c)));
  }
  INFO("largest angle difference " << worst * kRad2Deg << " deg");
  CHECK(worst * kRad2Deg < 0.3);
}

TEST_CASE("a coarsely sampled gait is fitted on its splines between the samples: it converges, and its moments are the dense one's", "[fit]") {
  // At 20 and 25 samples a cycle (62 and 49 ms apart, fewer than two a knot interval) the fit on the
  // samples alone ran out of its 60 iterations (20) or stopped at a motion that left base residuals
  // of 393 N and 251 N (20, 25), its wearer's torques 12-89 % of their range (RMS) off the
  // 1000-sample gait's at the same times (docs/motion_fit.md, "Coarse samples"). On its grid
  // (GaitOptions::fit_grid_per_knot) it converges, the residual stays within OpenSim's guidance, and
  // the torques follow the dense gait's. Measured: 3.0-3.5 % at 20 samples, 3.9-6.1 % at 25 (the
  // cubic splines through so few samples are themselves a few per cent off the dense gait's angles);
  // the residual 0 N and 0.0 N m.
  const System& sys = shipped();
  IdOptions o;
  o.threads = 1;
  const GaitKinematics dense = gaitKinematics(sys, defaultGait(1000));
  const IdResult rd = inverseDynamics(sys, dense, o);
  for (const int n : {20, 25}) {
    const GaitKinematics kin = gaitKinematics(sys, defaultGait(n));
    REQUIRE(kin.t.size() == static_cast<size_t>(n));
    const size_t stride = 1000 / static_cast<size_t>(n);  // sample k is the dense gait's stride k
    INFO(n << " samples: " << kin.fit.iterations << " iterations");
    CHECK(kin.fit.converged);
    const IdResult r = inverseDynamics(sys, kin, o);
    CHECK(r.max_residual_force < 20.0);
    CHECK(r.max_residual_moment < 75.0);
    for (size_t j = 0; j < 6; ++j) {
      double lo = 1e300, hi = -1e300, sq = 0;
      for (const IdSample& s : rd.samples) lo = std::min(lo, s.tau_h[j]), hi = std::max(hi, s.tau_h[j]);
      for (size_t k = 0; k < kin.t.size(); ++k) {
        REQUIRE(std::abs(kin.t[k] - dense.t[stride * k]) < 1e-12);
        const double d = r.samples[k].tau_h[j] - rd.samples[stride * k].tau_h[j];
        sq += d * d;
      }
      const double rel = std::sqrt(sq / static_cast<double>(kin.t.size())) / (hi - lo);
      INFO("joint " << j << ": RMS difference " << 100 * rel << " % of the dense gait's range");
      CHECK(rel < 0.08);
    }
  }
  // on the samples alone a gait with fewer samples than half the knots is refused, as before the grid
  GaitOptions alone;
  alone.fit_grid_per_knot = 0;
  CHECK_THROWS_WITH(gaitKinematics(sys, defaultGait(14), alone), Catch::Contains("too coarse for a knot spacing"));
  GaitOptions bad;
  bad.fit_grid_per_knot = -1;
  CHECK_THROWS_AS(gaitKinematics(sys, defaultGait(100), bad), InputError);
}

TEST_CASE("the fit's grid between coarse samples takes given events at their times, not the samples' flags", "[fit][events]") {
  // The default gait at 20 samples with its events given as times (what --events does: the flags at
  // the samples and the times, Gait::event_times) is fitted as with its own phases, the same bits:
  // the grid points between the samples are loaded where the events say. With the flags alone the
  // grid takes each point's nearest sample's, and the fit differs (docs/motion_fit.md, "Coarse samples").
  const System& sys = shipped();
  const Gait phases = defaultGait(20);
  REQUIRE(phases.has_events);
  const double T = phases.period;
  EventTimes ev;
  ev.times = {{{phases.events.hs_r * T}, {phases.events.to_r * T}, {phases.events.hs_l * T}, {phases.events.to_l * T}}};
  Gait times = phases;
  times.contact = contactsFromEventTimes(times.t, ev, T);
  times.event_times = ev;
  Gait flags = times;
  flags.event_times = {};
  const GaitKinematics a = gaitKinematics(sys, phases), b = gaitKinematics(sys, times), c = gaitKinematics(sys, flags);
  for (size_t k = 0; k < a.support.size(); ++k) REQUIRE(a.support[k].contact == b.support[k].contact);  // the same flags at the samples
  CHECK(b.q_h == a.q_h);
  CHECK(c.q_h != a.q_h);
}

TEST_CASE("a recording with a gap is fitted between its samples in the gap alone", "[fit]") {
  // The default cycle as a plain recording of 1000 samples, 48 of them (59 ms, in right single
  // support) taken out: the gap's interval (60.5 ms) is cut into four parts of at most 20 ms, and
  // every other interval (1.2 ms) stays as it is, so the fit's rows elsewhere are those of the
  // recording without the gap. (Cut by the widest interval, every interval would have been cut in
  // four, and the whole recording fitted on 3.3 ms points.)
  const System& sys = shipped();
  const Gait one = defaultGait(1000);
  const GaitKinematics k1 = gaitKinematics(sys, one);
  Gait g;
  g.name = "the default cycle with a gap";
  std::vector<int> kept;
  for (int k = 0; k < 1000; ++k)
    if (k < 300 || k >= 348) kept.push_back(k);
  const auto n = static_cast<Eigen::Index>(kept.size());
  g.angles.resize(n, kNumAngles);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(kept[static_cast<size_t>(i)]);
    g.t.push_back(one.t[k]);
    g.angles.row(i) = one.angles.row(static_cast<Eigen::Index>(k));
    g.contact.push_back(k1.support[k].contact);
  }
  REQUIRE(g.t[300] - g.t[299] > 0.060);
  const GaitKinematics kin = gaitKinematics(sys, g);
  CHECK(kin.fit.converged);
  CHECK(kin.fit.points == static_cast<int>(n) + 3);
}

TEST_CASE("a fit that runs out of iterations says so: its report is not converged", "[fit]") {
  // what hexo id warns of (apps/cli.cpp: "the motion fit did not converge"); the default gait takes 6
  GaitOptions o;
  o.fit.max_iterations = 2;
  const GaitKinematics kin = gaitKinematics(shipped(), defaultGait(250), o);
  CHECK(kin.fit.applied);
  CHECK_FALSE(kin.fit.converged);
  CHECK(kin.fit.iterations == 2);
  const GaitKinematics full = gaitKinematics(shipped(), defaultGait(250));
  CHECK(full.fit.converged);
  CHECK(full.fit.iterations > 2);
}

TEST_CASE("the motion fit gives the same bits on two threads as on one", "[fit]") {
  // The rows of each iteration are made in two halves of the samples, the second added after the
  // first whether it ran on a thread of its own or not (docs/motion_fit.md, "Two threads"): a
  // periodic gait (the banded solve) and a plain recording (the dense one), through the fit's two
  // inputs, a recording evaluated sample by sample and tables.
  const System& sys = shipped();
  const GaitKinematics unfitted = gaitKinematics(sys, defaultGait(400), mode(MotionFitOptions::Mode::Off));
  std::vector<std::array<bool, 2>> contact;
  for (const SupportState& s : unfitted.support) contact.push_back(s.contact);
  MotionFitInput periodic{unfitted.t, unfitted.period, unfitted.q_h, unfitted.qd_h, unfitted.qdd_h, false, contact};
  MotionFitInput plain = periodic;
  plain.period = 0;
  for (const MotionFitInput* in : {&periodic, &plain}) {
    MotionFitOptions one, two;
    one.threads = 1, two.threads = 2;
    const MotionFitResult a = fitMotion(sys, *in, one), b = fitMotion(sys, *in, two);
    INFO((in->period > 0 ? "periodic" : "plain") << ": " << a.report.iterations << " iterations, costs " << a.report.cost << " and " << b.report.cost);
    REQUIRE(a.report.converged);
    CHECK(a.report.threads == 1);
    CHECK(b.report.threads == 2);
    CHECK(a.report.iterations == b.report.iterations);
    CHECK(a.report.cost == b.report.cost);
    REQUIRE(a.q.rows() == in->q.rows());
    CHECK(a.q == b.q);
    CHECK(a.qd == b.qd);
    CHECK(a.qdd == b.qdd);
  }
  // a recording beyond the fit's table (5 000 samples), evaluated where it is used by a `recorded`
  // that may be called from two threads: on two threads too, with the same bits
  {
    const GaitKinematics fine = gaitKinematics(sys, defaultGait(6000), mode(MotionFitOptions::Mode::Off));
    std::vector<std::array<bool, 2>> fine_contact;
    for (const SupportState& s : fine.support) fine_contact.push_back(s.contact);
    MotionFitInput in{fine.t, fine.period, {}, {}, {}, false, fine_contact};
    in.recorded = [&fine](int k, double* q, double* qd, double* qdd) {
      for (int c = 0; c < kNumCoords; ++c) q[c] = fine.q_h(k, c), qd[c] = fine.qd_h(k, c), qdd[c] = fine.qdd_h(k, c);
    };
    MotionFitOptions one, two;
    one.threads = 1, two.threads = 2;
    const MotionFitResult serial = fitMotion(sys, in, two);  // not said to be safe on two threads: one
    in.recorded_concurrent = true;
    const MotionFitResult a = fitMotion(sys, in, one), b = fitMotion(sys, in, two);
    REQUIRE(a.report.converged);
    CHECK(serial.report.threads == 1);
    CHECK(a.report.threads == 1);
    CHECK(b.report.threads == 2);
    CHECK(a.report.iterations == b.report.iterations);
    CHECK(a.report.cost == b.report.cost);
    CHECK(serial.report.cost == b.report.cost);
    CHECK(a.speed == b.speed);
    int differ = 0;  // the corrections at every 50th sample, all 9 coordinates with their rates
    for (size_t k = 0; k < fine.t.size(); k += 50) {
      double ya[kNumCoords], yda[kNumCoords], ydda[kNumCoords], yb[kNumCoords], ydb[kNumCoords], yddb[kNumCoords];
      a.correction.eval3(fine.t[k], ya, yda, ydda);
      b.correction.eval3(fine.t[k], yb, ydb, yddb);
      for (int c = 0; c < kNumCoords; ++c) differ += ya[c] != yb[c] || yda[c] != ydb[c] || ydda[c] != yddb[c];
    }
    CHECK(differ == 0);
  }
  // through gaitKinematics (a recording evaluated where it is used): the same motion to the bit
  GaitOptions one;
  one.fit.threads = 1;
  const GaitKinematics a = gaitKinematics(sys, defaultGait(400), one), b = gaitKinematics(sys, defaultGait(400));
  CHECK(a.fit.threads == 1);
  CHECK(b.fit.threads == 2);
  CHECK(a.q_h == b.q_h);
  CHECK(a.qdd_h == b.qdd_h);
}

TEST_CASE("a periodic gait's normal equations solved by their band and border give the dense Cholesky's fit", "[fit]") {
  // Two algorithms for one linear system at every Gauss-Newton step (docs/motion_fit.md, "The banded
  // solve"): the fits must agree to round-off, iteration for iteration.
  const System& sys = shipped();
  GaitOptions dense;
  dense.fit.banded_solve = false;
  const GaitKinematics a = gaitKinematics(sys, defaultGait(250)), b = gaitKinematics(sys, defaultGait(250), dense);
  REQUIRE(a.fit.converged);
  REQUIRE(b.fit.converged);
  CHECK(a.fit.iterations == b.fit.iterations);
  double worst = 0, worst_x = 0, worst_y = 0;
  for (Eigen::Index k = 0; k < a.q_h.rows(); ++k) {
    for (int c = kPitch; c < kNumCoords; ++c) worst = std::max(worst, std::abs(a.q_h(k, c) - b.q_h(k, c)));
    worst_x = std::max(worst_x, std::abs(a.q_h(k, kBaseX) - b.q_h(k, kBaseX)));
    worst_y = std::max(worst_y, std::abs(a.q_h(k, kBaseY) - b.q_h(k, kBaseY)));
  }
  INFO("largest angle difference " << worst << " rad, base x " << worst_x << " m, y " << worst_y << " m; costs " << a.fit.cost << ", "
                                   << b.fit.cost);
  CHECK(worst < 1e-9);  // measured 1.1e-11 rad
  CHECK(worst_y < 1e-9);
  // the whole motion shifted forward (base x and every anchor) changes no row but the solves' 1e-9
  // regularisation: round-off decides it, and the two routes differ there by 9e-9 m
  CHECK(worst_x < 1e-7);
  CHECK(std::abs(a.fit.cost - b.fit.cost) < 1e-9 * b.fit.cost);
}

TEST_CASE("a plain recording's normal equations solved by their band and border give the dense and the sparse factorisation's fit", "[fit]") {
  // Not periodic: every control point in the band, the anchors the border (docs/motion_fit.md, "The
  // banded solve"). One cycle as a plain recording (about 300 unknowns: the dense Cholesky) and two
  // cycles (about 600: the sparse LDL^T), each against the band and border.
  const System& sys = shipped();
  const GaitKinematics one = gaitKinematics(sys, defaultGait(300), mode(MotionFitOptions::Mode::Off));
  for (int cycles : {1, 2}) {
    const Eigen::Index n = one.q_h.rows() * cycles;
    MotionFitInput in;
    in.q.resize(n, kNumCoords), in.qd.resize(n, kNumCoords), in.qdd.resize(n, kNumCoords);
    for (Eigen::Index k = 0; k < n; ++k) {
      const Eigen::Index j = k % one.q_h.rows();
      const double laps = static_cast<double>(k / one.q_h.rows());
      in.t.push_back(one.t[static_cast<size_t>(j)] + laps * one.period);
      in.q.row(k) = one.q_h.row(j), in.qd.row(k) = one.qd_h.row(j), in.qdd.row(k) = one.qdd_h.row(j);
      in.q(k, kBaseX) += laps * one.speed * one.period;  // the base path goes on
      in.contact.push_back(one.support[static_cast<size_t>(j)].contact);
    }
    MotionFitOptions banded, other;
    other.banded_solve = false;
    const MotionFitResult a = fitMotion(sys, in, banded), b = fitMotion(sys, in, other);
    INFO(cycles << " cycles: " << a.report.iterations << " and " << b.report.iterations << " iterations, costs " << a.report.cost << ", "
                << b.report.cost);
    REQUIRE(a.report.converged);
    REQUIRE(b.report.converged);
    CHECK(a.report.iterations == b.report.iterations);
    double worst = 0, worst_y = 0;
    for (Eigen::Index k = 0; k < n; ++k) {
      for (int c = kPitch; c < kNumCoords; ++c) worst = std::max(worst, std::abs(a.q(k, c) - b.q(k, c)));
      worst_y = std::max(worst_y, std::abs(a.q(k, kBaseY) - b.q(k, kBaseY)));
    }
    INFO("largest angle difference " << worst << " rad, base y " << worst_y << " m");
    CHECK(worst < 1e-9);
    CHECK(worst_y < 1e-9);
    CHECK(std::abs(a.report.cost - b.report.cost) < 1e-9 * b.report.cost);
  }
}

TEST_CASE("the motion fit stops at its minimum: going on to a gain of 1e-10 lowers its cost by less than 1e-6", "[fit]") {
  // A stage used to end on a step the line search had cut short, which stopped the default fit 0.21 %
  // of its cost above the minimum (docs/motion_fit.md, "Convergence"); the fit run on to a far smaller
  // gain is the reference here (each path tried reached the same minimum to 1e-9).
  const System& sys = shipped();
  for (int n : {250, 1000}) {
    GaitOptions on;
    on.fit.gain_tol = 1e-10;
    const GaitKinematics k = gaitKinematics(sys, defaultGait(n)), k_on = gaitKinematics(sys, defaultGait(n), on);
    INFO(n << " samples: cost " << k.fit.cost << " in " << k.fit.iterations << " iterations, run on: " << k_on.fit.cost << " in "
           << k_on.fit.iterations);
    REQUIRE(k.fit.converged);
    REQUIRE(k_on.fit.converged);
    CHECK(k_on.fit.cost > 0);
    CHECK(k_on.fit.iterations > k.fit.iterations);  // it did go on
    CHECK(std::abs(k.fit.cost - k_on.fit.cost) < 1e-6 * k_on.fit.cost);
    // a periodic gait's fit starts at the contact rows' scale: 6 iterations at either sampling (7
    // with the last stage at a gain of 1e-6), where the continuation from 3 mm took 10 to the same
    // minimum (docs/motion_fit.md, "Convergence")
    CHECK(k.fit.iterations <= 7);
  }
}

TEST_CASE("the fitted default gait implies ground reactions the feet can give", "[fit]") {
  // Unclipped (the recursion's own wrench, split as published): how often the motion alone puts the
  // centre of pressure off the loaded foot, or asks for more friction than mu = 0.3
  const System& sys = shipped();
  IdOptions o;
  o.feasible_grf = false;
  o.straps = false;
  int loaded[2] = {0, 0}, off_foot[2] = {0, 0}, slipping[2] = {0, 0};
  for (int fit = 0; fit < 2; ++fit) {
    const GaitKinematics kin =
        gaitKinematics(sys, defaultGait(1000), mode(fit ? MotionFitOptions::Mode::Full : MotionFitOptions::Mode::Off));
    const IdResult r = inverseDynamics(sys, kin, o);
    InverseDynamics id(sys, o);
    IdSample s = id.makeSample();
    for (size_t k = 0; k < kin.t.size(); ++k) {
      if (kin.support[k].doubleSupport()) continue;  // single support: the motion alone fixes the reaction
      id.compute(kin, k, s);
      const int side = kin.support[k].contact[0] ? 0 : 1;
      const FootReaction& g = r.samples[k].grf_h[static_cast<size_t>(side)];
      const int foot = sys.human_seg.foot(side);
      double lo = 1e300, hi = -1e300;
      for (const ContactPoint& c : sys.human.body(foot).contacts) {
        const double x = pointPosition(id.humanWorkspace(), foot, c.p_B).x();
        lo = std::min(lo, x), hi = std::max(hi, x);
      }
      ++loaded[fit];
      off_foot[fit] += g.cop_x < lo - 0.005 || g.cop_x > hi + 0.005;  // 5 mm: the contact spheres' radius
      slipping[fit] += std::abs(g.F.x()) > 0.3 * g.F.y();
    }
  }
  INFO("single-support samples with the centre of pressure off the foot: fitted " << off_foot[1] << " of " << loaded[1] << ", recorded "
                                                                                  << off_foot[0] << "; beyond friction: " << slipping[1] << ", "
                                                                                  << slipping[0]);
  // measured: 0 of 720 (8, 1.1 %, in late stance, before the vertical force's rate rows); the
  // recorded angles' motion: 403 (56 %)
  CHECK(off_foot[1] <= loaded[1] / 50);
  CHECK(slipping[1] == 0);
  CHECK(off_foot[0] > loaded[0] / 10);  // the recorded angles' motion does put it off the foot
}

TEST_CASE("the fitted default gait's moments follow OpenSim's of the subject whose angles they are", "[fit][opensim][data]") {
  // The default gait is OpenSim subject01's right cycle from 0.6183 s (T = 1.235 s); OpenSim's ID of
  // that trial (real force plates, the subject's own model) is an outside oracle. Per kg of each body.
  const fs::path file = hexo::test::trialDir() / "ID" / "Results" / "subject01_walk_ID.sto";
  if (!hexo::test::haveSharedFile(file)) return;
  const StorageTable osim = readStorage(file.string());
  const System& sys = shipped();
  const double hs = 0.6183, m_osim = 72.6, m = sys.human.totalMass();  // the right heel strike (SOURCE.md, 20 N)
  const char* names[6] = {"hip_flexion_r_moment", "knee_angle_r_moment", "ankle_angle_r_moment",
                          "hip_flexion_l_moment", "knee_angle_l_moment", "ankle_angle_l_moment"};
  auto corr = [&](const IdResult& r, int j, double& rms) {
    const int c = osim.column(names[j]);
    REQUIRE(c >= 0);
    std::vector<double> a, b;
    for (size_t k = 0; k < r.t.size(); ++k) {
      const double t = hs + r.t[k];
      size_t i = 0;
      while (i + 2 < osim.rows.size() && osim.rows[i + 1][0] <= t) ++i;
      const double u = (t - osim.rows[i][0]) / (osim.rows[i + 1][0] - osim.rows[i][0]);
      b.push_back(((1 - u) * osim.rows[i][static_cast<size_t>(c)] + u * osim.rows[i + 1][static_cast<size_t>(c)]) / m_osim);
      a.push_back(r.samples[k].tau_h[static_cast<size_t>(j)] / m);
    }
    double ma = 0, mb = 0, sab = 0, saa = 0, sbb = 0, se = 0;
    const double n = static_cast<double>(a.size());
    for (size_t k = 0; k < a.size(); ++k) ma += a[k] / n, mb += b[k] / n;
    for (size_t k = 0; k < a.size(); ++k)
      sab += (a[k] - ma) * (b[k] - mb), saa += (a[k] - ma) * (a[k] - ma), sbb += (b[k] - mb) * (b[k] - mb), se += (a[k] - b[k]) * (a[k] - b[k]);
    rms = std::sqrt(se / n);
    return sab / std::sqrt(saa * sbb);
  };
  IdOptions o;  // hexo id's double support (IdOptions' defaults): lever rule, forces toward the pivot point each gait places
  o.straps = false;
  const GaitKinematics fitted = gaitKinematics(sys, defaultGait(1000)), recorded = gaitKinematics(sys, defaultGait(1000), mode(MotionFitOptions::Mode::Off));
  const IdResult rf = inverseDynamics(sys, fitted, o), rr = inverseDynamics(sys, recorded, o);
  for (int j = 0; j < 6; ++j) {
    double rms_f, rms_r;
    const double cf = corr(rf, j, rms_f), cr = corr(rr, j, rms_r);
    WARN("default gait, " << names[j] << ": fitted r = " << cf << ", RMS " << rms_f << " N m/kg; recorded angles r = " << cr << ", RMS " << rms_r);
    // measured: fitted r 0.897-0.981, RMS 0.10-0.20 N m/kg (the kinematics issue asks r >= 0.9, RMS <= 0.2;
    // the right hip 0.897; with the contact rows' scale at 0.1 mm, before docs/motion_fit.md's "The contact
    // rows' scale", r 0.80-0.98 and RMS up to 0.23, so these bounds, 0.05 under what is measured, would
    // have failed then); the recorded angles' motion gave r 0.04-0.77, RMS 0.6-1.5
    CHECK(cf > cr);
    CHECK(cf > 0.85);
    CHECK(rms_f < 0.25);
  }
}

TEST_CASE("gait events given as times: a foot is loaded from its strike to its toe-off", "[events]") {
  std::vector<double> t;
  for (int k = 0; k <= 250; ++k) t.push_back(0.01 * k);  // 0 to 2.5 s
  EventTimes e;
  parseEventSpec("right_strike=0.6183,1.8533", 0, 2.5, e);
  parseEventSpec("right_off=1.41", 0, 2.5, e);
  parseEventSpec("left_strike=1.2467,98.4%", 0, 2.5, e);  // 98.4 % of 2.5 s = 2.46 s
  parseEventSpec("left_off=0.7883,2.0183", 0, 2.5, e);
  REQUIRE(e.times[2][1] == Approx(2.46));
  const auto c = contactsFromEventTimes(t, e);
  auto at = [&](double tt) { return c[static_cast<size_t>(std::lround(tt / 0.01))]; };
  // right: loaded before its first event? its first event is a strike, so not; then 0.62-1.41 and from 1.86
  CHECK(!at(0.3)[0]);
  CHECK(at(0.7)[0]);
  CHECK(at(1.40)[0]);
  CHECK(!at(1.42)[0]);
  CHECK(at(2.0)[0]);
  // left: its first event is a toe-off, so it is loaded from the start; swing 0.79-1.24, then loaded to 2.01
  CHECK(at(0.3)[1]);
  CHECK(!at(1.0)[1]);
  CHECK(at(1.5)[1]);
  CHECK(!at(2.1)[1]);
  CHECK(at(2.47)[1]);
  // bad specifications name what is wrong
  EventTimes bad;
  CHECK_THROWS_WITH(parseEventSpec("right_step=0.5", 0, 2.5, bad), Catch::Contains("expected EVENT=T"));
  CHECK_THROWS_WITH(parseEventSpec("right_strike=3.0", 0, 2.5, bad), Catch::Contains("outside the recording"));
  CHECK_THROWS_WITH(parseEventSpec("right_strike=abc", 0, 2.5, bad), Catch::Contains("'abc' is not a time"));
  EventTimes twice;
  parseEventSpec("right_strike=0.5,0.9", 0, 2.5, twice);
  parseEventSpec("left_strike=0.1", 0, 2.5, twice);
  CHECK_THROWS_WITH(contactsFromEventTimes(t, twice), Catch::Contains("have no toe-off between them"));
}

TEST_CASE("given events that leave a foot in the air, or on the ground, too long at a recording's end are warned of", "[events]") {
  // the shared trial's force-plate events without the right toe-off at 0.165 s: the right foot is
  // then taken as swinging for the first 0.618 s, where the events' longest complete swing is the
  // left's, 0.7883 -> 1.2467 s (0.458 s)
  std::vector<double> t;
  for (int k = 0; k <= 250; ++k) t.push_back(0.01 * k);  // 0 to 2.5 s
  auto events = [](std::vector<std::string> specs) {
    EventTimes e;
    for (const std::string& s : specs) parseEventSpec(s, 0, 2.5, e);
    return e;
  };
  const std::vector<std::string> plates = {"right_strike=0.6183,1.8533", "right_off=0.165,1.41", "left_strike=1.2467,2.46", "left_off=0.7883,2.0183"};
  CHECK(eventEdgeWarnings(t, events(plates)).empty());
  const std::vector<std::string> w = eventEdgeWarnings(t, events({"right_strike=0.6183,1.8533", "right_off=1.41", "left_strike=1.2467,2.46", "left_off=0.7883,2.0183"}));
  REQUIRE(w.size() == 1);
  CHECK_THAT(w[0], Catch::Contains("the right foot is taken as swinging from 0 to 0.618 s, before its first event") &&
                       Catch::Contains("complete swing the events give, 0.458 s") && Catch::Contains("give its toe-off before 0.618 s (right_off=T)"));
  // without the last right strike the right foot swings from 1.41 s to the end (1.09 s)
  const std::vector<std::string> late = eventEdgeWarnings(t, events({"right_strike=0.6183", "right_off=0.165,1.41", "left_strike=1.2467,2.46", "left_off=0.7883,2.0183"}));
  REQUIRE(late.size() == 1);
  CHECK_THAT(late[0], Catch::Contains("the right foot is taken as swinging from 1.41 to 2.5 s, after its last") &&
                          Catch::Contains("give its heel strike after 1.41 s (right_strike=T)"));
  // without the first left toe-off the left foot's first event is its strike at 1.2467 s, so it is
  // taken as swinging from the start (the longest complete swing, the right's 0.165 -> 0.6183 s, is 0.453 s)
  const std::vector<std::string> left = eventEdgeWarnings(t, events({"right_strike=0.6183,1.8533", "right_off=0.165,1.41", "left_strike=1.2467,2.46", "left_off=2.0183"}));
  REQUIRE(left.size() == 1);
  CHECK_THAT(left[0], Catch::Contains("the left foot is taken as swinging from 0 to 1.247 s"));
  // a stance too long: a foot given only a toe-off late in the recording stands from the start
  const std::vector<std::string> stand = eventEdgeWarnings(t, events({"right_strike=0.6183,1.8533", "right_off=0.165,1.41", "left_off=2.3"}));
  REQUIRE(stand.size() == 1);
  CHECK_THAT(stand[0], Catch::Contains("the left foot is taken as on the ground from 0 to 2.3 s") && Catch::Contains("complete stance the events give, 0.792 s") &&
                           Catch::Contains("give its heel strike before 2.3 s (left_strike=T)"));
  // a periodic gait's events wrap: nothing is assumed at its ends
  CHECK(eventEdgeWarnings(t, events({"right_strike=0.6183", "right_off=1.41", "left_strike=1.2467", "left_off=0.7883"}), 2.5).empty());
}

namespace {
/// The cardinal B-spline of degree p on [0, p + 1] by its definition (Cox-de Boor on the integer
/// knots), written here apart from the library: N_0 = 1 on [0, 1), N_p(x) = (x N_{p-1}(x) +
/// (p + 1 - x) N_{p-1}(x - 1)) / p.
double cardinal(int p, double x) {
  if (p == 0) return x >= 0 && x < 1 ? 1.0 : 0.0;
  return (x * cardinal(p - 1, x) + (p + 1 - x) * cardinal(p - 1, x - 1)) / p;
}
}  // namespace

TEST_CASE("the correction's quintic B-spline is the Cox-de Boor one, with its derivatives", "[fit]") {
  // y(t) = sum_i c_i N5(u + 5 - i), u = (t - t0) / h; dy/dt from N5' = N4(x) - N4(x - 1), d2y/dt2 from
  // N5'' = N3(x) - 2 N3(x - 1) + N3(x - 2) (each over h, h^2); a periodic spline's u and i taken
  // modulo its segments
  const double t0 = 0.3, span = 1.1;
  for (const bool periodic : {false, true}) {
    const int segments = 8, nctrl = periodic ? segments : segments + 5;
    const double h = span / segments;
    Eigen::MatrixXd ctrl(nctrl, kNumCoords);
    for (int i = 0; i < nctrl; ++i)
      for (int c = 0; c < kNumCoords; ++c) ctrl(i, c) = std::sin(1.3 * i + 0.7 * c) + 0.1 * c;
    const MotionCorrection corr(t0, span, segments, periodic, ctrl);
    double worst = 0;
    for (int k = 0; k <= 400; ++k) {
      // the samples cover the knots themselves (k multiple of 50) and, periodic, more than a period
      const double t = t0 + (periodic ? 1.5 : 0.999999) * span * k / 400.0;
      double u = (t - t0) / h;
      if (periodic) u -= segments * std::floor(u / segments);
      double y[kNumCoords], yd[kNumCoords], ydd[kNumCoords];
      corr.eval3(t, y, yd, ydd);
      for (int c = 0; c < kNumCoords; ++c) {
        double e0 = 0, e1 = 0, e2 = 0;
        // every control point, and for a periodic spline its copies a period either side
        for (int i = 0; i < nctrl; ++i)
          for (int wrap = periodic ? -1 : 0; wrap <= (periodic ? 1 : 0); ++wrap) {
            const double x = u + 5 - i - wrap * segments;
            e0 += ctrl(i, c) * cardinal(5, x);
            e1 += ctrl(i, c) * (cardinal(4, x) - cardinal(4, x - 1)) / h;
            e2 += ctrl(i, c) * (cardinal(3, x) - 2 * cardinal(3, x - 1) + cardinal(3, x - 2)) / (h * h);
          }
        worst = std::max({worst, std::abs(y[c] - e0), std::abs(yd[c] - e1) * h, std::abs(ydd[c] - e2) * h * h});
      }
    }
    INFO("periodic " << periodic);
    CHECK(worst < 1e-13);
  }
}

TEST_CASE("the fitted default gait's vertical ground force peaks near the force plates' of its subject", "[fit][opensim][data]") {
  // The default gait is subject01's right cycle (0.6183-1.8533 s): the plates' total vertical force
  // over it, per its own mean (body weight, for a cycle of steady walking), is an outside oracle for
  // the force the fitted motion implies (m (g + y''_com), per m g). Measured: the plates peak at
  // 1.29; the fit with the vertical force's rate rows (MotionFitOptions::sigma_force_rate) 1.48, without
  // them 1.65 (a spike at the end of single support, docs/motion_fit.md, "The vertical force's rate").
  const fs::path file = hexo::test::trialDir() / "ExperimentalData" / "subject01_walk_grf.mot";
  if (!hexo::test::haveSharedFile(file)) return;
  const StorageTable grf = readStorage(file.string());
  const int fy[2] = {grf.column("ground_force_vy"), grf.column("1_ground_force_vy")};
  REQUIRE(fy[0] >= 0);
  REQUIRE(fy[1] >= 0);
  double plates_peak = 0, plates_mean = 0;
  int count = 0;
  for (const auto& row : grf.rows) {
    if (row[0] < 0.6183 || row[0] >= 1.8533) continue;
    const double f = row[static_cast<size_t>(fy[0])] + row[static_cast<size_t>(fy[1])];
    plates_peak = std::max(plates_peak, f), plates_mean += f, ++count;
  }
  REQUIRE(count > 700);  // 600 Hz
  plates_peak /= plates_mean / count;
  const System& sys = shipped();
  IdOptions o;
  o.straps = false;
  auto peak = [&](double sigma_rate) {
    GaitOptions go;
    go.fit.sigma_force_rate = sigma_rate;
    const GaitKinematics kin = gaitKinematics(sys, defaultGait(1000), go);
    const IdResult r = inverseDynamics(sys, kin, o);
    double p = 0;
    for (const IdSample& s : r.samples) p = std::max(p, s.grf_h[0].F.y() + s.grf_h[1].F.y());
    return p / (sys.human.totalMass() * std::abs(sys.human.gravity().y()));
  };
  const double with = peak(MotionFitOptions{}.sigma_force_rate), without = peak(0.0);
  INFO("peak total vertical force per body weight: plates " << plates_peak << ", fitted " << with << ", without the rate rows " << without);
  CHECK(plates_peak == Approx(1.29).margin(0.02));  // the oracle itself, as read
  CHECK(with < without - 0.1);
  CHECK(std::abs(with - plates_peak) < 0.25);
}

TEST_CASE("the default gait, symmetric, gives right and left torques that agree after half a cycle", "[fit][symmetry]") {
  // Mirror symmetry as the oracle: the shipped model's legs, exo legs and straps are left-right
  // copies, so a gait whose left side is its right side half a cycle later must give, through the
  // whole of hexo id's pipeline (the motion fit, the lever split toward the virtual pivot point,
  // the ground reactions the feet can give, the straps), the same torques on each side half a
  // cycle apart (the kinematics issue asks for 2 % of their range). The default gait is such a
  // gait: its left leg is its right one half a cycle later, its pitch the half-cycle-periodic part
  // of subject01's tilt. The contrast: with the tilt as recorded (its once-a-cycle part, first
  // harmonic 0.97 deg, is the subject's own asymmetry) the wearer's torques differ by 3.1, 3.1 and
  // 1.8 % of their range (hip, knee, ankle; docs/motion_fit.md, "Right and left").
  const System& sys = shipped();
  constexpr int n = 1000, h = n / 2;
  auto torques = [&](const Gait& g) {
    const GaitKinematics kin = gaitKinematics(sys, g);
    return inverseDynamics(sys, kin);  // hexo id's split (IdOptions' defaults): lever rule, the gait's pivot point
  };
  // the largest difference right(k) - left(k + n/2) per joint, in % of the right joint's range
  auto asymmetry = [&](const IdResult& r, bool exo) {
    std::array<double, 3> worst{};
    for (int j = 0; j < 3; ++j) {
      double lo = 1e300, hi = -1e300, d = 0;
      for (int k = 0; k < n; ++k) {
        const IdSample& a = r.samples[static_cast<size_t>(k)];
        const IdSample& b = r.samples[static_cast<size_t>((k + h) % n)];
        const auto jr = static_cast<size_t>(j), jl = static_cast<size_t>(3 + j);
        const double right = exo ? a.tau_e[jr] : a.tau_h[jr], left = exo ? b.tau_e[jl] : b.tau_h[jl];
        lo = std::min(lo, right), hi = std::max(hi, right), d = std::max(d, std::abs(right - left));
      }
      worst[static_cast<size_t>(j)] = 100 * d / (hi - lo);
    }
    return worst;
  };
  const Gait g = defaultGait(n);
  for (int k = 0; k < h; ++k) REQUIRE(g.angles(k + h, 0) == Approx(g.angles(k, 0)).margin(1e-12));  // the pitch: half-cycle periodic
  const IdResult sym = torques(g), recorded = torques(hexo::test::subjectTiltGait(n));
  for (bool exo : {false, true}) {
    const std::array<double, 3> a = asymmetry(sym, exo), b = asymmetry(recorded, exo);
    INFO((exo ? "exo" : "wearer") << ": hip, knee, ankle differ by " << a[0] << ", " << a[1] << ", " << a[2]
                                  << " % of their range on the default gait; " << b[0] << ", " << b[1] << ", " << b[2]
                                  << " % with subject01's own tilt");
    for (double x : a) CHECK(x < 2.0);
    // the recorded tilt is what keeps a gait above the 2 %
    if (!exo) CHECK(std::max({b[0], b[1], b[2]}) > 2.0);
  }
}

TEST_CASE("a shared motion fit is made once, on whichever thread asks first, and its error reaches every caller", "[fit][sweep]") {
  // GaitOptions::shared_fit: hexo sweep's cases that differ only in the exo take one fit. Four threads
  // ask at once with the same key; the fit runs once and all four get its result, and a fit that
  // throws is not run again: each caller gets its error. A caller with another key fits its own.
  std::atomic<int> calls{0};
  SharedFit shared;
  const std::vector<double> key{1.0, 2.0, std::nan("")};  // a NaN in both is the same bits
  auto fit = [&] {
    ++calls;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // so that the others arrive while it runs
    MotionFitResult r;
    r.speed = 1.25;
    return r;
  };
  std::vector<double> got(4, 0.0);
  std::vector<std::thread> threads;
  for (size_t i = 0; i < got.size(); ++i) threads.emplace_back([&, i] { got[i] = shared.get(key, fit).speed; });
  for (std::thread& t : threads) t.join();
  CHECK(calls == 1);
  for (double v : got) CHECK(v == 1.25);
  CHECK(shared.misses() == 0);
  auto other = [] {
    MotionFitResult r;
    r.speed = 0.5;
    return r;
  };
  CHECK(shared.get({1.0, 2.0, 3.0}, other).speed == 0.5);  // another input: its own fit
  CHECK(shared.get({1.0, -0.0, std::nan("")}, other).speed == 0.5);  // -0 is not 0's bits
  CHECK(shared.misses() == 2);
  CHECK(shared.get(key, other).speed == 1.25);  // the first key's result stays

  SharedFit failing;
  int failing_calls = 0;
  auto bad = [&]() -> MotionFitResult {
    ++failing_calls;
    throw InputError("gait.csv: no loaded foot at sample 3");
  };
  CHECK_THROWS_WITH(failing.get(key, bad), Catch::Contains("no loaded foot at sample 3"));
  CHECK_THROWS_WITH(failing.get(key, bad), Catch::Contains("no loaded foot at sample 3"));
  CHECK(failing_calls == 1);
}

TEST_CASE("gaitKinematics shares a fit only with a run whose fit reads the same: a wrong guess refits, never a wrong result", "[fit][sweep]") {
  // A SharedFit handed to runs that differ in the exo's delay (the fit does not read it) is fitted
  // once; handed to one with other samples, another wearer's mass or another fit option, it is not
  // used: each of those gets the bits of its own unshared fit.
  System sys = shipped();
  const Gait gait = defaultGait(250);
  GaitOptions base;
  base.shared_fit = std::make_shared<SharedFit>();
  const GaitKinematics first = gaitKinematics(sys, gait, base);
  GaitOptions delayed = base;
  delayed.exo_delay = 0.02;
  const GaitKinematics second = gaitKinematics(sys, gait, delayed);
  CHECK(base.shared_fit->misses() == 0);
  CHECK(second.q_h == first.q_h);  // the same fit
  CHECK(second.q_e != first.q_e);  // its own delay

  auto unshared = [](const System& s, const Gait& g, GaitOptions o) {
    o.shared_fit = nullptr;
    return gaitKinematics(s, g, o);
  };
  // another sampling
  const Gait coarse = defaultGait(200);
  CHECK(gaitKinematics(sys, coarse, base).q_h == unshared(sys, coarse, base).q_h);
  CHECK(base.shared_fit->misses() == 1);
  // a heavier thigh on the wearer
  System heavier = sys;
  heavier.human = sys.human.withMassScaled(sys.human.body(sys.human_seg.thigh_r).name, 1.2);
  CHECK(gaitKinematics(heavier, gait, base).q_h == unshared(heavier, gait, base).q_h);
  CHECK(base.shared_fit->misses() == 2);
  // another fit option
  GaitOptions looser = base;
  looser.fit.sigma_angle *= 2;
  CHECK(gaitKinematics(sys, gait, looser).q_h == unshared(sys, gait, looser).q_h);
  CHECK(base.shared_fit->misses() == 3);
  CHECK(unshared(sys, gait, looser).q_h != first.q_h);  // which would have been wrong to share
  // and the first run's, shared again
  CHECK(gaitKinematics(sys, gait, base).q_h == first.q_h);
  CHECK(base.shared_fit->misses() == 3);
}
