// Foot-ground penalty contact as ADAMS's IMPACT function with its stiction/friction law
// (Zhang et al. 2019, Table 3; ../docs/verifier.md). SI units inside; Table 3 is in mm, N, s.
//
//   normal:   x = height of the contact point above the ground, d = damping ramp depth
//             F_n = max(0, k (-x)^e - STEP(x, -d, c_max, 0, 0) dx/dt)   for x < 0, else 0
//   friction: F_t = mu(v) F_n, v = slip velocity of the contact point
//             |v| >= v_d:        mu = -sign(v) mu_d
//             v_s <= |v| < v_d:  mu = -sign(v) STEP(|v|, v_s, mu_s, v_d, mu_d)
//             |v| <  v_s:        mu = STEP(v, -v_s, mu_s, v_s, -mu_s)
#pragma once

#include <hexo/planar.hpp>

#include <cmath>

namespace hexo {

struct ContactParams {
  double stiffness = 100.0 * std::pow(1000.0, 1.5);  // k: 100 N/mm^1.5 = 3.162e6 N/m^1.5
  double exponent = 1.5;                             // e
  double damping = 1000.0;                           // c_max: 1 N s/mm = 1000 N s/m
  double depth = 1e-4;                               // d: 0.1 mm (the paper's 0 is not allowed by ADAMS)
  double mu_static = 0.3, mu_dynamic = 0.3;          // Table 3 gives one mu
  double v_stiction = 0.1, v_friction = 1.0;         // m/s: transition velocities, ADAMS CONTACT defaults (not in the paper)
  double ground_speed = 0;                           // m/s: the ground's forward speed (a treadmill's belt; 0 over ground): the
                                                     // friction opposes the slip relative to it
};

/// ADAMS STEP: cubic from (x0, h0) to (x1, h1), constant outside.
inline double adamsStep(double x, double x0, double h0, double x1, double h1) {
  if (x <= x0) return h0;
  if (x >= x1) return h1;
  const double u = (x - x0) / (x1 - x0);
  return h0 + (h1 - h0) * u * u * (3 - 2 * u);
}

/// Friction coefficient with its sign (opposes the slip velocity v).
inline double frictionCoefficient(const ContactParams& p, double v) {
  const double a = std::abs(v);
  if (a >= p.v_friction) return v > 0 ? -p.mu_dynamic : p.mu_dynamic;
  if (a >= p.v_stiction) return (v > 0 ? -1.0 : 1.0) * adamsStep(a, p.v_stiction, p.mu_static, p.v_friction, p.mu_dynamic);
  return adamsStep(v, -p.v_stiction, p.mu_static, p.v_stiction, -p.mu_static);
}

/// Ground force on a contact point at height x (m, negative = penetrating) with vertical rate
/// xd and slip velocity v (m/s): [F_t, F_n] in the world frame.
inline Vec2<double> contactForce(const ContactParams& p, double x, double xd, double v) {
  if (x >= 0) return Vec2<double>::Zero();
  const double Fn = std::max(0.0, p.stiffness * std::pow(-x, p.exponent) - adamsStep(x, -p.depth, p.damping, 0.0, 0.0) * xd);
  return Vec2<double>(frictionCoefficient(p, v) * Fn, Fn);
}

}  // namespace hexo
