// The IDA multibody DAE on cases with known answers: pendulums (closed-form ODEs integrated
// independently, energy), a motion-driven joint's torque, a block resting on and sliding over
// the ground, and a strap spring's frequency; IDA's vector operations as hexo compiles them against
// SUNDIALS' own.
#include <hexo/dae.hpp>
#include <hexo/errors.hpp>
#include <hexo/gait.hpp>
#include <hexo/system.hpp>
#include <hexo/verify.hpp>

#include <Eigen/LU>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <numbers>
#include <random>

#include "ida_ops.hpp"
#include "shipped.hpp"

using namespace hexo;
constexpr double g0 = 9.81;

namespace {
/// Classical RK4 of x' = f(x) to time T with n steps: an integrator independent of IDA.
std::vector<double> rk4(std::function<std::vector<double>(const std::vector<double>&)> f, std::vector<double> x, double T, int n) {
  const double h = T / n;
  for (int k = 0; k < n; ++k) {
    auto add = [](const std::vector<double>& a, const std::vector<double>& b, double s) {
      std::vector<double> c(a.size());
      for (size_t i = 0; i < a.size(); ++i) c[i] = a[i] + s * b[i];
      return c;
    };
    const auto k1 = f(x), k2 = f(add(x, k1, h / 2)), k3 = f(add(x, k2, h / 2)), k4 = f(add(x, k3, h));
    for (size_t i = 0; i < x.size(); ++i) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
  return x;
}
std::vector<double> times(double T, int n) {
  std::vector<double> t;
  for (int k = 0; k <= n; ++k) t.push_back(T * k / n);
  return t;
}
/// A link along its +x, pinned at its proximal end: COM at lc from the pin.
BodyState linkState(double th, double w, Vec2<double> pin, double lc) {
  BodyState s;
  s.th = th, s.w = w;
  s.c = pin + lc * Vec2<double>(std::cos(th), std::sin(th));
  s.v = w * lc * Vec2<double>(-std::sin(th), std::cos(th));
  return s;
}
}  // namespace

TEST_CASE("DAE pendulum follows the closed-form equation and keeps its energy", "[dae]") {
  const double m = 2.0, lc = 0.4, I = 0.03, th0 = 0.3;
  DaeModel M;
  M.bodies = {{"link", m, I, {}}};
  DaeJoint j;
  j.name = "pin", j.parent = -1, j.child = 0, j.a_P = {0, 0}, j.a_C = {-lc, 0};
  M.joints = {j};
  const auto t = times(2.0, 200);
  SimOptions o;
  o.rtol = 1e-10, o.atol = 1e-12;
  const SimResult r = simulate(M, {linkState(th0, 0, {0, 0}, lc)}, t, o);
  REQUIRE(r.ok);
  // (I + m lc^2) th'' = -m g lc cos th
  const double J = I + m * lc * lc;
  const auto x = rk4([&](const std::vector<double>& s) { return std::vector<double>{s[1], -m * g0 * lc * std::cos(s[0]) / J}; }, {th0, 0}, 2.0, 20000);
  CHECK(r.frames.back().bodies[0].th == Approx(x[0]).margin(1e-6));
  CHECK(r.frames.back().bodies[0].w == Approx(x[1]).margin(1e-5));
  const double E0 = m * g0 * lc * std::sin(th0);
  for (const SimFrame& f : r.frames) {
    const BodyState& b = f.bodies[0];
    const double E = 0.5 * m * b.v.squaredNorm() + 0.5 * I * b.w * b.w + m * g0 * b.c.y();
    CHECK(std::abs(E - E0) < 1e-6 * (1 + std::abs(E0)));
    CHECK((b.c - lc * Vec2<double>(std::cos(b.th), std::sin(b.th))).norm() < 1e-8);  // the pin holds
  }
}

TEST_CASE("DAE double pendulum matches the closed-form Lagrangian equations", "[dae]") {
  const double m1 = 1.7, l1 = 0.55, lc1 = 0.23, I1 = 0.04, m2 = 0.9, lc2 = 0.31, I2 = 0.02;
  DaeModel M;
  M.bodies = {{"l1", m1, I1, {}}, {"l2", m2, I2, {}}};
  M.joints.resize(2);
  M.joints[0].name = "j1";
  M.joints[0].child = 0;
  M.joints[0].a_C = {-lc1, 0};
  M.joints[1].name = "j2";
  M.joints[1].parent = 0;
  M.joints[1].child = 1;
  M.joints[1].a_P = {l1 - lc1, 0};
  M.joints[1].a_C = {-lc2, 0};
  const double q1 = -0.4, q2 = 0.9;
  const BodyState s1 = linkState(q1, 0, {0, 0}, lc1);
  const BodyState s2 = linkState(q1 + q2, 0, Vec2<double>(l1 * std::cos(q1), l1 * std::sin(q1)), lc2);
  SimOptions o;
  o.rtol = 1e-10, o.atol = 1e-12;
  const SimResult r = simulate(M, {s1, s2}, times(1.5, 150), o);
  REQUIRE(r.ok);
  auto f = [&](const std::vector<double>& s) {
    const double c2 = std::cos(s[1]), s2n = std::sin(s[1]);
    Eigen::Matrix2d Mm;
    Mm << I1 + I2 + m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2), I2 + m2 * (lc2 * lc2 + l1 * lc2 * c2),
        I2 + m2 * (lc2 * lc2 + l1 * lc2 * c2), I2 + m2 * lc2 * lc2;
    const double hh = m2 * l1 * lc2 * s2n;
    const Eigen::Vector2d rhs(hh * (2 * s[2] * s[3] + s[3] * s[3]) - (m1 * lc1 + m2 * l1) * g0 * std::cos(s[0]) -
                                  m2 * lc2 * g0 * std::cos(s[0] + s[1]),
                              -hh * s[2] * s[2] - m2 * lc2 * g0 * std::cos(s[0] + s[1]));
    const Eigen::Vector2d acc = Mm.inverse() * rhs;
    return std::vector<double>{s[2], s[3], acc[0], acc[1]};
  };
  const auto x = rk4(f, {q1, q2, 0, 0}, 1.5, 30000);
  const SimFrame& e = r.frames.back();
  CHECK(e.bodies[0].th == Approx(x[0]).margin(1e-5));
  CHECK(e.bodies[1].th - e.bodies[0].th == Approx(x[1]).margin(1e-5));
}

TEST_CASE("DAE motion-driven joint needs the closed-form torque", "[dae]") {
  const double m = 2.3, lc = 0.41, I = 0.07;
  DaeModel M;
  M.bodies = {{"link", m, I, {}}};
  DaeJoint j;
  j.name = "pin", j.parent = -1, j.child = 0, j.a_C = {-lc, 0}, j.drive = Drive::Motion;
  std::vector<double> ts, qs;
  for (int k = 0; k <= 400; ++k) ts.push_back(0.005 * k), qs.push_back(0.5 * std::sin(3.0 * 0.005 * k) - 1.0);
  j.reference = QuinticSpline(ts, qs, false);
  M.joints = {j};
  const SimResult r = simulate(M, {linkState(-1.0, 1.5, {0, 0}, lc)}, times(1.5, 30));
  REQUIRE(r.ok);
  for (const SimFrame& f : r.frames) {
    if (f.t < 0.1) continue;
    const double q = 0.5 * std::sin(3 * f.t) - 1.0, qdd = -4.5 * std::sin(3 * f.t);
    CHECK(f.joint_torque[0] == Approx((I + m * lc * lc) * qdd + m * g0 * lc * std::cos(q)).margin(1e-4));
  }
}

namespace {
DaeModel block(double m) {
  DaeModel M;
  DaeBody b{"block", m, m * (0.2 * 0.2 + 0.05 * 0.05) / 12, {{{-0.1, -0.025}, 0.005}, {{0.1, -0.025}, 0.005}}};
  M.bodies = {b};
  return M;
}
}  // namespace

TEST_CASE("a block resting on the ground settles where k delta^e = m g (per contact point)", "[dae][contact]") {
  const double m = 35.0;
  DaeModel M = block(m);
  BodyState s;
  s.c = {0, 0.03 + 0.001};  // 1 mm above the ground
  const SimResult r = simulate(M, {s}, times(1.0, 20));
  REQUIRE(r.ok);
  const double delta = std::pow(m * g0 / 2 / M.contact.stiffness, 1 / M.contact.exponent);  // two points share the weight
  const BodyState& e = r.frames.back().bodies[0];
  CHECK(0.03 - e.c.y() == Approx(delta).epsilon(1e-4));
  CHECK(std::abs(e.v.y()) < 1e-6);
  CHECK(r.frames.back().contact_force[0].y() + r.frames.back().contact_force[1].y() == Approx(m * g0).epsilon(1e-6));
}

TEST_CASE("a block sliding on the ground decelerates at mu g", "[dae][contact]") {
  const double m = 20.0;
  DaeModel M = block(m);
  const double delta = std::pow(m * g0 / 2 / M.contact.stiffness, 1 / M.contact.exponent);
  BodyState s;
  s.c = {0, 0.03 - delta}, s.v = {1.0, 0};
  const SimResult r = simulate(M, {s}, times(0.3, 30));
  REQUIRE(r.ok);
  // v(t) = v0 - mu g t while |v| > v_d
  for (const SimFrame& f : r.frames) {
    if (f.t < 0.05) continue;
    CHECK(f.bodies[0].v.x() == Approx(1.0 - 0.3 * g0 * f.t).margin(2e-3));
    CHECK(f.bodies[0].a.x() == Approx(-0.3 * g0).epsilon(1e-2));
  }
  // contact invariants: no pulling, friction within the cone
  for (const SimFrame& f : r.frames)
    for (const Vec2<double>& F : f.contact_force) CHECK((F.y() >= 0 && std::abs(F.x()) <= 0.3 * F.y() + 1e-9));
}

TEST_CASE("on a treadmill's belt the friction acts on the slip relative to the belt", "[dae][contact]") {
  // ContactParams::ground_speed: the ground moves forward at v_g (a treadmill's belt: v_g < 0). A block
  // carried at v_g feels no friction and keeps it; a block at rest on the belt slips at -v_g relative
  // to it and is dragged at mu g toward the belt's speed, v(t) = -mu g t, while the slip stays above
  // the stiction velocity (0.1 m/s; mu_static = mu_dynamic = 0.3 between it and 1 m/s)
  const double m = 20.0, vg = -1.0;
  DaeModel M = block(m);
  M.contact.ground_speed = vg;
  const double delta = std::pow(m * g0 / 2 / M.contact.stiffness, 1 / M.contact.exponent);
  BodyState carried;
  carried.c = {0, 0.03 - delta}, carried.v = {vg, 0};
  const SimResult a = simulate(M, {carried}, times(0.3, 30));
  REQUIRE(a.ok);
  for (const SimFrame& f : a.frames) {
    CHECK(f.bodies[0].v.x() == Approx(vg).margin(1e-9));
    for (const Vec2<double>& F : f.contact_force) CHECK(std::abs(F.x()) < 1e-9);
  }
  BodyState at_rest;
  at_rest.c = {0, 0.03 - delta};
  const SimResult b = simulate(M, {at_rest}, times(0.25, 25));
  REQUIRE(b.ok);
  for (const SimFrame& f : b.frames) {
    if (f.t < 0.05) continue;
    CHECK(f.bodies[0].v.x() == Approx(-0.3 * g0 * f.t).margin(2e-3));
    CHECK(f.bodies[0].a.x() == Approx(-0.3 * g0).epsilon(1e-2));
  }
  // over a fixed ground the same block stays at rest
  M.contact.ground_speed = 0;
  const SimResult c = simulate(M, {at_rest}, times(0.25, 25));
  REQUIRE(c.ok);
  CHECK(std::abs(c.frames.back().bodies[0].v.x()) < 1e-9);
}

TEST_CASE("a strap spring between two free bodies oscillates at sqrt(k (m1 + m2) / (m1 m2))", "[dae][straps]") {
  const double m1 = 9.8, m2 = 2.1, k = 3000;
  DaeModel M;
  M.gravity = {0, 0};
  M.bodies = {{"human", m1, 0.1, {}}, {"exo", m2, 0.02, {}}};
  DaeSpring sp;
  sp.name = "strap", sp.a = 0, sp.b = 1, sp.stiffness = k, sp.r0_a = {0.05, 0};
  M.springs = {sp};
  BodyState a, b;
  b.c = {0.05 + 0.01, 0};  // stretched 10 mm along x
  const double w = std::sqrt(k * (m1 + m2) / (m1 * m2)), T = 2 * std::numbers::pi / w;
  SimOptions o;
  o.rtol = 1e-10, o.atol = 1e-12;
  const SimResult r = simulate(M, {a, b}, times(2 * T, 400), o);
  REQUIRE(r.ok);
  for (const SimFrame& f : r.frames) {
    const double stretch = f.bodies[1].c.x() - f.bodies[0].c.x() - 0.05;
    CHECK(stretch == Approx(0.01 * std::cos(w * f.t)).margin(1e-7));
    CHECK(f.spring_force[0].x() == Approx(-k * stretch).margin(1e-4));
  }
}

TEST_CASE("a simulation that fails mid-way says when and why and keeps the frames before", "[dae][errors]") {
  // a block dropped from 0.2 m onto a ground a million times too soft and a thousand times too
  // little damped: it sinks through, and the run stops once a contact point is 5 cm deep
  // (touch-down at sqrt(2 h / g) = 0.20 s, then 5 cm more in about 0.025 s)
  DaeModel M = block(10.0);
  M.contact.stiffness = 1.0;
  M.contact.damping = 1.0;
  BodyState s;
  s.c = {0, 0.03 + 0.2};
  const SimResult r = simulate(M, {s}, times(0.6, 60));
  CHECK_FALSE(r.ok);
  CHECK(r.failed_at > 0.2);
  CHECK(r.failed_at < 0.4);
  CHECK_THAT(r.message, Catch::Contains("fell through the floor"));
  REQUIRE(!r.frames.empty());
  for (const SimFrame& f : r.frames) CHECK(f.t <= r.failed_at);
  CHECK(r.frames.back().t > 0.15);  // the free fall before touch-down is kept
}

TEST_CASE("contact parameters that are not numbers are rejected before the run", "[dae][errors]") {
  DaeModel M = block(10.0);
  M.contact.stiffness = std::numeric_limits<double>::quiet_NaN();
  BodyState s;
  CHECK_THROWS_AS(simulate(M, {s}, times(0.1, 2)), InputError);
  M = block(10.0);
  M.contact.v_friction = 0.5 * M.contact.v_stiction;
  CHECK_THROWS_WITH(simulate(M, {s}, times(0.1, 2)), Catch::Contains("friction velocity"));
}

TEST_CASE("a drive without its time function is rejected before the run", "[dae][errors]") {
  DaeModel M = block(10.0);
  DaeAngleDrive d;
  d.body = 0;
  d.drive = Drive::Torque;  // no moment spline
  M.angle_drives.push_back(d);
  BodyState s;
  s.c = {0, 0.5};
  CHECK_THROWS_WITH(simulate(M, {s}, times(0.1, 2)), Catch::Contains("angle drive of body 0 has no spline"));
}

// ---- IDA's vector operations compiled with hexo (src/ida_ops.hpp) against SUNDIALS' own ----

namespace {
/// A serial vector of n elements spread over twenty decades with both signs (so that any change
/// in the order of a sum or of a rounding shows), SUNDIALS' own operations or the compiled ones.
N_Vector spreadVector(sunindextype n, SUNContext ctx, std::mt19937& rng, bool compiled) {
  N_Vector v = N_VNew_Serial(n, ctx);
  if (compiled) ida_ops::useCompiledVectorOps(v);
  std::uniform_real_distribution<double> e(-10, 10), u(-1, 1);
  for (sunindextype i = 0; i < n; ++i) NV_DATA_S(v)[i] = u(rng) * std::pow(10.0, e(rng));
  return v;
}
bool sameBits(N_Vector a, N_Vector b) {
  return NV_LENGTH_S(a) == NV_LENGTH_S(b) && std::memcmp(NV_DATA_S(a), NV_DATA_S(b), sizeof(double) * NV_LENGTH_S(a)) == 0;
}
bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
}  // namespace

TEST_CASE("the compiled vector operations give SUNDIALS' serial results to the bit, case by case", "[dae][ida_ops]") {
  SUNContext ctx = nullptr;
  REQUIRE(SUNContext_Create(nullptr, &ctx) == 0);
  const sunindextype n = 1001;  // odd: a vectorised loop's tail too
  std::mt19937 rng(11);
  // every special case of N_VLinearSum (a or b +-1, a = b, a = -b, the general one, a zero), with z
  // distinct, z = x and z = y; the same data into a vector of each kind
  const double values[] = {1.0, -1.0, 2.5, -0.3, 0.0, 1e-7};
  int compared = 0;
  for (double a : values)
    for (double b : {1.0, -1.0, 2.5, -2.5, -0.3, 0.0, a, -a})
      for (int alias = 0; alias < 3; ++alias) {
        const auto seed = static_cast<std::mt19937::result_type>(rng());
        std::mt19937 r1(seed), r2(seed);
        N_Vector x1 = spreadVector(n, ctx, r1, false), y1 = spreadVector(n, ctx, r1, false), z1 = spreadVector(n, ctx, r1, false);
        N_Vector x2 = spreadVector(n, ctx, r2, true), y2 = spreadVector(n, ctx, r2, true), z2 = spreadVector(n, ctx, r2, true);
        N_Vector out1 = alias == 0 ? z1 : (alias == 1 ? x1 : y1), out2 = alias == 0 ? z2 : (alias == 1 ? x2 : y2);
        N_VLinearSum(a, x1, b, y1, out1);
        N_VLinearSum(a, x2, b, y2, out2);
        CHECK(sameBits(out1, out2));
        ++compared;
        for (N_Vector v : {x1, y1, z1, x2, y2, z2}) N_VDestroy(v);
      }
  CHECK(compared == 6 * 8 * 3);
  std::mt19937 r1(5), r2(5);
  N_Vector x1 = spreadVector(n, ctx, r1, false), w1 = spreadVector(n, ctx, r1, false), id1 = spreadVector(n, ctx, r1, false),
           z1 = spreadVector(n, ctx, r1, false);
  N_Vector x2 = spreadVector(n, ctx, r2, true), w2 = spreadVector(n, ctx, r2, true), id2 = spreadVector(n, ctx, r2, true),
           z2 = spreadVector(n, ctx, r2, true);
  for (double c : {1.0, -1.0, 0.7}) {
    N_VScale(c, x1, z1), N_VScale(c, x2, z2);
    CHECK(sameBits(z1, z2));
    N_VScale(c, z1, z1), N_VScale(c, z2, z2);  // in place
    CHECK(sameBits(z1, z2));
  }
  N_VAbs(x1, z1), N_VAbs(x2, z2);
  CHECK(sameBits(z1, z2));
  N_VInv(x1, z1), N_VInv(x2, z2);
  CHECK(sameBits(z1, z2));
  N_VConst(-3.25, z1), N_VConst(-3.25, z2);
  CHECK(sameBits(z1, z2));
  // the norms are sums over 1001 terms of twenty decades: any reordering would change their last bits
  CHECK(sameBits(N_VWrmsNorm(x1, w1), N_VWrmsNorm(x2, w2)));
  CHECK(sameBits(N_VWrmsNormMask(x1, w1, id1), N_VWrmsNormMask(x2, w2, id2)));
  CHECK(sameBits(N_VWSqrSumLocal(x1, w1), N_VWSqrSumLocal(x2, w2)));
  CHECK(sameBits(N_VWSqrSumMaskLocal(x1, w1, id1), N_VWSqrSumMaskLocal(x2, w2, id2)));
  // and the compiled table is the one in use: it survives a clone (IDA's vectors are clones of y)
  N_Vector c2 = N_VClone(x2);
  CHECK(c2->ops->nvlinearsum == x2->ops->nvlinearsum);
  CHECK(c2->ops->nvlinearsum != x1->ops->nvlinearsum);
  for (N_Vector v : {x1, w1, id1, z1, x2, w2, id2, z2, c2}) N_VDestroy(v);
  SUNContext_Free(&ctx);
}

TEST_CASE("a verification with the compiled vector operations gives the frames of SUNDIALS' own to the bit", "[dae][ida_ops]") {
  const System& sys = test::shipped();
  const GaitKinematics kin = gaitKinematics(sys, defaultGait(60));
  VerifyOptions fast, own;
  own.sim.compiled_vector_ops = false;
  const VerifyResult a = verify(sys, kin, fast), b = verify(sys, kin, own);
  REQUIRE(a.replay.ok);
  REQUIRE(b.replay.ok);
  auto same = [](const SimResult& x, const SimResult& y) {
    if (x.frames.size() != y.frames.size() || x.stats.steps != y.stats.steps || x.stats.residual_evals != y.stats.residual_evals) return false;
    for (size_t k = 0; k < x.frames.size(); ++k)
      for (size_t i = 0; i < x.frames[k].bodies.size(); ++i) {
        const BodyState &p = x.frames[k].bodies[i], &q = y.frames[k].bodies[i];
        const double u[] = {p.c.x(), p.c.y(), p.th, p.v.x(), p.v.y(), p.w, p.a.x(), p.a.y(), p.wd};
        const double v[] = {q.c.x(), q.c.y(), q.th, q.v.x(), q.v.y(), q.w, q.a.x(), q.a.y(), q.wd};
        if (std::memcmp(u, v, sizeof u) != 0) return false;
      }
    return true;
  };
  CHECK(a.reference.stats.steps > 100);
  CHECK(same(a.reference, b.reference));
  CHECK(same(a.replay, b.replay));
}
