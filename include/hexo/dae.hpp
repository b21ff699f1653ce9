// A planar multibody DAE in absolute coordinates, solved with SUNDIALS IDA: what ADAMS does,
// written independently of the Newton-Euler recursion it is used to verify.
//
// Every body has its centre of mass c = (x, y) and angle th in the world. Revolute joints are
// algebraic constraints with Lagrange multipliers; driven joints either take a torque from a
// spline or follow a reference angle (a rheonomic constraint whose multiplier is the torque it
// needs). Index-1 form with Baumgarte stabilisation (alpha):
//
//   dc/dt = v,  dth/dt = w                                                  (kinematics)
//   m dv/dt = F + sum G_c^T lambda,   I dw/dt = M + sum G_th^T lambda       (Newton-Euler, COM)
//   joint:   g = c_P + R_P a_P - c_C - R_C a_C = 0,   d2g/dt2 + 2 alpha dg/dt + alpha^2 g = 0
//   motion:  h = th_C - th_P - th0 - s q_ref(t) = 0,  same stabilised form
//
// The joint multiplier is the force of the child on the parent (on the parent +lambda at the
// joint point, on the child -lambda); a motion multiplier mu is the moment on the child (-mu on
// the parent), so the joint torque in the coordinate's sign is s mu.
#pragma once

#include <hexo/contact.hpp>
#include <hexo/signal.hpp>

#include <string>
#include <vector>

namespace hexo {

struct DaeContact {
  Vec2<double> p = Vec2<double>::Zero();  // sphere centre, body (COM-origin) frame
  double radius = 0;
};

struct DaeBody {
  std::string name;
  double mass = 0, inertia = 0;  // about the centre of mass
  std::vector<DaeContact> contacts;
};

/// Free: no drive. Torque: a torque from a spline. Motion: a rheonomic constraint to a reference angle.
enum class Drive { Free, Torque, Motion };

struct DaeJoint {
  std::string name;
  int parent = -1, child = 0;    // parent -1: the world
  Vec2<double> a_P = Vec2<double>::Zero(), a_C = Vec2<double>::Zero();  // joint point: parent COM frame (world if no parent), child COM frame
  double theta0 = 0;             // th_C - th_P when q = 0
  double axis = 1;               // +1 / -1: th_C - th_P - theta0 = axis q
  Drive drive = Drive::Free;
  QuinticSpline reference;       // Motion: q_ref(t), rad (C4: a cubic's third-derivative jumps would cut IDA's steps)
  CubicSpline torque;            // Torque: tau(t), N m, in the coordinate's sign
};

/// A drive on a body's absolute angle: Motion keeps th = theta0 + ref(t) (its multiplier is the
/// moment it needs); Torque applies the moment moment(t).
struct DaeAngleDrive {
  int body = 0;
  Drive drive = Drive::Free;
  double theta0 = 0;
  QuinticSpline reference;
  CubicSpline moment;
};

/// A non-physical support on a body point p (COM frame), like OpenSim's pelvis residual forces.
/// Motion: a spring-damper to a moving target, F = K (target - p_W) + C (dtarget/dt - v_p);
/// Torque: the applied force F(t) = [fx(t), fy(t)]. Its force is recorded in every frame.
struct DaeSupport {
  int body = 0;
  Vec2<double> p = Vec2<double>::Zero();
  Drive drive = Drive::Free;
  double stiffness = 0, damping = 0;
  QuinticSpline x_ref, y_ref;  // Motion: target, world, m
  CubicSpline fx, fy;        // Torque: applied force, world, N
};

/// Linear spring-damper between points of bodies a and b (a strap): F_b = -k Delta - c dDelta/dt,
/// Delta = p_b - p_a - R_a r0_a; both forces at the midpoint.
struct DaeSpring {
  std::string name;
  int a = 0, b = 0;
  Vec2<double> p_a = Vec2<double>::Zero(), p_b = Vec2<double>::Zero(), r0_a = Vec2<double>::Zero();
  double stiffness = 0, damping = 0;
  // optional moving rest offset o(t) (world, m): Delta = p_b - p_a - R_a r0_a - o(t). The verifier's
  // replay uses it for the difference of the two models' placements on the compliant ground, which the
  // rigid-ground inverse dynamics does not see (src/replay.cpp); empty: none
  QuinticSpline offset_x, offset_y;
};

struct DaeModel {
  std::vector<DaeBody> bodies;
  std::vector<DaeJoint> joints;
  std::vector<DaeAngleDrive> angle_drives;
  std::vector<DaeSpring> springs;
  std::vector<DaeSupport> supports;
  ContactParams contact;
  Vec2<double> gravity{0, -9.81};
};

struct BodyState {
  Vec2<double> c = Vec2<double>::Zero(), v = Vec2<double>::Zero(), a = Vec2<double>::Zero();
  double th = 0, w = 0, wd = 0;
};

struct SimOptions {
  double rtol = 1e-8;
  double atol = 1e-10;        // positions (m, rad); velocities get atol * 100
  // multipliers (N, N m) get atol * multiplier_atol_scale. They are left out of IDA's error test
  // (algebraic), but its Newton iteration must still converge on them: a position tolerance times
  // a stiffness of the order of the stiffest contact (1.5 k delta^0.5 = 2e5 N/m at a static load)
  // is the force error that the positions' tolerance allows. With the positions' own atol (scale
  // 1) a multiplier near zero had to settle to 1e-10 N: a third of the Newton iterations failed to
  // converge, each failure cut the step by 4 (docs/performance.md)
  double multiplier_atol_scale = 1e6;
  // s. The verifier splines the replayed torques through the reference's steps, so this bounds
  // their knot spacing too (1 ms, a 1 kHz controller's period). On the shared real trial the exo
  // replay's error moved with it (2, 1, 0.5 ms) by up to 1.4 degrees with the residual support
  // recorded, by under 0.005 degrees with the reference's support elements (docs/verifier.md)
  double max_step = 1e-3;
  double baumgarte = 20.0;    // 1/s
  long max_steps = 200000;
  bool record_steps = false;  // also record a frame at every internal solver step (dense, adaptive)
  bool sparse = true;         // sparse direct solver (KLU) on the Jacobian's pattern; false: dense LU
  bool exact_outputs = true;  // solve the output frames' multipliers and accelerations exactly (false: IDA's, to its Newton tolerance)
  bool compiled_vector_ops = true;  // IDA's vector operations compiled with hexo (src/ida_ops.hpp; the same bits); false: SUNDIALS' own
  double max_penetration = 0.05;  // m: a contact point deeper than this means the body fell through the floor (a failure)
};

struct SimFrame {
  double t = 0;
  bool is_output = true;                   // false for an internal step recorded with record_steps
  std::vector<BodyState> bodies;
  std::vector<Vec2<double>> joint_force;   // per joint: lambda (force of child on parent), N
  std::vector<double> joint_torque;        // per joint: torque in the coordinate's sign (Motion: needed; Torque: applied), N m
  std::vector<double> angle_moment;        // per angle drive: moment on the body, N m
  std::vector<Vec2<double>> contact_force; // per contact point (bodies in order): ground force [Ft, Fn], N
  std::vector<Vec2<double>> contact_point; // where it acts (sphere bottom), world
  std::vector<Vec2<double>> spring_force;  // per spring: force on body b, N
  std::vector<Vec2<double>> support_force; // per support: force on the body, N
  std::vector<Vec2<double>> support_point; // where it acts, world
};

struct SimStats {
  long steps = 0, residual_evals = 0, jacobian_evals = 0, nonlinear_iters = 0, error_test_fails = 0;
  double wall_time_s = 0;
};

struct SimResult {
  std::vector<SimFrame> frames;  // at the requested output times (up to the failure, if any), plus every
                                 // internal step with record_steps (is_output false)
  SimStats stats;
  bool ok = true;
  double failed_at = 0;
  std::string message;
};

/// Integrates from `initial` (positions and velocities; accelerations and multipliers are made
/// consistent by one direct linear solve) through the output times (the first equal to the start
/// time). At the output times the recorded multipliers and accelerations are solved exactly.
/// Never throws for a solver failure: the result says where and why, with the frames before it.
SimResult simulate(const DaeModel& model, const std::vector<BodyState>& initial, const std::vector<double>& t_out,
                   const SimOptions& opt = {});

/// World position of a body-frame point (COM origin).
inline Vec2<double> bodyPoint(const BodyState& s, const Vec2<double>& p) {
  const double c = std::cos(s.th), sn = std::sin(s.th);
  return s.c + Vec2<double>(c * p.x() - sn * p.y(), sn * p.x() + c * p.y());
}

}  // namespace hexo
