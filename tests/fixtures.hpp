// Small analytic models for the tests (closed-form pendulums, a random planar tree).
#pragma once

#include <hexo/dh.hpp>
#include <hexo/model.hpp>
#include <hexo/system.hpp>

#include <numbers>

#include <random>

namespace hexo::test {

inline Body makeLink(const std::string& name, int parent, JointType type, Transform2<double> X_pj, double mass,
                     Vec2<double> com, double I_com, double axis = 1) {
  Body b;
  b.name = name;
  b.joint_name = name + "_joint";
  b.parent = parent;
  b.joint = type;
  b.axis = axis;
  b.X_parent_joint = X_pj;
  b.inertia.mass = mass;
  b.inertia.com = com;
  b.inertia.I_com = I_com;
  return b;
}

/// One link hanging from a fixed pivot at the world origin; the link lies along its +x.
inline Model makeSinglePendulum(double m, double lc, double I) {
  return Model({makeLink("link", -1, JointType::Revolute, {}, m, {lc, 0}, I)}, "pendulum");
}

/// Two links in series from a fixed pivot; each lies along its +x; link 2's joint is at (l1, 0) of link 1.
inline Model makeDoublePendulum(double m1, double l1, double lc1, double I1, double m2, double lc2, double I2) {
  return Model({makeLink("link1", -1, JointType::Revolute, {}, m1, {lc1, 0}, I1),
                makeLink("link2", 0, JointType::Revolute, Transform2<double>::fromAngle(0, {l1, 0}), m2, {lc2, 0}, I2)},
               "double_pendulum");
}

/// A 7-body human-like tree (trunk root + two 3-link legs) with random inertias and placements.
inline Model makeRandomTree(unsigned seed, JointType root = JointType::Planar) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), pos(0.2, 1.5);
  auto rnd_link = [&](const std::string& n, int parent, double axis) {
    Transform2<double> X = parent < 0 ? Transform2<double>{} : Transform2<double>::fromAngle(u(rng), {0.3 * u(rng), -0.4 * pos(rng)});
    return makeLink(n, parent, parent < 0 ? root : JointType::Revolute, X, 3 * pos(rng), {0.1 * u(rng), -0.2 * pos(rng)},
                    0.05 * pos(rng), axis);
  };
  std::vector<Body> b;
  b.push_back(rnd_link("trunk", -1, 1));
  b.push_back(rnd_link("thigh_r", 0, 1));
  b.push_back(rnd_link("shank_r", 1, -1));
  b.push_back(rnd_link("foot_r", 2, 1));
  b.push_back(rnd_link("thigh_l", 0, 1));
  b.push_back(rnd_link("shank_l", 4, 1));
  b.push_back(rnd_link("foot_l", 5, -1));
  return Model(std::move(b), "random_tree");
}

inline VecX<double> randomVector(int n, std::mt19937& rng, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  VecX<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = u(rng);
  return x;
}

/// The shipped model's chain rooted at the right toe, as corrected D-H rows (Table 1 with row 12's
/// sign fixed), in the generalized coordinates [foot_r pitch, ankle_r, knee_r, hip_r, hip_l,
/// knee_l, ankle_l] with OpenSim's signs. The centroids are Table 2's, read as docs/model.md says;
/// each body frame has x along its link, from the joint its row turns about.
inline std::vector<DHRow> shippedToeChain(const System& sys) {
  constexpr double pi = std::numbers::pi;
  const Model& H = sys.human;
  const Body& foot = H.body(sys.human_seg.foot_r);
  const Vec2<double> toe = foot.contacts[1].p_B + Vec2<double>(0, -foot.contacts[1].radius);
  const double lf = toe.norm(), beta = std::atan2(-toe.y(), toe.x());  // the ankle-toe line below the sole
  const double lth = 0.3605, lsh = 0.3854;
  auto link = [](double m, double cx, double cy, double I) {
    Inertia2 in;
    in.mass = m, in.com = {cx, cy}, in.I_com = I;
    return in;
  };
  const Inertia2& ub = H.body(sys.human_seg.upper_body).inertia;
  return {
      {"foot_r", pi - beta, 1, 0, lf, 0, link(0.9, lf - 0.039, 0, 3934.3e-6)},             // toe -> ankle; c 39 mm from the ankle
      {"ankle_r", -(pi / 2 - beta), -1, 0, lsh, 0, link(3.1, 0.2247, 0, 25751.1e-6)},      // ankle -> knee; c 224.7 mm above the ankle
      {"knee_r", 0, -1, 0, lth, 0, link(9.8, 0.2670, 0, 163719.1e-6)},                     // knee -> hip; c 267 mm above the knee
      {"hip_r", pi / 2, -1, 0, 0, pi, link(ub.mass, ub.com.x(), -ub.com.y(), ub.I_com)},   // x points back, y down
      {"hip_l", -pi / 2, -1, 0, lth, pi, link(9.8, lth - 0.2670, 0, 163719.1e-6)},         // hip -> knee (corrected row 12)
      {"knee_l", 0, 1, 0, lsh, 0, link(3.1, lsh - 0.2247, 0, 25751.1e-6)},                 // knee -> ankle
      {"ankle_l", pi / 2 - beta, 1, 0, lf, 0, link(0.9, 0.039, 0, 3934.3e-6)},             // ankle -> toe
  };
}

}  // namespace hexo::test
