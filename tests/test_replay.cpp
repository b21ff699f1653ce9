// Replaying hexo id's torques (verifyTorques, docs/verifier.md): the pieces that can be checked
// against something independent. The DAE along the placed motion is an independent formulation
// (absolute coordinates, Lagrange multipliers, penalty contact); where it and the recursion see the
// same forces (the straps, a swinging leg) their torques must agree.
#include "shipped.hpp"

#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/tables.hpp>
#include <hexo/verify.hpp>

#include <catch2/catch.hpp>

#include <cmath>

using namespace hexo;

namespace {
using hexo::test::shipped;
struct Run {
  GaitKinematics kin;
  IdResult id;
  VerifyResult r;
};
const Run& defaultRun() {
  static const Run run = [] {
    Run x;
    x.kin = gaitKinematics(shipped(), defaultGait(100));
    x.id = inverseDynamics(shipped(), x.kin);  // hexo id's options (IdOptions' defaults)
    // the motion the recursion saw, only sunk (no slip, whose accelerations the recursion did not
    // see), the bases held to it by a stiff support (100 rad/s), whatever force that takes
    VerifyOptions o;
    o.support_omega = 100.0;
    o.placement_slip = false;
    x.r = verifyTorques(shipped(), x.kin, replayTorques(x.id), o);
    return x;
  }();
  return run;
}
/// Samples k with the foot `side` in swing from k - 8 to k + 8 (the middle of the swing, 100 ms
/// from its contact transitions on the 100-sample cycle).
bool midSwing(const GaitKinematics& kin, size_t k, int side) {
  if (k < 8 || k + 8 >= kin.t.size()) return false;
  for (size_t i = k - 8; i <= k + 8; ++i)
    if (kin.support[i].contact[static_cast<size_t>(side)]) return false;
  return true;
}
/// Frames where no swinging foot touches the ground in the DAE (the placement's sink can put a foot
/// that the fitted motion swings a millimetre above the ground on it).
bool followed(const System& sys, const GaitKinematics& kin, const SimFrame& f, size_t k) {
  const FrameGround g = frameGround(sys, f);
  for (size_t foot = 0; foot < 4; ++foot)
    if (!kin.support[k].contact[foot % 2] && g.foot[foot].norm() > 0) return false;
  return true;
}
}  // namespace

TEST_CASE("the DAE along hexo id's placed motion pulls the straps as hexo id does", "[verify][replay]") {
  const Run& run = defaultRun();
  const VerifyResult& r = run.r;
  REQUIRE(r.reference.ok);
  REQUIRE(r.reference.frames.size() == run.kin.t.size());
  // the straps' rest offsets follow the two models' different placements on the compliant ground
  // (without them the exo, sinking less, stretched them by about 4 N: the swinging leg's torques
  // then differed by 3 N m, and the replay's swing leg drifted by 14 degrees)
  double worst = 0;
  int samples = 0;
  for (size_t k = 5; k < run.kin.t.size(); ++k) {  // after the start's settling (the support's 800 N at the second sample)
    if (!followed(shipped(), run.kin, r.reference.frames[k], k)) continue;
    ++samples;
    for (size_t j = 0; j < shipped().straps.size(); ++j) {
      const double d = (r.reference.frames[k].spring_force[j] - run.id.samples[k].straps[j].F_E).norm();
      worst = std::max(worst, d);
    }
  }
  INFO(samples << " samples followed; largest strap force difference " << worst << " N");
  REQUIRE(samples >= 30);
  // N, of strap forces up to 17 N: the bases, held to their placed paths by springs, leave them by
  // (support force) / stiffness, which stretches all four straps alike (2.3 N measured; without the
  // rest offsets 4 N and more)
  CHECK(worst < 2.5);
}

TEST_CASE("a swinging leg needs in the DAE the hip and knee torques hexo id computed", "[verify][replay]") {
  // In swing a leg's torques depend on its motion, the hip's and the straps alone (no ground): the
  // recursion and the DAE's multipliers must agree there.
  const Run& run = defaultRun();
  const VerifyResult& r = run.r;
  REQUIRE(r.reference.ok);
  int samples = 0;
  double worst = 0;
  for (size_t k = 0; k < run.kin.t.size(); ++k)
    for (int side = 0; side < 2; ++side) {
      if (!midSwing(run.kin, k, side) || !followed(shipped(), run.kin, r.reference.frames[k], k)) continue;
      ++samples;
      for (int j : {3 * side, 3 * side + 1}) {  // hip, knee of that side
        const auto row = static_cast<Eigen::Index>(k);
        const double d = std::max(std::abs(r.tau_dae_h(row, j) - r.tau_ne_h(row, j)), std::abs(r.tau_dae_e(row, j) - r.tau_ne_e(row, j)));

        worst = std::max(worst, d);
      }
    }
  INFO(samples << " mid-swing samples, largest hip/knee torque difference " << worst << " N m");
  REQUIRE(samples >= 20);
  CHECK(worst < 1.5);  // N m, of swing torques up to 24 N m
}

TEST_CASE("the torques of an id.csv are those of the run that wrote it", "[verify][replay]") {
  const Run& run = defaultRun();
  const std::string text = idCsv(shipped(), run.kin, run.id);
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "hexo_test_replay_id.csv";
  writeFileAtomic(path, text);
  const ReplayTorques a = replayTorques(run.id), b = replayTorques(readIdCsv(path.string()), run.kin.t);
  for (int s = 0; s < 2; ++s) {
    const auto su = static_cast<size_t>(s);
    CHECK((a.tau[su] - b.tau[su]).cwiseAbs().maxCoeff() < 1e-6 * (1 + a.tau[su].cwiseAbs().maxCoeff()));
    CHECK((a.ground[su] - b.ground[su]).cwiseAbs().maxCoeff() < 1e-6 * (1 + a.ground[su].cwiseAbs().maxCoeff()));
  }
  SECTION("a time the file does not have is an input error naming the file") {
    std::vector<double> t = run.kin.t;
    t[3] += 1e-3;
    CHECK_THROWS_WITH(replayTorques(readIdCsv(path.string()), t), Catch::Contains(path.string()) && Catch::Contains("no row at time"));
  }
  SECTION("a missing column is an input error naming it") {
    std::string cut = text;
    const auto at = cut.find("exo_knee_l_torque_Nm");
    cut.replace(at, std::string("exo_knee_l_torque_Nm").size(), "exo_knee_l_moment");
    writeFileAtomic(path, cut);
    CHECK_THROWS_WITH(replayTorques(readIdCsv(path.string()), run.kin.t), Catch::Contains("no column 'exo_knee_l_torque_Nm'"));
  }
  std::filesystem::remove(path);
}

TEST_CASE("the verifier's reference and replay give the same bits on two threads as on one", "[verify][replay]") {
  // VerifyOptions::parallel runs the DAE along the placed motion and the replay side by side: they
  // must share nothing (each its own IDA, KLU and splines), so the results are those of one thread
  const Run& run = defaultRun();
  const ReplayTorques torques = replayTorques(run.id);
  VerifyOptions o;  // defaultRun()'s
  o.support_omega = 100.0;
  o.placement_slip = false;
  o.parallel = false;
  const VerifyResult one = verifyTorques(shipped(), run.kin, torques, o);
  o.parallel = true;
  const VerifyResult two = verifyTorques(shipped(), run.kin, torques, o);
  REQUIRE(one.replay.ok);
  REQUIRE(two.replay.ok);
  REQUIRE(one.sim_q_h.rows() == static_cast<Eigen::Index>(run.kin.t.size()));
  CHECK(one.reference.stats.steps == two.reference.stats.steps);
  CHECK(one.replay.stats.steps == two.replay.stats.steps);
  CHECK(one.sim_q_h == two.sim_q_h);
  CHECK(one.sim_q_e == two.sim_q_e);
  CHECK(one.tau_dae_h == two.tau_dae_h);
  CHECK(one.max_abs_error_deg == two.max_abs_error_deg);
  CHECK(one.replay_support[0].peak_force == two.replay_support[0].peak_force);
}

namespace {
/// RMS of |given - needed| over one model's hips and knees (joints 0, 1, 3, 4) at the samples k and
/// joints j where pick(k, j) holds.
template <class Pick> double torqueMismatchRms(const VerifyResult& r, bool exo, Pick pick) {
  const Eigen::MatrixXd& given = exo ? r.tau_ne_e : r.tau_ne_h;
  const Eigen::MatrixXd& needed = exo ? r.tau_dae_e : r.tau_dae_h;
  double sum = 0;
  int n = 0;
  for (Eigen::Index k = 0; k < given.rows(); ++k)
    for (int j : {0, 1, 3, 4})
      if (pick(static_cast<size_t>(k), j)) sum += (given(k, j) - needed(k, j)) * (given(k, j) - needed(k, j)), ++n;
  return n ? std::sqrt(sum / n) : 0.0;
}
}  // namespace

TEST_CASE("wrong torques in an id.csv show in the verifier: a wrong split and a wrong exo mass", "[verify][replay]") {
  // The verifier's reference is the DAE along the placed motion, every joint motion-driven: the
  // torques it needs are the contact model's whatever torques are given (the placement takes only
  // their total vertical reaction, which no split changes). Torques that a wrong split or a wrong
  // exo mass made must be further from them than hexo id's, where those errors act.
  const Run& run = defaultRun();
  VerifyOptions o;
  o.support_omega = 100.0;
  o.placement_slip = false;
  auto double_support = [&](size_t k, int) { return run.kin.support[k].contact[0] && run.kin.support[k].contact[1]; };
  // (All of it on the leading foot instead: 48 N m RMS against hexo id's 34 N m, only 1.4 times:
  // the contact model's own split loads the leading foot more than hexo id's lever rule does,
  // docs/verifier.md.)
  SECTION("all of double support's load on the trailing foot") {
    MeasuredReactions one_foot(run.id.samples.size());
    for (size_t k = 0; k < one_foot.size(); ++k) {
      one_foot[k] = run.id.samples[k].grf_h;
      if (!double_support(k, 0)) continue;
      // the trailing foot (the one further back) carries both feet's force at its own centre of pressure
      const size_t trail = run.id.samples[k].grf_h[0].cop_x < run.id.samples[k].grf_h[1].cop_x ? 0 : 1;
      one_foot[k][trail].F += one_foot[k][1 - trail].F, one_foot[k][trail].loaded = true;
      one_foot[k][1 - trail] = FootReaction{};
    }
    const IdResult wrong = inverseDynamics(shipped(), run.kin, run.id.options, &one_foot);
    const VerifyResult w = verifyTorques(shipped(), run.kin, replayTorques(wrong), o);
    REQUIRE(w.reference.ok);
    const double right_ds = torqueMismatchRms(run.r, false, double_support), wrong_ds = torqueMismatchRms(w, false, double_support);
    INFO("wearer's hips and knees in double support, RMS |given - needed|: hexo id's split " << right_ds << " N m, all on the trailing foot "
                                                                                             << wrong_ds << " N m");
    CHECK(wrong_ds > 2 * right_ds);  // measured 86 against 34 N m
    // the verifier's own figures by phase (R.torque_diff_rms): the split acts in double support only,
    // so the loaded leg of single support and the swinging leg keep hexo id's differences
    const auto &a = run.r.torque_diff_rms[0], &b = w.torque_diff_rms[0];
    CHECK(b[VerifyResult::kDoubleSupport] > 2 * a[VerifyResult::kDoubleSupport]);
    CHECK(b[VerifyResult::kStanceLeg] == Approx(a[VerifyResult::kStanceLeg]).margin(1e-6));
    CHECK(b[VerifyResult::kSwingLeg] == Approx(a[VerifyResult::kSwingLeg]).margin(1e-6));
  }
  SECTION("an exo 50 % too heavy") {
    // in mid-swing, where the exo's leg torques depend on its own masses and the straps alone (the
    // straps' forces are the placed motion's, the same in both). A 10 % error does not show: it
    // changes the exo's swing torques by about 0.3 N m, under the 0.40 N m RMS by which hexo id's
    // own differ from the placed motion's (0.38 N m with it; 25 %: 0.51, 50 %: 0.92, doubled: 1.87)
    auto swing_leg = [&](size_t k, int j) {
      return midSwing(run.kin, k, j / 3) && followed(shipped(), run.kin, run.r.reference.frames[k], k);
    };
    const System heavy = shipped().withExoDesign(1.5, Vec2<double>::Zero(), Vec2<double>::Zero());
    const IdResult wrong = inverseDynamics(heavy, run.kin);
    const VerifyResult w = verifyTorques(shipped(), run.kin, replayTorques(wrong), o);
    REQUIRE(w.reference.ok);
    const double right_swing = torqueMismatchRms(run.r, true, swing_leg), wrong_swing = torqueMismatchRms(w, true, swing_leg);
    INFO("exo's swinging hip and knee, RMS |given - needed|: the right exo " << right_swing << " N m, 50 % too heavy " << wrong_swing << " N m");
    // the wearer's torques do not depend on the exo's masses (the straps' forces are the motions'):
    // its differences move only through the placement, where the heavier exo's ground reactions sink
    // the exo deeper and the straps' rest offsets follow (0.1 % measured)
    for (int p : {VerifyResult::kDoubleSupport, VerifyResult::kStanceLeg, VerifyResult::kSwingLeg})
      CHECK(w.torque_diff_rms[0][static_cast<size_t>(p)] == Approx(run.r.torque_diff_rms[0][static_cast<size_t>(p)]).epsilon(0.01));
    CHECK(w.torque_diff_rms[1][VerifyResult::kSwingLeg] > run.r.torque_diff_rms[1][VerifyResult::kSwingLeg]);
    CHECK(wrong_swing > 1.8 * right_swing);  // measured 0.92 against 0.40 N m: the error adds about 0.8 N m RMS to the placement's own 0.40
  }
}

TEST_CASE("the replay carries a table of the torques its contact model needs: 1000 samples stay inside the paper's bands", "[verify][replay]") {
  // The open-loop replay is sensitive (docs/verifier.md, "How exact the replayed torques must be"),
  // but not beyond what a dense table of consistent torques meets. The torques the reference needs
  // along the placed motion (tau_dae), given back as the table to replay with the same placement,
  // stay inside the paper's bands at 1000 samples of the default cycle (measured: every hip and knee
  // within 1.2 deg; at 250 samples they leave the bands at 0.81 s, at 2000 they stay within 0.17 deg;
  // docs/verifier.md, "The contact model's own torques, replayed as a table"). hexo id's own torques
  // are not these (its split is not the contact model's), which is what `hexo verify` measures.
  const System& sys = shipped();
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(1000));
  const IdResult id = inverseDynamics(sys, kin);
  const ReplayTorques given = replayTorques(id);
  const VerifyResult first = verifyTorques(sys, kin, given);
  REQUIRE(first.reference.ok);
  REQUIRE(first.tau_dae_h.rows() == static_cast<Eigen::Index>(kin.t.size()));
  ReplayTorques own = given;  // the same ground reactions, so the same placement
  own.tau[0] = first.tau_dae_h, own.tau[1] = first.tau_dae_e;
  const VerifyResult second = verifyTorques(sys, kin, own);
  REQUIRE(second.ok());
  INFO("hexo id's torques: largest |given - needed| " << first.ne_vs_dae_max_abs_diff << " N m, out of the bands at " << first.first_outside_bands_s
                                                        << " s; the contact model's own: " << second.ne_vs_dae_max_abs_diff << " N m, largest error "
                                                        << second.max_abs_error_deg << " deg, out of the bands at " << second.first_outside_bands_s << " s");
  CHECK(first.ne_vs_dae_max_abs_diff > 10);      // the two tables differ: hexo id's are not the contact model's
  CHECK(second.ne_vs_dae_max_abs_diff < 1e-6);   // the same placement and reference: given is needed
  CHECK(second.within_paper_bands);
  CHECK(second.max_abs_error_deg < 2.0);         // measured 1.2 deg; the margin for another machine's round-off in a sensitive replay
  // and the check can fail: the same table 1 % too large leaves the bands
  ReplayTorques large = own;
  for (auto& tau : large.tau) tau *= 1.01;
  const VerifyResult third = verifyTorques(sys, kin, large);
  INFO("1 % too large: largest error " << third.max_abs_error_deg << " deg, out of the bands at " << third.first_outside_bands_s << " s");
  CHECK_FALSE(third.within_paper_bands);
}
