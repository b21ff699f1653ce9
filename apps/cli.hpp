// The command line of hexo: its options, their parsing and the input checks that run before any
// output is written. Apart from main() so that the option parsing can be fuzzed (fuzz/fuzz_options.cpp).
#pragma once

#include "model_cmd.hpp"

#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/system.hpp>

#include <array>
#include <iosfwd>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace hexo::cli {

struct CommonOptions {
  std::string model;
  std::string gait;
  int samples = 1000;
  std::string out = "hexo_out";
  bool force = false;
  double exo_delay = 0.010;
  double strap_k = -1, strap_c = -1;
  std::string split = "lever";
  std::string ds_horizontal = "pivot";
  double pivot_height = std::numeric_limits<double>::quiet_NaN();  // --pivot-height (m); NaN: estimated from the gait
  std::string load_share = "none";
  bool no_straps = false;
  double contact_height = 0.010;
  std::string fit = "auto";  // --fit: auto, full, contact or none
  std::string grf;
  std::vector<std::string> events;  // --events EVENT=T,...
  std::vector<double> pelvis_to_hip;
  bool ignore_pelvis_path = false;
  // the threads of the stages that split their samples (MotionFitOptions::threads, GaitOptions::threads,
  // IdOptions::threads); not an option: hexo sweep's cases take 1
  int threads = 2;
  /// --input-cutoff: a cut-off in Hz (0: none) or "auto": OpenSim's 6 Hz for a recording, none for
  /// the periodic default gait (inputCutoff())
  std::string input_cutoff = "auto";
  std::string cycle = "all";
  std::vector<std::string> columns;  // --column ANGLE=[-]COLUMN
  std::string angle_unit = "auto";
  std::string time_column;
  bool sto = false;  // hexo id --sto: the tables also as OpenSim Storage files
  // pictures (docs/pictures.md)
  bool no_figures = false;
  double frame_time = std::numeric_limits<double>::quiet_NaN();  // --frame-time (s); NaN: the middle of the range
  std::string compare;  // hexo id --compare: reference joint moments drawn under hexo's
  // hexo id's exo modes and design parameters (docs/design_studies.md)
  std::string exo_mode = "kinematic";  // --exo-mode
  std::string assist;                  // --assist hip=S,knee=S
  std::string exo_load = "feet";       // --exo-load feet|wearer
  std::string exo_feet = "bound";      // --exo-feet bound|own
  bool exo_feet_given = false;         // --exo-feet was on the command line
  std::set<std::string> given;         // every option on the command line ("--samples", ...), for the refusals of options that cannot act
  bool verified = false;               // set before parsing by hexo sweep --verify: the case is verified too, where the straps act in the forward model
  double exo_mass_scale = 1.0;         // --exo-mass-scale
  std::vector<double> exo_hip_offset, exo_knee_offset;  // --exo-hip-offset, --exo-knee-offset (mm, x forward, y up)
  bool exo_delay_given = false;        // --exo-delay was on the command line
  std::string assist_profile;          // --assist-profile FILE (hexo/assist_profile.hpp)
  double assist_scale = 1.0;           // --assist-scale: the profile's torques times this
  bool assist_scale_given = false;
  std::string exo_link_mass;           // --exo-link-mass KEY=KG,... (apps/exo_options.hpp)
  std::string strap_position;          // --strap-position NAME=MM,...
};

/// The shares of `--assist hip=S,knee=S` (either may be left out: 0). Throws InputError naming the option.
std::array<double, 2> parseAssist(const std::string& spec);

struct VerifyCli {
  // --torques: whose hip and knee torques the replay drives: "id" (hexo id's pipeline on the same input
  // and options: its fitted motion, ground reactions and straps), "reference" (the verifier's own
  // Newton-Euler torques on a reference it builds in the DAE), or an id.csv's path
  std::string torques = "id";
  double rtol = 1e-8;
  double max_step = 1e-3;  // s, IDA's largest step (SimOptions::max_step)
  std::string replay = "both";
  double torque_scale = 1.0;
  std::string wrong_mass_link;
  double wrong_mass_factor = 1.1;
  bool id_no_straps = false;
  double support_omega = 10.0;
  std::string replay_support = "same";
  long max_steps = 200000;
  bool solver_check = false;  // run again with half the largest step and a tenth of the tolerance
};

/// One parsed command line.
struct Command {
  enum class Which { None, Id, Verify, Model } which = Which::None;
  CommonOptions id, verify;  // the options of each subcommand
  VerifyCli verify_only;
  ModelCli model;  // hexo model (apps/model_cmd.hpp)
};

/// Parses argv. Returns -1 when the command should run, otherwise the exit code (0 after --help,
/// 2 for a bad command line, with CLI11's message naming the option and the value on `err`).
int parseCommandLine(int argc, const char* const* argv, Command& cmd, std::ostream& out, std::ostream& err);

/// The model, gait and options of a command, read and checked (throws InputError); nothing is written.
struct Prepared {
  System sys;
  Gait gait;
  GaitKinematics kin;
  IdOptions id;
  std::string model_path;
  MeasuredReactions grf;  // empty: the base load is split between the feet
  std::vector<std::string> warnings;  // what the command prints (and counts in its summary) as WARNING
  double input_cutoff = 0;  // the low-pass the recording went through (Hz; 0: none), --input-cutoff resolved
  double stance_foot_speed = 0;  // m/s, stanceFootSpeed of kin: about 0 over ground, minus a treadmill belt's speed (NaN: no single support)
};
/// A stance foot carried back faster than this (m/s) with a recorded pelvis path is on a treadmill's
/// belt; one sliding forward as fast is a recording whose path, angles and model do not agree.
inline constexpr double kStanceFootSlide = 0.3;
/// The ground's forward speed under a recording (m/s): a treadmill's belt, Prepared::stance_foot_speed,
/// when the recorded pelvis path stays in place while the stance feet are carried back faster than
/// kStanceFootSlide; 0 otherwise. The verifier's contact model moves its ground at it.
double groundSpeed(const Prepared& p);
/// The last check of a sample of hexo id's results before it is written or returned (docs/design.md,
/// "Errors"): a non-finite or absurd value (a torque or moment beyond bounds::kMaxResultTorque, a force
/// beyond bounds::kMaxResultForce), a fitted motion whose wearer needs more than their weight from
/// the base residual, or any motion (`measured`: with force plates) that needs more than twice it, as a
/// reason naming the column and value; empty if the sample is a result.
std::string resultProblem(const System& sys, const GaitKinematics& kin, size_t k, const IdSample& s, bool measured);
/// --input-cutoff resolved for a gait: its number, or for "auto" OpenSim's 6 Hz when the gait is a
/// recording sampled above 15 Hz (the cut-off at most 0.4 of the rate), else 0 (no filter).
double inputCutoff(const CommonOptions& o, const Gait& gait);
/// `store_kinematics` false: p.kin keeps what its coordinates are computed from instead of every
/// sample's (GaitKinematics::source; hexo id, which streams its samples).
Prepared prepare(const CommonOptions& o, bool store_kinematics = true);
/// The gait of the options: the default one (--samples) or the recording (--gait, --pelvis-to-hip,
/// --column, --angle-unit, --time-column). Throws InputError.
Gait readGaitOf(const CommonOptions& o);
/// `o` with the model's own pelvis-to-hip offset (<hexo:pelvis>) when the command line gives none and
/// the recording is an OpenSim motion file whose path is used; otherwise `o` unchanged.
CommonOptions withModelPelvis(const CommonOptions& o, const System& sys);
/// The model as the options make it: the straps' stiffness and damping, the exo's mass scale, axis
/// offsets, link masses and strap positions (throws InputError naming the option and the value).
System designedSystem(const CommonOptions& o, System sys);
/// The exo's mode and assist shares of the options, checked against each other and the model
/// (`sys` as designedSystem made it): an option that needs another mode, or does nothing in this one,
/// throws InputError. No file is read.
struct ExoSettings {
  ExoMode mode = ExoMode::Kinematic;
  std::array<double, 2> assist{0, 0};  // hip, knee shares (--exo-mode assist)
};
ExoSettings checkedExoSettings(const CommonOptions& o, const System& sys);
/// prepare()'s steps after reading: the strap options, measured ground reactions (--grf), the gait's
/// kinematics, the inverse-dynamics options; on a model and a gait already read (throws InputError).
/// `shared_fit`: the motion fit shared with other runs whose fits have the same inputs (GaitOptions::shared_fit).
Prepared prepareRun(const CommonOptions& o, System sys, Gait gait, std::string model_path, bool store_kinematics = true,
                    std::shared_ptr<SharedFit> shared_fit = nullptr);

/// The options of one subcommand ("id" or "verify") from a list of arguments (no program name, no
/// subcommand), parsed and checked as on the command line. Returns an empty string, or CLI11's
/// message naming the option and the value. For the Python package.
std::string parseSubcommandOptions(const std::string& subcommand, const std::vector<std::string>& args, Command& cmd);

/// Checks that only `hexo verify` needs, on the prepared input (throws InputError).
void checkVerifyInput(const CommonOptions& o, const VerifyCli& v, const Prepared& p);

}  // namespace hexo::cli
