// Inverse dynamics over a gait: momentum balance, straps, the paper's fixed base (D-H chain at
// the toe) against the floating base with ground reactions, the double-support split, and no
// heap allocation in the recursion or a whole sample.
#include "alloc_counter.hpp"
#include "shipped.hpp"
#include "fixtures.hpp"

#include <hexo/dh.hpp>
#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/rnea.hpp>
#include <hexo/rnea_batch.hpp>
#include <hexo/subject_model.hpp>
#include <hexo/system.hpp>

#include <catch2/catch.hpp>

#include <random>

using namespace hexo;

namespace {
/// The splits' own algebra (totals kept, forces on their lines) holds before the feasibility clip
/// that keeps each centre of pressure on its foot and each force in its friction cone
/// (IdOptions::feasible_grf); these tests check the algebra. They start from Ren's split with the
/// anterior share (not IdOptions' defaults, hexo id's lever rule and pivot point), and each sets the
/// split it tests.
IdOptions unclipped() {
  IdOptions o;
  o.split = SplitMethod::Ren;
  o.horizontal = HorizontalSplit::Share;
  o.feasible_grf = false;
  return o;
}

using hexo::test::shipped;
/// Linear and angular momentum (about the world origin) of a model.
Vec3<double> momentum(const Model& m, const Workspace<double>& ws) {
  Vec3<double> h = Vec3<double>::Zero();
  for (int i = 0; i < m.nb(); ++i) {
    const Inertia2& I = m.body(i).inertia;
    const Vec2<double> c = pointPosition(ws, i, I.com), v = pointVelocity(ws, i, I.com);
    h[0] += I.I_com * ws.v[static_cast<size_t>(i)][0] + I.mass * cross2(c, v);
    h.tail<2>() += I.mass * v;
  }
  return h;
}
}  // namespace

TEST_CASE("whole-body momentum balance: ground + straps + gravity = rate of momentum", "[id][momentum]") {
  const System& sys = shipped();
  const Gait gait = defaultGait(2000);
  const GaitKinematics kin = gaitKinematics(sys, gait);
  const IdResult r = inverseDynamics(sys, kin);
  Workspace<double> ws_h(sys.human), ws_e(sys.exo);
  const double dt = gait.period / 2000;
  auto mom = [&](const Model& m, Workspace<double>& ws, const Eigen::MatrixXd& q, const Eigen::MatrixXd& qd, int k) {
    const int w = (k + 2000) % 2000;
    VecX<double> qk = q.row(w).transpose();
    if (k >= 2000) qk[kBaseX] += kin.speed * gait.period;  // the base advances by one stride per cycle
    if (k < 0) qk[kBaseX] -= kin.speed * gait.period;
    forwardKinematics<double>(m, ws, qk, qd.row(w).transpose(), VecX<double>::Zero(kNumCoords));
    return momentum(m, ws);
  };
  int checked_single = 0;
  for (int k = 0; k < 2000; k += 37) {
    const IdSample& s = r.samples[static_cast<size_t>(k)];
    for (int who = 0; who < 2; ++who) {
      const Model& m = who == 0 ? sys.human : sys.exo;
      Workspace<double>& ws = who == 0 ? ws_h : ws_e;
      const Eigen::MatrixXd& q = who == 0 ? kin.q_h : kin.q_e;
      const Eigen::MatrixXd& qd = who == 0 ? kin.qd_h : kin.qd_e;
      // central difference of the momentum between neighbouring samples: an oracle independent of the recursion
      const Vec3<double> dh = (mom(m, ws, q, qd, k + 1) - mom(m, ws, q, qd, k - 1)) / (2 * dt);
      // external wrench about the world origin: ground reactions, straps (at their midpoints), gravity
      Vec3<double> W = Vec3<double>::Zero();
      for (const FootReaction& f : (who == 0 ? s.grf_h : s.grf_e))
        if (f.loaded) W += Vec3<double>(f.cop_x * f.F.y() + f.free_moment, f.F.x(), f.F.y());
      // what the feet could not give stays on the base (IdOptions::feasible_grf): [Fx, Fy, M about the base origin]
      const Vec3<double>& res = who == 0 ? s.residual_h : s.residual_e;
      const Vec2<double> o_base(q(k, kBaseX), q(k, kBaseY));
      W += Vec3<double>(res[2] + cross2(o_base, Vec2<double>(res.head<2>())), res[0], res[1]);
      forwardKinematics<double>(sys.human, ws_h, kin.q_h.row(k).transpose(), kin.qd_h.row(k).transpose(), kin.qdd_h.row(k).transpose());
      forwardKinematics<double>(sys.exo, ws_e, kin.q_e.row(k).transpose(), kin.qd_e.row(k).transpose(), kin.qdd_e.row(k).transpose());
      for (size_t j = 0; j < sys.straps.size(); ++j) {
        const Strap& st = sys.straps[j];
        const Vec2<double> mid = 0.5 * (pointPosition(ws_h, st.human_body, st.p_H) + pointPosition(ws_e, st.exo_body, st.p_E));
        const Vec2<double> F = who == 0 ? Vec2<double>(-s.straps[j].F_E) : s.straps[j].F_E;
        W += Vec3<double>(cross2(mid, F), F.x(), F.y());
      }
      const Vec2<double> c = centerOfMass(m, ws), G = m.totalMass() * m.gravity();
      W += Vec3<double>(cross2(c, G), G.x(), G.y());
      INFO("sample " << k << (who == 0 ? " human" : " exo"));
      const double scale = m.totalMass() * 9.81;
      CHECK((W.tail<2>() - dh.tail<2>()).norm() < 1e-3 * scale);  // O(dt^2) differencing error
      CHECK(std::abs(W[0] - dh[0]) < 1e-3 * scale);
      if (!kin.support[static_cast<size_t>(k)].doubleSupport()) ++checked_single;
    }
  }
  CHECK(checked_single > 40);
  const IdResult split = inverseDynamics(sys, kin, unclipped());  // the split itself leaves nothing on the base
  CHECK(split.max_residual_force < 1e-9);
  CHECK(split.max_residual_moment < 1e-9);
}

TEST_CASE("straps: no force in the standing pose, equal and opposite, no net moment", "[id][straps]") {
  const System& sys = shipped();
  InverseDynamics id(sys);
  IdSample s = id.makeSample();
  const VecX<double> z = VecX<double>::Zero(kNumCoords);
  SupportState both;
  both.contact = {true, true};
  both.trailing = 0;
  both.ds_fraction = 0.5;
  id.compute(z, z, z, z, z, z, both, s);
  for (const StrapReaction& sr : s.straps) CHECK(sr.F_E.norm() < 1e-12);

  // a displaced exo: the strap pair changes each model's base load by equal and opposite wrenches
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  VecX<double> qh(kNumCoords), qe(kNumCoords), vh(kNumCoords), ve(kNumCoords);
  for (int i = 0; i < kNumCoords; ++i) qh[i] = u(rng), qe[i] = qh[i] + 0.1 * u(rng), vh[i] = u(rng), ve[i] = u(rng);
  qe.head<3>() = qh.head<3>();
  IdOptions no;
  no.straps = false;
  InverseDynamics id0(sys, no);
  IdSample s0 = id0.makeSample();
  id.compute(qh, vh, z, qe, ve, z, both, s);
  id0.compute(qh, vh, z, qe, ve, z, both, s0);
  double Fmax = 0;
  for (const StrapReaction& sr : s.straps) Fmax = std::max(Fmax, sr.F_E.norm());
  REQUIRE(Fmax > 1.0);
  // base loads: [Fx, Fy, Mz about the base origin]; both bases share one pose, so the moments compare directly
  const Vec3<double> dh = s.base_load_h - s0.base_load_h, de = s.base_load_e - s0.base_load_e;
  CHECK((dh + de).norm() < 1e-9 * Fmax);
  // F = -k Delta - c dDelta/dt on the exo: the spring part points against the stretch
  IdOptions stiff_only;
  System k_only = sys.withStraps(3000, 0);
  InverseDynamics idk(k_only);
  IdSample sk = idk.makeSample();
  idk.compute(qh, vh, z, qe, ve, z, both, sk);
  for (const StrapReaction& sr : sk.straps) CHECK((sr.F_E + 3000 * sr.stretch).norm() < 1e-9);
}

TEST_CASE("the paper's fixed base at the stance toe = floating base with the ground reaction at the foot", "[id][dh]") {
  // D-H chain rooted at the right toe (corrected Table 1, lengths and centroids of Table 2 as the
  // model reads them): its joint torques are those of a body pinned at the toe. The floating-base
  // model in right single support, its base moved so that the toe stays put, must give the same.
  const System& sys = shipped();
  const Model& H = sys.human;
  const Body& foot = H.body(sys.human_seg.foot_r);
  const Vec2<double> toe_B = foot.contacts[1].p_B - Vec2<double>(0, foot.contacts[1].radius);
  const Model D = modelFromDH(test::shippedToeChain(sys));
  IdOptions opt = unclipped();
  opt.straps = false;
  InverseDynamics id(sys, opt);
  IdSample s = id.makeSample();
  SupportState right;
  right.contact = {true, false};
  Workspace<double> wh(H), wd(D);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int trial = 0; trial < 20; ++trial) {
    VecX<double> q = VecX<double>::Zero(kNumCoords), v = q, a = q;
    for (int i = kPitch; i < kNumCoords; ++i) q[i] = u(rng), v[i] = 4 * u(rng), a[i] = 20 * u(rng);
    // base motion that keeps the right toe fixed at the world origin
    forwardKinematics<double>(H, wh, q, v, a);
    const Vec2<double> p = pointPosition(wh, sys.human_seg.foot_r, toe_B);
    const Vec2<double> pv = pointVelocity(wh, sys.human_seg.foot_r, toe_B);
    q.head<2>() -= p, v.head<2>() -= pv;
    forwardKinematics<double>(H, wh, q, v, a);
    a.head<2>() -= pointAcceleration(wh, sys.human_seg.foot_r, toe_B);
    forwardKinematics<double>(H, wh, q, v, a);
    REQUIRE(pointAcceleration(wh, sys.human_seg.foot_r, toe_B).norm() < 1e-9);
    id.compute(q, v, a, q, v, a, right, s);

    auto toD = [](const VecX<double>& x) {
      VecX<double> d(7);
      d << x[kPitch] + x[kHipR] + x[kKneeR] + x[kAnkleR], x[kAnkleR], x[kKneeR], x[kHipR], x[kHipL], x[kKneeL], x[kAnkleL];
      return d;
    };
    const VecX<double> tauD = rnea<double>(D, wd, toD(q), toD(v), toD(a));
    const double tol = 1e-6 * (1 + tauD.cwiseAbs().maxCoeff());  // the URDF stores 7 significant digits
    CHECK(tauD[1] == Approx(s.tau_h[2]).margin(tol));  // ankle_r
    CHECK(tauD[2] == Approx(s.tau_h[1]).margin(tol));  // knee_r
    CHECK(tauD[3] == Approx(s.tau_h[0]).margin(tol));  // hip_r
    CHECK(tauD[4] == Approx(s.tau_h[3]).margin(tol));  // hip_l
    CHECK(tauD[5] == Approx(s.tau_h[4]).margin(tol));  // knee_l
    CHECK(tauD[6] == Approx(s.tau_h[5]).margin(tol));  // ankle_l
    // the pin at the toe carries the ground's moment about the toe (the paper's base torque)
    CHECK(tauD[0] == Approx(s.grf_h[0].cop_x * s.grf_h[0].F.y() + s.grf_h[0].free_moment).margin(tol));
  }
}

TEST_CASE("double-support split: Ren et al. shares, continuity, totals", "[id][support]") {
  CHECK(renVerticalShare(0) == Approx(1));
  CHECK(renAnteriorShare(0) == Approx(1));
  CHECK(renVerticalShare(1) < 4e-4);                   // exp(-8)
  CHECK(renAnteriorShare(1) == Approx(0).margin(1e-12));
  CHECK(renVerticalShare(0.5) == Approx(std::exp(-1.0)));
  const System& sys = shipped();
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(1000));
  const IdResult r = inverseDynamics(sys, kin, unclipped());
  int ds = 0;
  for (size_t k = 0; k < r.samples.size(); ++k) {
    const SupportState& st = kin.support[k];
    const IdSample& s = r.samples[k];
    const Vec2<double> total = s.grf_h[0].F + s.grf_h[1].F;
    CHECK((total - s.base_load_h.head<2>()).norm() < 1e-9);
    if (st.doubleSupport()) {
      ++ds;
      const int t = st.trailing;
      CHECK(s.grf_h[t].F.y() == Approx(renVerticalShare(st.ds_fraction) * total.y()).margin(1e-9));
      CHECK(s.grf_h[t].F.x() == Approx(renAnteriorShare(st.ds_fraction) * total.x()).margin(1e-9));
    } else {
      CHECK(!s.grf_h[st.contact[0] ? 1 : 0].loaded);
    }
  }
  // default events: double support 0-14 % and 50-64 % of the cycle
  CHECK(ds == Approx(280).margin(2));
  // heel strike of the right foot: left trails at the start of the cycle
  CHECK(kin.support[0].trailing == 1);
  CHECK(kin.support[550].trailing == 0);
}

TEST_CASE("double support with the horizontal forces toward the centre of mass: totals kept, the leading foot brakes", "[id][support]") {
  const System& sys = shipped();
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(1000));
  IdOptions o = unclipped();
  o.horizontal = HorizontalSplit::TowardCom;
  const IdResult r = inverseDynamics(sys, kin, o), share = inverseDynamics(sys, kin, unclipped());
  CHECK(r.max_residual_force < 1e-9);   // the feet still carry exactly the base load
  CHECK(r.max_residual_moment < 1e-9);
  InverseDynamics id(sys, o);
  IdSample s = id.makeSample();
  int ds = 0, braking = 0, both_loaded = 0;
  for (size_t k = 0; k < r.samples.size(); ++k) {
    if (!kin.support[k].doubleSupport()) {
      // single support is untouched
      CHECK(r.samples[k].grf_h[kin.support[k].contact[0] ? 0 : 1].F.x() == Approx(share.samples[k].grf_h[kin.support[k].contact[0] ? 0 : 1].F.x()).margin(1e-9));
      continue;
    }
    ++ds;
    const IdSample& x = r.samples[k];
    const int t = kin.support[k].trailing, l = 1 - t;
    // vertical forces and centres of pressure as the Ren split's
    CHECK(x.grf_h[t].F.y() == Approx(share.samples[k].grf_h[t].F.y()).margin(1e-9));
    CHECK(x.grf_h[t].cop_x == Approx(share.samples[k].grf_h[t].cop_x).margin(1e-12));
    // each foot's force: the line to the centre of mass, plus the remainder by the vertical share
    id.compute(kin, k, s);
    const Vec2<double> c = centerOfMass(sys.human, id.humanWorkspace());
    const Vec2<double> total = x.grf_h[0].F + x.grf_h[1].F;
    double toward[2], rest = total.x();
    for (int side = 0; side < 2; ++side) rest -= toward[side] = x.grf_h[side].F.y() * (c.x() - x.grf_h[side].cop_x) / c.y();
    for (int side = 0; side < 2; ++side)
      CHECK(x.grf_h[side].F.x() == Approx(toward[side] + rest * x.grf_h[side].F.y() / total.y()).margin(1e-6));
    // walking forward (+x): the leading foot ahead of the centre of mass brakes, the trailing one pushes
    if (x.grf_h[l].F.y() > 100 && x.grf_h[t].F.y() > 100) ++both_loaded, braking += x.grf_h[l].F.x() < 0 && x.grf_h[t].F.x() > 0;
  }
  CHECK(ds == Approx(280).margin(2));
  INFO(braking << " of " << both_loaded << " double-support samples with both feet above 100 N");
  CHECK(both_loaded > 50);
  CHECK(braking >= 0.9 * both_loaded);
}

TEST_CASE("double support toward a virtual pivot point: h = 0 is toward the centre of mass, totals kept, each force on its line", "[id][support]") {
  const System& sys = shipped();
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(400));
  IdOptions com = unclipped(), pivot = unclipped();
  com.horizontal = HorizontalSplit::TowardCom;
  pivot.horizontal = HorizontalSplit::TowardPivot;
  pivot.pivot_height = pivot.pivot_height_exo = 0;
  const IdResult r_com = inverseDynamics(sys, kin, com), r0 = inverseDynamics(sys, kin, pivot);
  for (size_t k = 0; k < r0.samples.size(); ++k)
    for (int side = 0; side < 2; ++side) CHECK(r0.samples[k].grf_h[side].F.x() == r_com.samples[k].grf_h[side].F.x());
  pivot.pivot_height = 0.3, pivot.pivot_height_exo = 0.1;
  const IdResult r = inverseDynamics(sys, kin, pivot);
  CHECK(r.max_residual_force < 1e-9);
  CHECK(r.max_residual_moment < 1e-9);
  InverseDynamics id(sys, pivot);
  IdSample s = id.makeSample();
  int ds = 0;
  for (size_t k = 0; k < r.samples.size(); ++k) {
    if (!kin.support[k].doubleSupport()) continue;
    ++ds;
    id.compute(kin, k, s);
    for (int who = 0; who < 2; ++who) {
      const auto& g = who == 0 ? r.samples[k].grf_h : r.samples[k].grf_e;
      const Vec2<double> c = centerOfMass(who == 0 ? sys.human : sys.exo, who == 0 ? id.humanWorkspace() : id.exoWorkspace());
      const double h = who == 0 ? 0.3 : 0.1;
      const Vec2<double> total = g[0].F + g[1].F;
      double toward[2], rest = total.x();
      for (int side = 0; side < 2; ++side) rest -= toward[side] = g[side].F.y() * (c.x() - g[side].cop_x) / (c.y() + h);
      for (int side = 0; side < 2; ++side) CHECK(g[side].F.x() == Approx(toward[side] + rest * g[side].F.y() / total.y()).margin(1e-6));
    }
  }
  CHECK(ds > 50);
}

TEST_CASE("the virtual pivot point of a rigidly accelerating body: h = -I_c alpha / F_x", "[id][support]") {
  // A closed form: every joint locked (q'' = q' = 0 but for the base), the base accelerating by a
  // (horizontal) and alpha (pitch) from rest. The ground reaction is F = m (a_c + (0, g)) with
  // a_c = (a, 0) + alpha z x (c - b), and its moment about the centre of mass is the whole body's
  // dL_c/dt = I_c alpha (I_c the composite inertia about c), so its line passes h = -I_c alpha / F_x
  // above c.
  System sys = shipped();
  sys.straps.clear();  // each model on its own feet
  const GaitKinematics gk = gaitKinematics(sys, defaultGait(400));
  const Eigen::Index pose = 300;  // single support, right foot
  REQUIRE(!gk.support[static_cast<size_t>(pose)].doubleSupport());
  const double a = 1.5, alpha = 2.0;
  const int n = 20;
  GaitKinematics kin;
  kin.t.resize(n);
  for (int k = 0; k < n; ++k) kin.t[static_cast<size_t>(k)] = 0.01 * k;
  kin.support.assign(n, gk.support[static_cast<size_t>(pose)]);
  for (auto [q, q0] : {std::pair{&kin.q_h, &gk.q_h}, std::pair{&kin.q_e, &gk.q_e}}) *q = q0->row(pose).replicate(n, 1);
  for (Eigen::MatrixXd* m : {&kin.qd_h, &kin.qd_e, &kin.qdd_h, &kin.qdd_e}) m->setZero(n, kNumCoords);
  for (Eigen::MatrixXd* m : {&kin.qdd_h, &kin.qdd_e}) m->col(kBaseX).setConstant(a), m->col(kPitch).setConstant(alpha);
  kin.q_e.col(kBaseX) = kin.q_h.col(kBaseX), kin.q_e.col(kBaseY) = kin.q_h.col(kBaseY);
  IdOptions o = unclipped();
  o.straps = false;
  const std::array<double, 2> h = virtualPivotHeights(sys, kin, o);
  for (int who = 0; who < 2; ++who) {
    const Model& m = who == 0 ? sys.human : sys.exo;
    Workspace<double> ws(m);
    const VecX<double> q = (who == 0 ? kin.q_h : kin.q_e).row(0).transpose(), z = VecX<double>::Zero(kNumCoords);
    forwardKinematics<double>(m, ws, q, z, z);
    const Vec2<double> c = centerOfMass(m, ws), b(q[kBaseX], q[kBaseY]);
    double Ic = 0;
    for (int i = 0; i < m.nb(); ++i) {
      const Inertia2& I = m.body(i).inertia;
      Ic += I.I_com + I.mass * (pointPosition(ws, i, I.com) - c).squaredNorm();
    }
    const double Fx = m.totalMass() * (a - alpha * (c.y() - b.y()));
    INFO((who == 0 ? "wearer" : "exo") << ": I_c " << Ic << " kg m^2, F_x " << Fx << " N");
    CHECK(h[static_cast<size_t>(who)] == Approx(-Ic * alpha / Fx).epsilon(1e-9));
  }
  // a body at rest gets no horizontal force: nothing places the point
  for (Eigen::MatrixXd* m : {&kin.qdd_h, &kin.qdd_e}) m->setZero();
  CHECK_THROWS_WITH(virtualPivotHeights(sys, kin, o), Catch::Contains("virtual pivot point") && Catch::Contains("single-support"));
  // inverseDynamics with the heights left to the gait (IdOptions' default) then aims at the
  // literature's height and says so; heights given are kept, without a warning
  o.horizontal = HorizontalSplit::TowardPivot;
  const IdResult fallback = inverseDynamics(sys, kin, o);
  REQUIRE(fallback.warnings.size() == 1);
  CHECK_THAT(fallback.warnings[0], Catch::Contains("cannot be estimated") && Catch::Contains("0.2 m above"));
  CHECK(fallback.options.pivot_height == kLiteraturePivotHeight);
  CHECK(fallback.options.pivot_height_exo == kLiteraturePivotHeight);
  IdOptions given = o;
  given.pivot_height = 0.3, given.pivot_height_exo = 0.1;
  const IdResult kept = inverseDynamics(sys, kin, given);
  CHECK(kept.warnings.empty());
  CHECK(kept.options.pivot_height == 0.3);
  CHECK(kept.options.pivot_height_exo == 0.1);
}

TEST_CASE("IdOptions' defaults are hexo id's: the lever rule, the pivot point the gait places", "[id][support]") {
  const System& sys = shipped();
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(400));
  const IdOptions d;
  CHECK(d.split == SplitMethod::Lever);
  CHECK(d.horizontal == HorizontalSplit::TowardPivot);
  CHECK(d.feasible_grf);
  const IdResult r = inverseDynamics(sys, kin);
  const std::array<double, 2> h = virtualPivotHeights(sys, kin);
  CHECK(r.warnings.empty());
  CHECK(r.options.pivot_height == h[0]);
  CHECK(r.options.pivot_height_exo == h[1]);
  CHECK(std::isnan(r.options.pivot_height_alone));  // wearer_alone off: no run without the exo to aim
  // the same torques as the heights given by hand
  IdOptions by_hand;
  by_hand.pivot_height = h[0], by_hand.pivot_height_exo = h[1];
  const IdResult rh = inverseDynamics(sys, kin, by_hand);
  for (size_t k = 0; k < r.samples.size(); ++k) CHECK(r.samples[k].tau_h == rh.samples[k].tau_h);
  // a per-sample InverseDynamics has no gait to place the point: the heights left NaN aim at the literature's
  IdOptions lit;
  lit.pivot_height = lit.pivot_height_exo = kLiteraturePivotHeight;
  InverseDynamics a(sys), b(sys, lit);
  IdSample sa = a.makeSample(), sb = b.makeSample();
  int ds = 0;
  for (size_t k = 0; k < kin.t.size(); ++k) {
    if (!kin.support[k].doubleSupport()) continue;
    ++ds;
    a.compute(kin, k, sa), b.compute(kin, k, sb);
    CHECK(sa.tau_h == sb.tau_h);
    CHECK(sa.tau_e == sb.tau_e);
  }
  CHECK(ds > 20);
  // and the heights differ from the literature's, so the last check compares something that moves
  CHECK(std::abs(h[0] - kLiteraturePivotHeight) > 0.05);
}

TEST_CASE("inverseDynamics over a gait gives, to the bit, what hexo id streams: resolvePivotHeights, then one sample at a time", "[id][support]") {
  // inverseDynamics computes single support first and places the pivot point from the reactions
  // those samples asked before the clip (one pass); hexo id places it with virtualPivotHeights' own
  // pass and then streams every sample. The two routes must agree exactly, in every exo mode (the
  // one pass is taken in Kinematic and Transparent; Passive, Assist and wearer_alone keep the two),
  // on two threads (IdOptions' default) and on one
  const System& sys = shipped();
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(400));
  auto same = [](const FootReaction& a, const FootReaction& b) {
    return a.F == b.F && a.cop_x == b.cop_x && a.free_moment == b.free_moment && a.loaded == b.loaded && a.cop_clipped == b.cop_clipped &&
           a.friction_clipped == b.friction_clipped;
  };
  struct Case {
    const char* name;
    IdOptions o;
  };
  std::vector<Case> cases;
  cases.push_back({"kinematic (hexo id's default)", IdOptions{}});
  IdOptions tf;
  tf.exo_mode = ExoMode::Transparent;
  cases.push_back({"transparent, exo on its feet", tf});
  IdOptions tw = tf;
  tw.exo_load = ExoLoad::Wearer;
  cases.push_back({"transparent, exo on the wearer", tw});
  IdOptions pa;
  pa.exo_mode = ExoMode::Passive;
  cases.push_back({"passive", pa});
  IdOptions alone;
  alone.wearer_alone = true;
  cases.push_back({"kinematic with the wearer alone", alone});
  IdOptions one_given;
  one_given.pivot_height_exo = 0.1;
  cases.push_back({"the exo's height given, the wearer's estimated", one_given});
  IdOptions one_thread;
  one_thread.threads = 1;
  cases.push_back({"kinematic on one thread", one_thread});
  for (const Case& c : cases) {
    INFO(c.name);
    const IdResult r = inverseDynamics(sys, kin, c.o);
    const IdOptions resolved = resolvePivotHeights(sys, kin, c.o);
    CHECK(r.options.pivot_height == resolved.pivot_height);
    CHECK(r.options.pivot_height_exo == resolved.pivot_height_exo);
    CHECK((r.options.pivot_height_alone == resolved.pivot_height_alone || (std::isnan(r.options.pivot_height_alone) && std::isnan(resolved.pivot_height_alone))));
    InverseDynamics id(sys, resolved);
    IdSample s = id.makeSample();
    int differing = 0, clipped = 0;
    double max_force = 0, max_moment = 0;
    for (size_t k = 0; k < kin.t.size(); ++k) {
      id.compute(kin, k, s);
      const IdSample& a = r.samples[k];
      bool eq = a.tau_h == s.tau_h && a.tau_e == s.tau_e && a.residual_h == s.residual_h && a.residual_e == s.residual_e && a.belt == s.belt &&
                a.tau_h_alone == s.tau_h_alone && a.base_load_h == s.base_load_h && a.base_load_e == s.base_load_e;
      for (int side = 0; side < 2; ++side) eq = eq && same(a.grf_h[side], s.grf_h[side]) && same(a.grf_e[side], s.grf_e[side]);
      for (size_t i = 0; i < s.straps.size(); ++i) eq = eq && a.straps[i].F_E == s.straps[i].F_E && a.straps[i].stretch == s.straps[i].stretch;
      differing += !eq;
      for (int side = 0; side < 2; ++side) clipped += s.grf_e[side].cop_clipped || s.grf_e[side].friction_clipped;
      for (const Vec3<double>* res : {&s.residual_h, &s.residual_e}) {
        max_force = std::max(max_force, res->head<2>().norm());
        max_moment = std::max(max_moment, std::abs((*res)[2]));
      }
    }
    CHECK(differing == 0);
    CHECK(r.max_residual_force == max_force);
    CHECK(r.max_residual_moment == max_moment);
    if (c.o.exo_mode == ExoMode::Kinematic) CHECK(clipped > 20);  // the clip acts, so the pre-clip reactions are not the results
  }
}

TEST_CASE("double support by the lever rule: each centre of pressure on its foot's rolling point, totals kept", "[id][support]") {
  const System& sys = shipped();
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(1000));
  IdOptions o = unclipped();
  o.split = SplitMethod::Lever;
  const IdResult r = inverseDynamics(sys, kin, o);
  CHECK(r.max_residual_force < 1e-9);
  CHECK(r.max_residual_moment < 1e-9);
  InverseDynamics id(sys, o);
  IdSample s = id.makeSample();
  int inside = 0, ds = 0, capped = 0;
  for (size_t k = 0; k < r.samples.size(); ++k) {
    if (!kin.support[k].doubleSupport()) continue;
    ++ds;
    id.compute(kin, k, s);
    const int t = kin.support[k].trailing;
    const double share = s.grf_h[t].F.y() / (s.grf_h[0].F.y() + s.grf_h[1].F.y());
    CHECK(s.grf_h[t].F.x() / (s.grf_h[0].F.x() + s.grf_h[1].F.x()) == Approx(share).margin(1e-9));  // anterior share = vertical
    // the trailing foot hands its load over by toe-off: its share at most 1 - smoothstep(u)
    const double u = kin.support[k].ds_fraction, cap = 1 - u * u * (3 - 2 * u);
    CHECK(share <= cap + 1e-9);
    if (share >= cap - 1e-9 && share > 1e-6) ++capped;
    if (share > 1e-6 && share < 1 - 1e-6 && share < cap - 1e-6) {  // neither clamped nor capped: no offset of the centres of pressure
      ++inside;
      for (int side = 0; side < 2; ++side)
        CHECK(s.grf_h[side].cop_x == Approx(id.rollingPointX(sys.human, sys.human_seg, id.humanWorkspace(), side)).margin(1e-9));
    }
  }
  CHECK(ds == Approx(280).margin(2));
  // measured: before the hand-over cap, 119 of the 280 samples were decided by the lever rule alone
  // (the others clamped: the moment balance put the total's centre of pressure outside the span
  // between the feet's rolling points); with it, the cap decides every sample the clamp does not
  // (the motion's centre of pressure reaches the leading foot late), and the centres of pressure
  // then shift together to balance the moment (the totals above)
  INFO(inside << " samples decided by the lever rule alone, " << capped << " by the cap");
  CHECK(inside + capped >= 250);
}

TEST_CASE("the lever rule's trailing foot carries nothing when it leaves the ground: no jump at toe-off", "[id][support]") {
  // Without the hand-over cap the lever rule left about 200 N on the trailing foot at the last sample
  // of double support, and the next sample put it on the other foot: the knee torque jumped by 50 N m.
  const System& sys = shipped();
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(1000));
  IdOptions o;
  o.split = SplitMethod::Lever;
  const IdResult r = inverseDynamics(sys, kin, o);
  const double weight = sys.human.totalMass() * 9.81;
  int toe_offs = 0;
  for (size_t k = 0; k + 1 < r.samples.size(); ++k) {
    if (!kin.support[k].doubleSupport() || kin.support[k + 1].doubleSupport()) continue;
    ++toe_offs;
    const int t = kin.support[k].trailing;
    INFO("toe-off at sample " << k << ": trailing foot " << r.samples[k].grf_h[static_cast<size_t>(t)].F.y() << " N");
    CHECK(r.samples[k].grf_h[static_cast<size_t>(t)].F.y() < 0.01 * weight);
    // and the stance knee's torque goes on without a jump (the samples are 1.2 ms apart)
    const int knee = t == 0 ? 4 : 1;  // the other leg's knee: hip_r, knee_r, ankle_r, hip_l, knee_l, ankle_l
    CHECK(std::abs(r.samples[k + 1].tau_h[static_cast<size_t>(knee)] - r.samples[k].tau_h[static_cast<size_t>(knee)]) < 2.0);
  }
  CHECK(toe_offs == 2);
}

TEST_CASE("the exo's feet bound to the wearer's shoes: the pair in the friction cone and on the soles, the wearer unchanged", "[id][grf]") {
  // IdOptions::exo_feet_bound (the default) against each model's feet on their own, in every mode whose
  // exo's feet carry its load. The pair's limits are checked from the poses here (the soles' contact
  // points), not from the clip's own arithmetic.
  const System& sys = shipped();
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(1000));
  const double mu = IdOptions{}.mu;
  Workspace<double> wh(sys.human), we(sys.exo);
  auto sole = [](const Model& m, const Segments& seg, const Workspace<double>& ws, int side) {
    const int foot = seg.foot(side);
    std::pair<double, double> r{1e300, -1e300};
    for (const ContactPoint& c : m.body(foot).contacts) {
      const double x = pointPosition(ws, foot, c.p_B).x();
      r.first = std::min(r.first, x), r.second = std::max(r.second, x);
    }
    return r;
  };
  for (ExoMode mode : {ExoMode::Kinematic, ExoMode::Transparent, ExoMode::Passive, ExoMode::Assist}) {
    INFO("mode " << exoModeName(mode));
    IdOptions bound, own;
    bound.exo_mode = own.exo_mode = mode;
    if (mode == ExoMode::Assist) bound.assist_hip = own.assist_hip = 0.3, bound.assist_knee = own.assist_knee = 0.2;
    own.exo_feet_bound = false;
    REQUIRE(exoFeetBound(bound));
    REQUIRE(!exoFeetBound(own));
    const IdResult rb = inverseDynamics(sys, kin, bound), ro = inverseDynamics(sys, kin, own);
    int pairs = 0, own_clipped = 0, as_own = 0, wearer_differs = 0;
    double worst_friction = 0, worst_cop = 0, exo_residual_b = 0, exo_residual_o = 0;
    for (size_t k = 0; k < kin.t.size(); ++k) {
      const IdSample& b = rb.samples[k];
      const IdSample& o = ro.samples[k];
      exo_residual_b = std::max(exo_residual_b, b.residual_e.head<2>().norm());
      exo_residual_o = std::max(exo_residual_o, o.residual_e.head<2>().norm());
      // the wearer's torques do not see the binding, which acts on its foot at the sole, where the ground's
      // share it passes on enters too; in Passive and Assist the strap forces, solved from the exo's
      // reactions, change with it, and through them the wearer's torques
      if (mode == ExoMode::Kinematic || mode == ExoMode::Transparent) {
        wearer_differs += b.tau_h != o.tau_h || b.residual_h != o.residual_h;
        for (size_t side = 0; side < 2; ++side) wearer_differs += b.grf_h[side].F != o.grf_h[side].F || b.grf_h[side].cop_x != o.grf_h[side].cop_x;
      }
      const auto i = static_cast<Eigen::Index>(k);
      forwardKinematics<double>(sys.human, wh, kin.q_h.row(i).transpose(), kin.qd_h.row(i).transpose(), kin.qdd_h.row(i).transpose());
      forwardKinematics<double>(sys.exo, we, kin.q_e.row(i).transpose(), kin.qd_e.row(i).transpose(), kin.qdd_e.row(i).transpose());
      for (int side = 0; side < 2; ++side) {
        const FootReaction& h = b.grf_h[static_cast<size_t>(side)];
        const FootReaction& e = b.grf_e[static_cast<size_t>(side)];
        const FootReaction& eo = o.grf_e[static_cast<size_t>(side)];
        if (!e.loaded || !h.loaded) continue;
        const double fy = h.F.y() + e.F.y();
        REQUIRE(fy >= 0);
        worst_friction = std::max(worst_friction, std::abs(h.F.x() + e.F.x()) - mu * fy);
        if (fy == 0) continue;  // a trailing foot handed over (the lever rule's cap): no centre of pressure
        ++pairs;
        const auto [lo_h, hi_h] = sole(sys.human, sys.human_seg, wh, side);
        const auto [lo_e, hi_e] = sole(sys.exo, sys.exo_seg, we, side);
        const double x = (h.cop_x * h.F.y() + e.cop_x * e.F.y()) / fy;  // the pair's centre of pressure
        worst_cop = std::max(worst_cop, std::max(std::min(lo_h, lo_e) - x, x - std::max(hi_h, hi_e)));
        // a reaction the exo's own foot can give (inside its cone and strictly on its sole, so that its own
        // clip left it alone) the binding leaves alone too: the same bits
        if (!(std::abs(eo.F.x()) < mu * eo.F.y() && eo.cop_x > lo_e + 1e-9 && eo.cop_x < hi_e - 1e-9)) {
          ++own_clipped;
          continue;
        }
        as_own += e.F == eo.F && e.cop_x == eo.cop_x && !e.cop_clipped && !e.friction_clipped;
      }
    }
    CHECK(wearer_differs == 0);
    CHECK(pairs > 1000);
    CHECK(worst_friction < 1e-9);
    CHECK(worst_cop < 1e-9);
    CHECK(as_own == pairs - own_clipped);
    CHECK(own_clipped > 50);  // the exo's own feet could not give what it needs on this gait
    // on their own the exo's feet clip friction in Kinematic (its stance leg balances the straps, 25-37 N):
    // 19 N of residual on its base (measured); bound, the wearer's foot has the friction to spare
    if (mode == ExoMode::Kinematic) CHECK(exo_residual_o > 10);
    CHECK(exo_residual_b < 0.5);
  }
}

TEST_CASE("no heap allocation in rnea or in one inverse-dynamics sample", "[id][alloc]") {
  if (!test::allocationCounterAvailable()) {
    WARN("skipped: the allocation counter is not available in sanitizer builds");
    return;
  }
  // the shipped system with a torso inside the wearer's upper body, so that the torso's motion is timed too
  System sys = shipped();
  sys.torso = Torso{20.0, 1.2, Vec2<double>(0, 0.15), Vec2<double>(0, 0.3), 0.0};
  Workspace<double> ws(sys.human);
  InverseDynamics id(sys);
  IdSample s = id.makeSample();
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(200));
  GaitOptions not_stored;
  not_stored.stored = false;  // its samples evaluated from the splines and the fit's correction
  const GaitKinematics streamed = gaitKinematics(sys, defaultGait(200), not_stored);
  const Vec3<double> lumbar(0.05, 0.3, -2.0);
  const VecX<double> q = kin.q_h.row(50).transpose(), v = kin.qd_h.row(50).transpose(), a = kin.qdd_h.row(50).transpose();
  const VecX<double> qe = kin.q_e.row(50).transpose(), ve = kin.qd_e.row(50).transpose(), ae = kin.qdd_e.row(50).transpose();
  {
    test::CountAllocations guard;
    for (int k = 0; k < 10; ++k) {
      rnea<double>(sys.human, ws, q, v, a);
      id.compute(q, v, a, qe, ve, ae, kin.support[50], s);
      id.compute(q, v, a, qe, ve, ae, kin.support[5], s);  // double support
      id.compute(q, v, a, qe, ve, ae, kin.support[50], s, nullptr, &lumbar);  // the torso turning
      id.compute(kin, 50, s);  // a sample of the gait, as inverseDynamics() calls it (its rows are strided)
      id.compute(streamed, 50, s);  // the same sample of kinematics not stored (GaitKinematics::source)
    }
    CHECK(guard.count() == 0);
  }
  // the batch recursion, four samples a pass, after its construction
  {
    RneaBatch<4> batch(sys.human);
    Eigen::MatrixXd qb = q.replicate(1, 4), vb = v.replicate(1, 4), ab = a.replicate(1, 4), tb(q.size(), 4);
    test::CountAllocations guard;
    for (int k = 0; k < 10; ++k) batch.compute(qb, vb, ab, tb);
    CHECK(guard.count() == 0);
  }
  // the counter does count: a vector allocates
  {
    test::CountAllocations guard;
    std::vector<double> x(100);
    x[1] = 1;
    CHECK(guard.count() >= 1);
  }
}

TEST_CASE("cycle selection: every complete cycle of a recording, none from a foot just lifting at its start", "[id][cycles]") {
  // the default cycle repeated three times as a plain recording, contacts from its events: right
  // heel strikes at samples 0, 1000, 2000 (the first has no swing before it), left ones at 500,
  // 1500, 2500
  const System& sys = shipped();
  const Gait one = defaultGait(1000);
  const GaitKinematics kin1 = gaitKinematics(sys, one), kin = gaitKinematics(sys, hexo::test::repeatedDefaultCycle(3));
  const std::vector<SampleRange> right = gaitCycles(kin, 0), left = gaitCycles(kin, 1);
  REQUIRE(right.size() == 1);
  REQUIRE(left.size() == 2);
  CHECK(right[0].first == 1000);
  CHECK(right[0].last == 2000);
  CHECK(left[0].first == 500);
  CHECK(left[1].first == 1500);
  CHECK(left[1].last == 2500);
  for (const SampleRange& c : left) CHECK(kin.t[c.last] - kin.t[c.first] == Approx(one.period).epsilon(1e-9));
  CHECK(gaitCycle(kin, 1).first == left[0].first);
  // a recording that starts with the left foot off the ground for one sample only: no strike there
  GaitKinematics k2 = kin;
  for (int k = 0; k < 400; ++k) k2.support[static_cast<size_t>(k)].contact[1] = k > 0;
  const std::vector<SampleRange> left2 = gaitCycles(k2, 1);
  REQUIRE(!left2.empty());
  CHECK(left2[0].first == 500);
  // periodic gaits are one cycle already
  CHECK_THROWS_WITH(gaitCycles(kin1, 0), Catch::Contains("periodic"));
  // a recording without a complete cycle of a foot
  GaitKinematics k3 = kin;
  for (auto& s : k3.support) s.contact[0] = true;
  CHECK(gaitCycles(k3, 0).empty());
  CHECK_THROWS_WITH(gaitCycle(k3, 0), Catch::Contains("no complete right gait cycle"));
}

TEST_CASE("a light wearer's pivot point: where the straps' forces tilt the estimate below the centre of mass, double support aims at the wearer's own gait's", "[id][support]") {
  // A 1.40 m, 40 kg wearer (hexo model --height 1.40 --mass 40) in the exo sized to fit, on the default
  // gait: the straps' forces, large against this weight, tilt single support's reaction lines so that
  // the estimate lands below the centre of mass (measured at 1000 samples: 0.725 m below), where no
  // walk's pivot point is (Maus et al. 2010: 0.1-0.3 m above). Aimed there, double support's horizontal
  // forces exceed friction and the knees pass adult norms (measured: knee -1.26..1.41 N m/kg, friction
  // clipped in 474 of 1280 loaded foot samples). The wearer's own gait (straps and belt carrying nothing)
  // places it 0.27 m above; hexo aims there instead and says so.
  const System sys = loadSystemFromString(humanExoUrdf(winterSegments(1.40, 40), "test"), "light.urdf");
  const GaitKinematics kin = gaitKinematics(sys, defaultGait());  // hexo id's 1000 samples
  const double tilted = virtualPivotHeights(sys, kin, IdOptions{})[0];
  IdOptions transparent;
  transparent.exo_mode = ExoMode::Transparent;
  const double own = virtualPivotHeights(sys, kin, transparent)[0];
  CHECK(tilted < 0);
  CHECK(own > 0.1);  // the literature's range (0.1-0.3 m), a margin above it
  CHECK(own < 0.4);
  std::vector<std::string> warnings;
  const IdOptions resolved = resolvePivotHeights(sys, kin, IdOptions{}, &warnings);
  CHECK(resolved.pivot_height == own);
  CHECK(resolved.pivot_height_with_straps == tilted);  // kept for summary.json
  REQUIRE(warnings.size() == 1);
  CHECK_THAT(warnings[0], Catch::Contains("below its centre of mass") && Catch::Contains("pivot point of the wearer's own gait"));
  // the library's one pass (single support first) gives the same
  const IdResult one_pass = inverseDynamics(sys, kin, IdOptions{});
  CHECK(one_pass.options.pivot_height == own);
  CHECK(one_pass.warnings == warnings);
  // against adult walking (Winter 2009: knee about -0.9..0.5 N m/kg) and the friction cone, with the
  // tilted estimate for contrast
  IdOptions at_tilted;
  at_tilted.pivot_height = tilted;
  at_tilted.pivot_height_exo = resolved.pivot_height_exo;
  struct Outcome {
    double knee_peak_per_kg = 0;
    int friction_clipped = 0;
  };
  auto outcome = [&](const IdOptions& o) {
    Outcome out;
    for (const IdSample& smp : inverseDynamics(sys, kin, o).samples) {
      for (size_t j : {size_t(1), size_t(4)}) out.knee_peak_per_kg = std::max(out.knee_peak_per_kg, std::abs(smp.tau_h[j]) / sys.human.totalMass());
      for (int side = 0; side < 2; ++side) out.friction_clipped += smp.grf_h[side].friction_clipped;
    }
    return out;
  };
  const Outcome now = outcome(resolved), before = outcome(at_tilted);
  INFO("knee peak " << now.knee_peak_per_kg << " N m/kg (tilted: " << before.knee_peak_per_kg << "), friction clipped in " << now.friction_clipped
                    << " samples (tilted: " << before.friction_clipped << ")");
  CHECK(now.knee_peak_per_kg < 0.9);
  // friction clipped in under 5 % of the gait's 1280 loaded foot samples (measured: 44), against 37 % (474)
  // aimed at the tilted point
  CHECK(now.friction_clipped < 64);
  CHECK(before.knee_peak_per_kg > 1.0);
  CHECK(before.friction_clipped > 256);
  // the default wearer's estimate (0.605 m above) is a walk's: kept as estimated
  const GaitKinematics kin_default = gaitKinematics(shipped(), defaultGait(400));
  std::vector<std::string> none;
  const IdOptions kept = resolvePivotHeights(shipped(), kin_default, IdOptions{}, &none);
  CHECK(kept.pivot_height == virtualPivotHeights(shipped(), kin_default, IdOptions{})[0]);
  CHECK(std::isnan(kept.pivot_height_with_straps));
  CHECK(none.empty());
}
