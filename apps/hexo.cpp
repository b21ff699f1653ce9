// hexo: command-line front end.
//   hexo id      inverse dynamics of human and exo over a gait, written as CSV
//   hexo verify  forward verification of those torques on a SUNDIALS IDA model (docs/verifier.md)
//   hexo sweep   the inverse dynamics over combinations of design parameters (apps/sweep.cpp, docs/design_studies.md)
//   hexo model   a subject's human-exo URDF from stature and mass, or a subject file (docs/model.md)
// Exit codes: 0 success (verify: every hip and knee error within the paper's bands), 1 verify: an
// error outside the bands, 2 bad input (file, option), 3 computation failed (partial results kept).
#include "cli.hpp"
#include "figures.hpp"
#include "report.hpp"
#include "sweep.hpp"
#include "sweep_plot.hpp"

#include <hexo/bounds.hpp>
#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/io.hpp>
#include <hexo/system.hpp>
#include <hexo/tables.hpp>
#include <hexo/opensim_io.hpp>
#include <hexo/verify.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>

namespace {

using namespace hexo;
using namespace hexo::cli;
using json = nlohmann::json;

/// "0.28 m above" or, for a pivot point under the centre of mass, "0.045 m below" (to the mm).
std::string aboveOrBelow(double h) {
  const double mm = std::round(h * 1000) / 1000;
  return mm < 0 ? fmt(-mm) + " m below" : fmt(mm) + " m above";
}

std::string motionFitLine(const MotionFitReport& f, size_t samples) {
  if (!f.applied) return "  motion not fitted to the model: " + f.message + "\n";
  double worst = 0;
  int wc = 0;
  for (int c = 0; c < kNumAngles; ++c)
    if (f.max_change[static_cast<size_t>(c)] > worst) worst = f.max_change[static_cast<size_t>(c)], wc = c;
  std::ostringstream os;
  os.precision(3);
  os << "  motion fitted to the model (" << f.iterations << " iterations" << (f.converged ? "" : ", NOT converged");
  // a coarse recording's fit on its splines between the samples (GaitOptions::fit_grid_per_knot)
  if (f.points > static_cast<int>(samples)) os << "; on " << f.points << " points: the " << samples << " samples and the splines between them";
  os << "): angles changed by up to " << worst * kRad2Deg << " deg (" << kAngleNames[static_cast<size_t>(wc)]
     << "); loaded feet within " << f.max_stance_height * 1000 << " mm of the ground, slide " << f.max_slide * 1000 << " mm";
  if (std::isfinite(f.min_swing_clearance)) os << "; swinging feet at least " << f.min_swing_clearance * 1000 << " mm above it in mid-swing";
  os << "\n";
  return os.str();
}

/// --frame-time must fall inside the range the command writes.
void checkFrameTime(const CommonOptions& o, double t0, double t1) {
  if (!std::isnan(o.frame_time) && (o.frame_time < t0 - 1e-9 || o.frame_time > t1 + 1e-9))
    throw InputError("--frame-time " + fmt(o.frame_time) + ": outside the written time range, expected " + fmt(t0) + " to " + fmt(t1) + " s");
}

/// What hexo id's pass over the samples keeps: the ranges and checks of the written rows, the rows
/// for --sto, and every fig_step-th written row for the pictures (at most about 4000 held).
struct IdPass {
  IdAccumulators acc;
  IdResult sto;
  IdResult fig;
  std::vector<size_t> fig_rows;
  IdPass(size_t cycles, const GaitKinematics* kin) : acc(cycles, kin) {}
};

/// A failed run's summary.json (partial, with the reason), the files that would read as results
/// discarded; exit code 3.
int writePartial(OutputDir& out, const std::vector<CycleOut>& cycles, json summary, bool discard_id_csv, const std::string& message) {
  for (const CycleOut& c : cycles) out.discard(c.file());
  if (discard_id_csv) out.discard("id.csv");
  out.write("summary.json", summary.dump(2) + "\n");
  out.commit();
  std::cerr << "hexo: " << message << "\n";
  return 3;
}

/// Stage 2 of runId: one pass over the samples, each computed, checked, added to the ranges and
/// written as a row of id.csv (and of its cycle's file), so that no result of the whole gait is
/// held in memory; the coordinates are evaluated block by block, not stored (docs/performance.md,
/// "Memory"). Returns 0, or 3 after writing the partial summary of a sample that is no result.
int idPass(const CommonOptions& o, Prepared& p, const IdRows& sel, OutputDir& out, IdPass& r) {
  const SampleRange rows = sel.rows;
  const std::vector<CycleOut>& cycles = sel.cycles;
  InverseDynamics id(p.sys, p.id);
  IdSample s = id.makeSample();
  std::ostream& csv = out.open("id.csv");
  idCsvHeader(csv, p.sys);
  std::vector<std::ostream*> cycle_csv;
  for (const CycleOut& c : cycles) idCsvHeader(*cycle_csv.emplace_back(&out.open(c.file())), p.sys);
  const size_t n = p.kin.t.size();
  const size_t fig_step = std::max<size_t>(1, (rows.last - rows.first + 1) / 4000 + 1);
  constexpr size_t kBlock = 1024;
  GaitKinematics block;  // the samples [k - i, ...) with their coordinates (GaitKinematics::rows)
  for (size_t k = 0, i = 0; k < n; ++k, ++i) {
    if (k % kBlock == 0) {
      p.kin.rows(k, std::min(kBlock, n - k), block);
      r.acc.kin = &block, r.acc.kin_first = k, i = 0;
    }
    id.compute(block, i, s, p.grf.empty() ? nullptr : &p.grf[k]);
    if (const std::string bad = resultProblem(p.sys, block, i, s, !p.grf.empty()); !bad.empty()) {
      // nothing that reads as a result: the rows before the bad sample, a summary that says why
      const std::string reason = "sample " + std::to_string(k + 1) + " (t = " + fmtTime(p.kin.t[k]) + " s): " + bad;
      json summary = {{"command", "id"}, {"partial", true}, {"reason", reason}, {"parameters", parameters(o, p, true)},
                      {"written_time_range_s", nullptr}};
      if (k > rows.first) summary["written_time_range_s"] = {p.kin.t[rows.first], p.kin.t[std::min(rows.last, k - 1)]};
      return writePartial(out, cycles, summary, k <= rows.first,
                          "the inverse dynamics gave an absurd result at " + reason + "; nothing after it written (summary.json: partial)");
    }
    r.acc.add(k, s, sel);
    const bool written = k >= rows.first && k <= rows.last;
    if (written) idCsvRow(csv, block, i, s);
    if (o.sto && written) r.sto.t.push_back(p.kin.t[k]), r.sto.samples.push_back(s);
    if (!o.no_figures && written && (k - rows.first) % fig_step == 0) r.fig.t.push_back(p.kin.t[k]), r.fig.samples.push_back(s), r.fig_rows.push_back(k);
    for (size_t c = 0; c < cycles.size(); ++c)
      if (k >= cycles[c].rows.first && k <= cycles[c].rows.last) idCsvRow(*cycle_csv[c], block, i, s);
  }
  r.acc.kin = &p.kin, r.acc.kin_first = 0;  // not the block, which goes out of scope here (set: the summary has the energetics)
  return 0;
}

/// --sto: the written rows as OpenSim files (moments, motion, the wearer's and the exo's ground reactions).
void writeSto(const CommonOptions& o, const Prepared& p, SampleRange rows, const IdResult& sto, OutputDir& out) {
  const std::vector<double> p2h = withModelPelvis(o, p.sys).pelvis_to_hip;  // the option's, else the model's
  const Vec2<double> hip = p2h.size() == 2 ? Vec2<double>(p2h[0], p2h[1]) : Vec2<double>::Zero();
  GaitKinematics block;
  p.kin.rows(rows.first, rows.last - rows.first + 1, block);  // the written rows' coordinates
  out.write("id_moments.sto", idMomentsSto(sto));
  out.write("id_motion.mot", idMotionMot(block, hip));
  out.write("id_grf.mot", idGrfMot(sto, false));
  out.write("id_grf_exo.mot", idGrfMot(sto, true));
}

/// The pictures and index.html, summary.json written again with their list; returns their wall time (s).
double drawIdPictures(const CommonOptions& o, const Prepared& p, const IdRows& sel, const IdPass& r,
                      const std::optional<figures::MomentTable>& compare, json& summary, const std::vector<std::string>& warnings) {
  const std::filesystem::path dir(o.out);
  std::vector<std::string> data{"id.csv", "summary.json"};
  for (const CycleOut& c : sel.cycles) data.push_back(c.file());
  if (o.sto) data.insert(data.end(), {"id_moments.sto", "id_motion.mot", "id_grf.mot", "id_grf_exo.mot"});
  const auto tp = std::chrono::steady_clock::now();
  const bool one_cycle = p.kin.period > 0 || o.cycle == "right" || o.cycle == "left";
  const GaitKinematics fig_kin = pickRows(p.kin, r.fig_rows);
  const auto pics = figures::idFigures(dir, p.sys, fig_kin, r.fig, {0, r.fig_rows.size() - 1}, compare ? &*compare : nullptr, one_cycle,
                                       o.frame_time);
  const double pictures_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count();
  summary["pictures"] = {{"files", json::array()}, {"wall_time_s", pictures_s}};
  for (const auto& pic : pics) summary["pictures"]["files"].push_back(pic.file);
  figures::writeIndexHtml(dir, "hexo id: " + p.gait.name, summary, warnings, pics, data);
  writeFileAtomic(dir / "summary.json", summary.dump(2) + "\n");  // again, with the pictures
  return pictures_s;
}

/// The console report of hexo id (what summary.json holds, in words).
void printIdReport(const CommonOptions& o, const Prepared& p, const IdRows& sel, const json& summary, const std::vector<std::string>& warnings,
                   double max_strap, double wall, double pictures_s) {
  const SampleRange rows = sel.rows;
  const std::filesystem::path dir(o.out);
  std::cout << "hexo id: " << p.kin.t.size() << " samples of " << p.gait.name << "\n"
            << (o.cycle == "all" || o.cycle == "each" ? "" : "  " + o.cycle + " cycle: " + fmtTime(p.kin.t[rows.first]) + " to " + fmtTime(p.kin.t[rows.last]) + " s\n");
  for (const CycleOut& c : sel.cycles)
    std::cout << "  " << c.side << " cycle " << c.index << ": " << fmt(p.kin.t[c.rows.first]) << " to " << fmt(p.kin.t[c.rows.last])
              << " s -> " << c.file() << "\n";
  std::cout << "  model " << p.model_path << "\n"
            << "  torso: " << torsoMotion(p, true) << "\n"
            << (p.id.horizontal == HorizontalSplit::TowardPivot
                    ? "  double support's forces aim " + aboveOrBelow(p.id.pivot_height) + " the wearer's centre of mass, " +
                          (p.id.exo_mode != ExoMode::Kinematic && p.id.exo_load == ExoLoad::Wearer
                               ? std::string("the exo's feet carry nothing\n")
                               : aboveOrBelow(p.id.pivot_height_exo) + " the exo's\n")
                    : "")
            << (p.input_cutoff > 0 ? "  recording low-passed at " + fmt(p.input_cutoff) + " Hz (zero-lag Butterworth, --input-cutoff " + o.input_cutoff +
                                         (o.input_cutoff == "auto" ? ": OpenSim's inverse dynamics default; 0 for none" : "") + ")\n"
                                   : "")
            << motionFitLine(p.kin.fit, p.kin.t.size());
  {
    const json& ev = summary["events"];
    std::cout << "  gait events from " << ev["from"].get<std::string>() << ":";
    for (const json& c : ev["cycles"]) {
      std::cout << " double support";
      const json& ds = c["double_support_percent"];
      for (size_t i = 0; i < ds.size(); ++i)
        std::cout << (i == 0 ? " " : i + 1 == ds.size() ? " and " : ", ") << fmt(std::round(ds[i].get<double>() * 10) / 10) << " %";
      std::cout << " of the cycle from " << fmt(c["time_range_s"][0].get<double>()) << " s;";
    }
    if (ev["cycles"].empty()) {
      // nothing to give as % of a cycle: the phases themselves, so that what was found can be seen
      std::cout << " no complete right cycle; support";
      const json& phases = ev["support_phases"];
      for (size_t i = 0; i < phases.size(); ++i) {
        const json& f = phases[i];
        std::cout << (i ? ", " : " ") << f["support"].get<std::string>() << " " << fmt(std::round(f["time_range_s"][0].get<double>() * 1000) / 1000) << "-"
                  << fmt(std::round(f["time_range_s"][1].get<double>() * 1000) / 1000) << " s";
      }
    }
    std::cout << "\n";
  }
  for (const std::string& w : warnings) std::cout << "  WARNING: " << w << "\n";
  std::cout
            << "  mean speed " << fmtFixed(p.kin.speed, 3) << " m/s"
            << (std::abs(p.stance_foot_speed) > kStanceFootSlide ? " (the pelvis's; over the ground under the feet " + fmt(std::round((p.kin.speed - p.stance_foot_speed) * 100) / 100) + " m/s)" : std::string())
            << ", max strap force " << fmtFixed(max_strap, 1) << " N\n"
            << "  joint torque range:         human (N m)        human (N m/kg)        exo (N m)\n";
  const json& peaks = summary["torque_range"];
  for (int j = 0; j < 6; ++j) {
    const auto& h = peaks["human"][kJointNames[static_cast<size_t>(j)]];
    const auto& e = peaks["exo"][kJointNames[static_cast<size_t>(j)]];
    std::printf("    %-8s %8.1f .. %-8.1f %6.2f .. %-6.2f %8.2f .. %-8.2f\n", kJointNames[static_cast<size_t>(j)], h["min_Nm"].get<double>(),
                h["max_Nm"].get<double>(), h["min_Nm_per_kg"].get<double>(), h["max_Nm_per_kg"].get<double>(), e["min_Nm"].get<double>(),
                e["max_Nm"].get<double>());
  }
  energeticsTable(summary["energetics"]);
  const json& pc = summary["physical_checks"];
  for (const char* who : {"human", "exo"})
    std::printf("  %-5s base residual: peak %.1f N, %.1f N m (OpenSim's guidance %.0f N, %.0f N m)%s\n", who,
                pc[who]["residual_force_N"]["max"].get<double>(), pc[who]["residual_moment_Nm"]["max"].get<double>(), kResidualForceGuide,
                kResidualMomentGuide,
                p.grf.empty() ? "" : (std::string(who) == "human" ? ": measured reactions; kinematics, model and plates disagree by this" : ""));
  std::cout
            << "  wrote " << (dir / "id.csv").string() << (sel.cycles.empty() ? "" : ", the " + std::to_string(sel.cycles.size()) + " cycles' files")
            << (o.sto ? ", id_moments.sto, id_motion.mot, id_grf.mot, id_grf_exo.mot" : "")
            << " and " << (dir / "summary.json").string() << " in " << fmtFixed(wall, 2) << " s\n";
  if (!o.no_figures) std::cout << "  pictures and index.html in " << fmtFixed(pictures_s, 2) << " s\n";
}

/// hexo id: every input checked before anything is written, then the stages.
int runId(const CommonOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  // 1. the inputs: model, gait, options, the motion fitted; the rows and cycles to write
  Prepared p = prepare(o, false);
  const IdRows sel = idRows(o, p);
  std::optional<figures::MomentTable> compare;
  if (!o.compare.empty()) {
    if (o.no_figures) throw InputError("--compare draws into the torque plots; it cannot go with --no-figures");
    compare = figures::readMomentTable(o.compare);
  }
  checkFrameTime(o, p.kin.t[sel.rows.first], p.kin.t[sel.rows.last]);
  OutputDir out(o.out, o.force);
  // 2. the inverse dynamics, sample by sample, into id.csv (and each cycle's file)
  IdPass pass(sel.cycles.size(), &p.kin);
  if (const int failed = idPass(o, p, sel, out, pass); failed != 0) return failed;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // 3. summary.json (and --sto's files); nothing that is not finite
  json summary = idSummary(o, p, pass.acc, sel, wall);
  const std::vector<std::string> warnings = summary["warnings"].get<std::vector<std::string>>();
  if (const std::string key = nonFiniteKey(summary); !key.empty()) {
    const json failed = {{"command", "id"}, {"partial", true}, {"reason", "summary value '" + key + "' is not finite"},
                         {"parameters", summary["parameters"]}};
    return writePartial(out, sel.cycles, failed, true, "summary value '" + key + "' is not finite; id.csv not written (summary.json: partial)");
  }
  if (o.sto) writeSto(o, p, sel.rows, pass.sto, out);
  out.write("summary.json", summary.dump(2) + "\n");
  out.commit();  // the results are in place (and the folder still held) if a picture fails
  // 4. the pictures
  const double pictures_s = o.no_figures ? 0.0 : drawIdPictures(o, p, sel, pass, compare, summary, warnings);
  // 5. the console report
  printIdReport(o, p, sel, summary, warnings, pass.acc.range.max_strap, wall, pictures_s);
  return 0;
}


/// The reference's part of the console report: with given torques, how the motion was placed on the
/// contact model and how far the torques are from what it needs; with the verifier's own, the
/// Newton-Euler check and the support that held the reference.
void printReference(const VerifyResult& r, const VerifyReport& report) {
  if (!report.reference_done) return;
  if (r.given_torques) {
    double base = 0, joints = 0;
    for (const auto& pc : r.placement_change_max) {
      base = std::max({base, pc[kBaseX], pc[kBaseY]});
      for (int j = kHipR; j < kNumCoords; ++j) joints = std::max(joints, pc[static_cast<size_t>(j)]);
    }
    std::printf("  placed on the contact model: the base moved by at most %.1f mm, the joints by %.2f deg\n", 1e3 * base, kRad2Deg * joints);
    if (std::abs(r.placement_advance_speed[0]) > 0.05)  // m/s
      std::printf("    (it advances at %.2f m/s: the given motion's stance feet move at that speed, as on a treadmill's belt, and on the "
                  "contact model's fixed ground they must not slide)\n",
                  r.placement_advance_speed[0]);
    std::printf("  replayed torques vs what the contact model needs along the motion: max |diff| %.1f N m (hips and knees)\n",
                r.ne_vs_dae_max_abs_diff);
    const auto &dh = r.torque_diff_rms[0], &de = r.torque_diff_rms[1];
    std::printf("    RMS, human: %.1f N m in double support, %.1f stance leg, %.1f swing leg; exo: %.1f, %.1f, %.1f\n", dh[0], dh[1], dh[2], de[0],
                de[1], de[2]);
    std::printf("  ground per foot, the contact model's against the torques' (peak / rms N): human right %.0f / %.0f, left %.0f / %.0f;"
                " exo right %.0f / %.0f, left %.0f / %.0f\n",
                r.ground_diff_peak[0][0], r.ground_diff_rms[0][0], r.ground_diff_peak[0][1], r.ground_diff_rms[0][1], r.ground_diff_peak[1][0],
                r.ground_diff_rms[1][0], r.ground_diff_peak[1][1], r.ground_diff_rms[1][1]);
    return;
  }
  const json& support = report.summary["residual_support"];
  std::printf("  Newton-Euler vs DAE torques on the reference: max |diff| %.2e N m\n", r.ne_vs_dae_max_abs_diff);
  std::printf("  residual support: human pitch %.1f N m max, base %.1f N max; exo pitch %.1f N m, base %.1f N\n",
              support["human"]["pitch_moment_max_abs_Nm"].get<double>(), support["human"]["base_force_max_N"].get<double>(),
              support["exo"]["pitch_moment_max_abs_Nm"].get<double>(), support["exo"]["base_force_max_N"].get<double>());
  std::printf("  the ground carries %.0f %% of the weight on average over the reference\n", 100 * report.ground_share);
  if (report.ground_share < kMinWalkingGroundShare)
    std::printf("  WARNING: the residual support carries most of the weight: the model does not fit this motion (for a\n"
                "  recording: segments shorter than the subject's), so the reference is not walking and the replay\n"
                "  below says little about walking\n");
}

/// The replay's part: the angle errors against the paper's bands, and what the residual support did.
void printReplay(const VerifyCli& v, const VerifyOptions& vo, const VerifyResult& r, bool partial, bool default_gait) {
  const bool same_support = vo.replay_support == ReplaySupport::Same;
  std::printf("  replay (hips and knees torque-driven: %s; residual support: %s)\n", v.replay.c_str(),
              r.given_torques ? "pitch following the motion, base spring-damper to its path"
                              : (same_support ? "the reference's elements" : "as recorded, open loop"));
  std::printf("    %-6s %-7s %9s %9s %9s   paper band\n", "", "joint", "min deg", "max deg", "rms deg");
  for (int s = 0; s < 2 && !partial; ++s)
    for (int j = 0; j < 4; ++j) {
      const AngleError& e = r.error[static_cast<size_t>(s)][static_cast<size_t>(j)];
      const double* band = j % 2 == 0 ? kPaperHipBand : kPaperKneeBand;
      std::printf("    %-6s %-7s %9.4f %9.4f %9.4f   %.1f .. %.1f\n", s == 0 ? "human" : "exo", kVerifiedJoints[static_cast<size_t>(j)], e.min,
                  e.max, e.rms, band[0], band[1]);
    }
  if (!partial && !r.replay.frames.empty()) {
    const ResidualSupportStats &h = r.replay_support[0], &e = r.replay_support[1];
    std::printf("  residual support in the replay (peak / rms): human %.1f / %.1f N, %.1f / %.1f N m; exo %.1f / %.1f N, %.1f / %.1f N m\n"
                "  against OpenSim's guidance (%.0f N, %.0f N m): %s\n",
                h.peak_force, h.rms_force, h.peak_moment, h.rms_moment, e.peak_force, e.rms_force, e.peak_moment, e.rms_moment, kGuidanceResidualForce,
                kGuidanceResidualMoment, r.within_guidance ? "within" : "EXCEEDED");
    if (!std::isnan(r.first_outside_bands_s)) {
      std::printf("  the replay left the paper's bands at t = %.3f s\n", r.first_outside_bands_s);
      // a table's spacing alone can do that when both models are replayed (docs/verifier.md, "The
      // contact model's own torques, replayed as a table": on the default gait they leave the bands
      // at 250 samples, not at 1000; one model replayed, they stay inside at 250)
      if (r.given_torques && default_gait && v.replay == "both" && r.t.size() < 1000)
        std::printf("  (this table has %zu samples: even the torques the contact model needs leave the bands as a 250-sample\n"
                    "  table of the default gait, and stay inside them at 1000; --samples 1000 tells the table's spacing\n"
                    "  from its torques)\n",
                    r.t.size());
    }
  }
  if (same_support && !r.given_torques && r.replay.ok && !partial) {
    std::printf("  residual support in the replay: departed from the reference's by at most %.3g N m (pitch) and %.3g N (base),\n"
                "  %.2g of its peak\n",
                r.support_change_moment, r.support_change_force, r.support_change_relative);
    if (r.support_corrected)
      std::printf("  WARNING: the residual support departed by more than %.0f %% of its peak: it corrected the replay, so the\n"
                  "  torques alone do not reproduce the motion, whatever the angle errors above say\n",
                  100 * kSupportCorrectedFraction);
    else if (!r.within_guidance)
      std::printf("  WARNING: the residual support holds the body beyond OpenSim's guidance, in the reference as in the replay:\n"
                  "  the errors above say that the forward model reproduces its reference under the same support, not that\n"
                  "  the torques alone make the body walk\n");
  }
}

/// The solver's part: IDA's counts of both runs and, with --solver-check, how much of the errors is
/// the solver's.
void printSolver(const VerifyRun& run) {
  const VerifyResult& r = run.result;
  for (const auto* s : {&r.reference, &r.replay})
    std::printf("  IDA %s: %ld steps, %ld residual and %ld Jacobian evaluations, %.2f s%s%s\n", s == &r.reference ? "reference" : "replay   ",
                s->stats.steps, s->stats.residual_evals, s->stats.jacobian_evals, s->stats.wall_time_s, s->ok ? "" : ", FAILED: ",
                s->ok ? "" : s->message.c_str());
  const json& solver_check = run.solver_check;
  if (solver_check.is_null() && r.ok())
    std::printf("  (--solver-check runs it again with a finer solver and says how much of these errors is the solver's)\n");
  if (!solver_check.is_null() && !solver_check["ok"].get<bool>())
    std::printf("  solver check: the finer run failed; how much of the errors is the solver's is not known\n");
  else if (!solver_check.is_null())
    std::printf("  solver check: with half the largest step and a tenth of the tolerance the hip and knee errors move by up\n"
                "  to %.4f deg (largest error %.4f deg there): the errors above are known to about that much\n",
                run.solver_change, solver_check["max_abs_angle_error_deg"].get<double>());
}

/// The console report of a verification (what summary.json holds, in words); returns the exit code.
int printVerification(const VerifyCli& v, const VerifyOptions& vo, const VerifyRun& run, const VerifyReport& report,
                      const std::filesystem::path& dir, bool figures, double pictures_s, double wall, bool default_gait) {
  const VerifyResult& r = run.result;
  const bool partial = report.partial;
  printReference(r, report);
  printReplay(v, vo, r, partial, default_gait);
  printSolver(run);
  if (partial) std::printf("    (not reported: the run did not end; %s)\n", report.reason.c_str());
  const bool walking = !report.reference_done || report.ground_share >= kMinWalkingGroundShare;
  std::printf("  within the paper's bands: %s%s; wall time %.2f s; wrote %s\n", partial ? "not known" : (r.within_paper_bands ? "yes" : "NO"),
              walking ? "" : ", but the reference is not walking (its support holds it up): no verification of walking", wall, dir.string().c_str());
  if (figures) std::printf("  pictures and index.html in %.2f s\n", pictures_s);
  if (partial) {
    std::cerr << "hexo: simulation failed at t = " << (r.reference.ok ? r.replay.failed_at : r.reference.failed_at)
              << " s: " << (r.reference.ok ? r.replay.message : r.reference.message) << " (results up to then kept, marked partial)\n";
    return 3;
  }
  // a reference the support holds up is not walking: its replay verifies nothing of walking
  return r.within_paper_bands && walking ? 0 : 1;
}


/// hexo verify's stages: read and check the input, run the verification (runVerification: hexo id's
/// torques or the verifier's own, replayed), write its results, draw them, report them.
int runVerify(const CommonOptions& o, const VerifyCli& v) {
  const auto t0 = std::chrono::steady_clock::now();
  Prepared p = prepare(o);  // all input is checked before anything is written
  prepareVerify(o, v, p);
  checkFrameTime(o, p.kin.t.front(), p.kin.t.back());
  OutputDir out(o.out, o.force);
  const VerifyOptions vo = verifyOptions(o, v, p);
  std::cout << "hexo verify: " << p.gait.name << ", " << p.kin.t.size() << " samples"
            << (o.cycle == "all" ? "" : ", " + o.cycle + " cycle " + fmt(p.kin.t.front()) + " to " + fmt(p.kin.t.back()) + " s");
  for (const std::string& w : p.warnings) std::cout << "\n  WARNING: " << w;  // the recording's (prepareRun)
  if (vo.contact.ground_speed != 0)
    std::cout << "\n  ground: a treadmill's belt, moving back at " << fmt(std::round(-vo.contact.ground_speed * 100) / 100)
              << " m/s (the recording's stance feet; the contact's friction acts on the slip relative to it)";
  std::cout << "\n  torques: " << (v.torques == "id" ? "hexo id's, computed here with the same options" : v.torques == "reference" ? "the verifier's own Newton-Euler torques" : v.torques);
  if (v.torques == "id" && exoFeetBound(p.id))
    std::cout << "\n  (hexo id binds each exo foot to the wearer's shoe, sharing its friction; the forward model's exo feet stand on "
                 "their own, docs/inverse_dynamics.md)";
  std::cout
            << "\n  reference (" << (v.torques == "reference" ? "all joints motion-driven" : "the motion placed on the contact model, all joints motion-driven")
            << ") ..." << std::flush;
  const VerifyRun run = runVerification(v, p, vo, &std::cout);
  const VerifyResult& r = run.result;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  VerifyReport report = verifyReport(o, v, p, vo, run, wall);
  json& summary = report.summary;
  const std::string& reason = report.reason;
  const std::vector<std::string>& warnings = report.warnings;
  const std::filesystem::path dir(o.out);
  if (!r.t.empty()) out.write("verify.csv", verifyCsv(p.sys, r));
  if (o.sto && !r.t.empty()) {
    // --sto: both motions as OpenSim motion files (the hip axis's path as pelvis_tx/ty: no pelvis-to-hip offset)
    auto motion = [&](const Eigen::MatrixXd& qh, const Eigen::MatrixXd& qe, const std::string& title) {
      GaitKinematics k;
      k.t.assign(r.t.begin(), r.t.begin() + qh.rows());
      k.q_h = qh, k.q_e = qe;
      return idMotionMot(k, Vec2<double>::Zero(), 0, SIZE_MAX, title);
    };
    out.write("verify_reference.mot", motion(r.ref_q_h, r.ref_q_e, "hexo verify reference motion"));
    if (r.sim_q_h.rows() > 0) out.write("verify_replay.mot", motion(r.sim_q_h, r.sim_q_e, "hexo verify replay motion"));
  }
  out.write("summary.json", summary.dump(2) + "\n");
  out.commit();  // the results are in place (and the folder still held) if a picture fails
  double pictures_s = 0;
  if (!o.no_figures) {
    const auto tp = std::chrono::steady_clock::now();
    const auto pics = figures::verifyFigures(dir, p.sys, p.kin, r, o.frame_time);
    pictures_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count();
    summary["pictures"] = {{"files", json::array()}, {"wall_time_s", pictures_s}};
    for (const auto& pic : pics) summary["pictures"]["files"].push_back(pic.file);
    std::vector<std::string> data{"summary.json"};
    if (!r.t.empty()) data.insert(data.begin(), "verify.csv");
    if (o.sto && !r.t.empty()) data.push_back("verify_reference.mot");
    if (o.sto && r.sim_q_h.rows() > 0) data.push_back("verify_replay.mot");
    figures::writeIndexHtml(dir, "hexo verify: " + p.gait.name, summary, warnings, pics, data);
    writeFileAtomic(dir / "summary.json", summary.dump(2) + "\n");  // again, with the pictures
  }
  if (summary["partial"].get<bool>() && r.ok()) {
    std::cerr << "hexo: " << reason << " (results kept, marked partial)\n";
    return 3;
  }
  return printVerification(v, vo, run, report, dir, !o.no_figures, pictures_s, wall, o.gait.empty());
}

}  // namespace

int main(int argc, char** argv) {
  hexo::OutputDir::cleanUpOnInterrupt();  // Ctrl-C leaves no empty results folder, no lock
  if (argc >= 3 && std::string(argv[1]) == "sweep" && std::string(argv[2]) == "plot") return hexo::cli::sweepPlotMain(argc, argv, std::cout, std::cerr);
  if (argc >= 2 && std::string(argv[1]) == "sweep") return hexo::cli::sweepMain(argc, argv, std::cout, std::cerr);  // apps/sweep.cpp
  hexo::cli::Command cmd;
  const int rc = hexo::cli::parseCommandLine(argc, argv, cmd, std::cout, std::cerr);
  if (rc >= 0) return rc;
  try {
    if (cmd.which == hexo::cli::Command::Which::Id) return runId(cmd.id);
    if (cmd.which == hexo::cli::Command::Which::Verify) return runVerify(cmd.verify, cmd.verify_only);
    if (cmd.which == hexo::cli::Command::Which::Model) return hexo::cli::runModel(cmd.model, std::cout);
  } catch (const InputError& e) {
    std::cerr << "hexo: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hexo: failed: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
