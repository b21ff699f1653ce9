// A subject's model from stature and body mass (hexo::winterSegments, hexo::humanExoUrdf), written
// as a URDF and loaded back by the loader that hexo id uses. Expected values are Winter's (2009)
// numbers typed from the book's Fig. 4.1 (standing heights as fractions of the stature H) and
// Table 4.1 (as in the shared data's winter2009_tableA1/BSP_DempsterWinter.txt), never read from
// the code under test.
#include <hexo/errors.hpp>
#include <hexo/rnea.hpp>
#include <hexo/subject_model.hpp>
#include <hexo/system.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

using namespace hexo;

namespace {
constexpr double H = 1.80, M = 75.0;
System winterSystem(double h = H, double m = M) { return loadSystemFromString(humanExoUrdf(winterSegments(h, m), "test"), "winter.urdf"); }
}  // namespace

TEST_CASE("subject model from height and mass: Winter's (2009) fractions", "[subject_model]") {
  const System sys = winterSystem();
  const Model& h = sys.human;
  const Segments& s = sys.human_seg;
  const auto& ub = h.body(s.upper_body);
  const auto& th = h.body(s.thigh_r);
  const auto& sh = h.body(s.shank_r);
  const auto& ft = h.body(s.foot_r);

  // total mass: HAT 0.678 + 2 x (thigh 0.100 + leg 0.0465 + foot 0.0145) = 1.000 of M
  CHECK(h.totalMass() == Approx(M).epsilon(1e-12));
  CHECK(ub.inertia.mass == Approx(0.678 * 75.0).epsilon(1e-12));
  CHECK(th.inertia.mass == Approx(0.100 * 75.0).epsilon(1e-12));
  CHECK(sh.inertia.mass == Approx(0.0465 * 75.0).epsilon(1e-12));
  CHECK(ft.inertia.mass == Approx(0.0145 * 75.0).epsilon(1e-12));
  CHECK(h.body(s.thigh_l).inertia.mass == th.inertia.mass);

  // lengths: thigh = hip (greater trochanter) 0.530 H - knee 0.285 H = 0.245 H; leg = knee 0.285 H -
  // ankle 0.039 H = 0.246 H; the knee and ankle joints sit that far below the hip and the knee
  CHECK(sh.X_parent_joint.p.x() == Approx(0).margin(1e-12));
  CHECK(sh.X_parent_joint.p.y() == Approx(-0.245 * 1.80).epsilon(1e-6));
  CHECK(ft.X_parent_joint.p.y() == Approx(-0.246 * 1.80).epsilon(1e-6));
  // the sole 0.039 H below the ankle, the foot 0.152 H from heel to toe
  REQUIRE(ft.contacts.size() == 2);
  const ContactPoint& heel = ft.contacts[0].p_B.x() < ft.contacts[1].p_B.x() ? ft.contacts[0] : ft.contacts[1];
  const ContactPoint& toe = &heel == &ft.contacts[0] ? ft.contacts[1] : ft.contacts[0];
  CHECK(heel.p_B.y() - heel.radius == Approx(-0.039 * 1.80).epsilon(1e-6));
  CHECK(toe.p_B.y() - toe.radius == Approx(-0.039 * 1.80).epsilon(1e-6));
  CHECK(toe.p_B.x() - heel.p_B.x() == Approx(0.152 * 1.80).epsilon(1e-6));
  // standing, the hip axis is 0.530 H above the ground
  CHECK(-(sh.X_parent_joint.p.y() + ft.X_parent_joint.p.y() + heel.p_B.y() - heel.radius) == Approx(0.530 * 1.80).epsilon(1e-6));

  // centres of mass from the proximal end: thigh 0.433, leg 0.433 of the length; HAT 0.626 of the
  // hip-to-shoulder length (0.818 H - 0.530 H = 0.288 H) above the hip axis
  CHECK(th.inertia.com.y() == Approx(-0.433 * 0.245 * 1.80).epsilon(1e-6));
  CHECK(sh.inertia.com.y() == Approx(-0.433 * 0.246 * 1.80).epsilon(1e-6));
  CHECK(ub.inertia.com.y() == Approx(0.626 * 0.288 * 1.80).epsilon(1e-6));
  CHECK(ub.inertia.com.x() == Approx(0).margin(1e-12));
  // radii of gyration about the centre of mass: thigh 0.323, leg 0.302, HAT 0.496 of the length
  CHECK(th.inertia.I_com == Approx(0.100 * 75.0 * std::pow(0.323 * 0.245 * 1.80, 2)).epsilon(1e-6));
  CHECK(sh.inertia.I_com == Approx(0.0465 * 75.0 * std::pow(0.302 * 0.246 * 1.80, 2)).epsilon(1e-6));
  CHECK(ub.inertia.I_com == Approx(0.678 * 75.0 * std::pow(0.496 * 0.288 * 1.80, 2)).epsilon(1e-6));
  // foot (lateral malleolus to 2nd metatarsal head; the head placed on the sole at 75 % of the foot's
  // length from the heel, the ankle at 20 %: docs/model.md): centre of mass half way, Rg 0.475
  const double mx = (0.75 - 0.20) * 0.152 * 1.80, my = -0.039 * 1.80, lf = std::hypot(mx, my);
  CHECK(ft.inertia.com.x() == Approx(0.5 * mx).epsilon(1e-6));
  CHECK(ft.inertia.com.y() == Approx(0.5 * my).epsilon(1e-6));
  CHECK(ft.inertia.I_com == Approx(0.0145 * 75.0 * std::pow(0.475 * lf, 2)).epsilon(1e-6));

  // the exo is sized to fit: its joints on the wearer's, its masses its own (12 kg)
  CHECK(sys.exo.totalMass() == Approx(12.0).epsilon(1e-12));
  CHECK(sys.exo.body(sys.exo_seg.shank_r).X_parent_joint.p.y() == Approx(-0.245 * 1.80).epsilon(1e-6));
  CHECK(sys.exo.body(sys.exo_seg.foot_r).X_parent_joint.p.y() == Approx(-0.246 * 1.80).epsilon(1e-6));
  CHECK(sys.straps.size() == 4);
  CHECK_FALSE(sys.pelvis_to_hip);  // a model from height and mass does not know a recording's pelvis
  CHECK_FALSE(sys.torso);

  // scaling: twice the mass, twice every segment's mass; lengths follow the stature only
  const System heavy = winterSystem(H, 2 * M), tall = winterSystem(2 * 0.9, M);
  CHECK(heavy.human.body(s.thigh_r).inertia.mass == Approx(2 * th.inertia.mass));
  CHECK(heavy.human.body(s.shank_r).X_parent_joint.p.y() == Approx(sh.X_parent_joint.p.y()));
  const System small = winterSystem(1.50, M);
  CHECK(small.human.body(s.shank_r).X_parent_joint.p.y() == Approx(-0.245 * 1.50).epsilon(1e-6));
}

TEST_CASE("subject model: stature and mass outside human ranges are refused, named", "[subject_model]") {
  auto msg = [](double h, double m) {
    try {
      winterSegments(h, m);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  CHECK(msg(0.5, 70).find("--height 0.5") != std::string::npos);
  CHECK(msg(2.8, 70).find("--height 2.8") != std::string::npos);
  CHECK(msg(NAN, 70).find("--height") != std::string::npos);
  CHECK(msg(1.8, 10).find("--mass 10") != std::string::npos);
  CHECK(msg(1.8, 400).find("--mass 400") != std::string::npos);
  CHECK(msg(1.8, INFINITY).find("--mass") != std::string::npos);
  CHECK(msg(1.0, 25) == "accepted");
  CHECK(msg(2.5, 300) == "accepted");
}

TEST_CASE("subject model: <hexo:pelvis> carries the hip axis in the recordings' pelvis frame", "[subject_model]") {
  SubjectSegments w = winterSegments(H, M);
  w.pelvis_to_hip = Vec2<double>(-0.07, -0.065);
  const std::string urdf = humanExoUrdf(w, "test");
  const System sys = loadSystemFromString(urdf, "p.urdf");
  REQUIRE(sys.pelvis_to_hip);
  CHECK(sys.pelvis_to_hip->x() == -0.07);
  CHECK(sys.pelvis_to_hip->y() == -0.065);
  auto fails = [&](const std::string& from, const std::string& to, const std::string& expect) {
    std::string bad = urdf;
    bad.replace(bad.find(from), from.size(), to);
    try {
      loadSystemFromString(bad, "bad.urdf");
    } catch (const InputError& e) {
      return std::string(e.what()).find(expect) != std::string::npos && std::string(e.what()).find("<hexo:pelvis>") != std::string::npos;
    }
    return false;
  };
  CHECK(fails("<hexo:pelvis link=\"H_upper_body\"", "<hexo:pelvis link=\"H_thigh_r\"", "upper body"));
  CHECK(fails("hip=\"-0.07 -0.065\"", "hip=\"-0.07\"", "hip"));
  CHECK(fails("hip=\"-0.07 -0.065\"", "hip=\"-3 0\"", "within 1 m"));
  CHECK(fails("hip=\"-0.07 -0.065\"", "hup=\"-0.07 -0.065\"", "missing attribute 'hip'"));
  CHECK(fails("</robot>", "<hexo:pelvis link=\"H_upper_body\" hip=\"0 0\"/></robot>", "twice"));
}

TEST_CASE("subject model: the torso's centre of mass moved forward moves the body's weight and inertia as a torso moved would", "[subject_model]") {
  // the oracle: the recursion on the two models' URDFs (writer, loader, rnea), not withTorsoShift's own sums
  SubjectSegments w = winterSegments(H, M);
  Torso T;
  T.mass = 30.0, T.I_com = 1.2, T.lumbar = Vec2<double>(0.0, 0.1), T.com = Vec2<double>(0.01, 0.3), T.lumped_angle = 0.2;
  w.torso = T;
  constexpr double d = 0.03, g = 9.81;
  const SubjectSegments moved = withTorsoShift(w, d);
  const System a = loadSystemFromString(humanExoUrdf(w, "test"), "a.urdf"), b = loadSystemFromString(humanExoUrdf(moved, "test"), "b.urdf");
  REQUIRE(b.torso);
  CHECK(b.torso->com.x() == Approx(T.com.x() + d).margin(1e-7));  // the URDF's 7 digits
  CHECK(b.human.totalMass() == Approx(a.human.totalMass()).epsilon(1e-9));
  Workspace<double> wa(a.human), wb(b.human);
  VecX<double> q = VecX<double>::Zero(kNumCoords), z = VecX<double>::Zero(kNumCoords), acc = VecX<double>::Zero(kNumCoords);
  q[kPitch] = 0.1, q[kHipR] = 0.3, q[kKneeR] = -0.4, q[kHipL] = -0.2, q[kAnkleL] = 0.1;
  // standing still: the pitch moment that holds the body changes by the torso's weight times its
  // forward move, m_T g d cos(pitch + lumped angle); the vertical force not at all
  const VecX<double> ta = rnea<double>(a.human, wa, q, z, z), tb = rnea<double>(b.human, wb, q, z, z);
  CHECK(tb[kPitch] - ta[kPitch] == Approx(T.mass * g * d * std::cos(q[kPitch] + T.lumped_angle)).epsilon(1e-5));
  CHECK(tb[kBaseY] == Approx(ta[kBaseY]).epsilon(1e-9));
  // the whole body turned about the hip axis: its inertia there grows by the torso's point mass moved,
  // m_T (|c + delta|^2 - |c|^2), c the torso's centre in the upper body's frame
  acc[kPitch] = 1.0;
  const double Ma = rnea<double>(a.human, wa, q, z, acc)[kPitch] - ta[kPitch], Mb = rnea<double>(b.human, wb, q, z, acc)[kPitch] - tb[kPitch];
  const Transform2<double> R = Transform2<double>::fromAngle(T.lumped_angle);
  const Vec2<double> c = T.lumbar + R.rotate(T.com), delta = R.rotate(Vec2<double>(d, 0));
  CHECK(Mb - Ma == Approx(T.mass * ((c + delta).squaredNorm() - c.squaredNorm())).epsilon(1e-4));
  // without a torso the whole upper body moves
  SubjectSegments plain = winterSegments(H, M);
  const SubjectSegments plain_moved = withTorsoShift(plain, d);
  CHECK(plain_moved.upper_body.com.x() == Approx(plain.upper_body.com.x() + d));
  CHECK(plain_moved.upper_body.I == Approx(plain.upper_body.I));
}
