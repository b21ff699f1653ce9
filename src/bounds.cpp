#include <hexo/bounds.hpp>
#include <hexo/errors.hpp>

#include <cmath>

namespace hexo::bounds {

void checkColumn(const CsvTable& t, int col, double bound, const char* unit, const std::string& what) {
  const size_t c = static_cast<size_t>(col);
  for (size_t r = 0; r < t.rows.size(); ++r) {
    const double v = t.rows[r][c];
    if (!(std::abs(v) <= bound))
      throw InputError(t.source + ": row " + std::to_string(r + 1) + ", column '" + t.header[c] + "': " + fmt(v) + " " + unit +
                       " is beyond +-" + fmt(bound) + " " + unit + " (" + what + ")");
  }
}

void checkTimeColumn(const CsvTable& t, int col) {
  const size_t c = static_cast<size_t>(col);
  for (size_t r = 0; r < t.rows.size(); ++r) {
    const double v = t.rows[r][c];
    const std::string at = t.source + ": row " + std::to_string(r + 1) + ", column '" + t.header[c] + "': ";
    if (!(std::abs(v) <= kMaxAbsTime)) throw InputError(at + fmt(v) + " s is beyond +-" + fmt(kMaxAbsTime) + " s");
    if (r == 0) continue;
    const double prev = t.rows[r - 1][c];
    if (!(v > prev))
      throw InputError(at + fmt(v) + " s does not follow " + fmt(prev) + " s (row " + std::to_string(r) +
                       "); time must increase strictly");
    if (!(v - prev >= kMinSampleInterval))
      throw InputError(at + fmt(v) + " s follows " + fmt(prev) + " s (row " + std::to_string(r) + ") by " + fmt(v - prev) +
                       " s; expected samples at least " + fmt(kMinSampleInterval) + " s apart");
  }
}

void checkForcePlateTable(const CsvTable& g, int time_col, const int (&col)[2][5]) {
  checkTimeColumn(g, time_col);
  for (int side = 0; side < 2; ++side) {
    checkColumn(g, col[side][0], kMaxPlateForce, "N", "a ground force");
    checkColumn(g, col[side][1], kMaxPlateForce, "N", "a ground force");
    // the vertical force: the ground pushes; below a plate's zero drift it would pull the foot down
    const size_t c = static_cast<size_t>(col[side][1]);
    for (size_t r = 0; r < g.rows.size(); ++r)
      if (g.rows[r][c] < kMinPlateVerticalForce)
        throw InputError(g.source + ": row " + std::to_string(r + 1) + " (t = " + fmtTime(g.rows[r][static_cast<size_t>(time_col)]) +
                         " s), column '" + g.header[c] + "': " + fmt(g.rows[r][c]) + " N; expected a vertical ground force >= " +
                         fmt(kMinPlateVerticalForce) + " N (the ground pushes a foot up, it cannot pull it down; is the axis "
                         "or the sign of the plate's vertical force flipped?)");
    checkColumn(g, col[side][2], kMaxPlatePoint, "m", "a centre of pressure");
    checkColumn(g, col[side][3], kMaxPlatePoint, "m", "a centre of pressure");
    checkColumn(g, col[side][4], kMaxPlateMoment, "N m", "a ground torque");
  }
}

void checkGait(const Gait& g) {
  for (size_t k = 0; k < g.t.size(); ++k) {
    const std::string at = g.name + ": sample " + std::to_string(k + 1) + ": ";
    if (!(std::abs(g.t[k]) <= kMaxAbsTime)) throw InputError(at + "time " + fmt(g.t[k]) + " s is beyond +-" + fmt(kMaxAbsTime) + " s");
    if (k > 0 && !(g.t[k] - g.t[k - 1] >= kMinSampleInterval))
      throw InputError(at + "time " + fmt(g.t[k]) + " s follows " + fmt(g.t[k - 1]) + " s by " + fmt(g.t[k] - g.t[k - 1]) +
                       " s; expected samples at least " + fmt(kMinSampleInterval) + " s apart");
  }
  if (!g.has_base) return;
  for (Eigen::Index k = 0; k < g.base.rows(); ++k) {
    const double x = g.base(k, 0), y = g.base(k, 1);
    const std::string at = g.name + ": sample " + std::to_string(k + 1) + ": ";
    if (!(std::abs(x) <= kMaxBaseX))
      throw InputError(at + "base path x " + fmt(x) + " m (base_x_m, or pelvis_tx with --pelvis-to-hip) is beyond +-" + fmt(kMaxBaseX) + " m");
    if (!(std::abs(y) <= kMaxBaseY))
      throw InputError(at + "base path y " + fmt(y) + " m (base_y_m, or pelvis_ty with --pelvis-to-hip) is beyond +-" + fmt(kMaxBaseY) + " m");
  }
}

}  // namespace hexo::bounds
