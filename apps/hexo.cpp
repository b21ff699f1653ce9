// hexo: command-line front end.
//   hexo id      inverse dynamics of human and exo over a gait, written as CSV
//   hexo verify  forward verification of those torques on a SUNDIALS IDA model (docs/verifier.md)
// Exit codes: 0 success (verify: every hip and knee error within the paper's bands), 1 verify: an
// error outside the bands, 2 bad input (file, option), 3 computation failed (partial results kept).
#include "cli.hpp"
#include "figures.hpp"

#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/io.hpp>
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
#include <optional>
#include <sstream>

namespace {

using namespace hexo;
using namespace hexo::cli;
using json = nlohmann::json;

/// What happens to the torso inside the wearer's upper body (IdOptions::torso_motion).
std::string torsoMotion(const Prepared& p, bool id) {
  if (!p.sys.torso) return "none: the model has no <hexo:torso>, the upper body is rigid";
  if (!id) return "none: the forward model's upper body is one rigid body (the torso at its lumped angle)";
  if (p.kin.lumbar.rows() == 0) return "none: the recording has no lumbar angle (lumbar_extension, or --column lumbar=...), the upper body is rigid";
  return "the recorded lumbar angle turns the model's torso about its lumbar joint";
}

json parameters(const CommonOptions& o, const Prepared& p, bool id) {
  json straps = json::array();
  for (const Strap& s : p.sys.straps)
    straps.push_back({{"name", s.name}, {"stiffness_N_per_m", s.stiffness}, {"damping_Ns_per_m", s.damping}});
  json pivot = nullptr;  // --ds-horizontal pivot: where double support's forces aim
  if (p.id.horizontal == HorizontalSplit::TowardPivot)
    pivot = {{"human_m_above_com", p.id.pivot_height},
             {"exo_m_above_com", p.id.pivot_height_exo},
             {"from", std::isnan(o.pivot_height) ? "the gait's single support (virtualPivotHeights)" : "--pivot-height"}};
  return {{"model", p.model_path},
          {"gait", p.gait.name},
          {"samples", p.kin.t.size()},
          {"exo_delay_s", o.exo_delay},
          {"split", o.split},
          {"ds_horizontal", o.ds_horizontal},
          {"virtual_pivot", pivot},
          {"load_share", o.load_share},
          {"straps_in_inverse_dynamics", !o.no_straps},
          {"straps", straps},
          {"contact_height_m", o.contact_height},
          {"ground_reactions", o.grf.empty() ? json("split of the base load (Ren et al. 2008)") : json(o.grf)},
          {"input_cutoff_Hz", o.input_cutoff},
          {"column_map", o.columns},
          {"angle_unit", o.angle_unit},
          {"time_column", o.time_column.empty() ? std::string("time") : o.time_column},
          {"torso_motion", torsoMotion(p, id)}};
}

/// What fitting the motion to the model changed, and how the result sits on the ground.
json motionFit(const MotionFitReport& f) {
  if (!f.applied) return {{"applied", false}, {"reason", f.message}};
  json change;
  for (int c = 0; c < kNumAngles; ++c)
    change[kAngleNames[static_cast<size_t>(c)]] = {{"rms_deg", f.rms_change[static_cast<size_t>(c)] * kRad2Deg},
                                                    {"max_deg", f.max_change[static_cast<size_t>(c)] * kRad2Deg}};
  return {{"applied", true},
          {"iterations", f.iterations},
          {"converged", f.converged},
          {"angle_change", change},
          {"base_change_m", {{"rms", f.rms_base_change}, {"max", f.max_base_change}}},
          {"max_loaded_foot_height_mm", f.max_stance_height * 1000},
          {"max_penetration_mm", f.max_penetration * 1000},
          {"max_slide_mm", f.max_slide * 1000},
          {"belt_speed_m_per_s", f.belt_speed}};
}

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

/// Minimum and maximum of each joint torque of wearer and exo over the samples [rows.first, rows.last].
json torqueRange(const IdResult& r, SampleRange rows, double human_mass, double exo_mass) {
  json peaks;
  for (const char* who : {"human", "exo"}) {
    for (int j = 0; j < 6; ++j) {
      double lo = 1e300, hi = -1e300;
      for (size_t k = rows.first; k <= rows.last; ++k) {
        const IdSample& s = r.samples[k];
        const double v = (std::string(who) == "human" ? s.tau_h : s.tau_e)[static_cast<size_t>(j)];
        lo = std::min(lo, v), hi = std::max(hi, v);
      }
      const double mass = std::string(who) == "human" ? human_mass : exo_mass;
      peaks[who][kJointNames[static_cast<size_t>(j)]] = {{"min_Nm", lo}, {"max_Nm", hi}, {"min_Nm_per_kg", lo / mass}, {"max_Nm_per_kg", hi / mass}};
    }
  }
  return peaks;
}

/// --frame-time must fall inside the range the command writes.
void checkFrameTime(const CommonOptions& o, double t0, double t1) {
  if (!std::isnan(o.frame_time) && (o.frame_time < t0 - 1e-9 || o.frame_time > t1 + 1e-9))
    throw InputError("--frame-time " + fmt(o.frame_time) + ": outside the written time range, expected " + fmt(t0) + " to " + fmt(t1) + " s");
}

/// OpenSim's guidance for a usable simulation's residuals (Hicks et al. 2015; OpenSim's RRA docs):
/// peak residual forces below 10-20 N, moments below 75 N m. hexo checks the upper ends.
constexpr double kResidualForceGuide = 20.0, kResidualMomentGuide = 75.0;

/// The ground reactions and base residuals of the samples [rows.first, rows.last] judged as a
/// biomechanist would: per model the residual's peak and RMS against OpenSim's guidance, how often a
/// foot's centre of pressure or friction had to be clipped (IdOptions::feasible_grf). Adds warnings.
json physicalChecks(const Prepared& p, const IdResult& r, SampleRange rows, std::vector<std::string>& warnings) {
  json out;
  const double n = static_cast<double>(rows.last - rows.first + 1);
  for (int who = 0; who < 2; ++who) {
    double fmax = 0, mmax = 0, f2 = 0, m2 = 0;
    int loaded = 0, cop = 0, friction = 0;
    for (size_t k = rows.first; k <= rows.last; ++k) {
      const IdSample& s = r.samples[k];
      const Vec3<double>& res = who == 0 ? s.residual_h : s.residual_e;
      fmax = std::max(fmax, res.head<2>().norm()), mmax = std::max(mmax, std::abs(res[2]));
      f2 += res.head<2>().squaredNorm(), m2 += res[2] * res[2];
      for (const FootReaction& f : who == 0 ? s.grf_h : s.grf_e)
        if (f.loaded) ++loaded, cop += f.cop_clipped, friction += f.friction_clipped;
    }
    const char* name = who == 0 ? "human" : "exo";
    const bool within = fmax <= kResidualForceGuide && mmax <= kResidualMomentGuide;
    out[name] = {{"residual_force_N", {{"max", fmax}, {"rms", std::sqrt(f2 / n)}, {"max_over_guidance", fmax / kResidualForceGuide}}},
                 {"residual_moment_Nm", {{"max", mmax}, {"rms", std::sqrt(m2 / n)}, {"max_over_guidance", mmax / kResidualMomentGuide}}},
                 {"within_guidance", within},
                 {"loaded_foot_samples", loaded},
                 {"cop_clipped_to_the_foot", cop},
                 {"friction_clipped", friction}};
    if (!within)
      warnings.push_back(std::string("the ") + name + "'s base residual reaches " + fmt(std::round(fmax * 10) / 10) + " N and " +
                         fmt(std::round(mmax * 10) / 10) + " N m, beyond OpenSim's guidance (" + fmt(kResidualForceGuide) + " N, " +
                         fmt(kResidualMomentGuide) + " N m): the motion needs forces the feet cannot give");
    if (p.grf.empty() && loaded > 0 && (cop > 0.05 * loaded || friction > 0.05 * loaded))
      warnings.push_back(std::string("the ") + name + "'s ground reactions had to be clipped to what the feet can give: centre of pressure in " +
                         std::to_string(cop) + " and friction (mu " + fmt(p.id.mu) + ") in " + std::to_string(friction) + " of " +
                         std::to_string(loaded) + " loaded foot samples (the rest is the base residual)");
  }
  out["guidance"] = {{"force_N", kResidualForceGuide}, {"moment_Nm", kResidualMomentGuide}};
  out["feasible_ground_reactions"] = p.grf.empty() ? json(p.id.feasible_grf) : json("measured reactions, as recorded");
  return out;
}

/// Where the gait events came from and what they give: per cycle of the right foot (the whole
/// periodic gait, or each complete cycle of a recording), its double-support periods as % of the
/// cycle. Walking has two per cycle of about 10 % each; detected events outside 5-25 %, or not two,
/// get a warning.
json eventsCheck(const CommonOptions& o, const Prepared& p, std::vector<std::string>& warnings) {
  const std::string source = !o.grf.empty() ? "the force plates (20 N)" : !o.events.empty() ? "--events" : p.gait.has_events ? "the gait's own"
                                                                                                                           : "the feet's heights (detected)";
  std::vector<SampleRange> cycles;
  if (p.kin.period > 0) cycles.push_back({0, p.kin.t.size() - 1});
  else cycles = gaitCycles(p.kin, 0);
  json list = json::array();
  bool odd = false;
  for (const SampleRange& c : cycles) {
    const double T = p.kin.period > 0 ? p.kin.period : p.kin.t[c.last] - p.kin.t[c.first];
    const double dt = p.kin.period > 0 ? p.kin.period / static_cast<double>(p.kin.t.size()) : 0;
    std::vector<double> ds;
    double run = 0;
    for (size_t k = c.first; k <= c.last; ++k) {
      const double step = dt > 0 ? dt : (k < c.last ? p.kin.t[k + 1] - p.kin.t[k] : 0.0);
      if (p.kin.support[k].doubleSupport()) run += step;
      else if (run > 0) ds.push_back(100 * run / T), run = 0;
    }
    if (run > 0) {
      // a periodic gait's double support over the cycle's end joins its start
      if (p.kin.period > 0 && !ds.empty() && p.kin.support[c.first].doubleSupport()) ds.front() += 100 * run / T;
      else ds.push_back(100 * run / T);
    }
    bool ok = ds.size() == 2;
    for (double d : ds) ok = ok && d >= 5 && d <= 25;
    odd = odd || !ok;
    list.push_back({{"time_range_s", {p.kin.t[c.first], p.kin.t[c.last]}}, {"double_support_percent", ds}, {"plausible", ok}});
  }
  if (odd && o.grf.empty() && o.events.empty() && !p.gait.has_events)
    warnings.push_back("the gait events found from the feet's heights are implausible (walking has two double supports of 5-25 % per "
                       "cycle; see summary.json, events): give them with --events");
  return {{"from", source}, {"cycles", list}};
}

/// One complete gait cycle that `hexo id --cycle each` writes a file of.
struct CycleOut {
  std::string side;
  int index = 0;  // 1, 2, ... per side
  SampleRange rows;
  std::string file() const { return "id_" + side + "_" + std::to_string(index) + ".csv"; }
};

int runId(const CommonOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  Prepared p = prepare(o);  // all input is checked before anything is written
  SampleRange rows{0, p.kin.t.size() - 1};
  std::vector<CycleOut> cycles;  // --cycle each
  if (o.cycle == "each") {
    for (int side = 0; side < 2; ++side) {
      int i = 0;
      for (const SampleRange& c : gaitCycles(p.kin, side)) cycles.push_back({side ? "left" : "right", ++i, c});
    }
    if (cycles.empty()) throw InputError(p.gait.name + ": --cycle each: no complete gait cycle of either foot in the recording");
  } else if (o.cycle != "all") {
    rows = gaitCycle(p.kin, o.cycle == "left" ? 1 : 0);
  }
  std::optional<figures::MomentTable> compare;
  if (!o.compare.empty()) {
    if (o.no_figures) throw InputError("--compare draws into the torque plots; it cannot go with --no-figures");
    compare = figures::readMomentTable(o.compare);
  }
  checkFrameTime(o, p.kin.t[rows.first], p.kin.t[rows.last]);
  prepareOutputDir(o.out, o.force);
  const IdResult r = inverseDynamics(p.sys, p.kin, p.id, p.grf.empty() ? nullptr : &p.grf);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const json peaks = torqueRange(r, rows, p.sys.human.totalMass(), p.sys.exo.totalMass());
  double max_strap = 0;
  for (size_t k = rows.first; k <= rows.last; ++k)
    for (const StrapReaction& sr : r.samples[k].straps) max_strap = std::max(max_strap, sr.F_E.norm());
  json summary = {{"command", "id"},
                  {"parameters", parameters(o, p, true)},
                  {"mean_speed_m_per_s", p.kin.speed},
                  {"motion_fit", motionFit(p.kin.fit)},
                  {"cycle", o.cycle},
                  {"written_time_range_s", {p.kin.t[rows.first], p.kin.t[rows.last]}},
                  {"torque_range", peaks},
                  {"max_strap_force_N", max_strap},
                  {"max_base_residual_N", r.max_residual_force},
                  {"max_base_residual_Nm", r.max_residual_moment},
                  {"wall_time_s", wall}};
  std::vector<std::string> warnings = p.warnings;
  if (p.id.horizontal == HorizontalSplit::TowardPivot && std::isnan(o.pivot_height) && !(p.id.pivot_height >= 0 && p.id.pivot_height <= 1))
    warnings.push_back("the pivot point estimated from this gait's single support is not within 1 m above the centre of mass (the "
                       "real trial's: 0.28 m); its double-support forces may be far off: check the recording or give --pivot-height");
  summary["physical_checks"] = physicalChecks(p, r, rows, warnings);
  summary["events"] = eventsCheck(o, p, warnings);
  summary["warnings"] = warnings;
  if (o.cycle == "each") {
    json list = json::array();
    for (const CycleOut& c : cycles)
      list.push_back({{"side", c.side}, {"index", c.index}, {"file", c.file()},
                      {"time_range_s", {p.kin.t[c.rows.first], p.kin.t[c.rows.last]}}, {"torque_range", torqueRange(r, c.rows, p.sys.human.totalMass(), p.sys.exo.totalMass())}});
    summary["cycles"] = list;
  }
  summary["parameters"]["compare"] = o.compare.empty() ? json(nullptr) : json(o.compare);
  const std::filesystem::path dir(o.out);
  writeFileAtomic(dir / "id.csv", idCsv(p.sys, p.kin, r, rows.first, rows.last));
  std::vector<std::string> data{"id.csv", "summary.json"};
  for (const CycleOut& c : cycles) writeFileAtomic(dir / c.file(), idCsv(p.sys, p.kin, r, c.rows.first, c.rows.last)), data.push_back(c.file());
  writeFileAtomic(dir / "summary.json", summary.dump(2) + "\n");  // the results are kept if a picture fails
  double pictures_s = 0;
  if (!o.no_figures) {
    const auto tp = std::chrono::steady_clock::now();
    const bool one_cycle = p.kin.period > 0 || o.cycle == "right" || o.cycle == "left";
    const auto pics = figures::idFigures(dir, p.sys, p.kin, r, rows, compare ? &*compare : nullptr, one_cycle, o.frame_time);
    pictures_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count();
    summary["pictures"] = {{"files", json::array()}, {"wall_time_s", pictures_s}};
    for (const auto& pic : pics) summary["pictures"]["files"].push_back(pic.file);
    figures::writeIndexHtml(dir, "hexo id: " + p.gait.name, summary, warnings, pics, data);
    writeFileAtomic(dir / "summary.json", summary.dump(2) + "\n");  // again, with the pictures
  }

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
            << " and " << (dir / "summary.json").string() << " in " << wall << " s\n";
  if (!o.no_figures) std::cout << "  pictures and index.html in " << pictures_s << " s\n";
  return 0;
}


/// Ground force [Fx, Fy] in one frame of the DAE, its contact points summed (in body order; the
/// ground is y = 0, so the tangential force is Fx): on each model [human, exo], all its contact
/// points, and on each foot [human r, human l, exo r, exo l].
struct GroundForces {
  std::array<Vec2<double>, 2> model{Vec2<double>::Zero(), Vec2<double>::Zero()};
  std::array<Vec2<double>, 4> foot{Vec2<double>::Zero(), Vec2<double>::Zero(), Vec2<double>::Zero(), Vec2<double>::Zero()};
};
GroundForces groundForces(const System& sys, const SimFrame& fr) {
  GroundForces out;
  size_t ci = 0;
  for (int s = 0; s < 2; ++s) {
    const Model& m = s == 0 ? sys.human : sys.exo;
    const Segments& seg = s == 0 ? sys.human_seg : sys.exo_seg;
    for (int b = 0; b < m.nb(); ++b)
      for (size_t p = 0; p < m.body(b).contacts.size(); ++p, ++ci) {
        out.model[static_cast<size_t>(s)] += fr.contact_force[ci];
        for (int side = 0; side < 2; ++side)
          if (b == seg.foot(side)) out.foot[static_cast<size_t>(2 * s + side)] += fr.contact_force[ci];
      }
  }
  return out;
}

std::string verifyCsv(const System& sys, const VerifyResult& r) {
  std::ostringstream os;
  os << "time_s";
  for (const char* who : {"human", "exo"})
    for (const char* j : kVerifiedJoints) os << "," << who << "_" << j << "_ref_deg," << who << "_" << j << "_sim_deg," << who << "_" << j << "_err_deg";
  for (const char* who : {"human", "exo"})
    for (const char* j : kJointNames) os << "," << who << "_" << j << "_torque_ne_Nm," << who << "_" << j << "_torque_dae_Nm";
  os << ",human_support_moment_Nm,exo_support_moment_Nm,human_support_Fx_N,human_support_Fy_N,exo_support_Fx_N,exo_support_Fy_N";
  os << ",human_base_x_m,human_base_y_m,exo_base_x_m,exo_base_y_m,grf_human_Fy_N,grf_exo_Fy_N";
  // reference and replay, side by side: each strap's force on the exo, each foot's ground force,
  // and the residual support in the replay
  for (const Strap& st : sys.straps) {
    const std::string name = st.name.rfind("strap", 0) == 0 ? st.name : "strap_" + st.name;
    for (const char* run : {"ref", "sim"}) os << "," << name << "_on_exo_" << run << "_Fx_N," << name << "_on_exo_" << run << "_Fy_N";
  }
  for (const char* who : {"human", "exo"})
    for (const char* side : {"r", "l"})
      for (const char* run : {"ref", "sim"}) os << ",grf_" << who << "_" << side << "_" << run << "_Fx_N,grf_" << who << "_" << side << "_" << run << "_Fy_N";
  os << ",human_support_moment_sim_Nm,exo_support_moment_sim_Nm,human_support_sim_Fx_N,human_support_sim_Fy_N,exo_support_sim_Fx_N,exo_support_sim_Fy_N\n";
  std::vector<size_t> output_frame;  // index of each output time among the reference's frames
  for (size_t f = 0; f < r.reference.frames.size(); ++f)
    if (r.reference.frames[f].is_output) output_frame.push_back(f);
  const int n = static_cast<int>(r.t.size());
  for (int k = 0; k < n; ++k) {
    const bool sim = k < r.sim_q_h.rows();
    os << fmt(r.t[static_cast<size_t>(k)]);
    for (int s = 0; s < 2; ++s)
      for (int c : kVerifiedCoords) {
        const double ref = (s == 0 ? r.ref_q_h : r.ref_q_e)(k, c) * kRad2Deg;
        os << "," << fmt(ref);
        if (sim) {
          const double v = (s == 0 ? r.sim_q_h : r.sim_q_e)(k, c) * kRad2Deg;
          os << "," << fmt(v) << "," << fmt(v - ref);
        } else {
          os << ",,";
        }
      }
    for (int s = 0; s < 2; ++s)
      for (int j = 0; j < 6; ++j) os << "," << fmt((s == 0 ? r.tau_ne_h : r.tau_ne_e)(k, j)) << "," << fmt((s == 0 ? r.tau_dae_h : r.tau_dae_e)(k, j));
    os << "," << fmt(r.support_moment(k, 0)) << "," << fmt(r.support_moment(k, 1));
    for (int c = 0; c < 4; ++c) os << "," << fmt(r.support_force(k, c));
    os << "," << fmt(r.ref_q_h(k, kBaseX)) << "," << fmt(r.ref_q_h(k, kBaseY)) << "," << fmt(r.ref_q_e(k, kBaseX)) << "," << fmt(r.ref_q_e(k, kBaseY));
    const SimFrame& ref = r.reference.frames[output_frame[static_cast<size_t>(k)]];
    const GroundForces gr = groundForces(sys, ref);
    os << "," << fmt(gr.model[0].y()) << "," << fmt(gr.model[1].y());
    const SimFrame* rep = static_cast<size_t>(k) < r.replay.frames.size() ? &r.replay.frames[static_cast<size_t>(k)] : nullptr;
    auto pair = [&](const Vec2<double>* v) {
      if (v) os << "," << fmt(v->x()) << "," << fmt(v->y());
      else os << ",,";
    };
    for (size_t j = 0; j < sys.straps.size(); ++j) pair(&ref.spring_force[j]), pair(rep ? &rep->spring_force[j] : nullptr);
    const GroundForces gs = rep ? groundForces(sys, *rep) : GroundForces{};
    for (size_t i = 0; i < 4; ++i) pair(&gr.foot[i]), pair(rep ? &gs.foot[i] : nullptr);
    for (int s = 0; s < 2; ++s) os << "," << (rep ? fmt(rep->angle_moment[static_cast<size_t>(s)]) : "");
    for (int s = 0; s < 2; ++s) pair(rep ? &rep->support_force[static_cast<size_t>(s)] : nullptr);
    os << "\n";
  }
  return os.str();
}

int runVerify(const CommonOptions& o, const VerifyCli& v) {
  const auto t0 = std::chrono::steady_clock::now();
  Prepared p = prepare(o);  // all input is checked before anything is written
  checkVerifyInput(o, v, p);
  if (o.cycle != "all") p.kin = sliceKinematics(p.kin, gaitCycle(p.kin, o.cycle == "left" ? 1 : 0));
  checkFrameTime(o, p.kin.t.front(), p.kin.t.back());
  prepareOutputDir(o.out, o.force);
  VerifyOptions vo;
  vo.sim.rtol = v.rtol;
  vo.sim.max_step = v.max_step;
  vo.sim.max_steps = v.max_steps;
  vo.torque_scale = v.torque_scale;
  vo.id_straps = !(v.id_no_straps || o.no_straps);
  vo.id_mass_link = v.wrong_mass_link;
  vo.id_mass_factor = v.wrong_mass_factor;
  vo.support_omega = v.support_omega;
  vo.replay_support = v.replay_support == "recorded" ? ReplaySupport::Recorded : ReplaySupport::Same;
  for (int j = 0; j < 4; ++j) {
    vo.replay_torque[0][static_cast<size_t>(j)] = v.replay != "exo";
    vo.replay_torque[1][static_cast<size_t>(j)] = v.replay != "human";
  }
  std::cout << "hexo verify: " << p.gait.name << ", " << p.kin.t.size() << " samples"
            << (o.cycle == "all" ? "" : ", " + o.cycle + " cycle " + fmt(p.kin.t.front()) + " to " + fmt(p.kin.t.back()) + " s")
            << "\n  reference (all joints motion-driven) ..." << std::flush;
  const VerifyResult r = verify(p.sys, p.kin, vo);
  std::cout << (r.reference.ok ? " done" : " FAILED") << "\n";
  // --solver-check: the same verification with a finer solver; how far the hip and knee errors
  // move between the two is the part of them that the solver, not the torques, makes
  json solver_check = nullptr;
  double solver_change = 0;
  if (v.solver_check && r.ok()) {
    VerifyOptions fine = vo;
    fine.sim.max_step = vo.sim.max_step / 2;
    fine.sim.rtol = vo.sim.rtol / 10;
    std::cout << "  solver check (largest step " << fine.sim.max_step * 1e3 << " ms, rtol " << fine.sim.rtol << ") ..." << std::flush;
    const VerifyResult r2 = verify(p.sys, p.kin, fine);
    const auto rows = std::min(r.sim_q_h.rows(), r2.sim_q_h.rows());
    auto error = [](const Eigen::MatrixXd& sim, const Eigen::MatrixXd& ref, Eigen::Index k, int c) { return sim(k, c) - ref(k, c); };
    for (Eigen::Index k = 0; k < rows; ++k)
      for (int c : kVerifiedCoords)
        solver_change = std::max({solver_change, kRad2Deg * std::abs(error(r2.sim_q_h, r2.ref_q_h, k, c) - error(r.sim_q_h, r.ref_q_h, k, c)),
                                  kRad2Deg * std::abs(error(r2.sim_q_e, r2.ref_q_e, k, c) - error(r.sim_q_e, r.ref_q_e, k, c))});
    solver_check = {{"max_step_s", fine.sim.max_step}, {"rtol", fine.sim.rtol}, {"ok", r2.ok()},
                    {"max_abs_angle_error_deg", r2.max_abs_error_deg}, {"within_paper_bands", r2.within_paper_bands},
                    {"error_change_max_deg", solver_change}};
    std::cout << (r2.ok() ? " done" : " FAILED") << "\n";
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // How much of the weight the ground carries in the reference, on average over the cycle: a
  // model that does not fit the recorded motion (legs too short for the measured pelvis path)
  // hangs on the residual support instead of walking, and then a replay means little.
  double ground_sum = 0;
  int ground_n = 0;
  for (const SimFrame& f : r.reference.frames)
    if (f.is_output) {
      const GroundForces gf = groundForces(p.sys, f);
      ground_sum += gf.model[0].y() + gf.model[1].y(), ++ground_n;
    }
  const double weight = (p.sys.human.totalMass() + p.sys.exo.totalMass()) * std::abs(p.sys.human.gravity().y());
  const double ground_share = ground_n > 0 ? ground_sum / ground_n / weight : 0.0;
  json errors, support;
  for (int s = 0; s < 2; ++s)
    for (int j = 0; j < 4; ++j) {
      const AngleError& e = r.error[static_cast<size_t>(s)][static_cast<size_t>(j)];
      errors[s == 0 ? "human" : "exo"][kVerifiedJoints[static_cast<size_t>(j)]] = {{"min", e.min}, {"max", e.max}, {"rms", e.rms}};
    }
  for (int s = 0; s < 2; ++s) {
    double mmax = 0, fmax = 0, mrms = 0;
    for (int k = 0; k < r.support_moment.rows(); ++k) {
      mmax = std::max(mmax, std::abs(r.support_moment(k, s)));
      mrms += r.support_moment(k, s) * r.support_moment(k, s);
      fmax = std::max(fmax, Vec2<double>(r.support_force(k, 2 * s), r.support_force(k, 2 * s + 1)).norm());
    }
    mrms = r.support_moment.rows() ? std::sqrt(mrms / static_cast<double>(r.support_moment.rows())) : 0;
    support[s == 0 ? "human" : "exo"] = {{"pitch_moment_max_abs_Nm", mmax}, {"pitch_moment_rms_Nm", mrms}, {"base_force_max_N", fmax}};
  }
  const bool same_support = vo.replay_support == ReplaySupport::Same;
  support["in_replay"] = same_support ? "the reference's own elements: pitch motions and base spring-dampers to the same path"
                                      : "the moments and forces they applied in the reference, as functions of time (open loop)";
  support["replay_change"] = same_support ? json{{"pitch_moment_max_abs_Nm", r.support_change_moment},
                                                {"base_force_max_abs_N", r.support_change_force},
                                                {"largest_fraction_of_peak", r.support_change_relative},
                                                {"support_corrected_the_replay", r.support_corrected}}
                                          : json(nullptr);
  auto stats = [](const SimResult& s) {
    return json{{"ok", s.ok}, {"steps", s.stats.steps}, {"residual_evals", s.stats.residual_evals},
                {"jacobian_evals", s.stats.jacobian_evals}, {"nonlinear_iters", s.stats.nonlinear_iters},
                {"error_test_fails", s.stats.error_test_fails}, {"wall_time_s", s.stats.wall_time_s},
                {"failed_at_s", s.ok ? json(nullptr) : json(s.failed_at)}, {"message", s.message}};
  };
  json params = parameters(o, p, false);
  params["cycle"] = o.cycle;
  params["time_range_s"] = {p.kin.t.front(), p.kin.t.back()};
  params["rtol"] = v.rtol;
  params["max_step_s"] = v.max_step;
  params["max_steps"] = v.max_steps;
  params["replay_torque_driven"] = v.replay;
  params["support_omega_rad_per_s"] = v.support_omega;
  params["replay_support"] = v.replay_support;
  params["torque_scale"] = v.torque_scale;
  params["wrong_mass_link"] = v.wrong_mass_link;
  params["wrong_mass_factor"] = v.wrong_mass_factor;
  const ContactParams& c = vo.contact;
  params["contact"] = {{"stiffness_N_per_m_1_5", c.stiffness}, {"exponent", c.exponent}, {"damping_Ns_per_m", c.damping},
                       {"ramp_depth_m", c.depth}, {"mu_static", c.mu_static}, {"mu_dynamic", c.mu_dynamic},
                       {"v_stiction_m_per_s", c.v_stiction}, {"v_friction_m_per_s", c.v_friction}};
  const bool partial = !r.ok();
  std::vector<std::string> warnings;
  if (ground_share < 0.5)
    warnings.push_back("the residual support carries most of the weight: the model does not fit this motion, so the reference is "
                       "not walking and the replay says little about walking");
  if (same_support && r.replay.ok && r.support_corrected)
    warnings.push_back("the residual support departed by more than " + fmt(100 * kSupportCorrectedFraction) +
                       " % of its peak: it corrected the replay, so the torques alone do not reproduce the motion");
  if (partial) warnings.push_back("the simulation failed; the results up to then are kept, marked partial");
  json summary = {{"command", "verify"},
                        {"gait", p.gait.name},
                        {"partial", partial},
                        {"angle_error_deg", errors},
                        {"max_abs_angle_error_deg", r.max_abs_error_deg},
                        {"paper_bands_deg", {{"hip", {kPaperHipBand[0], kPaperHipBand[1]}}, {"knee", {kPaperKneeBand[0], kPaperKneeBand[1]}}}},
                        {"within_paper_bands", r.within_paper_bands},
                        {"ne_vs_dae_torque_max_abs_diff_Nm", r.ne_vs_dae_max_abs_diff},
                        {"ne_base_residual_max", r.ne_base_residual_max},
                        {"residual_support", support},
                        {"ground_share_of_weight", ground_share},
                        {"reference", stats(r.reference)},
                        {"replay", stats(r.replay)},
                        {"solver_check", solver_check},
                        {"wall_time_s", wall},
                        {"parameters", params}};
  summary["warnings"] = warnings;
  const std::filesystem::path dir(o.out);
  if (!r.t.empty()) writeFileAtomic(dir / "verify.csv", verifyCsv(p.sys, r));
  writeFileAtomic(dir / "summary.json", summary.dump(2) + "\n");  // the results are kept if a picture fails
  double pictures_s = 0;
  if (!o.no_figures) {
    const auto tp = std::chrono::steady_clock::now();
    const auto pics = figures::verifyFigures(dir, p.sys, p.kin, r, o.frame_time);
    pictures_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count();
    summary["pictures"] = {{"files", json::array()}, {"wall_time_s", pictures_s}};
    for (const auto& pic : pics) summary["pictures"]["files"].push_back(pic.file);
    std::vector<std::string> data{"summary.json"};
    if (!r.t.empty()) data.insert(data.begin(), "verify.csv");
    figures::writeIndexHtml(dir, "hexo verify: " + p.gait.name, summary, warnings, pics, data);
    writeFileAtomic(dir / "summary.json", summary.dump(2) + "\n");  // again, with the pictures
  }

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
  if (!o.no_figures) std::printf("  pictures and index.html in %.2f s\n", pictures_s);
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
