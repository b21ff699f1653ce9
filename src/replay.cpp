// Replaying the inverse dynamics' torques on the DAE (include/hexo/verify.hpp, docs/verifier.md).
#include "dae_states.hpp"

#include <hexo/bounds.hpp>
#include <hexo/errors.hpp>
#include <hexo/io.hpp>
#include <hexo/verify.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <future>
#include <limits>
#include <numbers>

namespace hexo {

namespace {

using detail::fromBodyStates;
using detail::kBodiesPerModel;
using detail::markReplayNotRun;
using detail::model;
using detail::replayOptions;
using detail::toBodyStates;

constexpr int kReplayedJoints[4] = {0, 1, 3, 4};  // hip_r, knee_r, hip_l, knee_l among a model's six joints

/// The slip velocity at which a point's friction is F_x / F_y of its normal force:
/// mu(v) falls monotonically from mu_s at -v_s to -mu_s at v_s (contact.hpp).
double slipVelocity(const ContactParams& c, double ratio) {
  ratio = std::clamp(ratio, -0.999 * c.mu_static, 0.999 * c.mu_static);
  double lo = -c.v_stiction, hi = c.v_stiction;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (frictionCoefficient(c, mid) > ratio ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// Heights h and forward velocities vx of a model's contact points in the state (q, qd) (the
/// material point at each sphere's bottom: its centre's vx + w r, as the DAE's contact slips), and
/// which foot each is on (-1: neither).
void contactHeights(const Model& m, const Segments& seg, Workspace<double>& ws, const VecX<double>& q, const VecX<double>& qd,
                    std::vector<double>& h, std::vector<double>& vx, std::vector<int>& foot) {
  const VecX<double> z = VecX<double>::Zero(m.nv());
  forwardKinematics<double>(m, ws, q, qd, z);
  h.clear(), vx.clear(), foot.clear();
  for (int i = 0; i < m.nb(); ++i)
    for (const ContactPoint& p : m.body(i).contacts) {
      h.push_back(pointPosition(ws, i, p.p_B).y() - p.radius);
      vx.push_back(pointVelocity(ws, i, p.p_B).x() + ws.v[static_cast<size_t>(i)][0] * p.radius);
      foot.push_back(i == seg.foot_r ? 0 : (i == seg.foot_l ? 1 : -1));
    }
}

/// The motion of one model on the compliant ground (docs/verifier.md, "The motion on the contact
/// model"). The inverse dynamics assumes a rigid ground; Table 3's contact carries a load only where
/// a point sinks in, and through its friction pushes horizontally only where the point slips. The
/// model is moved rigidly by a smooth shift of its base, per sample:
///   sink s:   sum over the loaded feet's points of k max(0, s - h_i)^e = F_y   (the total vertical reaction)
///   slip u:   du/dt = v + v_g - v_f,  mu(v) = F_x / F_y                         (the total horizontal one)
/// where v_f is the loaded points' own forward velocity in the given motion, weighted by their loads
/// (0 for a motion whose stance feet do not slide, as the fitted one's; a treadmill recording's feet
/// move with the belt, about -1.16 m/s on the shared trial), and v_g the ground's (ContactParams::
/// ground_speed: the belt's, so that the placed feet move with it rather than slide on it).
/// This leaves every joint angle as it was. What it leaves unmatched (each foot's share and centre
/// of pressure, a swinging foot that the sink puts on the ground) is what the check measures.

Eigen::MatrixXd contactReference(const Model& m, const Segments& seg, const std::vector<double>& t, const std::vector<SupportState>& support,
                                 const Eigen::MatrixXd& q_fit, const Eigen::MatrixXd& qd_fit, const Eigen::MatrixXd& ground, const ContactParams& c,
                                 bool slip) {
  const int n = static_cast<int>(t.size());
  Workspace<double> ws(m);
  Eigen::MatrixXd out = q_fit;
  std::vector<double> h, vx;
  std::vector<int> foot;
  double u = 0, v_prev = 0;
  for (int k = 0; k < n; ++k) {
    VecX<double> q = q_fit.row(k).transpose();
    const double Fx = ground(k, 0) + ground(k, 3), Fy = ground(k, 1) + ground(k, 4);
    // the feet on the ground: those the gait's phases put there, and any the inverse dynamics loaded
    const std::array<bool, 2> loaded{ground(k, 1) > 0 || support[static_cast<size_t>(k)].contact[0],
                                     ground(k, 4) > 0 || support[static_cast<size_t>(k)].contact[1]};
    contactHeights(m, seg, ws, q, qd_fit.row(k).transpose(), h, vx, foot);
    // sink: bisection, the load grows with s; the points of every foot on the ground carry load (as
    // in the DAE), whether or not the inverse dynamics gave that foot a share: counting only the
    // feet with a share made the sink jump where one turned from 0 to a newton (the default gait's
    // start: the base then rose 2 mm in 5 ms and the ground let go for 60 ms)
    double sink = 0;
    if (Fy > 0) {
      double lo = 1e300;
      for (size_t i = 0; i < h.size(); ++i)
        if (foot[i] >= 0 && loaded[static_cast<size_t>(foot[i])]) lo = std::min(lo, h[i]);
      if (lo < 1e300) {
        double hi = lo + std::pow(Fy / c.stiffness, 1 / c.exponent);
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (lo + hi);
          double load = 0;
          for (size_t i = 0; i < h.size(); ++i)
            if (foot[i] >= 0 && loaded[static_cast<size_t>(foot[i])] && h[i] < mid) load += c.stiffness * std::pow(mid - h[i], c.exponent);
          (load < Fy ? lo : hi) = mid;
        }
        sink = 0.5 * (lo + hi);
      }
    }
    double v_f = 0, w_f = 0;  // the loaded points' load-weighted forward velocity
    for (size_t i = 0; i < h.size(); ++i)
      if (foot[i] >= 0 && loaded[static_cast<size_t>(foot[i])] && h[i] < sink) {
        const double w = std::pow(sink - h[i], c.exponent);
        v_f += w * vx[i], w_f += w;
      }
    // the points then move at the ground's speed (a treadmill's belt) plus the slip the friction needs
    const double v = slip && Fy > 0 ? slipVelocity(c, Fx / Fy) + c.ground_speed - (w_f > 0 ? v_f / w_f : 0.0) : 0.0;
    if (k > 0) u += 0.5 * (v + v_prev) * (t[static_cast<size_t>(k)] - t[static_cast<size_t>(k - 1)]);
    v_prev = v;
    q[kBaseX] += u, q[kBaseY] -= sink;
    out.row(k) = q.transpose();
  }
  return out;
}

/// The DAE of the placed motion: every joint motion-driven, each upper body's pitch following it, each
/// base tied to it by the support spring-damper, the straps' rest offsets following the two models'
/// different placements.
DaeModel placedDae(const System& sys, const GaitKinematics& kin, const std::array<Eigen::MatrixXd, 2>& qp, const VerifyOptions& opt) {
  const int n = static_cast<int>(kin.t.size());
  auto spline = [&](const Eigen::MatrixXd& q, int c, const std::string& what) {
    return QuinticSpline(kin.t, std::vector<double>(q.col(c).data(), q.col(c).data() + n), false, what);
  };
  DaeModel dm = daeModel(sys, opt.contact);
  for (int s = 0; s < 2; ++s) {
    const auto su = static_cast<size_t>(s);
    for (int j = 0; j < 6; ++j) {
      DaeJoint& dj = dm.joints[static_cast<size_t>(6 * s + j)];
      dj.drive = Drive::Motion;
      dj.reference = spline(qp[su], kHipR + j, dj.name + " reference");
    }
    // residual support: the pitch follows the motion, the base a spring-damper to its path
    DaeAngleDrive& ad = dm.angle_drives[su];
    ad.drive = Drive::Motion;
    ad.reference = spline(qp[su], kPitch, "pitch reference");
    if (opt.support_omega > 0) {
      DaeSupport& sp = dm.supports[su];
      const double mass = model(sys, s).totalMass();
      sp.drive = Drive::Motion;
      sp.stiffness = mass * opt.support_omega * opt.support_omega;
      sp.damping = 2 * opt.support_zeta * mass * opt.support_omega;
      sp.x_ref = spline(qp[su], kBaseX, "base x reference");
      sp.y_ref = spline(qp[su], kBaseY, "base y reference");
    }
  }
  // the straps: the two models' placements differ (the exo sinks less under its smaller load), which
  // would stretch the straps by what the rigid-ground inverse dynamics never saw; their rest offsets
  // follow that difference, so that the straps pull as in the inverse dynamics:
  //   o(t) = [p_E(q_E placed) - p_E(q_E)] - [p_H(q_H placed) - p_H(q_H)]
  Workspace<double> wh(sys.human), we(sys.exo);
  std::vector<std::vector<double>> ox(sys.straps.size(), std::vector<double>(static_cast<size_t>(n))), oy = ox;
  auto at = [](const Model& mdl, Workspace<double>& w, const Eigen::MatrixXd& q, int k, int body, const Vec2<double>& p) {
    const VecX<double> z = VecX<double>::Zero(mdl.nv());
    forwardKinematics<double>(mdl, w, q.row(k).transpose(), z, z);
    return pointPosition(w, body, p);
  };
  for (int k = 0; k < n; ++k)
    for (size_t j = 0; j < sys.straps.size(); ++j) {
      const Strap& st = sys.straps[j];
      const Vec2<double> dE = at(sys.exo, we, qp[1], k, st.exo_body, st.p_E) - at(sys.exo, we, kin.q_e, k, st.exo_body, st.p_E);
      const Vec2<double> dH = at(sys.human, wh, qp[0], k, st.human_body, st.p_H) - at(sys.human, wh, kin.q_h, k, st.human_body, st.p_H);
      ox[j][static_cast<size_t>(k)] = dE.x() - dH.x(), oy[j][static_cast<size_t>(k)] = dE.y() - dH.y();
    }
  for (size_t j = 0; j < sys.straps.size(); ++j) {
    dm.springs[j].offset_x = QuinticSpline(kin.t, ox[j], false, sys.straps[j].name + " placement offset");
    dm.springs[j].offset_y = QuinticSpline(kin.t, oy[j], false, sys.straps[j].name + " placement offset");
  }
  return dm;
}

}  // namespace

std::array<ResidualSupportStats, 2> supportStats(const SimResult& sim, int first, int last) {
  std::array<ResidualSupportStats, 2> out;
  for (int s = 0; s < 2; ++s) {
    ResidualSupportStats& st = out[static_cast<size_t>(s)];
    double f2 = 0, m2 = 0;
    int cnt = 0;
    for (int k = first; k < last; ++k) {
      const SimFrame& f = sim.frames[static_cast<size_t>(k)];
      if (!f.is_output) continue;
      ++cnt;
      const double F = f.support_force[static_cast<size_t>(s)].norm(), M = std::abs(f.angle_moment[static_cast<size_t>(s)]);
      st.peak_force = std::max(st.peak_force, F), st.peak_moment = std::max(st.peak_moment, M);
      f2 += F * F, m2 += M * M;
    }
    cnt = std::max(1, cnt);
    st.rms_force = std::sqrt(f2 / cnt), st.rms_moment = std::sqrt(m2 / cnt);
  }
  return out;
}

ReplayTorques replayTorques(const IdResult& id) {
  ReplayTorques r;
  r.t = id.t;
  const int n = static_cast<int>(id.samples.size());
  for (int s = 0; s < 2; ++s) r.tau[static_cast<size_t>(s)].resize(n, 6), r.ground[static_cast<size_t>(s)].setZero(n, 6);
  for (int k = 0; k < n; ++k) {
    const IdSample& x = id.samples[static_cast<size_t>(k)];
    for (int j = 0; j < 6; ++j) r.tau[0](k, j) = x.tau_h[static_cast<size_t>(j)], r.tau[1](k, j) = x.tau_e[static_cast<size_t>(j)];
    for (int side = 0; side < 2; ++side)
      for (int s = 0; s < 2; ++s) {
        const FootReaction& f = (s == 0 ? x.grf_h : x.grf_e)[static_cast<size_t>(side)];
        if (f.loaded && f.F.y() > 0) r.ground[static_cast<size_t>(s)].row(k).segment<3>(3 * side) << f.F.x(), f.F.y(), f.cop_x;
      }
  }
  return r;
}

ReplayTorques replayTorques(const CsvTable& table, const std::vector<double>& t) {
  auto col = [&](const std::string& name) {
    const int c = table.column(name);
    if (c < 0) throw InputError(table.source + ": no column '" + name + "' (expected the columns of hexo id's id.csv)");
    return static_cast<size_t>(c);
  };
  const size_t ct = col("time_s");
  std::array<std::array<size_t, 6>, 2> ctau{};
  std::array<std::array<size_t, 6>, 2> cground{};
  for (int s = 0; s < 2; ++s) {
    const std::string who = s == 0 ? "human" : "exo";
    for (int j = 0; j < 6; ++j) ctau[static_cast<size_t>(s)][static_cast<size_t>(j)] = col(who + "_" + kJointNames[static_cast<size_t>(j)] + "_torque_Nm");
    for (int side = 0; side < 2; ++side) {
      const std::string base = "grf_" + who + "_" + (side == 0 ? "r" : "l");
      cground[static_cast<size_t>(s)][static_cast<size_t>(3 * side)] = col(base + "_Fx_N");
      cground[static_cast<size_t>(s)][static_cast<size_t>(3 * side + 1)] = col(base + "_Fy_N");
      cground[static_cast<size_t>(s)][static_cast<size_t>(3 * side + 2)] = col(base + "_cop_x_m");
    }
  }
  ReplayTorques r;
  r.t = t;
  const int n = static_cast<int>(t.size());
  for (int s = 0; s < 2; ++s) r.tau[static_cast<size_t>(s)].resize(n, 6), r.ground[static_cast<size_t>(s)].setZero(n, 6);
  size_t row = 0;
  for (int k = 0; k < n; ++k) {
    const double tk = t[static_cast<size_t>(k)];
    while (row < table.rows.size() && table.rows[row][ct] < tk - 1e-6) ++row;
    if (row == table.rows.size() || std::abs(table.rows[row][ct] - tk) > 1e-6)
      throw InputError(table.source + ": no row at time " + fmtTime(tk) + " s (the motion's sample " + std::to_string(k + 1) +
                       "); the torques must come from hexo id on the same gait, --samples and --cycle");
    const std::vector<double>& x = table.rows[row];
    for (int s = 0; s < 2; ++s) {
      const auto su = static_cast<size_t>(s);
      for (int j = 0; j < 6; ++j) {
        // hexo id's own bound on what it writes (bounds::kMaxResultTorque): beyond it no torque of a joint
        const size_t c = ctau[su][static_cast<size_t>(j)];
        if (!(std::abs(x[c]) <= bounds::kMaxResultTorque))
          throw InputError(table.source + ": row at t = " + fmtTime(tk) + " s, column '" + table.header[c] + "': " + fmt(x[c]) +
                           " N m; expected a joint torque within +-" + fmt(bounds::kMaxResultTorque) + " N m");
        r.tau[su](k, j) = x[c];
      }
      for (int side = 0; side < 2; ++side)
        if (x[cground[su][static_cast<size_t>(3 * side + 1)]] > 0)
          for (int c = 0; c < 3; ++c) r.ground[su](k, 3 * side + c) = x[cground[su][static_cast<size_t>(3 * side + c)]];
    }
  }
  return r;
}

namespace {

/// The given motion placed on the contact model (contactReference), per model [human, exo]: the
/// placed coordinates and their rates (the recorded rates plus the placement's, splined).
struct PlacedMotion {
  std::array<Eigen::MatrixXd, 2> q, qd;
};

/// Stage 1 of verifyTorques(): the motion placed on the compliant ground; R.ref_q_*, R.placement_change_max.
PlacedMotion placeMotion(const System& sys, const GaitKinematics& kin, const ReplayTorques& torques, const VerifyOptions& opt, VerifyResult& R) {
  const int n = static_cast<int>(kin.t.size());
  PlacedMotion p;
  for (int s = 0; s < 2; ++s) {
    const auto su = static_cast<size_t>(s);
    const Eigen::MatrixXd &q = s == 0 ? kin.q_h : kin.q_e, &qd = s == 0 ? kin.qd_h : kin.qd_e;
    p.q[su] = contactReference(model(sys, s), s == 0 ? sys.human_seg : sys.exo_seg, kin.t, kin.support, q, qd, torques.ground[su],
                               opt.contact, opt.placement_slip);
    p.qd[su] = qd;  // plus the correction's rates (splined)
    for (int c = 0; c < kNumCoords; ++c) {
      std::vector<double> y(static_cast<size_t>(n));
      for (int k = 0; k < n; ++k) y[static_cast<size_t>(k)] = p.q[su](k, c) - q(k, c);
      const QuinticSpline dspl(kin.t, y, false, "placement");
      for (int k = 0; k < n; ++k) p.qd[su](k, c) += dspl.derivative(kin.t[static_cast<size_t>(k)], 1);
      R.placement_change_max[su][static_cast<size_t>(c)] = Eigen::Map<const Eigen::VectorXd>(y.data(), n).cwiseAbs().maxCoeff();
    }
  }
  R.ref_q_h = p.q[0], R.ref_q_e = p.q[1];
  const double duration = kin.t.back() - kin.t.front();
  for (int s = 0; s < 2; ++s) {
    const auto su = static_cast<size_t>(s);
    const Eigen::MatrixXd& q = s == 0 ? kin.q_h : kin.q_e;
    R.placement_advance_speed[su] = ((p.q[su](n - 1, kBaseX) - q(n - 1, kBaseX)) - (p.q[su](0, kBaseX) - q(0, kBaseX))) / duration;
  }
  return p;
}

/// The placed motion's first sample as the DAE's body states.
std::vector<BodyState> placedStart(const System& sys, const GaitKinematics& kin, const PlacedMotion& p, size_t nbodies) {
  std::vector<BodyState> init(nbodies);
  for (int s = 0; s < 2; ++s) {
    const Model& m = model(sys, s);
    Workspace<double> ws(m);
    const auto su = static_cast<size_t>(s);
    toBodyStates(m, ws, p.q[su].row(0).transpose(), p.qd[su].row(0).transpose(), (s == 0 ? kin.qdd_h : kin.qdd_e).row(0).transpose(),
                 &init[su * kBodiesPerModel]);
  }
  return init;
}

/// RMS of the given torques less the needed ones over the hips and knees, per model, by the legs'
/// phase: both legs in double support, the loaded leg in single support, the swinging leg
/// (R.torque_diff_rms).
void torqueDiffByPhase(const std::vector<SupportState>& support, VerifyResult& R) {
  std::array<std::array<double, 3>, 2> sum{};
  std::array<std::array<int, 3>, 2> count{};
  const auto nr = std::min(static_cast<size_t>(R.tau_ne_h.rows()), support.size());
  for (size_t k = 0; k < nr; ++k)
    for (int side = 0; side < 2; ++side) {
      const SupportState& st = support[k];
      const int phase = st.doubleSupport() ? VerifyResult::kDoubleSupport
                        : st.contact[static_cast<size_t>(side)] ? VerifyResult::kStanceLeg
                                                                  : VerifyResult::kSwingLeg;
      for (int s = 0; s < 2; ++s)
        for (int j : {3 * side, 3 * side + 1}) {  // that leg's hip and knee
          const Eigen::MatrixXd &given = s == 0 ? R.tau_ne_h : R.tau_ne_e, &needed = s == 0 ? R.tau_dae_h : R.tau_dae_e;
          const double d = given(static_cast<Eigen::Index>(k), j) - needed(static_cast<Eigen::Index>(k), j);
          sum[static_cast<size_t>(s)][static_cast<size_t>(phase)] += d * d, ++count[static_cast<size_t>(s)][static_cast<size_t>(phase)];
        }
    }
  for (size_t s = 0; s < 2; ++s)
    for (size_t p = 0; p < 3; ++p) R.torque_diff_rms[s][p] = count[s][p] ? std::sqrt(sum[s][p] / count[s][p]) : 0.0;
}

/// Stage 2's tables, from the reference's frames: the torques the DAE needed beside the given ones,
/// the support, the ground per foot against the given one (R.tau_*, R.support_*, R.ne_vs_dae_max_abs_diff,
/// R.ground_diff_*, R.reference_support).
void referenceTables(const System& sys, const ReplayTorques& torques, VerifyResult& R) {
  const int nr = static_cast<int>(R.reference.frames.size());
  R.tau_dae_h.resize(nr, 6), R.tau_dae_e.resize(nr, 6), R.tau_ne_h.resize(nr, 6), R.tau_ne_e.resize(nr, 6);
  R.support_moment.resize(nr, 2), R.support_force.resize(nr, 4);
  for (int k = 0; k < nr; ++k) {
    const SimFrame& f = R.reference.frames[static_cast<size_t>(k)];
    for (int j = 0; j < 6; ++j) {
      R.tau_dae_h(k, j) = f.joint_torque[static_cast<size_t>(j)];
      R.tau_dae_e(k, j) = f.joint_torque[static_cast<size_t>(6 + j)];
      R.tau_ne_h(k, j) = torques.tau[0](k, j);
      R.tau_ne_e(k, j) = torques.tau[1](k, j);
    }
    for (int jj = 0; jj < 4; ++jj) {  // the replayed joints: how far the given torques are from what the DAE needs
      const int j = kReplayedJoints[jj];
      R.ne_vs_dae_max_abs_diff = std::max({R.ne_vs_dae_max_abs_diff, std::abs(R.tau_ne_h(k, j) - R.tau_dae_h(k, j)), std::abs(R.tau_ne_e(k, j) - R.tau_dae_e(k, j))});
    }
    R.support_moment.row(k) << f.angle_moment[0], f.angle_moment[1];
    R.support_force.row(k) << f.support_force[0].x(), f.support_force[0].y(), f.support_force[1].x(), f.support_force[1].y();
    // the ground per foot, the DAE's against the inverse dynamics'
    const FrameGround g = frameGround(sys, f);
    for (int s = 0; s < 2; ++s) {
      for (int side = 0; side < 2; ++side) {
        const Vec2<double> id(torques.ground[static_cast<size_t>(s)](k, 3 * side), torques.ground[static_cast<size_t>(s)](k, 3 * side + 1));
        const double d = (g.foot[static_cast<size_t>(2 * s + side)] - id).norm();
        double& peak = R.ground_diff_peak[static_cast<size_t>(s)][static_cast<size_t>(side)];
        peak = std::max(peak, d);
        R.ground_diff_rms[static_cast<size_t>(s)][static_cast<size_t>(side)] += d * d / nr;
      }
    }
  }
  for (auto& g : R.ground_diff_rms)
    for (double& x : g) x = std::sqrt(x);
  R.reference_support = supportStats(R.reference, 0, nr);
}

/// Stage 3 of verifyTorques(): the reference DAE with the chosen hips and knees driven by the given
/// torques (times opt.torque_scale) through the paper's cubic spline; a periodic gait closes its cycle.
DaeModel givenTorqueDae(const DaeModel& ref, const GaitKinematics& kin, const ReplayTorques& torques, const VerifyOptions& opt) {
  const int n = static_cast<int>(kin.t.size());
  DaeModel rep = ref;
  std::vector<double> t_knots = kin.t;
  if (kin.period > 0) t_knots.push_back(kin.t.front() + kin.period);
  for (int s = 0; s < 2; ++s)
    for (int jj = 0; jj < 4; ++jj) {
      if (!opt.replay_torque[static_cast<size_t>(s)][static_cast<size_t>(jj)]) continue;
      DaeJoint& dj = rep.joints[static_cast<size_t>(6 * s + kReplayedJoints[jj])];
      std::vector<double> y(t_knots.size());
      for (int k = 0; k < n; ++k) y[static_cast<size_t>(k)] = opt.torque_scale * torques.tau[static_cast<size_t>(s)](k, kReplayedJoints[jj]);
      if (kin.period > 0) y.back() = y.front();
      dj.drive = Drive::Torque;
      dj.torque = CubicSpline(t_knots, std::move(y), CubicSpline::End::NotAKnot, dj.name + " torque");
    }
  return rep;
}

}  // namespace

VerifyResult verifyTorques(const System& sys, const GaitKinematics& kin, const ReplayTorques& torques, const VerifyOptions& opt) {
  checkCoordinateLayout(sys.human, sys.human_seg);
  checkCoordinateLayout(sys.exo, sys.exo_seg);
  const int n = static_cast<int>(kin.t.size());
  if (n < 4) throw InputError("verifier: the motion has " + std::to_string(n) + " samples; at least 4 are needed");
  if (torques.t.size() != kin.t.size())
    throw InputError("verifier: " + std::to_string(torques.t.size()) + " torque samples for a motion of " + std::to_string(n));
  for (int k = 0; k < n; ++k)
    if (std::abs(torques.t[static_cast<size_t>(k)] - kin.t[static_cast<size_t>(k)]) > 1e-9)
      throw InputError("verifier: the torques' time " + std::to_string(torques.t[static_cast<size_t>(k)]) + " s (sample " + std::to_string(k + 1) +
                       ") is not the motion's " + std::to_string(kin.t[static_cast<size_t>(k)]) + " s");
  VerifyResult R;
  R.given_torques = true;
  R.t = kin.t;
  // 1. the motion placed on the compliant ground
  const PlacedMotion placed = placeMotion(sys, kin, torques, opt, R);
  // 2. the DAE along it: every joint motion-driven (what the contact model needs), and 3. the replay:
  //    hips and knees torque-driven by the given torques. Both start from the placed motion's first
  //    sample (simulate() makes each start's multipliers and accelerations consistent) and the replay
  //    needs nothing else of the reference, so with opt.parallel the two run side by side
  const DaeModel ref = placedDae(sys, kin, placed.q, opt);
  const std::vector<BodyState> start = placedStart(sys, kin, placed, ref.bodies.size());
  const DaeModel replay = givenTorqueDae(ref, kin, torques, opt);
  // the replay's thread reads only what nobody writes meanwhile (not R, which this thread fills)
  auto runReplay = [&] { return simulate(replay, start, kin.t, replayOptions(opt.sim)); };
  std::future<SimResult> replay_run;
  if (opt.parallel) replay_run = std::async(std::launch::async, runReplay);
  R.reference = simulate(ref, start, kin.t, opt.sim);
  referenceTables(sys, torques, R);
  torqueDiffByPhase(kin.support, R);
  if (!R.reference.ok || static_cast<int>(R.reference.frames.size()) < n) {
    if (replay_run.valid()) replay_run.wait();  // its result is not used: the replay is compared with the reference
    markReplayNotRun(R);
    return R;
  }
  R.replay = replay_run.valid() ? replay_run.get() : runReplay();
  // 4. the replay against the reference, and what held the upper bodies
  compareReplay(sys, R);
  R.replay_support = supportStats(R.replay, 0, static_cast<int>(R.replay.frames.size()));
  R.within_guidance = R.replay.ok && R.replay_support[0].within_guidance() && R.replay_support[1].within_guidance();
  return R;
}

}  // namespace hexo
