#include <hexo/inverse_dynamics.hpp>
#include <hexo/io.hpp>
#include <hexo/bounds.hpp>

#include "halves.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace hexo {

double renVerticalShare(double u) { return std::exp(-std::pow(2 * u, 3)); }
double renAnteriorShare(double u) {
  const double k1 = std::exp(4.0 / 9.0), k2 = k1 * std::exp(-16.0 / 9.0) / 2;
  return k1 * std::exp(-std::pow(2 * (u - 1.0 / 3.0), 2)) - 2 * k2 * u;
}

const char* exoModeName(ExoMode m) {
  switch (m) {
    case ExoMode::Transparent: return "transparent";
    case ExoMode::Passive: return "passive";
    case ExoMode::Assist: return "assist";
    case ExoMode::Kinematic: break;
  }
  return "kinematic";
}

namespace {
/// The exo joints whose torque the force modes prescribe, and the rows of InverseDynamics::J_.
constexpr int kDrivenJoints[4] = {kHipR, kKneeR, kHipL, kKneeL};
int drivenRow(int idx_v) {
  for (int r = 0; r < 4; ++r)
    if (kDrivenJoints[r] == idx_v) return r;
  return -1;
}
}  // namespace

InverseDynamics::InverseDynamics(const System& sys, IdOptions opt)
    : sys_(sys), opt_(opt), wh_(sys.human), we_(sys.exo), J_(4, 2 * static_cast<Eigen::Index>(sys.straps.size())),
      F_(2 * static_cast<Eigen::Index>(sys.straps.size())), strap_point_(sys.straps.size(), Vec2<double>::Zero()) {
  checkCoordinateLayout(sys.human, sys.human_seg);
  checkCoordinateLayout(sys.exo, sys.exo_seg);
  for (int i = 0; i < 6; ++i) row_[static_cast<size_t>(i)].setZero(i < 3 ? sys.human.nv() : sys.exo.nv());
  if (!(opt_.cop_blend > 0)) throw InputError("COP blend height must be > 0");
  // a pivot height the gait did not place (resolvePivotHeights): the literature's
  if (std::isnan(opt_.pivot_height)) opt_.pivot_height = kLiteraturePivotHeight;
  if (std::isnan(opt_.pivot_height_exo)) opt_.pivot_height_exo = kLiteraturePivotHeight;
  for (double h : {opt_.pivot_height, opt_.pivot_height_exo, opt_.pivot_height_alone})
    if (std::isinf(h)) throw InputError("virtual pivot point " + fmt(h) + " m above the centre of mass; expected a finite height");
  const char* mode = exoModeName(opt_.exo_mode);
  if (opt_.exo_mode != ExoMode::Assist && (opt_.assist_hip != 0 || opt_.assist_knee != 0))
    throw InputError(std::string("assist shares given with exo mode '") + mode + "'; they act only in mode 'assist'");
  for (double a : {opt_.assist_hip, opt_.assist_knee})
    if (!(std::isfinite(a) && a >= -1 && a <= 2)) throw InputError("assist share " + fmt(a) + "; expected a finite share in [-1, 2] of the wearer's torque");
  if (!opt_.assist_torque.empty() && opt_.exo_mode != ExoMode::Assist)
    throw InputError(std::string("an assist torque profile given with exo mode '") + mode + "'; it acts only in mode 'assist'");
  if (!opt_.assist_torque.empty() && (opt_.assist_hip != 0 || opt_.assist_knee != 0))
    throw InputError("an assist torque profile and assist shares: give one");
  for (const std::array<double, 4>& row : opt_.assist_torque)
    for (double v : row)
      if (!std::isfinite(v)) throw InputError("assist torque profile: a torque " + fmt(v) + " N m; expected finite torques");
  if (opt_.exo_mode == ExoMode::Kinematic && opt_.exo_load != ExoLoad::Feet)
    throw InputError("the exo's load on the wearer acts only in the exo modes other than 'kinematic' (there the exo's feet carry it)");
  if (opt_.exo_mode == ExoMode::Passive || opt_.exo_mode == ExoMode::Assist) {
    if (!opt_.straps) throw InputError(std::string("exo mode '") + mode + "' solves the strap forces; it cannot go without the straps");
    // each strap's stretch follows from its force and stiffness; each driven joint needs a strap below it
    bool reached[4] = {false, false, false, false};
    for (const Strap& st : sys.straps) {
      if (!(st.stiffness > 0))
        throw InputError("strap '" + st.name + "': stiffness " + fmt(st.stiffness) + " N/m; exo mode '" + mode +
                         "' needs a stiffness > 0 to give the stretch of the strap force it solves");
      for (int k = st.exo_body; k >= 0; k = sys.exo.dyn(k).parent)
        if (sys.exo.dyn(k).joint == JointType::Revolute && drivenRow(sys.exo.dyn(k).idx_v) >= 0) reached[drivenRow(sys.exo.dyn(k).idx_v)] = true;
    }
    for (int r = 0; r < 4; ++r)
      if (!reached[r])
        throw InputError(std::string("exo mode '") + mode + "': no strap sits below the exo's " + kJointNames[static_cast<size_t>(kDrivenJoints[r] - kHipR)] +
                         " joint, so no strap force can set its torque");
  }
}

IdSample InverseDynamics::makeSample() const {
  IdSample s;
  s.straps.resize(sys_.straps.size());
  return s;
}

void InverseDynamics::applyStraps(IdSample& out) {
  for (size_t i = 0; i < sys_.straps.size(); ++i) {
    const Strap& s = sys_.straps[i];
    const Vec2<double> pH = pointPosition(wh_, s.human_body, s.p_H), pE = pointPosition(we_, s.exo_body, s.p_E);
    const Vec2<double> vH = pointVelocity(wh_, s.human_body, s.p_H), vE = pointVelocity(we_, s.exo_body, s.p_E);
    // rest offset turns with the human segment: r0_W = R_WH r0_H, d/dt r0_W = w_H x r0_W
    const Vec2<double> r0_W = wh_.X_W[static_cast<size_t>(s.human_body)].rotate(s.r0_H);
    const Vec2<double> dr0_W = wcross(wh_.v[static_cast<size_t>(s.human_body)][0], r0_W);
    // eqs. 16-26: Delta = p_E - p_H - r0_W;  F_E = -k Delta - c dDelta/dt
    const Vec2<double> stretch = pE - pH - r0_W;
    const Vec2<double> F_E = -s.stiffness * stretch - s.damping * (vE - vH - dr0_W);
    out.straps[i].stretch = stretch;
    out.straps[i].F_E = opt_.straps ? F_E : Vec2<double>::Zero();
    if (!opt_.straps) continue;
    const Vec2<double> mid = 0.5 * (pE + pH);  // action and reaction on one line: no net moment
    addWorldForce<double>(we_, s.exo_body, F_E, mid);
    addWorldForce<double>(wh_, s.human_body, -F_E, mid);
  }
}

void InverseDynamics::applyLoadShare() {
  // eqs. 20-22: m4L / m4R = dL / dR, m4L + m4R = m4; the extra mass rides on each exo thigh centroid
  // (eqs. 8, 12 with m'12 = m12 + m4L, m'10 = m10 + m4R). Its load on the thigh, m4X (g - a_c), is
  // taken off the wearer's upper body, so the straps are not the only load path any more.
  const Body& ub = sys_.human.body(sys_.human_seg.upper_body);
  const Vec2<double> c4 = pointPosition(wh_, sys_.human_seg.upper_body, ub.inertia.com);
  const int thighs[2] = {sys_.exo_seg.thigh_l, sys_.exo_seg.thigh_r};
  double d[2];
  Vec2<double> c[2];
  for (int k = 0; k < 2; ++k) {
    c[k] = pointPosition(we_, thighs[k], sys_.exo.body(thighs[k]).inertia.com);
    d[k] = (c[k] - c4).norm();  // eqs. 20, 21
  }
  const Vec2<double> g = sys_.exo.gravity();
  for (int k = 0; k < 2; ++k) {
    const double m = ub.inertia.mass * d[k] / (d[0] + d[1]);
    const Vec2<double> load = m * (g - pointAcceleration(we_, thighs[k], sys_.exo.body(thighs[k]).inertia.com));
    addWorldForce<double>(we_, thighs[k], load, c[k]);
    addWorldForce<double>(wh_, sys_.human_seg.upper_body, Vec2<double>(-load), c4);
  }
}

void InverseDynamics::applyTorso(const Vec3<double>& lumbar, double w_U, double a_U) {
  // The upper body U holds the torso T rigidly at the lumbar angle lambda_0 (lumped_angle); the
  // torso really turns at lambda(t) about its lumbar joint L. Its centre of mass, at angle lambda,
  //   p(lambda) = p_L + r,  r = R(theta_U + lambda) c_T,
  //   a(lambda) = a_L + alpha_T x r - omega_T^2 r,   omega_T = omega_U + lambda', alpha_T = alpha_U + lambda''.
  // The lumped model supplies the torso's share of the wrench the motion needs at lambda_0,
  // [m (a(lambda_0) - g) at p(lambda_0), I alpha_U]; the torso needs it at lambda,
  // [m (a(lambda) - g) at p(lambda), I alpha_T]. Entering minus the difference as an external
  // force on U makes the recursion the two-body upper body's: every joint moment below the lumbar
  // joint and the ground's share are the same as with the torso as a body of its own (test:
  // "the torso's own motion ... equals the torso as a body of its own").
  const Torso& T = *sys_.torso;
  const int U = sys_.human_seg.upper_body;
  const Transform2<double>& X = wh_.X_W[static_cast<size_t>(U)];
  const Vec2<double> p_L = X.apply(T.lumbar), a_L = pointAcceleration(wh_, U, T.lumbar);
  const Vec2<double> g = sys_.human.gravity();
  const double th_U = X.angle();
  // enters the torso's wrench at angle lambda with the sign given; returns r
  auto torsoPart = [&](double lambda, double lambda_d, double lambda_dd, double sign) {
    const Vec2<double> r = Transform2<double>::fromAngle(th_U + lambda).rotate(T.com);
    const double w = w_U + lambda_d, a = a_U + lambda_dd;
    const Vec2<double> acc = a_L + wcross(a, r) - w * w * r;
    addWorldForce<double>(wh_, U, Vec2<double>(-sign * T.mass * (acc - g)), Vec2<double>(p_L + r), -sign * T.I_com * a);
    return r;
  };
  const Vec2<double> r = torsoPart(lumbar[0], lumbar[1], lumbar[2], 1.0);  // what the torso needs
  const Vec2<double> r0 = torsoPart(T.lumped_angle, 0.0, 0.0, -1.0);     // what the lumped upper body already holds for it
  // the whole body's centre of mass moves with the torso: c = c_lumped + m_T (p(lambda) - p(lambda_0)) / m
  torso_com_shift_ = T.mass / sys_.human.totalMass() * (r - r0);
}

Vec2<double> InverseDynamics::humanCenterOfMass() const { return centerOfMass(sys_.human, wh_) + torso_com_shift_; }

double InverseDynamics::rollingPointX(const Model& m, const Segments& seg, const Workspace<double>& ws, int side) const {
  // the contact points blended by their heights above the ground: the point the foot rolls on
  const int foot = seg.foot(side);
  const Body& b = m.body(foot);
  double hmin = 1e300;
  for (const ContactPoint& c : b.contacts) hmin = std::min(hmin, pointPosition(ws, foot, c.p_B).y() - c.radius);
  double sw = 0, sx = 0;
  for (const ContactPoint& c : b.contacts) {
    const Vec2<double> p = pointPosition(ws, foot, c.p_B);
    const double w = std::exp(-(p.y() - c.radius - hmin) / opt_.cop_blend);
    sw += w, sx += w * p.x();
  }
  return sx / sw;
}

void InverseDynamics::distribute(const Model& m, const Segments& seg, Workspace<double>& ws, const SupportState& s,
                                 std::array<FootReaction, 2>& grf, double pivot_height, const Vec2<double>& com_shift,
                                 std::array<FootReaction, 2>* asked, bool clip_and_apply) const {
  // W: the wrench the ground must supply, [F; M about the world origin]
  const Vec2<double> F(ws.tau[kBaseX], ws.tau[kBaseY]);
  const double M_O = ws.tau[kPitch] + cross2(ws.X_W[static_cast<size_t>(seg.upper_body)].p, F);
  const double Fy_min = 1e-6 * m.totalMass() * std::abs(m.gravity().y());
  for (int side = 0; side < 2; ++side) grf[side] = FootReaction{};
  double x_roll[2] = {0, 0};
  for (int side = 0; side < 2; ++side)
    if (s.contact[side]) x_roll[side] = rollingPointX(m, seg, ws, side);
  if (s.doubleSupport()) {
    // eq. 27 in double support: F = F_trail + F_lead, trailing share by the split method
    // a double support without a known trailing foot (a standing pose): the right foot's share is
    // then the lever rule's like any other
    const int t = s.trailing == 1 ? 1 : 0, l = 1 - t;
    const double u = s.ds_fraction;
    double fv = opt_.split == SplitMethod::Linear ? 1 - u : renVerticalShare(u);
    double fa = opt_.split == SplitMethod::Linear ? 1 - u : renAnteriorShare(u);
    if (opt_.split == SplitMethod::Lever && std::abs(F.y()) > Fy_min && std::abs(x_roll[t] - x_roll[l]) > 0.02) {
      // lever rule: with each centre of pressure on its foot's rolling point, the shares that put the
      // total's centre of pressure x_c = M_O / F_y between them,  fv x_t + (1 - fv) x_l = x_c
      fv = fa = std::clamp((M_O / F.y() - x_roll[l]) / (x_roll[t] - x_roll[l]), 0.0, 1.0);
      // the trailing foot hands its load over by toe-off: its share at most 1 - smoothstep(u), so that
      // it carries nothing when it leaves the ground. The lever rule alone left it about 200 N there
      // on the default gait (the motion's centre of pressure had not yet reached the leading foot), and
      // every joint torque of that leg jumped by up to 50 N m at toe-off; what the cap moves to the
      // leading foot the centres of pressure' common shift below balances (docs/inverse_dynamics.md)
      fv = fa = std::min(fv, 1 - u * u * (3 - 2 * u));
    }
    grf[t].F = Vec2<double>(fa * F.x(), fv * F.y());
    grf[l].F = F - grf[t].F;
    // both centres of pressure sit at the same offset from their feet's rolling points, the offset
    // that balances the moment:  sum_i (x_roll_i + s) F_iy = M_O  (force-weighted least squares;
    // the forces act at y = 0, so their horizontal parts take no part in it)
    const double shift = std::abs(F.y()) > Fy_min ? (M_O - x_roll[t] * grf[t].F.y() - x_roll[l] * grf[l].F.y()) / F.y() : 0;
    for (int side : {t, l}) {
      grf[side].cop_x = x_roll[side] + shift;
      grf[side].loaded = true;
    }
    if (opt_.horizontal != HorizontalSplit::Share && std::abs(F.y()) > Fy_min) {
      // each foot's force along the line from its centre of pressure to the point P = c + (0, h),
      // h above the centre of mass c (h = 0: toward c itself; h > 0: a virtual pivot point),
      //   F_ix = F_iy (c_x - x_i) / (c_y + h),
      // so that the leading foot brakes while the trailing one pushes; what the body's motion needs
      // beyond their sum goes to the feet by their vertical shares
      const double h = opt_.horizontal == HorizontalSplit::TowardPivot ? pivot_height : 0.0;
      const Vec2<double> c = centerOfMass(m, ws) + com_shift;
      double fx[2] = {0, 0};
      if (c.y() + h > 0)  // above the ground: a body can only lean on it from above
        for (int side : {t, l}) fx[side] = grf[side].F.y() * (c.x() - grf[side].cop_x) / (c.y() + h);
      const double rest = F.x() - fx[t] - fx[l];
      for (int side : {t, l}) grf[side].F.x() = fx[side] + rest * grf[side].F.y() / F.y();
    }
    if (std::abs(F.y()) <= Fy_min) grf[l].free_moment = M_O - x_roll[t] * grf[t].F.y() - x_roll[l] * grf[l].F.y();
  } else if (s.contact[0] || s.contact[1]) {
    const int st = s.contact[0] ? 0 : 1;
    grf[st].F = F;
    grf[st].loaded = true;
    // single support: the COP is where the moment balances, x F_y = M_O
    if (std::abs(F.y()) > Fy_min) {
      grf[st].cop_x = M_O / F.y();
    } else {
      grf[st].cop_x = x_roll[st];
      grf[st].free_moment = M_O - x_roll[st] * F.y();
    }
  }  // no foot on the ground (a flight, by the events): no reaction, the whole load is the base residual
  if (asked) *asked = grf;
  if (!clip_and_apply) return;  // the caller clips (feasibleBound) and applies them
  if (opt_.feasible_grf)
    for (int side = 0; side < 2; ++side)
      if (grf[side].loaded) feasible(m, seg, ws, side, grf[side]);
  applyReactions(m, seg, ws, grf);
}

void InverseDynamics::applyReactions(const Model& m, const Segments& seg, Workspace<double>& ws, const std::array<FootReaction, 2>& grf) const {
  for (int side = 0; side < 2; ++side)
    if (grf[side].loaded)
      addWorldForceAfterPass<double>(m, ws, seg.foot(side), grf[side].F, Vec2<double>(grf[side].cop_x, 0.0), grf[side].free_moment);
}

namespace {
/// The x range of a foot's contact points in the world (its sole, heel to toe), at the poses in ws.
std::pair<double, double> soleRange(const Model& m, const Segments& seg, const Workspace<double>& ws, int side) {
  const int foot = seg.foot(side);
  double lo = 1e300, hi = -1e300;
  for (const ContactPoint& c : m.body(foot).contacts) {
    const double x = pointPosition(ws, foot, c.p_B).x();
    lo = std::min(lo, x), hi = std::max(hi, x);
  }
  return {lo, hi};
}
}  // namespace

void InverseDynamics::feasible(const Model& m, const Segments& seg, const Workspace<double>& ws, int side, FootReaction& f) const {
  // what a foot on the ground can give: a push (F_y >= 0), friction within the cone |F_x| <= mu F_y,
  // and a centre of pressure between its outermost contact points; the rest is the base's residual
  if (f.F.y() < 0) f.F.setZero(), f.friction_clipped = true;
  if (std::abs(f.F.x()) > opt_.mu * f.F.y()) f.F.x() = std::copysign(opt_.mu * f.F.y(), f.F.x()), f.friction_clipped = true;
  const auto [lo, hi] = soleRange(m, seg, ws, side);
  const double x = std::clamp(f.cop_x, lo, hi);
  // counted when it matters: the centre of pressure moved by over 1 mm, or a free moment over 0.1 N m dropped
  if (std::abs(x - f.cop_x) > 1e-3 || std::abs(f.free_moment) > 0.1) f.cop_clipped = true;
  f.cop_x = x;
  f.free_moment = 0;  // a planar foot has no free moment about z: it is a shift of its centre of pressure
}

void InverseDynamics::feasibleBound(int side, const FootReaction& h, FootReaction& e) const {
  // The exo's foot e bound to the wearer's h on the same side, whose reaction is final (clipped, or
  // measured): the ground sees one foot. The pair's force in the friction cone and its centre of
  // pressure on the two soles,
  //   |F_x,h + F_x,e| <= mu (F_y,h + F_y,e),   x_lo (F_y,h + F_y,e) <= M_h + M_e <= x_hi (F_y,h + F_y,e),
  // with M = x_cop F_y + free moment (about the world origin; the forces act at y = 0) and [x_lo, x_hi]
  // the two soles' contact points together; the exo's foot keeps at least what its own sole could
  // give (its own cone, its own sole), so nothing is clipped that the exo's own clip would have left.
  // What e then gets beyond its own sole's reach comes through the binding from the wearer's foot,
  // and the ground gives the wearer's foot that much more: what acts on the wearer's foot from below
  // (ground and binding together, h) is unchanged, and so are its torques. A push only: an exo foot
  // that would need pulling is clipped as on its own.
  if (e.F.y() < 0) e.F.setZero(), e.friction_clipped = true;
  const double fy_e = e.F.y(), fy_h = std::max(h.F.y(), 0.0), s = fy_h + fy_e;
  const double own = opt_.mu * fy_e;
  const double fx_lo = std::min(-own, -opt_.mu * s - h.F.x()), fx_hi = std::max(own, opt_.mu * s - h.F.x());
  if (e.F.x() < fx_lo || e.F.x() > fx_hi) e.F.x() = std::clamp(e.F.x(), fx_lo, fx_hi), e.friction_clipped = true;
  const auto [lo_e, hi_e] = soleRange(sys_.exo, sys_.exo_seg, we_, side);
  const double Fy_min = 1e-6 * sys_.exo.totalMass() * std::abs(sys_.exo.gravity().y());
  if (fy_e <= Fy_min) {  // unloaded vertically: its own sole's clip (the free moment dropped)
    feasible(sys_.exo, sys_.exo_seg, we_, side, e);
    return;
  }
  const auto [lo_h, hi_h] = soleRange(sys_.human, sys_.human_seg, wh_, side);
  const double lo = std::min(lo_e, lo_h), hi = std::max(hi_e, hi_h);
  const double M_h = h.cop_x * fy_h + h.free_moment, M_e = e.cop_x * fy_e + e.free_moment;
  const double m_lo = std::min(lo_e * fy_e, lo * s - M_h), m_hi = std::max(hi_e * fy_e, hi * s - M_h);
  if (M_e >= m_lo && M_e <= m_hi && e.free_moment == 0) return;  // within what the pair can give: as asked
  // the moment as a shift of the centre of pressure (a planar foot has no free moment), on what the pair can give;
  // counted as feasible() counts: the centre of pressure moved by over 1 mm
  const double x = std::clamp(M_e, m_lo, m_hi) / fy_e;
  if (std::abs(x - M_e / fy_e) > 1e-3) e.cop_clipped = true;
  e.cop_x = x;
  e.free_moment = 0;
}

void InverseDynamics::wearerAlone(const SupportState& support, const Vec3<double>* lumbar, const Vec3<double>& pitch_h,
                                  const std::array<FootReaction, 2>* measured_h, IdSample& out) {
  // the wearer in the same motion without the exo: no strap, no belt, no load share
  clearExternalForces(wh_);
  torso_com_shift_.setZero();
  if (lumbar && sys_.torso && opt_.torso_motion) applyTorso(*lumbar, pitch_h[1], pitch_h[2]);
  backwardPass(sys_.human, wh_);
  std::array<FootReaction, 2>& grf = grf_alone_;
  grf = {};
  if (measured_h) {
    grf = *measured_h;
    applyReactions(sys_.human, sys_.human_seg, wh_, grf);
  } else {
    distribute(sys_.human, sys_.human_seg, wh_, support, grf, std::isnan(opt_.pivot_height_alone) ? opt_.pivot_height : opt_.pivot_height_alone,
               torso_com_shift_);
  }
  for (int j = 0; j < 6; ++j) out.tau_h_alone[static_cast<size_t>(j)] = wh_.tau[kHipR + j];
}

void InverseDynamics::solveStraps(IdSample& out) {
  // ExoMode Passive / Assist, after the exo's passes with its own ground reactions (we_.tau = tau_0).
  // A strap force F_i on exo body b at the point p_i changes the torque of every joint j between b and
  // the root by  d tau_j = -s_j (p_i - o_j) x F_i  (o_j the joint's axis, s_j its sign; rnea.hpp (3)-(4)),
  // so the driven joints' torques are  tau = tau_0 + J F,  J (4 x 2n). The mode asks tau = tau*:
  //   passive  tau*_j = 0;   assist  tau*_j = share_j tau_h,alone,j  (the wearer's torque without the exo).
  // Four equations for 2n unknowns: the least total strap force that meets them (minimum norm),
  //   F = J^T (J J^T)^-1 (tau* - tau_0).
  // The belt then balances the exo's base (applyBelt).
  const size_t n = sys_.straps.size();
  J_.setZero();
  for (size_t i = 0; i < n; ++i) {
    const Strap& st = sys_.straps[i];
    const Vec2<double> p = 0.5 * (pointPosition(we_, st.exo_body, st.p_E) + pointPosition(wh_, st.human_body, st.p_H));
    strap_point_[i] = p;
    for (int k = st.exo_body; k >= 0; k = sys_.exo.dyn(k).parent) {
      const BodyDynamics& b = sys_.exo.dyn(k);
      const int r = b.joint == JointType::Revolute ? drivenRow(b.idx_v) : -1;
      if (r < 0) continue;
      const Vec2<double> arm = p - we_.X_W[static_cast<size_t>(k)].p;  // -s (arm x F) = -s (arm_x F_y - arm_y F_x)
      J_(r, static_cast<Eigen::Index>(2 * i)) = b.axis * arm.y();
      J_(r, static_cast<Eigen::Index>(2 * i + 1)) = -b.axis * arm.x();
    }
  }
  Eigen::Vector4d e;
  for (int r = 0; r < 4; ++r) {
    const size_t j = static_cast<size_t>(kDrivenJoints[r] - kHipR);
    const double share = j % 3 == 0 ? opt_.assist_hip : opt_.assist_knee;
    // assist: the share of the wearer's torque without the exo, or the profile's torque at this sample
    const double target = opt_.exo_mode != ExoMode::Assist ? 0.0
                          : opt_.assist_torque.empty() ? share * out.tau_h_alone[j]
                                                       : opt_.assist_torque[static_cast<size_t>(sample_)][static_cast<size_t>(r)];
    e[r] = target - we_.tau[kDrivenJoints[r]];
  }
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();  // J J^T, written out: a product of dynamic-size matrices may allocate
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      for (Eigen::Index m = 0; m < J_.cols(); ++m) A(r, c) += J_(r, m) * J_(c, m);
  const Eigen::Vector4d lambda = A.ldlt().solve(e);
  for (Eigen::Index m = 0; m < J_.cols(); ++m) F_[m] = J_.col(m).dot(lambda);
  const Vec3<double> base0 = we_.tau.head<3>();
  for (size_t i = 0; i < n; ++i) {
    const Strap& st = sys_.straps[i];
    const Vec2<double> F(F_[static_cast<Eigen::Index>(2 * i)], F_[static_cast<Eigen::Index>(2 * i + 1)]);
    out.straps[i].F_E = F;
    out.straps[i].stretch = -F / st.stiffness;  // quasi-static: F_E = -k Delta (the damper's share left out)
    addWorldForceAfterPass<double>(sys_.exo, we_, st.exo_body, F, strap_point_[i]);
    addWorldForce<double>(wh_, st.human_body, Vec2<double>(-F), strap_point_[i]);
  }
  applyBelt(out, opt_.exo_load == ExoLoad::Feet ? base0 : Vec3<double>::Zero());
}

void InverseDynamics::applyBelt(IdSample& out, const Vec3<double>& base_before) {
  // The belt B (the exo's hip frame on the wearer's pelvis), on the exo's base origin o; the wearer gets -B.
  // we_.tau.head<3>() is what the world would have to apply to the exo's base, so
  //   ExoLoad::Feet:    B = tau_base - tau_base before the straps: the straps' net wrench taken back, and the exo's
  //                     feet carry exactly its own load (what they carry in Transparent);
  //   ExoLoad::Wearer:  B = tau_base: the belt carries all the exo's feet do not, which is all of it.
  out.belt = we_.tau.head<3>() - base_before;
  const int ub = sys_.exo_seg.upper_body;
  const Vec2<double> o = we_.X_W[static_cast<size_t>(ub)].p;
  addWorldForceAfterPass<double>(sys_.exo, we_, ub, Vec2<double>(out.belt[0], out.belt[1]), o, out.belt[2]);
  addWorldForce<double>(wh_, sys_.human_seg.upper_body, Vec2<double>(-out.belt[0], -out.belt[1]), o, -out.belt[2]);
}

void InverseDynamics::compute(const Eigen::Ref<const VecX<double>>& q_h, const Eigen::Ref<const VecX<double>>& qd_h,
                              const Eigen::Ref<const VecX<double>>& qdd_h, const Eigen::Ref<const VecX<double>>& q_e,
                              const Eigen::Ref<const VecX<double>>& qd_e, const Eigen::Ref<const VecX<double>>& qdd_e,
                              const SupportState& support, IdSample& out, const std::array<FootReaction, 2>* measured_h,
                              const Vec3<double>* lumbar) {
  if (!opt_.assist_torque.empty()) throw std::logic_error("InverseDynamics: an assist torque profile is per gait sample: call compute(kin, k)");
  computeAt(q_h, qd_h, qdd_h, q_e, qd_e, qdd_e, support, out, measured_h, lumbar, -1);
}

void InverseDynamics::computeAt(const Eigen::Ref<const VecX<double>>& q_h, const Eigen::Ref<const VecX<double>>& qd_h,
                                const Eigen::Ref<const VecX<double>>& qdd_h, const Eigen::Ref<const VecX<double>>& q_e,
                                const Eigen::Ref<const VecX<double>>& qd_e, const Eigen::Ref<const VecX<double>>& qdd_e,
                                const SupportState& support, IdSample& out, const std::array<FootReaction, 2>* measured_h,
                                const Vec3<double>* lumbar, long sample) {
  sample_ = sample;
  forwardKinematics<double>(sys_.human, wh_, q_h, qd_h, qdd_h);
  forwardKinematics<double>(sys_.exo, we_, q_e, qd_e, qdd_e);
  const ExoMode mode = opt_.exo_mode;
  const Vec3<double> pitch_h(q_h[kPitch], qd_h[kPitch], qdd_h[kPitch]);
  // the exo's feet bound to the wearer's shoes (exoFeetBound): in the modes that solve the strap forces
  // from the exo's reactions, those are bound to the wearer's reactions without the exo, which are its
  // reactions with it too (the straps' and the belt's net wrench on the wearer is zero there, ExoLoad::Feet)
  const bool bound = exoFeetBound(opt_), solved = mode == ExoMode::Passive || mode == ExoMode::Assist;
  if (opt_.wearer_alone || mode == ExoMode::Assist || (bound && solved)) wearerAlone(support, lumbar, pitch_h, measured_h, out);
  else out.tau_h_alone.fill(0.0);
  clearExternalForces(wh_);
  clearExternalForces(we_);
  out.belt.setZero();
  if (mode == ExoMode::Kinematic) {
    applyStraps(out);
  } else {
    for (StrapReaction& sr : out.straps) sr = StrapReaction{};  // Transparent: nothing; Passive/Assist: solved below
  }
  if (opt_.load_share == LoadShare::Paper) applyLoadShare();
  torso_com_shift_.setZero();
  if (lumbar && sys_.torso && opt_.torso_motion) applyTorso(*lumbar, qd_h[kPitch], qdd_h[kPitch]);
  // the exo first: in Passive/Assist its torques with its own ground reactions set the strap forces,
  // which then load the wearer (solveStraps)
  backwardPass(sys_.exo, we_);
  out.base_load_e = we_.tau.head<3>();
  // the exo's feet bound to the wearer's shoes: their reactions clipped against the wearer's on the same
  // side (feasibleBound) and applied once those are known
  auto bindExoFeet = [&](const std::array<FootReaction, 2>& h) {
    for (int side = 0; side < 2; ++side) {
      FootReaction& e = out.grf_e[static_cast<size_t>(side)];
      if (!e.loaded) continue;
      if (h[static_cast<size_t>(side)].loaded) feasibleBound(side, h[static_cast<size_t>(side)], e);
      else feasible(sys_.exo, sys_.exo_seg, we_, side, e);
    }
    applyReactions(sys_.exo, sys_.exo_seg, we_, out.grf_e);
  };
  if (mode != ExoMode::Kinematic && opt_.exo_load == ExoLoad::Wearer) {
    for (FootReaction& f : out.grf_e) f = FootReaction{};  // its feet carry nothing
    asked_[1] = out.grf_e;
  } else {
    distribute(sys_.exo, sys_.exo_seg, we_, support, out.grf_e, opt_.pivot_height_exo, Vec2<double>::Zero(), &asked_[1], !bound);
  }
  if (bound && solved) bindExoFeet(grf_alone_);  // the measured reactions, when there are some (wearerAlone)
  if (solved) solveStraps(out);
  else if (mode == ExoMode::Transparent && opt_.exo_load == ExoLoad::Wearer) applyBelt(out, Vec3<double>::Zero());
  // the wearer: what the ground must carry, then its reactions
  backwardPass(sys_.human, wh_);
  out.base_load_h = wh_.tau.head<3>();
  if (measured_h) {
    out.grf_h = *measured_h;
    asked_[0] = {};
    applyReactions(sys_.human, sys_.human_seg, wh_, out.grf_h);
  } else {
    distribute(sys_.human, sys_.human_seg, wh_, support, out.grf_h, opt_.pivot_height, torso_com_shift_, &asked_[0]);
  }
  if (bound && !solved) bindExoFeet(out.grf_h);
  // the ground reactions entered the torques above, each by a walk from its foot to the root
  // (addWorldForceAfterPass: the recursion is linear in the external forces)
  for (int j = 0; j < 6; ++j) {
    out.tau_h[static_cast<size_t>(j)] = wh_.tau[kHipR + j];
    out.tau_e[static_cast<size_t>(j)] = we_.tau[kHipR + j];
  }
  out.residual_h = wh_.tau.head<3>();
  out.residual_e = we_.tau.head<3>();
}

void InverseDynamics::compute(const GaitKinematics& kin, size_t k, IdSample& out, const std::array<FootReaction, 2>* measured_h) {
  const bool has_lumbar = kin.hasLumbar();
  Vec3<double> lumbar;
  kin.sample(k, row_, lumbar);  // the tables' rows, or evaluated (not stored); sizes fixed at construction: no allocation
  if (!opt_.assist_torque.empty() && opt_.assist_torque.size() != kin.t.size())
    throw std::logic_error("InverseDynamics: the assist torque profile has " + std::to_string(opt_.assist_torque.size()) +
                           " samples, the kinematics " + std::to_string(kin.t.size()));
  computeAt(row_[0], row_[1], row_[2], row_[3], row_[4], row_[5], kin.support[k], out, measured_h, has_lumbar ? &lumbar : nullptr,
            static_cast<long>(k));
}

namespace {
/// The least squares of virtualPivotHeights, summed over single-support samples. In single support
/// the stance foot's reaction F at its centre of pressure (x_p, 0) is the whole ground wrench. Its
/// line passes through P = c + (0, h) when
///   (c_x - x_p) F_y - (c_y + h) F_x = 0,  i.e.  h F_x = (c_x - x_p) F_y - c_y F_x =: r;
/// least squares over the single-support samples: h = sum F_x r / sum F_x^2.
struct PivotSums {
  double num[2] = {0, 0}, den[2] = {0, 0};
  int used[2] = {0, 0};  // samples whose force leans by more than 1 % (0.6 degrees): they say where the line goes

  /// A single-support sample just computed by `id`: the line the motion's own reaction takes, before
  /// the feasibility clip (InverseDynamics::askedReactions).
  void add(const System& sys, const InverseDynamics& id, const SupportState& st) {
    const int foot = st.contact[0] ? 0 : 1;
    for (int who = 0; who < 2; ++who) {
      const FootReaction& f = id.askedReactions(who)[static_cast<size_t>(foot)];
      if (!f.loaded || f.F.y() <= 0) continue;
      const Vec2<double> c = who == 0 ? id.humanCenterOfMass() : centerOfMass(sys.exo, id.exoWorkspace());
      const double r = (c.x() - f.cop_x) * f.F.y() - c.y() * f.F.x();
      num[who] += f.F.x() * r;
      den[who] += f.F.x() * f.F.x();
      used[who] += std::abs(f.F.x()) > 0.01 * f.F.y();
    }
  }
  /// Another sample's sums (one sample's: add() on empty sums), summed on in sample order so that
  /// the heights come to the same bits however the samples were shared between threads.
  void add(const PivotSums& one) {
    for (int who = 0; who < 2; ++who) num[who] += one.num[who], den[who] += one.den[who], used[who] += one.used[who];
  }

  std::array<double, 2> heights(const IdOptions& opt) const {
    constexpr int kMinSamples = 10;
    double n[2] = {num[0], num[1]}, d[2] = {den[0], den[1]};
    // with the exo on the wearer (ExoLoad::Wearer) the exo's feet carry nothing: it has no pivot point, 0 is returned for it
    const bool exo_unloaded = opt.exo_mode != ExoMode::Kinematic && opt.exo_load == ExoLoad::Wearer;
    if (exo_unloaded) n[1] = 0, d[1] = 1;
    for (int who = 0; who < (exo_unloaded ? 1 : 2); ++who)
      if (used[who] < kMinSamples)
        throw InputError(std::string("virtual pivot point: the gait has ") + std::to_string(used[who]) + " single-support samples where the " +
                         (who == 0 ? "wearer's" : "exo's") + " ground force leans by more than 1 %; at least " + std::to_string(kMinSamples) +
                         " are needed to place it (give its height instead)");
    return {n[0] / d[0], n[1] / d[1]};
  }
};

/// `opt` with its NaN pivot heights from `estimate()`, or, where that throws InputError (too little
/// single support), the literature's height and a warning.
template <class Estimate>
IdOptions withPivotHeights(IdOptions opt, Estimate&& estimate, std::vector<std::string>* warnings, bool* estimated = nullptr) {
  if (estimated) *estimated = false;
  try {
    const std::array<double, 2> h = estimate();
    if (std::isnan(opt.pivot_height)) opt.pivot_height = h[0];
    if (std::isnan(opt.pivot_height_exo)) opt.pivot_height_exo = h[1];
    if (estimated) *estimated = true;
  } catch (const InputError& e) {
    if (std::isnan(opt.pivot_height)) opt.pivot_height = kLiteraturePivotHeight;
    if (std::isnan(opt.pivot_height_exo)) opt.pivot_height_exo = kLiteraturePivotHeight;
    if (warnings)
      warnings->push_back(std::string("the virtual pivot point cannot be estimated from this gait (") + e.what() + "); double support's forces aim " +
                          fmt(kLiteraturePivotHeight) + " m above the centre of mass (Maus et al. 2010)");
  }
  return opt;
}

/// The wearer's gait without the exo's load on it: the straps and the belt carry nothing.
IdOptions wearerAlone(IdOptions opt) {
  opt.exo_mode = ExoMode::Transparent, opt.exo_load = ExoLoad::Feet, opt.assist_hip = opt.assist_knee = 0;
  opt.assist_torque.clear();
  return opt;
}

/// `opt` (its wearer's height estimated from a gait whose straps carry load) with the wearer's pivot point
/// at the one of its own gait when the estimate is no walk's and that one is (resolvePivotHeights).
IdOptions withWalkingPivot(const System& sys, const GaitKinematics& kin, IdOptions opt, std::vector<std::string>* warnings) {
  const double h = opt.pivot_height;
  if ((h >= kMinWalkingPivotHeight && h <= kMaxWalkingPivotHeight) || opt.exo_mode == ExoMode::Transparent || !opt.straps) return opt;
  double own = std::numeric_limits<double>::quiet_NaN();
  try {
    own = virtualPivotHeights(sys, kin, wearerAlone(opt))[0];
  } catch (const InputError&) {
    return opt;  // too few leaning samples without the straps' load: the estimate stays, and hexo id warns of it
  }
  if (!(own >= kMinWalkingPivotHeight && own <= kMaxWalkingPivotHeight)) return opt;
  opt.pivot_height = own;
  opt.pivot_height_with_straps = h;
  if (warnings) {
    auto cm = [](double x) { return fmt(std::round(x * 1000) / 1000); };
    warnings->push_back("the wearer's virtual pivot point, estimated from single support with the straps' forces, is " + cm(std::abs(h)) +
                        " m " + (h < 0 ? "below" : "above") + " its centre of mass, which no walk's is (" + fmt(kMinWalkingPivotHeight) + " to " +
                        fmt(kMaxWalkingPivotHeight) + " m above): the straps pull hard against the wearer's weight. Double support's "
                        "forces aim at the pivot point of the wearer's own gait instead, " + cm(own) + " m above");
  }
  return opt;
}

bool pivotToEstimate(const IdOptions& opt) {
  return opt.horizontal == HorizontalSplit::TowardPivot && (std::isnan(opt.pivot_height) || std::isnan(opt.pivot_height_exo));
}

}  // namespace

IdResult inverseDynamics(const System& sys, const GaitKinematics& kin, const IdOptions& opt, const MeasuredReactions* measured) {
  if (measured) require_size(static_cast<long>(measured->size()), static_cast<long>(kin.t.size()), "measured ground reactions");
  IdResult r;
  r.t = kin.t;
  const int n = static_cast<int>(kin.t.size());
  // One pass where it can be: single support does not depend on the pivot heights (they aim double
  // support's forces), so its samples are computed first, with the clip, and the pivot point is
  // placed from the reactions they asked before it (what virtualPivotHeights' own pass gives: the
  // same numbers), then double support with the heights. Not with measured reactions (the pivot
  // point is the split's, the measured ones replace it), nor where the wearer alone needs a pivot
  // point of its own or the exo's clipped reactions set the strap forces (Passive, Assist): there
  // resolvePivotHeights' own passes come first.
  const bool one_pass = !measured && pivotToEstimate(opt) && !opt.wearer_alone &&
                        (opt.exo_mode == ExoMode::Kinematic || opt.exo_mode == ExoMode::Transparent);
  // each sample on its own (an InverseDynamics a thread), the samples' halves on IdOptions::threads:
  // the samples k that take(k) asks for, each followed by then(id, k)
  auto samples = [&](const IdOptions& o, auto&& take, auto&& then) {
    detail::overHalves(n, opt.threads, [&](int, int first, int last) {
      InverseDynamics id(sys, o);
      for (int k = first; k < last; ++k) {
        if (!take(k)) continue;
        id.compute(kin, static_cast<size_t>(k), r.samples[static_cast<size_t>(k)], measured ? &(*measured)[static_cast<size_t>(k)] : nullptr);
        then(id, k);
      }
    });
  };
  auto nothing = [](const InverseDynamics&, int) {};
  auto single = [&](int k) { return !kin.support[static_cast<size_t>(k)].doubleSupport(); };
  r.samples.assign(static_cast<size_t>(n), InverseDynamics(sys, opt).makeSample());
  if (!one_pass) {
    // the pivot heights, also with measured reactions: those replace the wearer's split, not the exo's
    r.options = resolvePivotHeights(sys, kin, opt, &r.warnings);
    samples(r.options, [](int) { return true; }, nothing);
  } else {
    // single support, each sample's sums kept and summed in sample order afterwards (the same bits
    // as virtualPivotHeights' one loop); the NaN heights an InverseDynamics takes the literature's
    // for are not used in single support
    std::vector<PivotSums> each(static_cast<size_t>(n));
    samples(opt, single, [&](const InverseDynamics& id, int k) { each[static_cast<size_t>(k)].add(sys, id, kin.support[static_cast<size_t>(k)]); });
    PivotSums sums;
    for (int k = 0; k < n; ++k)
      if (single(k)) sums.add(each[static_cast<size_t>(k)]);
    bool placed = false;
    r.options = withPivotHeights(opt, [&] { return sums.heights(opt); }, &r.warnings, &placed);
    if (placed && std::isnan(opt.pivot_height)) r.options = withWalkingPivot(sys, kin, r.options, &r.warnings);
    samples(r.options, [&](int k) { return !single(k); }, nothing);
  }
  for (const IdSample& s : r.samples)
    for (const Vec3<double>* res : {&s.residual_h, &s.residual_e}) {
      r.max_residual_force = std::max(r.max_residual_force, res->head<2>().norm());
      r.max_residual_moment = std::max(r.max_residual_moment, std::abs((*res)[2]));
    }
  return r;
}

std::array<double, 2> virtualPivotHeights(const System& sys, const GaitKinematics& kin, const IdOptions& opt) {
  // the line the motion's own reaction takes: before the feasibility clip, also of the exo's feet
  // (whose clipped reactions set the strap forces in Passive and Assist)
  IdOptions unclipped = opt;
  unclipped.feasible_grf = false;
  InverseDynamics id(sys, unclipped);
  IdSample s = id.makeSample();
  const int n = static_cast<int>(kin.t.size());
  PivotSums sums;
  for (int k = 0; k < n; ++k) {
    const SupportState& st = kin.support[static_cast<size_t>(k)];
    if (st.doubleSupport()) continue;
    id.compute(kin, static_cast<size_t>(k), s);
    sums.add(sys, id, st);
  }
  return sums.heights(opt);
}

IdOptions resolvePivotHeights(const System& sys, const GaitKinematics& kin, IdOptions opt, std::vector<std::string>* warnings) {
  if (!pivotToEstimate(opt)) return opt;
  const bool estimated = std::isnan(opt.pivot_height);
  bool placed = false;
  const IdOptions given = opt;
  opt = withPivotHeights(opt, [&] { return virtualPivotHeights(sys, kin, given); }, warnings, &placed);
  if (!placed) return opt;
  if (estimated) opt = withWalkingPivot(sys, kin, opt, warnings);
  // the wearer without the exo (IdSample::tau_h_alone) aims at its own pivot point: the one of the same gait with
  // straps and belt that carry nothing
  if (estimated && std::isnan(opt.pivot_height_alone) && (opt.wearer_alone || opt.exo_mode == ExoMode::Assist)) {
    try {
      opt.pivot_height_alone = virtualPivotHeights(sys, kin, wearerAlone(opt))[0];
    } catch (const InputError&) {
      // too few leaning samples without the straps' load: the wearer alone aims where the coupled run does
    }
  }
  return opt;
}

MeasuredReactions readGrfMot(const std::string& path, const std::vector<double>& t, double unloaded_below) {
  return grfFromStorage(readStorage(path), t, unloaded_below);
}

MeasuredReactions grfFromStorage(const StorageTable& g, const std::vector<double>& t, double unloaded_below) {
  const std::string& path = g.source;
  const char* names[5] = {"ground_force_vx", "ground_force_vy", "ground_force_px", "ground_force_py", "ground_torque_z"};
  int col[2][5];
  for (int side = 0; side < 2; ++side)
    for (int i = 0; i < 5; ++i) {
      const std::string n = (side ? "1_" : "") + std::string(names[i]);
      col[side][i] = g.column(n);
      if (col[side][i] < 0) throw InputError(path + ": missing column '" + n + "'");
    }
  const int ct = g.column("time");
  if (ct < 0) throw InputError(path + ": missing column 'time'");
  const size_t m = g.rows.size();
  if (m < 2) throw InputError(path + ": fewer than 2 rows");
  bounds::checkForcePlateTable(g, ct, col);
  auto time = [&](size_t r) { return g.rows[r][static_cast<size_t>(ct)]; };
  MeasuredReactions out(t.size());
  size_t r = 0;
  for (size_t k = 0; k < t.size(); ++k) {
    if (t[k] < time(0) - 1e-9 || t[k] > time(m - 1) + 1e-9)
      throw InputError(path + ": covers " + fmtTime(time(0)) + " to " + fmtTime(time(m - 1)) + " s, but the motion needs " + fmtTime(t[k]) + " s");
    while (r + 2 < m && time(r + 1) <= t[k]) ++r;
    const double span = time(r + 1) - time(r);
    const double u = span > 0 ? std::clamp((t[k] - time(r)) / span, 0.0, 1.0) : 0.0;
    for (int side = 0; side < 2; ++side) {
      double v[5];
      for (int i = 0; i < 5; ++i)
        v[i] = (1 - u) * g.rows[r][static_cast<size_t>(col[side][i])] + u * g.rows[r + 1][static_cast<size_t>(col[side][i])];
      FootReaction& f = out[k][static_cast<size_t>(side)];
      f.loaded = v[1] >= unloaded_below;
      if (!f.loaded) continue;
      f.F = {v[0], v[1]};
      // the force acts at (px, py); hexo's reactions sit on the ground line y = 0: move it along the
      // force's line of action, which leaves its moment unchanged
      f.cop_x = v[2] - v[3] * v[0] / v[1];
      f.free_moment = v[4];
    }
  }
  return out;
}

CopOffSole measureCopOffSole(const System& sys, const GaitKinematics& kin, const MeasuredReactions& grf) {
  if (grf.size() != kin.t.size())
    throw InputError("measured reactions: " + std::to_string(grf.size()) + " samples for a motion of " + std::to_string(kin.t.size()));
  CopOffSole worst;
  // a plate's centre of pressure is its moment over its vertical force, as uncertain as that force is
  // small: checked where the foot carries a tenth of the body's weight or more
  const double min_load = kCopCheckMinLoad * sys.human.totalMass() * sys.human.gravity().norm();
  Workspace<double> ws(sys.human);
  std::array<VecX<double>, 6> rows;
  for (int j = 0; j < 6; ++j) rows[static_cast<size_t>(j)] = VecX<double>::Zero(j < 3 ? sys.human.nq() : sys.exo.nq());
  Vec3<double> lumbar;
  for (size_t k = 0; k < kin.t.size(); ++k) {
    if (!grf[k][0].loaded && !grf[k][1].loaded) continue;
    kin.sample(k, rows, lumbar);
    bodyPoses<double>(sys.human, ws, rows[0]);
    for (int side = 0; side < 2; ++side) {
      const FootReaction& f = grf[k][static_cast<size_t>(side)];
      if (!f.loaded || f.F.y() < min_load) continue;
      const auto [lo, hi] = soleRange(sys.human, sys.human_seg, ws, side);
      const double d = std::max({0.0, lo - f.cop_x, f.cop_x - hi});
      if (d > worst.distance) worst = {d, k, side, f.cop_x, lo, hi};
    }
  }
  return worst;
}

void checkMeasuredCop(const System& sys, const GaitKinematics& kin, const MeasuredReactions& grf, const std::string& source) {
  const CopOffSole c = measureCopOffSole(sys, kin, grf);
  if (!(c.distance > kMaxCopOffSole)) return;
  auto mm = [](double x) { return fmt(std::round(x * 1e3) / 1e3); };
  throw InputError(source + ": column '" + std::string(c.side ? "1_" : "") + "ground_force_px', t = " + fmtTime(kin.t[c.sample]) +
                   " s: the " + (c.side ? "left" : "right") + " foot's centre of pressure is at x = " + mm(c.cop_x) +
                   " m (on the ground line), " + mm(c.distance) + " m off that foot's sole (heel to toe x = " + mm(c.sole_lo) + " .. " +
                   mm(c.sole_hi) + " m along the motion); expected under the loaded foot, within " + fmt(kMaxCopOffSole) +
                   " m of its sole. Are the plates' feet swapped (the right foot's columns have no prefix, the left's '1_'), the "
                   "positions in mm, the plates and the motion in different frames, or the model's joints not the recording's (an "
                   "axis turned the other way)?");
}

std::vector<std::array<bool, 2>> contactsFromReactions(const MeasuredReactions& r, double threshold) {
  std::vector<std::array<bool, 2>> c(r.size());
  for (size_t k = 0; k < r.size(); ++k)
    for (int side = 0; side < 2; ++side) c[k][static_cast<size_t>(side)] = r[k][static_cast<size_t>(side)].loaded && r[k][static_cast<size_t>(side)].F.y() > threshold;
  return c;
}

}  // namespace hexo
