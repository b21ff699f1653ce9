// Recursive Newton-Euler inverse dynamics on a planar tree, templated on the scalar.
//
// The recursion is the textbook one (Featherstone 2008, Table 5.1; Zhang et al. 2019,
// eqs. 2-15, which is the same recursion written out for a 7-link chain):
//
//   forward, root to leaves:
//     X_i   = X_parent_joint_i Rz(s_i q_i)                         joint transform
//     v_i   = X_i v_parent + S_i qd_i                              (1)
//     a_i   = X_i a_parent + S_i qdd_i + v_i x S_i qd_i            (2)
//   backward, leaves to root:
//     f_i   = I_i (a_i - a_g,i) + v_i x* I_i v_i - f_ext,i + sum_children X_c^T f_c   (3)
//     tau_i = S_i^T f_i                                            (4)
//
// with a_g,i = [0; R_Wi^T g] the gravitational acceleration in body coordinates
// (the paper's "-m g" on every link, eq. 4), S_i = [s_i; 0; 0] and f_i the force that
// the parent exerts on body i through joint i. The paper's eq. (15) writes the lever
// arm of F_{8,9} as r_{10,c10}; the correct arm (used here through X_i^T) is r_{9,c9}.
//
// Nothing here allocates: every buffer lives in the Workspace, sized once from the Model.
#pragma once

#include <hexo/model.hpp>
#include <hexo/pack.hpp>

#include <algorithm>
#include <type_traits>
#include <vector>

namespace hexo {

namespace detail {
/// The angles' sines and cosines are computed kSinCosLanes at a time (sinCosPacks).
inline constexpr int kSinCosLanes = 8;
/// Workspace::sin_q's size: the coordinates up to Model::firstAngle(), then whole packs.
inline int sinCosSize(const Model& model) {
  const int angles = model.nq() - model.firstAngle();
  return model.firstAngle() + (angles + kSinCosLanes - 1) / kSinCosLanes * kSinCosLanes;
}
}  // namespace detail

template <class S> struct Workspace {
  explicit Workspace(const Model& model)
      : X_parent(static_cast<size_t>(model.nb())),
        X_W(static_cast<size_t>(model.nb())),
        v(static_cast<size_t>(model.nb()), Vec3<S>::Zero()),
        a(static_cast<size_t>(model.nb()), Vec3<S>::Zero()),
        f_ext(static_cast<size_t>(model.nb()), Vec3<S>::Zero()),
        f(static_cast<size_t>(model.nb()), Vec3<S>::Zero()),
        tau(VecX<S>::Zero(model.nv())),
        sin_q(VecX<S>::Zero(detail::sinCosSize(model))),
        cos_q(VecX<S>::Zero(detail::sinCosSize(model))) {}

  // ---- kinematics, filled by forwardKinematics() ----
  std::vector<Transform2<S>> X_parent;  // (nb) X_parent_i(q)
  std::vector<Transform2<S>> X_W;       // (nb) X_W_i(q), pose of body i in the world
  std::vector<Vec3<S>> v;               // (nb) spatial velocity of body i, body coordinates
  std::vector<Vec3<S>> a;               // (nb) spatial acceleration of body i, body coordinates (gravity not included)
  // ---- dynamics ----
  std::vector<Vec3<S>> f_ext;  // (nb) external force on body i, body coordinates; set by addWorldForce()
  std::vector<Vec3<S>> f;      // (nb) force of the parent on body i through joint i, body coordinates; backwardPass()
  VecX<S> tau;                 // (nv) generalized forces; backwardPass()
  // ---- scratch of forwardKinematics() ----
  VecX<S> sin_q, cos_q;  // sin and cos of the coordinates from Model::firstAngle() on, padded to whole packs from it (sinCosSize)
};

namespace detail {
/// s[i], c[i] = sin x[i], cos x[i] for i < n, each the bits of sinCos (sincos.hpp), kSinCosLanes
/// at a time on a Pack (pack.hpp), the last pack stored whole: s and c hold n rounded up to whole
/// packs (src/sincos_packs.cpp).
void sinCosPacks(const double* x, int n, double* s, double* c);

/// sin_q, cos_q = sin q, cos q for every coordinate from `first` (Model::firstAngle(): a planar
/// root's x and y are not angles) on, before the recursion: they do not depend on it, and apart
/// from it they run eight at a time (sinCosPacks). Inside the loop over the bodies, a libm call per
/// joint made the compiler save every register around it and was 30 % of a call.
template <class S> void sinCosAll(const Eigen::Ref<const VecX<S>>& q, int first, VecX<S>& sin_q, VecX<S>& cos_q) {
  if constexpr (std::is_same_v<S, double>) {
    sinCosPacks(q.data() + first, static_cast<int>(q.size()) - first, sin_q.data() + first, cos_q.data() + first);
  } else {
    for (Eigen::Index i = first; i < q.size(); ++i) sinCos(q[i], sin_q[i], cos_q[i]);
  }
}

/// Eqs. 1-2 for body k, whose joint transform X = X_parent[k] is already set: its velocity and
/// acceleration from its parent's and its joint's rates.
template <class S>
inline void propagateMotion(const BodyDynamics& b, Workspace<S>& ws, size_t k, const Eigen::Ref<const VecX<S>>& qd,
                            const Eigen::Ref<const VecX<S>>& qdd) {
  const int j = b.idx_v;
  const Transform2<S>& X = ws.X_parent[k];
  if (b.joint == JointType::Planar) {
    // v_0 = [thd; R^T pd];  a_0 = [thdd; R^T (pdd - thd x pd)]
    const S w = qd[j + 2];
    const Vec2<S> u = X.rotateInv(Vec2<S>(qd[j], qd[j + 1]));
    const Vec2<S> ud = X.rotateInv(Vec2<S>(qdd[j] + w * qd[j + 1], qdd[j + 1] - w * qd[j]));
    ws.v[k] = Vec3<S>(w, u.x(), u.y());
    ws.a[k] = Vec3<S>(qdd[j + 2], ud.x(), ud.y());
    return;
  }
  S w(0), vx(0), vy(0), aw(0), ax(0), ay(0);  // the parent's motion (zero for a root fixed to the world)
  if (b.parent >= 0) {
    const Vec3<S>&vp = ws.v[static_cast<size_t>(b.parent)], &ap = ws.a[static_cast<size_t>(b.parent)];
    w = vp[0], vx = vp[1], vy = vp[2], aw = ap[0], ax = ap[1], ay = ap[2];
  }
  // (1) v_i = X_i v_parent + S qd: the linear part moved to the joint, then rotated into body i
  const S vx_j = vx - w * X.p.y(), vy_j = vy + w * X.p.x();
  const S ux = X.c * vx_j + X.s * vy_j, uy = -X.s * vx_j + X.c * vy_j;
  // (2) a_i = X_i a_parent + S qdd + v_i x S qd,  with v_i x S qd = [0; qd_s uy; -qd_s ux]
  const S ax_j = ax - aw * X.p.y(), ay_j = ay + aw * X.p.x();
  const S bx = X.c * ax_j + X.s * ay_j, by = -X.s * ax_j + X.c * ay_j;
  if (b.joint == JointType::Revolute) {
    const S qd_s = S(b.axis) * qd[j];
    ws.v[k] = Vec3<S>(w + qd_s, ux, uy);
    ws.a[k] = Vec3<S>(aw + S(b.axis) * qdd[j], bx + qd_s * uy, by - qd_s * ux);
  } else {
    ws.v[k] = Vec3<S>(w, ux, uy);
    ws.a[k] = Vec3<S>(aw, bx, by);
  }
}

/// Joint transform X_parent_k(q) of body k, from sin_q and cos_q.
template <class S> inline void jointTransform(const BodyDynamics& b, Workspace<S>& ws, size_t k, const Eigen::Ref<const VecX<S>>& q) {
  const int j = b.idx_v;
  Transform2<S>& X = ws.X_parent[k];
  if (b.joint == JointType::Planar) {
    // X_W_0 = Trans(x, y) Rz(theta)
    X.c = ws.cos_q[j + 2], X.s = ws.sin_q[j + 2];
    X.p = Vec2<S>(q[j], q[j + 1]);
  } else {
    if (b.joint == JointType::Revolute) {
      // X_i = X_parent_joint Rz(axis q): rotation (c0 cq - s0 sq, s0 cq + c0 sq), origin at the joint
      const S cq = ws.cos_q[j], sq = S(b.axis) * ws.sin_q[j];
      X.c = S(b.c) * cq - S(b.s) * sq;
      X.s = S(b.s) * cq + S(b.c) * sq;
    } else {
      X.c = S(b.c), X.s = S(b.s);
    }
    X.p = Vec2<S>(S(b.px), S(b.py));
  }
}
}  // namespace detail

/// Poses, velocities and accelerations of every body (eqs. 1-2). Written out in scalars: with
/// IEEE arithmetic the compiler may not drop the products with the zeros of S_i = [s; 0; 0], so
/// the 3-vector forms cost about half as much again (305 against 195 ns for the wearer's model).
template <class S>
void forwardKinematics(const Model& model, Workspace<S>& ws, const Eigen::Ref<const VecX<S>>& q,
                       const Eigen::Ref<const VecX<S>>& qd, const Eigen::Ref<const VecX<S>>& qdd) {
  HEXO_ASSERT(q.size() == model.nq() && qd.size() == model.nv() && qdd.size() == model.nv(), "state size");
  detail::sinCosAll<S>(q, model.firstAngle(), ws.sin_q, ws.cos_q);
  for (int i = 0; i < model.nb(); ++i) {
    const BodyDynamics& b = model.dyn(i);
    const auto k = static_cast<size_t>(i);
    detail::jointTransform(b, ws, k, q);
    detail::propagateMotion(b, ws, k, qd, qdd);
    ws.X_W[k] = b.parent >= 0 ? ws.X_W[static_cast<size_t>(b.parent)] * ws.X_parent[k] : ws.X_parent[k];
  }
}

/// The poses alone (X_parent, X_W; the velocities and accelerations in `ws` are left as they
/// were): what a point's position and its Jacobian need. In the motion fit, whose contact rows
/// need only the feet's poses, it took 1470 instructions a call against forwardKinematics' 2260,
/// most of them the sines and cosines.
template <class S> void bodyPoses(const Model& model, Workspace<S>& ws, const Eigen::Ref<const VecX<S>>& q) {
  HEXO_ASSERT(q.size() == model.nq(), "state size");
  detail::sinCosAll<S>(q, model.firstAngle(), ws.sin_q, ws.cos_q);
  for (int i = 0; i < model.nb(); ++i) {
    const BodyDynamics& b = model.dyn(i);
    const auto k = static_cast<size_t>(i);
    detail::jointTransform(b, ws, k, q);
    ws.X_W[k] = b.parent >= 0 ? ws.X_W[static_cast<size_t>(b.parent)] * ws.X_parent[k] : ws.X_parent[k];
  }
}

/// forwardKinematics() with new rates at the poses already in `ws` (the same q): eqs. 1-2 without
/// the joint transforms, their sines and cosines.
template <class S>
void forwardMotion(const Model& model, Workspace<S>& ws, const Eigen::Ref<const VecX<S>>& qd, const Eigen::Ref<const VecX<S>>& qdd) {
  HEXO_ASSERT(qd.size() == model.nv() && qdd.size() == model.nv(), "state size");
  for (int i = 0; i < model.nb(); ++i) detail::propagateMotion(model.dyn(i), ws, static_cast<size_t>(i), qd, qdd);
}

/// Removes every external force from the workspace.
template <class S> void clearExternalForces(Workspace<S>& ws) {
  for (auto& f : ws.f_ext) f.setZero();
}

namespace detail {
/// A world force F_W at the world point p_W plus a free moment Mz, as a spatial force in the
/// coordinates of the body at pose X_WB:  f_B = R_WB^T F_W,  n_B = (p_W - o_B) x F_W + Mz
/// (the 2-D cross product is frame-invariant).
template <class S> Vec3<S> worldForceInBody(const Transform2<S>& X_WB, const Vec2<S>& F_W, const Vec2<S>& p_W, const S& Mz) {
  const Vec2<S> f_B = X_WB.rotateInv(F_W);
  return Vec3<S>(cross2(Vec2<S>(p_W - X_WB.p), F_W) + Mz, f_B.x(), f_B.y());
}
/// (4) tau_i += S_i^T f_i for the joint of body b (pose X_W), f in body coordinates; a planar root
/// takes [F_W; n], the force in the world frame and the moment about its origin.
template <class S> void addJointForce(const BodyDynamics& b, const Transform2<S>& X_W, const Vec3<S>& f, VecX<S>& tau) {
  if (b.joint == JointType::Revolute) {
    tau[b.idx_v] += S(b.axis) * f[0];
  } else if (b.joint == JointType::Planar) {
    const Vec2<S> F_W = X_W.rotate(Vec2<S>(f[1], f[2]));
    tau[b.idx_v] += F_W.x();
    tau[b.idx_v + 1] += F_W.y();
    tau[b.idx_v + 2] += f[0];
  }
}
}  // namespace detail

/// Adds a force F_W (world frame) acting at the world point p_W on body `i`, plus a
/// free moment Mz. Call after forwardKinematics() (it needs the body pose).
template <class S>
void addWorldForce(Workspace<S>& ws, int i, const Vec2<S>& F_W, const Vec2<S>& p_W, const S& Mz = S(0)) {
  const auto k = static_cast<size_t>(i);
  ws.f_ext[k] += detail::worldForceInBody(ws.X_W[k], F_W, p_W, Mz);
}

namespace detail {
/// Backward pass (eqs. 3-4). kGravityInA: the accelerations in ws already hold a_i - a_g,i
/// (rnea()); ws.X_W is then not read (a planar root's X_W is its X_parent).
template <class S, bool kGravityInA> const VecX<S>& backwardPassImpl(const Model& model, Workspace<S>& ws) {
  const S gx(model.gravity().x()), gy(model.gravity().y());
  for (int i = 0; i < model.nb(); ++i) {
    const BodyDynamics& b = model.dyn(i);
    const auto k = static_cast<size_t>(i);
    const Transform2<S>& X_W = ws.X_W[k];
    const Vec3<S>&v = ws.v[k], &a = ws.a[k];
    const S m(b.m), cx(b.cx), cy(b.cy), I_O(b.I_O);
    // (3) f_i = I (a_i - a_g) + v_i x* I v_i - f_ext, with a_g = [0; R_Wi^T g] (kGravityInA: already
    //     in a_i) and, about the body origin, I m = [I_O w + m c x u; m (u + w x c)] (v x* I v needs
    //     only the force part h)
    const S e1 = kGravityInA ? a[1] : a[1] - (X_W.c * gx + X_W.s * gy);
    const S e2 = kGravityInA ? a[2] : a[2] - (-X_W.s * gx + X_W.c * gy);
    const S h1 = m * (v[1] - v[0] * cy), h2 = m * (v[2] + v[0] * cx);
    const Vec3<S>& fe = ws.f_ext[k];
    ws.f[k] = Vec3<S>(I_O * a[0] + m * (cx * e2 - cy * e1) + (v[1] * h2 - v[2] * h1) - fe[0],
                      m * (e1 - a[0] * cy) - v[0] * h2 - fe[1], m * (e2 + a[0] * cx) + v[0] * h1 - fe[2]);
  }
  ws.tau.setZero();
  for (int i = model.nb() - 1; i >= 0; --i) {
    const BodyDynamics& b = model.dyn(i);
    const auto k = static_cast<size_t>(i);
    const Vec3<S>& f = ws.f[k];
    detail::addJointForce(b, kGravityInA ? ws.X_parent[k] : ws.X_W[k], f, ws.tau);  // (4) tau_i = S^T f_i
    if (b.parent >= 0) {
      // (3) f_parent += X_i^T f_i (Transform2::forceToParent), component by component: a Vec3
      // temporary went through the stack in two halves and the 16-byte reload waited for both
      // stores (a third of the backward pass)
      const Transform2<S>& X = ws.X_parent[k];
      const S fx = X.c * f[1] - X.s * f[2], fy = X.s * f[1] + X.c * f[2];
      Vec3<S>& fp = ws.f[static_cast<size_t>(b.parent)];
      fp[0] += f[0] + X.p.x() * fy - X.p.y() * fx;
      fp[1] += fx;
      fp[2] += fy;
    }
  }
  return ws.tau;
}
}  // namespace detail

/// Backward pass (eqs. 3-4) with the kinematics and external forces already in `ws`.
/// For a planar root, tau[0..2] is the wrench [Fx_W, Fy_W, Mz about the root origin]
/// that the world would have to apply to the root: the part of the dynamics that the
/// external forces leave unbalanced.
template <class S> const VecX<S>& backwardPass(const Model& model, Workspace<S>& ws) {
  return detail::backwardPassImpl<S, false>(model, ws);
}

/// After backwardPass(): adds a further world force F_W at p_W on body `i` (and a free moment Mz) to
/// f_ext, and its effect to the joint forces f and to tau, by one walk from the body to the root.
/// The recursion is linear in the external forces, so the result is the backwardPass() that would
/// have included the force from the start (to round-off), at a fraction of its cost.
template <class S>
void addWorldForceAfterPass(const Model& model, Workspace<S>& ws, int i, const Vec2<S>& F_W, const Vec2<S>& p_W,
                            const S& Mz = S(0)) {
  const Vec3<S> df_ext = detail::worldForceInBody(ws.X_W[static_cast<size_t>(i)], F_W, p_W, Mz);
  ws.f_ext[static_cast<size_t>(i)] += df_ext;
  Vec3<S> df = -df_ext;  // (3): f_i gains -f_ext; each parent gains X^T of its child's change
  for (int k = i;;) {
    const BodyDynamics& b = model.dyn(k);
    const auto kk = static_cast<size_t>(k);
    ws.f[kk] += df;
    detail::addJointForce(b, ws.X_W[kk], df, ws.tau);
    if (b.parent < 0) break;
    df = ws.X_parent[kk].forceToParent(df);
    k = b.parent;
  }
}

/// tau = RNEA(q, qd, qdd) with no external force other than gravity: the torques alone, as
/// Pinocchio's rnea computes them. Gravity rides in the accelerations (the root's below) and the
/// world poses are not formed: ws.X_W is left as it was and ws.a holds a_i - a_g,i. What needs
/// the poses or external forces calls forwardKinematics() and backwardPass(), the same torques to
/// round-off (test). Measured: docs/performance.md, "Gravity in the accelerations".
template <class S>
const VecX<S>& rnea(const Model& model, Workspace<S>& ws, const Eigen::Ref<const VecX<S>>& q,
                    const Eigen::Ref<const VecX<S>>& qd, const Eigen::Ref<const VecX<S>>& qdd) {
  HEXO_ASSERT(q.size() == model.nq() && qd.size() == model.nv() && qdd.size() == model.nv(), "state size");
  const S gx(model.gravity().x()), gy(model.gravity().y());
  detail::sinCosAll<S>(q, model.firstAngle(), ws.sin_q, ws.cos_q);
  for (int i = 0; i < model.nb(); ++i) {
    const auto k = static_cast<size_t>(i);
    const BodyDynamics& b = model.dyn(i);
    detail::jointTransform(b, ws, k, q);
    detail::propagateMotion(b, ws, k, qd, qdd);
    if (b.parent < 0) {
      // the world moves with -a_g (Featherstone 2008, sec. 5.3): the root's acceleration less
      // [0; R_0^T g], which the children's then carry, so that each a_i is a_i - a_g,i (a uniform
      // field's spatial acceleration [0; g] has no angular part; it moves between frames by rotation
      // alone). In scalars: an Eigen 2-vector here went through the stack (10 % of the call).
      const Transform2<S>& X = ws.X_parent[k];
      Vec3<S>& a = ws.a[k];
      a[1] -= X.c * gx + X.s * gy;
      a[2] -= -X.s * gx + X.c * gy;
    }
  }
  clearExternalForces(ws);
  return detail::backwardPassImpl<S, true>(model, ws);
}

// ---------------------------------------------------------------------------------
// Point kinematics in the world frame (after forwardKinematics()).

template <class S> Vec2<S> pointPosition(const Workspace<S>& ws, int i, const Vec2<S>& p_B) {
  return ws.X_W[static_cast<size_t>(i)].apply(p_B);
}
/// Velocity of a body-fixed point: R (u + w x p_B).
template <class S> Vec2<S> pointVelocity(const Workspace<S>& ws, int i, const Vec2<S>& p_B) {
  const auto k = static_cast<size_t>(i);
  const Vec3<S>& v = ws.v[k];
  return ws.X_W[k].rotate(Vec2<S>(v[1], v[2]) + wcross(v[0], p_B));
}
/// Classical acceleration of a body-fixed point: R (ud + wd x p + w x (u + w x p)).
template <class S> Vec2<S> pointAcceleration(const Workspace<S>& ws, int i, const Vec2<S>& p_B) {
  const auto k = static_cast<size_t>(i);
  const Vec3<S>& v = ws.v[k];
  const Vec3<S>& a = ws.a[k];
  const Vec2<S> vp = Vec2<S>(v[1], v[2]) + wcross(v[0], p_B);
  return ws.X_W[k].rotate(Vec2<S>(a[1], a[2]) + wcross(a[0], p_B) + wcross(v[0], vp));
}

/// Kinetic energy 1/2 sum v_i^T I_i v_i.
template <class S> S kineticEnergy(const Model& model, const Workspace<S>& ws) {
  S T(0);
  for (int i = 0; i < model.nb(); ++i) {
    const auto k = static_cast<size_t>(i);
    T += S(0.5) * ws.v[k].dot(model.body(i).inertia.apply(ws.v[k]));
  }
  return T;
}
/// Gravitational potential energy -sum m_i g . c_i (zero at y = 0).
template <class S> S potentialEnergy(const Model& model, const Workspace<S>& ws) {
  S V(0);
  const Vec2<S> g = model.gravity().template cast<S>();
  for (int i = 0; i < model.nb(); ++i) {
    const Inertia2& I = model.body(i).inertia;
    V -= S(I.mass) * g.dot(pointPosition(ws, i, Vec2<S>(I.com.cast<S>())));
  }
  return V;
}
/// Whole-model centre of mass in the world.
template <class S> Vec2<S> centerOfMass(const Model& model, const Workspace<S>& ws) {
  Vec2<S> c = Vec2<S>::Zero();
  for (int i = 0; i < model.nb(); ++i) {
    const Inertia2& I = model.body(i).inertia;
    c += S(I.mass) * pointPosition(ws, i, Vec2<S>(I.com.cast<S>()));
  }
  return c / S(model.totalMass());
}

// The double instances of the passes are compiled once, in src/rnea.cpp, with the compiler's
// straight-line (SLP) vectorization off: it paired the recursion's scalars into 2-lane operations
// whose stores and reloads of different widths stalled: the single call took 14 % longer
// (docs/performance.md, "The passes without the pairing vectorizer").
extern template void forwardKinematics<double>(const Model&, Workspace<double>&, const Eigen::Ref<const VecX<double>>&,
                                               const Eigen::Ref<const VecX<double>>&, const Eigen::Ref<const VecX<double>>&);
extern template void bodyPoses<double>(const Model&, Workspace<double>&, const Eigen::Ref<const VecX<double>>&);
extern template void forwardMotion<double>(const Model&, Workspace<double>&, const Eigen::Ref<const VecX<double>>&,
                                           const Eigen::Ref<const VecX<double>>&);
extern template const VecX<double>& backwardPass<double>(const Model&, Workspace<double>&);
extern template const VecX<double>& rnea<double>(const Model&, Workspace<double>&, const Eigen::Ref<const VecX<double>>&,
                                                 const Eigen::Ref<const VecX<double>>&, const Eigen::Ref<const VecX<double>>&);

}  // namespace hexo
