// Bad gait and force-plate files, table-driven: each is rejected with InputError, and the message
// names the file, the column or row, and what was expected.
#include <hexo/bounds.hpp>
#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/io.hpp>

#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <tuple>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

using namespace hexo;
namespace fs = std::filesystem;

namespace {
const char* kHeader = "time,pitch_deg,hip_r_deg,knee_r_deg,ankle_r_deg,hip_l_deg,knee_l_deg,ankle_l_deg\n";
std::string goodRows() {
  std::string s;
  for (int k = 0; k < 6; ++k) s += std::to_string(0.1 * k) + ",0,10,-5,2,-10,-20,0\n";
  return s;
}
std::string motHeader(const char* in_degrees = "yes") {
  return std::string("Coordinates\nversion=1\ninDegrees=") + in_degrees +
         "\nendheader\ntime\tpelvis_tilt\thip_flexion_r\tknee_angle_r\tankle_angle_r\thip_flexion_l\tknee_angle_l\tankle_angle_l\n";
}
fs::path writeTemp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("hexo_inputs_" + name);
  std::ofstream(p) << text;
  return p;
}
struct Case {
  const char* what;
  const char* file;  // name, with the extension that picks the reader
  std::string text;
  const char* message_part;
};
}  // namespace

TEST_CASE("bad gait files are rejected with a message naming the problem", "[inputs][errors]") {
  const std::vector<Case> cases = {
      {"empty file", "empty.csv", "", "empty file"},
      {"no time column", "notime.csv", "pitch_deg,hip_r_deg\n0,0\n", "no 'time' column"},
      {"missing angle column", "missing.csv", "time,pitch_deg,hip_r_deg\n0,0,0\n", "knee_r_deg"},
      {"both units for one angle", "bothunits.csv",
       "time,pitch_deg,pitch_rad,hip_r_deg,knee_r_deg,ankle_r_deg,hip_l_deg,knee_l_deg,ankle_l_deg\n0,0,0,0,0,0,0,0,0\n", "keep one"},
      {"empty field", "emptyfield.csv", std::string(kHeader) + "0,0,10,,2,-10,-20,0\n" + goodRows(), "column 'knee_r_deg'"},
      {"NaN field", "nan.csv", std::string(kHeader) + goodRows() + "0.7,0,nan,-5,2,-10,-20,0\n", "not a finite number"},
      {"row too short", "short.csv", std::string(kHeader) + "0,0,10,-5\n", "4 fields, expected 8"},
      {"time not increasing", "time.csv", std::string(kHeader) + "0,0,10,-5,2,-10,-20,0\n0,0,10,-5,2,-10,-20,0\n" + goodRows(),
       "time must increase strictly"},
      {"too few samples for a spline", "few.csv", std::string(kHeader) + "0,0,10,-5,2,-10,-20,0\n0.1,0,10,-5,2,-10,-20,0\n",
       "at least 4"},
      {"angle impossible in its unit", "unit.csv", std::string(kHeader) + goodRows() + "0.7,0,250,-5,2,-10,-20,0\n", "beyond 180 deg"},
      {"only one base column", "base.csv",
       "time,pitch_deg,hip_r_deg,knee_r_deg,ankle_r_deg,hip_l_deg,knee_l_deg,ankle_l_deg,base_x_m\n0,0,10,-5,2,-10,-20,0,0\n",
       "base_x_m"},
      {"two columns of one name", "dup.csv",
       "time,pitch_deg,hip_r_deg,knee_r_deg,ankle_r_deg,hip_l_deg,knee_l_deg,ankle_l_deg,knee_r_deg\n0,0,10,-5,2,-10,-20,0,1\n",
       "columns 4 and 9 are both named 'knee_r_deg'"},
      {"two columns of one name in an OpenSim file", "dup.mot",
       "x\nendheader\ntime\tpelvis_tilt\thip_flexion_r\tpelvis_tilt\n0\t1\t2\t3\n", "columns 2 and 4 are both named 'pelvis_tilt'"},
      {"OpenSim file without endheader", "noheader.mot", "time\tpelvis_tilt\n0\t1\n", "endheader"},
      {"OpenSim file missing a coordinate", "missing.mot", "x\nendheader\ntime\tpelvis_tilt\n0\t1\n", "hip_flexion_r"},
      {"OpenSim angles in radians beyond pi", "rad.mot", motHeader("no") + "0\t0\t5\t0\t0\t0\t0\t0\n0.1\t0\t5\t0\t0\t0\t0\t0\n"
                                                                          "0.2\t0\t5\t0\t0\t0\t0\t0\n0.3\t0\t5\t0\t0\t0\t0\t0\n",
       "inDegrees"},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    const fs::path p = writeTemp(c.file, c.text);
    try {
      readGait(p.string());
      FAIL("accepted: " << c.what);
    } catch (const InputError& e) {
      INFO("message: " << e.what());
      CHECK(std::string(e.what()).find(c.message_part) != std::string::npos);
      CHECK(std::string(e.what()).find(p.string()) != std::string::npos);
    }
    fs::remove(p);
  }
  CHECK_THROWS_WITH(readGait("/nonexistent/gait.csv"), Catch::Contains("cannot open"));
  // absurd but finite values that the angle check does not see (hexo/bounds.hpp): the base path,
  // the sample spacing
  const std::vector<std::pair<std::string, const char*>> absurd = {
      {"time,pitch_deg,hip_r_deg,knee_r_deg,ankle_r_deg,hip_l_deg,knee_l_deg,ankle_l_deg,base_x_m,base_y_m\n0,0,10,-5,2,-10,-20,0,0,1\n"
       "0.1,0,10,-5,2,-10,-20,0,1e300,1\n0.2,0,10,-5,2,-10,-20,0,0,1\n0.3,0,10,-5,2,-10,-20,0,1e300,1\n",
       "sample 2: base path x 1e+300 m (base_x_m, or pelvis_tx with --pelvis-to-hip) is beyond +-1e+05 m"},
      {"time,pitch_deg,hip_r_deg,knee_r_deg,ankle_r_deg,hip_l_deg,knee_l_deg,ankle_l_deg\n0,0,10,-5,2,-10,-20,0\n1e-9,0,10,-5,2,-10,-20,0\n"
       "0.2,0,10,-5,2,-10,-20,0\n0.3,0,10,-5,2,-10,-20,0\n",
       "sample 2: time 1e-09 s follows 0 s by 1e-09 s; expected samples at least 1e-05 s apart"},
      {"time,pitch_deg,hip_r_deg,knee_r_deg,ankle_r_deg,hip_l_deg,knee_l_deg,ankle_l_deg\n1e300,0,10,-5,2,-10,-20,0\n2e300,0,10,-5,2,-10,-20,0\n"
       "3e300,0,10,-5,2,-10,-20,0\n4e300,0,10,-5,2,-10,-20,0\n",
       "sample 1: time 1e+300 s is beyond +-1e+06 s"}};
  for (const auto& [text, part] : absurd) {
    const fs::path p = writeTemp("absurd.csv", text);
    CHECK_THROWS_WITH(bounds::checkGait(readGait(p.string())), Catch::Contains(part) && Catch::Contains(p.string()));
    fs::remove(p);
  }
  // a device or a folder is refused before reading (the option fuzzer found `--gait /dev/zero`
  // reading for ever)
  CHECK_THROWS_WITH(readGait("/dev/zero"), Catch::Contains("/dev/zero: the table file is not a regular file"));
  CHECK_THROWS_WITH(readGait(fs::temp_directory_path().string()), Catch::Contains("not a regular file"));
}

TEST_CASE("a gait CSV saved with a byte order mark reads as the same file without it", "[inputs]") {
  const Gait ref = defaultGait(20);
  std::ostringstream os;
  os.precision(17);
  os << "time,pitch_deg,hip_r_deg,knee_r_deg,ankle_r_deg,hip_l_deg,knee_l_deg,ankle_l_deg\n";
  for (size_t k = 0; k < ref.t.size(); ++k) {
    os << ref.t[k];
    for (int c = 0; c < kNumAngles; ++c) os << "," << ref.angles(static_cast<Eigen::Index>(k), c) * (180.0 / std::numbers::pi);
    os << "\n";
  }
  const fs::path plain = writeTemp("plain.csv", os.str()), bom = writeTemp("bom.csv", "\xEF\xBB\xBF" + os.str());
  const Gait a = readGait(plain.string()), b = readGait(bom.string());
  REQUIRE(b.t.size() == a.t.size());
  CHECK(b.t == a.t);
  CHECK((b.angles - a.angles).cwiseAbs().maxCoeff() == 0.0);
  fs::remove(plain), fs::remove(bom);
}

TEST_CASE("force-plate files that do not fit the motion are rejected", "[inputs][errors]") {
  const std::string cols =
      "time\tground_force_vx\tground_force_vy\tground_force_px\tground_force_py\tground_torque_z\t"
      "1_ground_force_vx\t1_ground_force_vy\t1_ground_force_px\t1_ground_force_py\t1_ground_torque_z\n";
  std::string rows;
  for (int k = 0; k <= 10; ++k) rows += std::to_string(0.1 * k) + "\t10\t700\t0.3\t0\t0\t0\t0\t0\t0\t0\n";
  const fs::path good = writeTemp("grf.mot", "grf\nendheader\n" + cols + rows);
  // covers 0..1 s: inside, fine; the unloaded left foot carries nothing; COP and force as given
  const MeasuredReactions r = readGrfMot(good.string(), {0.05, 0.5, 0.95});
  REQUIRE(r.size() == 3);
  CHECK(r[1][0].loaded);
  CHECK(r[1][0].F.y() == Approx(700));
  CHECK(r[1][0].cop_x == Approx(0.3));
  CHECK_FALSE(r[1][1].loaded);
  // the motion runs past the end of the force file
  CHECK_THROWS_WITH(readGrfMot(good.string(), {0.5, 1.2}), Catch::Contains("but the motion needs 1.2"));
  // a column missing
  const fs::path bad = writeTemp("bad_grf.mot", "grf\nendheader\ntime\tground_force_vx\n0\t1\n1\t1\n");
  CHECK_THROWS_WITH(readGrfMot(bad.string(), {0.5}), Catch::Contains("missing column 'ground_force_vy'"));
  fs::remove(good);
  fs::remove(bad);
  // rows out of time order in the middle, the first and last in place (they passed every check and
  // moved the right ankle's range from -105..2.9 to -194..178 N m); absurd forces, points, torques
  auto plate = [&](int row, const std::string& line) {
    std::string text = "grf\nendheader\n" + cols;
    for (int k = 0; k <= 10; ++k) text += k == row ? line : std::to_string(0.1 * k) + "\t10\t700\t0.3\t0\t0\t0\t0\t0\t0\t0\n";
    return writeTemp("grf_case.mot", text);
  };
  const std::vector<std::tuple<int, std::string, std::string>> plates = {
      {5, "0.25\t10\t700\t0.3\t0\t0\t0\t0\t0\t0\t0\n", "row 6, column 'time': 0.25 s does not follow 0.4 s (row 5); time must increase strictly"},
      {5, "0.4\t10\t700\t0.3\t0\t0\t0\t0\t0\t0\t0\n", "0.4 s does not follow 0.4 s"},
      {3, "0.3\t10\t1e300\t0.3\t0\t0\t0\t0\t0\t0\t0\n", "row 4, column 'ground_force_vy': 1e+300 N is beyond +-1e+05 N (a ground force)"},
      {3, "0.3\t10\t700\t0.3\t0\t0\t0\t0\t-1e300\t0\t0\n", "column '1_ground_force_px': -1e+300 m is beyond"},
      {3, "0.3\t10\t700\t0.3\t0\t1e9\t0\t0\t0\t0\t0\n", "column 'ground_torque_z': 1e+09 N m is beyond +-1e+05 N m"}};
  for (const auto& [row, line, part] : plates) {
    const fs::path p = plate(row, line);
    CHECK_THROWS_WITH(readGrfMot(p.string(), {0.05, 0.5, 0.95}), Catch::Contains(part) && Catch::Contains(p.string()));
    fs::remove(p);
  }
}

TEST_CASE("a results folder holds one run's files, is protected, locked, and cleaned of what a killed run left", "[inputs][outputs]") {
  const fs::path dir = fs::temp_directory_path() / ("hexo_outputs_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  {
    OutputDir out(dir, false);
    CHECK(fs::is_directory(dir));
    // a second run into the same folder while this one holds it: refused, naming this process
    CHECK_THROWS_WITH(OutputDir(dir, true), Catch::Contains("in use by process " + std::to_string(::getpid())));
    out.write("id.csv", "a\n");
    out.write("id_right_1.csv", "r\n");
    out.write("summary.json", "{}\n");
    CHECK_FALSE(fs::exists(dir / "id.csv"));  // staged until commit
    out.commit();
  }
  CHECK(fs::exists(dir / "id_right_1.csv"));
  CHECK_FALSE(fs::exists(dir / ".hexo.lock"));
  // every result file is protected without --force, verify.csv too
  for (const char* f : {"id.csv", "id_right_1.csv", "summary.json"}) {
    fs::path keep = dir / "keep";
    fs::create_directories(keep);
    std::ofstream(keep / f) << "x";
    CHECK_THROWS_WITH(OutputDir(keep, false), Catch::Contains(std::string("already holds results (") + f + "); pass --force"));
    fs::remove_all(keep);
  }
  {
    const fs::path keep = dir / "keep";
    fs::create_directories(keep);
    std::ofstream(keep / "verify.csv") << "old";
    CHECK_THROWS_WITH(OutputDir(keep, false), Catch::Contains("already holds results (verify.csv)"));
    fs::remove_all(keep);
  }
  std::ofstream(dir / "verify.csv") << "old";
  // what a killed run left: a staging folder, a temporary file; removed by the next run
  fs::create_directories(dir / ".hexo-run-99999");
  std::ofstream(dir / ".hexo-run-99999" / "id.csv") << "half";
  std::ofstream(dir / ".id.csv.tmp12345") << "half";
  std::ofstream(dir / "notes.txt") << "the user's own";
  {
    OutputDir out(dir, true);
    CHECK_FALSE(fs::exists(dir / ".hexo-run-99999"));
    CHECK_FALSE(fs::exists(dir / ".id.csv.tmp12345"));
    out.write("summary.json", "{\"new\": 1}\n");
    out.write("verify.csv", "new\n");
    out.commit();
  }
  // --force: the earlier run's files that this run did not write are gone, the user's file stays
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  CHECK(names == std::vector<std::string>{"notes.txt", "summary.json", "verify.csv"});
  // a run that fails before commit leaves the folder it created absent, and an existing one as it was
  const fs::path fresh = dir / "fresh";
  { OutputDir out(fresh, false); out.write("id.csv", "x"); }
  CHECK_FALSE(fs::exists(fresh));
  { OutputDir out(dir, true); out.write("id.csv", "x"); }
  CHECK(fs::exists(dir / "verify.csv"));
  CHECK_FALSE(fs::exists(dir / "id.csv"));
  fs::remove_all(dir);
  CHECK(OutputDir::isResultFile("id_left_12.csv"));
  CHECK_FALSE(OutputDir::isResultFile("id_left_.csv"));
  CHECK_FALSE(OutputDir::isResultFile("notes.txt"));
  for (const char* f : {"id_moments.sto", "id_motion.mot", "id_grf.mot", "id_grf_exo.mot", "verify_reference.mot", "verify_replay.mot"})
    CHECK(OutputDir::isResultFile(f));
  CHECK_FALSE(OutputDir::isResultFile("subject01_walk_IK.mot"));  // a user's recording beside the results stays
}

TEST_CASE("a column map reads a recording with its own names, signs and units", "[inputs][mapping]") {
  // the default gait written with a lab's names: time in 'frame_time', the knee as flexion
  // (positive bending, the opposite of OpenSim's knee angle), everything in degrees without suffixes
  const Gait ref = defaultGait(60);
  std::ostringstream os;
  os.precision(17);
  os << "frame_time,Trunk,HipR,KneeFlexR,AnkleR,HipL,KneeFlexL,AnkleL,marker_x\n";
  for (size_t k = 0; k < ref.t.size(); ++k) {
    const auto a = ref.angles.row(static_cast<Eigen::Index>(k)) * (180.0 / std::numbers::pi);
    os << ref.t[k] << "," << a[0] << "," << a[1] << "," << -a[2] << "," << a[3] << "," << a[4] << "," << -a[5] << "," << a[6] << ",0.5\n";
  }
  const fs::path p = writeTemp("lab_names.csv", os.str());
  const ColumnMap map = parseColumnMap({"pitch=Trunk", "hip_r=HipR", "knee_r=-KneeFlexR", "ankle_r=AnkleR", "hip_l=HipL",
                                        "knee_l=-KneeFlexL", "ankle_l=AnkleL"},
                                       "deg", "frame_time");
  const Gait g = readGait(p.string(), nullptr, map);
  REQUIRE(g.t.size() == ref.t.size());
  CHECK((g.angles - ref.angles).cwiseAbs().maxCoeff() < 1e-14);
  for (size_t k = 0; k < g.t.size(); ++k) CHECK(g.t[k] == Approx(ref.t[k]).margin(1e-15));

  // the same file without --angle-unit: the unit of 'Trunk' is unknown
  CHECK_THROWS_WITH(readGait(p.string(), nullptr, parseColumnMap({"pitch=Trunk"}, "auto", "frame_time")),
                    Catch::Contains("column 'Trunk': unit unknown; give --angle-unit deg or rad"));
  // a mapped column that is not there names the mapping
  CHECK_THROWS_WITH(readGait(p.string(), nullptr,
                             parseColumnMap({"pitch=Trunk", "hip_r=Hip_R", "knee_r=-KneeFlexR", "ankle_r=AnkleR", "hip_l=HipL",
                                             "knee_l=-KneeFlexL", "ankle_l=AnkleL"},
                                            "deg", "frame_time")),
                    Catch::Contains("missing column 'Hip_R' (mapped to hip_r by --column)"));
  // unmapped angles keep hexo's names, so this file needs a full map
  CHECK_THROWS_WITH(readGait(p.string(), nullptr, parseColumnMap({"hip_r=HipR"}, "deg", "frame_time")),
                    Catch::Contains("missing column 'pitch_deg'"));
  CHECK_THROWS_WITH(readGait(p.string(), nullptr, parseColumnMap({}, "deg", "t")), Catch::Contains("no 't' column (seconds) (named by --time-column)"));
  CHECK(g.lumbar.empty());  // no lumbar angle in this file, none mapped: the upper body stays rigid
  // the lumbar angle, mapped with a flipped sign (a lab's trunk flexion), in degrees
  std::vector<std::string> specs{"pitch=Trunk", "hip_r=HipR", "knee_r=-KneeFlexR", "ankle_r=AnkleR", "hip_l=HipL", "knee_l=-KneeFlexL",
                                 "ankle_l=AnkleL", "lumbar=-marker_x"};
  const Gait gl = readGait(p.string(), nullptr, parseColumnMap(specs, "deg", "frame_time"));
  REQUIRE(gl.lumbar.size() == ref.t.size());
  CHECK(gl.lumbar[3] == Approx(-0.5 * std::numbers::pi / 180));
  specs.back() = "lumbar=trunk_flexion";
  CHECK_THROWS_WITH(readGait(p.string(), nullptr, parseColumnMap(specs, "deg", "frame_time")),
                    Catch::Contains("missing column 'trunk_flexion' (mapped to lumbar by --column)"));
  fs::remove(p);

  // bad specs
  CHECK_THROWS_WITH(parseColumnMap({"hipr=HipR"}), Catch::Contains("--column 'hipr=HipR': expected ANGLE=COLUMN"));
  CHECK_THROWS_WITH(parseColumnMap({"hip_r"}), Catch::Contains("expected ANGLE=COLUMN"));
  CHECK_THROWS_WITH(parseColumnMap({"hip_r=-"}), Catch::Contains("expected ANGLE=COLUMN"));
  CHECK_THROWS_WITH(parseColumnMap({"hip_r=A", "hip_r=B"}), Catch::Contains("angle 'hip_r' is mapped twice"));
  CHECK_THROWS_WITH(parseColumnMap({}, "grad"), Catch::Contains("--angle-unit 'grad': expected deg, rad or auto"));
  CHECK(parseColumnMap({}).empty());
  CHECK_FALSE(parseColumnMap({"knee_r=-knee_angle_r"}).empty());
}

TEST_CASE("a column map on an OpenSim file takes its unit from inDegrees and flips a sign", "[inputs][mapping]") {
  std::string text = motHeader("yes");
  for (int k = 0; k < 6; ++k) text += std::to_string(0.1 * k) + "\t1\t20\t-10\t5\t-15\t-30\t2\n";
  const fs::path p = writeTemp("flip.mot", text);
  const Gait plain = readGait(p.string());
  const Gait flipped = readGait(p.string(), nullptr, parseColumnMap({"hip_l=-hip_flexion_l"}));
  CHECK(flipped.angles(3, 4) == Approx(-plain.angles(3, 4)));
  CHECK(flipped.angles(3, 4) == Approx(15 * std::numbers::pi / 180));
  CHECK(flipped.angles(3, 1) == plain.angles(3, 1));
  fs::remove(p);
}
