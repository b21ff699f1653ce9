// What `hexo id` writes besides the tables (which rows: one cycle, every cycle; summary.json) and the
// stages of `hexo verify` with its verify.csv and summary.json. Apart from main() so that the Python
// package runs the same steps and builds the same summaries.
#pragma once

#include "cli.hpp"

#include <hexo/energetics.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/verify.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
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

/// OpenSim's guidance for a usable simulation's residuals (Hicks et al. 2015; OpenSim's RRA docs):
/// peak residual forces below 10-20 N, moments below 75 N m. hexo checks the upper ends.
inline constexpr double kResidualForceGuide = 20.0, kResidualMomentGuide = 75.0;
/// What adults need to walk, per kg of body mass: every joint's moment stays below about 2 N m/kg
/// (Winter 2009, Biomechanics and Motor Control of Human Movement, 4th ed., ch. 5: peaks of about
/// 1 N m/kg at the hip and knee and 1.5-1.8 at the ankle at natural cadence). A wearer's moment past
/// it is warned of: a recording, model or set of events that does not fit.
inline constexpr double kAdultWalkingMomentPerKg = 2.0;

/// Minimum and maximum of each joint torque of wearer and exo over the samples added, and the
/// largest strap force.
struct TorqueRange {
  std::array<std::array<double, 6>, 2> lo{}, hi{};  // [human, exo][joint], N m
  double max_strap = 0;                              // N
  bool any = false;
  void add(const IdSample& s) {
    for (size_t w = 0; w < 2; ++w)
      for (size_t j = 0; j < 6; ++j) {
        const double v = (w == 0 ? s.tau_h : s.tau_e)[j];
        lo[w][j] = any ? std::min(lo[w][j], v) : v;
        hi[w][j] = any ? std::max(hi[w][j], v) : v;
      }
    for (const StrapReaction& sr : s.straps) max_strap = std::max(max_strap, sr.F_E.norm());
    any = true;
  }
  /// summary.json's torque_range: the ranges, also per kg of the wearer's mass (the exo's too: an exo's
  /// torques are given per kg of its user's body mass, as its torque plot draws them, docs/pictures.md).
  nlohmann::json toJson(double wearer_mass) const;
};

/// The ground reactions and base residuals of the samples added (hexo id adds those it writes)
/// judged as a biomechanist would: per model the residual's peak and RMS against OpenSim's
/// guidance, how often a foot's centre of pressure or friction had to be clipped
/// (IdOptions::feasible_grf). report() adds warnings.
struct PhysicalChecks {
  std::array<double, 2> fmax{}, mmax{}, f2{}, m2{};  // [human, exo]
  std::array<int, 2> loaded{}, cop{}, friction{};
  double n = 0;
  void add(const IdSample& s) {
    for (size_t who = 0; who < 2; ++who) {
      const Vec3<double>& res = who == 0 ? s.residual_h : s.residual_e;
      fmax[who] = std::max(fmax[who], res.head<2>().norm()), mmax[who] = std::max(mmax[who], std::abs(res[2]));
      f2[who] += res.head<2>().squaredNorm(), m2[who] += res[2] * res[2];
      for (const FootReaction& f : who == 0 ? s.grf_h : s.grf_e)
        if (f.loaded) ++loaded[who], cop[who] += f.cop_clipped, friction[who] += f.friction_clipped;
    }
    ++n;
  }
  nlohmann::json report(const Prepared& p, std::vector<std::string>& warnings) const;
};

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

/// Per joint of wearer, exo and the wearer without the exo (IdSample::tau_h_alone): torque, power and
/// work over the samples added (hexo/energetics.hpp), and the largest belt force.
struct EnergeticsAcc {
  EnergeticsAccumulator human, exo, alone;
  double max_belt = 0;  // N
  void add(const GaitKinematics& kin, size_t k, const IdSample& s);
  /// summary.json's energetics, the work also per kg of the wearer's mass (the exo's too); `period` > 0
  /// closes a periodic gait's cycle (EnergeticsAccumulator::closeCycle).
  nlohmann::json toJson(double wearer_mass, double period) const;
};

/// The console table of summary.json's energetics (nothing for null).
void energeticsTable(const nlohmann::json& energetics);

/// What `hexo id` gathers over the samples as it streams them (the written rows' torque ranges and
/// physical checks, each cycle's torque range, the largest base residual over all samples).
struct IdAccumulators {
  TorqueRange range;
  PhysicalChecks checks;
  std::vector<TorqueRange> cycle_range;  // per IdRows::cycles
  double max_residual_force = 0, max_residual_moment = 0;
  std::array<double, 6> human_peak{};    // the wearer's largest |torque| per joint over the written rows, N m
  std::array<size_t, 6> human_peak_k{};  // and the sample where it is
  const GaitKinematics* kin = nullptr;   // when given: the energetics below
  size_t kin_first = 0;                  // the sample kin's first row is (a block of a kinematics not stored: GaitKinematics::rows)
  EnergeticsAcc energy;                  // over the written rows
  std::vector<EnergeticsAcc> cycle_energy;  // per IdRows::cycles
  IdAccumulators(size_t cycles = 0, const GaitKinematics* k = nullptr) : cycle_range(cycles), kin(k), cycle_energy(cycles) {}
  /// Adds sample k (of every sample, in order).
  void add(size_t k, const IdSample& s, const IdRows& rows);
};
/// The same, from the results of the whole gait at once.
IdAccumulators accumulate(const IdResult& r, const IdRows& rows, const GaitKinematics* kin = nullptr);

/// summary.json of `hexo id` (its `warnings`: the preparation's, the pivot's, the physical checks'
/// and the events'), without the pictures.
nlohmann::json idSummary(const CommonOptions& o, const Prepared& p, const IdAccumulators& acc, const IdRows& rows, double wall_time_s);
nlohmann::json idSummary(const CommonOptions& o, const Prepared& p, const IdResult& r, const IdRows& rows, double wall_time_s);

/// The first number in a summary that is not finite (nlohmann writes NaN and infinity as null, which
/// would read as "not computed"), as its key path; empty when all are finite.
std::string nonFiniteKey(const nlohmann::json& j, const std::string& at = "");

/// `hexo verify`'s checks and its cycle (--cycle right/left: the kinematics of that cycle only), on
/// the prepared input (throws InputError).
void prepareVerify(const CommonOptions& o, const VerifyCli& v, Prepared& p);
/// The VerifyOptions of the command line's options.
VerifyOptions verifyOptions(const CommonOptions& o, const VerifyCli& v, const Prepared& p);
/// A verification, and with --solver-check the same with half the largest step and a tenth of the
/// tolerance: how far the hip and knee errors move between the two (deg). `progress`, if given,
/// hears when each run ends.
struct VerifyRun {
  VerifyResult result;
  nlohmann::json solver_check;  // null without --solver-check (or when the first run failed)
  double solver_change = 0;
};
VerifyRun runVerification(const VerifyCli& v, const Prepared& p, const VerifyOptions& vo, std::ostream* progress = nullptr);
/// summary.json of `hexo verify` (without the pictures) and what the command line reports from it.
/// Below this share of the weight carried by the ground (on average over the reference) the residual
/// support holds the body up: the reference is not walking, and a replay of it, within the bands or
/// not, is no verification of walking (hexo verify: exit 1, summary.json reference_walking false).
inline constexpr double kMinWalkingGroundShare = 0.5;
struct VerifyReport {
  nlohmann::json summary;
  std::string reason;           // why the run is partial, or empty
  bool partial = false;         // the run did not end (or a result is not finite)
  bool reference_done = false;  // the reference ran through: its numbers are results
  double ground_share = 0;      // of the weight, on average over the reference
  std::vector<std::string> warnings;
};
VerifyReport verifyReport(const CommonOptions& o, const VerifyCli& v, const Prepared& p, const VerifyOptions& vo, const VerifyRun& run,
                          double wall_time_s);
/// verifyReport's summary.
nlohmann::json verifySummary(const CommonOptions& o, const VerifyCli& v, const Prepared& p, const VerifyOptions& vo, const VerifyRun& run,
                             double wall_time_s);
/// verify.csv: per output sample, reference and simulated angles, torques, support, ground and strap forces.
std::string verifyCsv(const System& sys, const VerifyResult& r);

}  // namespace hexo::cli
