// Joint-space mass matrix by the composite-rigid-body algorithm (Featherstone 2008,
// Table 6.2), written with explicit 3x3 matrices. It shares no code with rnea() beyond
// the joint transforms, so `rnea(q, qd, qdd) = M(q) qdd + rnea(q, qd, 0)` is a real check.
#pragma once

#include <hexo/rnea.hpp>

#include <Eigen/Dense>

namespace hexo {

namespace detail {
/// Motion subspace of the joint of body i (3 x nv_i), body coordinates.
inline Eigen::Matrix<double, 3, Eigen::Dynamic> motionSubspace(const Body& b, const Transform2<double>& X_W) {
  Eigen::Matrix<double, 3, Eigen::Dynamic> Sm(3, b.nv);
  if (b.joint == JointType::Revolute) {
    Sm << b.axis, 0, 0;
  } else if (b.joint == JointType::Planar) {
    // v_0 = [thd; R^T pd]  for  qd = [xd, yd, thd]
    Sm.setZero();
    Sm(0, 2) = 1;
    Sm.block<2, 2>(1, 0) << X_W.c, X_W.s, -X_W.s, X_W.c;
  }
  return Sm;
}
}  // namespace detail

/// M(q), nv x nv. Uses `ws` for the joint transforms only.
inline Eigen::MatrixXd crba(const Model& model, Workspace<double>& ws, const Eigen::Ref<const VecX<double>>& q) {
  const VecX<double> zero = VecX<double>::Zero(model.nv());
  forwardKinematics<double>(model, ws, q, zero, zero);
  std::vector<Mat3<double>> Ic(static_cast<size_t>(model.nb()));
  for (int i = 0; i < model.nb(); ++i) Ic[static_cast<size_t>(i)] = model.body(i).inertia.matrix();
  // composite inertias: Ic_parent += X^T Ic_i X
  for (int i = model.nb() - 1; i >= 0; --i) {
    const Body& b = model.body(i);
    if (b.parent < 0) continue;
    const Mat3<double> X = ws.X_parent[static_cast<size_t>(i)].motionMatrix();
    Ic[static_cast<size_t>(b.parent)] += X.transpose() * Ic[static_cast<size_t>(i)] * X;
  }
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(model.nv(), model.nv());
  for (int i = 0; i < model.nb(); ++i) {
    const Body& bi = model.body(i);
    if (bi.nv == 0) continue;
    const auto Si = detail::motionSubspace(bi, ws.X_W[static_cast<size_t>(i)]);
    Eigen::Matrix<double, 3, Eigen::Dynamic> F = Ic[static_cast<size_t>(i)] * Si;
    M.block(bi.idx_v, bi.idx_v, bi.nv, bi.nv) = Si.transpose() * F;
    int j = i;
    while (model.body(j).parent >= 0) {
      F = ws.X_parent[static_cast<size_t>(j)].motionMatrix().transpose() * F;
      j = model.body(j).parent;
      const Body& bj = model.body(j);
      if (bj.nv == 0) continue;
      const auto Sj = detail::motionSubspace(bj, ws.X_W[static_cast<size_t>(j)]);
      M.block(bj.idx_v, bi.idx_v, bj.nv, bi.nv) = Sj.transpose() * F;
      M.block(bi.idx_v, bj.idx_v, bi.nv, bj.nv) = M.block(bj.idx_v, bi.idx_v, bj.nv, bi.nv).transpose();
    }
  }
  return M;
}

}  // namespace hexo
