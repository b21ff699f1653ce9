#include <hexo/gait.hpp>
#include <hexo/io.hpp>
#include <hexo/rnea.hpp>

#include "halves.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

namespace hexo {

namespace {

Fourier6 series(double a0, std::array<double, 12> ab) {
  Fourier6 f;
  f.a0 = a0;
  for (int k = 0; k < 6; ++k) f.a[k] = ab[2 * k], f.b[k] = ab[2 * k + 1];
  return f;
}

/// true if phase p lies in the cyclic interval [a, b)
bool inCyclic(double p, double a, double b) {
  auto wrap = [](double x) { return x - std::floor(x); };
  p = wrap(p), a = wrap(a), b = wrap(b);
  return a <= b ? (p >= a && p < b) : (p >= a || p < b);
}
}  // namespace

// Coefficients in degrees, from the core issue's table (OpenSim subject01, right cycle).
const Fourier6& DefaultGaitSeries::hip() {
  static const Fourier6 f = series(-0.2886, {22.7790, -1.5818, -6.5529, -2.4049, -1.3356, 2.5579, -0.5199, -0.4092, -0.1904,
                                             0.5311, 0.2018, 0.4163});
  return f;
}
const Fourier6& DefaultGaitSeries::knee() {
  static const Fourier6 f = series(-22.6660, {-1.1741, 21.2619, 21.3337, -6.0425, 2.5064, -7.3508, 1.7486, -0.8909, 0.6158,
                                              -1.5438, -0.2966, -0.5980});
  return f;
}
const Fourier6& DefaultGaitSeries::ankle() {
  static const Fourier6 f = series(3.6385, {-4.5015, 3.0480, 1.2440, -2.8288, -3.1923, -1.0068, 1.0602, 1.3337, 0.9777,
                                            -1.0882, -0.5168, 0.1699});
  return f;
}
const Fourier6& DefaultGaitSeries::pelvisTilt() {
  static const Fourier6 f = series(7.7815, {-0.8548, -0.4631, 0.6480, 0.9164, 0.2826, 0.1414, -0.0175, 0.4345, -0.0833,
                                            -0.0578, -0.0236, -0.1933});
  return f;
}

Gait defaultGait(int n) {
  if (n < 13) throw InputError("default gait: at least 13 samples per cycle, got " + std::to_string(n));
  Gait g;
  g.name = "default (OpenSim subject01 right cycle, 6-harmonic Fourier fit, made symmetric)";
  g.periodic = true;
  g.period = DefaultGaitSeries::period;
  g.t.resize(static_cast<size_t>(n));
  g.angles.resize(n, kNumAngles);
  const Fourier6 &H = DefaultGaitSeries::hip(), &K = DefaultGaitSeries::knee(), &A = DefaultGaitSeries::ankle(),
                 &P = DefaultGaitSeries::pelvisTilt();
  // The upper body's frame is OpenSim's pelvis frame turned by the mean pelvis tilt: its pitch is the
  // tilt about its mean (+ = leaning back), and its hip angle is OpenSim's hip flexion plus the mean
  // tilt, so every leg segment has exactly OpenSim's orientation in space (the feet are flat in
  // mid-stance). Torques do not depend on that constant offset.
  // The gait is symmetric: the left leg is the right one half a cycle later, and the pitch is the
  // half-cycle-periodic part of the tilt, the mean of itself and its half-cycle shift (the table's
  // even harmonics). The odd ones are subject01's own asymmetry, a first harmonic of 0.97 deg that
  // made right and left torques differ by 3.1 % of their range where a symmetric gait's agree to
  // 0.5 % (docs/motion_fit.md, "Right and left").
  for (int k = 0; k < n; ++k) {
    const double phi = static_cast<double>(k) / n, phl = phi + 0.5;
    g.t[static_cast<size_t>(k)] = phi * g.period;
    g.angles.row(k) << (0.5 * (P.value(phi) + P.value(phl)) - P.a0) * kDeg2Rad, (H.value(phi) + P.a0) * kDeg2Rad, K.value(phi) * kDeg2Rad, A.value(phi) * kDeg2Rad,
        (H.value(phl) + P.a0) * kDeg2Rad, K.value(phl) * kDeg2Rad, A.value(phl) * kDeg2Rad;
  }
  g.has_events = true;
  g.events = {0.0, 0.64, 0.50, 0.14};
  return g;
}

bool ColumnMap::empty() const {
  if (!time.empty() || unit != Unit::Auto) return false;
  for (size_t c = 0; c < column.size(); ++c)
    if (!column[c].empty() || sign[c] != 1) return false;
  return true;
}

ColumnMap parseColumnMap(const std::vector<std::string>& specs, const std::string& unit, const std::string& time_column) {
  ColumnMap m;
  m.time = time_column;
  if (unit == "deg") m.unit = ColumnMap::Unit::Deg;
  else if (unit == "rad") m.unit = ColumnMap::Unit::Rad;
  else if (unit != "auto") throw InputError("--angle-unit '" + unit + "': expected deg, rad or auto");
  for (const std::string& spec : specs) {
    const size_t eq = spec.find('=');
    std::string name = spec.substr(0, eq == std::string::npos ? 0 : eq), col = eq == std::string::npos ? "" : spec.substr(eq + 1);
    double sign = 1;
    if (!col.empty() && col[0] == '-') sign = -1, col.erase(0, 1);
    size_t c = 0;
    while (c < kAngleNames.size() && name != kAngleNames[c]) ++c;
    const bool known = c < kAngleNames.size() || name == "lumbar";  // lumbar: index kLumbar, just after the seven
    if (eq == std::string::npos || col.empty() || !known)
      throw InputError("--column '" + spec + "': expected ANGLE=COLUMN or ANGLE=-COLUMN with ANGLE one of pitch, hip_r, knee_r, "
                       "ankle_r, hip_l, knee_l, ankle_l, lumbar");
    if (!m.column[c].empty()) throw InputError("--column '" + spec + "': angle '" + name + "' is mapped twice");
    m.column[c] = col, m.sign[c] = sign;
  }
  return m;
}

namespace {
/// The column of angle c and its factor to radians with the sign: the mapped name if any, else
/// the format's; `header_deg` is a .mot/.sto file's inDegrees (-1: CSV, units from the suffix).
struct AngleColumn {
  int col = -1;
  double factor = 1;  // sign x (deg -> rad or 1)
  bool deg = false;
};
/// `optional`: a column the file need not have (the lumbar angle) unless mapped; col -1 when absent.
AngleColumn mappedColumn(const CsvTable& t, const ColumnMap& m, int c, int header_deg, const std::string& format_name, bool optional = false) {
  const std::string& path = t.source;
  const std::string& mapped = m.column[static_cast<size_t>(c)];
  AngleColumn a;
  const std::string name = mapped.empty() ? format_name : mapped;
  const char* role = c == kLumbar ? "lumbar" : kAngleNames[static_cast<size_t>(c)];
  if (optional && mapped.empty() && t.column(name) < 0 && t.column(name + "_deg") < 0 && t.column(name + "_rad") < 0) return a;
  if (header_deg < 0 && mapped.empty()) {  // CSV, hexo's names: NAME_deg or NAME_rad
    const int cd = t.column(name + "_deg"), cr = t.column(name + "_rad");
    if (cd < 0 && cr < 0) throw InputError(path + ": missing column '" + name + "_deg' (or '" + name + "_rad')");
    if (cd >= 0 && cr >= 0) throw InputError(path + ": both '" + name + "_deg' and '" + name + "_rad' given; keep one");
    a.col = cd >= 0 ? cd : cr;
    a.deg = cd >= 0;
  } else {
    a.col = t.column(name);
    if (a.col < 0)
      throw InputError(path + ": missing column '" + name + "'" +
                       (mapped.empty() ? std::string(" (OpenSim Gait10dof names expected)")
                                       : " (mapped to " + std::string(role) + " by --column)"));
    auto ends = [&](const char* suffix) {
      const std::string sfx(suffix);
      return name.size() > sfx.size() && name.compare(name.size() - sfx.size(), sfx.size(), sfx) == 0;
    };
    if (!mapped.empty() && m.unit != ColumnMap::Unit::Auto) a.deg = m.unit == ColumnMap::Unit::Deg;
    else if (header_deg >= 0) a.deg = header_deg == 1;
    else if (ends("_deg")) a.deg = true;
    else if (ends("_rad")) a.deg = false;
    else throw InputError(path + ": column '" + name + "': unit unknown; give --angle-unit deg or rad (or name it with _deg or _rad)");
  }
  a.factor = m.sign[static_cast<size_t>(c)] * (a.deg ? kDeg2Rad : 1.0);
  return a;
}

/// --angle-unit gives the unit of columns mapped by --column; without any it would change nothing (a
/// CSV's own columns name their unit, _deg or _rad, and a .mot's header says inDegrees).
void checkUnitActs(const CsvTable& t, const ColumnMap& m, bool unit_unknown = false) {
  if (m.unit == ColumnMap::Unit::Auto || unit_unknown) return;
  for (const std::string& c : m.column)
    if (!c.empty()) return;
  throw InputError(t.source + ": --angle-unit " + (m.unit == ColumnMap::Unit::Deg ? "deg" : "rad") +
                   " gives the unit of columns mapped by --column, and none is: this file's own columns say their unit (a CSV's "
                   "_deg or _rad, a .mot's inDegrees), so it would change nothing");
}

int timeColumn(const CsvTable& t, const ColumnMap& m) {
  const std::string name = m.time.empty() ? "time" : m.time;
  const int ct = t.column(name);
  if (ct < 0)
    throw InputError(t.source + ": no '" + name + "' column (seconds)" + (m.time.empty() ? "" : " (named by --time-column)") +
                     "; header has " + std::to_string(t.header.size()) + " columns");
  return ct;
}

/// Times and angles of a table, checked: time strictly increasing, angles within +-180 deg. cols:
/// the seven angles, then the lumbar angle (col -1: not recorded).
void fillAngles(const CsvTable& t, int ct, const AngleColumn (&cols)[kNumAngles + 1], const char* unit_hint, Gait& g) {
  const std::string& path = t.source;
  const int n = static_cast<int>(t.rows.size());
  if (n < 4) throw InputError(path + ": " + std::to_string(n) + " samples; a cubic spline needs at least 4");
  g.t.resize(static_cast<size_t>(n));
  g.angles.resize(n, kNumAngles);
  const bool lumbar = cols[kLumbar].col >= 0;
  g.lumbar.assign(lumbar ? static_cast<size_t>(n) : 0, 0.0);
  for (int k = 0; k < n; ++k) {
    const auto& r = t.rows[static_cast<size_t>(k)];
    g.t[static_cast<size_t>(k)] = r[static_cast<size_t>(ct)];
    if (k > 0 && !(g.t[static_cast<size_t>(k)] > g.t[static_cast<size_t>(k - 1)]))
      throw InputError(path + ": row " + std::to_string(k + 1) + ", column '" + t.header[static_cast<size_t>(ct)] + "': " +
                       fmt(g.t[static_cast<size_t>(k)]) + " s does not follow " + fmt(g.t[static_cast<size_t>(k - 1)]) +
                       " s; time must increase strictly");
    for (int c = 0; c < kNumAngles + 1; ++c) {
      const AngleColumn& a = cols[c];
      if (a.col < 0) continue;  // no lumbar angle
      const double v = r[static_cast<size_t>(a.col)];
      // a joint angle beyond +-180 deg cannot be a sagittal joint angle: a unit mix-up
      if (std::abs(v * a.factor) > std::numbers::pi)
        throw InputError(path + ": row " + std::to_string(k + 1) + ", column '" + t.header[static_cast<size_t>(a.col)] + "': " + fmt(v) +
                         (a.deg ? " deg" : " rad") + " is beyond 180 deg; is " + unit_hint + " right?");
      (c == kLumbar ? g.lumbar[static_cast<size_t>(k)] : g.angles(k, c)) = v * a.factor;
    }
  }
}
}  // namespace

Gait readGaitCsv(const std::string& path, const ColumnMap& map) { return gaitFromCsv(readCsv(path), map); }

Gait gaitFromCsv(const CsvTable& t, const ColumnMap& map) {
  const std::string& path = t.source;
  Gait g;
  g.name = path;
  const int ct = timeColumn(t, map);
  checkUnitActs(t, map);
  AngleColumn cols[kNumAngles + 1];
  for (int c = 0; c < kNumAngles; ++c) cols[c] = mappedColumn(t, map, c, -1, kAngleNames[static_cast<size_t>(c)]);
  cols[kLumbar] = mappedColumn(t, map, kLumbar, -1, "lumbar", true);
  const int bx = t.column("base_x_m"), by = t.column("base_y_m");
  if ((bx >= 0) != (by >= 0)) throw InputError(path + ": give both 'base_x_m' and 'base_y_m', or neither");
  fillAngles(t, ct, cols, "the unit", g);
  if (bx >= 0) {
    const int n = static_cast<int>(t.rows.size());
    g.has_base = true;
    g.base.resize(n, 2);
    for (int k = 0; k < n; ++k)
      g.base.row(k) << t.rows[static_cast<size_t>(k)][static_cast<size_t>(bx)], t.rows[static_cast<size_t>(k)][static_cast<size_t>(by)];
  }
  return g;
}

Gait readGaitMot(const std::string& path, const Vec2<double>* pelvis_to_hip, const ColumnMap& map) {
  return gaitFromStorage(readStorage(path), pelvis_to_hip, map);
}

Gait gaitFromStorage(const StorageTable& t, const Vec2<double>* pelvis_to_hip, const ColumnMap& map) {
  const std::string& path = t.source;
  const char* names[kNumAngles] = {"pelvis_tilt", "hip_flexion_r", "knee_angle_r", "ankle_angle_r",
                                   "hip_flexion_l", "knee_angle_l", "ankle_angle_l"};
  // a file without an inDegrees line (an older SIMM/OpenSim header) is in radians, OpenSim's default,
  // unless --angle-unit says otherwise: then every column is in that unit
  const bool unit_unknown = !t.in_degrees_given;
  checkUnitActs(t, map, unit_unknown);
  const int header_deg = unit_unknown && map.unit != ColumnMap::Unit::Auto ? (map.unit == ColumnMap::Unit::Deg ? 1 : 0) : (t.in_degrees ? 1 : 0);
  AngleColumn cols[kNumAngles + 1];
  for (int c = 0; c < kNumAngles; ++c) cols[c] = mappedColumn(t, map, c, header_deg, names[c]);
  cols[kLumbar] = mappedColumn(t, map, kLumbar, header_deg, "lumbar_extension", true);
  const int ct = timeColumn(t, map);
  Gait g;
  g.name = path;
  g.pelvis_translation = t.column("pelvis_tx") >= 0 && t.column("pelvis_ty") >= 0;
  int ctx = -1, cty = -1;
  if (pelvis_to_hip) {
    ctx = t.column("pelvis_tx"), cty = t.column("pelvis_ty");
    if (ctx < 0 || cty < 0) throw InputError(path + ": a measured base path needs columns 'pelvis_tx' and 'pelvis_ty'");
  }
  fillAngles(t, ct, cols,
             unit_unknown && map.unit == ColumnMap::Unit::Auto
                 ? "the unit (the file has no inDegrees line, so radians, OpenSim's default; --angle-unit deg if it holds degrees)"
                 : "inDegrees",
             g);
  if (pelvis_to_hip) {
    const int n = static_cast<int>(t.rows.size());
    g.has_base = true;
    g.base.resize(n, 2);
    for (int k = 0; k < n; ++k) {
      const auto& r = t.rows[static_cast<size_t>(k)];
      const Vec2<double> hip = Vec2<double>(r[static_cast<size_t>(ctx)], r[static_cast<size_t>(cty)]) +
                               Transform2<double>::fromAngle(g.angles(k, 0)).rotate(*pelvis_to_hip);
      g.base.row(k) << hip.x(), hip.y();
    }
  }
  return g;
}

Gait readGait(const std::string& path, const Vec2<double>* pelvis_to_hip, const ColumnMap& map) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".mot" || ext == ".sto") return readGaitMot(path, pelvis_to_hip, map);
  if (pelvis_to_hip) throw InputError(path + ": a pelvis-to-hip offset applies to OpenSim motion files only");
  return readGaitCsv(path, map);
}

/// What a gait's coordinates are computed from (GaitKinematics::source): sample k's, to the bit what
/// gaitKinematics tabulates when it stores them (it fills its tables from here).
class KinematicsSource {
 public:
  std::vector<CubicSpline> angles;  // the seven of kAngleNames, then the lumbar angle when recorded; knot k is sample k
  /// The base path before the fit: none yet (zero), a periodic gait's harmonics about its mean speed,
  /// a spline of the smoothed path (evaluated at the samples' times), or the recorded path's spline
  /// (at its knots).
  enum class Base { Zero, Harmonics, Smoothed, Recorded } base = Base::Zero;
  Fourier6 fx, fy;                  // Harmonics: x - speed (t - t0) and y, over the phase (t - t0) / period
  double base_speed = 0;            // Harmonics: m/s
  std::vector<CubicSpline> path;    // Smoothed, Recorded: x, y
  MotionCorrection correction;      // the motion fit's (empty: not fitted)
  double t0 = 0, period = 0, exo_delay = 0;
  bool periodic = false;

  size_t size() const { return periodic ? angles[0].knots() - 1 : angles[0].knots(); }
  double time(size_t k) const { return angles[0].knot(k); }
  bool lumbar() const { return angles.size() > kNumAngles; }

  /// The wearer's q, qd and qdd (9 each) at sample k before the fit.
  void recorded(size_t k, double* q, double* qd, double* qdd) const {
    for (int c = 0; c < kNumAngles; ++c) angles[static_cast<size_t>(c)].eval3AtKnot(k, q[kPitch + c], qd[kPitch + c], qdd[kPitch + c]);
    if (base == Base::Recorded)
      for (int c : {kBaseX, kBaseY}) path[static_cast<size_t>(c)].eval3AtKnot(k, q[c], qd[c], qdd[c]);  // t is knot k
    else
      baseAt(time(k), q, qd, qdd);
  }
  /// The same at any time t of the recording (the motion fit's grid between the samples:
  /// gaitKinematics, step 3); at a sample's time the numbers of recorded(k) up to round-off.
  void recordedAt(double t, double* q, double* qd, double* qdd) const {
    for (int c = 0; c < kNumAngles; ++c) angles[static_cast<size_t>(c)].eval3(t, q[kPitch + c], qd[kPitch + c], qdd[kPitch + c]);
    baseAt(t, q, qd, qdd);
  }
  /// The base path before the fit at time t (q, qd, qdd of x and y).
  void baseAt(double t, double* q, double* qd, double* qdd) const {
    switch (base) {
      case Base::Zero:
        for (int c : {kBaseX, kBaseY}) q[c] = qd[c] = qdd[c] = 0;
        break;
      case Base::Harmonics: {
        // x = v t + periodic part, derivatives per unit phase divided by the period (smoothBasePath)
        const double T = period, tk = t - t0, phi = tk / T;
        double y, yd, ydd;
        fx.eval3(phi, y, yd, ydd);
        q[kBaseX] = base_speed * tk + y, qd[kBaseX] = base_speed + yd / T, qdd[kBaseX] = ydd / (T * T);
        fy.eval3(phi, y, yd, ydd);
        q[kBaseY] = y, qd[kBaseY] = yd / T, qdd[kBaseY] = ydd / (T * T);
        break;
      }
      case Base::Smoothed:
      case Base::Recorded:
        for (int c : {kBaseX, kBaseY}) path[static_cast<size_t>(c)].eval3(t, q[c], qd[c], qdd[c]);
        break;
    }
  }
  /// The wearer's at sample k, fitted.
  void human(size_t k, double* q, double* qd, double* qdd) const {
    recorded(k, q, qd, qdd);
    correction.apply(time(k), q, qd, qdd);
  }
  /// Sample k: [q, qd, qdd] of the wearer (h) and of the exo (e); the lumbar angle's three when recorded.
  void sample(size_t k, double (&h)[3][kNumCoords], double (&e)[3][kNumCoords], double* lumbar3) const {
    human(k, h[0], h[1], h[2]);
    // the exo's pelvis and upper body are belted to the wearer's: the same base and pitch; its joint
    // angles are the wearer's at t - delay (clamped at the start of a recording), with the fit's
    // corrections there
    for (int o = 0; o < 3; ++o)
      for (int c : {kBaseX, kBaseY, kPitch}) e[o][c] = h[o][c];
    const double t = time(k), te = periodic ? t - exo_delay : std::max(t0, t - exo_delay);
    double d[kNumCoords], dd[kNumCoords], ddd[kNumCoords];
    correction.eval3(te, d, dd, ddd);  // zero when not fitted
    const bool fitted = !correction.empty();
    // the six joint angles' splines share their knots (CubicSpline::several): te's interval found once
    double tw = te;
    const size_t i = angles[1].locate(tw);
    for (int c = 1; c < kNumAngles; ++c) {
      const int qc = kPitch + c;
      double y, yd, ydd;
      const CubicSpline& a = angles[static_cast<size_t>(c)];
      if (a.sameKnots(angles[1])) a.eval3In(i, tw, y, yd, ydd);
      else a.eval3(te, y, yd, ydd);
      if (fitted) y = y + d[qc], yd = yd + dd[qc], ydd = ydd + ddd[qc];
      e[0][qc] = y, e[1][qc] = yd, e[2][qc] = ydd;
    }
    if (lumbar3 && lumbar()) angles[kNumAngles].eval3AtKnot(k, lumbar3[0], lumbar3[1], lumbar3[2]);
  }
};

bool GaitKinematics::hasLumbar() const { return source ? source->lumbar() : lumbar.rows() > 0; }

void GaitKinematics::sample(size_t k, std::array<VecX<double>, 6>& rows, Vec3<double>& lumbar3) const {
  lumbar3.setZero();
  if (!source) {
    const auto i = static_cast<Eigen::Index>(k);
    const Eigen::MatrixXd* src[6] = {&q_h, &qd_h, &qdd_h, &q_e, &qd_e, &qdd_e};
    for (size_t j = 0; j < 6; ++j) rows[j] = src[j]->row(i).transpose();  // sized beforehand: no allocation
    if (lumbar.rows() > 0) lumbar3 = lumbar.row(i).transpose();
    return;
  }
  double h[3][kNumCoords], e[3][kNumCoords];
  source->sample(k, h, e, lumbar3.data());
  for (int o = 0; o < 3; ++o)
    for (int c = 0; c < kNumCoords; ++c) rows[static_cast<size_t>(o)][c] = h[o][c], rows[static_cast<size_t>(3 + o)][c] = e[o][c];
}

namespace {
/// out's tables sized for `count` samples (storage kept when it fits); lumbar when `lumbar`.
void sizeTables(GaitKinematics& out, Eigen::Index count, bool lumbar) {
  for (Eigen::MatrixXd* m : {&out.q_h, &out.qd_h, &out.qdd_h, &out.q_e, &out.qd_e, &out.qdd_e}) m->resize(count, kNumCoords);
  out.lumbar.resize(lumbar ? count : 0, 3);
}
/// Row i of out's tables: sample k of src.
void fillRow(const KinematicsSource& src, size_t k, GaitKinematics& out, Eigen::Index i) {
  double h[3][kNumCoords], e[3][kNumCoords], l[3];
  src.sample(k, h, e, l);
  Eigen::MatrixXd* th[3] = {&out.q_h, &out.qd_h, &out.qdd_h};
  Eigen::MatrixXd* te[3] = {&out.q_e, &out.qd_e, &out.qdd_e};
  for (int o = 0; o < 3; ++o)
    for (int c = 0; c < kNumCoords; ++c) (*th[o])(i, c) = h[o][c], (*te[o])(i, c) = e[o][c];
  if (src.lumbar())
    for (int c = 0; c < 3; ++c) out.lumbar(i, c) = l[c];
}
/// Row i of out's tables from sample k of kin (stored or not).
void copySample(const GaitKinematics& kin, size_t k, GaitKinematics& out, Eigen::Index i) {
  if (kin.source) return fillRow(*kin.source, k, out, i);
  const auto ki = static_cast<Eigen::Index>(k);
  out.q_h.row(i) = kin.q_h.row(ki), out.qd_h.row(i) = kin.qd_h.row(ki), out.qdd_h.row(i) = kin.qdd_h.row(ki);
  out.q_e.row(i) = kin.q_e.row(ki), out.qd_e.row(i) = kin.qd_e.row(ki), out.qdd_e.row(i) = kin.qdd_e.row(ki);
  if (kin.lumbar.rows() > 0) out.lumbar.row(i) = kin.lumbar.row(ki);
}
}  // namespace

void GaitKinematics::rows(size_t first, size_t count, GaitKinematics& out) const {
  if (first + count > t.size() || first + count < first) throw InputError("samples " + std::to_string(first) + " to " +
                                                                          std::to_string(first + count) + " are out of the recording");
  const auto b = t.begin() + static_cast<std::ptrdiff_t>(first), e = b + static_cast<std::ptrdiff_t>(count);
  out.t.assign(b, e);
  out.support.assign(support.begin() + static_cast<std::ptrdiff_t>(first), support.begin() + static_cast<std::ptrdiff_t>(first + count));
  sizeTables(out, static_cast<Eigen::Index>(count), hasLumbar());
  for (size_t i = 0; i < count; ++i) copySample(*this, first + i, out, static_cast<Eigen::Index>(i));
  out.speed = speed;
  out.period = first == 0 && count == t.size() ? period : 0;
  out.fit = fit;
  out.source.reset();
}

namespace {

/// Lowest point (bottom of a contact sphere) of each foot, relative to the base origin.
struct FootPoints {
  std::vector<Vec2<double>> points[2];  // every contact point's bottom
  Vec2<double> lowest[2];
  int which[2];
};

void footPoints(const System& sys, Workspace<double>& ws, FootPoints& fp) {
  for (int side = 0; side < 2; ++side) {
    const int foot = sys.human_seg.foot(side);
    const Body& b = sys.human.body(foot);
    double best = 1e300;
    fp.points[side].resize(b.contacts.size());
    for (size_t j = 0; j < b.contacts.size(); ++j) {
      const Vec2<double> p = pointPosition(ws, foot, b.contacts[j].p_B) - Vec2<double>(0, b.contacts[j].radius);
      fp.points[side][j] = p;
      if (p.y() < best) best = p.y(), fp.lowest[side] = p, fp.which[side] = static_cast<int>(j);
    }
  }
}

/// Foot contact flags [right, left] per sample from the gait's events.
std::vector<std::array<bool, 2>> contactsFromEvents(const Gait& gait) {
  const GaitEvents& e = gait.events;
  std::vector<std::array<bool, 2>> c(gait.t.size());
  for (size_t k = 0; k < gait.t.size(); ++k) {
    const double t = gait.t[k];
    if (gait.periodic) {
      const double phi = (t - gait.t[0]) / gait.period;
      c[k] = {inCyclic(phi, e.hs_r, e.to_r), inCyclic(phi, e.hs_l, e.to_l)};
    } else {
      c[k] = {t >= e.hs_r && t < e.to_r, t >= e.hs_l && t < e.to_l};
    }
  }
  return c;
}

/// Foot contact flags from the feet's heights above the ground (the unfitted poses with their base path).
std::vector<std::array<bool, 2>> contactsFromHeights(const System& sys, const std::vector<double>& t, const KinematicsSource& src,
                                                     double height, double min_time) {
  Workspace<double> ws(sys.human);
  std::vector<std::array<bool, 2>> c(t.size());
  FootPoints fp{};
  VecX<double> q(kNumCoords);
  double qd[kNumCoords], qdd[kNumCoords];
  for (size_t k = 0; k < t.size(); ++k) {
    src.recorded(k, q.data(), qd, qdd);
    bodyPoses<double>(sys.human, ws, q);  // the feet's points need the poses alone
    footPoints(sys, ws, fp);
    auto& ck = c[k];
    ck = {fp.lowest[0].y() < height, fp.lowest[1].y() < height};
    if (!ck[0] && !ck[1]) ck[fp.lowest[0].y() <= fp.lowest[1].y() ? 0 : 1] = true;  // never airborne in walking
  }
  // A contact shorter than min_time is a swing foot passing close to the ground (a toe 1 cm up in
  // mid-swing), not a step: it is dropped, unless the foot is then the only one low enough.
  for (int side = 0; side < 2; ++side) {
    size_t k0 = 0;
    while (k0 < c.size()) {
      if (!c[k0][static_cast<size_t>(side)]) {
        ++k0;
        continue;
      }
      size_t k1 = k0;
      while (k1 < c.size() && c[k1][static_cast<size_t>(side)]) ++k1;
      const bool at_ends = k0 == 0 || k1 == c.size();  // a run cut by the recording's ends may be longer
      if (!at_ends && t[k1 - 1] - t[k0] < min_time)
        for (size_t k = k0; k < k1; ++k)
          if (c[k][static_cast<size_t>(1 - side)]) c[k][static_cast<size_t>(side)] = false;
      k0 = k1;
    }
  }
  return c;
}

/// Gait events from the feet's forward positions relative to the hip axis, for a recording without a
/// pelvis path (Zeni, Richards & Higginson 2008, "Two simple methods for determining gait events during
/// treadmill and overground walking using kinematic data", Gait Posture 27:710-714): a heel strike where
/// the heel is furthest ahead of the hip axis, a toe-off where the toe is furthest behind it. It needs
/// neither the ground nor the body's path, so segments that do not fit the recorded angles (the feet's
/// heights then wrong by centimetres) leave it as good as the angles. The heel and toe are the foot's
/// rearmost and foremost contact points. Per sample [right, left] contact flags; empty when a foot has no
/// strike or no toe-off, or its events do not alternate.
std::vector<std::array<bool, 2>> contactsFromFootPositions(const System& sys, const std::vector<double>& t, const KinematicsSource& src) {
  const size_t n = t.size();
  if (n < 5) return {};
  Workspace<double> ws(sys.human);
  VecX<double> q(kNumCoords);
  double qd[kNumCoords], qdd[kNumCoords];
  std::array<std::vector<double>, 2> heel, toe;  // forward of the hip axis (m), per sample
  std::array<std::array<size_t, 2>, 2> ends{};   // per side: index of the rearmost and the foremost contact point
  for (int side = 0; side < 2; ++side) {
    const Body& b = sys.human.body(sys.human_seg.foot(side));
    for (size_t j = 0; j < b.contacts.size(); ++j) {
      if (b.contacts[j].p_B.x() < b.contacts[ends[side][0]].p_B.x()) ends[side][0] = j;
      if (b.contacts[j].p_B.x() > b.contacts[ends[side][1]].p_B.x()) ends[side][1] = j;
    }
    heel[side].resize(n), toe[side].resize(n);
  }
  for (size_t k = 0; k < n; ++k) {
    src.recorded(k, q.data(), qd, qdd);
    bodyPoses<double>(sys.human, ws, q);
    for (int side = 0; side < 2; ++side) {
      const int foot = sys.human_seg.foot(side);
      const Body& b = sys.human.body(foot);
      heel[side][k] = pointPosition(ws, foot, b.contacts[ends[side][0]].p_B).x() - q[kBaseX];
      toe[side][k] = pointPosition(ws, foot, b.contacts[ends[side][1]].p_B).x() - q[kBaseX];
    }
  }
  // the extrema: each the largest within 0.25 s either side (a stride of walking takes 0.8-1.5 s) and
  // standing out of that stretch by a fifth of the signal's range, not at the recording's ends
  constexpr double kHalfWindow = 0.25, kProminence = 0.2;
  auto peaks = [&](const std::vector<double>& y) {
    std::vector<size_t> at;
    const auto [lo, hi] = std::minmax_element(y.begin(), y.end());
    const double range = *hi - *lo;
    for (size_t k = 1; k + 1 < n; ++k) {
      if (!(y[k] > y[k - 1] && y[k] >= y[k + 1])) continue;
      bool top = true;
      double low = y[k];
      for (size_t i = k; i-- > 0 && t[k] - t[i] <= kHalfWindow;) top = top && y[i] <= y[k], low = std::min(low, y[i]);
      for (size_t i = k + 1; i < n && t[i] - t[k] <= kHalfWindow; ++i) top = top && y[i] <= y[k], low = std::min(low, y[i]);
      if (top && y[k] - low > kProminence * range) at.push_back(k);
    }
    return at;
  };
  std::vector<std::array<bool, 2>> c(n);
  for (int side = 0; side < 2; ++side) {
    std::vector<double> behind(n);
    for (size_t k = 0; k < n; ++k) behind[k] = -toe[side][k];
    std::vector<std::pair<size_t, bool>> ev;  // sample, heel strike (true) or toe-off
    for (size_t k : peaks(heel[side])) ev.emplace_back(k, true);
    for (size_t k : peaks(behind)) ev.emplace_back(k, false);
    std::sort(ev.begin(), ev.end());
    const bool strikes = std::any_of(ev.begin(), ev.end(), [](const auto& e) { return e.second; });
    const bool offs = std::any_of(ev.begin(), ev.end(), [](const auto& e) { return !e.second; });
    if (!strikes || !offs) return {};
    for (size_t i = 1; i < ev.size(); ++i)
      if (ev[i].second == ev[i - 1].second) return {};
    // loaded from a strike to the next toe-off; before the first event as that event says
    bool loaded = !ev.front().second;
    for (size_t k = 0, e = 0; k < n; ++k) {
      while (e < ev.size() && ev[e].first <= k) loaded = ev[e++].second;
      c[k][static_cast<size_t>(side)] = loaded;
    }
  }
  return c;
}

/// Whether contact flags [right, left] per sample are walking's, by the rules hexo id's events check
/// reports on (apps/report.cpp, eventsCheck): never neither foot on the ground, every double support
/// handing the support from one foot to the other, no hand-over without one, no double support of
/// more than 0.5 s, and in each complete cycle of the right foot (a strike to the next) two double
/// supports of 5-25 % of it.
bool walkingContacts(const std::vector<double>& t, const std::vector<std::array<bool, 2>>& c) {
  struct Phase {
    int kind;  // 0 right alone, 1 left alone, 2 both, 3 neither
    size_t first, last;
  };
  std::vector<Phase> ph;
  for (size_t k = 0; k < c.size(); ++k) {
    const int kind = c[k][0] && c[k][1] ? 2 : c[k][0] ? 0 : c[k][1] ? 1 : 3;
    if (ph.empty() || ph.back().kind != kind) ph.push_back({kind, k, k});
    else ph.back().last = k;
  }
  for (size_t i = 0; i < ph.size(); ++i) {
    if (ph[i].kind == 3) return false;
    // a double support of more than half a second (walking's take 0.1-0.3 s) is standing, or no contact found
    if (ph[i].kind == 2 && t[ph[i].last] - t[ph[i].first] > 0.5) return false;
    if (i == 0 || i + 1 == ph.size()) continue;
    const int before = ph[i - 1].kind, after = ph[i + 1].kind;
    if (ph[i].kind == 2 && before == after) return false;   // a double support that hands nothing over
    if (ph[i].kind < 2 && after < 2 && after != ph[i].kind) return false;  // a hand-over without one
  }
  std::vector<size_t> strikes;
  for (size_t k = 1; k < c.size(); ++k)
    if (c[k][0] && !c[k - 1][0]) strikes.push_back(k);
  for (size_t i = 1; i < strikes.size(); ++i) {
    const double T = t[strikes[i]] - t[strikes[i - 1]];
    int count = 0;
    bool ok = true;
    for (const Phase& f : ph)
      if (f.kind == 2 && f.first >= strikes[i - 1] && f.first < strikes[i]) {
        const double d = (f.last + 1 < t.size() ? t[f.last + 1] : t[f.last]) - t[f.first];
        ++count, ok = ok && d >= 0.05 * T && d <= 0.25 * T;
      }
    if (count != 2 || !ok) return false;
  }
  return true;
}

/// The contacts of a recording without events: from the feet's heights, or where those are not
/// walking's (walkingContacts; segments that do not fit the recorded angles put the feet centimetres
/// off) and the feet's positions relative to the hip give walking's, from those (out.events_detected_by).
std::vector<std::array<bool, 2>> detectedContacts(const System& sys, const std::vector<double>& t, const KinematicsSource& src,
                                                  const GaitOptions& opt, GaitKinematics& out) {
  std::vector<std::array<bool, 2>> c = contactsFromHeights(sys, t, src, opt.contact_height, opt.min_contact_time);
  out.events_detected_by = GaitKinematics::Detection::Heights;
  if (!opt.positions_fallback || walkingContacts(t, c)) return c;
  std::vector<std::array<bool, 2>> z = contactsFromFootPositions(sys, t, src);
  if (z.empty() || !walkingContacts(t, z)) return c;
  out.events_detected_by = GaitKinematics::Detection::FootPositions;
  return z;
}

struct RawBasePath {
  std::vector<double> x, y;  // per sample (a periodic gait: one more, the next cycle's start)
};

/// The base path of feet rolling on the ground without slipping. Within a foot, its contact points
/// share the support by w_j = exp(-(h_j - h_min)/eps), so the foot rolls smoothly from heel to toe:
///   y_base = -softmin_j h_j,  softmin = h_min - eps log sum_j w_j      (heights relative to the base)
///   dx_base = -sum_j w_j dx_j / sum_j w_j                               (no slip)
/// With support states, each loaded foot has its own soft minimum and the feet are weighted W_f: 1 in
/// single support, moving from the trailing to the leading foot by a smoothstep over double support.
/// Without (support == nullptr), both feet's points are pooled, so the lower foot carries the body.
RawBasePath rollingBasePath(const System& sys, const Gait& gait, const KinematicsSource& src,
                            const std::vector<SupportState>* support, double eps, int threads) {
  const int n = static_cast<int>(gait.t.size());
  const int m = gait.periodic ? n + 1 : n;
  RawBasePath out{std::vector<double>(static_cast<size_t>(m)), std::vector<double>(static_cast<size_t>(m))};
  // each sample's height and forward step (into out.x, summed below), the samples' halves on
  // `threads`; a half's first step needs the sample before it, posed again there
  detail::overHalves(m, threads, [&](int, int first, int last) {
    Workspace<double> ws(sys.human);
    FootPoints prev{}, cur{};
    VecX<double> q(kNumCoords);
    double qd[kNumCoords], qdd[kNumCoords];
    auto pose = [&](int k, FootPoints& fp) {
      src.recorded(static_cast<size_t>(k % n), q.data(), qd, qdd);  // the angles; the base at the origin
      q[kBaseX] = q[kBaseY] = 0;
      bodyPoses<double>(sys.human, ws, q);  // the feet's points need the poses alone
      footPoints(sys, ws, fp);
    };
    if (first > 0) pose(first - 1, prev);
    for (int k = first; k < last; ++k) {
      pose(k, cur);
      // soft minimum and weighted no-slip motion of a set of points, relative to the base
      auto roll = [&](const std::vector<int>& sides, double& height, double& dx) {
        double hmin = 1e300;
        for (int side : sides) hmin = std::min(hmin, cur.lowest[side].y());
        double sw = 0, sdx = 0;
        for (int side : sides)
          for (size_t j = 0; j < cur.points[side].size(); ++j) {
            const double w = std::exp(-(cur.points[side][j].y() - hmin) / eps);
            sw += w;
            if (k > 0) sdx += w * (cur.points[side][j].x() - prev.points[side][j].x());
          }
        height = hmin - eps * std::log(sw);
        dx = sdx / sw;
      };
      double h = 0, dx = 0;
      if (!support) {
        roll({0, 1}, h, dx);
      } else {
        const SupportState& s = (*support)[static_cast<size_t>(k % n)];
        double W[2] = {s.contact[0] ? 1.0 : 0.0, s.contact[1] ? 1.0 : 0.0};
        if (s.doubleSupport()) {
          const double u = s.ds_fraction, lead = u * u * (3 - 2 * u);
          W[s.trailing] = 1 - lead, W[1 - s.trailing] = lead;
        }
        for (int side = 0; side < 2; ++side) {
          if (W[side] == 0) continue;
          double hs, dxs;
          roll({side}, hs, dxs);
          h += W[side] * hs, dx += W[side] * dxs;
        }
      }
      out.y[static_cast<size_t>(k)] = -h;
      out.x[static_cast<size_t>(k)] = dx;
      std::swap(prev, cur);
    }
  });
  // x_k = x_{k-1} - dx_k from x_0 = 0
  out.x[0] = 0;
  for (int k = 1; k < m; ++k) out.x[static_cast<size_t>(k)] = out.x[static_cast<size_t>(k - 1)] - out.x[static_cast<size_t>(k)];
  return out;
}

/// Low-pass of the base path with its derivatives, as src's base and out's speed: a periodic gait
/// keeps the joint angles' 6 harmonics (about the mean speed), others a 4th-order zero-lag
/// Butterworth at opt.base_cutoff, splined.
void smoothBasePath(const Gait& gait, const RawBasePath& raw, const GaitOptions& opt, KinematicsSource& src, GaitKinematics& out) {
  const int n = static_cast<int>(gait.t.size());
  if (gait.periodic) {
    const double T = gait.period;
    if (std::abs(gait.t[1] - gait.t[0] - T / n) > 1e-9 * T)
      throw InputError(gait.name + ": a periodic gait must be uniformly sampled over one period");
    out.speed = (raw.x[static_cast<size_t>(n)] - raw.x[0]) / T;
    std::vector<double> xs(static_cast<size_t>(n)), ys(static_cast<size_t>(n));
    for (int k = 0; k < n; ++k) {
      xs[static_cast<size_t>(k)] = raw.x[static_cast<size_t>(k)] - out.speed * (gait.t[static_cast<size_t>(k)] - gait.t[0]);
      ys[static_cast<size_t>(k)] = raw.y[static_cast<size_t>(k)];
    }
    src.fx = Fourier6::fit(xs), src.fy = Fourier6::fit(ys);
    src.base_speed = out.speed;
    src.base = KinematicsSource::Base::Harmonics;
    return;
  }
  const double fs = filterRate(gait.t);  // lowpassFiltFiltAt's
  const std::vector<double> fx = lowpassFiltFiltAt(gait.t, raw.x, std::min(opt.base_cutoff, 0.45 * fs), 4);
  const std::vector<double> fy = lowpassFiltFiltAt(gait.t, raw.y, std::min(opt.base_cutoff, 0.45 * fs), 4);
  src.path = {CubicSpline(gait.t, fx, CubicSpline::End::NotAKnot, gait.name + " base x"),
              CubicSpline(gait.t, fy, CubicSpline::End::NotAKnot, gait.name + " base y")};
  src.base = KinematicsSource::Base::Smoothed;
  out.speed = (fx.back() - fx.front()) / (gait.t.back() - gait.t.front());
}

}  // namespace

namespace {
/// The motion fit's grid (GaitOptions::fit_grid_per_knot). The fit's corrections have 9 unknowns
/// a knot interval (40 ms by default), and its rows are made at the samples (its contact rows every
/// 5 ms and its dynamic rows every 10 ms where the samples are that dense, at every sample of a
/// coarser recording: src/motion_fit.cpp). With fewer than about two samples a knot interval the
/// rows no longer hold the corrections: on the default gait at 16, 20 and 28 samples a cycle the fit
/// did not converge in 60 iterations and left base residuals of 227-393 N (docs/motion_fit.md,
/// "Coarse samples"). So a sample interval wider than a knot interval / per_knot is cut into the
/// fewest equal parts that are not, at points on the recording's own splines; every sample is a
/// grid point at its time to the bit, and an interval no wider stays as it is (a recording with one
/// gap is refined in the gap alone). The contacts at the new points: from the gait's events when it
/// has them (as times, Gait::event_times, or as phases), else each point has its nearest sample's
/// (a flag changes somewhere between two samples: the point halfway takes the later one's).
/// Measured on the cycle-normalised recording at 2 % steps (docs/motion_fit.md, "Coarse samples"),
/// the events at the grid's points moved the moments by several per cent, so they are taken from
/// the given times where there are some. The correction is a function of time, applied at the
/// samples as ever.
struct FitGrid {
  bool refined = false;
  std::vector<double> t;
  std::vector<std::array<bool, 2>> contact;
  std::vector<int> sample;  // (refined) each point's sample, or -1 between samples
};
FitGrid fitGrid(const Gait& gait, const std::vector<std::array<bool, 2>>& contact, double knot_spacing, int per_knot) {
  FitGrid g;
  const size_t n = gait.t.size(), intervals = gait.periodic ? n : n - 1;
  // the parts of interval k (from sample k to the next, a periodic gait's last to the first a period on)
  auto end = [&](size_t k) { return k + 1 < n ? gait.t[k + 1] : gait.t.front() + gait.period; };
  auto parts = [&](size_t k) {
    return per_knot > 0 ? std::max<size_t>(1, static_cast<size_t>(std::ceil((end(k) - gait.t[k]) * per_knot / knot_spacing - 1e-9))) : 1;
  };
  for (size_t k = 0; k < intervals && !g.refined; ++k) g.refined = parts(k) > 1;
  if (!g.refined) {
    g.t = gait.t, g.contact = contact;
    return g;
  }
  std::vector<std::pair<size_t, size_t>> between;  // (interval, part) of each point; part 0: the sample
  for (size_t k = 0; k < intervals; ++k) {
    const size_t m = parts(k);
    const double a = gait.t[k], b = end(k);
    for (size_t i = 0; i < m; ++i) {
      g.t.push_back(i == 0 ? a : a + (b - a) * static_cast<double>(i) / static_cast<double>(m));
      g.sample.push_back(i == 0 ? static_cast<int>(k) : -1);
      between.push_back({k, i});
    }
  }
  if (!gait.periodic) g.t.push_back(gait.t.back()), g.sample.push_back(static_cast<int>(n - 1)), between.push_back({n - 1, 0});
  if (!gait.event_times.empty()) {
    g.contact = contactsFromEventTimes(g.t, gait.event_times, gait.periodic ? gait.period : 0);
  } else if (gait.has_events && gait.contact.empty()) {
    Gait fine;
    fine.t = g.t, fine.periodic = gait.periodic, fine.period = gait.period, fine.events = gait.events;
    g.contact = contactsFromEvents(fine);
  } else {
    g.contact.resize(g.t.size());
    for (size_t j = 0; j < g.t.size(); ++j) {
      const auto [k, i] = between[j];
      const size_t next = k + 1 < n ? k + 1 : 0;
      g.contact[j] = i == 0 || 2 * i < parts(k) ? contact[k] : contact[next];
    }
  }
  return g;
}
}  // namespace

GaitKinematics gaitKinematics(const System& sys, const Gait& gait, const GaitOptions& opt) {
  checkCoordinateLayout(sys.human, sys.human_seg);
  checkCoordinateLayout(sys.exo, sys.exo_seg);
  const int n = static_cast<int>(gait.t.size());
  if (n < 4) throw InputError(gait.name + ": at least 4 samples needed");
  if (gait.angles.rows() != n || gait.angles.cols() != kNumAngles) throw InputError(gait.name + ": angle table has the wrong shape");
  if (!gait.contact.empty() && static_cast<int>(gait.contact.size()) != n) throw InputError(gait.name + ": one contact pair per sample expected");
  if (!(opt.exo_delay >= 0 && std::isfinite(opt.exo_delay))) throw InputError("exo delay must be >= 0 s");
  GaitKinematics out;
  out.t = gait.t;
  out.period = gait.periodic ? gait.period : 0;
  out.event_times = gait.event_times;
  // what every sample's coordinates are computed from (KinematicsSource): tabulated at the end, or kept
  auto source = std::make_shared<KinematicsSource>();
  KinematicsSource& src = *source;
  src.t0 = gait.t.front(), src.period = out.period, src.exo_delay = opt.exo_delay, src.periodic = gait.periodic;

  // 1. Angle splines (after the optional low-pass of a recording). A periodic gait closes the loop
  //    with the first sample one period later.
  if (opt.input_cutoff < 0 || !std::isfinite(opt.input_cutoff)) throw InputError("input low-pass cut-off must be >= 0 Hz");
  const bool filter = opt.input_cutoff > 0 && !gait.periodic;
  auto prepared = [&](std::vector<double> y) { return filter ? lowpassFiltFiltAt(gait.t, y, opt.input_cutoff, opt.input_order, n / 2) : y; };
  std::vector<std::vector<double>> channels;
  std::vector<std::string> names;
  for (int c = 0; c < kNumAngles; ++c) {
    std::vector<double> y(static_cast<size_t>(n));
    for (int k = 0; k < n; ++k) y[static_cast<size_t>(k)] = gait.angles(k, c);
    channels.push_back(prepared(std::move(y)));
    names.push_back(gait.name + " column " + kAngleNames[static_cast<size_t>(c)]);
  }
  // the torso's angle to the pelvis, when recorded: filtered and splined like the joint angles (an
  // eighth series on the same system)
  if (!gait.lumbar.empty()) {
    if (static_cast<int>(gait.lumbar.size()) != n) throw InputError(gait.name + ": one lumbar angle per sample expected");
    channels.push_back(prepared(gait.lumbar));
    names.push_back(gait.name + " column lumbar");
  }
  src.angles = sampledSplines(gait.t, std::move(channels), out.period, names);  // one shared system

  // 2. Contacts, then the base path (docs/inverse_dynamics.md): a measured one as given, or the feet
  //    rolling on the ground. Without events, a first pass with both feet always eligible finds the
  //    contacts from the feet's heights.
  std::vector<std::array<bool, 2>> contact;
  double q[kNumCoords], qd[kNumCoords], qdd[kNumCoords];
  // the wearer's mean forward speed over the recording, from its first and last samples
  auto meanSpeed = [&]() {
    src.human(static_cast<size_t>(n - 1), q, qd, qdd);
    const double x1 = q[kBaseX];
    src.human(0, q, qd, qdd);
    return (x1 - q[kBaseX]) / (gait.t.back() - gait.t.front());
  };
  if (gait.has_base) {
    if (gait.base.rows() != n || gait.base.cols() != 2) throw InputError(gait.name + ": base path table has the wrong shape");
    std::vector<std::vector<double>> xy(2, std::vector<double>(static_cast<size_t>(n)));
    for (int c : {0, 1}) {
      for (int k = 0; k < n; ++k) xy[static_cast<size_t>(c)][static_cast<size_t>(k)] = gait.base(k, c);
      xy[static_cast<size_t>(c)] = prepared(std::move(xy[static_cast<size_t>(c)]));
    }
    src.path = sampledSplines(gait.t, std::move(xy), out.period, {gait.name + " base_x", gait.name + " base_y"});
    src.base = KinematicsSource::Base::Recorded;
    out.speed = meanSpeed();
    contact = !gait.contact.empty() ? gait.contact : gait.has_events ? contactsFromEvents(gait) : detectedContacts(sys, gait.t, src, opt, out);
    out.support = supportStates(gait.t, contact, out.period);
  } else {
    if (!gait.contact.empty()) {
      contact = gait.contact;
    } else if (gait.has_events) {
      contact = contactsFromEvents(gait);
    } else {
      smoothBasePath(gait, rollingBasePath(sys, gait, src, nullptr, opt.rolling_blend, opt.threads), opt, src, out);
      contact = detectedContacts(sys, gait.t, src, opt, out);
    }
    out.support = supportStates(gait.t, contact, out.period);
    smoothBasePath(gait, rollingBasePath(sys, gait, src, &out.support, opt.rolling_blend, opt.threads), opt, src, out);
  }

  // 3. The motion fitted to the model: loaded feet on the ground without sliding, swing feet above it,
  //    the angles changed as little as that needs (include/hexo/motion_fit.hpp). The exo's joints
  //    take the same corrections at their delayed time (KinematicsSource::sample).
  using FitMode = MotionFitOptions::Mode;
  FitMode mode = opt.fit.mode == FitMode::Auto ? (gait.has_base ? FitMode::Off : FitMode::Full) : opt.fit.mode;
  if (mode == FitMode::Off)
    out.fit.message = opt.fit.mode == FitMode::Auto ? "the recording gives the base path, used as recorded (--fit auto)" : "--fit none";
  // the fit solves one system over the whole recording (banded, so its memory grows with the
  // recording's length): bounded, so that a long one cannot take minutes (windowed fitting of long
  // recordings is not there yet)
  const double span = gait.periodic ? gait.period : gait.t.back() - gait.t.front();
  const double longest = kMaxFitKnots * opt.fit.knot_spacing;
  if (mode != FitMode::Off && span > longest) {
    const std::string why = gait.name + ": " + fmt(span) + " s is longer than the motion fit takes (" + fmt(longest) +
                            " s at its knot spacing); give a shorter recording, or --fit none";
    if (opt.fit.mode != FitMode::Auto) throw InputError(why);
    mode = FitMode::Off;
    out.fit.message = why + " (not fitted)";
  }
  if (opt.fit_grid_per_knot < 0) throw InputError("the motion fit's grid: " + std::to_string(opt.fit_grid_per_knot) + " points per knot interval; expected 0 or more");
  if (mode != FitMode::Off) {
    // the unfitted motion evaluated sample by sample, not tabulated, on the fit's grid (fitGrid): the
    // samples, or for a recording coarser than the fit's rows need, its splines between them as well
    FitGrid grid = fitGrid(gait, contact, opt.fit.knot_spacing, opt.fit_grid_per_knot);
    MotionFitInput in{std::move(grid.t), out.period, {}, {}, {}, gait.has_base, std::move(grid.contact)};
    if (!grid.refined)
      in.recorded = [&src](int k, double* qk, double* qdk, double* qddk) { src.recorded(static_cast<size_t>(k), qk, qdk, qddk); };
    else
      in.recorded = [&src, &sample = grid.sample, &t = in.t](int j, double* qk, double* qdk, double* qddk) {
        const int k = sample[static_cast<size_t>(j)];
        if (k >= 0) src.recorded(static_cast<size_t>(k), qk, qdk, qddk);  // a sample: its knot's numbers
        else src.recordedAt(t[static_cast<size_t>(j)], qk, qdk, qddk);
      };
    in.recorded_concurrent = true;  // KinematicsSource::recorded is const and keeps no state
    MotionFitOptions fo = opt.fit;
    fo.blend = opt.rolling_blend;
    if (mode == FitMode::Contact) fo.sigma_cop = fo.sigma_force = fo.sigma_force_rate = 0;
    MotionFitResult fit = opt.shared_fit ? opt.shared_fit->get(fitInputKey(sys, in, fo), [&] { return fitMotion(sys, in, fo); })
                                         : fitMotion(sys, in, fo);
    src.correction = std::move(fit.correction);
    out.speed = out.period > 0 && !gait.has_base ? fit.speed : meanSpeed();
    out.fit = fit.report;
  }

  if (!opt.stored) {
    out.source = std::move(source);
    return out;
  }
  sizeTables(out, n, src.lumbar());
  // each row its own sample's (KinematicsSource evaluates without state): the halves on GaitOptions::threads
  detail::overHalves(n, opt.threads, [&](int, int first, int last) {
    for (int k = first; k < last; ++k) fillRow(src, static_cast<size_t>(k), out, k);
  });
  return out;
}

namespace {
/// The samples where a foot's contact begins after a swing seen for at least kMinSwing (its heel
/// strikes). A recording that begins with the foot off the ground for less than that shows no
/// strike there: the foot may have been lifting, or the start of a filtered recording may have
/// lifted it, and a cycle from there would not be a complete one.
constexpr double kMinSwing = 0.1;  // s; a walking swing lasts about 0.4 s
std::vector<size_t> heelStrikes(const GaitKinematics& kin, int side) {
  if (kin.period > 0) throw InputError("cycle selection: the gait is periodic, already one full cycle");
  const auto s = static_cast<size_t>(side);
  std::vector<size_t> strikes;
  if (!kin.event_times.empty()) {
    // a strike given with --events is one at its sample (the first at or after it), however little of its
    // swing the recording holds, the recording's first sample too
    for (double ts : kin.event_times.times[side == 0 ? 0 : 2]) {
      const auto it = std::lower_bound(kin.t.begin(), kin.t.end(), ts - 1e-9);
      if (it != kin.t.end()) strikes.push_back(static_cast<size_t>(it - kin.t.begin()));
    }
    std::sort(strikes.begin(), strikes.end());
    strikes.erase(std::unique(strikes.begin(), strikes.end()), strikes.end());
    return strikes;
  }
  size_t lift = 0;  // first sample of the current swing
  for (size_t k = 1; k < kin.support.size(); ++k) {
    if (!kin.support[k].contact[s] && kin.support[k - 1].contact[s]) lift = k;
    if (kin.support[k].contact[s] && !kin.support[k - 1].contact[s] && kin.t[k - 1] - kin.t[lift] >= kMinSwing - 1e-9) strikes.push_back(k);
  }
  return strikes;
}
}  // namespace

std::vector<SampleRange> gaitCycles(const GaitKinematics& kin, int side) {
  const std::vector<size_t> strikes = heelStrikes(kin, side);
  std::vector<SampleRange> out;
  for (size_t i = 1; i < strikes.size(); ++i) out.push_back({strikes[i - 1], strikes[i]});
  return out;
}

double stanceFootSpeed(const System& sys, const GaitKinematics& kin) {
  Workspace<double> ws(sys.human);
  std::array<VecX<double>, 6> rows;
  for (auto& r : rows) r.resize(kNumCoords);
  Vec3<double> lumbar;
  FootPoints fp{};
  std::vector<double> v;
  for (size_t k = 0; k < kin.t.size(); ++k) {
    const SupportState& s = kin.support[k];
    if (s.contact[0] == s.contact[1]) continue;  // double support (or neither): two feet share the rolling
    kin.sample(k, rows, lumbar);
    forwardKinematics<double>(sys.human, ws, rows[0], rows[1], rows[2]);
    footPoints(sys, ws, fp);
    const int side = s.contact[0] ? 0 : 1, foot = sys.human_seg.foot(side);
    const Body& b = sys.human.body(foot);
    if (!b.contacts.empty()) v.push_back(pointVelocity(ws, foot, b.contacts[static_cast<size_t>(fp.which[side])].p_B).x());
  }
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

SampleRange gaitCycle(const GaitKinematics& kin, int side) {
  const std::vector<SampleRange> cycles = gaitCycles(kin, side);
  if (cycles.empty())
    throw InputError(std::string("no complete ") + (side ? "left" : "right") + " gait cycle in the recording (" +
                     std::to_string(heelStrikes(kin, side).size()) + " heel strike(s) found; a cycle runs from one to the next)");
  return cycles.front();
}

GaitKinematics pickRows(const GaitKinematics& kin, const std::vector<size_t>& rows) {
  GaitKinematics out;
  const auto m = static_cast<Eigen::Index>(rows.size());
  sizeTables(out, m, kin.hasLumbar());
  for (Eigen::Index i = 0; i < m; ++i) {
    const size_t k = rows[static_cast<size_t>(i)];
    if (k >= kin.t.size()) throw InputError("sample " + std::to_string(k) + " is out of the recording");
    out.t.push_back(kin.t[k]);
    out.support.push_back(kin.support[k]);
    copySample(kin, k, out, i);
  }
  out.speed = kin.speed;
  out.period = rows.size() == kin.t.size() ? kin.period : 0;
  out.fit = kin.fit;
  out.events_detected_by = kin.events_detected_by;
  out.event_times = kin.event_times;
  return out;
}

GaitKinematics sliceKinematics(const GaitKinematics& kin, SampleRange rows) {
  if (!(rows.first < rows.last && rows.last < kin.t.size())) throw InputError("sample range out of the recording");
  GaitKinematics out;
  const auto n = static_cast<Eigen::Index>(rows.last - rows.first + 1);
  kin.rows(rows.first, rows.last - rows.first + 1, out);
  out.speed = (out.q_h(n - 1, kBaseX) - out.q_h(0, kBaseX)) / (out.t.back() - out.t.front());
  out.period = 0;
  out.fit = {};
  return out;
}

void parseEventSpec(const std::string& spec, double t0, double span, EventTimes& out) {
  const char* names[4] = {"right_strike", "right_off", "left_strike", "left_off"};
  const size_t eq = spec.find('=');
  const std::string name = spec.substr(0, eq == std::string::npos ? 0 : eq);
  int which = -1;
  for (int i = 0; i < 4; ++i)
    if (name == names[i]) which = i;
  if (eq == std::string::npos || which < 0)
    throw InputError("--events '" + spec + "': expected EVENT=T[,T...] with EVENT one of right_strike, right_off, left_strike, left_off "
                     "and T in s (or P% of the recording)");
  std::string rest = spec.substr(eq + 1);
  if (rest.empty()) throw InputError("--events '" + spec + "': no time given");
  size_t pos = 0;
  while (pos <= rest.size()) {
    const size_t comma = std::min(rest.find(',', pos), rest.size());
    std::string item = rest.substr(pos, comma - pos);
    const bool percent = !item.empty() && item.back() == '%';
    if (percent) item.pop_back();
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(v))
      throw InputError("--events '" + spec + "': '" + rest.substr(pos, comma - pos) + "' is not a time (s) or a percentage (P%)");
    const double tv = percent ? t0 + v / 100 * span : v;
    // a time rounded to a tenth of a millisecond (0.6333 for a recording that starts at 0.63333333 s) is
    // still at its end: within half a millisecond outside it, taken there
    constexpr double kEndTolerance = 5e-4;  // s
    if (tv < t0 - kEndTolerance || tv > t0 + span + kEndTolerance)
      throw InputError("--events '" + spec + "': " + fmtTime(tv) + " s is outside the recording (" + fmtTime(t0) + " to " + fmtTime(t0 + span) + " s)");
    out.times[static_cast<size_t>(which)].push_back(std::clamp(tv, t0, t0 + span));
    pos = comma + 1;
  }
}

std::vector<std::array<bool, 2>> contactsFromEventTimes(const std::vector<double>& t, const EventTimes& e, double period) {
  std::vector<std::array<bool, 2>> c(t.size());
  for (int side = 0; side < 2; ++side) {
    // (time, is strike), in time order; they must alternate
    std::vector<std::pair<double, bool>> ev;
    for (double v : e.times[static_cast<size_t>(2 * side)]) ev.push_back({v, true});
    for (double v : e.times[static_cast<size_t>(2 * side + 1)]) ev.push_back({v, false});
    const char* foot = side ? "left" : "right";
    if (ev.empty()) throw InputError(std::string("--events: no event of the ") + foot + " foot; give its strikes and toe-offs");
    std::sort(ev.begin(), ev.end());
    for (size_t i = 1; i < ev.size(); ++i)
      if (ev[i].second == ev[i - 1].second)
        throw InputError(std::string("--events: the ") + foot + " foot's " + (ev[i].second ? "strikes" : "toe-offs") + " at " + fmt(ev[i - 1].first) +
                         " and " + fmt(ev[i].first) + " s have no " + (ev[i].second ? "toe-off" : "strike") + " between them");
    if (period > 0 && ev.front().second == ev.back().second)
      throw InputError(std::string("--events: a periodic gait's ") + foot + " strikes and toe-offs must alternate around the cycle");
    for (size_t k = 0; k < t.size(); ++k) {
      // the last event at or before t (periodic: the last of the cycle wraps to before the first)
      const std::pair<double, bool>* last = nullptr;
      for (const auto& x : ev)
        if (x.first <= t[k] + 1e-12) last = &x;
      const bool loaded = last ? last->second : (period > 0 ? ev.back().second : !ev.front().second);
      c[k][static_cast<size_t>(side)] = loaded;
    }
  }
  return c;
}

std::vector<std::string> eventEdgeWarnings(const std::vector<double>& t, const EventTimes& e, double period) {
  std::vector<std::string> out;
  if (period > 0 || t.size() < 2) return out;
  std::array<std::vector<std::pair<double, bool>>, 2> ev;  // each foot's (time, is strike), in time order
  double longest[2] = {0, 0};                               // [swing, stance]: the longest complete ones of either foot
  for (int side = 0; side < 2; ++side) {
    for (double v : e.times[static_cast<size_t>(2 * side)]) ev[static_cast<size_t>(side)].push_back({v, true});
    for (double v : e.times[static_cast<size_t>(2 * side + 1)]) ev[static_cast<size_t>(side)].push_back({v, false});
    auto& f = ev[static_cast<size_t>(side)];
    std::sort(f.begin(), f.end());
    for (size_t i = 0; i + 1 < f.size(); ++i)
      if (f[i].second != f[i + 1].second) {
        double& l = longest[f[i].second ? 1 : 0];  // from a strike: a stance; from a toe-off: a swing
        l = std::max(l, f[i + 1].first - f[i].first);
      }
  }
  auto check = [&](int side, bool stance, double from, double to, bool before) {
    const double ref = longest[stance ? 1 : 0], d = to - from;
    if (!(ref > 0) || d <= 1.25 * ref) return;
    const char* foot = side ? "left" : "right";
    auto r3 = [](double v) { return fmt(std::round(v * 1000) / 1000); };
    const bool strike_missing = stance == before;  // what was left out at that end
    out.push_back(std::string("--events: the ") + foot + " foot is taken as " + (stance ? "on the ground" : "swinging") + " from " + r3(from) + " to " +
                  r3(to) + " s, " + (before ? "before its first event" : "after its last") + " (" + r3(d) + " s, longer than any complete " +
                  (stance ? "stance" : "swing") + " the events give, " + r3(ref) + " s): if it was " + (stance ? "off" : "on") + " the ground " +
                  (before ? "at first" : "at the end") + ", give its " + (strike_missing ? "heel strike " : "toe-off ") +
                  (before ? "before " + r3(to) : "after " + r3(from)) + " s (" + foot + (strike_missing ? "_strike" : "_off") + "=T)");
  };
  for (int side = 0; side < 2; ++side) {
    const auto& f = ev[static_cast<size_t>(side)];
    if (f.empty()) continue;
    // before the first event: loaded when it is a toe-off; after the last: loaded when it is a strike
    if (f.front().first > t.front()) check(side, !f.front().second, t.front(), f.front().first, true);
    if (f.back().first < t.back()) check(side, f.back().second, f.back().first, t.back(), false);
  }
  return out;
}

std::vector<SupportState> supportStates(const std::vector<double>& tt, const std::vector<std::array<bool, 2>>& contact,
                                        double period) {
  const int n = static_cast<int>(tt.size());
  const bool periodic = period > 0;
  std::vector<SupportState> out(static_cast<size_t>(n));
  auto both = [&](int k) {
    const auto& c = contact[static_cast<size_t>(((k % n) + n) % n)];
    return c[0] && c[1];
  };
  // time of sample k, unwrapped across cycle boundaries for a periodic gait
  auto time = [&](int k) {
    const int w = ((k % n) + n) % n;
    return tt[static_cast<size_t>(w)] + (periodic ? period * std::floor(static_cast<double>(k) / n) : 0.0);
  };
  int run_k0 = 0, run_k1 = -1;  // the double-support run [k0, k1) found last: its samples share it
  for (int k = 0; k < n; ++k) {
    SupportState& s = out[static_cast<size_t>(k)];
    s.contact = contact[static_cast<size_t>(k)];
    if (!s.doubleSupport()) continue;
    int k0 = run_k0, k1 = run_k1;
    const int lo = periodic ? k - n : 0, hi = periodic ? k + n : n;
    if (k >= run_k1) {
      k0 = k, k1 = k + 1;
      while (k0 - 1 >= lo && both(k0 - 1)) --k0;
      while (k1 < hi && both(k1)) ++k1;
      run_k0 = k0, run_k1 = k1;
    }
    // the trailing foot is the one that is off the ground once double support ends
    int trailing = 1;
    if (k1 < hi || periodic) {
      const auto& after = contact[static_cast<size_t>(((k1 % n) + n) % n)];
      trailing = after[0] ? 1 : 0;
    } else if (k0 - 1 >= lo) {  // recording ends in double support: the foot loaded before is trailing
      const auto& before = contact[static_cast<size_t>(k0 - 1)];
      trailing = before[0] ? 0 : 1;
    }
    s.trailing = trailing;
    const double t0 = time(k0), t1 = (k1 < hi || periodic) ? time(k1) : time(k1 - 1) + (time(k1 - 1) - time(k1 - 2));
    s.ds_fraction = std::clamp((time(k) - t0) / (t1 - t0), 0.0, 1.0);
  }
  return out;
}

}  // namespace hexo
