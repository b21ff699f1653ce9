// Between the recursion's coordinates and the DAE's absolute body states (src/verify.cpp,
// src/replay.cpp): one model's 7 bodies are the DAE's bodies [7 s, 7 s + 7).
#pragma once

#include <hexo/dae.hpp>
#include <hexo/rnea.hpp>
#include <hexo/system.hpp>
#include <hexo/verify.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace hexo::detail {

inline constexpr int kBodiesPerModel = 7;

inline const Model& model(const System& sys, int s) { return s == 0 ? sys.human : sys.exo; }

/// The DAE's body states of one model at coordinates (q, qd, qdd).
inline void toBodyStates(const Model& m, Workspace<double>& ws, const VecX<double>& q, const VecX<double>& qd,
                  const VecX<double>& qdd, BodyState* out) {
  forwardKinematics<double>(m, ws, q, qd, qdd);
  for (int i = 0; i < m.nb(); ++i) {
    const Vec2<double>& com = m.body(i).inertia.com;
    BodyState& b = out[i];
    b.c = pointPosition(ws, i, com);
    b.v = pointVelocity(ws, i, com);
    b.a = pointAcceleration(ws, i, com);
    b.th = ws.X_W[static_cast<size_t>(i)].angle();
    b.w = ws.v[static_cast<size_t>(i)][0];
    b.wd = ws.a[static_cast<size_t>(i)][0];
  }
}

/// Coordinates, rates and accelerations of one model from the DAE's body states.
inline void fromBodyStates(const Model& m, const BodyState* b, VecX<double>& q, VecX<double>& qd, VecX<double>& qdd) {
  q.setZero(m.nv()), qd.setZero(m.nv()), qdd.setZero(m.nv());
  // root: frame origin o = c - R com;  do/dt = v - w x (R com);  d2o/dt2 = a - wd x (R com) + w^2 R com
  const BodyState& r = b[0];
  const Vec2<double> rc = Transform2<double>::fromAngle(r.th).rotate(m.body(0).inertia.com);
  const Vec2<double> o = r.c - rc, od = r.v - wcross(r.w, rc), odd = r.a - wcross(r.wd, rc) + r.w * r.w * rc;
  q.head<3>() << o.x(), o.y(), r.th;
  qd.head<3>() << od.x(), od.y(), r.w;
  qdd.head<3>() << odd.x(), odd.y(), r.wd;
  for (int i = 1; i < m.nb(); ++i) {
    const Body& body = m.body(i);
    const BodyState &c = b[i], &p = b[body.parent];
    const int j = body.idx_v;
    q[j] = std::remainder(c.th - p.th - body.X_parent_joint.angle(), 2 * std::numbers::pi) / body.axis;
    qd[j] = (c.w - p.w) / body.axis;
    qdd[j] = (c.wd - p.wd) / body.axis;
  }
}

inline QuinticSpline channel(const std::vector<double>& t, const Eigen::MatrixXd& q, int col, double period, const std::string& what) {
  std::vector<double> y(t.size());
  for (size_t k = 0; k < t.size(); ++k) y[k] = q(static_cast<int>(k), col);
  return sampledQuintic(t, std::move(y), period, what);
}

/// Both verifications after a reference that failed: the replay not run, its errors NaN (not a result).
inline void markReplayNotRun(VerifyResult& R) {
  R.replay.ok = false;
  R.replay.message = "not run: the reference failed";
  for (auto& e : R.error)
    for (AngleError& a : e) a.min = a.max = a.rms = std::numeric_limits<double>::quiet_NaN();
}

/// The replay's solver options: the run's, with IDA's multipliers left as they are at the output
/// frames (SimOptions::exact_outputs false). The replay's frames give the angles, which IDA's state
/// has as they are, and the support's moments and forces, compared with the reference's to about a
/// newton: the multipliers, to IDA's Newton tolerance (atol x multiplier_atol_scale = 1e-4 N m),
/// save an exact solve per sample (the largest departure on the default gait was the same to three
/// digits either way).
inline SimOptions replayOptions(SimOptions sim) {
  sim.exact_outputs = false;
  return sim;
}

}  // namespace hexo::detail
