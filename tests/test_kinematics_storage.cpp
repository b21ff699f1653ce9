// Kinematics that are not stored (GaitOptions::stored false, GaitKinematics::source): every sample
// evaluated from what it is computed from gives, to the bit, what the stored tables hold, on each
// kind of base path (a periodic gait's harmonics, a smoothed rolling path, a recorded one), with
// and without the motion fit, with a lumbar angle and an input filter (docs/performance.md, "Memory").
#include "shipped.hpp"

#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <string>

using namespace hexo;

namespace {
using hexo::test::shipped;

/// The default cycle repeated twice as a plain recording of n samples per cycle (no events, no base
/// path: contacts from the feet's heights, the base from the feet rolling), with a lumbar angle.
Gait twoCycles(int per_cycle) {
  const Gait one = defaultGait(per_cycle);
  Gait g;
  g.name = "two cycles";
  const int n = 2 * per_cycle;
  g.t.resize(static_cast<size_t>(n));
  g.angles.resize(n, kNumAngles);
  g.lumbar.resize(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    g.t[static_cast<size_t>(k)] = one.period * k / per_cycle;
    g.angles.row(k) = one.angles.row(k % per_cycle);
    g.lumbar[static_cast<size_t>(k)] = 0.05 * std::sin(2 * std::numbers::pi * g.t[static_cast<size_t>(k)] / one.period);
  }
  return g;
}

/// Every table of a and b equal, number for number (not within a tolerance).
void requireSameTables(const GaitKinematics& a, const GaitKinematics& b) {
  REQUIRE(a.t == b.t);
  REQUIRE(a.support.size() == b.support.size());
  for (size_t k = 0; k < a.support.size(); ++k) {
    CHECK(a.support[k].contact == b.support[k].contact);
    CHECK(a.support[k].ds_fraction == b.support[k].ds_fraction);
  }
  const Eigen::MatrixXd* ta[7] = {&a.q_h, &a.qd_h, &a.qdd_h, &a.q_e, &a.qd_e, &a.qdd_e, &a.lumbar};
  const Eigen::MatrixXd* tb[7] = {&b.q_h, &b.qd_h, &b.qdd_h, &b.q_e, &b.qd_e, &b.qdd_e, &b.lumbar};
  for (int i = 0; i < 7; ++i) {
    INFO("table " << i);
    REQUIRE(ta[i]->rows() == tb[i]->rows());
    REQUIRE(ta[i]->cols() == tb[i]->cols());
    if (ta[i]->size() > 0) CHECK((*ta[i] - *tb[i]).cwiseAbs().maxCoeff() == 0.0);
  }
}

void checkCase(const std::string& what, const Gait& g, GaitOptions o, bool fitted) {
  INFO(what);
  const System& sys = shipped();
  o.stored = true;
  const GaitKinematics stored = gaitKinematics(sys, g, o);
  REQUIRE(stored.fit.applied == fitted);
  o.stored = false;
  const GaitKinematics kin = gaitKinematics(sys, g, o);
  const auto n = static_cast<size_t>(g.t.size());
  // nothing per sample but the times and the support states
  REQUIRE(!kin.stored());
  CHECK(kin.q_h.rows() == 0);
  CHECK(kin.qdd_e.rows() == 0);
  CHECK(kin.lumbar.rows() == 0);
  CHECK(kin.hasLumbar() == stored.hasLumbar());
  CHECK(kin.speed == stored.speed);
  CHECK(kin.fit.applied == stored.fit.applied);
  CHECK(kin.fit.max_change == stored.fit.max_change);
  CHECK(kin.fit.max_slide == stored.fit.max_slide);
  // all samples at once, and in blocks that do not divide the recording (one thread, where the
  // stored tables' halves were filled on two: GaitOptions::threads' default)
  GaitKinematics all;
  kin.rows(0, n, all);
  requireSameTables(all, stored);
  GaitOptions one_thread = o;
  one_thread.stored = true, one_thread.threads = 1;
  requireSameTables(gaitKinematics(sys, g, one_thread), stored);
  CHECK(all.period == stored.period);
  GaitKinematics block;
  for (size_t first = 0; first < n; first += 77) {
    const size_t count = std::min<size_t>(77, n - first);
    kin.rows(first, count, block);
    REQUIRE(block.t.size() == count);
    for (size_t i = 0; i < count; ++i)
      for (int c = 0; c < kNumCoords; ++c) {
        const auto ki = static_cast<Eigen::Index>(first + i), ii = static_cast<Eigen::Index>(i);
        if (block.q_h(ii, c) != stored.q_h(ki, c) || block.qdd_e(ii, c) != stored.qdd_e(ki, c)) FAIL("sample " << first + i << " coordinate " << c);
      }
  }
  // every 5th sample, and a slice, as the stored kinematics give them
  std::vector<size_t> picked;
  for (size_t k = 0; k < n; k += 5) picked.push_back(k);
  requireSameTables(pickRows(kin, picked), pickRows(stored, picked));
  if (stored.period == 0) requireSameTables(sliceKinematics(kin, {n / 3, n / 2}), sliceKinematics(stored, {n / 3, n / 2}));
  // the inverse dynamics of a sample evaluated where it is asked for
  System with_torso = sys;
  if (stored.hasLumbar()) with_torso.torso = Torso{20.0, 1.2, Vec2<double>(0, 0.15), Vec2<double>(0, 0.3), 0.0};
  InverseDynamics a(with_torso), b(with_torso);
  IdSample sa = a.makeSample(), sb = b.makeSample();
  for (size_t k = 0; k < n; k += n / 7) {
    a.compute(stored, k, sa);
    b.compute(kin, k, sb);
    CHECK(sa.tau_h == sb.tau_h);
    CHECK(sa.tau_e == sb.tau_e);
    CHECK(sa.residual_h == sb.residual_h);
  }
}
}  // namespace

TEST_CASE("kinematics not stored give every sample as the stored ones, to the bit: the default gait", "[gait][memory]") {
  GaitOptions fitted, none;
  none.fit.mode = MotionFitOptions::Mode::Off;
  checkCase("default gait, fitted (periodic: the base's harmonics and the fit's correction)", defaultGait(400), fitted, true);
  checkCase("default gait, not fitted", defaultGait(400), none, false);
  GaitOptions delayed = none;
  delayed.exo_delay = 0.0371;  // between samples: the exo's angles from the splines between their knots
  checkCase("default gait, a delay between samples", defaultGait(400), delayed, false);
}

TEST_CASE("kinematics not stored give every sample as the stored ones, to the bit: recordings", "[gait][memory]") {
  GaitOptions fitted, none;
  fitted.fit.knot_spacing = 0.1;  // fewer knots than the default's: the same code, a quicker fit
  none.fit.mode = MotionFitOptions::Mode::Off;
  const Gait rec = twoCycles(200);
  checkCase("a recording with a lumbar angle, contacts from heights, fitted (smoothed rolling base path)", rec, fitted, true);
  GaitOptions filtered = none;
  filtered.input_cutoff = 6;
  checkCase("the same filtered, not fitted", rec, filtered, false);
  // a recorded base path: the stored run's own rolling path, as a recording would give one
  Gait with_base = rec;
  {
    const GaitKinematics k = gaitKinematics(shipped(), rec, none);
    with_base.has_base = true;
    with_base.base = k.q_h.leftCols(2);
  }
  checkCase("a recorded base path (auto: not fitted)", with_base, GaitOptions{}, false);
  GaitOptions full = fitted;
  full.fit.mode = MotionFitOptions::Mode::Full;
  checkCase("a recorded base path, fitted (its correction and a belt speed)", with_base, full, true);
}

TEST_CASE("kinematics not stored: samples out of the recording are refused", "[gait][memory]") {
  GaitOptions o;
  o.stored = false;
  const GaitKinematics kin = gaitKinematics(shipped(), defaultGait(100), o);
  GaitKinematics block;
  CHECK_THROWS_AS(kin.rows(90, 11, block), InputError);
  CHECK_THROWS_AS(pickRows(kin, {100}), InputError);
  kin.rows(90, 10, block);
  CHECK(block.t.size() == 10);
  CHECK(block.period == 0);
}
