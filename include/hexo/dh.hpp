// Denavit-Hartenberg chains (Zhang et al. 2019, eq. 1 and Table 1).
//
//   A_i = Rot(z, theta_i) Trans(0, 0, d_i) Trans(a_i, 0, 0) Rot(x, alpha_i)          (eq. 1)
//   theta_i = theta0_i + sign_i q_i   (sign_i = 0 for a fixed row)
//
// A sagittal chain has every alpha_i equal to 0 or 180 deg; alpha = 180 deg flips z, so
// the following rotations turn the other way in the plane. dhFrames() multiplies the 4x4
// matrices as written; modelFromDH() builds the same chain as a planar Model (the kind
// loadSystem() builds), one body per revolute row, with each body frame at its joint:
// origin O_{i-1}, x along link i (the D-H x_i), y = z_world x x. A fixed row (sign 0)
// adds no body; its transform folds into the next placement.
#pragma once

#include <hexo/model.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <vector>

namespace hexo {

struct DHRow {
  std::string name;
  double theta0 = 0;  // constant part of theta (rad)
  double sign = 1;    // theta = theta0 + sign q; 0 for a fixed row
  double d = 0;       // along z: lateral, no effect in the plane
  double a = 0;       // link length along x (m)
  double alpha = 0;   // 0 or pi
  Inertia2 inertia;   // of the link that turns with this row, in its body frame (see above)
};

/// Eq. (1).
inline Eigen::Matrix4d dhTransform(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
  Eigen::Matrix4d A;
  A << ct, -st * ca, st * sa, a * ct, st, ct * ca, -ct * sa, a * st, 0, sa, ca, d, 0, 0, 0, 1;
  return A;
}

/// Frames ^0T_k for k = 0..n: element 0 is `base`, element k the frame after row k-1.
/// q holds one value per row (ignored for fixed rows).
inline std::vector<Eigen::Matrix4d> dhFrames(const std::vector<DHRow>& rows, const std::vector<double>& q,
                                             const Eigen::Matrix4d& base = Eigen::Matrix4d::Identity()) {
  require_size(static_cast<long>(q.size()), static_cast<long>(rows.size()), "dhFrames q");
  std::vector<Eigen::Matrix4d> T{base};
  for (size_t i = 0; i < rows.size(); ++i) {
    const DHRow& r = rows[i];
    T.push_back(T.back() * dhTransform(r.theta0 + r.sign * q[i], r.d, r.a, r.alpha));
  }
  return T;
}

/// The chain as a planar Model whose root turns about the base frame's z (a revolute root
/// if row 0 is revolute). `X_W_base` places the D-H base frame O0 in the world.
inline Model modelFromDH(const std::vector<DHRow>& rows, const Transform2<double>& X_W_base = {},
                         const std::string& name = "dh_chain") {
  std::vector<Body> bodies;
  Transform2<double> C = X_W_base;  // current frame relative to the last body (the world at first)
  double flip = 1;                  // +1 while the D-H z is the world +z, -1 after an odd number of flips
  int last = -1;
  for (const DHRow& r : rows) {
    const double ca = std::cos(r.alpha);
    if (std::abs(std::abs(ca) - 1) > 1e-12 || !std::isfinite(r.theta0) || !std::isfinite(r.a))
      throw InputError("D-H row '" + r.name + "': alpha must be 0 or 180 deg for a sagittal chain, and all values finite");
    C = C * Transform2<double>::fromAngle(flip * r.theta0);
    if (r.sign != 0) {
      Body b;
      b.name = r.name;
      b.joint_name = r.name;
      b.parent = last;
      b.joint = JointType::Revolute;
      b.axis = flip * (r.sign > 0 ? 1.0 : -1.0);
      b.X_parent_joint = C;
      b.inertia = r.inertia;
      b.length = r.a;
      bodies.push_back(b);
      last = static_cast<int>(bodies.size()) - 1;
      C = Transform2<double>{};
    }
    C = C * Transform2<double>::fromAngle(0.0, {r.a, 0.0});
    if (ca < 0) flip = -flip;
  }
  return Model(std::move(bodies), name);
}

}  // namespace hexo
