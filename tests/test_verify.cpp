// The forward verifier on the shipped model and default gait: the Newton-Euler torques on the
// DAE reference equal the torques its motion constraints needed; the full replay and the exo
// replay (wearer following the reference) reproduce the hip and knee angles; wrong torques fail.
#include "shipped.hpp"

#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/verify.hpp>

#include <catch2/catch.hpp>

using namespace hexo;

namespace {
using hexo::test::shipped;
/// The default gait's kinematics as these tests were calibrated on: the recorded angles with the
/// rolling base path, without the motion fit (GaitOptions::fit), and subject01's own pelvis tilt
/// (subjectTiltGait). With the fitted motion the thresholds below (the wrong-torque errors and
/// support departures) no longer all hold; that is the verifier issue's work (docs/motion_fit.md,
/// "The verifier"). Nor with the symmetric default gait's tilt: the open-loop replay's drift moves
/// with small changes of the motion, and on that gait the full replay's largest error over 50-250
/// samples was 0.04-1.46 deg, its support's departure 2-32 N, where this gait's is 0.002-0.08 deg
/// and 0.1-3.4 N (docs/verifier.md, "The symmetric default gait").
GaitOptions unfitted() {
  GaitOptions o;
  o.fit.mode = MotionFitOptions::Mode::Off;
  return o;
}
const GaitKinematics& kinematics() {
  static const GaitKinematics kin = gaitKinematics(shipped(), hexo::test::subjectTiltGait(100), unfitted());
  return kin;
}
VerifyOptions exoReplay() {
  VerifyOptions o;
  for (auto& j : o.replay_torque[0]) j = false;  // the wearer follows the reference
  return o;
}
double maxExoError(const VerifyResult& r) {
  double e = 0;
  for (const AngleError& a : r.error[1]) e = std::max({e, std::abs(a.min), std::abs(a.max)});
  return e;
}
}  // namespace

TEST_CASE("verifier: Newton-Euler and DAE torques agree on the reference, and the exo replay tracks it", "[verify]") {
  const VerifyResult r = verify(shipped(), kinematics(), exoReplay());
  REQUIRE(r.ok());
  CHECK(r.ne_vs_dae_max_abs_diff < 1e-4);  // N m at every output sample (the issue asks for 1e-3; about 6e-6 measured)
  CHECK(maxExoError(r) < 0.1);            // deg: the project's goal
  CHECK(r.within_paper_bands);
  CHECK(!r.support_corrected);
  // motion-driven in both runs: they differ only by each run's integration error (rtol 1e-8)
  for (const AngleError& a : r.error[0]) CHECK(std::abs(a.max) + std::abs(a.min) < 1e-4);
  REQUIRE(r.t.size() == 101);  // one cycle of 100 samples plus its end
  CHECK(r.replay.stats.steps > 0);
}

TEST_CASE("the full replay (wearer and exo torque-driven, the issue's default) tracks the reference, its support correcting nothing", "[verify]") {
  const VerifyResult r = verify(shipped(), kinematics(), VerifyOptions{});
  REQUIRE(r.ok());
  INFO("largest |error| " << r.max_abs_error_deg << " deg; support departed by " << r.support_change_moment << " N m, "
                          << r.support_change_force << " N");
  CHECK(r.max_abs_error_deg < 0.1);  // deg: the project's goal, every hip and knee of both
  CHECK(r.within_paper_bands);
  // the residual support is the reference's own elements (pitch motions, base spring-dampers):
  // with the right torques it applies what it applied in the reference (hundreds of N m and N)
  CHECK(r.support_change_moment < 1.0);
  CHECK(r.support_change_force < 1.0);
  CHECK(!r.support_corrected);
  double peak_moment = 0;
  for (int k = 0; k < r.support_moment.rows(); ++k) peak_moment = std::max(peak_moment, r.support_moment.row(k).cwiseAbs().maxCoeff());
  CHECK(peak_moment > 100.0);  // so that "it applied the same" is a statement about a support that works
}

TEST_CASE("the full replay fails deliberately wrong torques, and its support shows what it had to correct", "[verify]") {
  auto check_fails = [](const VerifyOptions& o) {
    const VerifyResult r = verify(shipped(), kinematics(), o);
    INFO("largest |error| " << r.max_abs_error_deg << " deg; support departed by " << r.support_change_moment << " N m, "
                            << r.support_change_force << " N");
    CHECK(!r.within_paper_bands);
    CHECK(r.max_abs_error_deg > 2.5);
    CHECK(r.support_change_moment > 10.0);
    CHECK(r.support_corrected);
  };
  SECTION("torques scaled by 1.05") {
    VerifyOptions o;
    o.torque_scale = 1.05;
    check_fails(o);
  }
  SECTION("torques scaled by 1.01") {
    VerifyOptions o;
    o.torque_scale = 1.01;
    check_fails(o);
  }
  SECTION("the wearer's thigh mass off by 10 %") {
    VerifyOptions o;
    o.id_mass_link = "H_thigh_r";
    o.id_mass_factor = 1.1;
    check_fails(o);
  }
  SECTION("the exo's thigh mass off by 10 %") {
    VerifyOptions o;
    o.id_mass_link = "E_thigh_r";
    o.id_mass_factor = 1.1;
    check_fails(o);
  }
  SECTION("strap forces left out of the inverse dynamics") {
    VerifyOptions o;
    o.id_straps = false;
    check_fails(o);
  }
}

TEST_CASE("verifier fails deliberately wrong torques", "[verify]") {
  SECTION("torques scaled by 1.05") {
    VerifyOptions o = exoReplay();
    o.torque_scale = 1.05;
    const VerifyResult r = verify(shipped(), kinematics(), o);
    CHECK(!r.within_paper_bands);
    CHECK(maxExoError(r) > 2.5);
  }
  SECTION("a link's mass off by 10 %") {
    // The exo is strapped to a wearer who follows the reference: the straps hold it near its
    // reference, so its error stays about half a degree (exo hip -0.51 deg, at the band's edge: the
    // full replay above is the sharp test, 184 deg). The support shows the correction: 12 N m of
    // pitch moment (9.5 % of its peak) against 0.002 N m with the right torques.
    VerifyOptions o = exoReplay();
    o.id_mass_link = "E_thigh_r";
    o.id_mass_factor = 1.1;
    const VerifyResult r = verify(shipped(), kinematics(), o);
    CHECK(r.ne_vs_dae_max_abs_diff > 0.1);
    CHECK(maxExoError(r) > 0.1);  // the project's goal
    CHECK(r.support_change_moment > 1.0);
    CHECK(r.support_corrected);  // and the verifier says so
  }
  SECTION("strap forces left out of the inverse dynamics") {
    VerifyOptions o = exoReplay();
    o.id_straps = false;
    const VerifyResult r = verify(shipped(), kinematics(), o);
    CHECK(r.ne_vs_dae_max_abs_diff > 1.0);
    CHECK(!r.within_paper_bands);
  }
}

TEST_CASE("results are identical run to run", "[verify][determinism]") {
  const GaitKinematics kin = gaitKinematics(shipped(), defaultGait(60), unfitted());
  const VerifyResult a = verify(shipped(), kin, exoReplay()), b = verify(shipped(), kin, exoReplay());
  REQUIRE(a.ok());
  CHECK(a.replay.stats.steps == b.replay.stats.steps);
  CHECK(a.sim_q_e == b.sim_q_e);  // bit for bit
  CHECK(a.tau_ne_h == b.tau_ne_h);
  const IdResult x = inverseDynamics(shipped(), kin), y = inverseDynamics(shipped(), kin);
  for (size_t k = 0; k < x.samples.size(); ++k) {
    CHECK(x.samples[k].tau_h == y.samples[k].tau_h);
    CHECK(x.samples[k].tau_e == y.samples[k].tau_e);
  }
}

TEST_CASE("the full replay (wearer and exo torque-driven) integrates to the end of the cycle", "[verify][solver]") {
  // Regression: with SUNDIALS' KLU refactoring on stale pivots, Newton failed down to the minimum
  // step at about 0.09 s of this replay (IDA_CONV_FAIL) at every tolerance from 1e-7 to 1e-9; the
  // dense LU integrated it. (With the support recorded, open loop, the replay's angles leave the
  // paper's bands: docs/verifier.md.)
  static const GaitKinematics kin = gaitKinematics(shipped(), defaultGait(250), unfitted());
  VerifyOptions o;
  o.replay_support = ReplaySupport::Recorded;  // the run in which it was found
  const VerifyResult r = verify(shipped(), kin, o);
  REQUIRE(r.reference.ok);
  INFO("replay: " << r.replay.message);
  CHECK(r.replay.ok);
  CHECK(r.sim_q_h.rows() == static_cast<Eigen::Index>(r.t.size()));
}
