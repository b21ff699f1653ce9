// Gait input: joint-angle trajectories, their smooth derivatives, gait events, and the
// reconstruction of where the body is in space (docs/inverse_dynamics.md).
#pragma once

#include <hexo/motion_fit.hpp>
#include <hexo/signal.hpp>
#include <hexo/system.hpp>

#include <Eigen/Core>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace hexo {

/// The seven angle channels of a 7-link gait, in this order, in radians, OpenSim's signs:
/// upper-body pitch (+ = leaning back), hip_r (+ = flexion), knee_r (+ = extension),
/// ankle_r (+ = dorsiflexion), hip_l, knee_l, ankle_l.
inline constexpr int kNumAngles = 7;
inline constexpr std::array<const char*, kNumAngles> kAngleNames = {"pitch", "hip_r", "knee_r", "ankle_r",
                                                                   "hip_l", "knee_l", "ankle_l"};

/// Foot contact intervals as phase fractions of the cycle (periodic gaits) or times (s).
struct GaitEvents {
  double hs_r = 0, to_r = 0, hs_l = 0, to_l = 0;
};

/// Gait events given by the user (`hexo id --events`): each foot's heel strikes and toe-offs, in
/// seconds of the recording's time. Index: [right strike, right off, left strike, left off].
struct EventTimes {
  std::array<std::vector<double>, 4> times;
  bool empty() const { return times[0].empty() && times[1].empty() && times[2].empty() && times[3].empty(); }
};

/// Sampled joint angles of the human.
struct Gait {
  std::string name;
  std::vector<double> t;            // (n) sample times, s, strictly increasing
  Eigen::MatrixXd angles;           // (n x 7) rad, columns as kAngleNames
  std::vector<double> lumbar;       // (n) rad, the torso's angle to the pelvis (OpenSim lumbar_extension), or empty
  bool periodic = false;            // angles at t[n-1] + dt equal those at t[0] (one full cycle, last sample excluded)
  double period = 0;                // s, for periodic gaits
  bool has_events = false;          // events known (phase fractions when periodic); otherwise detected from kinematics
  GaitEvents events;
  std::vector<std::array<bool, 2>> contact;  // per-sample [right, left] contacts (e.g. from force plates); empty: events or heights
  EventTimes event_times;           // the events given as times (hexo id --events), which `contact` then holds at the samples:
                                    // the motion fit's grid between coarse samples takes them exactly (gaitKinematics)
  bool pelvis_translation = false;  // an OpenSim file with pelvis_tx and pelvis_ty (used as the base path with a pelvis-to-hip offset)
  bool has_base = false;            // measured base path: the upper body's frame origin (the hip axis), world
  Eigen::MatrixXd base;             // (n x 2) x, y in m, when has_base; otherwise rebuilt from the feet rolling
};

/// The shipped default gait: one real cycle of OpenSim's subject01 (right heel strike to right
/// heel strike, T = 1.235 s) as 6-harmonic Fourier series (angles in degrees), the left leg
/// half a cycle later, pitch = pelvis tilt about its mean, made half-cycle periodic (its even
/// harmonics: the gait is symmetric). Events from the force plates (20 N):
/// right toe-off 64 %, left heel strike 50 %, left toe-off 14 %.
struct DefaultGaitSeries {
  static constexpr double period = 1.235;
  static const Fourier6& hip();
  static const Fourier6& knee();
  static const Fourier6& ankle();
  static const Fourier6& pelvisTilt();
};
Gait defaultGait(int samples_per_cycle = 1000);

/// Which column of a recording holds which angle, for files whose names differ from hexo's or
/// OpenSim's (docs/inverse_dynamics.md, "Recordings"). Angles left empty keep the format's own
/// names. `sign` -1 flips an angle into hexo's (OpenSim's) convention. The unit of the mapped
/// columns: `unit`, else a .mot/.sto file's inDegrees header, else a `_deg`/`_rad` suffix of the
/// column's name; a CSV column with none of those is an error.
/// Index of the optional lumbar angle in a ColumnMap (after the seven of kAngleNames).
inline constexpr int kLumbar = kNumAngles;
struct ColumnMap {
  enum class Unit { Auto, Deg, Rad };
  std::string time;                              // the time column (s); empty: "time"
  std::array<std::string, kNumAngles + 1> column;  // per angle of kAngleNames, then lumbar; empty: the format's name
  std::array<double, kNumAngles + 1> sign{1, 1, 1, 1, 1, 1, 1, 1};
  Unit unit = Unit::Auto;
  bool empty() const;
};
/// Parses mapping specs "ANGLE=COLUMN" or "ANGLE=-COLUMN" (ANGLE one of kAngleNames or lumbar; the minus
/// flips the sign), as given to `--column`. Throws InputError naming the spec and what was expected.
ColumnMap parseColumnMap(const std::vector<std::string>& specs, const std::string& unit = "auto",
                         const std::string& time_column = "");

/// Reads a gait CSV: a header row with `time` (s) and the seven angle columns named as in
/// kAngleNames, with a unit suffix `_deg` or `_rad` (e.g. `hip_r_deg`), optionally `base_x_m` and
/// `base_y_m` (a measured path of the hip axis) and `lumbar_deg` or `lumbar_rad` (the torso's
/// angle to the pelvis); extra columns are ignored.
/// Throws InputError naming the file, the row and the column on bad input.
Gait readGaitCsv(const std::string& path, const ColumnMap& map = {});
struct CsvTable;
struct StorageTable;
Gait gaitFromCsv(const CsvTable& table, const ColumnMap& map = {});  // the same from a parsed table

/// Contact state of one sample.
struct SupportState {
  std::array<bool, 2> contact{true, false};  // [right, left] foot loaded
  int trailing = -1;       // in double support: the foot that lifts off next (0 right, 1 left)
  double ds_fraction = 0;  // in double support: (t - heel strike) / double-support duration, in [0, 1)
  bool doubleSupport() const { return contact[0] && contact[1]; }
};

/// Parses "right_strike=T1,T2,..." (right_off, left_strike, left_off likewise; T in s, or "P%" of the
/// recording's span from `t0` over `span` s). Throws InputError naming the spec and what was expected.
void parseEventSpec(const std::string& spec, double t0, double span, EventTimes& out);
/// Foot contacts at the times t from the events: a foot is loaded from a strike to its next
/// toe-off; before its first event it is loaded if that event is a toe-off. A periodic gait's
/// events wrap around the period. Throws InputError when a foot has no event, or strikes and
/// toe-offs do not alternate.
std::vector<std::array<bool, 2>> contactsFromEventTimes(const std::vector<double>& t, const EventTimes& e, double period = 0);
/// What contactsFromEventTimes assumes at a recording's ends, checked against the events themselves:
/// before a foot's first event it is taken as swinging (a strike comes first) or on the ground (a
/// toe-off), after its last one likewise. One warning per end where that lasts over 1.25 times the
/// longest complete swing (or stance) the events give either foot: an event missing at the edge
/// (a toe-off before the first strike, say) puts a loaded foot in the air. Nothing for a periodic
/// gait (its events wrap) or when the events hold no complete swing or stance to compare with.
std::vector<std::string> eventEdgeWarnings(const std::vector<double>& t, const EventTimes& e, double period = 0);

/// Support state of every sample from per-sample contact flags [right, left]: double support,
/// the trailing foot (the one off the ground once double support ends) and the fraction of
/// double support elapsed. `period` > 0 wraps a periodic gait.
std::vector<SupportState> supportStates(const std::vector<double>& t, const std::vector<std::array<bool, 2>>& contact,
                                        double period);

/// Reads an OpenSim motion file (.mot/.sto) of a planar gait model (OpenSim's Gait10dof names:
/// pelvis_tilt, hip_flexion_r, knee_angle_r, ankle_angle_r and the _l ones; degrees or radians per
/// its inDegrees header). pitch = pelvis_tilt. With `pelvis_to_hip` (the hip axis in the pelvis
/// frame, m), the base path is the measured one: hip = (pelvis_tx, pelvis_ty) + R(tilt) pelvis_to_hip.
Gait readGaitMot(const std::string& path, const Vec2<double>* pelvis_to_hip = nullptr, const ColumnMap& map = {});
Gait gaitFromStorage(const StorageTable& table, const Vec2<double>* pelvis_to_hip = nullptr, const ColumnMap& map = {});

/// readGaitCsv or readGaitMot by the file's extension.
Gait readGait(const std::string& path, const Vec2<double>* pelvis_to_hip = nullptr, const ColumnMap& map = {});

/// Smooth trajectories of both models' 9 generalized coordinates (x, y, pitch, 6 joints) with
/// velocities and accelerations at the samples, and each foot's contact state.
struct GaitOptions {
  double exo_delay = 0.010;         // s: the exo's joint angles are the human's this long ago
  double contact_height = 0.010;    // m: a foot is loaded when its lowest point is this close to the ground (detected events)
  bool positions_fallback = true;   // detected events: from the feet's positions relative to the hip where the heights' are
                                    // not walking's (src/gait.cpp, detectedContacts); false: the heights' only (--contact-height given)
  double min_contact_time = 0.050;  // s: shorter detected contacts are a swing foot passing close to the ground, dropped
  double base_cutoff = 6.0;         // Hz: low-pass of the reconstructed base path (non-periodic gaits)
  double rolling_blend = 0.005;     // m: height scale of the smooth hand-over between contact points
  double input_cutoff = 0;          // Hz: zero-lag Butterworth low-pass of recorded angles and base path (0: none;
                                    // OpenSim's ID uses 6 Hz, 3rd order, padded by half the signal)
  int input_order = 3;
  MotionFitOptions fit;             // the motion fitted to the model's feet and the ground (mode Auto by default)
  int fit_grid_per_knot = 2;        // the motion fit runs on at least this many points per knot interval of its corrections
                                    // (MotionFitOptions::knot_spacing): a coarser recording is fitted on its splines between
                                    // its samples as well (0: on the samples alone; docs/motion_fit.md, "Coarse samples")
  bool stored = true;               // false: GaitKinematics keeps what its coordinates are computed from, not every
                                    // sample's (GaitKinematics::source; a long recording's memory)
  int threads = 2;                  // stored: the tables' two halves filled on this many threads (1 or 2; the same bits)
  // the motion fit taken from (or made once into) this, for callers that know their fits' inputs to be the
  // same (hexo sweep's cases that differ only in the exo); null: fitted here
  std::shared_ptr<SharedFit> shared_fit;
};

/// What a gait's coordinates are computed from (src/gait.cpp): the angle splines, the base path,
/// the motion fit's correction, the exo's delay.
class KinematicsSource;

struct GaitKinematics {
  std::vector<double> t;                    // (n)
  Eigen::MatrixXd q_h, qd_h, qdd_h;         // (n x 9) human coordinates (0 rows when not stored(), see source)
  Eigen::MatrixXd q_e, qd_e, qdd_e;         // (n x 9) exo coordinates (likewise)
  Eigen::MatrixXd lumbar;                   // (n x 3) lumbar angle, rate, acceleration (rad, rad/s, rad/s^2); 0 rows if not recorded
                                            // (or not stored())
  std::vector<SupportState> support;        // (n) foot contacts, double-support hand-over
  double speed = 0;                         // m/s, mean forward speed of the base
  double period = 0;                        // s, 0 if not periodic
  MotionFitReport fit;                      // what fitting the motion to the model changed (fit.applied false: not fitted)
  // how the contacts of a recording without events were found: not (events, plates), from the feet's
  // heights, or from the feet's positions relative to the hip (Zeni et al. 2008) where the heights'
  // were not walking's (src/gait.cpp, detectedContacts)
  enum class Detection { None, Heights, FootPositions };
  Detection events_detected_by = Detection::None;
  // the events given as times (Gait::event_times, hexo id --events), which the contacts then are; empty
  // otherwise: a given strike starts a cycle at its sample, the first one too
  EventTimes event_times;
  /// Set by gaitKinematics with GaitOptions::stored false: the tables of coordinates above are then
  /// empty and every sample is evaluated, when it is asked for, from what it is computed from (a
  /// few numbers per sample instead of 54; docs/performance.md, "Memory"). sample() and rows() give
  /// the same numbers either way, to the bit.
  std::shared_ptr<const KinematicsSource> source;
  bool stored() const { return !source; }
  bool hasLumbar() const;
  /// Sample k's q_h, qd_h, qdd_h, q_e, qd_e, qdd_e (in that order; each sized 9 beforehand, so
  /// that nothing is allocated) and its lumbar angle, rate and acceleration (zero if not recorded).
  void sample(size_t k, std::array<VecX<double>, 6>& rows, Vec3<double>& lumbar) const;
  /// The samples [first, first + count) as a kinematics of their own with its coordinates stored
  /// (not periodic unless they are all of them); `out`'s storage is reused.
  void rows(size_t first, size_t count, GaitKinematics& out) const;
};

/// The samples [first, last] of one gait cycle of a foot (0 right, 1 left): from its first heel
/// strike (contact begins) to its next one. Throws InputError if the recording holds no complete cycle.
struct SampleRange {
  size_t first = 0, last = 0;
};
SampleRange gaitCycle(const GaitKinematics& kin, int side);
/// Every complete cycle of a foot, in time order (the first is gaitCycle's); empty if there is none.
/// Throws InputError for a periodic gait (it is one cycle already).
std::vector<SampleRange> gaitCycles(const GaitKinematics& kin, int side);
/// The given samples of a kinematics (in order), as a kinematics of their own (stored): for pictures
/// of a long recording, every m-th sample. Periodic stays periodic when every sample is kept.
GaitKinematics pickRows(const GaitKinematics& kin, const std::vector<size_t>& rows);
/// The samples [first, last] of a recording's kinematics, as a kinematics of their own (not periodic).
GaitKinematics sliceKinematics(const GaitKinematics& kin, SampleRange rows);
/// How fast the loaded foot moves forward in the world in single support (m/s): the median over the
/// single-support samples of its lowest contact point's forward velocity. About 0 over ground, where
/// a stance foot stands still; minus the belt's speed on a treadmill, whose recorded pelvis path
/// stays in place while the feet are carried back. NaN when no sample is in single support.
double stanceFootSpeed(const System& sys, const GaitKinematics& kin);

/// Splines the angles (periodic cubic splines for a periodic gait, not-a-knot otherwise),
/// reconstructs the base path from the stance foot rolling on the ground, applies the exo
/// delay, and marks foot contacts (from the events, or from the feet's heights). With
/// opt.stored false the coordinates are not tabulated (GaitKinematics::source).
GaitKinematics gaitKinematics(const System& sys, const Gait& gait, const GaitOptions& opt = {});

}  // namespace hexo
