#include "dae_states.hpp"

#include <hexo/rnea.hpp>
#include <hexo/verify.hpp>

#include <cmath>
#include <limits>
#include <numbers>

namespace hexo {

namespace {

using detail::channel;
using detail::fromBodyStates;
using detail::kBodiesPerModel;
using detail::markReplayNotRun;
using detail::model;
using detail::replayOptions;
using detail::toBodyStates;

/// Newton-Euler torques on one frame of the DAE, with its contact, strap and support forces.
void newtonEuler(const System& id_sys, const SimFrame& f, const DaeModel& dm, bool straps,
                 Workspace<double>& wh, Workspace<double>& we, VecX<double>* tau_out[2], double& residual) {
  Workspace<double>* ws[2] = {&wh, &we};
  for (int s = 0; s < 2; ++s) {
    const Model& m = model(id_sys, s);
    VecX<double> q, qd, qdd;
    fromBodyStates(m, &f.bodies[static_cast<size_t>(s * kBodiesPerModel)], q, qd, qdd);
    forwardKinematics<double>(m, *ws[s], q, qd, qdd);
    clearExternalForces(*ws[s]);
  }
  // ground: every contact point, at the sphere's bottom
  size_t ci = 0;
  for (size_t b = 0; b < dm.bodies.size(); ++b)
    for (size_t k = 0; k < dm.bodies[b].contacts.size(); ++k, ++ci) {
      const int s = static_cast<int>(b) / kBodiesPerModel, i = static_cast<int>(b) % kBodiesPerModel;
      addWorldForce<double>(*ws[s], i, f.contact_force[ci], f.contact_point[ci]);
    }
  // straps: the exo gets F at the midpoint, the wearer -F
  if (straps)
    for (size_t j = 0; j < dm.springs.size(); ++j) {
      const DaeSpring& sp = dm.springs[j];
      const Vec2<double> mid = 0.5 * (bodyPoint(f.bodies[static_cast<size_t>(sp.a)], sp.p_a) + bodyPoint(f.bodies[static_cast<size_t>(sp.b)], sp.p_b));
      addWorldForce<double>(wh, id_sys.straps[j].human_body, Vec2<double>(-f.spring_force[j]), mid);
      addWorldForce<double>(we, id_sys.straps[j].exo_body, f.spring_force[j], mid);
    }
  // residual support on each upper body: pitch moment and base force
  for (int s = 0; s < 2; ++s) {
    addWorldForce<double>(*ws[s], 0, Vec2<double>::Zero(), ws[s]->X_W[0].p, f.angle_moment[static_cast<size_t>(s)]);
    addWorldForce<double>(*ws[s], 0, f.support_force[static_cast<size_t>(s)], f.support_point[static_cast<size_t>(s)]);
  }
  residual = 0;
  for (int s = 0; s < 2; ++s) {
    const VecX<double>& tau = backwardPass(model(id_sys, s), *ws[s]);
    *tau_out[s] = tau.segment<6>(kHipR);
    residual = std::max(residual, tau.head<3>().cwiseAbs().maxCoeff());
  }
}

}  // namespace

FrameGround frameGround(const System& sys, const SimFrame& f) {
  FrameGround out;
  std::array<double, 4> moment{};  // sum(Fn_i x_i) per foot, N m
  size_t ci = 0;                   // contact points in daeModel's order: bodies in order, each body's points in order
  for (int s = 0; s < 2; ++s) {
    const Model& m = model(sys, s);
    const Segments& seg = s == 0 ? sys.human_seg : sys.exo_seg;
    for (int b = 0; b < m.nb(); ++b)
      for (size_t p = 0; p < m.body(b).contacts.size() && ci < f.contact_force.size(); ++p, ++ci) {
        out.model[static_cast<size_t>(s)] += f.contact_force[ci];
        for (int side = 0; side < 2; ++side)
          if (b == seg.foot(side)) {
            const auto foot = static_cast<size_t>(2 * s + side);
            out.foot[foot] += f.contact_force[ci];
            moment[foot] += f.contact_force[ci].y() * f.contact_point[ci].x();
          }
      }
  }
  for (size_t foot = 0; foot < 4; ++foot) out.cop_x[foot] = out.foot[foot].y() != 0 ? moment[foot] / out.foot[foot].y() : 0.0;
  return out;
}

DaeModel daeModel(const System& sys, const ContactParams& contact) {
  DaeModel d;
  d.contact = contact;
  d.gravity = sys.human.gravity();
  for (int s = 0; s < 2; ++s) {
    const Model& m = model(sys, s);
    if (m.nb() != kBodiesPerModel) throw InputError("verifier: each model must have 7 bodies");
    const int off = s * kBodiesPerModel;
    for (int i = 0; i < m.nb(); ++i) {
      const Body& b = m.body(i);
      DaeBody db{b.name, b.inertia.mass, b.inertia.I_com, {}};
      for (const ContactPoint& c : b.contacts) db.contacts.push_back({c.p_B - b.inertia.com, c.radius});
      d.bodies.push_back(std::move(db));
    }
    for (int i = 1; i < m.nb(); ++i) {
      const Body& b = m.body(i);
      DaeJoint j;
      j.name = b.joint_name;
      j.parent = off + b.parent;
      j.child = off + i;
      j.a_P = b.X_parent_joint.p - m.body(b.parent).inertia.com;
      j.a_C = -b.inertia.com;
      j.theta0 = b.X_parent_joint.angle();
      j.axis = b.axis;
      d.joints.push_back(std::move(j));
    }
    DaeAngleDrive ad;
    ad.body = off;
    d.angle_drives.push_back(std::move(ad));
    DaeSupport sup;  // at the upper body's frame origin (the base)
    sup.body = off;
    sup.p = -m.body(0).inertia.com;
    d.supports.push_back(std::move(sup));
  }
  for (const Strap& st : sys.straps) {
    DaeSpring sp;
    sp.name = st.name;
    sp.a = st.human_body;
    sp.b = kBodiesPerModel + st.exo_body;
    sp.p_a = st.p_H - sys.human.body(st.human_body).inertia.com;
    sp.p_b = st.p_E - sys.exo.body(st.exo_body).inertia.com;
    sp.r0_a = st.r0_H;
    sp.stiffness = st.stiffness;
    sp.damping = st.damping;
    d.springs.push_back(std::move(sp));
  }
  return d;
}

void compareReplay(const System& sys, VerifyResult& R) {
  const int ns = static_cast<int>(R.replay.frames.size()), nr = static_cast<int>(R.ref_q_h.rows());
  R.sim_q_h.resize(ns, kNumCoords), R.sim_q_e.resize(ns, kNumCoords);
  std::array<std::array<double, 4>, 2> sum2{};
  for (auto& e : R.error)
    for (AngleError& a : e) a = {1e300, -1e300, 0};
  R.first_outside_bands_s = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < ns; ++k) {
    const SimFrame& f = R.replay.frames[static_cast<size_t>(k)];
    VecX<double> q, qd, qdd;
    // the angles as continuous tracks: fromBodyStates gives each in (-pi, pi], and a replay that falls
    // turned a joint past 180 deg into a jump of 360 (errors of 238 deg that were wrap-arounds). Each
    // angle is taken within half a turn of its value at the sample before (of the reference's at the first).
    auto unwrap = [&](Eigen::MatrixXd& sim, const Eigen::MatrixXd& ref) {
      for (int c = kPitch; c < kNumCoords; ++c) {
        const double near = k > 0 ? sim(k - 1, c) : (k < ref.rows() ? ref(k, c) : q[c]);
        q[c] = near + std::remainder(q[c] - near, 2 * std::numbers::pi);
      }
      sim.row(k) = q.transpose();
    };
    fromBodyStates(sys.human, &f.bodies[0], q, qd, qdd);
    unwrap(R.sim_q_h, R.ref_q_h);
    fromBodyStates(sys.exo, &f.bodies[kBodiesPerModel], q, qd, qdd);
    unwrap(R.sim_q_e, R.ref_q_e);
    for (int s = 0; s < 2; ++s)
      for (int j = 0; j < 4; ++j) {
        const int c = kVerifiedCoords[static_cast<size_t>(j)];
        const double e = kRad2Deg * (s == 0 ? R.sim_q_h(k, c) - R.ref_q_h(k, c) : R.sim_q_e(k, c) - R.ref_q_e(k, c));
        AngleError& a = R.error[static_cast<size_t>(s)][static_cast<size_t>(j)];
        a.min = std::min(a.min, e), a.max = std::max(a.max, e);
        sum2[static_cast<size_t>(s)][static_cast<size_t>(j)] += e * e;
        const double* band = j % 2 == 0 ? kPaperHipBand : kPaperKneeBand;
        if ((e < band[0] || e > band[1]) && std::isnan(R.first_outside_bands_s)) R.first_outside_bands_s = R.t[static_cast<size_t>(k)];
      }
  }
  R.within_paper_bands = R.replay.ok && ns == nr;
  R.max_abs_error_deg = 0;
  for (int s = 0; s < 2; ++s)
    for (int j = 0; j < 4; ++j) {
      AngleError& a = R.error[static_cast<size_t>(s)][static_cast<size_t>(j)];
      a.rms = ns > 0 ? std::sqrt(sum2[static_cast<size_t>(s)][static_cast<size_t>(j)] / ns) : 0;
      if (ns == 0) a.min = a.max = a.rms = std::numeric_limits<double>::quiet_NaN();
      const bool hip = j % 2 == 0;
      const double* band = hip ? kPaperHipBand : kPaperKneeBand;
      R.within_paper_bands = R.within_paper_bands && a.min >= band[0] && a.max <= band[1];
      R.max_abs_error_deg = std::max({R.max_abs_error_deg, std::abs(a.min), std::abs(a.max)});
    }
}

namespace {

/// Stage 1 of verify(): the reference DAE, every joint and each upper body's pitch motion-driven along
/// the gait, each base tied to its path by the support spring-damper.
DaeModel referenceDae(const System& sys, const GaitKinematics& kin, const VerifyOptions& opt) {
  const bool periodic = kin.period > 0;
  DaeModel ref = daeModel(sys, opt.contact);
  for (int s = 0; s < 2; ++s) {
    const Eigen::MatrixXd& q = s == 0 ? kin.q_h : kin.q_e;
    for (int j = 0; j < 6; ++j) {
      DaeJoint& dj = ref.joints[static_cast<size_t>(6 * s + j)];
      dj.drive = Drive::Motion;
      dj.reference = channel(kin.t, q, kHipR + j, kin.period, dj.name + " reference");
    }
    DaeAngleDrive& ad = ref.angle_drives[static_cast<size_t>(s)];
    ad.drive = Drive::Motion;
    ad.reference = channel(kin.t, q, kPitch, kin.period, "pitch reference");
    if (opt.support_omega > 0) {
      DaeSupport& sp = ref.supports[static_cast<size_t>(s)];
      const double mass = model(sys, s).totalMass();
      sp.drive = Drive::Motion;
      sp.stiffness = mass * opt.support_omega * opt.support_omega;
      sp.damping = 2 * opt.support_zeta * mass * opt.support_omega;
      // the kinematic base path; it advances by one stride per cycle
      std::vector<double> tx(kin.t), x(kin.t.size()), y(kin.t.size());
      for (size_t k = 0; k < kin.t.size(); ++k) x[k] = q(static_cast<int>(k), kBaseX), y[k] = q(static_cast<int>(k), kBaseY);
      if (periodic) {
        tx.push_back(kin.t.front() + kin.period);
        x.push_back(x.front() + kin.speed * kin.period);
        y.push_back(y.front());
      }
      sp.x_ref = QuinticSpline(tx, x, false, "base x reference");
      sp.y_ref = QuinticSpline(tx, y, periodic, "base y reference");
    }
  }
  return ref;
}

/// The reference's start: the gait's first sample, each model lowered so that its lowest contact
/// point is pressed in by the static penetration that carries its weight on one point,
/// k delta^e = m g.
std::vector<BodyState> loadedStart(const System& sys, const GaitKinematics& kin, const VerifyOptions& opt, size_t nbodies) {
  std::vector<BodyState> init(nbodies);
  Workspace<double> wh(sys.human), we(sys.exo);
  VecX<double> qh = kin.q_h.row(0).transpose(), qe = kin.q_e.row(0).transpose();
  for (int s = 0; s < 2; ++s) {
    const Model& mdl = model(sys, s);
    Workspace<double>& w = s == 0 ? wh : we;
    VecX<double>& q = s == 0 ? qh : qe;
    const VecX<double> z = VecX<double>::Zero(mdl.nv());
    forwardKinematics<double>(mdl, w, q, z, z);
    double hmin = 1e300;
    for (int i = 0; i < mdl.nb(); ++i)
      for (const ContactPoint& c : mdl.body(i).contacts) hmin = std::min(hmin, pointPosition(w, i, c.p_B).y() - c.radius);
    const double delta = std::pow(mdl.totalMass() * std::abs(mdl.gravity().y()) / opt.contact.stiffness, 1 / opt.contact.exponent);
    q[kBaseY] -= hmin + delta;
  }
  toBodyStates(sys.human, wh, qh, kin.qd_h.row(0).transpose(), kin.qdd_h.row(0).transpose(), &init[0]);
  toBodyStates(sys.exo, we, qe, kin.qd_e.row(0).transpose(), kin.qdd_e.row(0).transpose(), &init[kBodiesPerModel]);
  return init;
}

/// What the replay is driven by, sampled on the reference's frames: per time, the 8 replayed torques
/// [human hip_r, knee_r, hip_l, knee_l, exo the same], the 2 support moments and the 4 support forces.
struct ReferenceDrive {
  std::vector<double> t;
  std::vector<std::array<double, 14>> value;
  /// Column c over the samples, times scale, through the paper's cubic spline (ADAMS' CUBSPL).
  CubicSpline spline(int c, double scale, const std::string& what) const {
    std::vector<double> y(t.size());
    for (size_t k = 0; k < t.size(); ++k) y[k] = scale * value[k][static_cast<size_t>(c)];
    return CubicSpline(t, y, CubicSpline::End::NotAKnot, what);
  }
};

/// Stage 2 of verify(): the Newton-Euler torques of every reference frame (with the link mass of
/// opt.id_mass_link scaled, if any), the reference's tables at the output frames (R.t, R.ref_q_*,
/// R.tau_*, R.support_*, the NE-vs-DAE differences), and the drive samples for the replay.
ReferenceDrive newtonEulerOnReference(const System& sys, const DaeModel& ref, const VerifyOptions& opt, VerifyResult& R) {
  int nr = 0;
  for (const SimFrame& f : R.reference.frames) nr += f.is_output ? 1 : 0;
  R.ref_q_h.resize(nr, kNumCoords), R.ref_q_e.resize(nr, kNumCoords);
  R.tau_dae_h.resize(nr, 6), R.tau_dae_e.resize(nr, 6), R.tau_ne_h.resize(nr, 6), R.tau_ne_e.resize(nr, 6);
  R.support_moment.resize(nr, 2);
  R.support_force.resize(nr, 4);
  System id_sys = sys;
  if (!opt.id_mass_link.empty()) {
    const bool human = sys.human.find(opt.id_mass_link) >= 0;
    if (!human && sys.exo.find(opt.id_mass_link) < 0) throw InputError("verifier: no link named '" + opt.id_mass_link + "'");
    (human ? id_sys.human : id_sys.exo) = (human ? sys.human : sys.exo).withMassScaled(opt.id_mass_link, opt.id_mass_factor);
  }
  Workspace<double> wh(id_sys.human), we(id_sys.exo);
  ReferenceDrive drive;
  int row = 0;
  for (const SimFrame& f : R.reference.frames) {
    VecX<double> th(6), te(6);
    VecX<double>* out[2] = {&th, &te};
    double res = 0;
    newtonEuler(id_sys, f, ref, opt.id_straps, wh, we, out, res);
    if (f.is_output) {  // the output frames' multipliers are solved exactly (simulate())
      R.ne_base_residual_max = std::max(R.ne_base_residual_max, res);
      for (int j = 0; j < 6; ++j)
        R.ne_vs_dae_max_abs_diff = std::max({R.ne_vs_dae_max_abs_diff, std::abs(th[j] - f.joint_torque[static_cast<size_t>(j)]),
                                             std::abs(te[j] - f.joint_torque[static_cast<size_t>(6 + j)])});
    }
    // drive samples at least 10 us apart: IDA's first steps are far shorter, and a spline through
    // samples that close turns round-off into wild oscillations
    const bool last = &f == &R.reference.frames.back();
    if (drive.t.empty() || f.t >= drive.t.back() + 1e-5 || (last && f.t > drive.t.back())) {
      drive.t.push_back(f.t);
      drive.value.push_back({th[0], th[1], th[3], th[4], te[0], te[1], te[3], te[4], f.angle_moment[0], f.angle_moment[1],
                             f.support_force[0].x(), f.support_force[0].y(), f.support_force[1].x(), f.support_force[1].y()});
    }
    if (!f.is_output) continue;
    R.t.push_back(f.t);
    VecX<double> q, qd, qdd;
    fromBodyStates(sys.human, &f.bodies[0], q, qd, qdd);
    R.ref_q_h.row(row) = q.transpose();
    fromBodyStates(sys.exo, &f.bodies[kBodiesPerModel], q, qd, qdd);
    R.ref_q_e.row(row) = q.transpose();
    for (int j = 0; j < 6; ++j) {
      R.tau_dae_h(row, j) = f.joint_torque[static_cast<size_t>(j)];
      R.tau_dae_e(row, j) = f.joint_torque[static_cast<size_t>(6 + j)];
    }
    R.support_moment.row(row) << f.angle_moment[0], f.angle_moment[1];
    R.support_force.row(row) << f.support_force[0].x(), f.support_force[0].y(), f.support_force[1].x(), f.support_force[1].y();
    R.tau_ne_h.row(row) = th.transpose();
    R.tau_ne_e.row(row) = te.transpose();
    ++row;
  }
  return drive;
}

/// Stage 3 of verify(): the replay DAE, the reference's with the chosen hips and knees driven by the
/// Newton-Euler torques (times opt.torque_scale), ankles still by their angles; the support the
/// reference's elements (ReplaySupport::Same) or what they applied there, as functions of time.
DaeModel replayDae(const DaeModel& ref, const ReferenceDrive& drive, const VerifyOptions& opt) {
  DaeModel rep = ref;
  const int torque_joints[4] = {0, 1, 3, 4};  // hip_r, knee_r, hip_l, knee_l within a model
  for (int s = 0; s < 2; ++s) {
    for (int jj = 0; jj < 4; ++jj) {
      if (!opt.replay_torque[static_cast<size_t>(s)][static_cast<size_t>(jj)]) continue;
      DaeJoint& dj = rep.joints[static_cast<size_t>(6 * s + torque_joints[jj])];
      dj.drive = Drive::Torque;
      dj.torque = drive.spline(4 * s + jj, opt.torque_scale, dj.name + " torque");
    }
    if (opt.replay_support == ReplaySupport::Same) continue;  // the reference's elements, unchanged
    DaeAngleDrive& ad = rep.angle_drives[static_cast<size_t>(s)];
    ad.drive = Drive::Torque;
    ad.moment = drive.spline(8 + s, 1.0, "support moment");
    DaeSupport& sp = rep.supports[static_cast<size_t>(s)];
    sp.drive = Drive::Torque;
    sp.fx = drive.spline(10 + 2 * s, 1.0, "support force x");
    sp.fy = drive.spline(11 + 2 * s, 1.0, "support force y");
  }
  return rep;
}

/// Stage 5 of verify(): how far the residual support in the replay departed from what it applied in
/// the reference, also relative to what it applied at its peak there (per model: an exo error moves
/// the exo's support, which is a fifth of the wearer's); R.support_change_*, R.support_corrected.
void supportChange(const VerifyOptions& opt, VerifyResult& R) {
  const int ns = static_cast<int>(R.replay.frames.size()), nr = static_cast<int>(R.support_force.rows());
  std::array<double, 2> change_moment{0, 0}, change_force{0, 0};  // [human, exo] support departures
  if (opt.replay_support == ReplaySupport::Same)
    for (int k = 0; k < ns; ++k) {
      const SimFrame& f = R.replay.frames[static_cast<size_t>(k)];
      for (int s = 0; s < 2; ++s) {
        const auto su = static_cast<size_t>(s);
        const Vec2<double> ref_force(R.support_force(k, 2 * s), R.support_force(k, 2 * s + 1));
        change_moment[su] = std::max(change_moment[su], std::abs(f.angle_moment[su] - R.support_moment(k, s)));
        change_force[su] = std::max(change_force[su], (f.support_force[su] - ref_force).norm());
      }
    }
  for (int s = 0; s < 2; ++s) {
    const auto su = static_cast<size_t>(s);
    double peak_moment = 0, peak_force = 0;
    for (int k = 0; k < nr; ++k) {
      peak_moment = std::max(peak_moment, std::abs(R.support_moment(k, s)));
      peak_force = std::max(peak_force, Vec2<double>(R.support_force(k, 2 * s), R.support_force(k, 2 * s + 1)).norm());
    }
    R.support_change_moment = std::max(R.support_change_moment, change_moment[su]);
    R.support_change_force = std::max(R.support_change_force, change_force[su]);
    if (peak_moment > 0) R.support_change_relative = std::max(R.support_change_relative, change_moment[su] / peak_moment);
    if (peak_force > 0) R.support_change_relative = std::max(R.support_change_relative, change_force[su] / peak_force);
  }
  R.support_corrected = R.support_change_relative > kSupportCorrectedFraction;
}

}  // namespace

VerifyResult verify(const System& sys, const GaitKinematics& kin, const VerifyOptions& opt) {
  checkCoordinateLayout(sys.human, sys.human_seg);
  checkCoordinateLayout(sys.exo, sys.exo_seg);
  VerifyResult R;
  std::vector<double> t_out = kin.t;
  if (kin.period > 0) t_out.push_back(kin.t.front() + kin.period);
  // 1. the reference, everything motion-driven, recorded at every solver step too: its torques feed
  //    the replay's splines, and the steps follow the fast contact transients that a fixed sample
  //    grid would alias
  const DaeModel ref = referenceDae(sys, kin, opt);
  SimOptions ref_opt = opt.sim;
  ref_opt.record_steps = true;
  R.reference = simulate(ref, loadedStart(sys, kin, opt, ref.bodies.size()), t_out, ref_opt);
  // 2. Newton-Euler on the reference
  const ReferenceDrive drive = newtonEulerOnReference(sys, ref, opt, R);
  if (!R.reference.ok || R.t.size() < 4) {
    markReplayNotRun(R);
    return R;
  }
  // 3. the replay: hips and knees torque-driven, ankles motion-driven, the support the reference's
  R.replay = simulate(replayDae(ref, drive, opt), R.reference.frames[0].bodies, R.t, replayOptions(opt.sim));
  // 4. the replay against the reference; 5. what the support corrected; 6. what held the upper bodies,
  //    against OpenSim's guidance (at the output samples of the reference, over the replay's frames)
  compareReplay(sys, R);
  supportChange(opt, R);
  R.reference_support = supportStats(R.reference, 0, static_cast<int>(R.reference.frames.size()));
  R.replay_support = supportStats(R.replay, 0, static_cast<int>(R.replay.frames.size()));
  R.within_guidance = R.replay.ok && R.replay_support[0].within_guidance() && R.replay_support[1].within_guidance();
  return R;
}

}  // namespace hexo
