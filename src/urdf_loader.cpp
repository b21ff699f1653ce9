// URDF -> System: urdfdom for the standard elements, TinyXML for hexo's extension
// elements (<hexo:system>, <hexo:strap>), which urdfdom ignores. Every check that urdfdom
// does not make (it accepts negative masses, links without names, inertials without
// inertia, ...) is made here, once, so the recursions need no checks.
#include <hexo/bounds.hpp>
#include <hexo/rnea.hpp>
#include <hexo/io.hpp>
#include <hexo/system.hpp>

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace hexo {

namespace {

struct Ctx {
  std::string file;
  [[noreturn]] void fail(const std::string& element, const std::string& what) const {
    throw InputError(file + ": " + element + ": " + what);
  }
};

std::string num(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

/// Each strap's rest offset, the attachment points' displacement in the standing pose in the human
/// segment's frame (as the loader takes it): a standing wearer loads no strap.
void restOffsets(System& s) {
  Workspace<double> wh(s.human), we(s.exo);
  const VecX<double> zh = VecX<double>::Zero(s.human.nv()), ze = VecX<double>::Zero(s.exo.nv());
  forwardKinematics<double>(s.human, wh, zh, zh, zh);
  forwardKinematics<double>(s.exo, we, ze, ze, ze);
  for (Strap& st : s.straps) {
    const Vec2<double> d_W = pointPosition(we, st.exo_body, st.p_E) - pointPosition(wh, st.human_body, st.p_H);
    st.r0_H = wh.X_W[static_cast<size_t>(st.human_body)].rotateInv(d_W);
  }
}

/// The shortest thigh or shank a model may have (m): a joint origin left at its parent's is a mistake.
constexpr double kMinSegmentLength = 0.05;

/// A position read from the model (an origin, a centre of mass, a contact point): finite and
/// within bounds::kMaxLength of its frame's origin in every coordinate.
void checkPosition(const urdf::Vector3& p, const Ctx& ctx, const std::string& element, const std::string& what) {
  for (const double v : {p.x, p.y, p.z})
    if (!(std::abs(v) <= bounds::kMaxLength))
      ctx.fail(element, what + " xyz=\"" + num(p.x) + " " + num(p.y) + " " + num(p.z) + "\" has a coordinate beyond +-" +
                            num(bounds::kMaxLength) + " m; expected a segment's dimensions");
}

/// Rotation of a URDF pose, required to be about z only; returns the angle.
double planarYaw(const urdf::Pose& pose, const Ctx& ctx, const std::string& element) {
  double r, p, y;
  pose.rotation.getRPY(r, p, y);
  if (std::abs(r) > 1e-9 || std::abs(p) > 1e-9)
    ctx.fail(element, "origin rpy=\"" + num(r) + " " + num(p) + " " + num(y) +
                          "\" turns out of the sagittal plane; expected roll = pitch = 0");
  return y;
}

Inertia2 readInertial(const urdf::Link& link, const Ctx& ctx) {
  const std::string el = "link '" + link.name + "' <inertial>";
  if (!link.inertial) ctx.fail("link '" + link.name + "'", "no <inertial>: every segment needs mass, centre of mass and inertia");
  const urdf::Inertial& in = *link.inertial;
  if (!(std::isfinite(in.mass) && in.mass > 0)) ctx.fail(el, "mass " + num(in.mass) + " kg; expected a finite mass > 0");
  if (!(in.mass >= bounds::kMinLinkMass && in.mass <= bounds::kMaxLinkMass))
    ctx.fail(el, "mass " + num(in.mass) + " kg; expected a segment's mass, " + num(bounds::kMinLinkMass) + " to " +
                     num(bounds::kMaxLinkMass) + " kg");
  planarYaw(in.origin, ctx, el);
  checkPosition(in.origin.position, ctx, el, "origin");
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!I.allFinite()) ctx.fail(el, "inertia has a non-finite entry");
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
  if (ev.minCoeff() <= 0)
    ctx.fail(el, "inertia is not positive definite (smallest principal moment " + num(ev.minCoeff()) +
                     " kg m^2); expected ixx, iyy, izz > 0 and a positive-definite tensor");
  if (ev.maxCoeff() > bounds::kMaxInertia)
    ctx.fail(el, "inertia has a principal moment of " + num(ev.maxCoeff()) + " kg m^2; expected at most " + num(bounds::kMaxInertia) + " kg m^2");
  if (!(in.izz >= bounds::kMinInertia))
    ctx.fail(el, "izz=\"" + num(in.izz) + "\" kg m^2; expected at least " + num(bounds::kMinInertia) + " kg m^2 (the sagittal moment the model turns about)");
  const double tol = 1e-9 * ev.sum();
  if (ev[0] + ev[1] < ev[2] - tol)
    ctx.fail(el, "principal moments " + num(ev[0]) + ", " + num(ev[1]) + ", " + num(ev[2]) +
                     " violate the triangle inequality (each must be <= the sum of the other two)");
  Inertia2 out;
  out.mass = in.mass;
  out.com = Vec2<double>(in.origin.position.x, in.origin.position.y);
  // izz about the centre of mass; a rotation of the inertial frame about z leaves it unchanged
  out.I_com = in.izz;
  return out;
}

Vec2<double> parsePoint(const std::string& text, const Ctx& ctx, const std::string& element, const std::string& attr) {
  std::istringstream is(text);
  double x, y;
  if (!(is >> x >> y) || !std::isfinite(x) || !std::isfinite(y) || (is >> std::ws, !is.eof()))
    ctx.fail(element, attr + "=\"" + text + "\"; expected two numbers \"x y\" in metres (body frame)");
  if (!(std::abs(x) <= bounds::kMaxLength && std::abs(y) <= bounds::kMaxLength))
    ctx.fail(element, attr + "=\"" + text + "\" has a coordinate beyond +-" + num(bounds::kMaxLength) + " m; expected a point on the segment");
  return {x, y};
}

/// A number in [0, max] (unit: for the message).
double parseNonNegative(const TiXmlElement* e, const char* attr, const Ctx& ctx, const std::string& element, bool required,
                        double fallback, double max, const char* unit) {
  const char* t = e->Attribute(attr);
  if (!t) {
    if (required) ctx.fail(element, std::string("missing attribute '") + attr + "'");
    return fallback;
  }
  char* end = nullptr;
  const double v = std::strtod(t, &end);
  if (end == t || *end != '\0' || !std::isfinite(v) || v < 0)
    ctx.fail(element, std::string(attr) + "=\"" + t + "\"; expected a finite number >= 0");
  if (v > max) ctx.fail(element, std::string(attr) + "=\"" + t + "\" " + unit + "; expected at most " + num(max) + " " + unit);
  return v;
}

/// The nesting depth and the number of elements of an XML text, counted without recursion so that
/// a hostile file cannot exhaust the stack here: the XML parsers (TinyXML, and urdfdom's) recurse
/// once per nesting level, and 50 000 nested elements overflowed the stack. Comments, CDATA,
/// processing instructions and declarations are skipped; quoted attribute values may hold '>'.
/// Fails (InputError) beyond bounds::kMaxXmlDepth or bounds::kMaxXmlElements; malformed text is
/// left to the parser.
/// The URDF attributes that hold numbers (a mass, an inertia, an origin, an axis, a sphere's radius,
/// a joint's limits): every space-separated token a whole number text. urdfdom reads "9.8kg" as 0
/// (and then the message said "mass 0 kg"); here the message quotes what the file says.
void checkNumericAttributes(const TiXmlElement* robot, const Ctx& ctx) {
  static const std::map<std::string, std::vector<const char*>> numeric = {
      {"mass", {"value"}}, {"inertia", {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}}, {"origin", {"xyz", "rpy"}},
      {"axis", {"xyz"}},   {"sphere", {"radius"}},                                  {"limit", {"lower", "upper", "effort", "velocity"}}};
  auto walk = [&](auto& self, const TiXmlElement* e, const std::string& where) -> void {
    for (const TiXmlElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string tag = c->Value();
      const char* name = c->Attribute("name");
      const std::string here = (tag == "link" || tag == "joint") && name ? tag + " '" + name + "'" : where;
      if (const auto it = numeric.find(tag); it != numeric.end())
        for (const char* attr : it->second) {
          const char* v = c->Attribute(attr);
          if (!v) continue;
          std::istringstream in(v);
          for (std::string tok; in >> tok;) {
            char* end = nullptr;
            std::strtod(tok.c_str(), &end);
            if (tok.empty() || *end != '\0')
              ctx.fail(here + " <" + tag + ">", std::string(attr) + "=\"" + v + "\": '" + tok + "' is not a number" +
                                                  (tag == "mass" ? " (in kg, without a unit)" : tag == "origin" ? " (in m and rad, without units)" : ""));
          }
        }
      self(self, c, here);
    }
  };
  walk(walk, robot, "<robot>");
}

void checkXmlShape(const std::string& xml, const Ctx& ctx) {
  size_t depth = 0, elements = 0;
  const size_t n = xml.size();
  auto line = [&](size_t at) { return std::to_string(1 + std::count(xml.begin(), xml.begin() + static_cast<std::ptrdiff_t>(at), '\n')); };
  auto skipPast = [&](size_t from, const char* end) {
    const size_t e = xml.find(end, from);
    return e == std::string::npos ? n : e + std::char_traits<char>::length(end);
  };
  for (size_t i = 0; i < n;) {
    if (xml[i] != '<') {
      ++i;
      continue;
    }
    if (xml.compare(i, 4, "<!--") == 0) i = skipPast(i + 4, "-->");
    else if (xml.compare(i, 9, "<![CDATA[") == 0) i = skipPast(i + 9, "]]>");
    else if (xml.compare(i, 2, "<?") == 0) i = skipPast(i + 2, "?>");
    else if (xml.compare(i, 2, "<!") == 0) i = skipPast(i + 2, ">");
    else if (xml.compare(i, 2, "</") == 0) {
      if (depth > 0) --depth;
      i = skipPast(i + 2, ">");
    } else {
      // an opening tag: to its '>' outside quotes; "/>" closes it at once
      size_t j = i + 1;
      char quote = 0;
      for (; j < n && (quote || xml[j] != '>'); ++j) {
        if (quote) quote = xml[j] == quote ? 0 : quote;
        else if (xml[j] == '"' || xml[j] == '\'') quote = xml[j];
      }
      if (++elements > bounds::kMaxXmlElements)
        ctx.fail("line " + line(i), "more than " + std::to_string(bounds::kMaxXmlElements) +
                                                     " XML elements; a model has a few hundred");
      if (j < n && xml[j - 1] != '/' && ++depth > bounds::kMaxXmlDepth)
        ctx.fail("line " + line(i), "XML elements nested more than " + std::to_string(bounds::kMaxXmlDepth) +
                                                     " deep; a model nests a few levels");
      i = j + 1;
    }
  }
}

const char* kSegmentAttrs[7] = {"upper_body", "thigh_r", "shank_r", "foot_r", "thigh_l", "shank_l", "foot_l"};

struct BuiltModel {
  Model model;
  Segments seg;
};

/// Builds one 7-link Model from the links named in a <hexo:system> element.
BuiltModel buildModel(const urdf::ModelInterface& urdf, const TiXmlElement* sys, const Ctx& ctx) {
  const std::string sys_name = sys->Attribute("name") ? sys->Attribute("name") : "";
  const std::string el = "<hexo:system name=\"" + sys_name + "\">";
  std::string names[7];
  for (int i = 0; i < 7; ++i) {
    const char* v = sys->Attribute(kSegmentAttrs[i]);
    if (!v) ctx.fail(el, std::string("missing attribute '") + kSegmentAttrs[i] + "' (the link of that segment)");
    names[i] = v;
    if (!urdf.getLink(names[i])) ctx.fail(el, std::string(kSegmentAttrs[i]) + "=\"" + names[i] + "\": no such link");
  }
  // expected tree: upper_body -> thigh -> shank -> foot on each side
  const int parent_of[7] = {-1, 0, 1, 2, 0, 4, 5};
  std::vector<Body> bodies;
  for (int i = 0; i < 7; ++i) {
    const auto link = urdf.getLink(names[i]);
    Body b;
    b.name = names[i];
    b.inertia = readInertial(*link, ctx);
    const urdf::JointSharedPtr& j = link->parent_joint;
    if (!j) ctx.fail("link '" + names[i] + "'", "has no parent joint; expected one (the URDF root is a massless 'ground' link)");
    b.joint_name = j->name;
    const std::string jel = "joint '" + j->name + "'";
    if (i == 0) {
      if (j->type != urdf::Joint::PLANAR)
        ctx.fail(jel, "the upper body '" + names[0] + "' must hang from the ground by a type=\"planar\" joint (the floating base)");
      b.parent = -1;
      b.joint = JointType::Planar;
      if (urdf.getLink(j->parent_link_name)->inertial)
        ctx.fail("link '" + j->parent_link_name + "'", "the ground link must be massless (no <inertial>)");
    } else {
      const std::string& expected_parent = names[parent_of[i]];
      if (j->parent_link_name != expected_parent)
        ctx.fail(jel, "connects '" + j->parent_link_name + "' to '" + names[i] + "'; expected the " + kSegmentAttrs[i] +
                          " to hang from '" + expected_parent + "' (a 7-link model: upper body, then thigh, shank, foot per side)");
      if (j->type != urdf::Joint::REVOLUTE && j->type != urdf::Joint::CONTINUOUS)
        ctx.fail(jel, "type must be revolute or continuous");
      b.parent = parent_of[i];
      b.joint = JointType::Revolute;
      const double yaw = planarYaw(j->parent_to_joint_origin_transform, ctx, jel);
      const auto& p = j->parent_to_joint_origin_transform.position;
      checkPosition(p, ctx, jel, "origin");
      b.X_parent_joint = Transform2<double>::fromAngle(yaw, {p.x, p.y});
      b.lateral = p.z;
    }
    const urdf::Vector3& ax = j->axis;
    const double n = std::sqrt(ax.x * ax.x + ax.y * ax.y + ax.z * ax.z);
    if (!(n > 0) || std::abs(ax.x) > 1e-9 * n || std::abs(ax.y) > 1e-9 * n)
      ctx.fail(jel, "axis xyz=\"" + num(ax.x) + " " + num(ax.y) + " " + num(ax.z) +
                        "\" is not perpendicular to the sagittal plane; expected \"0 0 1\" or \"0 0 -1\"");
    b.axis = ax.z > 0 ? 1.0 : -1.0;
    if (i == 0) b.axis = 1.0;
    // every child of the segment must be the next segment: nothing else may hang from the model
    for (const auto& cj : link->child_joints) {
      bool known = false;
      for (int k = 0; k < 7; ++k) known = known || (parent_of[k] == i && cj->child_link_name == names[k]);
      if (!known)
        ctx.fail("joint '" + cj->name + "'", "hangs link '" + cj->child_link_name + "' from '" + names[i] +
                                               "', which is not one of the 7 segments of system '" + sys_name + "'");
    }
    for (const auto& c : link->collision_array) {
      if (!c || !c->geometry) continue;
      if (c->geometry->type != urdf::Geometry::SPHERE)
        ctx.fail("link '" + names[i] + "' <collision name=\"" + c->name + "\">",
                 "only <sphere> collisions are supported (they are the foot contact points)");
      ContactPoint cp;
      cp.name = c->name.empty() ? names[i] + "_contact" + std::to_string(b.contacts.size()) : c->name;
      cp.p_B = Vec2<double>(c->origin.position.x, c->origin.position.y);
      cp.radius = static_cast<const urdf::Sphere&>(*c->geometry).radius;
      const std::string cel = "link '" + names[i] + "' <collision name=\"" + c->name + "\">";
      checkPosition(c->origin.position, ctx, cel, "origin");
      if (!(cp.radius >= 0 && cp.radius <= bounds::kMaxContactRadius))
        ctx.fail(cel, "sphere radius " + num(cp.radius) + " m; expected 0 to " + num(bounds::kMaxContactRadius) + " m");
      b.contacts.push_back(cp);
    }
    bodies.push_back(std::move(b));
  }
  for (int side : {3, 6})
    if (bodies[static_cast<size_t>(side)].contacts.size() < 2)
      ctx.fail("link '" + names[side] + "'", "a foot needs at least two contact points (heel and toe) as <collision><sphere>");
  // segment lengths for the record: distance to the child joint
  for (int i = 1; i < 7; ++i) {
    const int child = (i == 3 || i == 6) ? -1 : i + 1;
    if (child > 0) bodies[static_cast<size_t>(i)].length = bodies[static_cast<size_t>(child)].X_parent_joint.p.norm();
  }
  // a thigh or a shank of no length is a joint origin left at its parent's (a knee at the hip, an
  // ankle at the knee): the leg folds onto a point
  for (int i : {1, 2, 4, 5}) {
    const Body& child = bodies[static_cast<size_t>(i + 1)];
    if (!(bodies[static_cast<size_t>(i)].length >= kMinSegmentLength))
      ctx.fail("joint '" + child.joint_name + "'", "origin " + num(child.X_parent_joint.p.x()) + " " + num(child.X_parent_joint.p.y()) +
                                                    " is " + num(bodies[static_cast<size_t>(i)].length) + " m from the joint of link '" +
                                                    bodies[static_cast<size_t>(i)].name + "'; expected a segment of at least " +
                                                    num(kMinSegmentLength) + " m");
  }
  BuiltModel out{Model(std::move(bodies), sys_name), {}};
  out.seg = Segments{0, 1, 2, 3, 4, 5, 6};
  // each foot's contact points in the standing pose (every coordinate 0): below its ankle, one behind
  // it and one ahead of it (a heel and a toe); a sphere above the ankle or a sole all ahead of it is
  // not a foot the ground can hold
  Workspace<double> ws(out.model);
  const VecX<double> z = VecX<double>::Zero(out.model.nv());
  forwardKinematics<double>(out.model, ws, z, z, z);
  // and the leg hangs down: knee below the hip, ankle below the knee
  for (int i : {1, 2, 4, 5}) {
    const double up = ws.X_W[static_cast<size_t>(i + 1)].p.y() - ws.X_W[static_cast<size_t>(i)].p.y();
    if (!(up < 0))
      ctx.fail("joint '" + out.model.body(i + 1).joint_name + "'",
               "sits " + num(up) + " m above the joint of link '" + names[i] + "' standing; expected a leg that hangs down from the hip");
  }
  for (int foot : {3, 6}) {
    const Vec2<double> ankle = ws.X_W[static_cast<size_t>(foot)].p;
    bool behind = false, ahead = false;
    for (const ContactPoint& c : out.model.body(foot).contacts) {
      const Vec2<double> p = pointPosition(ws, foot, c.p_B);
      if (!(p.y() < ankle.y()))
        ctx.fail("link '" + names[foot] + "' <collision name=\"" + c.name + "\">",
                 "the contact point is " + num(p.y() - ankle.y()) + " m above the ankle standing; expected below it (a point of the sole)");
      behind = behind || p.x() <= ankle.x(), ahead = ahead || p.x() > ankle.x();  // (a heel right below the ankle is one)
    }
    if (!behind || !ahead)
      ctx.fail("link '" + names[foot] + "'", std::string("its contact points are all ") + (behind ? "behind (or below)" : "ahead of") +
                                               " the ankle standing; expected a heel behind it (or below it) and a toe ahead of it");
  }
  return out;
}

}  // namespace

void checkCoordinateLayout(const Model& model, const Segments& seg) {
  const int order[6] = {seg.thigh_r, seg.shank_r, seg.foot_r, seg.thigh_l, seg.shank_l, seg.foot_l};
  if (model.nv() != kNumCoords || model.body(seg.upper_body).joint != JointType::Planar ||
      model.body(seg.upper_body).idx_v != kBaseX)
    throw InputError("model '" + model.name() + "': expected a planar upper-body root and 6 leg joints");
  for (int k = 0; k < 6; ++k)
    if (model.body(order[k]).idx_v != kHipR + k)
      throw InputError("model '" + model.name() + "': joint '" + kJointNames[static_cast<size_t>(k)] + "' out of order");
}

System loadSystemFromString(const std::string& xml, const std::string& source) {
  const Ctx ctx{source};
  checkXmlShape(xml, ctx);  // before any parser recurses
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error())
    ctx.fail("line " + std::to_string(doc.ErrorRow()) + ", column " + std::to_string(doc.ErrorCol()),
             std::string("not well-formed XML: ") + doc.ErrorDesc());
  const TiXmlElement* robot = doc.RootElement();
  if (!robot || std::string(robot->Value()) != "robot") ctx.fail("root element", "expected <robot>");

  // The joints must form a tree before urdfdom sees them: it leaks its model (shared_ptr cycles)
  // on a joint that hangs a link from itself or on a loop.
  {
    std::map<std::string, std::pair<std::string, std::string>> parent_of;  // child -> (parent, joint)
    for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
      const char* jn = j->Attribute("name");
      const TiXmlElement* p = j->FirstChildElement("parent");
      const TiXmlElement* c = j->FirstChildElement("child");
      const std::string name = jn ? jn : "";
      if (!p || !c || !p->Attribute("link") || !c->Attribute("link"))
        ctx.fail("joint '" + name + "'", "needs <parent link=\"..\"/> and <child link=\"..\"/>");
      const std::string pl = p->Attribute("link"), cl = c->Attribute("link");
      if (pl == cl) ctx.fail("joint '" + name + "'", "hangs link '" + cl + "' from itself");
      if (!parent_of.emplace(cl, std::make_pair(pl, name)).second)
        ctx.fail("joint '" + name + "'", "gives link '" + cl + "' a second parent (joint '" + parent_of[cl].second + "')");
    }
    // each link's walk toward the root stops at the first link that an earlier walk showed to lead
    // to the root: every link is walked once, linear in the number of links (walking every
    // ancestor of every link took 10-15 s for a chain of 10 000 links)
    std::map<std::string, int> state;  // 1: on the current walk, 2: leads to the root
    std::vector<std::string> walk;
    for (const auto& entry : parent_of) {
      walk.clear();
      std::string at = entry.first;
      for (auto it = parent_of.find(at); it != parent_of.end() && state[at] == 0; it = parent_of.find(at)) {
        state[at] = 1;
        walk.push_back(at);
        at = it->second.first;
      }
      if (state[at] == 1)
        ctx.fail("joint '" + parent_of[at].second + "'", "closes a loop through link '" + at + "'; the joints must form a tree");
      for (const std::string& l : walk) state[l] = 2;
      state[at] = 2;
    }
  }
  checkNumericAttributes(robot, ctx);  // urdfdom reads "9.8kg" as 0 and says nothing
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(xml);
  if (!urdf)
    ctx.fail("<robot>", "urdfdom rejected the file (common causes: a joint naming a missing link, a revolute joint "
                        "without <limit>, duplicate link names, several root links)");
  for (const auto& [name, link] : urdf->links_)
    if (name.empty()) ctx.fail("<link>", "a link has no name");

  std::map<std::string, const TiXmlElement*> systems;
  for (const TiXmlElement* e = robot->FirstChildElement("hexo:system"); e; e = e->NextSiblingElement("hexo:system")) {
    const char* n = e->Attribute("name");
    if (!n || (std::string(n) != "human" && std::string(n) != "exo"))
      ctx.fail("<hexo:system>", "name must be \"human\" or \"exo\"");
    if (!systems.emplace(n, e).second) ctx.fail("<hexo:system name=\"" + std::string(n) + "\">", "appears twice");
  }
  for (const char* n : {"human", "exo"})
    if (!systems.count(n)) ctx.fail("<robot>", std::string("missing <hexo:system name=\"") + n + "\"> (see docs/model.md)");

  BuiltModel human = buildModel(*urdf, systems["human"], ctx);
  BuiltModel exo = buildModel(*urdf, systems["exo"], ctx);
  System sys{std::move(human.model), std::move(exo.model), human.seg, exo.seg, {}, std::nullopt, source, std::nullopt};

  // Reference standing pose: every coordinate zero for both models.
  Workspace<double> wh(sys.human), we(sys.exo);
  const VecX<double> zh = VecX<double>::Zero(sys.human.nv()), ze = VecX<double>::Zero(sys.exo.nv());
  forwardKinematics<double>(sys.human, wh, zh, zh, zh);
  forwardKinematics<double>(sys.exo, we, ze, ze, ze);

  for (const TiXmlElement* e = robot->FirstChildElement("hexo:strap"); e; e = e->NextSiblingElement("hexo:strap")) {
    Strap s;
    s.name = e->Attribute("name") ? e->Attribute("name") : "";
    const std::string el = "<hexo:strap name=\"" + s.name + "\">";
    if (s.name.empty()) ctx.fail("<hexo:strap>", "missing attribute 'name'");
    for (const Strap& o : sys.straps)
      if (o.name == s.name) ctx.fail(el, "strap name used twice");
    const char* hl = e->Attribute("human_link");
    const char* xl = e->Attribute("exo_link");
    if (!hl || !xl) ctx.fail(el, "needs both human_link and exo_link");
    s.human_body = sys.human.find(hl);
    s.exo_body = sys.exo.find(xl);
    if (s.human_body < 0) ctx.fail(el, std::string("human_link=\"") + hl + "\" is not a segment of the human system");
    if (s.exo_body < 0) ctx.fail(el, std::string("exo_link=\"") + xl + "\" is not a segment of the exo system");
    // a strap joins a leg of the wearer to the exo's leg on the same side (segments 1-3 right, 4-6 left)
    auto side = [](int b) { return b == 0 ? -1 : (b <= 3 ? 0 : 1); };
    if (side(s.human_body) >= 0 && side(s.exo_body) >= 0 && side(s.human_body) != side(s.exo_body))
      ctx.fail(el, std::string("joins the wearer's ") + (side(s.human_body) == 0 ? "right" : "left") + " leg ('" + hl + "') to the exo's " +
                       (side(s.exo_body) == 0 ? "right" : "left") + " leg ('" + xl + "'); expected a strap between the legs of one side");
    s.stiffness = parseNonNegative(e, "stiffness", ctx, el, true, 0, bounds::kMaxStrapStiffness, "N/m");
    s.damping = parseNonNegative(e, "damping", ctx, el, false, 0, bounds::kMaxStrapDamping, "N s/m");
    s.p_H = e->Attribute("human_point") ? parsePoint(e->Attribute("human_point"), ctx, el, "human_point")
                                        : sys.human.body(s.human_body).inertia.com;
    s.p_E = e->Attribute("exo_point") ? parsePoint(e->Attribute("exo_point"), ctx, el, "exo_point")
                                      : sys.exo.body(s.exo_body).inertia.com;
    // rest offset: the attachment points' displacement in the standing pose, in the human frame
    const Vec2<double> d_W = pointPosition(we, s.exo_body, s.p_E) - pointPosition(wh, s.human_body, s.p_H);
    s.r0_H = wh.X_W[static_cast<size_t>(s.human_body)].rotateInv(d_W);
    sys.straps.push_back(s);
  }

  // the torso lumped into the wearer's upper body, when described
  for (const TiXmlElement* e = robot->FirstChildElement("hexo:torso"); e; e = e->NextSiblingElement("hexo:torso")) {
    const std::string el = "<hexo:torso>";
    if (sys.torso) ctx.fail(el, "appears twice");
    const char* link = e->Attribute("link");
    const Body& ub = sys.human.body(sys.human_seg.upper_body);
    if (!link || link != ub.name) ctx.fail(el, "link must name the human's upper body ('" + ub.name + "')");
    Torso t;
    t.mass = parseNonNegative(e, "mass", ctx, el, true, 0, bounds::kMaxTorsoMass, "kg");
    t.I_com = parseNonNegative(e, "inertia", ctx, el, true, 0, bounds::kMaxTorsoInertia, "kg m^2");
    if (!(t.mass > 0) || !(t.mass < ub.inertia.mass))
      ctx.fail(el, "mass=\"" + std::string(e->Attribute("mass")) + "\"; expected > 0 and below the upper body's " + num(ub.inertia.mass) +
                       " kg, which holds it");
    if (!(t.I_com > 0)) ctx.fail(el, "inertia must be > 0");
    for (const char* a : {"lumbar", "com"})
      if (!e->Attribute(a)) ctx.fail(el, std::string("missing attribute '") + a + "'");
    t.lumbar = parsePoint(e->Attribute("lumbar"), ctx, el, "lumbar");
    t.com = parsePoint(e->Attribute("com"), ctx, el, "com");
    if (const char* la = e->Attribute("lumped_angle")) {
      char* end = nullptr;
      t.lumped_angle = std::strtod(la, &end);
      if (end == la || *end != '\0' || !std::isfinite(t.lumped_angle) || std::abs(t.lumped_angle) > 1.6)
        ctx.fail(el, std::string("lumped_angle=\"") + la + "\"; expected an angle in rad within +-1.6");
    }
    sys.torso = t;
  }

  // the hip axis in the pelvis frame of the wearer's recordings, when the model knows it
  for (const TiXmlElement* e = robot->FirstChildElement("hexo:pelvis"); e; e = e->NextSiblingElement("hexo:pelvis")) {
    const std::string el = "<hexo:pelvis>";
    if (sys.pelvis_to_hip) ctx.fail(el, "appears twice");
    const char* link = e->Attribute("link");
    const Body& ub = sys.human.body(sys.human_seg.upper_body);
    if (!link || link != ub.name) ctx.fail(el, "link must name the human's upper body ('" + ub.name + "')");
    if (!e->Attribute("hip")) ctx.fail(el, "missing attribute 'hip'");
    const Vec2<double> hip = parsePoint(e->Attribute("hip"), ctx, el, "hip");
    if (!(std::abs(hip.x()) <= 1 && std::abs(hip.y()) <= 1))
      ctx.fail(el, std::string("hip=\"") + e->Attribute("hip") + "\"; expected the hip axis within 1 m of the pelvis origin");
    sys.pelvis_to_hip = hip;
  }
  return sys;
}

System loadSystem(const std::string& path) {
  return loadSystemFromString(readInputFile(path, "model file", 64u << 20), path);
}

System System::withStraps(double stiffness, double damping) const {
  if (!(std::isfinite(stiffness) && stiffness >= 0))
    throw InputError("strap stiffness " + num(stiffness) + " N/m; expected a finite value >= 0");
  System s = *this;
  for (Strap& st : s.straps) {
    st.stiffness = stiffness;
    if (damping >= 0) st.damping = damping;
  }
  return s;
}

System System::withExoDesign(double mass_scale, const Vec2<double>& hip_offset, const Vec2<double>& knee_offset) const {
  if (!(std::isfinite(mass_scale) && mass_scale > 0 && mass_scale <= 10))
    throw InputError("exo mass scale " + num(mass_scale) + "; expected a finite factor in (0, 10]");
  for (const Vec2<double>* d : {&hip_offset, &knee_offset})
    if (!(std::isfinite(d->x()) && std::isfinite(d->y()) && d->norm() <= 0.1))
      throw InputError("exo joint-axis offset (" + num(d->x() * 1000) + ", " + num(d->y() * 1000) + ") mm, " + num(d->norm() * 1000) +
                       " mm from the wearer's axis; expected an offset of at most 100 mm in length");
  // the standing pose's frames: a world offset d seen from body k's frame is R_W,k^T d
  Workspace<double> ws(exo);
  const VecX<double> z = VecX<double>::Zero(exo.nv());
  forwardKinematics<double>(exo, ws, z, z, z);
  std::vector<Body> b = exo.bodies();
  for (Body& x : b) x.inertia.mass *= mass_scale, x.inertia.I_com *= mass_scale;
  // an axis moved by d: the child's joint placement in its parent gains R_W,parent^T d, and the joint below
  // loses R_W,child^T d in the child's frame (so it stays where it was when standing)
  auto move = [&](int body, int below, const Vec2<double>& d) {
    const int parent = exo.body(body).parent;
    b[static_cast<size_t>(body)].X_parent_joint.p += ws.X_W[static_cast<size_t>(parent)].rotateInv(d);
    b[static_cast<size_t>(below)].X_parent_joint.p -= ws.X_W[static_cast<size_t>(body)].rotateInv(d);
  };
  for (int side = 0; side < 2; ++side) {
    const int thigh = side == 0 ? exo_seg.thigh_r : exo_seg.thigh_l, shank = side == 0 ? exo_seg.shank_r : exo_seg.shank_l;
    move(thigh, shank, hip_offset);
    move(shank, exo_seg.foot(side), knee_offset);
  }
  System s = *this;
  s.exo = Model(std::move(b), exo.name(), exo.gravity());
  restOffsets(s);
  return s;
}

double System::segmentLength(const Model& m, int b) {
  for (int k = 0; k < m.nb(); ++k)
    if (m.body(k).parent == b) return m.body(k).X_parent_joint.p.norm();
  return 0;
}

System System::withExoLinkMass(int body, double mass) const {
  if (body < 0 || body >= exo.nb()) throw InputError("exo link index " + std::to_string(body) + " outside the exo model");
  const Body& old = exo.body(body);
  if (!(std::isfinite(mass) && mass >= kMinExoLinkMass && mass <= kMaxExoLinkMass))
    throw InputError("exo link '" + old.name + "': mass " + num(mass) + " kg; expected " + num(kMinExoLinkMass) + " to " + num(kMaxExoLinkMass) + " kg");
  std::vector<Body> b = exo.bodies();
  // the same shape: I_com scales with the mass (radius of gyration kept)
  b[static_cast<size_t>(body)].inertia.I_com *= mass / old.inertia.mass;
  b[static_cast<size_t>(body)].inertia.mass = mass;
  System s = *this;
  s.exo = Model(std::move(b), exo.name(), exo.gravity());
  return s;
}

System System::withStrapPosition(size_t i, double along) const {
  if (i >= straps.size()) throw InputError("strap index " + std::to_string(i) + " outside the model's " + std::to_string(straps.size()) + " straps");
  System s = *this;
  Strap& st = s.straps[i];
  const double L = std::min(segmentLength(human, st.human_body), segmentLength(exo, st.exo_body));
  if (!(L > 0)) throw InputError("strap '" + st.name + "': its segments have no joint below them, so no line to place it on");
  const double lo = kStrapJointClearance, hi = L - kStrapJointClearance;
  if (!(std::isfinite(along) && along >= lo && along <= hi))
    throw InputError("strap '" + st.name + "': " + num(along * 1000) + " mm along the segment; expected " + num(lo * 1000) + " to " + num(hi * 1000) +
                     " mm from its proximal joint (a cuff at least " + num(lo * 1000) + " mm from either joint of the shorter of the wearer's and the exo's segment)");
  // on each segment's line from its joint (the body frame's origin) to the joint below:  p = along u
  auto onLine = [&](const Model& m, int b) {
    for (int k = 0; k < m.nb(); ++k)
      if (m.body(k).parent == b) return Vec2<double>(along * m.body(k).X_parent_joint.p.normalized());
    return Vec2<double>(Vec2<double>::Zero());
  };
  st.p_H = onLine(human, st.human_body);
  st.p_E = onLine(exo, st.exo_body);
  restOffsets(s);
  return s;
}

std::string defaultModelPath() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("HEXO_MODEL_DIR"); env && *env) return (fs::path(env) / "human_exo.urdf").string();
  for (const char* dir : {HEXO_INSTALL_MODEL_DIR, HEXO_SOURCE_MODEL_DIR}) {
    const fs::path p = fs::path(dir) / "human_exo.urdf";
    if (fs::exists(p)) return p.string();
  }
  return (fs::path(HEXO_SOURCE_MODEL_DIR) / "human_exo.urdf").string();
}

}  // namespace hexo
