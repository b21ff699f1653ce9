// Planar (sagittal-plane) rigid-body algebra.
//
// Frames: the world frame W has x forward (walking direction), y up and z to the
// subject's right (OpenSim's ground frame). All motion is in the x-y plane, so a
// rigid-body pose is an element of SE(2) and spatial vectors have three
// components (Featherstone, "Rigid Body Dynamics Algorithms", 2008, sec. 2.16):
//
//   motion  m = [w; vx; vy]   angular velocity about +z, then the linear velocity
//                             of the body point at the frame origin
//   force   f = [n; fx; fy]   moment about +z at the frame origin, then the force
//
// Naming follows the monogram notation: X_AB is the pose of frame B in frame A
// (rotation R_AB, origin p_AoBo_A); a vector suffix _A says "expressed in A".
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>

namespace hexo {

/// Degrees per radian and radians per degree: hexo works in radians, reports in degrees.
inline constexpr double kRad2Deg = 180.0 / std::numbers::pi;
inline constexpr double kDeg2Rad = std::numbers::pi / 180.0;

template <class S> using Vec2 = Eigen::Matrix<S, 2, 1>;
template <class S> using Vec3 = Eigen::Matrix<S, 3, 1>;  // planar spatial vector
template <class S> using VecX = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <class S> using Mat3 = Eigen::Matrix<S, 3, 3>;

using std::cos;
using std::sin;

/// 2-D cross product a x b (the z component of the 3-D product).
template <class S> inline S cross2(const Vec2<S>& a, const Vec2<S>& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// (w z) x r for a scalar angular rate w about +z.
template <class S> inline Vec2<S> wcross(const S& w, const Vec2<S>& r) {
  return Vec2<S>(-w * r.y(), w * r.x());
}

/// Pose of frame B in frame A: p_A = R_AB p_B + p_AB.
template <class S> struct Transform2 {
  S c{1}, s{0};                      // R_AB = [c -s; s c]
  Vec2<S> p{Vec2<S>::Zero()};        // p_AoBo_A

  static Transform2 fromAngle(const S& theta, const Vec2<S>& p_AB = Vec2<S>::Zero()) {
    Transform2 X;
    X.c = cos(theta);
    X.s = sin(theta);
    X.p = p_AB;
    return X;
  }
  S angle() const {
    using std::atan2;
    return atan2(s, c);
  }
  Vec2<S> rotate(const Vec2<S>& v_B) const { return Vec2<S>(c * v_B.x() - s * v_B.y(), s * v_B.x() + c * v_B.y()); }
  Vec2<S> rotateInv(const Vec2<S>& v_A) const { return Vec2<S>(c * v_A.x() + s * v_A.y(), -s * v_A.x() + c * v_A.y()); }
  /// Point of B, expressed in A.
  Vec2<S> apply(const Vec2<S>& p_B) const { return rotate(p_B) + p; }
  /// Point of A, expressed in B.
  Vec2<S> applyInv(const Vec2<S>& p_A) const { return rotateInv(p_A - p); }

  /// X_AC = X_AB * X_BC
  Transform2 operator*(const Transform2& X_BC) const {
    Transform2 X_AC;
    X_AC.c = c * X_BC.c - s * X_BC.s;
    X_AC.s = s * X_BC.c + c * X_BC.s;
    X_AC.p.x() = c * X_BC.p.x() - s * X_BC.p.y() + p.x();
    X_AC.p.y() = s * X_BC.p.x() + c * X_BC.p.y() + p.y();
    return X_AC;
  }
  Transform2 inverse() const {
    Transform2 X_BA;
    X_BA.c = c;
    X_BA.s = -s;
    X_BA.p = -rotateInv(p);
    return X_BA;
  }

  /// Motion vector from A coordinates to B coordinates:
  ///   w_B = w_A,  v_B = R_AB^T (v_A + w x p_AB)
  Vec3<S> motionToChild(const Vec3<S>& m_A) const {
    // scalar arithmetic: building 2-vectors here made the compiler spill and reload them
    const S vx = m_A[1] - m_A[0] * p.y(), vy = m_A[2] + m_A[0] * p.x();
    return Vec3<S>(m_A[0], c * vx + s * vy, -s * vx + c * vy);
  }
  /// Force vector from B coordinates to A coordinates:
  ///   f_A = R_AB f_B,  n_A = n_B + p_AB x f_A
  Vec3<S> forceToParent(const Vec3<S>& f_B) const {
    const S fx = c * f_B[1] - s * f_B[2], fy = s * f_B[1] + c * f_B[2];
    return Vec3<S>(f_B[0] + p.x() * fy - p.y() * fx, fx, fy);
  }
  /// 3x3 motion transform matrix (A -> B), for the matrix-based algorithms.
  Mat3<S> motionMatrix() const {
    Mat3<S> M;
    const Vec2<S> t = rotateInv(Vec2<S>(-p.y(), p.x()));
    M << S(1), S(0), S(0), t.x(), c, s, t.y(), -s, c;
    return M;
  }

  template <class T> Transform2<T> cast() const {
    Transform2<T> X;
    X.c = T(c);
    X.s = T(s);
    X.p = p.template cast<T>();
    return X;
  }
};

/// Spatial motion cross product m1 x m2 = [0; w1 x v2 - w2 x v1].
template <class S> inline Vec3<S> crossMotion(const Vec3<S>& m1, const Vec3<S>& m2) {
  return Vec3<S>(S(0), -m1[0] * m2[2] + m2[0] * m1[2], m1[0] * m2[1] - m2[0] * m1[1]);
}

/// Spatial force cross product m x* f = [v x f; w x f].
template <class S> inline Vec3<S> crossForce(const Vec3<S>& m, const Vec3<S>& f) {
  return Vec3<S>(m[1] * f[2] - m[2] * f[1], -m[0] * f[2], m[0] * f[1]);
}

/// Planar rigid-body inertia about a frame origin O: mass m, centre of mass c
/// (in that frame) and rotational inertia about the centre of mass I_c.
struct Inertia2 {
  double mass = 0;
  Vec2<double> com = Vec2<double>::Zero();
  double I_com = 0;

  double I_origin() const { return I_com + mass * com.squaredNorm(); }

  /// h = I m:  n = I_O w + m c x v,  f = m (v + w x c)
  template <class S> Vec3<S> apply(const Vec3<S>& m) const {
    const S M(mass), cx(com.x()), cy(com.y());
    return Vec3<S>(S(I_origin()) * m[0] + M * (cx * m[2] - cy * m[1]), M * (m[1] - m[0] * cy), M * (m[2] + m[0] * cx));
  }
  Mat3<double> matrix() const {
    Mat3<double> I;
    I << I_origin(), -mass * com.y(), mass * com.x(), -mass * com.y(), mass, 0, mass * com.x(), 0, mass;
    return I;
  }
};

}  // namespace hexo
