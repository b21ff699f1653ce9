#include "report.hpp"

#include <cstdio>

#include <hexo/io.hpp>
#include <hexo/tables.hpp>
#include <hexo/verify.hpp>

#include <ostream>
#include <sstream>

#include <algorithm>
#include <array>
#include <cmath>

namespace hexo::cli {

using json = nlohmann::json;

std::string torsoMotion(const Prepared& p, bool id) {
  if (!p.sys.torso) return "none: the model has no <hexo:torso>, the upper body is rigid";
  if (!id) return "none: the forward model's upper body is one rigid body (the torso at its lumped angle)";
  if (!p.kin.hasLumbar()) return "none: the recording has no lumbar angle (lumbar_extension, or --column lumbar=...), the upper body is rigid";
  return "the recorded lumbar angle turns the model's torso about its lumbar joint";
}

/// What summary.json's "ground_reactions" says of the split of the base load (--split) without force plates.
std::string splitName(const std::string& split) {
  if (split == "lever") return "split of the base load between the feet by the lever rule (the default)";
  if (split == "linear") return "split of the base load between the feet linearly in time over double support";
  return "split of the base load (Ren et al. 2008)";
}

json parameters(const CommonOptions& o, const Prepared& p, bool id) {
  json straps = json::array();
  for (const Strap& s : p.sys.straps)
    straps.push_back({{"name", s.name}, {"stiffness_N_per_m", s.stiffness}, {"damping_Ns_per_m", s.damping},
                      {"human_point_m", {s.p_H.x(), s.p_H.y()}}, {"exo_point_m", {s.p_E.x(), s.p_E.y()}}});
  json link_mass;  // every exo link's mass as used (after --exo-mass-scale and --exo-link-mass)
  for (const Body& b : p.sys.exo.bodies()) link_mass[b.name] = b.inertia.mass;
  json pivot = nullptr;  // --ds-horizontal pivot: where double support's forces aim
  if (p.id.horizontal == HorizontalSplit::TowardPivot)
    pivot = {{"human_m_above_com", p.id.pivot_height},
             {"human_without_exo_m_above_com", std::isnan(p.id.pivot_height_alone) ? p.id.pivot_height : p.id.pivot_height_alone},
             {"exo_m_above_com", p.id.exo_mode != ExoMode::Kinematic && p.id.exo_load == ExoLoad::Wearer ? json(nullptr) : json(p.id.pivot_height_exo)},
             {"from", !std::isnan(o.pivot_height)                  ? "--pivot-height"
                      : std::isnan(p.id.pivot_height_with_straps) ? "the gait's single support (virtualPivotHeights)"
                                                                   : "the wearer's own gait's single support, the straps' forces left out: the "
                                                                     "estimate with them is no walk's (resolvePivotHeights)"},
             {"human_with_straps_m_above_com", std::isnan(p.id.pivot_height_with_straps) ? json(nullptr) : json(p.id.pivot_height_with_straps)}};
  return {{"model", p.model_path},
          {"gait", p.gait.name},
          {"samples", p.kin.t.size()},
          {"exo_delay_s", p.id.exo_mode == ExoMode::Kinematic ? o.exo_delay : 0.0},
          {"exo_mode", exoModeName(p.id.exo_mode)},
          {"exo_load", p.id.exo_load == ExoLoad::Wearer ? "wearer" : "feet"},
          {"exo_feet", p.id.exo_mode != ExoMode::Kinematic && p.id.exo_load == ExoLoad::Wearer ? "carry nothing"
                       : exoFeetBound(p.id)                                                    ? "bound to the wearer's shoes"
                                                                                               : "on their own"},
          {"assist_share", {{"hip", p.id.assist_hip}, {"knee", p.id.assist_knee}}},
          {"assist_profile", o.assist_profile.empty() ? json(nullptr) : json{{"file", o.assist_profile}, {"scale", o.assist_scale}}},
          {"exo_design", {{"mass_scale", o.exo_mass_scale}, {"exo_mass_kg", p.sys.exo.totalMass()}, {"link_mass_kg", link_mass},
                          {"hip_offset_mm", o.exo_hip_offset.size() == 2 ? o.exo_hip_offset : std::vector<double>{0, 0}},
                          {"knee_offset_mm", o.exo_knee_offset.size() == 2 ? o.exo_knee_offset : std::vector<double>{0, 0}}}},
          {"split", o.split},
          {"ds_horizontal", o.ds_horizontal},
          {"virtual_pivot", pivot},
          {"load_share", o.load_share},
          {"straps_in_inverse_dynamics", !o.no_straps},
          {"straps", straps},
          {"contact_height_m", o.contact_height},
          {"ground_reactions", o.grf.empty() ? json(splitName(o.split)) : json(o.grf)},
          {"input_cutoff", o.input_cutoff},
          {"input_cutoff_Hz", p.input_cutoff},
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
          {"points", f.points},
          {"angle_change", change},
          {"base_change_m", {{"rms", f.rms_base_change}, {"max", f.max_base_change}}},
          {"max_loaded_foot_height_mm", f.max_stance_height * 1000},
          {"max_penetration_mm", f.max_penetration * 1000},
          {"max_slide_mm", f.max_slide * 1000},
          {"min_midswing_clearance_mm", std::isfinite(f.min_swing_clearance) ? json(f.min_swing_clearance * 1000) : json(nullptr)},
          {"belt_speed_m_per_s", f.belt_speed}};
}

json TorqueRange::toJson(double wearer_mass) const {
  json peaks;
  for (size_t w = 0; w < 2; ++w) {
    const double mass = wearer_mass;
    for (size_t j = 0; j < 6; ++j)
      peaks[w == 0 ? "human" : "exo"][kJointNames[j]] = {
          {"min_Nm", lo[w][j]}, {"max_Nm", hi[w][j]}, {"min_Nm_per_kg", lo[w][j] / mass}, {"max_Nm_per_kg", hi[w][j] / mass}};
  }
  return peaks;
}

json PhysicalChecks::report(const Prepared& p, std::vector<std::string>& warnings) const {
  json out;
  for (size_t who = 0; who < 2; ++who) {
    const char* name = who == 0 ? "human" : "exo";
    const bool within = fmax[who] <= kResidualForceGuide && mmax[who] <= kResidualMomentGuide;
    out[name] = {{"residual_force_N", {{"max", fmax[who]}, {"rms", std::sqrt(f2[who] / n)}, {"max_over_guidance", fmax[who] / kResidualForceGuide}}},
                 {"residual_moment_Nm", {{"max", mmax[who]}, {"rms", std::sqrt(m2[who] / n)}, {"max_over_guidance", mmax[who] / kResidualMomentGuide}}},
                 {"within_guidance", within},
                 {"loaded_foot_samples", loaded[who]},
                 {"cop_clipped_to_the_foot", cop[who]},
                 {"friction_clipped", friction[who]}};
    if (!within)
      warnings.push_back(std::string("the ") + name + "'s base residual reaches " + fmt(std::round(fmax[who] * 10) / 10) + " N and " +
                         fmt(std::round(mmax[who] * 10) / 10) + " N m, beyond OpenSim's guidance (" + fmt(kResidualForceGuide) + " N, " +
                         fmt(kResidualMomentGuide) + " N m): the motion needs forces the feet cannot give");
    if (p.grf.empty() && loaded[who] > 0 && (cop[who] > 0.05 * loaded[who] || friction[who] > 0.05 * loaded[who]))
      warnings.push_back(std::string("the ") + name + "'s ground reactions had to be clipped to what the feet can give: centre of pressure in " +
                         std::to_string(cop[who]) + " and friction (mu " + fmt(p.id.mu) + ") in " + std::to_string(friction[who]) + " of " +
                         std::to_string(loaded[who]) + " loaded foot samples (the rest is the base residual)");
  }
  out["guidance"] = {{"force_N", kResidualForceGuide}, {"moment_Nm", kResidualMomentGuide}};
  out["feasible_ground_reactions"] = p.grf.empty() ? json(p.id.feasible_grf) : json("measured reactions, as recorded");
  return out;
}

/// The first number in a summary that is not finite (nlohmann writes NaN and infinity as null, which
/// would read as "not computed"), as its key path; empty when all are finite.
std::string nonFiniteKey(const json& j, const std::string& at) {
  if (j.is_number_float() && !std::isfinite(j.get<double>())) return at.empty() ? "(value)" : at;
  if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it)
      if (std::string k = nonFiniteKey(it.value(), at.empty() ? it.key() : at + "." + it.key()); !k.empty()) return k;
  if (j.is_array())
    for (size_t i = 0; i < j.size(); ++i)
      if (std::string k = nonFiniteKey(j[i], at + "[" + std::to_string(i) + "]"); !k.empty()) return k;
  return "";
}

namespace {
/// The support phases in their order over the samples: who is on the ground (right alone, left
/// alone, both, neither) from which sample to which.
struct SupportPhase {
  int kind = 0;  // 0 right alone, 1 left alone, 2 both, 3 neither
  size_t first = 0, last = 0;
};
constexpr std::array<const char*, 4> kPhaseNames{"right", "left", "double", "none"};

std::vector<SupportPhase> supportPhases(const GaitKinematics& kin) {
  std::vector<SupportPhase> out;
  for (size_t k = 0; k < kin.support.size(); ++k) {
    const auto& c = kin.support[k].contact;
    const int kind = c[0] && c[1] ? 2 : c[0] ? 0 : c[1] ? 1 : 3;
    if (out.empty() || out.back().kind != kind) out.push_back({kind, k, k});
    else out.back().last = k;
  }
  return out;
}

/// What walking cannot have in a sequence of support phases: a double support that hands nothing
/// over (the same foot alone before and after it), the support passing from one foot to the other
/// without a double support, a phase with neither foot on the ground. A periodic gait's sequence
/// wraps around; a recording's first and last phases have no neighbour beyond its ends.
std::vector<std::string> implausiblePhases(const GaitKinematics& kin, std::vector<SupportPhase> ph) {
  std::vector<std::string> out;
  const bool wrap = kin.period > 0 && ph.size() > 1;
  if (wrap && ph.size() > 2 && ph.front().kind == ph.back().kind) {  // one phase over the cycle's end: from its later part on
    ph.front().first = ph.back().first;
    ph.pop_back();
  }
  const size_t n = ph.size();
  auto span = [&](const SupportPhase& f) { return fmt(std::round(kin.t[f.first] * 1000) / 1000) + "-" + fmt(std::round(kin.t[f.last] * 1000) / 1000) + " s"; };
  for (size_t i = 0; i < n; ++i) {
    const SupportPhase& f = ph[i];
    const bool has_prev = i > 0 || wrap, has_next = i + 1 < n || wrap;
    const SupportPhase& prev = ph[(i + n - 1) % n];
    const SupportPhase& next = ph[(i + 1) % n];
    if (f.kind == 3) out.push_back("neither foot on the ground at " + span(f));
    if (f.kind == 2 && has_prev && has_next && prev.kind < 2 && prev.kind == next.kind)
      out.push_back("a double support at " + span(f) + " hands nothing over, the " + kPhaseNames[static_cast<size_t>(prev.kind)] +
                    " foot alone on the ground before and after it");
    if (f.kind < 2 && has_next && next.kind < 2 && next.kind != f.kind)
      out.push_back("the support passes from the " + std::string(kPhaseNames[static_cast<size_t>(f.kind)]) + " foot to the " +
                    kPhaseNames[static_cast<size_t>(next.kind)] + " at " + fmt(std::round(kin.t[next.first] * 1000) / 1000) +
                    " s without a double support");
  }
  return out;
}
}  // namespace

/// Where the gait events came from and what they give: per cycle of the right foot (the whole
/// periodic gait, or each complete cycle of a recording), its double-support periods as % of the
/// cycle, and the support phases in order. Walking has two double supports per cycle of about 10 %
/// each, each handing the support from one foot to the other, and no phase without a foot on the
/// ground; detected events outside 5-25 %, or not two, or with a phase walking cannot have, get a
/// warning, and so do detected events in a recording too short to hold a complete cycle to check.
json eventsCheck(const CommonOptions& o, const Prepared& p, std::vector<std::string>& warnings) {
  const bool by_positions = p.kin.events_detected_by == GaitKinematics::Detection::FootPositions;
  const std::string source = !o.grf.empty()      ? "the force plates (20 N)"
                             : !o.events.empty() ? "--events"
                             : p.gait.has_events ? "the gait's own"
                             : by_positions      ? "the feet's positions relative to the hip (detected, Zeni et al. 2008; the feet's heights gave no walking)"
                                                 : "the feet's heights (detected)";
  const std::string found_from = by_positions ? "the feet's positions" : "the feet's heights";
  std::vector<SampleRange> cycles;
  if (p.kin.period > 0) {
    cycles.push_back({0, p.kin.t.size() - 1});
  } else if (!o.events.empty() && !p.kin.t.empty()) {
    // given events: the cycles run between the given right strikes (each at the first sample at or after
    // it), so a recording that starts at a strike, as a cycle-normalised one does, shows its cycle
    EventTimes ev;
    for (const std::string& spec : o.events) parseEventSpec(spec, p.gait.t.front(), p.gait.t.back() - p.gait.t.front(), ev);
    std::vector<size_t> strikes;
    for (double ts : ev.times[0]) {
      const auto it = std::lower_bound(p.kin.t.begin(), p.kin.t.end(), ts - 1e-9);
      if (it != p.kin.t.end()) strikes.push_back(static_cast<size_t>(it - p.kin.t.begin()));
    }
    std::sort(strikes.begin(), strikes.end());
    for (size_t i = 1; i < strikes.size(); ++i)
      if (strikes[i] > strikes[i - 1]) cycles.push_back({strikes[i - 1], strikes[i]});
  } else {
    cycles = gaitCycles(p.kin, 0);
  }
  json list = json::array();
  bool odd = false;
  // a cycle walking cannot have, whoever found its events: a stride of walking takes 0.8-2 s (slow
  // walking's a little more); under 0.4 s or over 4 s the events are not a stride's
  std::string odd_length;
  for (const SampleRange& c : cycles) {
    const double T = p.kin.period > 0 ? p.kin.period : p.kin.t[c.last] - p.kin.t[c.first];
    if ((T < 0.4 || T > 4) && odd_length.empty())
      odd_length = "the " + source + " give a right cycle of " + fmt(std::round(T * 1000) / 1000) + " s from " + fmtTime(p.kin.t[c.first]) +
                   " s, which no stride of walking takes (0.8-2 s): check the events";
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
  const std::vector<SupportPhase> phases = supportPhases(p.kin);
  const std::vector<std::string> wrong = implausiblePhases(p.kin, phases);
  json phase_list = json::array();
  for (const SupportPhase& f : phases) phase_list.push_back({{"support", kPhaseNames[static_cast<size_t>(f.kind)]}, {"time_range_s", {p.kin.t[f.first], p.kin.t[f.last]}}});
  const bool detected = o.grf.empty() && o.events.empty() && !p.gait.has_events;
  if (detected && (odd || !wrong.empty())) {
    std::string why;
    for (size_t i = 0; i < wrong.size() && i < 2; ++i) why += (why.empty() ? ": " : "; ") + wrong[i];
    if (wrong.size() > 2) why += "; and " + std::to_string(wrong.size() - 2) + " more";
    warnings.push_back("the gait events found from " + found_from + " are implausible" + why +
                       " (walking has two double supports of 5-25 % per cycle, each handing the support from one foot to the other; see "
                       "summary.json, events): give them with --events");
  } else if (detected && cycles.empty()) {
    warnings.push_back("the gait events found from " + found_from + " could not be checked: the recording holds no complete cycle of the "
                       "right foot, from one heel strike to the next (walking has two double supports of 5-25 % of it; see summary.json, "
                       "events): give them with --events if they are known");
  }
  if (!odd_length.empty()) warnings.push_back(odd_length);
  return {{"from", source}, {"cycles", list}, {"support_phases", phase_list}, {"implausible", wrong}};
}

namespace {
/// The first cycle of one foot (--cycle right or left), the option named in the message.
SampleRange cycleOf(const Prepared& p, const std::string& cycle) {
  try {
    return gaitCycle(p.kin, cycle == "left" ? 1 : 0);
  } catch (const InputError& e) {
    throw InputError("--cycle " + cycle + ": " + p.gait.name + ": " + e.what());
  }
}
}  // namespace

IdRows idRows(const CommonOptions& o, const Prepared& p) {
  IdRows out;
  out.rows = SampleRange{0, p.kin.t.size() - 1};
  if (o.cycle == "each") {
    for (int side = 0; side < 2; ++side) {
      int i = 0;
      std::vector<SampleRange> found;
      try {
        found = gaitCycles(p.kin, side);
      } catch (const InputError& e) {
        throw InputError("--cycle each: " + p.gait.name + ": " + e.what());
      }
      for (const SampleRange& c : found) out.cycles.push_back({side ? "left" : "right", ++i, c});
    }
    if (out.cycles.empty()) throw InputError(p.gait.name + ": --cycle each: no complete gait cycle of either foot in the recording");
  } else if (o.cycle != "all") {
    out.rows = cycleOf(p, o.cycle);
  }
  return out;
}

void IdAccumulators::add(size_t k, const IdSample& s, const IdRows& sel) {
  for (const Vec3<double>* res : {&s.residual_h, &s.residual_e}) {
    max_residual_force = std::max(max_residual_force, res->head<2>().norm());
    max_residual_moment = std::max(max_residual_moment, std::abs((*res)[2]));
  }
  if (k >= sel.rows.first && k <= sel.rows.last) {
    range.add(s), checks.add(s);
    for (size_t j = 0; j < 6; ++j)
      if (std::abs(s.tau_h[j]) > human_peak[j]) human_peak[j] = std::abs(s.tau_h[j]), human_peak_k[j] = k;
  }
  for (size_t c = 0; c < sel.cycles.size(); ++c)
    if (k >= sel.cycles[c].rows.first && k <= sel.cycles[c].rows.last) cycle_range[c].add(s);
  if (!kin) return;
  if (k >= sel.rows.first && k <= sel.rows.last) energy.add(*kin, k - kin_first, s);
  for (size_t c = 0; c < sel.cycles.size(); ++c)
    if (k >= sel.cycles[c].rows.first && k <= sel.cycles[c].rows.last) cycle_energy[c].add(*kin, k - kin_first, s);
}

void EnergeticsAcc::add(const GaitKinematics& kin, size_t k, const IdSample& s) {
  std::array<double, 6> qd_h{}, qd_e{};
  for (int j = 0; j < 6; ++j) {
    qd_h[static_cast<size_t>(j)] = kin.qd_h(static_cast<Eigen::Index>(k), kHipR + j);
    qd_e[static_cast<size_t>(j)] = kin.qd_e(static_cast<Eigen::Index>(k), kHipR + j);
  }
  human.add(kin.t[k], s.tau_h, qd_h);
  exo.add(kin.t[k], s.tau_e, qd_e);
  alone.add(kin.t[k], s.tau_h_alone, qd_h);
  max_belt = std::max(max_belt, s.belt.head<2>().norm());
}

json EnergeticsAcc::toJson(double wearer_mass, double period) const {
  EnergeticsAccumulator acc[3] = {human, exo, alone};
  if (period > 0)
    for (EnergeticsAccumulator& a : acc) a.closeCycle(period);
  auto table = [](const std::array<JointEnergetics, 6>& r, double mass) {
    json t;
    for (size_t j = 0; j < 6; ++j)
      t[kJointNames[j]] = {{"peak_torque_Nm", r[j].peak_torque},     {"rms_torque_Nm", r[j].rms_torque},
                           {"peak_power_W", r[j].peak_power},        {"positive_work_J", r[j].positive_work},
                           {"negative_work_J", r[j].negative_work},  {"positive_work_J_per_kg", r[j].positive_work / mass},
                           {"negative_work_J_per_kg", r[j].negative_work / mass}};
    return t;
  };
  const auto h = acc[0].result(), e = acc[1].result(), a = acc[2].result();
  json change;
  for (size_t j = 0; j < 6; ++j) {
    auto pct = [](double d, double base) { return base > 0 ? json(100 * d / base) : json(nullptr); };
    change[kJointNames[j]] = {{"peak_torque_Nm", h[j].peak_torque - a[j].peak_torque},
                              {"peak_torque_percent", pct(h[j].peak_torque - a[j].peak_torque, a[j].peak_torque)},
                              {"positive_work_J", h[j].positive_work - a[j].positive_work},
                              {"positive_work_percent", pct(h[j].positive_work - a[j].positive_work, a[j].positive_work)}};
  }
  return {{"samples", human.samples()},
          {"cycle_closed", period > 0},
          {"human", table(h, wearer_mass)},
          {"exo", table(e, wearer_mass)},
          {"human_without_exo", table(a, wearer_mass)},
          {"human_change_vs_without_exo", change},
          {"max_belt_force_N", max_belt}};
}

void energeticsTable(const json& en) {
  if (en.is_null()) return;
  std::printf("  per joint %-22s wearer                               exo                        wearer vs without the exo\n"
              "             peak N m  RMS N m  +work J  -work J     peak N m  +work J  -work J     peak torque, positive work\n",
              en["cycle_closed"].get<bool>() ? "over the cycle:" : "over the written rows:");
  for (size_t j = 0; j < 6; ++j) {
    const json &h = en["human"][kJointNames[j]], &e = en["exo"][kJointNames[j]], &c = en["human_change_vs_without_exo"][kJointNames[j]];
    auto pct = [](const json& v) { return v.is_null() ? std::string("") : " (" + fmt(std::round(v.get<double>())) + " %)"; };
    std::printf("    %-8s %9.1f %8.1f %8.2f %8.2f %12.1f %8.2f %8.2f   %+8.1f N m%s, %+.2f J%s\n", kJointNames[j], h["peak_torque_Nm"].get<double>(),
                h["rms_torque_Nm"].get<double>(), h["positive_work_J"].get<double>(), h["negative_work_J"].get<double>(),
                e["peak_torque_Nm"].get<double>(), e["positive_work_J"].get<double>(), e["negative_work_J"].get<double>(),
                c["peak_torque_Nm"].get<double>(), pct(c["peak_torque_percent"]).c_str(), c["positive_work_J"].get<double>(),
                pct(c["positive_work_percent"]).c_str());
  }
  std::printf("    largest belt force %.1f N\n", en["max_belt_force_N"].get<double>());
}

IdAccumulators accumulate(const IdResult& r, const IdRows& sel, const GaitKinematics* kin) {
  IdAccumulators acc(sel.cycles.size(), kin);
  for (size_t k = 0; k < r.samples.size(); ++k) acc.add(k, r.samples[k], sel);
  return acc;
}

json idSummary(const CommonOptions& o, const Prepared& p, const IdAccumulators& acc, const IdRows& sel, double wall_time_s) {
  const SampleRange rows = sel.rows;
  const std::vector<CycleOut>& cycles = sel.cycles;
  json summary = {{"command", "id"},
                  {"parameters", parameters(o, p, true)},
                  {"mean_speed_m_per_s", p.kin.speed},
                  // about 0 over ground; minus a treadmill belt's speed (null: no sample in single support)
                  {"stance_foot_speed_m_per_s", std::isnan(p.stance_foot_speed) ? json(nullptr) : json(p.stance_foot_speed)},
                  {"walking_speed_m_per_s", std::isnan(p.stance_foot_speed) ? json(nullptr) : json(p.kin.speed - p.stance_foot_speed)},
                  {"motion_fit", motionFit(p.kin.fit)},
                  {"cycle", o.cycle},
                  {"written_time_range_s", {p.kin.t[rows.first], p.kin.t[rows.last]}},
                  {"torque_range", acc.range.toJson(p.sys.human.totalMass())},
                  {"max_strap_force_N", acc.range.max_strap},
                  {"max_base_residual_N", acc.max_residual_force},
                  {"max_base_residual_Nm", acc.max_residual_moment},
                  {"wall_time_s", wall_time_s}};
  std::vector<std::string> warnings = p.warnings;
  if (p.id.horizontal == HorizontalSplit::TowardPivot && std::isnan(o.pivot_height) && !(p.id.pivot_height >= kMinWalkingPivotHeight && p.id.pivot_height <= kMaxWalkingPivotHeight))
    warnings.push_back("the pivot point estimated from this gait's single support is not within 1 m above the centre of mass (the "
                       "real trial's: 0.28 m); its double-support forces may be far off: check the recording or give --pivot-height");
  summary["physical_checks"] = acc.checks.report(p, warnings);
  // the wearer's moments against what adults need to walk
  {
    std::string over;
    for (size_t j = 0; j < 6; ++j) {
      const double peak = acc.human_peak[j] / p.sys.human.totalMass();
      if (peak > kAdultWalkingMomentPerKg)
        over += (over.empty() ? "" : ", ") + std::string(kJointNames[j]) + " " + fmt(std::round(peak * 100) / 100) + " N m/kg at " +
                fmt(std::round(p.kin.t[acc.human_peak_k[j]] * 1000) / 1000) + " s";
    }
    if (!over.empty())
      warnings.push_back("the wearer's moments pass what adults need to walk (below about " + fmt(kAdultWalkingMomentPerKg) +
                         " N m/kg at every joint; Winter 2009): " + over + "; check the recording, the model and the events there");
  }
  // per joint: torque, power and work over the written rows (a periodic gait written whole: its cycle closed)
  const double hm = p.sys.human.totalMass();
  const bool whole_cycle = p.kin.period > 0 && rows.first == 0 && rows.last + 1 == p.kin.t.size();
  summary["energetics"] = acc.kin ? acc.energy.toJson(hm, whole_cycle ? p.kin.period : 0.0) : json(nullptr);
  summary["events"] = eventsCheck(o, p, warnings);
  summary["warnings"] = warnings;
  if (o.cycle == "each") {
    json list = json::array();
    for (size_t c = 0; c < cycles.size(); ++c)
      list.push_back({{"side", cycles[c].side}, {"index", cycles[c].index}, {"file", cycles[c].file()},
                      {"time_range_s", {p.kin.t[cycles[c].rows.first], p.kin.t[cycles[c].rows.last]}},
                      {"torque_range", acc.cycle_range[c].toJson(p.sys.human.totalMass())},
                      {"energetics", acc.kin ? acc.cycle_energy[c].toJson(hm, 0.0) : json(nullptr)}});
    summary["cycles"] = list;
  }
  summary["parameters"]["compare"] = o.compare.empty() ? json(nullptr) : json(o.compare);
  summary["partial"] = false;
  return summary;
}

json idSummary(const CommonOptions& o, const Prepared& p, const IdResult& r, const IdRows& sel, double wall_time_s) {
  return idSummary(o, p, accumulate(r, sel, &p.kin), sel, wall_time_s);
}

namespace {
/// The first non-finite value among a verification's results, as "what at t = .. s", or empty.
std::string nonFiniteVerify(const VerifyResult& r) {
  const std::pair<const char*, const Eigen::MatrixXd*> tables[] = {
      {"reference human coordinates", &r.ref_q_h}, {"reference exo coordinates", &r.ref_q_e}, {"human DAE torques", &r.tau_dae_h},
      {"exo DAE torques", &r.tau_dae_e},           {"human Newton-Euler torques", &r.tau_ne_h}, {"exo Newton-Euler torques", &r.tau_ne_e},
      {"residual support moments", &r.support_moment}, {"residual support forces", &r.support_force},
      {"simulated human coordinates", &r.sim_q_h}, {"simulated exo coordinates", &r.sim_q_e}};
  for (const auto& [name, m] : tables)
    for (Eigen::Index k = 0; k < m->rows(); ++k)
      if (!m->row(k).allFinite())
        return std::string(name) + " not finite at t = " + (static_cast<size_t>(k) < r.t.size() ? fmt(r.t[static_cast<size_t>(k)]) : "?") + " s";
  return "";
}

}  // namespace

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
  // a partial result (a reference that stopped, at IDA's --max-steps say): the rows it reached
  const int n = static_cast<int>(std::min({r.t.size(), output_frame.size(), static_cast<size_t>(r.tau_ne_h.rows()),
                                           static_cast<size_t>(r.tau_dae_h.rows()), static_cast<size_t>(r.support_moment.rows()),
                                           static_cast<size_t>(r.support_force.rows()), static_cast<size_t>(r.ref_q_h.rows())}));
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
    const FrameGround gr = frameGround(sys, ref);
    os << "," << fmt(gr.model[0].y()) << "," << fmt(gr.model[1].y());
    const SimFrame* rep = static_cast<size_t>(k) < r.replay.frames.size() ? &r.replay.frames[static_cast<size_t>(k)] : nullptr;
    auto pair = [&](const Vec2<double>* v) {
      if (v) os << "," << fmt(v->x()) << "," << fmt(v->y());
      else os << ",,";
    };
    for (size_t j = 0; j < sys.straps.size(); ++j) pair(&ref.spring_force[j]), pair(rep ? &rep->spring_force[j] : nullptr);
    const FrameGround gs = rep ? frameGround(sys, *rep) : FrameGround{};
    for (size_t i = 0; i < 4; ++i) pair(&gr.foot[i]), pair(rep ? &gs.foot[i] : nullptr);
    for (int s = 0; s < 2; ++s) os << "," << (rep ? fmt(rep->angle_moment[static_cast<size_t>(s)]) : "");
    for (int s = 0; s < 2; ++s) pair(rep ? &rep->support_force[static_cast<size_t>(s)] : nullptr);
    os << "\n";
  }
  return os.str();
}


void prepareVerify(const CommonOptions& o, const VerifyCli& v, Prepared& p) {
  checkVerifyInput(o, v, p);
  if (o.cycle != "all") p.kin = sliceKinematics(p.kin, cycleOf(p, o.cycle));
  // an id.csv is input: checked (its columns, its rows at the motion's times) before anything is written
  if (v.torques != "id" && v.torques != "reference") replayTorques(readIdCsv(v.torques), p.kin.t);
}

VerifyOptions verifyOptions(const CommonOptions& o, const VerifyCli& v, const Prepared& p) {
  VerifyOptions vo;
  // the forward model's ground: a treadmill recording's belt, which carries the stance feet back
  vo.contact.ground_speed = groundSpeed(p);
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
  return vo;
}

VerifyRun runVerification(const VerifyCli& v, const Prepared& p, const VerifyOptions& vo, std::ostream* progress) {
  VerifyRun out;
  // the torques to replay: hexo id's on the same input and options (the force plates, if given, give
  // only the events), an id.csv's, or none (the verifier's own Newton-Euler torques on its reference)
  ReplayTorques torques;
  if (v.torques == "id") torques = replayTorques(inverseDynamics(p.sys, p.kin, p.id));
  else if (v.torques != "reference") torques = replayTorques(readIdCsv(v.torques), p.kin.t);
  auto run = [&](const VerifyOptions& opt) { return v.torques == "reference" ? verify(p.sys, p.kin, opt) : verifyTorques(p.sys, p.kin, torques, opt); };
  out.result = run(vo);
  const VerifyResult& r = out.result;
  if (progress) *progress << (r.reference.ok ? " done" : " FAILED") << "\n";
  // --solver-check: the same verification with a finer solver; how far the hip and knee errors
  // move between the two is the part of them that the solver, not the torques, makes
  double& solver_change = out.solver_change;
  if (v.solver_check && r.ok()) {
    VerifyOptions fine = vo;
    fine.sim.max_step = vo.sim.max_step / 2;
    fine.sim.rtol = vo.sim.rtol / 10;
    if (progress) *progress << "  solver check (largest step " << fine.sim.max_step * 1e3 << " ms, rtol " << fine.sim.rtol << ") ..." << std::flush;
    const VerifyResult r2 = run(fine);
    const auto rows = std::min(r.sim_q_h.rows(), r2.sim_q_h.rows());
    auto error = [](const Eigen::MatrixXd& sim, const Eigen::MatrixXd& ref, Eigen::Index k, int c) { return sim(k, c) - ref(k, c); };
    for (Eigen::Index k = 0; k < rows; ++k)
      for (int c : kVerifiedCoords)
        solver_change = std::max({solver_change, kRad2Deg * std::abs(error(r2.sim_q_h, r2.ref_q_h, k, c) - error(r.sim_q_h, r.ref_q_h, k, c)),
                                  kRad2Deg * std::abs(error(r2.sim_q_e, r2.ref_q_e, k, c) - error(r.sim_q_e, r.ref_q_e, k, c))});
    // a finer run that failed gives no error, verdict or change (they would read as results)
    out.solver_check = {{"max_step_s", fine.sim.max_step}, {"rtol", fine.sim.rtol}, {"ok", r2.ok()},
                        {"max_abs_angle_error_deg", r2.ok() ? json(r2.max_abs_error_deg) : json(nullptr)},
                        {"within_paper_bands", r2.ok() ? json(r2.within_paper_bands) : json(nullptr)},
                        {"error_change_max_deg", r2.ok() ? json(solver_change) : json(nullptr)}};
    if (progress) *progress << (r2.ok() ? " done" : " FAILED") << "\n";
  }
  return out;
}

namespace {

/// How much of the weight the ground carries in the reference, on average over the cycle: a model
/// that does not fit the recorded motion (legs too short for the measured pelvis path) hangs on the
/// residual support instead of walking, and then a replay means little.
double groundShare(const Prepared& p, const VerifyResult& r) {
  double ground_sum = 0;
  int ground_n = 0;
  for (const SimFrame& f : r.reference.frames)
    if (f.is_output) {
      const FrameGround gf = frameGround(p.sys, f);
      ground_sum += gf.model[0].y() + gf.model[1].y(), ++ground_n;
    }
  const double weight = (p.sys.human.totalMass() + p.sys.exo.totalMass()) * std::abs(p.sys.human.gravity().y());
  return ground_n > 0 ? ground_sum / ground_n / weight : 0.0;
}

/// Per model and verified joint: the angle error's minimum, maximum and RMS (deg).
json angleErrors(const VerifyResult& r) {
  json errors;
  for (int s = 0; s < 2; ++s)
    for (int j = 0; j < 4; ++j) {
      const AngleError& e = r.error[static_cast<size_t>(s)][static_cast<size_t>(j)];
      errors[s == 0 ? "human" : "exo"][kVerifiedJoints[static_cast<size_t>(j)]] = {{"min", e.min}, {"max", e.max}, {"rms", e.rms}};
    }
  return errors;
}

/// The residual support per model: its pitch moment's peak and RMS and its base force's peak; in the
/// replay and along the reference against OpenSim's guidance for residual actuators (both
/// verifications); how it acts in the replay, and (the reference's own elements) how far it departed.
json residualSupport(const VerifyResult& r, bool same_support) {
  json support;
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
  auto guidance = [](const ResidualSupportStats& st) {
    return json{{"peak_force_N", st.peak_force},
                {"rms_force_N", st.rms_force},
                {"peak_moment_Nm", st.peak_moment},
                {"rms_moment_Nm", st.rms_moment},
                {"peak_force_over_guidance", st.peak_force / kGuidanceResidualForce},
                {"peak_moment_over_guidance", st.peak_moment / kGuidanceResidualMoment},
                {"within_guidance", st.within_guidance()}};
  };
  for (int s = 0; s < 2; ++s) {
    const char* who = s == 0 ? "human" : "exo";
    support[who]["replay"] = r.replay.ok || !r.replay.frames.empty() ? guidance(r.replay_support[static_cast<size_t>(s)]) : json(nullptr);
    support[who]["reference"] = guidance(r.reference_support[static_cast<size_t>(s)]);
  }
  support["guidance"] = {{"peak_force_N", kGuidanceResidualForce}, {"peak_moment_Nm", kGuidanceResidualMoment},
                         {"source", "OpenSim's guidance for residual actuators (peak force 10-20 N, moment 75 N m)"}};
  support["within_guidance"] = r.within_guidance;
  support["in_replay"] = r.given_torques ? "each upper body's pitch follows the motion, its base a spring-damper to the motion's path"
                         : same_support ? "the reference's own elements: pitch motions and base spring-dampers to the same path"
                                      : "the moments and forces they applied in the reference, as functions of time (open loop)";
  support["replay_change"] = same_support ? json{{"pitch_moment_max_abs_Nm", r.support_change_moment},
                                                {"base_force_max_abs_N", r.support_change_force},
                                                {"largest_fraction_of_peak", r.support_change_relative},
                                                {"support_corrected_the_replay", r.support_corrected}}
                                          : json(nullptr);
  return support;
}

/// IDA's counts and outcome of one run.
json idaRun(const SimResult& s) {
  return json{{"ok", s.ok}, {"steps", s.stats.steps}, {"residual_evals", s.stats.residual_evals},
              {"jacobian_evals", s.stats.jacobian_evals}, {"nonlinear_iters", s.stats.nonlinear_iters},
              {"error_test_fails", s.stats.error_test_fails}, {"wall_time_s", s.stats.wall_time_s},
              {"failed_at_s", s.ok || s.message.rfind("not run", 0) == 0 ? json(nullptr) : json(s.failed_at)}, {"message", s.message}};
}

/// Every parameter of the run: the inverse dynamics' and gait's (parameters()), the verification's
/// and the forward model's contact.
json verifyParameters(const CommonOptions& o, const VerifyCli& v, const Prepared& p, const VerifyOptions& vo) {
  json params = parameters(o, p, false);
  params["cycle"] = o.cycle;
  params["time_range_s"] = {p.kin.t.front(), p.kin.t.back()};
  params["rtol"] = v.rtol;
  params["max_step_s"] = v.max_step;
  params["max_steps"] = v.max_steps;
  params["replay_torque_driven"] = v.replay;
  params["support_omega_rad_per_s"] = v.support_omega;
  params["torques"] = v.torques;
  params["replay_support"] = v.replay_support;
  params["torque_scale"] = v.torque_scale;
  params["id_no_straps"] = v.id_no_straps;  // a deliberate error, as torque_scale and wrong_mass_*
  params["wrong_mass_link"] = v.wrong_mass_link;
  params["wrong_mass_factor"] = v.wrong_mass_factor;
  const ContactParams& c = vo.contact;
  params["contact"] = {{"stiffness_N_per_m_1_5", c.stiffness}, {"exponent", c.exponent}, {"damping_Ns_per_m", c.damping},
                       {"ramp_depth_m", c.depth}, {"mu_static", c.mu_static}, {"mu_dynamic", c.mu_dynamic},
                       {"v_stiction_m_per_s", c.v_stiction}, {"v_friction_m_per_s", c.v_friction},
                       // the ground's forward speed: a treadmill's belt (groundSpeed), 0 over ground
                       {"ground_speed_m_per_s", c.ground_speed}};
  return params;
}

/// With given torques: how far the placement on the contact model moved each model, and each foot's
/// ground force in the reference against the torques' (summary keys placement_change_max and
/// ground_reference_vs_torques; both of the reference, so null when it did not end).
void addPlacement(const VerifyResult& r, bool reference_done, json& summary) {
  json placement, ground;
  for (int s = 0; s < 2; ++s) {
    const char* who = s == 0 ? "human" : "exo";
    const auto& pc = r.placement_change_max[static_cast<size_t>(s)];
    placement[who] = {{"base_x_mm", 1e3 * pc[kBaseX]}, {"base_y_mm", 1e3 * pc[kBaseY]}, {"pitch_deg", kRad2Deg * pc[kPitch]},
                      {"advance_m_per_s", r.placement_advance_speed[static_cast<size_t>(s)]}};
    for (int j = 0; j < 6; ++j) placement[who][std::string(kJointNames[static_cast<size_t>(j)]) + "_deg"] = kRad2Deg * pc[static_cast<size_t>(kHipR + j)];
    for (int side = 0; side < 2; ++side)
      ground[who][side == 0 ? "right" : "left"] = {{"peak_N", r.ground_diff_peak[static_cast<size_t>(s)][static_cast<size_t>(side)]},
                                                  {"rms_N", r.ground_diff_rms[static_cast<size_t>(s)][static_cast<size_t>(side)]}};
  }
  summary["placement_change_max"] = placement;
  summary["ground_reference_vs_torques"] = reference_done ? ground : json(nullptr);
  json rms;
  for (int s = 0; s < 2; ++s) {
    const auto& d = r.torque_diff_rms[static_cast<size_t>(s)];
    rms[s == 0 ? "human" : "exo"] = {{"double_support", d[VerifyResult::kDoubleSupport]},
                                     {"stance_leg", d[VerifyResult::kStanceLeg]},
                                     {"swing_leg", d[VerifyResult::kSwingLeg]}};
  }
  summary["replayed_vs_needed_torque_rms_Nm"] = reference_done ? rms : json(nullptr);
}

/// What the console and summary.json warn of: a reference hanging on its support, a support that
/// corrected the replay, a replay beyond OpenSim's guidance or outside the paper's bands, a failure.
std::vector<std::string> verifyWarnings(const VerifyResult& r, bool same_support, bool reference_done, bool partial, double ground_share,
                                        const std::string& reason) {
  std::vector<std::string> warnings;
  if (reference_done && ground_share < kMinWalkingGroundShare)
    warnings.push_back("the residual support carries most of the weight: the model does not fit this motion, so the reference is "
                       "not walking and the replay says little about walking (exit code 1 whatever the bands say)");
  if (same_support && r.replay.ok && !partial && r.support_corrected)
    warnings.push_back("the residual support departed by more than " + fmt(100 * kSupportCorrectedFraction) +
                       " % of its peak: it corrected the replay, so the torques alone do not reproduce the motion");
  if (r.replay.ok && !partial && !r.within_guidance) {
    const ResidualSupportStats &h = r.replay_support[0], &e = r.replay_support[1];
    auto r1 = [](double x) { return fmt(std::round(x * 10) / 10); };
    warnings.push_back("the residual support in the replay exceeds OpenSim's guidance (human " + r1(h.peak_force) + " N, " + r1(h.peak_moment) +
                       " N m; exo " + r1(e.peak_force) + " N, " + r1(e.peak_moment) + " N m; guidance " + fmt(kGuidanceResidualForce) + " N, " +
                       fmt(kGuidanceResidualMoment) + " N m): " +
                       (r.given_torques ? "the replayed torques do not carry the motion by themselves"
                                        : "the replay's errors say that the forward model reproduces its reference under the same support, not that "
                                          "the torques alone make the body walk"));
  }
  if (!partial && !std::isnan(r.first_outside_bands_s))
    warnings.push_back("the replay left the paper's bands at t = " + fmtTime(r.first_outside_bands_s) + " s");
  if (partial) warnings.push_back(reason + "; the results up to then are kept, marked partial");
  return warnings;
}

}  // namespace

VerifyReport verifyReport(const CommonOptions& o, const VerifyCli& v, const Prepared& p, const VerifyOptions& vo, const VerifyRun& run,
                          double wall) {
  const VerifyResult& r = run.result;
  const double ground_share = groundShare(p, r);
  const bool same_support = vo.replay_support == ReplaySupport::Same && !r.given_torques;
  // a failed run reports no number that reads as a result: what the replay (or, when the reference
  // failed, the reference) would have given is null, and "reason" says why
  std::string reason = r.ok() ? "" : (r.reference.ok ? "the replay failed at t = " + fmtTime(r.replay.failed_at) + " s: " + r.replay.message
                                                     : "the reference failed at t = " + fmtTime(r.reference.failed_at) + " s: " + r.reference.message);
  if (reason.empty()) reason = nonFiniteVerify(r);
  const bool partial = !reason.empty();
  const bool reference_done = r.reference.ok && reason.rfind("the reference", 0) != 0;
  json summary = {{"command", "verify"},
                  {"gait", p.gait.name},
                  {"partial", partial},
                  {"reason", partial ? json(reason) : json(nullptr)},
                  {"angle_error_deg", partial ? json(nullptr) : angleErrors(r)},
                  {"max_abs_angle_error_deg", partial ? json(nullptr) : json(r.max_abs_error_deg)},
                  {"paper_bands_deg", {{"hip", {kPaperHipBand[0], kPaperHipBand[1]}}, {"knee", {kPaperKneeBand[0], kPaperKneeBand[1]}}}},
                  {"within_paper_bands", partial ? json(nullptr) : json(r.within_paper_bands)},
                  {"torques", v.torques == "id" ? "hexo id's, computed here with the same options"
                              : v.torques == "reference" ? "the verifier's own Newton-Euler torques on its reference"
                                                         : v.torques},
                  {"ne_vs_dae_torque_max_abs_diff_Nm", reference_done && !r.given_torques ? json(r.ne_vs_dae_max_abs_diff) : json(nullptr)},
                  {"replayed_vs_needed_torque_max_abs_diff_Nm", reference_done && r.given_torques ? json(r.ne_vs_dae_max_abs_diff) : json(nullptr)},
                  {"first_outside_bands_s", partial || std::isnan(r.first_outside_bands_s) ? json(nullptr) : json(r.first_outside_bands_s)},
                  {"ne_base_residual_max", reference_done ? json(r.ne_base_residual_max) : json(nullptr)},
                  {"residual_support", reference_done ? residualSupport(r, same_support) : json(nullptr)},
                  {"ground_share_of_weight", reference_done ? json(ground_share) : json(nullptr)},
                  {"reference_walking", reference_done ? json(ground_share >= kMinWalkingGroundShare) : json(nullptr)},
                  {"reference", idaRun(r.reference)},
                  {"replay", idaRun(r.replay)},
                  {"solver_check", run.solver_check},
                  {"wall_time_s", wall},
                  {"parameters", verifyParameters(o, v, p, vo)}};
  if (partial && reference_done) summary["residual_support"]["replay_change"] = nullptr;
  if (r.given_torques) addPlacement(r, reference_done, summary);
  if (const std::string key = nonFiniteKey(summary); !key.empty() && !partial) {
    reason = "summary value '" + key + "' is not finite";
    for (const char* k : {"angle_error_deg", "max_abs_angle_error_deg", "within_paper_bands"}) summary[k] = nullptr;
    summary["partial"] = true, summary["reason"] = reason;
  }
  // the recording's own (prepareRun), then the verification's
  std::vector<std::string> warnings = p.warnings;
  for (std::string& w : verifyWarnings(r, same_support, reference_done, partial, ground_share, reason)) warnings.push_back(std::move(w));
  summary["warnings"] = warnings;
  return {summary, reason, partial, reference_done, ground_share, warnings};
}

json verifySummary(const CommonOptions& o, const VerifyCli& v, const Prepared& p, const VerifyOptions& vo, const VerifyRun& run,
                   double wall_time_s) {
  return verifyReport(o, v, p, vo, run, wall_time_s).summary;
}

}  // namespace hexo::cli
