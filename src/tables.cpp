#include <hexo/io.hpp>
#include <hexo/tables.hpp>

#include <algorithm>
#include <ostream>
#include <sstream>

namespace hexo {

int supportCode(const SupportState& s) { return (s.contact[0] ? 1 : 0) + (s.contact[1] ? 2 : 0); }

const char* supportName(const SupportState& s) {
  static constexpr const char* names[4] = {"none", "right", "left", "double"};
  return names[supportCode(s)];
}

int IdTable::column(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

namespace {
/// id.csv's numeric columns (all but the text `support`), units in the names.
std::vector<std::string> idColumnNames(const System& sys) {
  std::vector<std::string> n = {"time_s", "support_code"};
  for (const char* who : {"human", "exo"})
    for (const char* j : kJointNames) n.push_back(std::string(who) + "_" + j + "_deg");
  for (const char* who : {"human", "exo"})
    for (const char* j : kJointNames) n.push_back(std::string(who) + "_" + j + "_torque_Nm");
  for (const Strap& s : sys.straps)
    for (const char* c : {"_Fx_N", "_Fy_N", "_stretch_mm"}) n.push_back(s.name + c);
  for (const char* who : {"human", "exo"})
    for (const char* side : {"r", "l"})
      for (const char* c : {"_Fx_N", "_Fy_N", "_cop_x_m"}) n.push_back(std::string("grf_") + who + "_" + side + c);
  for (const char* c : {"base_x_m", "base_y_m", "pitch_deg", "human_residual_N", "exo_residual_N"}) n.push_back(c);
  // what the feet could not give, on each base: force (world) and moment about the base origin
  for (const char* who : {"human", "exo"})
    for (const char* c : {"_residual_Fx_N", "_residual_Fy_N", "_residual_Mz_Nm"}) n.push_back(std::string(who) + c);
  return n;
}

/// The values of sample k in idColumnNames' order, each handed to put.
template <class Put>
void idRowValues(const GaitKinematics& kin, size_t k, const IdSample& s, Put&& put) {
  const int q = static_cast<int>(k);
  put(kin.t[k]);
  put(supportCode(kin.support[k]));
  for (const Eigen::MatrixXd* m : {&kin.q_h, &kin.q_e})
    for (int j = 0; j < 6; ++j) put((*m)(q, kHipR + j) * kRad2Deg);
  for (const auto* tau : {&s.tau_h, &s.tau_e})
    for (double v : *tau) put(v);
  for (const StrapReaction& sr : s.straps) put(sr.F_E.x()), put(sr.F_E.y()), put(1000 * sr.stretch.norm());
  for (const auto* grf : {&s.grf_h, &s.grf_e})
    for (const FootReaction& f : *grf) put(f.F.x()), put(f.F.y()), put(f.loaded ? f.cop_x : 0.0);
  put(kin.q_h(q, kBaseX)), put(kin.q_h(q, kBaseY)), put(kin.q_h(q, kPitch) * kRad2Deg);
  put(s.residual_h.head<2>().norm()), put(s.residual_e.head<2>().norm());
  for (const Vec3<double>* res : {&s.residual_h, &s.residual_e}) put((*res)[0]), put((*res)[1]), put((*res)[2]);
}
}  // namespace

IdTable idTable(const System& sys, const GaitKinematics& kin, const IdResult& r, size_t first, size_t last) {
  IdTable t;
  t.names = idColumnNames(sys);
  last = std::min(last, r.samples.empty() ? 0 : r.samples.size() - 1);
  const size_t rows = r.samples.empty() || first > last ? 0 : last - first + 1;
  t.values.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(t.names.size()));
  t.support.resize(rows);
  for (size_t i = 0; i < rows; ++i) {
    const size_t k = first + i;
    Eigen::Index c = 0;
    t.support[i] = supportName(kin.support[k]);
    idRowValues(kin, k, r.samples[k], [&](double v) { t.values(static_cast<Eigen::Index>(i), c++) = v; });
  }
  return t;
}

void idCsvHeader(std::ostream& os, const System& sys) {
  const std::vector<std::string> n = idColumnNames(sys);
  // time_s, the support phase as text, then the numeric columns from support_code on
  os << n[0] << ",support";
  for (size_t c = 1; c < n.size(); ++c) os << "," << n[c];
  os << "\n";
}

void idCsvRow(std::ostream& os, const GaitKinematics& kin, size_t k, const IdSample& s) {
  int c = 0;
  idRowValues(kin, k, s, [&](double v) {
    os << (c == 0 ? "" : ",") << fmt(v);
    if (c++ == 0) os << "," << supportName(kin.support[k]);
  });
  os << "\n";
}

std::string idCsv(const System& sys, const GaitKinematics& kin, const IdResult& r, size_t first, size_t last) {
  std::ostringstream os;
  idCsvHeader(os, sys);
  for (size_t k = first; k < r.samples.size() && k <= last; ++k) idCsvRow(os, kin, k, r.samples[k]);
  return os.str();
}

CsvTable readIdCsv(const std::string& path) {
  // the text column `support` out of every line, then the CSV reader's checks on the rest
  const std::string text = readInputFile(path, "torque table");
  std::istringstream in(text);
  std::ostringstream kept;
  std::string line;
  int support = -2;  // column index of `support` (-1: none), found on the header line
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') {
      kept << line << "\n";
      continue;
    }
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    if (support == -2) {
      support = -1;
      for (size_t i = 0; i < cells.size(); ++i)
        if (cells[i] == "support" || cells[i] == "support\r") support = static_cast<int>(i);
    }
    for (size_t i = 0; i < cells.size(); ++i)
      if (static_cast<int>(i) != support) kept << (i == 0 || (support == 0 && i == 1) ? "" : ",") << cells[i];
    kept << "\n";
  }
  return parseCsv(kept.str(), path);
}

}  // namespace hexo
