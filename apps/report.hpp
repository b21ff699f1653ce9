// What `hexo id` writes besides the tables: which rows (one cycle, every cycle) and summary.json.
// Apart from main() so that the Python package builds the same summary from the same code.
#pragma once

#include "cli.hpp"

#include <hexo/inverse_dynamics.hpp>

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hexo::cli {

/// What happens to the torso inside the wearer's upper body (IdOptions::torso_motion); `id`
/// false: in the forward model of `hexo verify`.
std::string torsoMotion(const Prepared& p, bool id);

/// Every parameter of a run, as summary.json lists them.
nlohmann::json parameters(const CommonOptions& o, const Prepared& p, bool id);

/// Minimum and maximum of each joint torque of wearer and exo over the samples [rows.first, rows.last].
nlohmann::json torqueRange(const IdResult& r, SampleRange rows);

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

/// summary.json of `hexo id`.
nlohmann::json idSummary(const CommonOptions& o, const Prepared& p, const IdResult& r, const IdRows& rows, double wall_time_s);

}  // namespace hexo::cli
