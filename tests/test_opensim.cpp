// External oracle: OpenSim's inverse dynamics of a real subject (../shared/data, OpenSim example
// subject01, planar Gait10dof18musc model). hexo's recursion, given OpenSim's kinematics
// (filtered and differentiated as OpenSim does), its measured ground reactions and a planar model
// with the scaled model's segment values (listed in the data's SOURCE.md), must reproduce OpenSim's
// hip, knee and ankle moments. A missing data folder shows as a skip under ctest and fails in CI (haveTrial).
#include "shared_data.hpp"

#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/io.hpp>
#include <hexo/rnea.hpp>
#include <hexo/signal.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <numbers>
#include <sstream>

using namespace hexo;
namespace fs = std::filesystem;

namespace {

/// The trial's files, each read as an OpenSim storage table.
fs::path ikFile(const fs::path& dir) { return dir / "IK" / "subject01_walk_IK.mot"; }
fs::path grfFile(const fs::path& dir) { return dir / "ExperimentalData" / "subject01_walk_grf.mot"; }
fs::path idFile(const fs::path& dir) { return dir / "ID" / "Results" / "subject01_walk_ID.sto"; }

bool haveTrial(const fs::path& dir) { return hexo::test::haveSharedFile(ikFile(dir)); }

/// The motion, the force plates' reactions and OpenSim's inverse dynamics of the trial.
struct TrialTables {
  StorageTable ik, grf, id;
};
TrialTables readTrial(const fs::path& dir) {
  return {readStorage(ikFile(dir).string()), readStorage(grfFile(dir).string()), readStorage(idFile(dir).string())};
}

using hexo::test::trialDir;

Body body(const std::string& name, int parent, Vec2<double> joint, double m, Vec2<double> com, double I) {
  Body b;
  b.name = name;
  b.joint_name = name;
  b.parent = parent;
  b.joint = parent < 0 ? JointType::Planar : JointType::Revolute;
  b.X_parent_joint = Transform2<double>::fromAngle(0, joint);
  b.inertia.mass = m, b.inertia.com = com, b.inertia.I_com = I;
  return b;
}

/// subject01.osim, scaled, in its own body frames (SOURCE.md, "Segment parameters"). The knee's
/// moving centre is taken at its full-extension position (-0.0052, -0.4541); the torso keeps its
/// own lumbar joint, so pelvis and torso need no lumping.
Model subject01() {
  const Vec2<double> knee(-0.0052, -0.4541), ankle(0, -0.4251), hip(-0.0724, -0.0677);
  return Model({body("pelvis", -1, {0, 0}, 11.3752, {-0.0724, 0}, 0.05871),
                body("torso", 0, {-0.1032, 0.0835}, 33.0685, {-0.0324, 0.3455}, 1.61178),
                body("femur_r", 0, hip, 8.9840, {0, -0.1950}, 0.17950),
                body("tibia_r", 2, knee, 3.5810, {0, -0.1846}, 0.04823),
                body("foot_r", 3, ankle, 1.5131, {0.0614, -0.0186}, 0.00855),
                body("femur_l", 0, hip, 8.9840, {0, -0.1950}, 0.17950),
                body("tibia_l", 5, knee, 3.5810, {0, -0.1846}, 0.04823),
                body("foot_l", 6, ankle, 1.5131, {0.0614, -0.0186}, 0.00855)},
               "subject01");
}

const char* kIkColumns[] = {"pelvis_tx", "pelvis_ty", "pelvis_tilt", "lumbar_extension", "hip_flexion_r", "knee_angle_r",
                            "ankle_angle_r", "hip_flexion_l", "knee_angle_l", "ankle_angle_l"};

struct Comparison {
  double rms = 0, corr = 0, peak = 0;
};

Comparison compare(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0, se = 0, sab = 0, saa = 0, sbb = 0, peak = 0;
  for (size_t k = 0; k < a.size(); ++k) ma += a[k] / n, mb += b[k] / n, peak = std::max(peak, std::abs(b[k]));
  for (size_t k = 0; k < a.size(); ++k) {
    se += (a[k] - b[k]) * (a[k] - b[k]);
    sab += (a[k] - ma) * (b[k] - mb), saa += (a[k] - ma) * (a[k] - ma), sbb += (b[k] - mb) * (b[k] - mb);
  }
  return {std::sqrt(se / n), sab / std::sqrt(saa * sbb), peak};
}

/// The IK coordinates (kIkColumns, SI units) as OpenSim's ID tool treats them: padded, 3rd-order
/// Butterworth at 6 Hz forward and backward, then splined (OpenSim: quintic GCV splines; here cubic
/// not-a-knot) for derivatives. `t` gets the sample times.
std::vector<CubicSpline> filteredCoordinates(const StorageTable& ik, std::vector<double>& t) {
  const int n = static_cast<int>(ik.rows.size());
  t.resize(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) t[static_cast<size_t>(k)] = ik.rows[static_cast<size_t>(k)][0];
  const double fs = (n - 1) / (t.back() - t.front());
  constexpr double d2r = std::numbers::pi / 180;
  std::vector<CubicSpline> q;
  for (const char* name : kIkColumns) {
    const int c = ik.column(name);
    REQUIRE(c >= 0);
    std::vector<double> y(static_cast<size_t>(n));
    const double scale = std::string(name).find("pelvis_t") == 0 && std::string(name) != "pelvis_tilt" ? 1.0 : d2r;
    for (int k = 0; k < n; ++k) y[static_cast<size_t>(k)] = scale * ik.rows[static_cast<size_t>(k)][static_cast<size_t>(c)];
    q.emplace_back(t, lowpassFiltFilt(y, fs, 6.0, 3, n / 2), CubicSpline::End::NotAKnot, name);
  }
  return q;
}

}  // namespace

TEST_CASE("real subject: hip, knee and ankle moments match OpenSim's inverse dynamics", "[opensim][external][data]") {
  const fs::path dir = trialDir();
  if (!haveTrial(dir)) return;
  const TrialTables tables = readTrial(dir);
  const StorageTable &ik = tables.ik, &grf = tables.grf, &id = tables.id;
  REQUIRE(ik.in_degrees);

  std::vector<double> t;
  const std::vector<CubicSpline> q = filteredCoordinates(ik, t);

  const Model M = subject01();
  Workspace<double> ws(M);
  const char* grf_r[] = {"ground_force_vx", "ground_force_vy", "ground_force_px", "ground_force_py", "ground_torque_z"};
  const char* grf_l[] = {"1_ground_force_vx", "1_ground_force_vy", "1_ground_force_px", "1_ground_force_py", "1_ground_torque_z"};
  int gr[5], gl[5];
  for (int i = 0; i < 5; ++i) {
    gr[i] = grf.column(grf_r[i]);
    gl[i] = grf.column(grf_l[i]);
    REQUIRE(gr[i] >= 0);
    REQUIRE(gl[i] >= 0);
  }
  const char* moments[] = {"hip_flexion_r_moment", "knee_angle_r_moment", "ankle_angle_r_moment",
                           "hip_flexion_l_moment", "knee_angle_l_moment", "ankle_angle_l_moment"};
  const int tau_index[] = {4, 5, 6, 7, 8, 9};  // q layout: tx, ty, tilt, lumbar, hip_r, knee_r, ankle_r, hip_l, knee_l, ankle_l
  const double mass = M.totalMass();
  CHECK(mass == Approx(72.6).epsilon(1e-4));

  // one cycle per side: right 0.618-1.853 s, left 1.247-2.460 s (SOURCE.md, 20 N events)
  for (int side = 0; side < 2; ++side) {
    const double t0 = side == 0 ? 0.618 : 1.247, t1 = side == 0 ? 1.853 : 2.460;
    std::vector<double> ours[3], theirs[3], res_ours[3], res_theirs[3];
    for (size_t r = 0; r < id.rows.size(); ++r) {
      const double tk = t[r];
      if (tk < t0 || tk > t1) continue;
      VecX<double> qq(10), qd(10), qdd(10);
      for (int c = 0; c < 10; ++c) q[static_cast<size_t>(c)].eval3(tk, qq[c], qd[c], qdd[c]);
      // our root is planar [x, y, theta]: OpenSim's pelvis [tx, ty, tilt] in that order
      forwardKinematics<double>(M, ws, qq, qd, qdd);
      clearExternalForces(ws);
      const auto& g = grf.rows[static_cast<size_t>(std::lround(tk * 600.0))];  // 600 Hz, every 10th sample is an IK time
      for (int f = 0; f < 2; ++f) {
        const int* c = f == 0 ? gr : gl;
        const int foot = f == 0 ? 4 : 7;
        addWorldForce<double>(ws, foot, Vec2<double>(g[static_cast<size_t>(c[0])], g[static_cast<size_t>(c[1])]),
                              Vec2<double>(g[static_cast<size_t>(c[2])], g[static_cast<size_t>(c[3])]), g[static_cast<size_t>(c[4])]);
      }
      const VecX<double>& tau = backwardPass(M, ws);
      for (int j = 0; j < 3; ++j) {
        ours[j].push_back(tau[tau_index[3 * side + j]]);
        theirs[j].push_back(id.rows[r][static_cast<size_t>(id.column(moments[3 * side + j]))]);
        // pelvis residuals: our root's [Fx, Fy, Mz about the pelvis origin] = OpenSim's tx, ty forces and tilt moment
        const char* residual[] = {"pelvis_tx_force", "pelvis_ty_force", "pelvis_tilt_moment"};
        res_ours[j].push_back(tau[j]);
        res_theirs[j].push_back(id.rows[r][static_cast<size_t>(id.column(residual[j]))]);
      }
    }
    REQUIRE(ours[0].size() > 70);
    for (int j = 0; j < 3; ++j) {
      const Comparison c = compare(ours[j], theirs[j]);
      INFO(moments[3 * side + j] << ": RMS " << c.rms << " N m (" << c.rms / mass << " N m/kg), correlation " << c.corr
                                 << ", OpenSim peak " << c.peak << " N m");
      CHECK(c.rms / mass <= 0.08);  // the real-data issue's bound; aim 0.03
      CHECK(c.corr > 0.95);
      WARN(moments[3 * side + j] << ": RMS " << c.rms / mass << " N m/kg, r = " << c.corr);
    }
    for (int j = 0; j < 3; ++j) {
      const char* residual[] = {"pelvis_tx_force (N)", "pelvis_ty_force (N)", "pelvis_tilt_moment (N m)"};
      const Comparison c = compare(res_ours[j], res_theirs[j]);
      WARN((side == 0 ? "right" : "left") << " cycle, " << residual[j] << ": RMS difference " << c.rms << ", OpenSim peak " << c.peak
                                          << ", correlation " << c.corr);
      // the residuals are the small differences between kinematics, ground reactions and model, so
      // they are harder to reproduce than the moments: measured r = 0.93 to 0.99 (docs/validation.md)
      CHECK(c.corr > 0.9);
    }
  }
}

namespace {

/// subject01 as hexo's 7-link wearer: the upper body lumps pelvis and torso at the trial's mean
/// lumbar angle, in the pelvis frame, with its origin on the hip axis; the knee centre is fixed
/// (full extension); heel and toe contact points on a sole 9.5 cm below the ankle.
Model subject01SevenLink(double lumbar_rad) {
  const Vec2<double> hip(-0.0724, -0.0677);
  const Transform2<double> lumbar = Transform2<double>::fromAngle(lumbar_rad, Vec2<double>(-0.1032, 0.0835) - hip);
  const Vec2<double> c_pelvis = Vec2<double>(-0.0724, 0) - hip, c_torso = lumbar.apply({-0.0324, 0.3455});
  const double m_p = 11.3752, m_t = 33.0685, m = m_p + m_t;
  const Vec2<double> c = (m_p * c_pelvis + m_t * c_torso) / m;
  const double I = 0.05871 + m_p * (c_pelvis - c).squaredNorm() + 1.61178 + m_t * (c_torso - c).squaredNorm();
  std::vector<Body> b{body("upper_body", -1, {0, 0}, m, c, I)};
  for (int side = 0; side < 2; ++side) {
    const int o = 1 + 3 * side;
    b.push_back(body(side ? "thigh_l" : "thigh_r", 0, {0, 0}, 8.9840, {0, -0.1950}, 0.17950));
    b.push_back(body(side ? "shank_l" : "shank_r", o, {-0.0052, -0.4541}, 3.5810, {0, -0.1846}, 0.04823));
    b.push_back(body(side ? "foot_l" : "foot_r", o + 1, {0, -0.4251}, 1.5131, {0.0614, -0.0186}, 0.00855));
    // the ankle rides 9.5 cm above the plate in mid-stance: sole 9.5 cm below the ankle
    b.back().contacts = {{"heel", {-0.05, -0.09}, 0.005}, {"toe", {0.17, -0.09}, 0.005}};
  }
  return Model(std::move(b), "subject01_7link");
}

}  // namespace

namespace {

/// The subject as a hexo System (the wearer from subject01SevenLink, the shipped exo uncoupled:
/// OpenSim has no exo) and the recording as hexo gait kinematics: pitch = pelvis tilt, the joint
/// angles as they are, the measured path of the hip axis as the base, filtered as OpenSim's ID.
struct Subject {
  System sys;
  GaitKinematics kin;
};

Subject subjectRecording(const fs::path& dir) {
  const StorageTable ik = readStorage(ikFile(dir).string());
  constexpr double d2r = std::numbers::pi / 180;
  const int n = static_cast<int>(ik.rows.size());
  auto col = [&](const char* name) {
    const int c = ik.column(name);
    REQUIRE(c >= 0);
    return static_cast<size_t>(c);
  };
  double lumbar = 0;
  for (const auto& r : ik.rows) lumbar += d2r * r[col("lumbar_extension")] / n;

  // the wearer from the subject, the shipped exo left uncoupled (no straps): OpenSim has no exo
  Subject S{loadSystem(HEXO_TEST_MODEL), {}};
  System& sys = S.sys;
  sys.human = subject01SevenLink(lumbar);
  sys.straps.clear();
  // the torso inside the lumped upper body, for the recorded lumbar motion (IdOptions::torso_motion)
  sys.torso = Torso{33.0685, 1.61178, Vec2<double>(-0.1032, 0.0835) - Vec2<double>(-0.0724, -0.0677), Vec2<double>(-0.0324, 0.3455), lumbar};
  // the recording as a gait: pitch = pelvis tilt, the joint angles as they are, and the measured
  // base path (the hip axis: pelvis origin + R(tilt) hip offset)
  Gait g;
  g.name = "subject01_walk_IK.mot";
  g.t.resize(static_cast<size_t>(n));
  g.angles.resize(n, kNumAngles);
  g.has_base = true;
  g.base.resize(n, 2);
  g.lumbar.resize(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    const auto& r = ik.rows[static_cast<size_t>(k)];
    g.t[static_cast<size_t>(k)] = r[0];
    g.lumbar[static_cast<size_t>(k)] = d2r * r[col("lumbar_extension")];
    const double tilt = d2r * r[col("pelvis_tilt")];
    g.angles.row(k) << tilt, d2r * r[col("hip_flexion_r")], d2r * r[col("knee_angle_r")], d2r * r[col("ankle_angle_r")],
        d2r * r[col("hip_flexion_l")], d2r * r[col("knee_angle_l")], d2r * r[col("ankle_angle_l")];
    const Vec2<double> hip = Vec2<double>(r[col("pelvis_tx")], r[col("pelvis_ty")]) +
                             Transform2<double>::fromAngle(tilt).rotate(Vec2<double>(-0.0724, -0.0677));
    g.base.row(k) << hip.x(), hip.y();
  }
  GaitOptions go;
  go.input_cutoff = 6.0;  // as OpenSim's ID tool
  go.exo_delay = 0;
  S.kin = gaitKinematics(sys, g, go);
  return S;
}

/// hexo's wearer moments against OpenSim's over the right (0.618-1.853 s) and left (1.247-2.460 s)
/// cycles: one comparison per joint, named by OpenSim's column.
std::vector<std::pair<std::string, Comparison>> cycleMoments(const IdResult& res, const GaitKinematics& kin, const StorageTable& id) {
  const char* moments[] = {"hip_flexion_r_moment", "knee_angle_r_moment", "ankle_angle_r_moment",
                           "hip_flexion_l_moment", "knee_angle_l_moment", "ankle_angle_l_moment"};
  std::vector<std::pair<std::string, Comparison>> out;
  for (int side = 0; side < 2; ++side) {
    const double t0 = side == 0 ? 0.618 : 1.247, t1 = side == 0 ? 1.853 : 2.460;
    for (int j = 0; j < 3; ++j) {
      std::vector<double> ours, theirs;
      for (size_t k = 0; k < res.samples.size(); ++k) {
        if (kin.t[k] < t0 || kin.t[k] > t1) continue;
        ours.push_back(res.samples[k].tau_h[static_cast<size_t>(3 * side + j)]);
        theirs.push_back(id.rows[k][static_cast<size_t>(id.column(moments[3 * side + j]))]);
      }
      out.emplace_back(moments[3 * side + j], compare(ours, theirs));
    }
  }
  return out;
}

}  // namespace

TEST_CASE("the torso's own motion in the 7-link wearer equals the torso as a body of its own", "[opensim][torso]") {
  // Oracle: subject01() has the torso on its own lumbar joint. The 7-link wearer lumps it into the
  // upper body at lambda_0 and adds its motion about the lumbar joint (System::torso). Over random
  // states, with a ground force on the right foot: the joint moments and the base wrench must be
  // the two-body upper body's. No shared data needed: only the model values.
  const double lambda0 = 0.12;
  const Model M8 = subject01();
  System sys = loadSystem(HEXO_TEST_MODEL);
  sys.human = subject01SevenLink(lambda0);
  sys.straps.clear();
  const Vec2<double> hip(-0.0724, -0.0677);
  sys.torso = Torso{33.0685, 1.61178, Vec2<double>(-0.1032, 0.0835) - hip, Vec2<double>(-0.0324, 0.3455), lambda0};
  InverseDynamics id(sys);
  IdSample s = id.makeSample();
  Workspace<double> w8(M8);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const VecX<double> ze = VecX<double>::Zero(kNumCoords);
  double worst_tau = 0, worst_base = 0, effect = 0, worst_com = 0;
  for (int trial = 0; trial < 20; ++trial) {
    // 8-body state: [tx, ty, tilt, lumbar, hip_r, knee_r, ankle_r, hip_l, knee_l, ankle_l]
    VecX<double> q(10), v(10), a(10);
    for (int i = 0; i < 10; ++i) q[i] = 0.4 * u(rng), v[i] = 2 * u(rng), a[i] = 10 * u(rng);
    q[1] += 0.9;
    // the same motion as the 7-link wearer: the base is the hip axis, pitch the pelvis tilt
    const double th = q[2], w = v[2], al = a[2];
    const Vec2<double> r = Transform2<double>::fromAngle(th).rotate(hip);
    const Vec2<double> wr(-w * r.y(), w * r.x()), ar(-al * r.y(), al * r.x());
    VecX<double> q7(kNumCoords), v7(kNumCoords), a7(kNumCoords);
    q7 << q[0] + r.x(), q[1] + r.y(), th, q.tail<6>();
    v7 << v[0] + wr.x(), v[1] + wr.y(), w, v.tail<6>();
    a7 << a[0] + ar.x() - w * w * r.x(), a[1] + ar.y() - w * w * r.y(), al, a.tail<6>();
    const Vec3<double> lumbar(q[3], v[3], a[3]);
    // a ground force on the right foot, at a point ahead of the ankle
    FootReaction f;
    f.F = Vec2<double>(80 * u(rng), 600 + 100 * u(rng));
    forwardKinematics<double>(M8, w8, q, v, a);
    f.cop_x = pointPosition(w8, 4, Vec2<double>(0.05, -0.05)).x();
    f.loaded = true;
    const std::array<FootReaction, 2> measured{f, FootReaction{}};
    clearExternalForces(w8);
    addWorldForce<double>(w8, 4, f.F, Vec2<double>(f.cop_x, 0.0));
    const VecX<double> tau8 = backwardPass(M8, w8);
    id.compute(q7, v7, a7, ze, ze, ze, SupportState{}, s, &measured, &lumbar);
    worst_com = std::max(worst_com, (id.humanCenterOfMass() - centerOfMass(M8, w8)).norm());
    for (int j = 0; j < 6; ++j) worst_tau = std::max(worst_tau, std::abs(s.tau_h[static_cast<size_t>(j)] - tau8[4 + j]));
    // base wrench left after the ground force: 8-body about the pelvis origin, 7-link about the hip axis
    const Vec2<double> F8(tau8[0], tau8[1]);
    const double M8_at_hip = tau8[2] - cross2(r, F8);
    worst_base = std::max({worst_base, (s.residual_h.head<2>() - F8).cwiseAbs().maxCoeff(), std::abs(s.residual_h[2] - M8_at_hip)});
    // without the torso's motion the two differ: the check can fail
    IdSample s0 = id.makeSample();
    id.compute(q7, v7, a7, ze, ze, ze, SupportState{}, s0, &measured, nullptr);
    effect = std::max(effect, std::abs(s0.residual_h[2] - M8_at_hip));
  }
  CHECK(worst_tau < 1e-9);
  CHECK(worst_base < 1e-9);
  CHECK(worst_com < 1e-12);  // the whole body's centre of mass, the torso where it is (the double-support splits aim at it)
  CHECK(effect > 1.0);  // N m: the torso's motion matters at these rates
}

TEST_CASE("real subject, kinematics only: the measured motion implies the measured ground reaction", "[opensim][external][data]") {
  const fs::path dir = trialDir();
  if (!haveTrial(dir)) return;
  const Subject S = subjectRecording(dir);
  const System& sys = S.sys;
  const GaitKinematics& kin = S.kin;
  const StorageTable id = readStorage(idFile(dir).string());
  IdOptions io;  // the splits in the order they were tried: Ren's shares first (IdOptions' defaults are the last, step 6's)
  io.split = SplitMethod::Ren;
  io.horizontal = HorizontalSplit::Share;
  io.straps = false;
  io.feasible_grf = false;  // the splits as published; the feasibility clip is step 6
  const IdResult res = inverseDynamics(sys, kin, io);
  const double mass = sys.human.totalMass();
  const double weight = mass * 9.81;
  // 1. the ground reaction that the measured motion implies (whole-body Newton-Euler) against the
  //    force plates, both feet summed, over the recorded cycles (0.618-2.460 s)
  const StorageTable grf = readStorage(grfFile(dir).string());
  const int gx[2] = {grf.column("ground_force_vx"), grf.column("1_ground_force_vx")};
  const int gy[2] = {grf.column("ground_force_vy"), grf.column("1_ground_force_vy")};
  std::vector<double> fx_est, fx_meas, fy_est, fy_meas;
  for (size_t k = 0; k < res.samples.size(); ++k) {
    if (kin.t[k] < 0.618 || kin.t[k] > 2.460) continue;
    const auto& gr = grf.rows[static_cast<size_t>(std::lround(kin.t[k] * 600))];
    const IdSample& s = res.samples[k];
    fx_est.push_back(s.grf_h[0].F.x() + s.grf_h[1].F.x());
    fy_est.push_back(s.grf_h[0].F.y() + s.grf_h[1].F.y());
    fx_meas.push_back(gr[static_cast<size_t>(gx[0])] + gr[static_cast<size_t>(gx[1])]);
    fy_meas.push_back(gr[static_cast<size_t>(gy[0])] + gr[static_cast<size_t>(gy[1])]);
  }
  const Comparison cx = compare(fx_est, fx_meas), cy = compare(fy_est, fy_meas);
  WARN("kinematics only, total ground force: vertical RMS " << cy.rms << " N (" << 100 * cy.rms / weight << " % BW), r = " << cy.corr
                                                             << "; anterior RMS " << cx.rms << " N, r = " << cx.corr);
  // OpenSim's own pelvis residuals (the same inconsistency, seen from the other side) reach 56 N
  CHECK(cy.rms < 0.05 * weight);
  CHECK(cy.corr > 0.95);
  CHECK(cx.rms < 0.1 * weight);
  CHECK(cx.corr > 0.8);
  // 2. the joint moments with that ground reaction split between the feet, with the torso's own
  //    motion (the default) and without it (the rigid lumped upper body): reported, not yet at the
  //    real-data issue's r >= 0.9 at every joint (docs/validation.md); the torso's motion must help
  //    at every joint
  IdOptions lumped = io, com = io;
  lumped.torso_motion = false;
  const auto with = cycleMoments(res, kin, id), without = cycleMoments(inverseDynamics(sys, kin, lumped), kin, id);
  // 3. the same with double support's horizontal forces pointing at the centre of mass (the leading
  //    foot brakes, the trailing one pushes): the hips, whose moments the horizontal forces move
  //    most (by the leg's length), must gain
  com.horizontal = HorizontalSplit::TowardCom;
  const auto toward = cycleMoments(inverseDynamics(sys, kin, com), kin, id);
  // 4. and with the vertical shares by the lever rule (each centre of pressure on its foot's rolling
  //    point): better than Ren's shares at every joint
  IdOptions lever = com;
  lever.split = SplitMethod::Lever;
  const auto levered = cycleMoments(inverseDynamics(sys, kin, lever), kin, id);
  // 5. and with the horizontal forces toward the virtual pivot point that single support's
  //    reactions pass (estimated from the kinematics alone): the real-data issue's r >= 0.9 at
  //    every joint. The estimate must agree with the point that the force plates' own
  //    single-support reactions pass, found the same way (an oracle from outside the model).
  IdOptions vpp = lever;
  vpp.horizontal = HorizontalSplit::TowardPivot;
  vpp.pivot_height = virtualPivotHeights(sys, kin, vpp)[0];
  {
    const MeasuredReactions plates = readGrfMot(grfFile(dir).string(), kin.t);
    InverseDynamics at(sys, vpp);  // for the centre of mass with the torso where it is
    IdSample is = at.makeSample();
    double num = 0, den = 0;
    for (size_t k = 0; k < plates.size(); ++k) {
      if (plates[k][0].loaded == plates[k][1].loaded) continue;  // single support by the plates
      REQUIRE(kin.lumbar.rows() == static_cast<Eigen::Index>(kin.t.size()));  // the torso where the recording puts it
      at.compute(kin, k, is);
      const Vec2<double> c = at.humanCenterOfMass();
      const FootReaction& f = plates[k][plates[k][0].loaded ? 0 : 1];
      num += f.F.x() * ((c.x() - f.cop_x) * f.F.y() - c.y() * f.F.x()), den += f.F.x() * f.F.x();
    }
    WARN("virtual pivot point above the centre of mass: " << vpp.pivot_height << " m from the kinematics' single support, " << num / den
                                                           << " m from the force plates'");
    CHECK(vpp.pivot_height > 0.05);
    CHECK(vpp.pivot_height == Approx(num / den).margin(0.05));
  }
  const auto pivoted = cycleMoments(inverseDynamics(sys, kin, vpp), kin, id);
  IdOptions clipped = vpp;
  clipped.feasible_grf = true;
  const IdResult clipped_res = inverseDynamics(sys, kin, clipped);
  const auto feasible = cycleMoments(clipped_res, kin, id);
  {
    // IdOptions' defaults are this last step (hexo id's): the same pivot point, the same moments
    IdOptions defaults;
    defaults.straps = false;
    const IdResult d = inverseDynamics(sys, kin, defaults);
    CHECK(d.options.pivot_height == vpp.pivot_height);
    REQUIRE(d.samples.size() == clipped_res.samples.size());
    for (size_t k = 0; k < d.samples.size(); ++k) CHECK(d.samples[k].tau_h == clipped_res.samples[k].tau_h);
  }
  for (size_t j = 0; j < with.size(); ++j) {
    const Comparison &c = with[j].second, &c0 = without[j].second, &cc = toward[j].second;
    WARN("kinematics only, " << with[j].first << ": RMS " << c.rms / mass << " N m/kg, r = " << c.corr << " (rigid upper body: RMS "
                             << c0.rms / mass << ", r = " << c0.corr << "; horizontal forces toward the centre of mass: RMS "
                             << cc.rms / mass << ", r = " << cc.corr << ")");
    CHECK(c.corr > c0.corr);
    if (with[j].first.find("hip") == 0) CHECK(cc.corr > c.corr);
    const Comparison& cl = levered[j].second;
    WARN("kinematics only, " << with[j].first << ", lever rule and horizontal forces toward the centre of mass: RMS " << cl.rms / mass
                             << " N m/kg, r = " << cl.corr);
    CHECK(cl.corr > c.corr);
    const Comparison& cp = pivoted[j].second;
    WARN("kinematics only, " << with[j].first << ", lever rule and horizontal forces toward the virtual pivot point: RMS " << cp.rms / mass
                             << " N m/kg (" << cp.rms << " N m), r = " << cp.corr);
    CHECK(cp.corr >= 0.9);
    // 6. hexo id's default: the same with ground reactions the feet can give (each centre of
    //    pressure on its foot, friction within mu = 0.3; the rest on the base as a residual)
    const Comparison& cf = feasible[j].second;
    WARN("kinematics only, " << with[j].first << ", as 5 with the feasible ground reactions: RMS " << cf.rms / mass
                             << " N m/kg (" << cf.rms << " N m), r = " << cf.corr);
    CHECK(cf.corr >= 0.9);
  }
}

TEST_CASE("real subject, kinematics only: lumping the torso into the pelvis is what costs the correlation", "[opensim][external][data]") {
  // A diagnostic of the 7-link wearer's kinematics-only moments (docs/validation.md). OpenSim's
  // model with its torso on its own lumbar joint (subject01()), OpenSim's filtered kinematics, no
  // force plates for the forces: in single support the ground must supply the whole wrench that
  // the motion needs (rnea with no external force: the root's generalized force), all on the
  // stance foot. The plates only say which samples are single support (one foot above 20 N);
  // double support, which needs a split, is left out. Then the same with the lumbar joint held at
  // its mean angle, which is the 7-link model's lumped upper body.
  const fs::path dir = trialDir();
  if (!haveTrial(dir)) return;
  const TrialTables tables = readTrial(dir);
  const StorageTable &ik = tables.ik, &grf = tables.grf, &id = tables.id;
  std::vector<double> t;
  const std::vector<CubicSpline> q = filteredCoordinates(ik, t);
  double lumbar_mean = 0;
  for (double tk : t) lumbar_mean += q[3].value(tk) / static_cast<double>(t.size());
  const Model M = subject01();
  Workspace<double> ws(M);
  const int fy[2] = {grf.column("ground_force_vy"), grf.column("1_ground_force_vy")};
  const char* moments[] = {"hip_flexion_r_moment", "knee_angle_r_moment", "ankle_angle_r_moment",
                           "hip_flexion_l_moment", "knee_angle_l_moment", "ankle_angle_l_moment"};
  const int tau_index[] = {4, 5, 6, 7, 8, 9};
  const int foot_body[2] = {4, 7};
  for (int side = 0; side < 2; ++side) {
    const double t0 = side == 0 ? 0.618 : 1.247, t1 = side == 0 ? 1.853 : 2.460;
    for (int j = 0; j < 3; ++j) {
      double r[2] = {0, 0};
      for (int lumped = 0; lumped < 2; ++lumped) {
        std::vector<double> ours, theirs;
        for (size_t k = 0; k < id.rows.size(); ++k) {
          if (t[k] < t0 || t[k] > t1) continue;
          const auto& g = grf.rows[static_cast<size_t>(std::lround(t[k] * 600.0))];
          const bool loaded[2] = {g[static_cast<size_t>(fy[0])] > 20, g[static_cast<size_t>(fy[1])] > 20};
          if (loaded[0] == loaded[1]) continue;  // double support (or none): not single support
          VecX<double> qq(10), qd(10), qdd(10);
          for (int c = 0; c < 10; ++c) q[static_cast<size_t>(c)].eval3(t[k], qq[c], qd[c], qdd[c]);
          if (lumped) qq[3] = lumbar_mean, qd[3] = 0, qdd[3] = 0;
          forwardKinematics<double>(M, ws, qq, qd, qdd);
          clearExternalForces(ws);
          const VecX<double> need = backwardPass(M, ws);  // [Fx, Fy, Mz about the pelvis origin]: what the ground must supply
          clearExternalForces(ws);
          addWorldForce<double>(ws, foot_body[loaded[0] ? 0 : 1], Vec2<double>(need[0], need[1]), ws.X_W[0].p, need[2]);
          const VecX<double>& tau = backwardPass(M, ws);
          ours.push_back(tau[tau_index[3 * side + j]]);
          theirs.push_back(id.rows[k][static_cast<size_t>(id.column(moments[3 * side + j]))]);
        }
        REQUIRE(ours.size() > 40);
        const Comparison c = compare(ours, theirs);
        r[lumped] = c.corr;
        WARN("kinematics only, single support, " << (lumped ? "torso lumped into the pelvis, " : "torso on its own joint, ")
                                                 << moments[3 * side + j] << ": RMS " << c.rms / M.totalMass() << " N m/kg, r = " << c.corr);
      }
      // measured: r = 0.88-0.99 with the torso, 0.33-0.90 lumped (docs/validation.md)
      CHECK(r[0] > 0.85);
      CHECK(r[0] > r[1]);
    }
  }
}

TEST_CASE("real subject through hexo's pipeline with the force plates: moments match OpenSim's", "[opensim][external][data]") {
  const fs::path dir = trialDir();
  if (!haveTrial(dir)) return;
  const Subject S = subjectRecording(dir);
  const StorageTable id = readStorage(idFile(dir).string());
  const MeasuredReactions grf = readGrfMot(grfFile(dir).string(), S.kin.t);
  IdOptions io;
  io.straps = false;
  const IdResult res = inverseDynamics(S.sys, S.kin, io, &grf);
  const double mass = S.sys.human.totalMass();
  for (const auto& [name, c] : cycleMoments(res, S.kin, id)) {
    WARN("hexo id with force plates, " << name << ": RMS " << c.rms / mass << " N m/kg, r = " << c.corr);
    CHECK(c.rms / mass <= 0.08);  // the real-data issue's bound
    CHECK(c.corr > 0.95);
  }
  // with measured reactions the base is no longer balanced: its residual is OpenSim's kind
  CHECK(res.max_residual_force > 1.0);
}

TEST_CASE("real subject: the stance feet's speed from the kinematics is the treadmill belt's that the foot markers give", "[opensim][treadmill][data]") {
  const fs::path dir = trialDir();
  const fs::path trc = dir / "ExperimentalData" / "subject01_walk.trc";
  if (!haveTrial(dir) || !hexo::test::haveSharedFile(trc)) return;
  // the oracle: the motion-capture markers themselves (not OpenSim's IK, not hexo's model). On a
  // treadmill a flat stance foot moves with the belt: the samples where a foot carries over 20 N
  // (its force plate) and its heel and toe-tip markers move forward at speeds within 0.05 m/s of
  // each other; the belt's speed is the median of the mean of its heel, midfoot and toe-tip markers'
  // forward speeds there (central differences of the 60 Hz positions, mm)
  std::ifstream in(trc);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  REQUIRE(lines.size() > 6);
  auto split = [](const std::string& l) {
    std::vector<std::string> f;
    std::stringstream ss(l);
    for (std::string x; std::getline(ss, x, '\t');) f.push_back(x);
    return f;
  };
  const std::vector<std::string> head = split(lines[3]);
  auto column = [&](const std::string& marker) {  // the marker's X column (its name's field; X, Y, Z follow)
    for (size_t i = 0; i < head.size(); ++i)
      if (head[i] == marker) return i;
    FAIL("marker " << marker << " not in " << trc.string());
    return size_t{0};
  };
  std::vector<double> t;
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 5; i < lines.size(); ++i)
    if (const auto f = split(lines[i]); f.size() > 2) t.push_back(std::stod(f[1])), rows.push_back(f);
  auto speed = [&](const std::string& marker) {
    const size_t c = column(marker);
    std::vector<double> v(t.size(), 0.0);
    for (size_t k = 1; k + 1 < t.size(); ++k) v[k] = (std::stod(rows[k + 1][c]) - std::stod(rows[k - 1][c])) / 1000 / (t[k + 1] - t[k - 1]);
    return v;
  };
  const std::vector<std::array<bool, 2>> loaded = contactsFromReactions(readGrfMot(grfFile(dir).string(), t));
  std::vector<double> flat;
  for (int side = 0; side < 2; ++side) {
    const std::string p = side == 0 ? "R." : "L.";
    const std::vector<double> vh = speed(p + "Heel"), vm = speed(p + "Midfoot.Sup"), vt = speed(p + "Toe.Tip");
    for (size_t k = 1; k + 1 < t.size(); ++k)
      if (loaded[k][static_cast<size_t>(side)] && std::abs(vh[k] - vt[k]) < 0.05) flat.push_back((vh[k] + vm[k] + vt[k]) / 3);
  }
  REQUIRE(flat.size() > 50);
  std::nth_element(flat.begin(), flat.begin() + static_cast<std::ptrdiff_t>(flat.size() / 2), flat.end());
  const double belt = flat[flat.size() / 2];
  // hexo's estimate from the subject model's kinematics and the events from the same plates
  const System sys = loadSystem(HEXO_TEST_SUBJECT_MODEL);
  const Vec2<double> hip(-0.0724, -0.0677);
  Gait g = readGait(ikFile(dir).string(), &hip);
  g.contact = contactsFromReactions(readGrfMot(grfFile(dir).string(), g.t));
  GaitOptions go;
  go.input_cutoff = 6.0;
  const double feet = stanceFootSpeed(sys, gaitKinematics(sys, g, go));
  std::printf("treadmill belt: %.3f m/s from the foot markers in foot-flat (%zu samples), stance feet %.3f m/s from the kinematics\n", belt,
              flat.size(), feet);
  CHECK(belt == Approx(-1.127).margin(0.01));  // measured 2026-12-24: the markers say a belt of 1.127 m/s
  CHECK(feet == Approx(belt).margin(0.02));      // the recording's pelvis stays in place: the feet carry the walk
}

TEST_CASE("real subject: gait events from the feet's kinematics match the force plates", "[opensim][events][data]") {
  const fs::path dir = trialDir();
  if (!haveTrial(dir)) return;
  // the subject's own model file; the recording through hexo's readers, as `hexo id` reads it
  const System sys = loadSystem(HEXO_TEST_SUBJECT_MODEL);
  const Vec2<double> hip(-0.0724, -0.0677);
  Gait g = readGait(ikFile(dir).string(), &hip);
  GaitOptions go;
  go.input_cutoff = 6.0;
  const GaitKinematics from_kinematics = gaitKinematics(sys, g, go);
  g.contact = contactsFromReactions(readGrfMot(grfFile(dir).string(), g.t));
  const GaitKinematics from_plates = gaitKinematics(sys, g, go);
  // heel strikes (a contact begins) and toe-offs (it ends) of each foot, in both
  for (int side = 0; side < 2; ++side) {
    auto events = [&](const GaitKinematics& k, bool strike) {
      std::vector<double> t;
      for (size_t i = 1; i < k.support.size(); ++i)
        if (k.support[i].contact[static_cast<size_t>(side)] == strike && k.support[i - 1].contact[static_cast<size_t>(side)] != strike)
          t.push_back(k.t[i]);
      return t;
    };
    for (bool strike : {true, false}) {
      const std::vector<double> a = events(from_kinematics, strike), b = events(from_plates, strike);
      INFO((side ? "left " : "right ") << (strike ? "heel strikes" : "toe-offs"));
      auto nearest = [](const std::vector<double>& v, double x) {
        double d = 1e300;
        for (double y : v) d = std::min(d, std::abs(y - x));
        return d;
      };
      // every force-plate event is found in the kinematics, within two 60 Hz samples
      for (double tb : b) {
        INFO("force plates (20 N) " << tb << " s");
        CHECK(nearest(a, tb) <= 0.034);
      }
      // and the kinematics find no other, except within 0.1 s of the recording's ends (where the
      // filter's edge and the plates' coverage end)
      for (double ta : a) {
        if (ta < g.t.front() + 0.1 || ta > g.t.back() - 0.1) continue;
        INFO("kinematics " << ta << " s");
        CHECK(nearest(b, ta) <= 0.034);
      }
    }
  }
}
