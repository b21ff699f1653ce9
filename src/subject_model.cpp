#include <hexo/errors.hpp>
#include <hexo/io.hpp>
#include <hexo/subject_model.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace hexo {

namespace {
// ---- Winter (2009) ------------------------------------------------------------------------------
// Fig. 4.1 (after Drillis & Contini 1966): standing heights as fractions of the stature H.
constexpr double kShoulderHeight = 0.818;  // glenohumeral joint (acromion level)
constexpr double kHipHeight = 0.530;       // greater trochanter: the hip joint
constexpr double kKneeHeight = 0.285;
constexpr double kAnkleHeight = 0.039;     // the ankle axis above the sole
constexpr double kFootLength = 0.152;      // heel to toe
// Table 4.1 (after Dempster 1955; the shared data's BSP_DempsterWinter.txt): per segment the mass as
// a fraction of body mass, the centre of mass from the proximal end and the radius of gyration about
// it, both as fractions of the segment's length.
struct Bsp {
  double mass, com_prox, rg_com;
};
constexpr Bsp kHat{0.678, 0.626, 0.496};     // head, arms and trunk, GTR to glenohumeral joint
constexpr Bsp kThigh{0.100, 0.433, 0.323};   // GTR to knee
constexpr Bsp kLeg{0.0465, 0.433, 0.302};    // knee to medial malleolus
constexpr Bsp kFoot{0.0145, 0.50, 0.475};    // lateral malleolus to 2nd metatarsal head
// Not in Winter's figure (choices, docs/model.md): the ankle axis 20 % of the foot's length in front
// of the heel (the shipped model's 50 mm of 257 mm: 19 %; subject01's 50 of 220: 23 %), and the 2nd
// metatarsal head on the sole 75 % of the foot's length from the heel (the ball of the foot).
constexpr double kHeelBehindAnkle = 0.20;  // of the foot's length
constexpr double kMetatarsalHead = 0.75;   // of the foot's length, from the heel

std::string f7(double x) {  // Python's f"{x:.7g}" (models/make_human_exo.py)
  char b[40];
  std::snprintf(b, sizeof b, "%.7g", x);
  return b;
}

// ---- the exoskeleton: about 12 kg (suitX Phoenix), the wearer's segment lengths ------------------
constexpr double kStrapK = 3000.0;  // N/m, Schiebl et al. 2025 (Sensors 25:4605): 2.1-4.5 N/mm
constexpr double kStrapC = 50.0;    // N s/m, a choice: damping ratio about 0.5 for the exo shank on one strap
constexpr double kContactRadius = 0.005;

SubjectSegments exoSegments(const SubjectSegments& h) {
  const double lth = h.thigh.length, lsh = h.shank.length, lf = h.foot.length;
  auto rod = [](double m, double l) { return m * l * l / 12.0; };
  SubjectSegments e;
  // hip frame, backpack with battery and two hip actuators
  e.upper_body.mass = 5.2, e.upper_body.com = {-0.08, 0.10}, e.upper_body.I = 0.12, e.upper_body.length = 0.45;
  // thigh tube with the knee module at its lower end
  e.thigh.mass = 2.1, e.thigh.com = {0.0, -0.55 * lth}, e.thigh.I = rod(2.1, lth), e.thigh.length = lth, e.thigh.distal = h.thigh.distal;
  e.shank.mass = 0.9, e.shank.com = {0.0, -0.40 * lsh}, e.shank.I = rod(0.9, lsh), e.shank.length = lsh, e.shank.distal = h.shank.distal;
  // foot plate under the shoe
  e.foot.mass = 0.4, e.foot.com = {0.05, -0.065}, e.foot.I = rod(0.4, lf), e.foot.length = lf;
  e.foot.heel = h.foot.heel, e.foot.toe = h.foot.toe;
  return e;
}

enum class Shape { LongY, LongX, Body };

std::string inertial(const SubjectSegment& s, Shape shape) {
  // ixx/iyy are not used by the planar engine; chosen physical for the segment's shape
  const double I = s.I;
  const double ixx = shape == Shape::LongX ? 0.25 * I : I;
  const double iyy = shape == Shape::LongY ? 0.2 * I : shape == Shape::LongX ? I : 0.3 * I;
  return "    <inertial>\n      <origin xyz=\"" + f7(s.com.x()) + " " + f7(s.com.y()) + " 0\" rpy=\"0 0 0\"/>\n      <mass value=\"" +
         f7(s.mass) + "\"/>\n      <inertia ixx=\"" + f7(ixx) + "\" ixy=\"0\" ixz=\"0\" iyy=\"" + f7(iyy) + "\" iyz=\"0\" izz=\"" + f7(I) +
         "\"/>\n    </inertial>\n";
}

std::string visual(Vec2<double> p0, Vec2<double> p1, double radius) {
  const double L = std::hypot(p1.x() - p0.x(), p1.y() - p0.y());
  const double ang = std::atan2(p1.y() - p0.y(), p1.x() - p0.x());
  // a cylinder along the segment (URDF cylinders lie along z: rotate z onto the segment)
  return "    <visual>\n      <origin xyz=\"" + f7((p0.x() + p1.x()) / 2) + " " + f7((p0.y() + p1.y()) / 2) + " 0\" rpy=\"" + f7(-M_PI / 2) +
         " 0 " + f7(ang - M_PI / 2) + "\"/>\n      <geometry><cylinder radius=\"" + f7(radius) + "\" length=\"" + f7(L) +
         "\"/></geometry>\n    </visual>\n";
}

void write(const std::string& P, const SubjectSegments& s, double lateral_hip, std::string& out, double radius) {
  const SubjectSegment &ub = s.upper_body, &th = s.thigh, &sh = s.shank, &ft = s.foot;
  out += "  <link name=\"" + P + "_upper_body\">\n" + inertial(ub, Shape::Body) + visual({0, 0}, {0, ub.length}, radius * 2.5) + "  </link>\n";
  out += "  <joint name=\"" + P + "_base\" type=\"planar\">\n    <parent link=\"ground\"/>\n    <child link=\"" + P +
         "_upper_body\"/>\n    <axis xyz=\"0 0 1\"/>\n  </joint>\n";
  for (const auto& [side, z] : {std::pair<std::string, double>{"r", lateral_hip}, {"l", -lateral_hip}}) {
    out += "  <link name=\"" + P + "_thigh_" + side + "\">\n" + inertial(th, Shape::LongY) + visual({0, 0}, th.distal, radius) + "  </link>\n";
    out += "  <link name=\"" + P + "_shank_" + side + "\">\n" + inertial(sh, Shape::LongY) + visual({0, 0}, sh.distal, radius * 0.8) + "  </link>\n";
    std::string coll;
    for (const auto& [name, pt] : {std::pair<std::string, Vec2<double>>{"heel", ft.heel}, {"toe", ft.toe}})
      coll += "    <collision name=\"" + P + "_" + name + "_" + side + "\">\n      <origin xyz=\"" + f7(pt.x()) + " " + f7(pt.y() + kContactRadius) +
              " 0\"/>\n      <geometry><sphere radius=\"" + f7(kContactRadius) + "\"/></geometry>\n    </collision>\n";
    out += "  <link name=\"" + P + "_foot_" + side + "\">\n" + inertial(ft, Shape::LongX) + visual(ft.heel, ft.toe, radius * 0.6) + coll + "  </link>\n";
    struct J {
      const char *name, *parent, *child;
      double x, y, z;
    };
    const J joints[] = {{"hip", "upper_body", "thigh", 0, 0, z},
                        {"knee", "thigh", "shank", th.distal.x(), th.distal.y(), 0},
                        {"ankle", "shank", "foot", sh.distal.x(), sh.distal.y(), 0}};
    for (const J& j : joints) {
      const std::string parent = std::string(j.parent) == "upper_body" ? P + "_upper_body" : P + "_" + j.parent + "_" + side;
      out += "  <joint name=\"" + P + "_" + j.name + "_" + side + "\" type=\"revolute\">\n    <parent link=\"" + parent + "\"/>\n    <child link=\"" + P +
             "_" + j.child + "_" + side + "\"/>\n    <origin xyz=\"" + f7(j.x) + " " + f7(j.y) + " " + f7(j.z) +
             "\" rpy=\"0 0 0\"/>\n    <axis xyz=\"0 0 1\"/>\n    <limit lower=\"-2.5\" upper=\"2.5\" effort=\"1000\" velocity=\"30\"/>\n  </joint>\n";
    }
  }
}
}  // namespace

SubjectSegments winterSegments(double H, double M) {
  if (!(std::isfinite(H) && H >= kMinSubjectHeight && H <= kMaxSubjectHeight))
    throw InputError("--height " + fmt(H) + ": expected a stature in m within [" + fmt(kMinSubjectHeight) + ", " + fmt(kMaxSubjectHeight) + "]");
  if (!(std::isfinite(M) && M >= kMinSubjectMass && M <= kMaxSubjectMass))
    throw InputError("--mass " + fmt(M) + ": expected a body mass in kg within [" + fmt(kMinSubjectMass) + ", " + fmt(kMaxSubjectMass) + "]");
  SubjectSegments s;
  s.name = "Winter (2009) for " + fmt(H) + " m, " + fmt(M) + " kg";
  // segment lengths: differences of Fig. 4.1's standing heights
  const double l_hat = (kShoulderHeight - kHipHeight) * H;  // 0.288 H
  const double l_th = (kHipHeight - kKneeHeight) * H;       // 0.245 H
  const double l_sh = (kKneeHeight - kAnkleHeight) * H;     // 0.246 H
  const double l_f = kFootLength * H;
  const double h_a = kAnkleHeight * H;
  // a segment of length l along the unit vector u from its proximal end: m = f_m M,
  // c = f_c l u, I_c = m (f_rg l)^2 (Winter 2009, eq. 4.6: I = m rho^2)
  auto segment = [M](const Bsp& b, double l, Vec2<double> u) {
    SubjectSegment g;
    g.mass = b.mass * M;
    g.com = b.com_prox * l * u;
    g.I = g.mass * (b.rg_com * l) * (b.rg_com * l);
    g.length = l;
    return g;
  };
  s.upper_body = segment(kHat, l_hat, {0, 1});
  s.upper_body.length = (1 - kHipHeight) * H;  // drawn from the hip axis to the vertex
  s.thigh = segment(kThigh, l_th, {0, -1});
  s.thigh.distal = {0, -l_th};
  s.shank = segment(kLeg, l_sh, {0, -1});
  s.shank.distal = {0, -l_sh};
  // foot: frame on the ankle; the sole h_a below it; the segment from the ankle to the metatarsal head
  const Vec2<double> heel(-kHeelBehindAnkle * l_f, -h_a), toe((1 - kHeelBehindAnkle) * l_f, -h_a);
  const Vec2<double> mt((kMetatarsalHead - kHeelBehindAnkle) * l_f, -h_a);
  s.foot = segment(kFoot, mt.norm(), mt.normalized());
  s.foot.heel = heel, s.foot.toe = toe, s.foot.length = toe.x() - heel.x();
  return s;
}

std::string humanExoUrdf(const SubjectSegments& h, const std::string& comment) {
  const SubjectSegments e = exoSegments(h);
  std::string out = "<?xml version=\"1.0\"?>\n<!-- " + comment + " -->\n" +
                    "<!-- Frames: x forward, y up, z to the right; joints turn about +z; SI units. -->\n"
                    "<robot name=\"human_exo\" xmlns:hexo=\"urn:hexo:urdf-extensions\">\n  <link name=\"ground\"/>\n";
  write("H", h, 0.09, out, 0.05);
  write("E", e, 0.16, out, 0.02);
  for (const auto& [P, name] : {std::pair<std::string, std::string>{"H", "human"}, {"E", "exo"}})
    out += "  <hexo:system name=\"" + name + "\" upper_body=\"" + P + "_upper_body\" thigh_r=\"" + P + "_thigh_r\" shank_r=\"" + P + "_shank_r\" foot_r=\"" +
           P + "_foot_r\" thigh_l=\"" + P + "_thigh_l\" shank_l=\"" + P + "_shank_l\" foot_l=\"" + P + "_foot_l\"/>\n";
  // the paper's four straps (eqs. 16-26), attached at both segments' centroids
  for (const auto& [seg, side] : {std::pair<std::string, std::string>{"shank", "l"}, {"thigh", "l"}, {"thigh", "r"}, {"shank", "r"}})
    out += "  <hexo:strap name=\"strap_" + seg + "_" + side + "\" human_link=\"H_" + seg + "_" + side + "\" exo_link=\"E_" + seg + "_" + side +
           "\" stiffness=\"" + f7(kStrapK) + "\" damping=\"" + f7(kStrapC) + "\"/>\n";
  if (h.torso) {
    const Torso& t = *h.torso;
    out += "  <hexo:torso link=\"H_upper_body\" mass=\"" + f7(t.mass) + "\" inertia=\"" + f7(t.I_com) + "\" lumbar=\"" + f7(t.lumbar.x()) + " " +
           f7(t.lumbar.y()) + "\" com=\"" + f7(t.com.x()) + " " + f7(t.com.y()) + "\" lumped_angle=\"" + f7(t.lumped_angle) + "\"/>\n";
  }
  if (h.pelvis_to_hip)
    out += "  <hexo:pelvis link=\"H_upper_body\" hip=\"" + f7(h.pelvis_to_hip->x()) + " " + f7(h.pelvis_to_hip->y()) + "\"/>\n";
  out += "</robot>\n";
  return out;
}

SubjectSegments withTorsoShift(const SubjectSegments& s, double shift) {
  SubjectSegments out = s;
  SubjectSegment& U = out.upper_body;
  // the part that moves, its mass m, its centre c in U's frame and its move delta there
  double m = U.mass;
  Vec2<double> c = U.com, delta(shift, 0.0);
  if (s.torso) {
    const Torso& T = *s.torso;
    const Transform2<double> R = Transform2<double>::fromAngle(T.lumped_angle);
    m = T.mass;
    c = T.lumbar + R.rotate(T.com);
    delta = R.rotate(Vec2<double>(shift, 0.0));
    out.torso->com.x() += shift;
  }
  // the upper body's first moment and its inertia about the hip axis (U's origin) change by the
  // moved part's:  I_O' = I_O + m (|c + delta|^2 - |c|^2),  com' = com + m delta / m_U
  const double I_O = U.I + U.mass * U.com.squaredNorm();
  const double I_O_new = I_O + m * ((c + delta).squaredNorm() - c.squaredNorm());
  U.com += m / U.mass * delta;
  U.I = I_O_new - U.mass * U.com.squaredNorm();
  return out;
}

TorsoShift torsoShiftForResiduals(const SubjectSegments& s, const GaitKinematics& kin, const MeasuredReactions& grf, size_t first,
                                  size_t last) {
  if (!(first <= last && last < kin.t.size() && grf.size() == kin.t.size()))
    throw InputError("residual reduction: samples " + std::to_string(first) + "-" + std::to_string(last) + " of a recording of " +
                     std::to_string(kin.t.size()) + " (force plates at " + std::to_string(grf.size()) + ")");
  IdOptions io;
  io.straps = false;                             // the plates carry the wearer alone, as in OpenSim's inverse dynamics
  io.horizontal = HorizontalSplit::Share;        // no pivot point to estimate: the wearer's feet take the plates' reactions
  // the residual pitch moment of each sample in [first, last] with the torso moved by d
  auto residuals = [&](double d) {
    const System sys = loadSystemFromString(humanExoUrdf(withTorsoShift(s, d), "residual reduction"), s.name + " (torso moved)");
    const IdResult r = inverseDynamics(sys, kin, io, &grf);
    Eigen::VectorXd m(static_cast<Eigen::Index>(last - first + 1));
    for (size_t k = first; k <= last; ++k) m[static_cast<Eigen::Index>(k - first)] = r.samples[k].residual_h[2];
    return m;
  };
  const Eigen::VectorXd m0 = residuals(0.0);
  constexpr double h = 0.01;  // m: the slope's step (the moment is linear in d but for the torso's own inertial terms)
  const Eigen::VectorXd slope = (residuals(h) - m0) / h;
  const double ss = slope.squaredNorm();
  if (!(ss > 0)) throw InputError("residual reduction: the torso's centre of mass does not move the residual moment");
  double d = -slope.dot(m0) / ss;
  if (std::abs(d) <= kMaxTorsoShift) d -= slope.dot(residuals(d)) / ss;  // one more step, at the new d
  if (!(std::abs(d) <= kMaxTorsoShift))
    throw InputError("residual reduction: the force plates' residual moment would need the torso's centre of mass moved " +
                     fmt(std::round(d * 1000) / 1000) + " m (at most " + fmt(kMaxTorsoShift) +
                     " m): the recording, the force plates and the model do not belong together");
  const Eigen::VectorXd m1 = residuals(d);
  const double n = static_cast<double>(m0.size());
  TorsoShift out;
  out.shift = d;
  out.samples = static_cast<size_t>(m0.size());
  out.mean_before = m0.mean(), out.mean_after = m1.mean();
  out.rms_before = std::sqrt(m0.squaredNorm() / n), out.rms_after = std::sqrt(m1.squaredNorm() / n);
  return out;
}

}  // namespace hexo
