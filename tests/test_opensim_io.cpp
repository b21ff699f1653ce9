// OpenSim Storage output of `hexo id` (src/opensim_io.cpp) read back by hexo's own readers
// (parseStorage, gaitFromStorage, readGrfMot), and the id table's support code and unloaded feet.
#include "shared_data.hpp"

#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/io.hpp>
#include <hexo/opensim_io.hpp>
#include <hexo/system.hpp>
#include <hexo/tables.hpp>

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace hexo;
namespace fs = std::filesystem;

namespace {

using hexo::test::trialDir;

struct Run {
  System sys;
  GaitKinematics kin;
  IdResult r;
};

/// The header lines of a Storage text up to endheader.
std::vector<std::string> headerLines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line) && line != "endheader";) out.push_back(line);
  return out;
}

constexpr const char* kOsim[6] = {"hip_flexion_r", "knee_angle_r", "ankle_angle_r", "hip_flexion_l", "knee_angle_l", "ankle_angle_l"};

/// Moments, motion and both ground-reaction files of a run, each read back and compared.
void checkRoundTrip(const Run& run, const Vec2<double>& pelvis_to_hip, const std::string& tag) {
  const size_t n = run.r.samples.size();
  INFO(tag);

  // moments: OpenSim's column names, inDegrees=no, the exact numbers (shortest round-trip text)
  const std::string mom = idMomentsSto(run.r);
  const std::vector<std::string> head = headerLines(mom);
  REQUIRE(head.size() == 5);
  CHECK(head[1] == "version=1");
  CHECK(head[2] == "nRows=" + std::to_string(n));
  CHECK(head[3] == "nColumns=13");
  CHECK(head[4] == "inDegrees=no");
  const StorageTable m = parseStorage(mom, tag + " moments");
  CHECK_FALSE(m.in_degrees);
  REQUIRE(m.rows.size() == n);
  for (int j = 0; j < 6; ++j) {
    const int ch = m.column(std::string(kOsim[j]) + "_moment"), ce = m.column(std::string("exo_") + kOsim[j] + "_moment");
    REQUIRE(ch >= 0);
    REQUIRE(ce >= 0);
    for (size_t k = 0; k < n; ++k) {
      CHECK(m.rows[k][static_cast<size_t>(ch)] == run.r.samples[k].tau_h[static_cast<size_t>(j)]);
      CHECK(m.rows[k][static_cast<size_t>(ce)] == run.r.samples[k].tau_e[static_cast<size_t>(j)]);
    }
  }
  for (size_t k = 0; k < n; ++k) CHECK(m.rows[k][0] == run.r.t[k]);

  // motion: read as a recording, with the same pelvis-to-hip offset: the angles and the hip axis's path
  const std::string mot = idMotionMot(run.kin, pelvis_to_hip);
  CHECK(headerLines(mot)[4] == "inDegrees=yes");
  const StorageTable mt = parseStorage(mot, tag + " motion");
  const Gait g = gaitFromStorage(mt, &pelvis_to_hip);
  REQUIRE(g.t.size() == n);
  REQUIRE(g.has_base);
  CHECK((g.lumbar.size() == n) == (run.kin.lumbar.rows() > 0));
  double angle_err = 0, base_err = 0, exo_err = 0;
  for (size_t k = 0; k < n; ++k) {
    const int q = static_cast<int>(k);
    CHECK(g.t[k] == run.kin.t[k]);
    angle_err = std::max(angle_err, std::abs(g.angles(q, 0) - run.kin.q_h(q, kPitch)));
    for (int j = 0; j < 6; ++j) {
      angle_err = std::max(angle_err, std::abs(g.angles(q, 1 + j) - run.kin.q_h(q, kHipR + j)));
      exo_err = std::max(exo_err, std::abs(mt.rows[k][static_cast<size_t>(mt.column(std::string("exo_") + kOsim[j]))] * kDeg2Rad -
                                           run.kin.q_e(q, kHipR + j)));
    }
    if (!g.lumbar.empty()) angle_err = std::max(angle_err, std::abs(g.lumbar[k] - run.kin.lumbar(q, 0)));
    base_err = std::max(base_err, (Vec2<double>(g.base(q, 0), g.base(q, 1)) - Vec2<double>(run.kin.q_h(q, kBaseX), run.kin.q_h(q, kBaseY))).norm());
  }
  // degrees and back: a few units in the last place
  CHECK(angle_err < 1e-13);
  CHECK(exo_err < 1e-13);
  CHECK(base_err < 1e-13);

  // ground reactions: readGrfMot, the reader of OpenSim's _grf.mot, gives back each loaded foot's force and centre of pressure
  for (bool exo : {false, true}) {
    const fs::path file = fs::temp_directory_path() / ("hexo_opensim_io_" + tag + (exo ? "_exo" : "") + ".mot");
    const std::string text = idGrfMot(run.r, exo);
    std::ofstream(file) << text;
    const StorageTable gt = parseStorage(text, file.string());
    for (const char* c : {"ground_force_vz", "ground_force_py", "1_ground_force_pz", "ground_torque_x", "1_ground_torque_y"}) CHECK(gt.column(c) >= 0);
    const MeasuredReactions back = readGrfMot(file.string(), run.r.t, 20.0);
    fs::remove(file);
    REQUIRE(back.size() == n);
    int loaded = 0;
    for (size_t k = 0; k < n; ++k)
      for (size_t side = 0; side < 2; ++side) {
        const FootReaction& f = (exo ? run.r.samples[k].grf_e : run.r.samples[k].grf_h)[side];
        const FootReaction& b = back[k][side];
        if (f.loaded && f.F.y() >= 20.0) {
          ++loaded;
          CHECK(b.loaded);
          CHECK(b.F.x() == f.F.x());
          CHECK(b.F.y() == f.F.y());
          CHECK(b.cop_x == f.cop_x);
          CHECK(b.free_moment == f.free_moment);
        } else {
          CHECK_FALSE(b.loaded);  // unloaded (zeros), or below the reader's 20 N
        }
      }
    CHECK(loaded > static_cast<int>(n));  // both feet in double support: more loaded feet than samples
  }
}

}  // namespace

TEST_CASE("the OpenSim files of hexo id read back: the default gait", "[opensim_io]") {
  Run run{loadSystem(HEXO_TEST_MODEL), {}, {}};
  run.kin = gaitKinematics(run.sys, defaultGait(200));
  run.r = inverseDynamics(run.sys, run.kin);
  checkRoundTrip(run, Vec2<double>::Zero(), "default");
  checkRoundTrip(run, Vec2<double>(-0.0724, -0.0677), "default_offset");
}

TEST_CASE("the OpenSim files of hexo id read back: the real trial with its force plates", "[opensim_io][data]") {
  const fs::path dir = trialDir();
  if (!hexo::test::haveSharedFile(dir / "IK" / "subject01_walk_IK.mot")) return;
  const Vec2<double> hip(-0.0724, -0.0677);
  Run run{loadSystem(HEXO_TEST_SUBJECT_MODEL), {}, {}};
  Gait gait = readGaitMot((dir / "IK" / "subject01_walk_IK.mot").string(), &hip);
  const MeasuredReactions grf = readGrfMot((dir / "ExperimentalData" / "subject01_walk_grf.mot").string(), gait.t);
  gait.contact = contactsFromReactions(grf);
  GaitOptions go;
  go.input_cutoff = 6;
  run.kin = gaitKinematics(run.sys, gait, go);
  REQUIRE(run.kin.lumbar.rows() > 0);  // the motion file's lumbar_extension column is exercised
  run.r = inverseDynamics(run.sys, run.kin, {}, &grf);
  checkRoundTrip(run, hip, "trial");
}

TEST_CASE("id table: a numeric support code beside the text, and an unloaded foot's centre of pressure 0", "[opensim_io]") {
  SupportState s;
  s.contact = {true, false};
  CHECK((supportCode(s) == 1 && std::string(supportName(s)) == "right"));
  s.contact = {false, true};
  CHECK((supportCode(s) == 2 && std::string(supportName(s)) == "left"));
  s.contact = {true, true};
  CHECK((supportCode(s) == 3 && std::string(supportName(s)) == "double"));
  s.contact = {false, false};
  CHECK((supportCode(s) == 0 && std::string(supportName(s)) == "none"));

  const System sys = loadSystem(HEXO_TEST_MODEL);
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(100));
  const IdResult r = inverseDynamics(sys, kin);
  const IdTable t = idTable(sys, kin, r, 40, 89);
  REQUIRE(t.values.rows() == 50);
  REQUIRE(t.values.cols() == static_cast<Eigen::Index>(t.names.size()));
  const int code = t.column("support_code"), cop = t.column("grf_human_r_cop_x_m"), fy = t.column("grf_human_r_Fy_N");
  REQUIRE((code >= 0 && cop >= 0 && fy >= 0));
  int unloaded = 0;
  for (Eigen::Index i = 0; i < t.values.rows(); ++i) {
    const SupportState& st = kin.support[static_cast<size_t>(40 + i)];
    CHECK(t.values(i, 0) == r.t[static_cast<size_t>(40 + i)]);
    CHECK(t.values(i, code) == supportCode(st));
    CHECK(t.support[static_cast<size_t>(i)] == supportName(st));
    if (!r.samples[static_cast<size_t>(40 + i)].grf_h[0].loaded) {
      ++unloaded;
      CHECK(t.values(i, cop) == 0.0);
      CHECK(t.values(i, fy) == 0.0);
    }
  }
  CHECK(unloaded > 0);  // rows 40-89 hold the right foot's swing (toe-off at 64 %)
  // the CSV: the text column after time, then the table's columns
  const std::string csv = idCsv(sys, kin, r, 40, 89);
  CHECK(csv.rfind("time_s,support,support_code,human_hip_r_deg,", 0) == 0);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 51);
  CHECK(csv.find(",,") == std::string::npos);  // no empty cell
}
