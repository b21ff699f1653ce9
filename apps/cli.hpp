// The command line of hexo: its options, their parsing and the input checks that run before any
// output is written. Apart from main() so that the option parsing can be fuzzed (fuzz/fuzz_options.cpp).
#pragma once

#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/system.hpp>

#include <iosfwd>
#include <limits>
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
  double input_cutoff = 0;
  std::string cycle = "all";
  std::vector<std::string> columns;  // --column ANGLE=[-]COLUMN
  std::string angle_unit = "auto";
  std::string time_column;
};

struct VerifyCli {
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
  enum class Which { None, Id, Verify } which = Which::None;
  CommonOptions id, verify;  // the options of each subcommand
  VerifyCli verify_only;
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
};
Prepared prepare(const CommonOptions& o);

/// Checks that only `hexo verify` needs, on the prepared input (throws InputError).
void checkVerifyInput(const CommonOptions& o, const VerifyCli& v, const Prepared& p);

}  // namespace hexo::cli
