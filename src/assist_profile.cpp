#include <hexo/assist_profile.hpp>

#include <hexo/errors.hpp>
#include <hexo/io.hpp>
#include <hexo/signal.hpp>

#include <cmath>
#include <sstream>

namespace hexo {

namespace {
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
    throw InputError(source + ": " + std::to_string(t.rows.size()) + " rows; expected at least 4 (a cubic spline runs between them)");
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
    if (p.x.size() < 3) throw InputError(source + ": fewer than 4 distinct points of the cycle (a cubic spline runs between them)");
  }
  return p;
}

std::vector<std::array<double, 4>> assistTorques(const AssistProfile& p, const std::vector<double>& t, double cycle_start,
                                                 double cycle_length, double wearer_mass, double scale) {
  if (p.cycle_percent && !(cycle_length > 0)) throw InputError(p.source + ": cycle_percent needs a gait cycle of positive length");
  std::vector<std::array<double, 4>> out(t.size(), std::array<double, 4>{0, 0, 0, 0});
  for (size_t j = 0; j < 4; ++j) {
    if (p.torque[j].empty()) continue;
    const std::string what = p.source + ": " + kAssistJoints[j];
    // cycle_percent: periodic over 100 %, closed from the last row back to the first; time_s: not-a-knot
    const CubicSpline s = sampledSpline(p.x, p.torque[j], p.cycle_percent ? 100.0 : 0.0, what);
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
