// Physical bounds on what hexo reads (models, recordings, force plates) and on what it writes.
// A finite number far outside them is a unit mix-up, a corrupt file or a hostile one; inside them
// every computation stays finite. The same numbers are in docs/design.md ("Errors").
#pragma once

#include <hexo/gait.hpp>
#include <hexo/io.hpp>

#include <cstddef>
#include <string>

namespace hexo::bounds {

// --- models (URDF with hexo's elements) ---
inline constexpr double kMinLinkMass = 1e-3;    // kg, each link's <mass>
inline constexpr double kMaxLinkMass = 1000;    // kg
inline constexpr double kMinInertia = 1e-9;     // kg m^2, each principal moment of a link's <inertia>
inline constexpr double kMaxInertia = 1000;     // kg m^2
inline constexpr double kMaxLength = 10;        // m: every origin, centre of mass, contact and strap point, torso point
inline constexpr double kMaxContactRadius = 1;  // m, a contact sphere's radius
// strap stiffness: the forward model's consistent initial conditions are found up to about 2e7 N/m
// (5e7 failed at t = 0 on the default gait: the residual of the initial solve grows with k)
inline constexpr double kMaxStrapStiffness = 1e7;  // N/m, <hexo:strap stiffness> and --strap-stiffness
inline constexpr double kMaxStrapDamping = 1e6;    // N s/m, <hexo:strap damping> and --strap-damping
inline constexpr double kMaxTorsoMass = 1000;      // kg (and below the upper body's mass)
inline constexpr double kMaxTorsoInertia = 1000;   // kg m^2

inline constexpr size_t kMaxXmlDepth = 64;          // nesting of XML elements (the shipped models: 4)
inline constexpr size_t kMaxXmlElements = 1000000;  // XML elements in a model file

// --- recordings (gait files) ---
inline constexpr double kMaxAbsTime = 1e6;          // s, |time| (11.6 days)
inline constexpr double kMinSampleInterval = 1e-5;  // s, between two samples (100 kHz)
inline constexpr double kMaxBaseX = 1e5;            // m, |base_x_m|, |pelvis_tx| (100 km of walking)
inline constexpr double kMaxBaseY = 100;            // m, |base_y_m|, |pelvis_ty|

// --- force plates (OpenSim _grf.mot) ---
inline constexpr double kMaxPlateForce = 1e5;     // N, |ground_force_v*| (10 t)
inline constexpr double kMaxPlatePoint = 1e3;     // m, |ground_force_p*|
inline constexpr double kMaxPlateMoment = 1e5;    // N m, |ground_torque_*|
inline constexpr double kMinPlateVerticalForce = -50;  // N, ground_force_vy: a plate's zero drift is a few N (the shared trial's: >= 0)

// --- results (the last check before anything is written) ---
inline constexpr double kMaxResultTorque = 1e6;  // N m, a joint torque, residual or support moment
inline constexpr double kMaxResultForce = 1e7;   // N, a strap force, ground reaction, residual or support force

/// Throws InputError "<where>: column '<name>' (column c), row r: <value> is beyond +-<bound> <unit>; <what>"
/// at the first value of column `col` in `t` with |v| > bound.
void checkColumn(const CsvTable& t, int col, double bound, const char* unit, const std::string& what);

/// Throws InputError naming the file, the row and both times unless column `col` (time, s) of `t`
/// increases strictly, by at least kMinSampleInterval, and stays within +-kMaxAbsTime.
void checkTimeColumn(const CsvTable& t, int col);

/// A force-plate table (OpenSim _grf.mot): time strictly increasing (checkTimeColumn) and, in the
/// columns col[side][i] (ground_force_vx, _vy, _px, _py, ground_torque_z; side 0 right, 1 left, "1_"),
/// forces within kMaxPlateForce (the vertical one at least kMinPlateVerticalForce), points within
/// kMaxPlatePoint, moments within kMaxPlateMoment.
void checkForcePlateTable(const CsvTable& g, int time_col, const int (&col)[2][5]);

/// Throws InputError naming the gait, the row and the value unless its times are within
/// +-kMaxAbsTime, at least kMinSampleInterval apart, and its base path (if any) within kMaxBaseX, kMaxBaseY.
void checkGait(const Gait& g);

}  // namespace hexo::bounds
