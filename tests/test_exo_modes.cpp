// The exo's assistance modes (IdOptions::exo_mode) and its design parameters (System::withExoDesign),
// against oracles that do not use the strap solve: one combined body of wearer and exo computed by
// the bare recursion, the zero-stiffness run of the paper's route, and closed-form strap stretches.
#include "alloc_counter.hpp"
#include "shipped.hpp"

#include <hexo/energetics.hpp>
#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/rnea.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

using namespace hexo;

namespace {
using hexo::test::shipped;
/// The default gait with the exo moving exactly as the wearer (no delay): the joints coincide.
const GaitKinematics& alignedKinematics() {
  static const GaitKinematics kin = [] {
    GaitOptions go;
    go.exo_delay = 0;
    go.fit.mode = MotionFitOptions::Mode::Off;
    return gaitKinematics(shipped(), defaultGait(200), go);
  }();
  return kin;
}
IdOptions modeOptions(ExoMode m, double hip = 0, double knee = 0, ExoLoad load = ExoLoad::Feet) {
  IdOptions o;
  o.exo_mode = m;
  o.exo_load = load;
  o.assist_hip = hip, o.assist_knee = knee;
  o.wearer_alone = true;
  return o;
}

/// Wearer and exo as one model: each wearer segment holds its exo segment rigidly (their frames
/// coincide when the joints do). Inertias about the common body origin add:
///   m = m_h + m_e,  m c = m_h c_h + m_e c_e,  I_O = I_O,h + I_O,e.
Model combinedBody(const System& sys) {
  std::vector<Body> b = sys.human.bodies();
  const Segments& H = sys.human_seg;
  const Segments& E = sys.exo_seg;
  const int hs[7] = {H.upper_body, H.thigh_r, H.shank_r, H.foot_r, H.thigh_l, H.shank_l, H.foot_l};
  const int es[7] = {E.upper_body, E.thigh_r, E.shank_r, E.foot_r, E.thigh_l, E.shank_l, E.foot_l};
  for (int k = 0; k < 7; ++k) {
    Inertia2& I = b[static_cast<size_t>(hs[k])].inertia;
    const Inertia2& Ie = sys.exo.body(es[k]).inertia;
    const double m = I.mass + Ie.mass, I_O = I.I_origin() + Ie.I_origin();
    I.com = (I.mass * I.com + Ie.mass * Ie.com) / m;
    I.mass = m;
    I.I_com = I_O - m * I.com.squaredNorm();
  }
  return Model(std::move(b), "combined", sys.human.gravity());
}

/// The combined body's joint torques in sample k, its feet loaded by both models' ground reactions as
/// the inverse dynamics gave them (each at its centre of pressure on the ground line).
VecX<double> combinedTorques(const Model& comb, const System& sys, const GaitKinematics& kin, size_t k, const IdSample& s) {
  Workspace<double> ws(comb);
  const auto i = static_cast<Eigen::Index>(k);
  forwardKinematics<double>(comb, ws, kin.q_h.row(i).transpose(), kin.qd_h.row(i).transpose(), kin.qdd_h.row(i).transpose());
  clearExternalForces(ws);
  for (int side = 0; side < 2; ++side)
    for (const FootReaction* f : {&s.grf_h[static_cast<size_t>(side)], &s.grf_e[static_cast<size_t>(side)]})
      if (f->loaded) addWorldForce<double>(ws, sys.human_seg.foot(side), f->F, Vec2<double>(f->cop_x, 0.0), f->free_moment);
  return backwardPass(comb, ws);
}
}  // namespace

TEST_CASE("exo modes: wearer + exo torques equal one combined body's, and passive leaves the exo's hips and knees at zero", "[id][exo_mode]") {
  const System& sys = shipped();
  const GaitKinematics& kin = alignedKinematics();
  const Model comb = combinedBody(sys);
  // the joints coincide: every exo body frame sits where the wearer's does
  {
    Workspace<double> wh(sys.human), we(sys.exo);
    forwardKinematics<double>(sys.human, wh, kin.q_h.row(37).transpose(), kin.qd_h.row(37).transpose(), kin.qdd_h.row(37).transpose());
    forwardKinematics<double>(sys.exo, we, kin.q_e.row(37).transpose(), kin.qd_e.row(37).transpose(), kin.qdd_e.row(37).transpose());
    REQUIRE((wh.X_W[static_cast<size_t>(sys.human_seg.shank_l)].p - we.X_W[static_cast<size_t>(sys.exo_seg.shank_l)].p).norm() < 1e-12);
  }
  for (int variant = 0; variant < 7; ++variant) {
    const ExoMode mode = variant < 4 ? std::array{ExoMode::Kinematic, ExoMode::Transparent, ExoMode::Passive, ExoMode::Assist}[static_cast<size_t>(variant)]
                                     : std::array{ExoMode::Transparent, ExoMode::Passive, ExoMode::Assist}[static_cast<size_t>(variant - 4)];
    const ExoLoad load = variant < 4 ? ExoLoad::Feet : ExoLoad::Wearer;
    INFO("mode " << exoModeName(mode) << (load == ExoLoad::Wearer ? ", the wearer carries the exo" : ""));
    InverseDynamics id(sys, modeOptions(mode, mode == ExoMode::Assist ? 0.3 : 0, mode == ExoMode::Assist ? 0.2 : 0, load));
    IdSample s = id.makeSample();
    double worst_sum = 0, worst_passive = 0, peak = 0, max_strap = 0;
    for (size_t k = 0; k < kin.t.size(); ++k) {
      id.compute(kin, k, s);
      const VecX<double> tc = combinedTorques(comb, sys, kin, k, s);
      for (size_t j = 0; j < 6; ++j) {
        // straps and belt are internal to the combined body: the two models' torques add up to its torque
        worst_sum = std::max(worst_sum, std::abs(s.tau_h[j] + s.tau_e[j] - tc[kHipR + static_cast<int>(j)]));
        peak = std::max(peak, std::abs(tc[kHipR + static_cast<int>(j)]));
        if (mode == ExoMode::Passive && j % 3 != 2) worst_passive = std::max(worst_passive, std::abs(s.tau_e[j]));
      }
      for (const StrapReaction& r : s.straps) max_strap = std::max(max_strap, r.F_E.norm());
    }
    CHECK(peak > 50);  // the check has torques to compare
    CHECK(worst_sum < 1e-9 * peak);
    if (mode == ExoMode::Passive) {
      CHECK(worst_passive < 1e-9);
      CHECK(max_strap > 10);  // the straps do carry the exo's legs
    }
    if (mode == ExoMode::Transparent) CHECK(max_strap == 0);
  }
}

TEST_CASE("exo load on the wearer: the exo's feet carry nothing, the wearer's feet carry its weight too", "[id][exo_mode]") {
  // over a periodic cycle the body's momentum returns, so the mean vertical force on it (ground and base
  // residual) is its weight; with the exo on the wearer it grows by the exo's weight
  const System& sys = shipped();
  const GaitKinematics& kin = alignedKinematics();
  double mean[2] = {0, 0}, exo_ground = 0, exo_residual = 0;
  for (int w = 0; w < 2; ++w) {
    InverseDynamics id(sys, modeOptions(ExoMode::Passive, 0, 0, w ? ExoLoad::Wearer : ExoLoad::Feet));
    IdSample s = id.makeSample();
    for (size_t k = 0; k < kin.t.size(); ++k) {
      id.compute(kin, k, s);
      mean[w] += (s.grf_h[0].F.y() + s.grf_h[1].F.y() + s.residual_h[1]) / static_cast<double>(kin.t.size());
      if (w) {
        for (const FootReaction& f : s.grf_e) exo_ground = std::max(exo_ground, f.F.norm());
        exo_residual = std::max(exo_residual, s.residual_e.norm());
      }
    }
  }
  const double g = -sys.human.gravity().y();
  // the periodic splines' accelerations average to zero over the samples within about 1e-3 of g
  CHECK(mean[0] == Approx(sys.human.totalMass() * g).epsilon(2e-3));
  CHECK(mean[1] - mean[0] == Approx(sys.exo.totalMass() * g).epsilon(2e-3));
  CHECK(exo_ground == 0);
  CHECK(exo_residual < 1e-9);
  CHECK_THROWS_WITH(InverseDynamics(sys, modeOptions(ExoMode::Kinematic, 0, 0, ExoLoad::Wearer)), Catch::Matchers::Contains("other than 'kinematic'"));
}

TEST_CASE("exo mode transparent: the wearer's torques are those without any strap force", "[id][exo_mode]") {
  const GaitKinematics& kin = alignedKinematics();
  // the oracle: the paper's route with straps of zero stiffness and damping (no strap force at all)
  const System loose = shipped().withStraps(0, 0);
  InverseDynamics ref(loose, IdOptions{});
  InverseDynamics id(shipped(), modeOptions(ExoMode::Transparent));
  IdSample a = ref.makeSample(), b = id.makeSample();
  double worst = 0, worst_exo = 0, worst_alone = 0;
  for (size_t k = 0; k < kin.t.size(); ++k) {
    ref.compute(kin, k, a);
    id.compute(kin, k, b);
    for (size_t j = 0; j < 6; ++j) {
      worst = std::max(worst, std::abs(a.tau_h[j] - b.tau_h[j]));
      worst_exo = std::max(worst_exo, std::abs(a.tau_e[j] - b.tau_e[j]));
      worst_alone = std::max(worst_alone, std::abs(b.tau_h_alone[j] - b.tau_h[j]));
    }
    CHECK(b.belt.norm() == 0);
  }
  CHECK(worst < 1e-9);
  CHECK(worst_exo < 1e-9);
  CHECK(worst_alone < 1e-9);
}

TEST_CASE("exo mode assist: the exo's hips and knees give the chosen share of the wearer's torque without the exo", "[id][exo_mode]") {
  const GaitKinematics& kin = alignedKinematics();
  InverseDynamics transparent(shipped(), modeOptions(ExoMode::Transparent));
  InverseDynamics assist(shipped(), modeOptions(ExoMode::Assist, 0.3, 0.2));
  InverseDynamics assist0(shipped(), modeOptions(ExoMode::Assist, 0, 0));
  InverseDynamics passive(shipped(), modeOptions(ExoMode::Passive));
  IdSample t = transparent.makeSample(), a = assist.makeSample(), a0 = assist0.makeSample(), p = passive.makeSample();
  double worst = 0, worst0 = 0, hip_peak = 0;
  for (size_t k = 0; k < kin.t.size(); ++k) {
    transparent.compute(kin, k, t);
    assist.compute(kin, k, a);
    assist0.compute(kin, k, a0);
    passive.compute(kin, k, p);
    for (size_t j : {0u, 1u, 3u, 4u}) {
      const double share = j % 3 == 0 ? 0.3 : 0.2;
      // the wearer alone: what the transparent exo leaves the wearer (another path through the code)
      worst = std::max(worst, std::abs(a.tau_e[j] - share * t.tau_h[j]));
      hip_peak = std::max(hip_peak, std::abs(t.tau_h[j]));
    }
    for (size_t j = 0; j < 6; ++j) worst0 = std::max(worst0, std::abs(a0.tau_h[j] - p.tau_h[j]));
  }
  CHECK(hip_peak > 20);
  CHECK(worst < 1e-9);
  CHECK(worst0 < 1e-12);  // a share of 0 is the passive exo
}

TEST_CASE("exo modes refuse what they cannot do", "[id][exo_mode]") {
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(InverseDynamics(shipped(), modeOptions(ExoMode::Passive, 0.3, 0)), Contains("act only in mode 'assist'"));
  CHECK_THROWS_WITH(InverseDynamics(shipped(), modeOptions(ExoMode::Assist, 3, 0)), Contains("[-1, 2]"));
  CHECK_THROWS_WITH(InverseDynamics(shipped().withStraps(0), modeOptions(ExoMode::Passive)), Contains("stiffness > 0"));
  System no_shank = shipped();
  std::erase_if(no_shank.straps, [&](const Strap& st) { return st.exo_body != no_shank.exo_seg.thigh_r; });  // the right thigh's strap only
  REQUIRE(no_shank.straps.size() == 1);
  CHECK_THROWS_WITH(InverseDynamics(no_shank, modeOptions(ExoMode::Passive)), Contains("no strap sits below the exo's knee_r"));
}

TEST_CASE("exo design: mass scale, and a knee axis off the wearer's stretches the shank strap by 2 |d| sin(knee / 2)", "[id][exo_design]") {
  const System& sys = shipped();
  const System heavy = sys.withExoDesign(2.0, Vec2<double>::Zero(), Vec2<double>::Zero());
  CHECK(heavy.exo.totalMass() == Approx(2 * sys.exo.totalMass()).epsilon(1e-12));
  CHECK(heavy.human.totalMass() == sys.human.totalMass());
  CHECK_THROWS_WITH(sys.withExoDesign(1.0, Vec2<double>(0.2, 0), Vec2<double>::Zero()), Catch::Matchers::Contains("at most 100 mm"));

  const Vec2<double> d(0.02, -0.01);  // the exo's knee axes 20 mm ahead of the wearer's and 10 mm below
  const System off = sys.withExoDesign(1.0, Vec2<double>::Zero(), d);
  const GaitKinematics& kin = alignedKinematics();  // same angles for both: only the axes differ
  InverseDynamics id(off, IdOptions{});
  IdSample s = id.makeSample();
  int shank_r = -1, thigh_r = -1;
  for (size_t i = 0; i < off.straps.size(); ++i) {
    if (off.straps[i].exo_body == off.exo_seg.shank_r) shank_r = static_cast<int>(i);
    if (off.straps[i].exo_body == off.exo_seg.thigh_r) thigh_r = static_cast<int>(i);
  }
  REQUIRE(shank_r >= 0);
  REQUIRE(thigh_r >= 0);
  double worst = 0, largest = 0, thigh = 0;
  for (size_t k = 0; k < kin.t.size(); ++k) {
    id.compute(kin, k, s);
    // exo shank point - wearer's shank point - R_shank r0 = R_thigh d - R_shank d, |.| = 2 |d| |sin(knee / 2)|
    const double knee = kin.q_h(static_cast<Eigen::Index>(k), kKneeR);
    const double expect = 2 * d.norm() * std::abs(std::sin(knee / 2));
    worst = std::max(worst, std::abs(s.straps[static_cast<size_t>(shank_r)].stretch.norm() - expect));
    largest = std::max(largest, expect);
    thigh = std::max(thigh, s.straps[static_cast<size_t>(thigh_r)].stretch.norm());
  }
  CHECK(largest > 0.01);  // the knee flexes by over 30 degrees
  CHECK(worst < 1e-12);
  CHECK(thigh < 1e-12);  // the thigh strap does not feel the knee axis
  // the standing pose loads no strap
  InverseDynamics still(off, IdOptions{});
  const VecX<double> z = VecX<double>::Zero(9);
  SupportState both;
  both.contact = {true, true};
  still.compute(z, z, z, z, z, z, both, s);
  for (const StrapReaction& r : s.straps) CHECK(r.stretch.norm() < 1e-12);
}

TEST_CASE("no heap allocation in a passive or assisting inverse-dynamics sample", "[id][alloc][exo_mode]") {
  if (!test::allocationCounterAvailable()) {
    WARN("skipped: the allocation counter is not available in sanitizer builds");
    return;
  }
  const GaitKinematics& kin = alignedKinematics();
  InverseDynamics passive(shipped(), modeOptions(ExoMode::Passive));
  InverseDynamics assist(shipped(), modeOptions(ExoMode::Assist, 0.3, 0.2));
  IdSample s = passive.makeSample();
  // the states as contiguous vectors (a row of the kinematics' matrices would be copied into one)
  std::vector<std::array<VecX<double>, 6>> x;
  for (size_t k = 0; k < 200; k += 7) {
    const auto i = static_cast<Eigen::Index>(k);
    x.push_back({kin.q_h.row(i).transpose(), kin.qd_h.row(i).transpose(), kin.qdd_h.row(i).transpose(), kin.q_e.row(i).transpose(),
                 kin.qd_e.row(i).transpose(), kin.qdd_e.row(i).transpose()});
  }
  test::CountAllocations guard;
  for (size_t n = 0; n < x.size(); ++n) {
    const auto& v = x[n];
    passive.compute(v[0], v[1], v[2], v[3], v[4], v[5], kin.support[n * 7], s);
    assist.compute(v[0], v[1], v[2], v[3], v[4], v[5], kin.support[n * 7], s);
  }
  CHECK(guard.count() == 0);
  bool any_double = false;
  for (size_t n = 0; n < x.size(); ++n) any_double = any_double || kin.support[n * 7].doubleSupport();
  CHECK(any_double);  // double support's split ran too
}

TEST_CASE("joint work: tau = A sin(w t), qd = B cos(w t) over a period gives W+ = A B / w, W- = -A B / w", "[id][energetics]") {
  // P = A B sin(w t) cos(w t) = (A B / 2) sin(2 w t): two positive and two negative half-waves of area A B / (2 w)
  const double A = 40, B = 3, T = 1.2, w = 2 * std::numbers::pi / T;
  const int n = 1000;  // a multiple of 4: the samples hit the peaks
  EnergeticsAccumulator acc;
  for (int k = 0; k < n; ++k) {
    const double t = T * k / n;
    std::array<double, 6> tau{}, qd{};
    tau.fill(A * std::sin(w * t));
    qd.fill(B * std::cos(w * t));
    tau[5] = 2.0, qd[5] = 0.5;  // constant power 1 W: W+ = T exactly
    acc.add(t, tau, qd);
  }
  acc.closeCycle(T);
  const auto r = acc.result();
  // the trapezoidal rule on a half-wave of 250 intervals is low by (pi / 250)^2 / 12 = 1.3e-5 of it
  const double trapezoid = std::pow(std::numbers::pi / 250, 2) / 12;
  CHECK(r[0].positive_work == Approx(A * B / w * (1 - trapezoid)).epsilon(1e-7));
  CHECK(r[0].negative_work == Approx(-A * B / w * (1 - trapezoid)).epsilon(1e-7));
  CHECK(r[0].peak_torque == Approx(A).epsilon(1e-12));
  CHECK(r[0].rms_torque == Approx(A / std::sqrt(2.0)).epsilon(1e-12));  // exact for equally spaced samples over a period
  CHECK(r[0].peak_power == Approx(A * B / 2).epsilon(1e-12));
  CHECK(r[5].positive_work == Approx(T).epsilon(1e-12));
  CHECK(r[5].negative_work == 0);
  // one interval crossing zero: the triangles on each side of the crossing
  const auto wk = intervalWork(2.0, 3.0, -1.0);  // zero at 1.5: +3 * 1.5 / 2, -1 * 0.5 / 2
  CHECK(wk[0] == Approx(2.25));
  CHECK(wk[1] == Approx(-0.25));
}

namespace {
/// The power balance of one model in sample k (an identity of its equations of motion, independent of how
/// the forces were found): what the joints and the base residual put in, q_dot^T tau, plus the power of every
/// external force, equals the rate of its mechanical energy,  d/dt (T + V) = sum_i v_i^T I_i a_i - sum_i m_i g . c_dot_i.
/// Returns the left side minus the right side, and the energy rate in `rate`.
struct WorldForce {
  int body;
  Vec2<double> F, p;
  double Mz;
};
double powerImbalance(const Model& m, const VecX<double>& q, const VecX<double>& qd, const VecX<double>& qdd, const Vec3<double>& residual,
                      const std::array<double, 6>& tau, const std::vector<WorldForce>& ext, double& rate) {
  Workspace<double> ws(m);
  forwardKinematics<double>(m, ws, q, qd, qdd);
  rate = 0;
  for (int i = 0; i < m.nb(); ++i) {
    const auto k = static_cast<size_t>(i);
    const Inertia2& I = m.body(i).inertia;
    rate += ws.v[k].dot(I.matrix() * ws.a[k]) - I.mass * m.gravity().dot(pointVelocity(ws, i, I.com));
  }
  double in = residual[0] * qd[kBaseX] + residual[1] * qd[kBaseY] + residual[2] * qd[kPitch];
  for (int j = 0; j < 6; ++j) in += tau[static_cast<size_t>(j)] * qd[kHipR + j];
  for (const WorldForce& f : ext) {
    const Vec2<double> p_B = ws.X_W[static_cast<size_t>(f.body)].applyInv(f.p);
    in += f.F.dot(pointVelocity(ws, f.body, p_B)) + f.Mz * ws.v[static_cast<size_t>(f.body)][0];
  }
  return in - rate;
}
}  // namespace

TEST_CASE("exo modes: the power balance of wearer and exo holds with the solved strap and belt forces", "[id][exo_mode][energy]") {
  // (with the belt's sign flipped on the exo the imbalance is 285 W: the check can fail)
  const System& sys = shipped();
  const GaitKinematics& kin = alignedKinematics();
  for (int variant = 0; variant < 4; ++variant) {
    const ExoMode mode = variant % 2 ? ExoMode::Assist : ExoMode::Passive;
    const ExoLoad load = variant < 2 ? ExoLoad::Feet : ExoLoad::Wearer;
    INFO("mode " << exoModeName(mode) << (load == ExoLoad::Wearer ? ", the wearer carries the exo" : ""));
    InverseDynamics id(sys, mode == ExoMode::Assist ? modeOptions(mode, 0.3, 0.2, load) : modeOptions(mode, 0, 0, load));
    IdSample s = id.makeSample();
    double worst = 0, peak_rate = 0, strap_power = 0;
    for (size_t k = 0; k < kin.t.size(); k += 3) {
      id.compute(kin, k, s);
      const auto i = static_cast<Eigen::Index>(k);
      const VecX<double> qh = kin.q_h.row(i).transpose(), vh = kin.qd_h.row(i).transpose(), ah = kin.qdd_h.row(i).transpose();
      const VecX<double> qe = kin.q_e.row(i).transpose(), ve = kin.qd_e.row(i).transpose(), ae = kin.qdd_e.row(i).transpose();
      // the forces on each model: straps at the midpoint of their attachment points, the belt at the exo's base origin, the ground
      Workspace<double> wh(sys.human), we(sys.exo);
      forwardKinematics<double>(sys.human, wh, qh, vh, ah);
      forwardKinematics<double>(sys.exo, we, qe, ve, ae);
      std::vector<WorldForce> on_h, on_e;
      for (size_t n = 0; n < sys.straps.size(); ++n) {
        const Strap& st = sys.straps[n];
        const Vec2<double> p = 0.5 * (pointPosition(we, st.exo_body, st.p_E) + pointPosition(wh, st.human_body, st.p_H));
        on_e.push_back({st.exo_body, s.straps[n].F_E, p, 0});
        on_h.push_back({st.human_body, -s.straps[n].F_E, p, 0});
        strap_power += std::abs(s.straps[n].F_E.dot(pointVelocity(we, st.exo_body, we.X_W[static_cast<size_t>(st.exo_body)].applyInv(p))));
      }
      const Vec2<double> o = we.X_W[static_cast<size_t>(sys.exo_seg.upper_body)].p;
      on_e.push_back({sys.exo_seg.upper_body, s.belt.head<2>(), o, s.belt[2]});
      on_h.push_back({sys.human_seg.upper_body, -s.belt.head<2>(), o, -s.belt[2]});
      for (int side = 0; side < 2; ++side) {
        const FootReaction &gh = s.grf_h[static_cast<size_t>(side)], &ge = s.grf_e[static_cast<size_t>(side)];
        if (gh.loaded) on_h.push_back({sys.human_seg.foot(side), gh.F, Vec2<double>(gh.cop_x, 0), gh.free_moment});
        if (ge.loaded) on_e.push_back({sys.exo_seg.foot(side), ge.F, Vec2<double>(ge.cop_x, 0), ge.free_moment});
      }
      double rh = 0, re = 0;
      worst = std::max({worst, std::abs(powerImbalance(sys.human, qh, vh, ah, s.residual_h, s.tau_h, on_h, rh)),
                        std::abs(powerImbalance(sys.exo, qe, ve, ae, s.residual_e, s.tau_e, on_e, re))});
      peak_rate = std::max({peak_rate, std::abs(rh), std::abs(re)});
    }
    CHECK(peak_rate > 50);     // W: the check has energy flows to balance
    CHECK(strap_power > 100);  // W, summed: the straps do work on the exo
    CHECK(worst < 1e-9 * peak_rate);
  }
}
