// Motion fitted to the model: the stage between reading a gait and the recursion
// (docs/motion_fit.md).
//
// Recorded joint angles seldom fit the model's segments: with subject01's angles on Table 2's
// shorter legs the loaded feet sink or float by centimetres and slide, and the base accelerations
// that follow are not a body's. This stage changes the motion as little as it can so that every
// loaded foot rolls on the ground without sinking or sliding and every swing foot clears it:
//
//   minimise   sum_k sum_c (delta_c(t_k) / sigma_c)^2 / n  +  sum_k sum_c (delta_c''(t_k) / sigma''_c)^2 / n
//            + sum_{stance k, foot point j} w_j(k) [ (h_j(t_k) / tol)^2 + ((x_j(t_k) - A_j + b (t_k - t_A)) / tol)^2 ]
//            + sum_{every k, point j with h_j < 0} (h_j(t_k) / tol)^2
//            + sum_{swing k, point j with h_j < c sin^2(pi u)} ((h_j(t_k) - c sin^2(pi u)) / sigma_clearance)^2
//
// over smooth corrections delta_c(t) of the seven angles (pitch and the six joints: uniform quintic
// B-splines, periodic for a periodic gait), the base path (a spline of its own when not recorded;
// a correction of the recorded one otherwise), one anchor A_j per contact point and stance, and,
// with a recorded base path, the speed b of a treadmill's belt. h_j and x_j are the height and
// forward position of the bottom of contact sphere j; w_j = exp(-(h_j - h_min)/eps) hands the load
// from heel to toe as the foot rolls (eps: GaitOptions::rolling_blend), so a flat foot keeps both
// on the ground (the weights from the recorded angles, kept through the fit); u is a swinging foot's
// fraction of its swing, so that it clears the ground by c at mid-swing
// (MotionFitOptions::swing_clearance). Gauss-Newton; the contact rows are nearly hard constraints
// (tol 1 mm). The fit also has dynamic rows (the centre of pressure, the horizontal force, the
// vertical force's rate: docs/motion_fit.md). This is the kinematic half of what OpenSim's residual
// reduction does (Delp et al. 2007, IEEE TBME 54:1940; Hicks et al. 2015, J Biomech Eng 137:020905,
// "the model's feet should neither penetrate nor slide"), done for contact geometry.
#pragma once

#include <hexo/system.hpp>

#include <Eigen/Core>

#include <array>
#include <atomic>
#include <exception>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

namespace hexo {

/// The most knot intervals the fit takes: 1 250, 50 s at the default spacing (11 300 unknowns).
/// Its normal equations are stored by their B-spline structure (src/motion_fit.cpp, Normal), so
/// their memory grows linearly with the knots, about 90 KB a knot with the factorisation (the
/// samples' own memory is apart: docs/performance.md, "Memory"); the bound keeps a fit within
/// about a minute of CPU (docs/performance.md).
inline constexpr int kMaxFitKnots = 1250;

/// The virtual pivot point's height above the centre of mass where nothing places it (Maus et al.
/// 2010 report 0.1-0.3 m in walking), m: the motion fit's rows aim there, and an InverseDynamics built
/// without a gait (include/hexo/inverse_dynamics.hpp).
inline constexpr double kLiteraturePivotHeight = 0.2;
/// The heights above the centre of mass a walking wearer's pivot point can have, with a wide margin
/// around the literature's 0.1-0.3 m (m): an estimate outside them is not a walk's (inverse_dynamics.hpp,
/// resolvePivotHeights).
inline constexpr double kMinWalkingPivotHeight = 0, kMaxWalkingPivotHeight = 1;

struct MotionFitOptions {
  /// Auto: Full for a gait without a recorded base path, Off for one with it (measured: on the shared
  /// trial with the subject's own model the recorded path and angles already sit on the ground to a
  /// few mm, and fitting them to the model's two-point feet moved the ankles by 5 deg and halved the
  /// moments' correlation with OpenSim's; docs/motion_fit.md). Contact: the contact rows only.
  enum class Mode { Auto, Full, Contact, Off };
  Mode mode = Mode::Auto;
  double knot_spacing = 0.04;                  // s: B-spline knots of the corrections (about 12 Hz of bandwidth)
  double sigma_angle = 2.0 * kDeg2Rad;         // rad: how far an angle may move, the prior's scale
  double sigma_angle_acc = 20.0;               // rad/s^2: the scale of a correction's acceleration
  double sigma_base = 0.02;                    // m: a recorded base path's correction scale
  double sigma_base_acc = 2.0;                 // m/s^2: the scale of the base's (correction's) acceleration
  double tol = 1e-3;                           // m: the contact rows' scale (loaded feet end within about half of it of the
                                               // ground); 0.1 mm held them to 0.03 mm but bent the motion's dynamics for it (the
                                               // hips' r against OpenSim's 0.07 lower; docs/motion_fit.md, "The contact rows' scale")
  double swing_clearance = 0.010;              // m: a swinging foot's points stay c sin^2(pi u) above the ground, u the fraction
                                               // of its swing: nothing at toe-off and heel strike, c at mid-swing, near walking
                                               // adults' minimum toe clearance (about 13 mm young, 11 mm elderly, Winter 1991;
                                               // 11.1 +- 5.7 mm, Schulz 2011, J Biomech 44:1277). 0: only above the ground, where
                                               // the default gait's toe touched it at mid-swing (docs/motion_fit.md, "Swing clearance")
  double sigma_clearance = 0.01;               // m: how far a swinging point may sit below that profile, the clearance rows'
                                               // scale (the ground itself stays a constraint, at tol); near walking's spread of
                                               // the minimum toe clearance (+-5.7 mm, Schulz 2011)
  double blend = 0.005;                        // m: heel-toe hand-over height scale (w_j)
  double sigma_cop = 0.01;                     // m: how far the centre of pressure that the motion implies may sit from the
                                               // loaded feet's rolling point, which walks from heel to toe over the stance
                                               // (0: no such row)
  double sigma_force = 0.005;                  // of body weight: how far the horizontal ground force may be from the
                                               // line toward the virtual pivot point (0: no such row)
  double sigma_force_rate = 2.0;               // of body weight per second: how fast the total vertical ground force the
                                               // motion implies may change between dynamic samples of a knot interval
                                               // (0: no such row; docs/motion_fit.md, "The vertical force's rate")
  double pivot_height = kLiteraturePivotHeight;  // m: the virtual pivot point above the centre of mass (Maus et al. 2010)
  int max_iterations = 60;
  double gain_tol = 1e-5;                      // the fit has converged when a full Gauss-Newton step lowers the cost by less
                                               // than this fraction (1e-6 until 2026-12-24: one iteration more for a
                                               // cost 1e-7 lower; docs/motion_fit.md, "Convergence")
  bool banded_solve = true;                    // a periodic gait's normal equations by their band and border; false: a dense
                                               // Cholesky, the same solve with more arithmetic (a test compares the two)
  int threads = 2;                             // the rows of each iteration made on this many threads (1 or 2: the samples'
                                               // two halves; the same bits either way, docs/motion_fit.md, "Two threads")
};

/// What the fit changed and how well the result sits on the ground, measured on the fitted motion.
struct MotionFitReport {
  bool applied = false;
  int iterations = 0;
  bool converged = false;
  int points = 0;                 // the times the fit's rows were made at: the samples, or for a coarse recording a grid that holds
                                  // them and its splines between them (GaitOptions::fit_grid_per_knot)
  int threads = 1;                // 2: its second halves were offered to the process's side thread (MotionFitOptions::threads,
                                  // when it could use them; a busy side thread leaves them to the fit's own), else 1
  double cost = 0;                // the fit's final cost (its squared residuals' sum, dimensionless)
  std::array<double, 7> rms_change{}, max_change{};  // rad, per kAngleNames (gait.hpp): pitch, then the joints
  double rms_base_change = 0, max_base_change = 0;           // m, recorded base path only
  double max_stance_height = 0;   // m: the largest |height| of a loaded foot's lowest point
  double max_penetration = 0;     // m: the deepest any contact point goes below the ground
  double max_slide = 0;           // m: the largest forward travel of a contact point while it is on the ground (belt removed)
  double min_swing_clearance = std::numeric_limits<double>::quiet_NaN();  // m: the lowest a swinging foot's contact point comes in the
                                  // middle half of its swing (where walking's minimum toe clearance falls); NaN: no complete swing
  double belt_speed = 0;          // m/s: the ground's speed under a recorded base path (treadmill), 0 otherwise
  std::string message;            // why the fit was not applied, if it was not
};

/// The recorded motion as the fit sees it: the seven angles at the samples with their time
/// derivatives, and the base path (recorded, or a first estimate).
struct MotionFitInput {
  std::vector<double> t;                 // (n)
  double period = 0;                     // s, > 0 for a periodic gait (t uniform over one period)
  Eigen::MatrixXd q, qd, qdd;            // (n x 9) coordinates [x, y, pitch, joints], their rates and accelerations (or `recorded`)
  bool base_recorded = false;            // q's base columns are a recording (corrected, with a belt speed) or an estimate (free)
  std::vector<std::array<bool, 2>> contact;  // (n) [right, left] loaded
  /// When q, qd and qdd have 0 rows: sample k's q, qd and qdd (9 each), so that a long recording's
  /// motion is evaluated from what it is computed from rather than stored (docs/performance.md, "Memory").
  std::function<void(int k, double* q, double* qd, double* qdd)> recorded = {};
  /// `recorded` may be called from two threads at once (gaitKinematics' is: it evaluates without
  /// state), so that a recording beyond the fit's table (5 000 samples) keeps its two threads.
  bool recorded_concurrent = false;
};

/// The fitted corrections: delta(t) of each of the 9 coordinates, a function of time (for the exo's
/// delayed angles), and the base's forward speed term of a periodic gait.
class MotionCorrection {
 public:
  MotionCorrection() = default;
  /// `free_base`: the base path is the correction itself (not recorded); `speed` (with has_speed) its
  /// forward speed term of a periodic gait, x = speed (t - t0) + delta_x(t).
  MotionCorrection(double t0, double span, int segments, bool periodic, Eigen::MatrixXd ctrl, bool free_base = false,
                   bool has_speed = false, double speed = 0);
  /// delta_c(t) and its first two time derivatives for coordinate c.
  void eval3(int c, double t, double& y, double& yd, double& ydd) const;
  /// The same for all 9 coordinates at once (the same numbers, one evaluation of the basis).
  void eval3(double t, double* y, double* yd, double* ydd) const;
  /// The fitted coordinates at time t from the recorded ones there (q, qd, qdd of the 9, changed in
  /// place): recorded + delta, a free base path delta itself with the speed term. At a sample t_k
  /// this is, to the bit, what MotionFitResult::q holds there.
  void apply(double t, double* q, double* qd, double* qdd) const;
  bool empty() const { return ctrl_.size() == 0; }

 private:
  double t0_ = 0, h_ = 1;
  int segments_ = 0;
  bool periodic_ = false, free_base_ = false, has_speed_ = false;
  double speed_ = 0;
  Eigen::MatrixXd ctrl_;  // (control points x 9)
};

struct MotionFitResult {
  Eigen::MatrixXd q, qd, qdd;  // (n x 9) the fitted motion; 0 rows when the input came through MotionFitInput::recorded
                               // (the fitted motion is then correction.apply() of it)
  MotionCorrection correction; // fitted q = recorded q + correction (free base: the correction is the base path itself)
  double speed = 0;            // m/s: periodic gait with a free base, the forward speed (x = speed t + periodic part)
  MotionFitReport report;
};

/// Fits the motion (see the top of this file). Throws InputError when the recording cannot be fitted
/// (no loaded foot in a sample, too few samples per knot).
MotionFitResult fitMotion(const System& sys, const MotionFitInput& in, const MotionFitOptions& opt = {});

/// Everything a motion fit reads, as numbers: the options (but `threads`, which give the same bits),
/// the wearer's model (gravity, each body's recursion numbers and contact points, the segments), and
/// the input (times, period, contacts, the recorded motion at every sample). Two fits whose keys are
/// the same bits are the same fit.
std::vector<double> fitInputKey(const System& sys, const MotionFitInput& in, const MotionFitOptions& opt);

/// One motion fit shared by callers whose fits have the same inputs, such as `hexo sweep`'s cases
/// that differ only in the exo (GaitOptions::shared_fit): the first caller fits, the others (on any
/// thread) wait for it and take its result, or its error. Each caller gives its fit's key
/// (fitInputKey): one whose key is not the first caller's, bit for bit, gets a fit of its own (its
/// `fit` called for it), so a wrong guess of which runs share a fit costs time, never a result.
class SharedFit {
 public:
  MotionFitResult get(const std::vector<double>& key, const std::function<MotionFitResult()>& fit);
  /// How many callers had another key than the first one's (and fitted their own).
  int misses() const { return misses_.load(); }

 private:
  std::once_flag once_;
  std::vector<double> key_;
  MotionFitResult result_;
  std::exception_ptr error_;
  std::atomic<int> misses_{0};
};

/// How well a motion sits on the ground: the report's contact figures for the wearer's feet, from
/// forward kinematics of q alone (used on the fitted motion and, for comparison, on an unfitted one).
/// `period` > 0 unrolls a periodic gait's stance over the cycle's end, moving the base by `speed` x period.
void measureContact(const System& sys, const std::vector<double>& t, const Eigen::MatrixXd& q,
                    const std::vector<std::array<bool, 2>>& contact, double period, double speed, double belt_speed,
                    MotionFitReport& report);

}  // namespace hexo
