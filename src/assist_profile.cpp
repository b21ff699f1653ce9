#include <hexo/assist_profile.hpp>

#include <hexo/errors.hpp>
#include <hexo/io.hpp>
#include <hexo/signal.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hexo {

namespace {
/// A shape-preserving piecewise cubic through the rows (x strictly increasing), PCHIP: Fritsch &
/// Carlson 1980, "Monotone piecewise cubic interpolation", SIAM J Numer Anal 17:238-246, with the
/// derivatives of Fritsch & Butland 1984 (a weighted harmonic mean of the neighbouring slopes, 0 where
/// they differ in sign) as in MATLAB's pchip (Moler, Numerical Computing with MATLAB, ch. 3). On each
/// interval it stays between its two rows' values: a profile of steps and plateaus stays a profile of
/// steps and plateaus. A cubic spline through such rows overshot by orders of magnitude (rows of 0
/// and 50 N m a thousandth of a per cent apart gave 625 kN m between them, a trapezoid with 1 %
/// ramps −147 to 414 N m). With `period` > 0 the rows repeat every period, closed from the last back
/// to the first.
class Pchip {
 public:
  Pchip(std::vector<double> x, std::vector<double> y, double period) : x_(std::move(x)), y_(std::move(y)), period_(period) {
    if (period_ > 0) {  // one more interval, from the last row to the first a period on
      x_.push_back(x_.front() + period_);
      y_.push_back(y_.front());
    }
    const size_t m = x_.size() - 1;  // intervals
    std::vector<double> h(m), delta(m);
    for (size_t i = 0; i < m; ++i) h[i] = x_[i + 1] - x_[i], delta[i] = (y_[i + 1] - y_[i]) / h[i];
    auto inner = [&](size_t a, size_t b) {  // the derivative at the row between intervals a and b
      if (delta[a] * delta[b] <= 0) return 0.0;
      const double w1 = 2 * h[b] + h[a], w2 = h[b] + 2 * h[a];
      return (w1 + w2) / (w1 / delta[a] + w2 / delta[b]);
    };
    d_.assign(x_.size(), 0.0);
    for (size_t i = 1; i < m; ++i) d_[i] = inner(i - 1, i);
    if (period_ > 0) {
      d_[0] = d_[m] = m > 1 ? inner(m - 1, 0) : 0.0;
    } else {
      // the ends: a three-point one-sided estimate, kept the sign of its interval and at most 3 times its slope
      auto end = [](double h0, double h1, double d0, double d1) {
        double d = ((2 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
        if (d * d0 <= 0) d = 0;
        else if (d0 * d1 <= 0 && std::abs(d) > 3 * std::abs(d0)) d = 3 * d0;
        return d;
      };
      d_[0] = m > 1 ? end(h[0], h[1], delta[0], delta[1]) : delta[0];
      d_[m] = m > 1 ? end(h[m - 1], h[m - 2], delta[m - 1], delta[m - 2]) : delta[0];
    }
  }
  /// The value at x (within the rows' span; a periodic profile's x on [x_0, x_0 + period)).
  double value(double x) const {
    const size_t m = x_.size() - 1;
    size_t i = static_cast<size_t>(std::upper_bound(x_.begin(), x_.end(), x) - x_.begin());
    i = i == 0 ? 0 : std::min(i - 1, m - 1);
    const double h = x_[i + 1] - x_[i], u = (x - x_[i]) / h;
    // cubic Hermite on [x_i, x_i+1]
    const double h00 = (1 + 2 * u) * (1 - u) * (1 - u), h10 = u * (1 - u) * (1 - u), h01 = u * u * (3 - 2 * u), h11 = u * u * (u - 1);
    return h00 * y_[i] + h10 * h * d_[i] + h01 * y_[i + 1] + h11 * h * d_[i + 1];
  }

 private:
  std::vector<double> x_, y_, d_;
  double period_;
};

/// The line numbers of a CSV text's data rows (parseCsv's rule: blank and '#' lines skipped, the
/// first other line is the header), for messages that name the line.
std::vector<int> dataLines(const std::string& text) {
  std::vector<int> lines;
  std::istringstream in(text);
  std::string line;
  bool header = false;
  for (int n = 1; std::getline(in, line); ++n) {
    const size_t a = line.find_first_not_of(" \t\r");
    if (a == std::string::npos || line[a] == '#') continue;
    if (!header) header = true;
    else lines.push_back(n);
  }
  return lines;
}

const std::string kFormat =
    "expected cycle_percent or time_s first, then any of hip_r, knee_r, hip_l, knee_l with _Nm or _Nm_per_kg "
    "(docs/design_studies.md, \"Assist profile\")";
}  // namespace

AssistProfile readAssistProfile(const std::string& path) {
  return parseAssistProfile(readInputFile(path, "assist profile", 64u << 20), path);
}

AssistProfile parseAssistProfile(const std::string& text, const std::string& source) {
  const CsvTable t = parseCsv(text, source);
  const std::vector<int> line = dataLines(text);
  AssistProfile p;
  p.source = source;
  if (t.header[0] != "cycle_percent" && t.header[0] != "time_s")
    throw InputError(source + ": column 1 is '" + t.header[0] + "'; " + kFormat);
  p.cycle_percent = t.header[0] == "cycle_percent";
  std::array<int, 4> col{-1, -1, -1, -1};
  for (size_t c = 1; c < t.header.size(); ++c) {
    const std::string& h = t.header[c];
    int joint = -1;
    bool per_kg = false;
    for (int j = 0; j < 4; ++j)
      for (bool kg : {false, true})
        if (h == std::string(kAssistJoints[static_cast<size_t>(j)]) + (kg ? "_Nm_per_kg" : "_Nm")) joint = j, per_kg = kg;
    if (joint < 0) throw InputError(source + ": column " + std::to_string(c + 1) + " is '" + h + "'; " + kFormat);
    if (col[static_cast<size_t>(joint)] >= 0)
      throw InputError(source + ": columns '" + t.header[static_cast<size_t>(col[static_cast<size_t>(joint)])] + "' and '" + h +
                       "' both give the " + kAssistJoints[static_cast<size_t>(joint)] + " torque; give one");
    col[static_cast<size_t>(joint)] = static_cast<int>(c);
    p.per_kg[static_cast<size_t>(joint)] = per_kg;
  }
  if (t.header.size() < 2) throw InputError(source + ": no torque column; " + kFormat);
  if (t.rows.size() < 4)
    throw InputError(source + ": " + std::to_string(t.rows.size()) + " rows; expected at least 4 (a piecewise cubic runs between them)");
  auto where = [&](size_t r) { return source + ": line " + std::to_string(r < line.size() ? line[r] : 0); };
  for (size_t r = 0; r < t.rows.size(); ++r) {
    const double x = t.rows[r][0];
    if (p.cycle_percent && !(x >= 0 && x <= 100))
      throw InputError(where(r) + ": cycle_percent " + fmt(x) + "; expected 0 to 100");
    if (!p.cycle_percent && !(std::abs(x) <= 1e6)) throw InputError(where(r) + ": time_s " + fmt(x) + "; expected within +-1e6 s");
    if (r > 0 && !(x > t.rows[r - 1][0]))
      throw InputError(where(r) + ": " + t.header[0] + " " + fmt(x) + " after " + fmt(t.rows[r - 1][0]) + "; expected strictly increasing");
    for (size_t j = 0; j < 4; ++j) {
      if (col[j] < 0) continue;
      const double v = t.rows[r][static_cast<size_t>(col[j])];
      const double bound = p.per_kg[j] ? kMaxAssistTorquePerKg : kMaxAssistTorque;
      if (!(std::abs(v) <= bound))
        throw InputError(where(r) + ": " + t.header[static_cast<size_t>(col[j])] + " = " + fmt(v) + "; expected within +-" + fmt(bound) +
                         (p.per_kg[j] ? " N m/kg" : " N m") + " (a motor torque beyond is a unit mix-up)");
    }
  }
  for (size_t j = 0; j < 4; ++j)
    if (col[j] >= 0)
      for (const std::vector<double>& row : t.rows) p.torque[j].push_back(row[static_cast<size_t>(col[j])]);
  for (const std::vector<double>& row : t.rows) p.x.push_back(row[0]);
  if (p.cycle_percent && p.x.back() == 100) {
    // a closing row at 100 % is the cycle's first row again
    if (p.x.front() != 0) throw InputError(source + ": a row at cycle_percent 100 closes the cycle; expected its first row at 0, not " + fmt(p.x.front()));
    for (size_t j = 0; j < 4; ++j)
      if (!p.torque[j].empty() && p.torque[j].back() != p.torque[j].front())
        throw InputError(source + ": " + t.header[static_cast<size_t>(col[j])] + " is " + fmt(p.torque[j].back()) + " at 100 % and " +
                         fmt(p.torque[j].front()) + " at 0 %; the cycle repeats, so they must be equal (or leave the row at 100 % out)");
    p.x.pop_back();
    for (std::vector<double>& v : p.torque)
      if (!v.empty()) v.pop_back();
    if (p.x.size() < 3) throw InputError(source + ": fewer than 4 distinct points of the cycle (a piecewise cubic runs between them)");
  }
  return p;
}

std::vector<std::array<double, 4>> assistTorques(const AssistProfile& p, const std::vector<double>& t, double cycle_start,
                                                 double cycle_length, double wearer_mass, double scale) {
  if (p.cycle_percent && !(cycle_length > 0)) throw InputError(p.source + ": cycle_percent needs a gait cycle of positive length");
  std::vector<std::array<double, 4>> out(t.size(), std::array<double, 4>{0, 0, 0, 0});
  for (size_t j = 0; j < 4; ++j) {
    if (p.torque[j].empty()) continue;
    // cycle_percent: periodic over 100 %, closed from the last row back to the first; time_s: its rows' span
    const Pchip s(p.x, p.torque[j], p.cycle_percent ? 100.0 : 0.0);
    const double unit = (p.per_kg[j] ? wearer_mass : 1.0) * scale;
    for (size_t k = 0; k < t.size(); ++k) {
      double x = t[k];
      if (p.cycle_percent) {
        // the sample's place in the cycle, u = 100 (t - t_0) / T, on the profile's repeat [x_0, x_0 + 100)
        x = 100 * (t[k] - cycle_start) / cycle_length;
        x -= 100 * std::floor((x - p.x.front()) / 100);
      } else if (t[k] < p.x.front() - 1e-9 || t[k] > p.x.back() + 1e-9) {
        throw InputError(p.source + ": time_s covers " + fmt(p.x.front()) + " to " + fmt(p.x.back()) + " s, but the gait has a sample at " +
                         fmt(t[k]) + " s");
      }
      out[k][j] = unit * s.value(x);
    }
  }
  return out;
}

}  // namespace hexo
