// The assist torque profile (hexo/assist_profile.hpp, IdOptions::assist_torque), per-link exo masses
// and strap positions (System::withExoLinkMass, withStrapPosition), against hand-computed cases and
// the modes they must reduce to.
#include "shipped.hpp"

#include <hexo/assist_profile.hpp>
#include <hexo/errors.hpp>
#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/rnea.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

using namespace hexo;
using Catch::Matchers::Contains;

namespace {
using hexo::test::shipped;
GaitKinematics aligned(const System& sys) {
  GaitOptions go;
  go.exo_delay = 0;
  go.fit.mode = MotionFitOptions::Mode::Off;
  return gaitKinematics(sys, defaultGait(120), go);
}
IdOptions mode(ExoMode m) {
  IdOptions o;
  o.exo_mode = m;
  o.wearer_alone = true;
  return o;
}
/// A profile file's text: header, then rows "x,v1,v2,..."
std::string table(const std::string& header, const std::vector<std::vector<double>>& rows) {
  std::ostringstream os;
  os.precision(17);
  os << header << "\n";
  for (const auto& r : rows) {
    for (size_t i = 0; i < r.size(); ++i) os << (i ? "," : "") << r[i];
    os << "\n";
  }
  return os.str();
}
double maxDiff(const IdResult& a, const IdResult& b, bool exo) {
  double d = 0;
  for (size_t k = 0; k < a.samples.size(); ++k)
    for (size_t j = 0; j < 6; ++j)
      d = std::max(d, std::abs((exo ? a.samples[k].tau_e : a.samples[k].tau_h)[j] - (exo ? b.samples[k].tau_e : b.samples[k].tau_h)[j]));
  return d;
}
}  // namespace

TEST_CASE("assist profile: a constant profile gives its torque at every sample, N m/kg times the wearer's mass", "[id][assist_profile]") {
  const AssistProfile p = parseAssistProfile(table("cycle_percent,hip_r_Nm,knee_l_Nm_per_kg", {{0, 10, 0.1}, {25, 10, 0.1}, {50, 10, 0.1}, {75, 10, 0.1}}), "c.csv");
  const std::vector<double> t = {0.0, 0.3, 0.61, 1.2, 2.0};  // 2.0 s: past the cycle of 1.235 s, on the repeated profile
  const auto tau = assistTorques(p, t, 0.0, 1.235, 70.0, 0.5);
  for (const auto& row : tau) {
    CHECK(row[0] == Approx(5.0).margin(1e-12));   // hip_r 10 N m x scale 0.5
    CHECK(row[1] == 0.0);                         // knee_r: no column, no torque
    CHECK(row[2] == 0.0);
    CHECK(row[3] == Approx(3.5).margin(1e-12));   // knee_l 0.1 N m/kg x 70 kg x 0.5
  }
}

TEST_CASE("assist profile: a periodic profile is interpolated over the cycle and closed from its last row back to its first", "[id][assist_profile]") {
  // tau(u) = 20 + 15 sin(2 pi u / 100) on 40 rows from 0 to 97.5 %; between the rows and across the
  // closing interval the shape-preserving cubic (PCHIP) follows it to its interpolation error. PCHIP is
  // third order (its derivatives are harmonic means of the neighbouring slopes): with h = 2.5 % that is
  // about 15 (2 pi h / 100)^3 / 16 = 3.6e-3 N m (measured 3.7e-3 at 33.3 %); a cubic spline's 1e-4 is
  // lost, which is the price of never overshooting (the next test)
  std::vector<std::vector<double>> rows;
  for (int i = 0; i < 40; ++i) rows.push_back({2.5 * i, 20 + 15 * std::sin(2 * std::numbers::pi * 2.5 * i / 100)});
  const AssistProfile p = parseAssistProfile(table("cycle_percent,hip_l_Nm", rows), "sin.csv");
  const double T = 1.2, t0 = 0.4;
  std::vector<double> t;
  for (double u : {1.25, 33.3, 98.75, 99.9, 131.0}) t.push_back(t0 + u / 100 * T);
  const auto tau = assistTorques(p, t, t0, T, 70.0);
  for (size_t k = 0; k < t.size(); ++k) {
    const double u = 100 * (t[k] - t0) / T;
    CHECK(tau[k][2] == Approx(20 + 15 * std::sin(2 * std::numbers::pi * u / 100)).margin(5e-3));
  }
  // a closing row at 100 % equal to the first is the same profile
  rows.push_back({100, rows.front()[1]});
  const auto tau100 = assistTorques(parseAssistProfile(table("cycle_percent,hip_l_Nm", rows), "sin.csv"), t, t0, T, 70.0);
  for (size_t k = 0; k < t.size(); ++k) CHECK(tau100[k][2] == Approx(tau[k][2]).margin(1e-12));
}

TEST_CASE("assist profile: between two rows the torque stays between their values (steps and plateaus do not overshoot)", "[id][assist_profile]") {
  // a step of 50 N m a thousandth of a per cent wide, and a trapezoid with 1 % ramps: a cubic spline
  // through these rows reached 625 kN m and -147 .. 414 N m
  const std::vector<std::vector<std::vector<double>>> profiles = {
      {{0, 0}, {10, 0}, {10.001, 50}, {60, 50}, {60.001, 0}},
      {{0, 0}, {9, 0}, {10, 30}, {60, 30}, {61, 0}, {99, 0}}};
  for (const auto& rows : profiles) {
    const AssistProfile p = parseAssistProfile(table("cycle_percent,hip_r_Nm", rows), "steps.csv");
    std::vector<double> t;
    for (int i = 0; i < 20000; ++i) t.push_back(i / 20000.0);  // one cycle of 1 s, every 0.005 %
    const auto tau = assistTorques(p, t, 0.0, 1.0, 70.0);
    for (size_t k = 0; k < t.size(); ++k) {
      // the rows on either side of u (the last row's interval closes back to the first row at 100 %)
      const double u = 100 * t[k];
      size_t i = 0;
      while (i + 1 < rows.size() && rows[i + 1][0] <= u) ++i;
      const double a = rows[i][1], b = i + 1 < rows.size() ? rows[i + 1][1] : rows.front()[1];
      CHECK(tau[k][0] >= std::min(a, b) - 1e-9);
      CHECK(tau[k][0] <= std::max(a, b) + 1e-9);
    }
    for (const auto& r : rows) CHECK(assistTorques(p, {r[0] / 100}, 0.0, 1.0, 70.0)[0][0] == Approx(r[1]).margin(1e-9));  // through the rows
  }
}

TEST_CASE("assist profile: bad files are refused with the file, the line, the column and the value", "[id][assist_profile]") {
  auto bad = [](const std::string& text, const std::string& what) {
    CHECK_THROWS_WITH(parseAssistProfile(text, "p.csv"), Contains(what));
  };
  bad("percent,hip_r_Nm\n0,1\n1,1\n2,1\n3,1\n", "p.csv: column 1 is 'percent'");
  bad("cycle_percent,ankle_r_Nm\n0,1\n1,1\n2,1\n3,1\n", "column 2 is 'ankle_r_Nm'");
  bad("cycle_percent,hip_r_Nm,hip_r_Nm_per_kg\n0,1,1\n1,1,1\n2,1,1\n3,1,1\n", "both give the hip_r torque");
  bad("cycle_percent,hip_r_Nm\n0,1\n1,1\n2,1\n", "3 rows; expected at least 4");
  bad("# a comment\ncycle_percent,hip_r_Nm\n0,1\n10,1\n10,1\n30,1\n", "p.csv: line 5: cycle_percent 10 after 10; expected strictly increasing");
  bad("cycle_percent,hip_r_Nm\n0,1\n10,1\n20,1\n130,1\n", "line 5: cycle_percent 130; expected 0 to 100");
  bad("cycle_percent,knee_r_Nm\n0,1\n10,5000\n20,1\n30,1\n", "p.csv: line 3: knee_r_Nm = 5000; expected within +-1000 N m");
  bad("cycle_percent,knee_r_Nm_per_kg\n0,1\n10,50\n20,1\n30,1\n", "knee_r_Nm_per_kg = 50; expected within +-10 N m/kg");
  bad("cycle_percent,hip_r_Nm\n0,1\n10,1\n20,1\n100,2\n", "2 at 100 % and 1 at 0 %");
  bad("cycle_percent,hip_r_Nm\n0,1\n10,x\n20,1\n30,1\n", "p.csv: line 3");  // parseCsv's own message
  const AssistProfile p = parseAssistProfile("time_s,hip_r_Nm\n0,1\n0.5,1\n1,1\n1.5,1\n", "p.csv");
  CHECK_THROWS_WITH(assistTorques(p, {0.2, 1.7}, 0, 0, 70), Contains("p.csv: time_s covers 0 to 1.5 s, but the gait has a sample at 1.7 s"));
}

TEST_CASE("assist profile in the inverse dynamics: zero is passive, a constant torque is the exo's, a share's profile is --assist", "[id][assist_profile][exo_mode]") {
  const System& sys = shipped();
  const GaitKinematics kin = aligned(sys);
  const size_t n = kin.t.size();
  const IdResult passive = inverseDynamics(sys, kin, mode(ExoMode::Passive));

  IdOptions zero = mode(ExoMode::Assist);
  zero.assist_torque.assign(n, {0, 0, 0, 0});
  const IdResult z = inverseDynamics(sys, kin, zero);
  CHECK(maxDiff(z, passive, false) < 1e-12);
  CHECK(maxDiff(z, passive, true) < 1e-12);

  // a constant 10 N m at the hips and -5 N m at the knees: the exo's hips and knees give exactly that,
  // and the wearer the rest of what both together need (wearer + exo is the same in every mode, the
  // straps being internal to the pair, and in passive the exo gives nothing): tau_w = tau_w,passive - c
  const std::array<double, 4> c = {10, -5, 10, -5};
  const size_t joint[4] = {0, 1, 3, 4};  // hip_r, knee_r, hip_l, knee_l in IdSample's order
  IdOptions cst = mode(ExoMode::Assist);
  cst.assist_torque.assign(n, c);
  const IdResult r = inverseDynamics(sys, kin, cst);
  double exo_err = 0, wearer_err = 0;
  for (size_t k = 0; k < n; ++k)
    for (size_t i = 0; i < 4; ++i) {
      exo_err = std::max(exo_err, std::abs(r.samples[k].tau_e[joint[i]] - c[i]));
      wearer_err = std::max(wearer_err, std::abs(r.samples[k].tau_h[joint[i]] - (passive.samples[k].tau_h[joint[i]] - c[i])));
    }
  CHECK(exo_err < 1e-9);
  CHECK(wearer_err < 1e-9);

  // the shares of --assist hip=0.3,knee=0.2 as a profile in time_s at the samples (the spline passes
  // through its rows): the same run
  IdOptions share = mode(ExoMode::Assist);
  share.assist_hip = 0.3, share.assist_knee = 0.2;
  const IdResult s = inverseDynamics(sys, kin, share);
  std::vector<std::vector<double>> rows;
  for (size_t k = 0; k < n; ++k) {
    const auto& a = s.samples[k].tau_h_alone;
    rows.push_back({kin.t[k], 0.3 * a[0], 0.2 * a[1], 0.3 * a[3], 0.2 * a[4]});
  }
  const AssistProfile prof = parseAssistProfile(table("time_s,hip_r_Nm,knee_r_Nm,hip_l_Nm,knee_l_Nm", rows), "shares.csv");
  IdOptions from_file = mode(ExoMode::Assist);
  from_file.assist_torque = assistTorques(prof, kin.t, 0, 0, sys.human.totalMass());
  const IdResult f = inverseDynamics(sys, kin, from_file);
  CHECK(maxDiff(f, s, true) < 1e-9);
  CHECK(maxDiff(f, s, false) < 1e-9);

  // the profile acts only in the assist mode, and not with the shares
  IdOptions wrong = mode(ExoMode::Passive);
  wrong.assist_torque.assign(n, c);
  CHECK_THROWS_WITH(InverseDynamics(sys, wrong), Contains("acts only in mode 'assist'"));
  cst.assist_hip = 0.1;
  CHECK_THROWS_WITH(InverseDynamics(sys, cst), Contains("give one"));
}

TEST_CASE("exo link mass: the link's mass as given, its inertia scaled with it, and the bounds", "[id][exo_design]") {
  const System& sys = shipped();
  const int thigh = sys.exo_seg.thigh_r;
  const Body& before = sys.exo.body(thigh);
  const System s = sys.withExoLinkMass(thigh, 4.2);
  CHECK(s.exo.body(thigh).inertia.mass == 4.2);
  CHECK(s.exo.body(thigh).inertia.I_com == Approx(before.inertia.I_com * 4.2 / before.inertia.mass).epsilon(1e-14));
  CHECK(s.exo.totalMass() == Approx(sys.exo.totalMass() + 4.2 - before.inertia.mass).epsilon(1e-14));
  CHECK(s.exo.body(sys.exo_seg.thigh_l).inertia.mass == sys.exo.body(sys.exo_seg.thigh_l).inertia.mass);
  CHECK_THROWS_WITH(sys.withExoLinkMass(thigh, 80), Contains("mass 80 kg; expected 0.01 to 50 kg"));
  CHECK_THROWS_WITH(sys.withExoLinkMass(thigh, 0), Contains("E_thigh_r"));
}

TEST_CASE("strap position: a passive exo's shank strap turns the exo's knee with the lever arm it is placed at", "[id][exo_design]") {
  // Both shank points at s along the coinciding shanks (no delay, no offset): the strap's force acts at
  // s from the knee axis, and it alone reaches the exo's knee, so its moment about the knee must cancel
  // what the transparent exo's knee needs:  |(p - o_knee) x F| = |tau_knee,transparent|, |p - o_knee| = s.
  const System& sys = shipped();
  const GaitKinematics kin = aligned(sys);
  const IdResult tr = inverseDynamics(sys, kin, mode(ExoMode::Transparent));
  size_t strap = sys.straps.size();
  for (size_t i = 0; i < sys.straps.size(); ++i)
    if (sys.straps[i].exo_body == sys.exo_seg.shank_r) strap = i;
  REQUIRE(strap < sys.straps.size());
  std::vector<double> perp_times_s;
  for (double s : {0.12, 0.3}) {
    const System moved = sys.withStrapPosition(strap, s);
    CHECK((moved.straps[strap].p_H - Vec2<double>(0, -s)).norm() < 1e-12);  // the shipped shanks run along -y
    CHECK((moved.straps[strap].p_E - Vec2<double>(0, -s)).norm() < 1e-12);
    CHECK(moved.straps[strap].r0_H.norm() < 1e-12);  // the two points coincide when standing
    const IdResult r = inverseDynamics(moved, kin, mode(ExoMode::Passive));
    Workspace<double> we(moved.exo);
    double worst = 0, arm_err = 0;
    for (size_t k = 0; k < kin.t.size(); k += 7) {
      const auto i = static_cast<Eigen::Index>(k);
      forwardKinematics<double>(moved.exo, we, kin.q_e.row(i).transpose(), kin.qd_e.row(i).transpose(), kin.qdd_e.row(i).transpose());
      const Vec2<double> knee = we.X_W[static_cast<size_t>(moved.exo_seg.shank_r)].p;
      const Vec2<double> p = pointPosition(we, moved.exo_seg.shank_r, Vec2<double>(0, -s));
      const Vec2<double> F = r.samples[k].straps[strap].F_E;
      const double moment = (p - knee).x() * F.y() - (p - knee).y() * F.x();
      arm_err = std::max(arm_err, std::abs((p - knee).norm() - s));
      worst = std::max(worst, std::abs(std::abs(moment) - std::abs(tr.samples[k].tau_e[1])));
    }
    CHECK(arm_err < 1e-12);
    CHECK(worst < 1e-9);
  }
  CHECK_THROWS_WITH(sys.withStrapPosition(strap, 0.01), Contains("expected 30 to"));
  CHECK_THROWS_WITH(sys.withStrapPosition(strap, 0.5), Contains("mm along the segment"));
}
