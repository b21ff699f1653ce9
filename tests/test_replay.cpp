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
