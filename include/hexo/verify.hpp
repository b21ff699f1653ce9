// The forward verifier (docs/verifier.md): the paper's ADAMS check, on SUNDIALS IDA.
//
//  1. reference: the DAE of human + exo with every joint and both upper-body pitches
//     motion-driven by the gait; the bases' positions and the contact forces come out of the
//     contact model; the pitch constraints' moments, and a spring-damper pulling each base toward
//     the kinematic base path, are the residual support (like OpenSim's pelvis residuals);
//  2. Newton-Euler (rnea) on the reference motion with the DAE's contact, strap and support
//     forces; its joint torques must equal the torques the DAE's motion constraints needed;
//  3. replay: hips and knees driven by the Newton-Euler torques through cubic splines, ankles by
//     their reference angles, no feedback on any joint; the residual support is the reference's
//     own elements (the pitch motions and the base spring-dampers: by default), or what they
//     applied in the reference as functions of time (ReplaySupport::Recorded, open loop); the hip
//     and knee angles are compared with the reference, and what the support applied with the
//     reference's.
#pragma once

#include <hexo/dae.hpp>
#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/io.hpp>
#include <hexo/system.hpp>

#include <array>
#include <limits>
#include <string>
#include <vector>

namespace hexo {

/// How the reference's residual support acts in the replay (docs/verifier.md).
enum class ReplaySupport {
  Same,     // the same elements as in the reference: each upper body's pitch follows its reference (a
            // motion, like the ankles'), each base's spring-damper pulls toward the same kinematic path.
            // With the right torques they apply what they applied in the reference; the replay
            // reports how far they departed from that (VerifyResult::support_change_*)
  Recorded  // the moments and forces they applied in the reference, as functions of time (open loop)
};

struct VerifyOptions {
  ContactParams contact;
  SimOptions sim;
  // residual support of the reference's bases (docs/verifier.md): a spring-damper from each upper
  // body's origin to the kinematic base path, with natural frequency support_omega (rad/s) and
  // damping ratio support_zeta for that model's total mass; 0 turns it off
  double support_omega = 10.0, support_zeta = 1.0;
  // deliberate errors, to show that the check can fail
  double torque_scale = 1.0;          // replayed torques = scale x Newton-Euler torques
  bool id_straps = true;              // false: the Newton-Euler torques leave the strap forces out
  std::string id_mass_link;           // a link whose mass (and inertia) the Newton-Euler model gets wrong
  double id_mass_factor = 1.0;
  // which hip/knee joints the replay drives by torque ([human, exo] x [hip_r, knee_r, hip_l, knee_l]);
  // the others keep following their reference angle
  std::array<std::array<bool, 4>, 2> replay_torque{{{true, true, true, true}, {true, true, true, true}}};
  ReplaySupport replay_support = ReplaySupport::Same;
  // verifyTorques: the placed motion slips at the velocity its friction needs (false: sink only, for
  // tests that compare the DAE with the recursion on the same motion)
  bool placement_slip = true;
  // verifyTorques: the reference and the replay, which are independent, on two threads (the same
  // results as one after the other; false: one thread, as a sweep's cases that fill the cores run)
  bool parallel = true;
};

/// A replay whose residual support departs from what it applied in the reference by more than this
/// fraction of its peak had the support correct it. Measured (docs/verifier.md): with the right
/// torques 3e-5 to 0.009 over the solver settings, the real cycles and 100 to 1000 samples, 0.017
/// at 60 samples; with an exo link's mass 10 % off in the exo replay, whose angles stay within the
/// bands, 0.066 to 0.24.
inline constexpr double kSupportCorrectedFraction = 0.05;

/// The paper's bands (Zhang et al. 2019, fig. 7), degrees.
inline constexpr double kPaperHipBand[2] = {-0.5, 1.5};
inline constexpr double kPaperKneeBand[2] = {-2.5, 2.5};

struct AngleError {
  double min = 0, max = 0, rms = 0;  // deg, replay - reference
};

/// Joints compared: hip_r, knee_r, hip_l, knee_l of [human, exo].
inline constexpr std::array<const char*, 4> kVerifiedJoints = {"hip_r", "knee_r", "hip_l", "knee_l"};
inline constexpr std::array<int, 4> kVerifiedCoords = {kHipR, kKneeR, kHipL, kKneeL};

// ---------------------------------------------------------------------------------------------
// Replaying the torques of the inverse dynamics (one motion, one set of torques).
//
//  reference: the motion the inverse dynamics ran on (the fitted, contact-consistent kinematics);
//  replay:    the DAE of human + exo with the hips and knees torque-driven by the inverse dynamics'
//             torques (the paper's cubic spline), the ankles motion-driven by their angles, Table 3's
//             contact, the straps as springs; each upper body held by residual support elements
//             (its pitch follows the reference, its base is pulled toward the reference path by a
//             spring-damper), whose forces are the replay's residuals, judged against OpenSim's
//             guidance (peak force 20 N, moment 75 N m) like its pelvis residuals.

/// The joint torques to replay and the ground reactions the inverse dynamics assumed, per sample.
struct ReplayTorques {
  std::vector<double> t;                  // s, the reference's samples
  std::array<Eigen::MatrixXd, 2> tau;     // [human, exo] (n x 6): hip_r, knee_r, ankle_r, hip_l, knee_l, ankle_l, N m
  std::array<Eigen::MatrixXd, 2> ground;  // [human, exo] (n x 6): right Fx, Fy (N), cop_x (m), left Fx, Fy, cop_x; an unloaded foot 0
};
/// The torques and ground reactions of an inverse-dynamics run.
ReplayTorques replayTorques(const IdResult& id);
/// The same from an id.csv's columns (readIdCsv) at the motion's times t (each must be a row's time,
/// to 1e-6 s: the file comes from hexo id on the same gait, --samples and --cycle). Throws InputError
/// naming the file and the missing column or time.
ReplayTorques replayTorques(const CsvTable& table, const std::vector<double>& t);

/// OpenSim's guidance for residual actuators (peak force 10-20 N, moment 75 N m; its user guide,
/// "Simulation with OpenSim: best practices"): the upper ends.
inline constexpr double kGuidanceResidualForce = 20.0, kGuidanceResidualMoment = 75.0;

/// What held one model's upper body in a run (its residual support).
struct ResidualSupportStats {
  double peak_force = 0, rms_force = 0;    // N, |[Fx, Fy]| of the base support
  double peak_moment = 0, rms_moment = 0;  // N m, pitch
  bool within_guidance() const { return peak_force <= kGuidanceResidualForce && peak_moment <= kGuidanceResidualMoment; }
};
/// [human, exo] over the frames [first, last) of a run of daeModel's layout (its output frames
/// only: a run with SimOptions::record_steps also holds its solver's steps).
std::array<ResidualSupportStats, 2> supportStats(const SimResult& sim, int first, int last);

struct VerifyResult {
  std::vector<double> t;
  // reference (motion-driven DAE)
  SimResult reference;
  Eigen::MatrixXd ref_q_h, ref_q_e;            // (n x 9) coordinates of the reference motion
  Eigen::MatrixXd tau_dae_h, tau_dae_e;        // (n x 6) torques the motion constraints needed, N m
  Eigen::MatrixXd tau_ne_h, tau_ne_e;          // (n x 6) Newton-Euler torques on the reference, N m
  Eigen::MatrixXd support_moment;              // (n x 2) residual pitch support [human, exo], N m
  Eigen::MatrixXd support_force;               // (n x 4) residual base support [human Fx, Fy, exo Fx, Fy], N
  double ne_vs_dae_max_abs_diff = 0;           // N m, over all output samples and joints
  double ne_base_residual_max = 0;             // N / N m at the output samples: what the DAE's forces leave unbalanced in rnea
  // replay (torque-driven DAE)
  SimResult replay;                            // its frames keep IDA's multipliers and accelerations (SimOptions::exact_outputs false)
  Eigen::MatrixXd sim_q_h, sim_q_e;            // (m x 9), m <= n (fewer when the replay failed)
  std::array<std::array<AngleError, 4>, 2> error;  // [human, exo][hip_r, knee_r, hip_l, knee_l]
  // how far the residual support in the replay departed from what it applied in the reference, at
  // the output samples, over both models (0 with ReplaySupport::Recorded): what it corrected
  double support_change_moment = 0;            // N m, pitch moments
  double support_change_force = 0;             // N, base forces
  double support_change_relative = 0;          // the largest of those per model over that model's peak in the reference
  bool support_corrected = false;              // support_change_relative > kSupportCorrectedFraction: the torques alone did not reproduce the motion
  bool within_paper_bands = false;
  double max_abs_error_deg = 0;
  double first_outside_bands_s = std::numeric_limits<double>::quiet_NaN();  // when a hip or knee error first left the paper's bands (NaN: never)
  // verifyTorques only (given_torques): the reference is the given motion placed on the compliant
  // ground; tau_ne_* are the given torques, tau_dae_* what the contact model needs along it
  bool given_torques = false;
  std::array<std::array<double, kNumCoords>, 2> placement_change_max{};  // [human, exo] per coordinate: largest |placed - given|, m or rad
  std::array<double, 2> placement_advance_speed{};  // [human, exo] m/s: the placement's mean forward speed (a treadmill's belt: the stance feet's own speed)
  std::array<std::array<double, 2>, 2> ground_diff_peak{}, ground_diff_rms{};  // [human, exo][right, left]: |reference's - given| ground force, N
  // [human, exo][kDoubleSupport, kStanceLeg, kSwingLeg]: RMS of given - needed over the hips and knees
  // of both legs in double support, of the loaded leg in single support and of the swinging leg, N m:
  // what a tracking term of infinite gain would add there (docs/verifier.md)
  std::array<std::array<double, 3>, 2> torque_diff_rms{};
  static constexpr int kDoubleSupport = 0, kStanceLeg = 1, kSwingLeg = 2;
  std::array<ResidualSupportStats, 2> reference_support, replay_support;  // what held each upper body in the reference and the replay
  bool within_guidance = false;  // the replay's residual support within OpenSim's guidance for both models
  bool ok() const { return reference.ok && replay.ok; }
};

/// Builds the DAE of a System: human bodies 0..6, exo bodies 7..13, joints in the models' order
/// (human 6, then exo 6), angle drives on the two upper bodies, one spring per strap.
DaeModel daeModel(const System& sys, const ContactParams& contact);

/// The ground's forces on one frame of a daeModel(sys, ...) run, its contact points summed (ground
/// y = 0, so a force is [Ft, Fn] = [Fx, Fy]): per model [human, exo], and per foot [human r, human l,
/// exo r, exo l] with the centre of pressure x_cop = sum(Fn_i x_i) / sum(Fn_i) (0 for a foot with no
/// normal force).
struct FrameGround {
  std::array<Vec2<double>, 2> model{Vec2<double>::Zero(), Vec2<double>::Zero()};
  std::array<Vec2<double>, 4> foot{Vec2<double>::Zero(), Vec2<double>::Zero(), Vec2<double>::Zero(), Vec2<double>::Zero()};
  std::array<double, 4> cop_x{};
};
FrameGround frameGround(const System& sys, const SimFrame& f);

VerifyResult verify(const System& sys, const GaitKinematics& kin, const VerifyOptions& opt = {});

/// The replay's coordinates, hip and knee errors against the reference, their verdict against the
/// paper's bands and when they first left them (R.sim_q_*, R.error, R.max_abs_error_deg,
/// R.within_paper_bands, R.first_outside_bands_s), from R.replay and R.ref_q_*.
void compareReplay(const System& sys, VerifyResult& R);

/// Replays `torques` along the motion `kin` they were computed on (docs/verifier.md, "Replaying
/// hexo id's torques"):
///  1. the motion placed on the compliant ground: each model moved rigidly, sunk so that Table 3's
///     contact at the loaded feet carries the inverse dynamics' vertical reaction and slipping at
///     the velocity its friction law needs for their F_x / F_y; the joint angles unchanged; the
///     straps' rest offsets following the two models' different placements;
///  2. the reference: the DAE with every joint motion-driven along it (R.reference; its joint torques
///     R.tau_dae_* are what the contact model needs, against the given torques R.tau_ne_*);
///  3. the replay: hips and knees torque-driven by the given torques (cubic splines), ankles by their
///     angles, the straps as springs, each upper body held by the residual support (its pitch
///     following the motion, its base a spring-damper to the motion's path), reported against
///     OpenSim's guidance (R.replay_support, R.within_guidance).
/// VerifyOptions' Newton-Euler variants (id_straps, id_mass_*) and replay_support do not act here.
VerifyResult verifyTorques(const System& sys, const GaitKinematics& kin, const ReplayTorques& torques, const VerifyOptions& opt = {});

}  // namespace hexo
