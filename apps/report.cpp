#include "report.hpp"

#include <hexo/io.hpp>

#include <algorithm>
#include <cmath>

namespace hexo::cli {

using json = nlohmann::json;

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

/// Minimum and maximum of each joint torque of wearer and exo over the samples [rows.first, rows.last].
json torqueRange(const IdResult& r, SampleRange rows) {
  json peaks;
  for (const char* who : {"human", "exo"}) {
    for (int j = 0; j < 6; ++j) {
      double lo = 1e300, hi = -1e300;
      for (size_t k = rows.first; k <= rows.last; ++k) {
        const IdSample& s = r.samples[k];
        const double v = (std::string(who) == "human" ? s.tau_h : s.tau_e)[static_cast<size_t>(j)];
        lo = std::min(lo, v), hi = std::max(hi, v);
      }
      peaks[who][kJointNames[static_cast<size_t>(j)]] = {{"min_Nm", lo}, {"max_Nm", hi}};
    }
  }
  return peaks;
}

IdRows idRows(const CommonOptions& o, const Prepared& p) {
  IdRows out;
  out.rows = SampleRange{0, p.kin.t.size() - 1};
  if (o.cycle == "each") {
    for (int side = 0; side < 2; ++side) {
      int i = 0;
      for (const SampleRange& c : gaitCycles(p.kin, side)) out.cycles.push_back({side ? "left" : "right", ++i, c});
    }
    if (out.cycles.empty()) throw InputError(p.gait.name + ": --cycle each: no complete gait cycle of either foot in the recording");
  } else if (o.cycle != "all") {
    out.rows = gaitCycle(p.kin, o.cycle == "left" ? 1 : 0);
  }
  return out;
}

json idSummary(const CommonOptions& o, const Prepared& p, const IdResult& r, const IdRows& sel, double wall_time_s) {
  const SampleRange rows = sel.rows;
  double max_strap = 0;
  for (size_t k = rows.first; k <= rows.last; ++k)
    for (const StrapReaction& sr : r.samples[k].straps) max_strap = std::max(max_strap, sr.F_E.norm());
  json summary = {{"command", "id"},
                  {"parameters", parameters(o, p, true)},
                  {"mean_speed_m_per_s", p.kin.speed},
                  {"cycle", o.cycle},
                  {"written_time_range_s", {p.kin.t[rows.first], p.kin.t[rows.last]}},
                  {"torque_range", torqueRange(r, rows)},
                  {"max_strap_force_N", max_strap},
                  {"max_base_residual_N", r.max_residual_force},
                  {"max_base_residual_Nm", r.max_residual_moment},
                  {"wall_time_s", wall_time_s}};
  if (o.cycle == "each") {
    json list = json::array();
    for (const CycleOut& c : sel.cycles)
      list.push_back({{"side", c.side}, {"index", c.index}, {"file", c.file()},
                      {"time_range_s", {p.kin.t[c.rows.first], p.kin.t[c.rows.last]}}, {"torque_range", torqueRange(r, c.rows)}});
    summary["cycles"] = list;
  }
  return summary;
}

}  // namespace hexo::cli
