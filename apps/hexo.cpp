// hexo: command-line front end.
//   hexo id      inverse dynamics of human and exo over a gait, written as CSV
//   hexo verify  forward verification of those torques on a SUNDIALS IDA model (docs/verifier.md)
// Exit codes: 0 success (verify: every hip and knee error within the paper's bands), 1 verify: an
// error outside the bands, 2 bad input (file, option), 3 computation failed (partial results kept).
#include "cli.hpp"
#include "report.hpp"

#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/io.hpp>
#include <hexo/opensim_io.hpp>
#include <hexo/tables.hpp>
#include <hexo/system.hpp>
#include <hexo/verify.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>

namespace {

using namespace hexo;
using namespace hexo::cli;
using json = nlohmann::json;

std::string motionFitLine(const MotionFitReport& f) {
  if (!f.applied) return "  motion not fitted to the model: " + f.message + "\n";
  double worst = 0;
  int wc = 0;
  for (int c = 0; c < kNumAngles; ++c)
    if (f.max_change[static_cast<size_t>(c)] > worst) worst = f.max_change[static_cast<size_t>(c)], wc = c;
  std::ostringstream os;
  os.precision(3);
  os << "  motion fitted to the model (" << f.iterations << " iterations" << (f.converged ? "" : ", NOT converged")
     << "): angles changed by up to " << worst * kRad2Deg << " deg (" << kAngleNames[static_cast<size_t>(wc)]
     << "); loaded feet within " << f.max_stance_height * 1000 << " mm of the ground, slide " << f.max_slide * 1000 << " mm\n";
  return os.str();
}

int runId(const CommonOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const Prepared p = prepare(o);  // all input is checked before anything is written
  const IdRows sel = idRows(o, p);
  const SampleRange rows = sel.rows;
  const std::vector<CycleOut>& cycles = sel.cycles;
  prepareOutputDir(o.out, o.force);
  const IdResult r = inverseDynamics(p.sys, p.kin, p.id, p.grf.empty() ? nullptr : &p.grf);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const json summary = idSummary(o, p, r, sel, wall);
  const json& peaks = summary["torque_range"];
  const double max_strap = summary["max_strap_force_N"].get<double>();
  const std::vector<std::string> warnings = summary["warnings"].get<std::vector<std::string>>();
  const std::filesystem::path dir(o.out);
  writeFileAtomic(dir / "id.csv", idCsv(p.sys, p.kin, r, rows.first, rows.last));
  for (const CycleOut& c : cycles) writeFileAtomic(dir / c.file(), idCsv(p.sys, p.kin, r, c.rows.first, c.rows.last));
  if (o.sto) {
    const Vec2<double> hip = o.pelvis_to_hip.size() == 2 ? Vec2<double>(o.pelvis_to_hip[0], o.pelvis_to_hip[1]) : Vec2<double>::Zero();
    writeFileAtomic(dir / "id_moments.sto", idMomentsSto(r, rows.first, rows.last));
    writeFileAtomic(dir / "id_motion.mot", idMotionMot(p.kin, hip, rows.first, rows.last));
    writeFileAtomic(dir / "id_grf.mot", idGrfMot(r, false, rows.first, rows.last));
    writeFileAtomic(dir / "id_grf_exo.mot", idGrfMot(r, true, rows.first, rows.last));
  }
  writeFileAtomic(dir / "summary.json", summary.dump(2) + "\n");

  std::cout << "hexo id: " << r.samples.size() << " samples of " << p.gait.name << "\n"
            << (o.cycle == "all" || o.cycle == "each" ? "" : "  " + o.cycle + " cycle: " + fmt(p.kin.t[rows.first]) + " to " + fmt(p.kin.t[rows.last]) + " s\n");
  for (const CycleOut& c : cycles)
    std::cout << "  " << c.side << " cycle " << c.index << ": " << fmt(p.kin.t[c.rows.first]) << " to " << fmt(p.kin.t[c.rows.last])
              << " s -> " << c.file() << "\n";
  std::cout << "  model " << p.model_path << "\n"
            << "  torso: " << torsoMotion(p, true) << "\n"
            << (p.id.horizontal == HorizontalSplit::TowardPivot
                    ? "  double support's forces aim " + fmt(std::round(p.id.pivot_height * 1000) / 1000) + " m above the wearer's centre of mass, " +
                          fmt(std::round(p.id.pivot_height_exo * 1000) / 1000) + " m above the exo's\n"
                    : "")
            << (p.id.horizontal == HorizontalSplit::TowardPivot && std::isnan(o.pivot_height) &&
                        !(p.id.pivot_height >= 0 && p.id.pivot_height <= 1)
                    ? "  WARNING: the pivot point estimated from this gait's single support is not within 1 m above the centre of\n"
                      "  mass (the real trial's: 0.28 m); its double-support forces may be far off: check the recording or give\n"
                      "  --pivot-height\n"
                    : "")
            << motionFitLine(p.kin.fit);
  {
    const json& ev = summary["events"];
    std::cout << "  gait events from " << ev["from"].get<std::string>() << ":";
    for (const json& c : ev["cycles"]) {
      std::cout << " double support";
      for (const json& d : c["double_support_percent"]) std::cout << " " << fmt(std::round(d.get<double>() * 10) / 10) << " %";
      std::cout << " of the cycle from " << fmt(c["time_range_s"][0].get<double>()) << " s;";
    }
    std::cout << (ev["cycles"].empty() ? " no complete right cycle\n" : "\n");
  }
  for (const std::string& w : warnings) std::cout << "  WARNING: " << w << "\n";
  std::cout
            << "  mean speed " << p.kin.speed << " m/s, max strap force " << max_strap << " N\n"
            << "  joint torque range:         human (N m)        human (N m/kg)        exo (N m)\n";
  for (int j = 0; j < 6; ++j) {
    const auto& h = peaks["human"][kJointNames[static_cast<size_t>(j)]];
    const auto& e = peaks["exo"][kJointNames[static_cast<size_t>(j)]];
    std::printf("    %-8s %8.1f .. %-8.1f %6.2f .. %-6.2f %8.2f .. %-8.2f\n", kJointNames[static_cast<size_t>(j)], h["min_Nm"].get<double>(),
                h["max_Nm"].get<double>(), h["min_Nm_per_kg"].get<double>(), h["max_Nm_per_kg"].get<double>(), e["min_Nm"].get<double>(),
                e["max_Nm"].get<double>());
  }
  const json& pc = summary["physical_checks"];
  for (const char* who : {"human", "exo"})
    std::printf("  %-5s base residual: peak %.1f N, %.1f N m (OpenSim's guidance %.0f N, %.0f N m)%s\n", who,
                pc[who]["residual_force_N"]["max"].get<double>(), pc[who]["residual_moment_Nm"]["max"].get<double>(), kResidualForceGuide,
                kResidualMomentGuide,
                p.grf.empty() ? "" : (std::string(who) == "human" ? ": measured reactions; kinematics, model and plates disagree by this" : ""));
  std::cout
            << "  wrote " << (dir / "id.csv").string() << (cycles.empty() ? "" : ", the " + std::to_string(cycles.size()) + " cycles' files")
            << (o.sto ? ", id_moments.sto, id_motion.mot, id_grf.mot, id_grf_exo.mot" : "")
            << " and " << (dir / "summary.json").string() << " in " << wall << " s\n";
  return 0;
}


int runVerify(const CommonOptions& o, const VerifyCli& v) {
  const auto t0 = std::chrono::steady_clock::now();
  Prepared p = prepare(o);  // all input is checked before anything is written
  prepareVerify(o, v, p);
  prepareOutputDir(o.out, o.force);
  const VerifyOptions vo = verifyOptions(o, v);
  std::cout << "hexo verify: " << p.gait.name << ", " << p.kin.t.size() << " samples"
            << (o.cycle == "all" ? "" : ", " + o.cycle + " cycle " + fmt(p.kin.t.front()) + " to " + fmt(p.kin.t.back()) + " s")
            << "\n  reference (all joints motion-driven) ..." << std::flush;
  const VerifyRun run = runVerification(v, p, vo, &std::cout);
  const VerifyResult& r = run.result;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const json summary = verifySummary(o, v, p, vo, run, wall);
  const json& support = summary["residual_support"];
  const json& solver_check = summary["solver_check"];
  const double solver_change = run.solver_change;
  const double ground_share = summary["ground_share_of_weight"].get<double>();
  const bool same_support = vo.replay_support == ReplaySupport::Same;
  const bool partial = summary["partial"].get<bool>();
  const std::filesystem::path dir(o.out);
  if (!r.t.empty()) writeFileAtomic(dir / "verify.csv", verifyCsv(p.sys, r));
  writeFileAtomic(dir / "summary.json", summary.dump(2) + "\n");

  std::printf("  Newton-Euler vs DAE torques on the reference: max |diff| %.2e N m\n", r.ne_vs_dae_max_abs_diff);
  std::printf("  residual support: human pitch %.1f N m max, base %.1f N max; exo pitch %.1f N m, base %.1f N\n",
              support["human"]["pitch_moment_max_abs_Nm"].get<double>(), support["human"]["base_force_max_N"].get<double>(),
              support["exo"]["pitch_moment_max_abs_Nm"].get<double>(), support["exo"]["base_force_max_N"].get<double>());
  std::printf("  the ground carries %.0f %% of the weight on average over the reference\n", 100 * ground_share);
  if (ground_share < 0.5)
    std::printf("  WARNING: the residual support carries most of the weight: the model does not fit this motion (for a\n"
                "  recording: segments shorter than the subject's), so the reference is not walking and the replay\n"
                "  below says little about walking\n");
  std::printf("  replay (hips and knees torque-driven: %s; residual support: %s)\n", v.replay.c_str(),
              same_support ? "the reference's elements" : "as recorded, open loop");
  std::printf("    %-6s %-7s %9s %9s %9s   paper band\n", "", "joint", "min deg", "max deg", "rms deg");
  for (int s = 0; s < 2; ++s)
    for (int j = 0; j < 4; ++j) {
      const AngleError& e = r.error[static_cast<size_t>(s)][static_cast<size_t>(j)];
      const double* band = j % 2 == 0 ? kPaperHipBand : kPaperKneeBand;
      std::printf("    %-6s %-7s %9.4f %9.4f %9.4f   %.1f .. %.1f\n", s == 0 ? "human" : "exo", kVerifiedJoints[static_cast<size_t>(j)], e.min,
                  e.max, e.rms, band[0], band[1]);
    }
  if (same_support && r.replay.ok) {
    std::printf("  residual support in the replay: departed from the reference's by at most %.3g N m (pitch) and %.3g N (base),\n"
                "  %.2g of its peak\n",
                r.support_change_moment, r.support_change_force, r.support_change_relative);
    if (r.support_corrected)
      std::printf("  WARNING: the residual support departed by more than %.0f %% of its peak: it corrected the replay, so the\n"
                  "  torques alone do not reproduce the motion, whatever the angle errors above say\n",
                  100 * kSupportCorrectedFraction);
  }
  for (const auto* s : {&r.reference, &r.replay})
    std::printf("  IDA %s: %ld steps, %ld residual and %ld Jacobian evaluations, %.2f s%s%s\n", s == &r.reference ? "reference" : "replay   ",
                s->stats.steps, s->stats.residual_evals, s->stats.jacobian_evals, s->stats.wall_time_s, s->ok ? "" : ", FAILED: ",
                s->ok ? "" : s->message.c_str());
  if (solver_check.is_null() && r.ok())
    std::printf("  (--solver-check runs it again with a finer solver and says how much of these errors is the solver's)\n");
  if (!solver_check.is_null())
    std::printf("  solver check: with half the largest step and a tenth of the tolerance the hip and knee errors move by up\n"
                "  to %.4f deg (largest error %.4f deg there): the errors above are known to about that much\n",
                solver_change, solver_check["max_abs_angle_error_deg"].get<double>());
  std::printf("  within the paper's bands: %s; wall time %.2f s; wrote %s\n", r.within_paper_bands ? "yes" : "NO", wall, dir.string().c_str());
  if (partial) {
    std::cerr << "hexo: simulation failed at t = " << (r.reference.ok ? r.replay.failed_at : r.reference.failed_at)
              << " s: " << (r.reference.ok ? r.replay.message : r.reference.message) << " (results up to then kept, marked partial)\n";
    return 3;
  }
  return r.within_paper_bands ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  hexo::cli::Command cmd;
  const int rc = hexo::cli::parseCommandLine(argc, argv, cmd, std::cout, std::cerr);
  if (rc >= 0) return rc;
  try {
    if (cmd.which == hexo::cli::Command::Which::Id) return runId(cmd.id);
    if (cmd.which == hexo::cli::Command::Which::Verify) return runVerify(cmd.verify, cmd.verify_only);
  } catch (const InputError& e) {
    std::cerr << "hexo: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hexo: failed: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
