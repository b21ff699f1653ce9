#include "sweep.hpp"

#include "cli.hpp"
#include "report.hpp"

#include <hexo/assist_profile.hpp>
#include <hexo/errors.hpp>
#include <hexo/io.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <ostream>
#include <sstream>
#include <thread>
#include <unistd.h>

namespace hexo::cli {

namespace {
using json = nlohmann::json;

/// hexo id's options that do nothing in a sweep (it writes no results folder and no pictures).
const char* const kNotInSweep[] = {"--out", "--force", "--sto", "--compare", "--frame-time", "--no-figures", "--help", "-h"};

std::vector<std::string> splitOn(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, sep)) out.push_back(item);
  if (!s.empty() && s.back() == sep) out.push_back("");
  return out;
}

bool toNumber(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && std::isfinite(v);
}

/// A field of a CSV row: quoted when it holds a comma or a quote (quotes doubled), line ends as spaces.
std::string csvField(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '\r', ' ');
  if (s.find_first_of(",\"") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

/// Splits one CSV line into its fields (csvField's quoting).
std::vector<std::string> csvFields(const std::string& line) {
  std::vector<std::string> f(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') f.back() += '"', ++i;
      else if (c == '"') quoted = false;
      else f.back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      f.emplace_back();
    } else {
      f.back() += c;
    }
  }
  return f;
}

namespace {
/// The per-case results after the parameters: names in the header's order.
/// The columns a verifying sweep (--verify) adds after the inverse dynamics' results.
const char* const kVerifyColumns[] = {"verify_human_hip_max_error_deg", "verify_human_knee_max_error_deg", "verify_exo_hip_max_error_deg",
                                      "verify_exo_knee_max_error_deg", "verify_human_support_peak_force_N", "verify_human_support_peak_moment_Nm",
                                      "verify_exo_support_peak_force_N", "verify_exo_support_peak_moment_Nm", "verify_within_guidance",
                                      "verify_within_paper_bands"};

/// A sweep's own parameters: the gait's speed, and the forward model's contact (Table 3), which act
/// only in a verifying sweep.
const char* const kContactParams[] = {"contact-stiffness", "contact-exponent", "contact-damping", "contact-mu"};
bool isContactParam(const std::string& name) {
  return std::find(std::begin(kContactParams), std::end(kContactParams), name) != std::end(kContactParams);
}

std::vector<std::string> resultColumns(const std::vector<std::string>& straps, bool verify) {
  std::vector<std::string> c;
  for (const char* who : {"human", "exo"})
    for (const char* j : kJointNames)
      for (const char* q : {"peak_torque_Nm", "rms_torque_Nm", "peak_power_W", "positive_work_J", "negative_work_J"})
        c.push_back(std::string(who) + "_" + j + "_" + q);
  for (const char* j : kJointNames)
    for (const char* q : {"peak_torque_change_Nm", "positive_work_change_J"}) c.push_back(std::string("human_") + j + "_" + q);
  for (const std::string& s : straps) c.push_back((s.rfind("strap", 0) == 0 ? s : "strap_" + s) + "_max_force_N");
  c.insert(c.end(), {"max_belt_force_N", "human_max_residual_N", "exo_max_residual_N", "exo_mass_kg", "mean_speed_m_per_s",
                     // where the wearer's double-support forces aim (the virtual pivot point; empty with another split),
                     // and how many warnings the case's input gave (hexo id prints them: a pivot point switched to the
                     // wearer's own gait's, frames missing, events implausible ...)
                     "human_pivot_m_above_com", "input_warnings"});
  if (verify) c.insert(c.end(), std::begin(kVerifyColumns), std::end(kVerifyColumns));
  return c;
}

std::vector<std::string> strapNames(const Sweep& s) {
  Command cmd;
  cmd.id.verified = s.verify;
  if (std::string e = parseSubcommandOptions("id", s.fixed, cmd); !e.empty()) throw InputError("hexo sweep, the hexo id options after '--': " + e);
  const System sys = loadSystem(cmd.id.model.empty() ? defaultModelPath() : cmd.id.model);
  std::vector<std::string> n;
  for (const Strap& st : sys.straps) n.push_back(st.name);
  return n;
}

/// Fields of a header or a row.
std::string joinRow(const std::vector<std::string>& f) {
  std::string r;
  for (size_t i = 0; i < f.size(); ++i) r += (i ? "," : "") + csvField(f[i]);
  return r + "\n";
}

constexpr size_t kLeadColumns = 7;  // case, cases, status, error, wall_time_s, id_options, grid

/// The fixed hexo id options of a sweep as its rows record them (id_options).
std::string joinedOptions(const Sweep& s) {
  std::string j;
  for (const std::string& a : s.fixed) j += (j.empty() ? "" : " ") + a;
  return j;
}

/// The sweep's whole grid as its rows record it (grid): every parameter with all its values, so that
/// --resume and hexo sweep merge refuse the rows of another grid of as many cases (a row's own values
/// say only which case it is).
std::string joinedGrid(const Sweep& s) {
  std::string g;
  for (const SweepParam& p : s.params) {
    g += (g.empty() ? "" : " ") + p.name + "=";
    for (size_t i = 0; i < p.values.size(); ++i) g += (i ? ";" : "") + p.values[i];
  }
  return g;
}

/// The model-dependent and exo-mode checks of a case's options (designedSystem, checkedExoSettings,
/// the --assist-profile file), as prepareRun makes them, on the case's model (loaded once into `models`).
/// Throws InputError.
void checkCaseDesign(const CommonOptions& o, std::map<std::string, System>& models) {
  const std::string path = o.model.empty() ? defaultModelPath() : o.model;
  auto it = models.find(path);
  if (it == models.end()) it = models.emplace(path, loadSystem(path)).first;
  checkedExoSettings(o, designedSystem(o, it->second));
  if (!o.assist_profile.empty()) readAssistProfile(o.assist_profile);
}

/// Checks a sweep's options before any case runs: every case's hexo id options parse (a bad value names
/// its --vary), and none is one that does nothing in a sweep. Throws InputError.
void checkSweep(const Sweep& s) {
  for (const std::string& a : s.fixed)
    for (const char* bad : kNotInSweep)
      if (a == bad || a.rfind(std::string(bad) + "=", 0) == 0)
        throw InputError("hexo sweep: '" + a + "' after '--' does nothing in a sweep (it writes one CSV, --out, and no pictures)");
  for (const SweepParam& p : s.params) {
    for (const char* bad : kNotInSweep)
      if ("--" + p.name == bad) throw InputError("--vary " + p.name + ": not a parameter of a sweep");
    if (p.name == "cycle") throw InputError("--vary cycle: a sweep reports one range of rows per case; give --cycle after '--'");
  }
  std::vector<std::string> seen;
  for (const SweepParam& p : s.params) {
    if (std::find(seen.begin(), seen.end(), p.name) != seen.end()) throw InputError("--vary " + p.name + " given twice");
    seen.push_back(p.name);
    if (isContactParam(p.name) && !s.verify)
      throw InputError("--vary " + p.name + ": a contact parameter of the forward model, which only a verifying sweep runs; add --verify");
    const std::string option = p.name.substr(0, p.name.find('.'));  // OPTION.KEY: one item of --OPTION
    if (option != p.name)
      for (const SweepParam& q : s.params)
        if (q.name == option) throw InputError("--vary " + p.name + " and --vary " + option + ": give the items of --" + option + " one way");
    for (const std::string& a : s.fixed)
      if (a == "--" + option)
        throw InputError("--vary " + p.name + " and --" + option + " after '--': give one" +
                         (option == p.name ? std::string(": the values to sweep in --vary, or a fixed value after '--'")
                                           : " (the other items of --" + option + " as --vary " + option + ".KEY=VALUE)"));
  }
  std::map<std::string, System> models;  // each model the cases use, loaded once for checkCaseDesign
  // every value of each parameter, with the others at their first values
  std::vector<std::string> first;
  for (const SweepParam& p : s.params) first.push_back(p.values.front());
  for (size_t i = 0; i < s.params.size(); ++i)
    for (const std::string& v : s.params[i].values) {
      const std::string& name = s.params[i].name;
      if (isSweepOwnParam(name)) {
        // the sweep's own: the speed scale, the contact of Table 3 (its units: N/mm^e, N s/mm)
        struct Bound { const char* name; double lo, hi; const char* what; };
        static const Bound bounds[] = {{"speed-scale", 0.25, 4, "the gait's times are divided by it"},
                                       {"contact-stiffness", 1, 1e4, "N/mm^e; Table 3: 100"},
                                       {"contact-exponent", 1, 3, "Table 3: 1.5"},
                                       {"contact-damping", 0, 100, "N s/mm; Table 3: 1"},
                                       {"contact-mu", 0.05, 2, "both friction coefficients; Table 3: 0.3"}};
        for (const Bound& b : bounds) {
          double x = 0;
          if (name == b.name && (!toNumber(v, x) || !(x >= b.lo && x <= b.hi)))
            throw InputError("--vary " + name + ": value '" + v + "'; expected a number in [" + fmt(b.lo) + ", " + fmt(b.hi) + "] (" + b.what + ")");
        }
        continue;
      }
      std::vector<std::string> values = first;
      values[i] = v;
      Command cmd;
      cmd.id.verified = s.verify;
      if (std::string e = parseSubcommandOptions("id", s.idArgsOf(values, nullptr), cmd); !e.empty())
        throw InputError("--vary " + name + "=" + v + ": " + e);
      if (s.verify && cmd.id.exo_mode != "kinematic")
        throw InputError("--vary " + name + "=" + v + ": --verify replays the paper's route (--exo-mode kinematic) only: the forward model's "
                         "straps are springs stretched by the two models' motions and it has no belt, so the strap forces that exo mode " +
                         cmd.id.exo_mode + " solves have no element there");
    }
  // what the values do to the model and the exo's mode, case by case (a strap beyond its segment, an exo
  // link of 100 kg, an assist share of 5, a profile file that is none, a solved exo mode on straps of
  // stiffness 0): a value whose every case fails so is refused now, not as failed cases after the others
  // ran; a combination that fails while each of its values works in another case is a row of bad input
  {
    std::vector<std::vector<std::string>> why(s.params.size());  // per value: empty once one case takes it
    for (size_t i = 0; i < s.params.size(); ++i) why[i].assign(s.params[i].values.size(), "");
    std::vector<std::vector<bool>> taken(s.params.size());
    for (size_t i = 0; i < s.params.size(); ++i) taken[i].assign(s.params[i].values.size(), false);
    for (size_t k = 0; k < s.cases(); ++k) {
      Command cmd;
      cmd.id.verified = s.verify;
      std::string failure = parseSubcommandOptions("id", s.idArgs(k, nullptr), cmd);
      if (failure.empty()) try {
          checkCaseDesign(cmd.id, models);
        } catch (const InputError& e) {
          failure = e.what();
        }
      // the case's value of each parameter, by index (the last parameter varies fastest, as Sweep::values)
      for (size_t i = s.params.size(), rest = k; i-- > 0; rest /= s.params[i].values.size()) {
        const size_t vi = rest % s.params[i].values.size();
        if (failure.empty()) taken[i][vi] = true;
        else if (why[i][vi].empty()) why[i][vi] = failure;
      }
    }
    for (size_t i = 0; i < s.params.size(); ++i)
      for (size_t vi = 0; vi < s.params[i].values.size(); ++vi)
        if (!taken[i][vi]) throw InputError("--vary " + s.params[i].name + "=" + s.params[i].values[vi] + ": " + why[i][vi]);
  }
  Command cmd;
  cmd.id.verified = s.verify;
  if (std::string e = parseSubcommandOptions("id", s.fixed, cmd); !e.empty()) throw InputError("hexo sweep, the hexo id options after '--': " + e);
  if (cmd.id.cycle == "each") throw InputError("--cycle each: a sweep reports one range of rows per case; give right, left or all");
  // speed-scale divides the gait's times: what is measured or given on the recording's own clock would
  // no longer be at its motion (the plates' forces, events in seconds)
  for (const SweepParam& p : s.params)
    if (p.name == "speed-scale") {
      if (!cmd.id.grf.empty())
        throw InputError("--vary speed-scale with --grf: the gait's times are divided by the scale, and the force plates' measured forces "
                         "cannot be re-timed to another speed; give the events with --events (in % of the recording) instead");
      // an assist profile over the recording's time (time_s), fixed or varied
      std::vector<std::string> profiles;
      if (!cmd.id.assist_profile.empty()) profiles.push_back(cmd.id.assist_profile);
      for (const SweepParam& q : s.params)
        if (q.name == "assist-profile") profiles.insert(profiles.end(), q.values.begin(), q.values.end());
      for (const std::string& f : profiles)
        if (!readAssistProfile(f).cycle_percent)
          throw InputError("--vary speed-scale with --assist-profile " + f + ": its torques are given over the recording's time (time_s), "
                           "which the scale divides, so they would fall at other phases of the gait; give them over cycle_percent");
      for (const std::string& spec : cmd.id.events) {
        const std::string times = spec.substr(spec.find('=') + 1);
        for (size_t a = 0; a <= times.size();) {
          const size_t b = std::min(times.find(',', a), times.size());
          if (b > a && times[b - 1] != '%')
            throw InputError("--vary speed-scale with --events " + spec + ": the gait's times are divided by the scale, so an event in "
                             "seconds of the recording's clock would fall elsewhere in the motion; give the events in % of the recording");
          a = b + 1;
        }
      }
    }
  if (s.verify && cmd.id.exo_mode != "kinematic")
    throw InputError("--exo-mode " + cmd.id.exo_mode + " with --verify: the forward verification replays the paper's route (kinematic) only; "
                     "its straps are springs and it has no belt");
}

struct Shard {
  size_t index = 0, count = 1;  // 0-based index
  bool has(size_t k) const { return k % count == index; }
};
Shard parseShard(const std::string& spec) {
  Shard s;
  const auto slash = spec.find('/');
  double i = 0, n = 0;
  if (slash == std::string::npos || !toNumber(spec.substr(0, slash), i) || !toNumber(spec.substr(slash + 1), n) || i != std::floor(i) ||
      n != std::floor(n) || n < 1 || i < 1 || i > n || n > 1e6)
    throw InputError("--shard '" + spec + "'; expected I/N with 1 <= I <= N (this run does the cases k with k mod N = I - 1)");
  s.index = static_cast<size_t>(i) - 1, s.count = static_cast<size_t>(n);
  return s;
}

/// The cases already in a sweep's file (--resume): their indices; a last line cut short is removed from
/// the file. Throws InputError when its header is not this sweep's or a row's parameters are not its case's.
std::vector<bool> casesDone(const std::filesystem::path& path, const std::string& header, const Sweep& s) {
  std::vector<bool> done(s.cases(), false);
  std::string text;
  {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  if (text.empty()) return done;
  if (text.rfind(header, 0) != 0) {
    // a file of a build before the grid column (the same sweep, one column fewer)
    std::string older = header;
    if (const size_t g = older.find(",grid,"); g != std::string::npos) older.erase(g, 5);
    if (text.rfind(older, 0) == 0)
      throw InputError("--resume: " + path.string() + " was written by an older hexo, without the grid column that --resume checks; "
                       "resume it with the build that wrote it, or run the sweep again (--force)");
    throw InputError("--resume: " + path.string() + " holds another sweep (its header differs from this one's: other parameters or model)");
  }
  size_t keep = text.size();
  if (text.back() != '\n') keep = text.rfind('\n') + 1;  // an interrupted write: the cut line goes
  size_t pos = header.size();
  while (pos < keep) {
    const size_t end = text.find('\n', pos);
    const std::vector<std::string> f = csvFields(text.substr(pos, end - pos));
    double k = -1;
    if (f.size() < kLeadColumns + s.params.size() || !toNumber(f[0], k) || k < 0 || k >= static_cast<double>(s.cases()))
      throw InputError("--resume: " + path.string() + ": line '" + text.substr(pos, std::min<size_t>(60, end - pos)) + "' is not a row of this sweep");
    const size_t c = static_cast<size_t>(k);
    if (f[5] != joinedOptions(s))
      throw InputError("--resume: " + path.string() + ": case " + f[0] + " ran with the hexo id options '" + f[5] + "', this sweep's are '" +
                       joinedOptions(s) + "': another sweep");
    if (f[6] != joinedGrid(s))
      throw InputError("--resume: " + path.string() + ": case " + f[0] + " is of the grid '" + f[6] + "', this sweep's is '" + joinedGrid(s) +
                       "': another sweep");
    const std::vector<std::string> v = s.values(c);
    for (size_t i = 0; i < v.size(); ++i)
      if (f[kLeadColumns + i] != v[i])
        throw InputError("--resume: " + path.string() + ": case " + f[0] + " has " + s.params[i].name + " = " + f[kLeadColumns + i] + ", this sweep's " +
                         v[i] + ": another sweep");
    done[c] = true;
    pos = end + 1;
  }
  if (keep < text.size()) std::filesystem::resize_file(path, keep);
  return done;
}

/// Progress on err: on a terminal one line rewritten (done/total, rate, time left), otherwise a plain
/// line every twentieth of the cases.
class Progress {
 public:
  Progress(std::ostream& err, size_t total) : err_(err), total_(total), tty_(isatty(STDERR_FILENO) != 0), t0_(std::chrono::steady_clock::now()) {}
  void done(size_t n) {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double rate = el > 0 ? static_cast<double>(n) / el : 0;
    const size_t step = std::max<size_t>(1, total_ / 20);
    if (!tty_ && n % step != 0 && n != total_) return;
    char line[160];
    std::snprintf(line, sizeof line, "hexo sweep: %zu/%zu cases, %.2f cases/s, %.0f s left", n, total_, rate,
                  rate > 0 ? static_cast<double>(total_ - n) / rate : 0.0);
    err_ << (tty_ ? "\r" : "") << line << (tty_ && n < total_ ? "" : "\n") << std::flush;
  }

 private:
  std::ostream& err_;
  size_t total_;
  bool tty_;
  std::chrono::steady_clock::time_point t0_;
};

int runSweep(const Sweep& s, const std::string& out_path, unsigned threads, const Shard& shard, bool resume, bool force, std::ostream& out,
             std::ostream& err) {
  checkSweep(s);
  const std::string header = sweepHeader(s);
  namespace fs = std::filesystem;
  std::vector<bool> done(s.cases(), false);
  const bool exists = fs::exists(out_path) && fs::file_size(out_path) > 0;
  if (exists && !resume && !force)
    throw InputError(out_path + " exists: --resume to add the cases it lacks, --force to replace it");
  if (exists && resume) done = casesDone(out_path, header, s);
  std::vector<size_t> todo;
  size_t in_shard = 0;
  for (size_t k = 0; k < s.cases(); ++k) {
    if (!shard.has(k)) continue;
    ++in_shard;
    if (!done[k]) todo.push_back(k);
  }
  std::ofstream csv(out_path, exists && resume ? std::ios::app | std::ios::binary : std::ios::trunc | std::ios::binary);
  if (!csv) throw std::runtime_error("cannot write " + out_path);
  if (!(exists && resume)) csv << header << std::flush;
  out << "hexo sweep: " << s.cases() << " cases" << (shard.count > 1 ? ", shard " + std::to_string(shard.index + 1) + "/" + std::to_string(shard.count) + ": " + std::to_string(in_shard) : "")
      << (in_shard != todo.size() ? ", " + std::to_string(in_shard - todo.size()) + " already in " + out_path : "") << ", " << todo.size() << " to run on "
      << threads << " thread" << (threads > 1 ? "s" : "") << "\n";
  std::mutex m;
  size_t finished = 0, failed = 0;
  bool write_failed = false;
  Progress progress(err, todo.size());
  const auto t0 = std::chrono::steady_clock::now();
  runSweepCases(s, todo, threads, [&](size_t, const std::string& row) {
    std::lock_guard<std::mutex> lock(m);
    csv << row << std::flush;  // each row whole and on disk before the next: an interruption loses no finished case
    write_failed = write_failed || !csv;
    failed += csvFields(row)[2] != "ok";
    progress.done(++finished);
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (write_failed) {
    err << "hexo sweep: writing " << out_path << " failed\n";
    return 3;
  }
  out << "hexo sweep: " << finished << " cases in " << wall << " s (" << (wall > 0 ? static_cast<double>(finished) / wall : 0.0) << " cases/s), "
      << failed << " failed; wrote " << out_path << "\n";
  return failed ? 1 : 0;
}

/// Joins shard files of one sweep: same header, rows by case, a case in two files must agree in every
/// field but wall_time_s. Writes the rows sorted by case and says which cases are missing.
int runMerge(const std::string& out_path, const std::vector<std::string>& inputs, bool force, std::ostream& out) {
  namespace fs = std::filesystem;
  if (fs::exists(out_path) && !force) throw InputError(out_path + " exists: --force to replace it");
  std::string header;
  std::map<size_t, std::string> rows;
  size_t total = 0;
  std::string options, grid, options_from;  // the hexo id options and the grid every row must share
  for (const std::string& path : inputs) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError("hexo sweep merge: cannot read " + path);
    std::string line, h;
    if (!std::getline(in, h)) throw InputError("hexo sweep merge: " + path + " is empty");
    h += "\n";
    if (h.rfind("case,cases,status,", 0) != 0) throw InputError("hexo sweep merge: " + path + " is not a hexo sweep CSV (its header: " + h.substr(0, 40) + ")");
    if (header.empty()) header = h;
    if (h != header) throw InputError("hexo sweep merge: " + path + " is another sweep than " + inputs[0] + " (their headers differ)");
    for (size_t n = 2; std::getline(in, line); ++n) {
      if (in.eof() && !line.empty()) {
        out << "hexo sweep merge: " << path << ": line " << n << " is cut short (an interrupted run); left out\n";
        break;
      }
      std::vector<std::string> f = csvFields(line);
      double k = -1, c = 0;
      if (f.size() < kLeadColumns || !toNumber(f[0], k) || !toNumber(f[1], c) || k < 0 || k >= c)
        throw InputError("hexo sweep merge: " + path + ": line " + std::to_string(n) + " is not a sweep row");
      if (total && static_cast<size_t>(c) != total) throw InputError("hexo sweep merge: " + path + ": line " + std::to_string(n) + " counts another number of cases");
      total = static_cast<size_t>(c);
      if (options_from.empty()) options = f[5], grid = f[6], options_from = path;
      if (f[5] != options)
        throw InputError("hexo sweep merge: " + path + ": case " + f[0] + " ran with the hexo id options '" + f[5] + "', " + options_from +
                         "'s with '" + options + "': not one sweep");
      if (f[6] != grid)
        throw InputError("hexo sweep merge: " + path + ": case " + f[0] + " is of the grid '" + f[6] + "', " + options_from + "'s of '" + grid +
                         "': not one sweep");
      auto without_time = [](std::vector<std::string> v) { v[4].clear(); return v; };
      const auto [it, fresh] = rows.emplace(static_cast<size_t>(k), line + "\n");
      if (!fresh && without_time(csvFields(it->second.substr(0, it->second.size() - 1))) != without_time(f))
        throw InputError("hexo sweep merge: case " + f[0] + " differs between the files (beyond its wall time): not one sweep");
    }
  }
  std::ofstream o(out_path, std::ios::trunc | std::ios::binary);
  o << header;
  for (const auto& [k, r] : rows) o << r;
  if (!o) throw std::runtime_error("cannot write " + out_path);
  std::vector<size_t> missing;
  for (size_t k = 0; k < total; ++k)
    if (!rows.count(k)) missing.push_back(k);
  out << "hexo sweep merge: " << rows.size() << " of " << total << " cases into " << out_path;
  if (!missing.empty()) {
    out << "; missing " << missing.size() << ":";
    for (size_t i = 0; i < std::min<size_t>(missing.size(), 20); ++i) out << " " << missing[i];
    if (missing.size() > 20) out << " ...";
  }
  out << "\n";
  return missing.empty() ? 0 : 1;
}
}  // namespace

SweepParam parseVary(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
    throw InputError("--vary '" + spec + "'; expected NAME=V1,V2,... or NAME=START:STOP:COUNT (NAME a hexo id option without its dashes, or speed-scale)");
  SweepParam p;
  p.name = spec.substr(0, eq);
  if (p.name.rfind("--", 0) == 0) p.name = p.name.substr(2);
  const std::string v = spec.substr(eq + 1);
  const std::vector<std::string> range = splitOn(v, ':');
  if (range.size() == 3) {
    double a = 0, b = 0, n = 0;
    if (!toNumber(range[0], a) || !toNumber(range[1], b) || !toNumber(range[2], n) || n != std::floor(n) || n < 2 || n > 10000)
      throw InputError("--vary '" + spec + "': a range is START:STOP:COUNT with numbers and COUNT an integer in [2, 10000]");
    for (int i = 0; i < static_cast<int>(n); ++i) p.values.push_back(fmt(a + (b - a) * i / (n - 1)));
  } else {
    p.values = splitOn(v, v.find(';') != std::string::npos ? ';' : ',');  // ';' for values that hold commas (assist's)
    for (const std::string& x : p.values)
      if (x.empty()) throw InputError("--vary '" + spec + "': an empty value in the list");
  }
  return p;
}

size_t Sweep::cases() const {
  size_t n = 1;
  for (const SweepParam& p : params) n *= p.values.size();
  return n;
}

std::vector<std::string> Sweep::values(size_t k) const {
  std::vector<std::string> v(params.size());
  for (size_t i = params.size(); i-- > 0;) {
    v[i] = params[i].values[k % params[i].values.size()];
    k /= params[i].values.size();
  }
  return v;
}

bool isSweepOwnParam(const std::string& name) { return name == "speed-scale" || isContactParam(name); }

std::vector<std::string> Sweep::idArgs(size_t k, double* speed_scale) const { return idArgsOf(values(k), speed_scale); }

std::vector<std::string> Sweep::idArgsOf(const std::vector<std::string>& v, double* speed_scale) const {
  std::vector<std::string> args = fixed;
  if (speed_scale) *speed_scale = 1;
  std::vector<std::pair<std::string, std::string>> keyed;  // OPTION.KEY parameters: --OPTION KEY=V,KEY=W
  for (size_t i = 0; i < params.size(); ++i) {
    if (params[i].name == "speed-scale") {
      if (speed_scale) toNumber(v[i], *speed_scale);
      continue;
    }
    if (isContactParam(params[i].name)) continue;  // the verification's (runSweepCase)
    if (const auto dot = params[i].name.find('.'); dot != std::string::npos) {
      const std::string option = params[i].name.substr(0, dot), item = params[i].name.substr(dot + 1) + "=" + v[i];
      auto it = std::find_if(keyed.begin(), keyed.end(), [&](const auto& o) { return o.first == option; });
      if (it == keyed.end()) keyed.emplace_back(option, item);
      else it->second += "," + item;
      continue;
    }
    args.push_back("--" + params[i].name);
    for (const std::string& part : splitOn(v[i], ' '))
      if (!part.empty()) args.push_back(part);
  }
  for (const auto& [option, items] : keyed) args.insert(args.end(), {"--" + option, items});
  return args;
}

void runSweepCases(const Sweep& s, const std::vector<size_t>& cases, unsigned threads,
                   const std::function<void(size_t, const std::string&)>& done) {
  // a shared counter hands out the cases: each thread takes the next one when it has finished its last
  std::atomic<size_t> next{0};
  SweepFits fits;  // this run's: a fit made once for the cases that share it
  auto worker = [&] {
    for (size_t i; (i = next.fetch_add(1)) < cases.size();) done(cases[i], runSweepCase(s, cases[i], &fits));
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < std::max(1u, threads); ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
}

std::string sweepHeader(const Sweep& s) {
  std::vector<std::string> h{"case", "cases", "status", "error", "wall_time_s", "id_options", "grid"};
  for (const SweepParam& p : s.params) h.push_back(p.name);
  for (const std::string& c : resultColumns(strapNames(s), s.verify)) h.push_back(c);
  return joinRow(h);
}

namespace {
/// Case k's verification (Sweep::verify): hexo verify's defaults (VerifyCli{}) on the case's prepared input,
/// the forward model's contact from the case's contact parameters. Returns the kVerifyColumns' values, or
/// sets `failure` to why the verification did not end.
std::vector<std::string> verifyCase(const Sweep& s, size_t k, const CommonOptions& o, Prepared p, std::string& failure) {
  const VerifyCli v;
  prepareVerify(o, v, p);
  VerifyOptions vo = verifyOptions(o, v, p);
  // Table 3's units: k in N/mm^e, c_max in N s/mm;  F = k (1000 x)^e for a depth x in m
  const std::vector<std::string> val = s.values(k);
  double k_mm = 100, e = vo.contact.exponent, c_mm = vo.contact.damping / 1000;
  for (size_t i = 0; i < s.params.size(); ++i) {
    double x = 0;
    toNumber(val[i], x);
    const std::string& n = s.params[i].name;
    if (n == "contact-stiffness") k_mm = x;
    else if (n == "contact-exponent") e = x;
    else if (n == "contact-damping") c_mm = x;
    else if (n == "contact-mu") vo.contact.mu_static = vo.contact.mu_dynamic = x;
  }
  vo.contact.stiffness = k_mm * std::pow(1000.0, e), vo.contact.exponent = e, vo.contact.damping = 1000 * c_mm;
  vo.parallel = false;  // the sweep's own threads (--threads) run its cases side by side
  const VerifyRun run = runVerification(v, p, vo);
  const VerifyResult& r = run.result;
  if (!r.ok()) {
    const SimResult& bad = r.reference.ok ? r.replay : r.reference;
    failure = std::string("the verification's ") + (r.reference.ok ? "replay" : "reference") + " failed at t = " + fmtTime(bad.failed_at) + " s: " + bad.message;
    return {};
  }
  std::vector<std::string> out;
  for (size_t who = 0; who < 2; ++who)
    for (size_t j : {size_t{0}, size_t{1}}) {  // hip (hip_r, hip_l), knee (knee_r, knee_l): the largest |error|
      double m = 0;
      for (size_t side : {j, j + 2}) m = std::max({m, std::abs(r.error[who][side].min), std::abs(r.error[who][side].max)});
      out.push_back(fmt(m));
    }
  for (size_t who = 0; who < 2; ++who) {
    out.push_back(fmt(r.replay_support[who].peak_force));
    out.push_back(fmt(r.replay_support[who].peak_moment));
  }
  out.push_back(r.within_guidance ? "true" : "false");
  out.push_back(r.within_paper_bands ? "true" : "false");
  for (const std::string& x : out)
    if (x == "nan" || x == "inf" || x == "-inf") {
      failure = "the verification gave a non-finite result";
      return {};
    }
  return out;
}

/// hexo id's options that act on the exo or on the inverse dynamics only, never on the wearer's motion
/// fit (which fits the wearer's model alone): the cases of a sweep that differ only in these share one fit.
const char* const kNotInFit[] = {"exo-delay",     "strap-stiffness", "strap-damping",   "split",          "ds-horizontal",
                                 "pivot-height",  "load-share",      "no-straps",       "exo-mode",       "assist",
                                 "exo-load",      "exo-feet",        "exo-mass-scale",  "exo-hip-offset", "exo-knee-offset",
                                 "assist-profile", "assist-scale",   "exo-link-mass",   "strap-position"};
}  // namespace

std::shared_ptr<SharedFit> SweepFits::of(const Sweep& s, size_t k) {
  // the key: the fixed options and the values of every parameter that may act on the fit (one not in
  // kNotInFit does, a new option too)
  std::string key;
  for (const std::string& a : s.fixed) key += a + '\x1f';
  const std::vector<std::string> v = s.values(k);
  for (size_t i = 0; i < s.params.size(); ++i) {
    const std::string& name = s.params[i].name;
    const std::string option = name.substr(0, name.find('.'));
    if (isContactParam(name) || std::find(std::begin(kNotInFit), std::end(kNotInFit), option) != std::end(kNotInFit)) continue;
    key += name + '=' + v[i] + '\x1f';
  }
  std::lock_guard<std::mutex> lock(m_);
  std::shared_ptr<SharedFit>& f = fits_[key];
  if (!f) f = std::make_shared<SharedFit>();
  return f;
}

std::string runSweepCase(const Sweep& s, size_t k, SweepFits* fits) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> f{std::to_string(k), std::to_string(s.cases()), "ok", "", "", joinedOptions(s), joinedGrid(s)};
  for (const std::string& v : s.values(k)) f.push_back(v);
  std::vector<std::string> results;
  try {
    double speed = 1;
    const std::vector<std::string> args = s.idArgs(k, &speed);
    Command cmd;
    cmd.id.verified = s.verify;
    if (std::string e = parseSubcommandOptions("id", args, cmd); !e.empty()) throw InputError(e);
    cmd.id.threads = 1;  // the sweep's own threads (--threads) run its cases side by side
    const CommonOptions& o = cmd.id;
    std::string model_path = o.model.empty() ? defaultModelPath() : o.model;
    System sys = [&] {
      static std::mutex m;  // the URDF parser sets its library's global log level
      std::lock_guard<std::mutex> lock(m);
      return loadSystem(model_path);
    }();
    if (o.gait.empty() && (!o.pelvis_to_hip.empty() || !o.grf.empty())) throw InputError("--pelvis-to-hip and --grf need a recorded --gait");
    Gait gait = readGaitOf(withModelPelvis(o, sys));  // a model's <hexo:pelvis> as hexo id takes it
    // gait speed by time scaling: the same angles, their times divided by the scale
    for (double& t : gait.t) t /= speed;
    gait.period /= speed;
    Prepared p = prepareRun(o, std::move(sys), std::move(gait), std::move(model_path), true, fits ? fits->of(s, k) : nullptr);
    const IdRows sel = idRows(o, p);
    InverseDynamics id(p.sys, p.id);
    IdSample smp = id.makeSample();
    IdAccumulators acc(0, &p.kin);
    std::vector<double> strap_max(p.sys.straps.size(), 0.0);
    for (size_t i = 0; i < p.kin.t.size(); ++i) {
      id.compute(p.kin, i, smp, p.grf.empty() ? nullptr : &p.grf[i]);
      bool finite = smp.belt.allFinite() && smp.residual_h.allFinite() && smp.residual_e.allFinite();
      for (size_t j = 0; j < 6; ++j) finite = finite && std::isfinite(smp.tau_h[j]) && std::isfinite(smp.tau_e[j]) && std::isfinite(smp.tau_h_alone[j]);
      for (const StrapReaction& r : smp.straps) finite = finite && r.F_E.allFinite();
      if (!finite) throw std::runtime_error("sample " + std::to_string(i + 1) + " (t = " + fmtTime(p.kin.t[i]) + " s): a result is not finite");
      // hexo id's last check of a sample (absurd values, a motion the feet do not carry): such a case
      // is failed with hexo id's reason, not a row of results
      if (const std::string bad = resultProblem(p.sys, p.kin, i, smp, !p.grf.empty()); !bad.empty())
        throw std::runtime_error("sample " + std::to_string(i + 1) + " (t = " + fmtTime(p.kin.t[i]) + " s): " + bad);
      acc.add(i, smp, sel);
      if (i >= sel.rows.first && i <= sel.rows.last)
        for (size_t j = 0; j < strap_max.size(); ++j) strap_max[j] = std::max(strap_max[j], smp.straps[j].F_E.norm());
    }
    const bool whole = p.kin.period > 0 && sel.rows.first == 0 && sel.rows.last + 1 == p.kin.t.size();
    const json en = acc.energy.toJson(p.sys.human.totalMass(), whole ? p.kin.period : 0.0);
    for (const char* who : {"human", "exo"})
      for (const char* j : kJointNames)
        for (const char* q : {"peak_torque_Nm", "rms_torque_Nm", "peak_power_W", "positive_work_J", "negative_work_J"})
          results.push_back(fmt(en[who][j][q].get<double>()));
    for (const char* j : kJointNames)
      for (const char* q : {"peak_torque_Nm", "positive_work_J"}) results.push_back(fmt(en["human_change_vs_without_exo"][j][q].get<double>()));
    for (double v : strap_max) results.push_back(fmt(v));
    results.push_back(fmt(en["max_belt_force_N"].get<double>()));
    results.push_back(fmt(acc.checks.fmax[0]));
    results.push_back(fmt(acc.checks.fmax[1]));
    results.push_back(fmt(p.sys.exo.totalMass()));
    results.push_back(fmt(p.kin.speed));
    results.push_back(p.id.horizontal == HorizontalSplit::TowardPivot ? fmt(p.id.pivot_height) : "");
    results.push_back(std::to_string(p.warnings.size()));
    if (s.verify) {
      // hexo verify's default verification of the case (its torques: hexo id's on the same input and options)
      std::string failure;
      const std::vector<std::string> v = verifyCase(s, k, o, std::move(p), failure);
      if (!failure.empty()) {
        f[2] = "failed", f[3] = failure;
        results.insert(results.end(), std::size(kVerifyColumns), "");
      } else {
        results.insert(results.end(), v.begin(), v.end());
      }
    }
  } catch (const std::exception& e) {
    f[2] = dynamic_cast<const InputError*>(&e) ? "bad input" : "failed";
    f[3] = e.what();
    results.clear();
  }
  if (results.empty()) results.assign(resultColumns(strapNames(s), s.verify).size(), "");
  f[4] = fmt(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  f.insert(f.end(), results.begin(), results.end());
  return joinRow(f);
}

int sweepMain(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  // hexo sweep [sweep options] -- [hexo id options];  hexo sweep merge --out FILE FILE...
  std::vector<std::string> own, fixed;
  bool after = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (!after && a == "--") after = true;
    else (after ? fixed : own).push_back(a);
  }
  const bool merge = !own.empty() && own[0] == "merge";
  CLI::App app{merge ? "hexo sweep merge: join the CSV files of a sweep's shards (rows sorted by case)"
                     : "hexo sweep: the inverse dynamics of every combination of the --vary parameters, in parallel; one CSV row per case. "
                       "hexo id's options for every case go after '--'. Exit code 0 all cases done, 1 some failed (their rows say why), 2 bad input. "
                       "Also hexo sweep merge --help (join shards) and hexo sweep plot --help (outputs against a parameter)"};
  app.name(merge ? "hexo sweep merge" : "hexo sweep");
  std::string out_path;
  std::vector<std::string> vary, inputs;
  unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  std::string shard = "1/1";
  bool resume = false, force = false, verify = false;
  app.add_option("--out", out_path, merge ? "The merged CSV" : "The CSV of the cases (one row per case, written as each ends)")->required();
  app.add_flag("--force", force, "Replace the file --out if it exists");
  if (merge) {
    app.add_option("files", inputs, "The shards' CSV files")->required()->check(CLI::ExistingFile);
  } else {
    app.add_option("--vary", vary,
                   "A parameter and its values: NAME=V1,V2,... (or V1;V2;... for values with commas) or NAME=START:STOP:COUNT; NAME is a hexo id option without its dashes "
                   "(strap-stiffness, strap-damping, exo-mass-scale, exo-mode, assist, assist-scale, exo-delay, exo-hip-offset 'x y' in mm, ...), "
                   "OPTION.KEY for one item of a KEY=VALUE option (exo-link-mass.thigh, strap-position.shank_r, assist.hip), "
                   "speed-scale (the gait's times divided by it) or, with --verify, contact-stiffness, contact-exponent, contact-damping, "
                   "contact-mu; repeat per parameter, the last varies fastest")
        ->required();
    app.add_option("--threads", threads, "Cases run at once (default: every core)")->check(CLI::Range(1u, 1024u))->capture_default_str();
    app.add_option("--shard", shard, "I/N: run only the cases k with k mod N = I - 1 (a deterministic slice; join with hexo sweep merge)")
        ->capture_default_str();
    app.add_flag("--resume", resume, "Keep the cases already in --out and run the others (after an interruption)");
    app.add_flag("--verify", verify,
                 "Also run hexo verify's default verification of each case (hexo id's torques replayed on the forward model, about 1 s a "
                 "case): its largest hip and knee errors, the replay's residual support peaks and within_guidance as columns; the contact "
                 "parameters contact-stiffness (N/mm^e), contact-exponent, contact-damping (N s/mm) and contact-mu can then be varied");
  }
  std::vector<std::string> rev(own.rbegin(), own.rend() - (merge ? 1 : 0));
  try {
    app.parse(rev);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e, out, err);
  } catch (const CLI::ParseError& e) {
    app.exit(e, err, err);
    return 2;
  }
  try {
    if (merge) {
      if (!fixed.empty()) throw InputError("hexo sweep merge takes no hexo id options");
      return runMerge(out_path, inputs, force, out);
    }
    if (resume && force) throw InputError("--resume and --force exclude each other");
    Sweep s;
    for (const std::string& v : vary) s.params.push_back(parseVary(v));
    s.fixed = fixed;
    s.verify = verify;
    if (s.cases() > 10000000) throw InputError("the sweep has " + std::to_string(s.cases()) + " cases; at most 10 000 000");
    return runSweep(s, out_path, threads, parseShard(shard), resume, force, out, err);
  } catch (const InputError& e) {
    err << "hexo: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "hexo: failed: " << e.what() << "\n";
    return 3;
  }
}

}  // namespace hexo::cli
