// hexo sweep: the inverse dynamics over every combination of a list of design parameters, in parallel,
// one CSV row per case (docs/design_studies.md). Each case is a pure function of its options, so a
// sweep splits into deterministic shards (--shard i/n) that `hexo sweep merge` joins.
#pragma once

#include <hexo/motion_fit.hpp>

#include <cstddef>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace hexo::cli {

/// One swept parameter: a `hexo id` option (without its dashes) or `speed-scale` (the gait's times
/// divided by it), with the values it takes, as text (a two-number option's value is "x y").
struct SweepParam {
  std::string name;
  std::vector<std::string> values;
};

/// `NAME=V1,V2,...` (`V1;V2;...` when the values hold commas) or `NAME=START:STOP:COUNT` (COUNT values
/// from START to STOP, both included).
/// Throws InputError naming the specification.
SweepParam parseVary(const std::string& spec);

/// The sweep: its parameters (the last varies fastest) and the fixed `hexo id` options of every case.
/// A parameter is a `hexo id` option, `OPTION.KEY` for one item of a KEY=VALUE,... option (the case
/// gets `--OPTION KEY=V,...` with every such parameter's item: `exo-link-mass.thigh`,
/// `strap-position.strap_shank_r`, `assist.hip`), `speed-scale`, or with `verify` a contact parameter
/// of the forward model (`contact-stiffness` N/mm^e, `contact-exponent`, `contact-damping` N s/mm,
/// `contact-mu`: Table 3's units and defaults 100, 1.5, 1, 0.3).
struct Sweep {
  std::vector<SweepParam> params;
  std::vector<std::string> fixed;  // hexo id options, as on its command line
  bool verify = false;             // --verify: each case also runs hexo verify's default verification
  std::size_t cases() const;
  /// Case k's value of each parameter, in params' order.
  std::vector<std::string> values(std::size_t k) const;
  /// Case k's `hexo id` options (fixed ones, then the parameters'), and its speed scale.
  std::vector<std::string> idArgs(std::size_t k, double* speed_scale) const;
  /// The same for given values of the parameters (in params' order).
  std::vector<std::string> idArgsOf(const std::vector<std::string>& values, double* speed_scale) const;
};

/// Whether a parameter is one of the sweep's own (not a hexo id option): speed-scale and the contact parameters.
bool isSweepOwnParam(const std::string& name);

/// The fields of one line of a sweep's CSV (fields with commas or quotes are quoted, quotes doubled).
std::vector<std::string> csvFields(const std::string& line);
/// The first result column of a sweep's CSV: the parameters sit between wall_time_s and it.
inline constexpr const char* kFirstResultColumn = "human_hip_r_peak_torque_Nm";

/// The CSV header of a sweep's rows (the strap names come from the model of the fixed options).
std::string sweepHeader(const Sweep& s);
/// The motion fits of one run of a sweep's cases, each shared by the cases whose fits have the same
/// inputs (SharedFit): cases that differ only in the exo or the inverse dynamics' options fit once.
class SweepFits {
 public:
  /// Case k's shared fit: the same object for every case of `s` with the same fixed options and the same
  /// values of the parameters that may act on the fit (every parameter but the exo's and the inverse
  /// dynamics' own, and the verification's contact).
  std::shared_ptr<SharedFit> of(const Sweep& s, std::size_t k);

 private:
  std::mutex m_;
  std::map<std::string, std::shared_ptr<SharedFit>> fits_;
};

/// Case k as one CSV row (with its line end): results, or status "error" and the message. `wall_time_s`
/// is the only field that depends on anything but the case's options. `fits`: the run's shared motion
/// fits (null: the case fits its own).
std::string runSweepCase(const Sweep& s, std::size_t k, SweepFits* fits = nullptr);

/// Runs `cases` on `threads` threads, sharing their motion fits (SweepFits); `done(k, row)` hears each
/// case as it ends, from the thread that ran it.
void runSweepCases(const Sweep& s, const std::vector<std::size_t>& cases, unsigned threads,
                   const std::function<void(std::size_t, const std::string&)>& done);

/// `hexo sweep ...` and `hexo sweep merge ...` (argv[1] == "sweep"): exit code 0 every case done, 1 some
/// cases failed (their rows say why), 2 bad input, 3 the sweep could not write its rows.
int sweepMain(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace hexo::cli
