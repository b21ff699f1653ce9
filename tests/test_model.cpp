// The shipped URDF: loading, the numbers of docs/model.md, straps at rest, and bad input.
#include <hexo/rnea.hpp>
#include <hexo/system.hpp>

#include <catch2/catch.hpp>

#include <fstream>
#include <regex>
#include <sstream>

using namespace hexo;

namespace {
std::string readFile(const std::string& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST_CASE("shipped model: two 7-link systems with the documented masses", "[model]") {
  const System sys = loadSystem(HEXO_TEST_MODEL);
  CHECK(sys.human.nb() == 7);
  CHECK(sys.exo.nb() == 7);
  checkCoordinateLayout(sys.human, sys.human_seg);
  checkCoordinateLayout(sys.exo, sys.exo_seg);
  // Table 2: head 5.9 + trunk 30.0 + 2 arms 3.5 + 2 x (thigh 9.8 + shank 3.1 + foot 0.9)
  CHECK(sys.human.totalMass() == Approx(5.9 + 30.0 + 2 * 3.5 + 2 * (9.8 + 3.1 + 0.9)).epsilon(1e-9));
  // suitX Phoenix: about 12 kg
  CHECK(sys.exo.totalMass() == Approx(12.0).epsilon(1e-9));
  CHECK(sys.human.body(sys.human_seg.thigh_r).inertia.mass == Approx(9.8));
  CHECK(sys.human.body(sys.human_seg.thigh_r).inertia.I_com == Approx(163719.1e-6));
  // thigh centroid 267.0 mm above the knee (docs/model.md): 360.5 - 267.0 = 93.5 mm below the hip
  CHECK(sys.human.body(sys.human_seg.thigh_l).inertia.com.y() == Approx(-0.0935));
  CHECK(sys.human.body(sys.human_seg.shank_r).length == Approx(0.3854));
  for (const Model* m : {&sys.human, &sys.exo})
    for (int i = 0; i < m->nb(); ++i)
      if (i == 3 || i == 6) CHECK(m->body(i).contacts.size() == 2);
  REQUIRE(sys.straps.size() == 4);
  for (const Strap& s : sys.straps) {
    CHECK(s.stiffness == Approx(3000));
    CHECK(s.damping == Approx(50));
  }
}

TEST_CASE("straps: attached at both centroids, no stretch in the standing pose", "[model][straps]") {
  const System sys = loadSystem(HEXO_TEST_MODEL);
  for (const Strap& s : sys.straps) {
    CHECK(s.p_H == sys.human.body(s.human_body).inertia.com);
    CHECK(s.p_E == sys.exo.body(s.exo_body).inertia.com);
    // the rest offset is the centroid difference along the segment in the standing pose
    const Vec2<double> d = s.p_E - s.p_H;  // both frames are aligned when every angle is zero
    CHECK((s.r0_H - d).norm() < 1e-12);
  }
}

namespace {
/// The shipped URDF with one regex substitution applied.
std::string mutated(const std::string& pattern, const std::string& replacement) {
  const std::string xml = readFile(HEXO_TEST_MODEL);
  const std::string out = std::regex_replace(xml, std::regex(pattern), replacement, std::regex_constants::format_first_only);
  REQUIRE(out != xml);
  return out;
}
void requireRejected(const std::string& xml, const std::string& message_part) {
  try {
    loadSystemFromString(xml, "bad.urdf");
    FAIL("accepted a bad model; expected an error containing: " << message_part);
  } catch (const InputError& e) {
    INFO("message: " << e.what());
    CHECK(std::string(e.what()).find(message_part) != std::string::npos);
    CHECK(std::string(e.what()).find("bad.urdf") != std::string::npos);
  }
}
}  // namespace

TEST_CASE("bad models are rejected with a message naming the element", "[model][errors]") {
  SECTION("not XML") { requireRejected("<robot><link", "not well-formed XML"); }
  SECTION("no such file") { CHECK_THROWS_WITH(loadSystem("/nonexistent/x.urdf"), Catch::Contains("cannot open")); }
  SECTION("a device, not a file (it would be read for ever)") {
    CHECK_THROWS_WITH(loadSystem("/dev/zero"), Catch::Contains("/dev/zero: the model file is not a regular file"));
  }
  SECTION("negative mass") {
    requireRejected(mutated(R"(<mass value="9.8"/>)", R"(<mass value="-9.8"/>)"), "mass -9.8 kg");
  }
  SECTION("missing inertial") {
    requireRejected(mutated(R"(<link name="H_shank_r">\s*<inertial>[\s\S]*?</inertial>)", R"(<link name="H_shank_r">)"),
                    "link 'H_shank_r': no <inertial>");
  }
  SECTION("inertia not positive definite") {
    requireRejected(mutated(R"(izz="0.1637191")", R"(izz="-0.1637191")"), "not positive definite");
  }
  SECTION("triangle inequality") {
    requireRejected(mutated(R"(iyy="0.03274382" iyz="0" izz="0.1637191")", R"(iyy="0.03274382" iyz="0" izz="0.9")"),
                    "triangle inequality");
  }
  SECTION("axis out of plane") {
    requireRejected(mutated(R"(<axis xyz="0 0 1"/>\s*<limit)", R"(<axis xyz="0 1 0"/><limit)"), "not perpendicular");
  }
  SECTION("joint origin turned out of plane") {
    requireRejected(mutated(R"(<origin xyz="0 -0.3605 0" rpy="0 0 0"/>)", R"(<origin xyz="0 -0.3605 0" rpy="0.3 0 0"/>)"),
                    "out of the sagittal plane");
  }
  SECTION("strap names a missing link") {
    requireRejected(mutated(R"(human_link="H_shank_l")", R"(human_link="H_calf_l")"), "H_calf_l");
  }
  SECTION("negative strap stiffness") {
    requireRejected(mutated(R"(stiffness="3000")", R"(stiffness="-5")"), "stiffness=\"-5\"");
  }
  SECTION("foot without contact points") {
    requireRejected(mutated(R"(<collision name="H_heel_l">[\s\S]*?</collision>\s*<collision name="H_toe_l">[\s\S]*?</collision>)", ""),
                    "contact points");
  }
  SECTION("a chain that is not 7 links") {
    requireRejected(mutated(R"(<parent link="H_shank_l"/>)", R"(<parent link="H_thigh_l"/>)"), "not one of the 7 segments");
  }
  SECTION("a joint hanging a link from itself (found by fuzzing: urdfdom leaked on it)") {
    requireRejected(mutated(R"(<child link="H_shank_r"/>)", R"(<child link="H_thigh_r"/>)"), "from itself");
  }
  SECTION("a loop of joints") {
    requireRejected(mutated(R"(<parent link="H_upper_body"/>\s*<child link="H_thigh_r"/>)",
                            R"(<parent link="H_foot_r"/><child link="H_thigh_r"/>)"),
                    "loop");
  }
  // finite but absurd quantities (hexo/bounds.hpp, docs/design.md "Errors"): each names the element and the value
  SECTION("a link mass of 1e300") {
    requireRejected(mutated(R"(<mass value="9.8"/>)", R"(<mass value="1e300"/>)"), "link 'H_thigh_r' <inertial>: mass 1e+300 kg; expected");
  }
  SECTION("a link mass of 1e-5 kg") { requireRejected(mutated(R"(<mass value="9.8"/>)", R"(<mass value="0.00001"/>)"), "link 'H_thigh_r' <inertial>: mass 1e-05 kg"); }
  SECTION("an inertia of 1e300") {
    requireRejected(mutated(R"(ixx="[^"]*" ixy="0" ixz="0" iyy="[^"]*" iyz="0" izz="0.1637191")",
                            R"(ixx="1e300" ixy="0" ixz="0" iyy="1e300" iyz="0" izz="1e300")"),
                    "principal moment of 1e+300 kg m^2");
  }
  SECTION("a joint origin of -1e300") {
    requireRejected(mutated(R"(<origin xyz="0 -0.3605 0" rpy="0 0 0"/>)", R"(<origin xyz="0 -1e300 0" rpy="0 0 0"/>)"),
                    "origin xyz=\"0 -1e+300 0\" has a coordinate beyond +-10 m");
  }
  SECTION("a centre of mass 1e6 m away") {
    requireRejected(mutated(R"(<inertial>\s*<origin xyz="0 [^"]*")", R"(<inertial><origin xyz="0 1e6 0")"), "link 'H_upper_body' <inertial>: origin xyz=\"0 1e+06 0\" has a coordinate beyond");
  }
  SECTION("a contact point 1e300 m away") {
    requireRejected(mutated(R"(<origin xyz="-0.05 -0.065 0"/>)", R"(<origin xyz="-1e300 -0.065 0"/>)"), "<collision name=\"H_heel_r\">: origin xyz=\"-1e+300 -0.065 0\"");
  }
  SECTION("a contact sphere of radius 1e300") {
    requireRejected(mutated(R"(<sphere radius="0.005"/>)", R"(<sphere radius="1e300"/>)"), "sphere radius 1e+300 m");
  }
  SECTION("a strap stiffness of 1e300 (the option caps it; so does the model)") {
    requireRejected(mutated(R"(stiffness="3000")", R"(stiffness="1e300")"), "stiffness=\"1e300\" N/m; expected at most 1e+07 N/m");
  }
  SECTION("a strap damping of 1e300") {
    requireRejected(mutated(R"(damping="50")", R"(damping="1e300")"), "damping=\"1e300\" N s/m; expected at most 1e+06");
  }
  SECTION("a strap attachment 1e300 m away") {
    requireRejected(mutated(R"(stiffness="3000")", R"(stiffness="3000" human_point="0 1e300")"), "human_point=\"0 1e300\" has a coordinate beyond");
  }
  SECTION("missing system element") {
    requireRejected(mutated(R"(<hexo:system name="exo"[^>]*/>)", ""), "missing <hexo:system name=\"exo\">");
  }
  SECTION("torso elements that do not fit the upper body") {
    const std::string ok = R"(<hexo:torso link="H_upper_body" mass="20" inertia="1.2" lumbar="0 0.15" com="0 0.3"/></robot>)";
    auto with = [&](const std::string& torso) { return mutated(R"(</robot>)", torso + "</robot>"); };
    CHECK(loadSystemFromString(mutated(R"(</robot>)", ok), "ok.urdf").torso.has_value());
    requireRejected(with(R"(<hexo:torso link="H_thigh_r" mass="20" inertia="1.2" lumbar="0 0.15" com="0 0.3"/>)"),
                    "link must name the human's upper body ('H_upper_body')");
    requireRejected(with(R"(<hexo:torso link="H_upper_body" mass="50" inertia="1.2" lumbar="0 0.15" com="0 0.3"/>)"),
                    "below the upper body's 42.9 kg");
    requireRejected(with(R"(<hexo:torso link="H_upper_body" mass="20" inertia="0" lumbar="0 0.15" com="0 0.3"/>)"), "inertia must be > 0");
    requireRejected(with(R"(<hexo:torso link="H_upper_body" mass="20" inertia="1.2" com="0 0.3"/>)"), "missing attribute 'lumbar'");
    requireRejected(with(R"(<hexo:torso link="H_upper_body" mass="20" inertia="1.2" lumbar="0 0.15" com="0 0.3" lumped_angle="30"/>)"),
                    "lumped_angle=\"30\"; expected an angle in rad");
    requireRejected(mutated(R"(</robot>)", ok.substr(0, ok.size() - 8) + ok), "<hexo:torso>: appears twice");
  }
}

TEST_CASE("the subject model file carries subject01's segments (SOURCE.md, 'Segment parameters')", "[model][subject]") {
  const System sys = loadSystem(HEXO_TEST_SUBJECT_MODEL);
  const Model& h = sys.human;
  CHECK(h.totalMass() == Approx(72.6).margin(1e-3));  // pelvis + torso + 2 x (femur + tibia + foot)
  const Body& thigh = h.body(sys.human_seg.thigh_r);
  const Body& shank = h.body(sys.human_seg.shank_r);
  const Body& foot = h.body(sys.human_seg.foot_r);
  // the torso inside the upper body: OpenSim's, its lumbar joint from the hip axis, lumped at 0
  REQUIRE(sys.torso.has_value());
  CHECK(sys.torso->mass == Approx(33.0685));
  CHECK(sys.torso->I_com == Approx(1.61178));
  CHECK(sys.torso->lumbar.x() == Approx(-0.1032 + 0.0724));
  CHECK(sys.torso->lumbar.y() == Approx(0.0835 + 0.0677));
  CHECK(sys.torso->com.y() == Approx(0.3455));
  CHECK(sys.torso->lumped_angle == 0.0);
  CHECK(thigh.inertia.mass == Approx(8.984));
  CHECK(thigh.inertia.com.y() == Approx(-0.195));
  CHECK(thigh.inertia.I_com == Approx(0.1795));
  CHECK(shank.X_parent_joint.p.x() == Approx(-0.0052));  // the moving knee at full extension
  CHECK(shank.X_parent_joint.p.y() == Approx(-0.4541));
  CHECK(shank.inertia.mass == Approx(3.581));
  CHECK(foot.X_parent_joint.p.y() == Approx(-0.4251));
  CHECK(foot.inertia.mass == Approx(1.5131));
  REQUIRE(foot.contacts.size() == 2);
  for (const ContactPoint& c : foot.contacts) CHECK(c.p_B.y() - c.radius == Approx(-0.095));  // the sole
  // pelvis 11.3752 kg and torso 33.0685 kg lumped, their centres of mass combined about the hip axis
  CHECK(h.body(sys.human_seg.upper_body).inertia.mass == Approx(11.3752 + 33.0685));
  // the exo follows the subject's segment lengths
  CHECK(sys.exo.body(sys.exo_seg.shank_r).X_parent_joint.p.y() == Approx(-0.4541));
  CHECK(sys.straps.size() == 4);
}

TEST_CASE("hostile models: deep nesting is refused before any parser recurses, a long chain loads in linear time", "[model][errors]") {
  // 50 000 nested elements (360 KB) overflowed the stack inside the XML parser (exit 139)
  std::string deep = "<robot name=\"x\">";
  for (int i = 0; i < 50000; ++i) deep += "<a>";
  for (int i = 0; i < 50000; ++i) deep += "</a>";
  requireRejected(deep + "</robot>", "line 1: XML elements nested more than 64 deep");
  // the same depth in attributes, comments and CDATA is no nesting: the shipped model with them loads
  const std::string quoted = mutated(R"(<robot([^>]*)>)", "<robot$1><!-- <a><a><a> --><![CDATA[<b><b>]]>");
  CHECK(loadSystemFromString(quoted, "quoted.urdf").human.nb() == 7);
  // a chain of 10 000 extra links: the loop check walks each link once (it walked every ancestor of
  // every link: 10-15 s). The chain hangs from a foot, which the 7-link model refuses, by name.
  const std::string xml = readFile(HEXO_TEST_MODEL);
  // (built by appending: GCC 12 warns falsely, -Wrestrict, on a chain of string '+')
  auto link = [](std::string& out, const std::string& name, const std::string& parent) {
    out += "<link name=\"";
    out += name;
    out += "\"/><joint name=\"J";
    out += name;
    out += "\" type=\"fixed\"><parent link=\"";
    out += parent;
    out += "\"/><child link=\"";
    out += name;
    out += "\"/></joint>";
  };
  auto named = [](char c, int i) {
    std::string n(1, c);
    n += std::to_string(i);
    return n;
  };
  std::string chain;
  for (int i = 0; i < 10000; ++i) link(chain, named('X', i), i == 0 ? std::string("H_foot_r") : named('X', i - 1));
  std::string long_chain = xml;
  chain += "</robot>";
  long_chain.replace(long_chain.rfind("</robot>"), 8, chain);
  requireRejected(long_chain, "joint 'JX0': hangs link 'X0' from 'H_foot_r'");
  // and a loop at the far end of such a chain is still found
  std::string looped = xml;
  std::string loop_chain;
  for (int i = 0; i < 10000; ++i) link(loop_chain, named('Y', i), named('Y', (i + 9999) % 10000));
  loop_chain += "</robot>";
  looped.replace(looped.rfind("</robot>"), 8, loop_chain);
  requireRejected(looped, "closes a loop through link 'Y");
}
