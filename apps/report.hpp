// What `hexo id` writes besides the tables (which rows: one cycle, every cycle; summary.json) and the
// stages of `hexo verify` with its verify.csv and summary.json. Apart from main() so that the Python
// package runs the same steps and builds the same summaries.
#pragma once

#include "cli.hpp"

#include <hexo/inverse_dynamics.hpp>
#include <hexo/verify.hpp>

#include <nlohmann/json.hpp>

#include <iosfwd>
#include <string>
#include <vector>

namespace hexo::cli {

/// What happens to the torso inside the wearer's upper body (IdOptions::torso_motion); `id`
/// false: in the forward model of `hexo verify`.
std::string torsoMotion(const Prepared& p, bool id);

/// Every parameter of a run, as summary.json lists them.
nlohmann::json parameters(const CommonOptions& o, const Prepared& p, bool id);

/// What fitting the motion to the model changed, and how the result sits on the ground.
nlohmann::json motionFit(const MotionFitReport& f);

/// Minimum and maximum of each joint torque of wearer and exo over the samples [rows.first, rows.last],
/// also per kg of each model's mass.
nlohmann::json torqueRange(const IdResult& r, SampleRange rows, double human_mass, double exo_mass);

/// OpenSim's guidance for a usable simulation's residuals (Hicks et al. 2015; OpenSim's RRA docs):
/// peak residual forces below 10-20 N, moments below 75 N m. hexo checks the upper ends.
inline constexpr double kResidualForceGuide = 20.0, kResidualMomentGuide = 75.0;

/// The ground reactions and base residuals of the samples [rows.first, rows.last] judged as a
/// biomechanist would (summary.json's physical_checks); adds warnings.
nlohmann::json physicalChecks(const Prepared& p, const IdResult& r, SampleRange rows, std::vector<std::string>& warnings);

/// One complete gait cycle that `hexo id --cycle each` writes a file of.
struct CycleOut {
  std::string side;
  int index = 0;  // 1, 2, ... per side
  SampleRange rows;
  std::string file() const { return "id_" + side + "_" + std::to_string(index) + ".csv"; }
};

/// The samples `hexo id` writes: all, one cycle (--cycle right/left) or, with --cycle each, all of
/// them in id.csv and each complete cycle in a file of its own. Throws InputError when the
/// recording holds no such cycle.
struct IdRows {
  SampleRange rows;
  std::vector<CycleOut> cycles;  // --cycle each
};
IdRows idRows(const CommonOptions& o, const Prepared& p);

/// Where the gait events came from and each right cycle's double supports (% of the cycle), with a
/// warning when detected ones are implausible (summary.json's events).
nlohmann::json eventsCheck(const CommonOptions& o, const Prepared& p, std::vector<std::string>& warnings);

/// summary.json of `hexo id` (its `warnings`: the preparation's and the physical checks').
nlohmann::json idSummary(const CommonOptions& o, const Prepared& p, const IdResult& r, const IdRows& rows, double wall_time_s);

/// `hexo verify`'s checks and its cycle (--cycle right/left: the kinematics of that cycle only), on
/// the prepared input (throws InputError).
void prepareVerify(const CommonOptions& o, const VerifyCli& v, Prepared& p);
/// The VerifyOptions of the command line's options.
VerifyOptions verifyOptions(const CommonOptions& o, const VerifyCli& v);
/// A verification, and with --solver-check the same with half the largest step and a tenth of the
/// tolerance: how far the hip and knee errors move between the two (deg). `progress`, if given,
/// hears when each run ends.
struct VerifyRun {
  VerifyResult result;
  nlohmann::json solver_check;  // null without --solver-check (or when the first run failed)
  double solver_change = 0;
};
VerifyRun runVerification(const VerifyCli& v, const Prepared& p, const VerifyOptions& vo, std::ostream* progress = nullptr);
/// summary.json of `hexo verify`.
nlohmann::json verifySummary(const CommonOptions& o, const VerifyCli& v, const Prepared& p, const VerifyOptions& vo, const VerifyRun& run,
                             double wall_time_s);
/// verify.csv: per output sample, reference and simulated angles, torques, support, ground and strap forces.
std::string verifyCsv(const System& sys, const VerifyResult& r);

}  // namespace hexo::cli
