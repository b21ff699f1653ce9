// Newton-Euler against closed forms, the composite-rigid-body mass matrix, energy and
// momentum balance, autodiff vs finite differences, and a long-double cross-check.
#include "fixtures.hpp"

#include <hexo/crba.hpp>
#include <hexo/rnea.hpp>
#include <hexo/rnea_batch.hpp>
#include <hexo/system.hpp>

#include <catch2/catch.hpp>
#include <unsupported/Eigen/AutoDiff>

#include <algorithm>
#include <cmath>
#include <numbers>

using namespace hexo;
using hexo::test::randomVector;

namespace {
constexpr double g0 = 9.81;

/// Random trees of 11 bodies with each root kind, then the shipped wearer's and exo's models.
std::vector<Model> treesAndShippedModels() {
  std::vector<Model> models;
  for (JointType root : {JointType::Planar, JointType::Revolute, JointType::Fixed}) models.push_back(test::makeRandomTree(11, root));
  const System sys = loadSystem(HEXO_TEST_MODEL);
  models.push_back(sys.human), models.push_back(sys.exo);
  return models;
}
}  // namespace

TEST_CASE("single pendulum: tau = (I + m lc^2) qdd + m g lc cos q", "[rnea][closed-form]") {
  const double m = 2.3, lc = 0.41, I = 0.07;
  const Model model = test::makeSinglePendulum(m, lc, I);
  Workspace<double> ws(model);
  std::mt19937 rng(1);
  for (int k = 0; k < 20; ++k) {
    const VecX<double> q = randomVector(1, rng, 3.0), qd = randomVector(1, rng, 5.0), qdd = randomVector(1, rng, 20.0);
    const double expected = (I + m * lc * lc) * qdd[0] + m * g0 * lc * std::cos(q[0]);
    CHECK(rnea<double>(model, ws, q, qd, qdd)[0] == Approx(expected).epsilon(1e-12).margin(1e-12));
  }
}

TEST_CASE("double pendulum: closed-form Lagrangian torques", "[rnea][closed-form]") {
  const double m1 = 1.7, l1 = 0.55, lc1 = 0.23, I1 = 0.04, m2 = 0.9, lc2 = 0.31, I2 = 0.02;
  const Model model = test::makeDoublePendulum(m1, l1, lc1, I1, m2, lc2, I2);
  Workspace<double> ws(model);
  std::mt19937 rng(2);
  for (int k = 0; k < 20; ++k) {
    const VecX<double> q = randomVector(2, rng, 3.0), qd = randomVector(2, rng, 5.0), qdd = randomVector(2, rng, 20.0);
    const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
    const double M11 = I1 + I2 + m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2);
    const double M12 = I2 + m2 * (lc2 * lc2 + l1 * lc2 * c2);
    const double M22 = I2 + m2 * lc2 * lc2;
    const double h = m2 * l1 * lc2 * s2;
    const double g1 = (m1 * lc1 + m2 * l1) * g0 * std::cos(q[0]) + m2 * lc2 * g0 * std::cos(q[0] + q[1]);
    const double g2 = m2 * lc2 * g0 * std::cos(q[0] + q[1]);
    const double tau1 = M11 * qdd[0] + M12 * qdd[1] - h * (2 * qd[0] * qd[1] + qd[1] * qd[1]) + g1;
    const double tau2 = M12 * qdd[0] + M22 * qdd[1] + h * qd[0] * qd[0] + g2;
    const VecX<double>& tau = rnea<double>(model, ws, q, qd, qdd);
    CHECK(tau[0] == Approx(tau1).epsilon(1e-12).margin(1e-12));
    CHECK(tau[1] == Approx(tau2).epsilon(1e-12).margin(1e-12));
  }
}

TEST_CASE("rnea(q, qd, qdd) = M(q) qdd + rnea(q, qd, 0), M from CRBA", "[rnea][crba]") {
  for (JointType root : {JointType::Planar, JointType::Revolute, JointType::Fixed}) {
    const Model model = test::makeRandomTree(7, root);
    Workspace<double> ws(model);
    std::mt19937 rng(3);
    for (int k = 0; k < 10; ++k) {
      const int n = model.nv();
      const VecX<double> q = randomVector(n, rng, 2.0), qd = randomVector(n, rng, 3.0), qdd = randomVector(n, rng, 10.0);
      const Eigen::MatrixXd M = crba(model, ws, q);
      const VecX<double> h = rnea<double>(model, ws, q, qd, VecX<double>::Zero(n));
      const VecX<double> tau = rnea<double>(model, ws, q, qd, qdd);
      CHECK((tau - (M * qdd + h)).cwiseAbs().maxCoeff() < 1e-10 * (1 + tau.cwiseAbs().maxCoeff()));
      CHECK((M - M.transpose()).cwiseAbs().maxCoeff() < 1e-12);
      CHECK(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff() > 0);
    }
  }
}

TEST_CASE("power balance: tau . qd = d/dt (kinetic + potential energy)", "[rnea][energy]") {
  const Model model = test::makeRandomTree(11, JointType::Planar);
  const int n = model.nv();
  std::mt19937 rng(5);
  const VecX<double> A = randomVector(n, rng, 0.8), w = randomVector(n, rng, 4.0), ph = randomVector(n, rng, 3.0);
  // q(t) = A sin(w t + ph): analytic qd, qdd
  auto state = [&](double t, VecX<double>& q, VecX<double>& qd, VecX<double>& qdd) {
    q.resize(n), qd.resize(n), qdd.resize(n);
    for (int i = 0; i < n; ++i) {
      q[i] = A[i] * std::sin(w[i] * t + ph[i]);
      qd[i] = A[i] * w[i] * std::cos(w[i] * t + ph[i]);
      qdd[i] = -A[i] * w[i] * w[i] * std::sin(w[i] * t + ph[i]);
    }
  };
  Workspace<double> ws(model);
  auto energy = [&](double t) {
    VecX<double> q, qd, qdd;
    state(t, q, qd, qdd);
    forwardKinematics<double>(model, ws, q, qd, qdd);
    return kineticEnergy(model, ws) + potentialEnergy(model, ws);
  };
  for (double t : {0.1, 0.37, 0.9, 1.4}) {
    VecX<double> q, qd, qdd;
    state(t, q, qd, qdd);
    const double power = rnea<double>(model, ws, q, qd, qdd).dot(qd);
    const double dt = 1e-5;
    const double dEdt = (energy(t + dt) - energy(t - dt)) / (2 * dt);
    CHECK(power == Approx(dEdt).epsilon(1e-6).margin(1e-6));
  }
}

TEST_CASE("floating base: base force = total mass x (COM acceleration - g)", "[rnea][momentum]") {
  const Model model = test::makeRandomTree(13, JointType::Planar);
  const int n = model.nv();
  std::mt19937 rng(6);
  Workspace<double> ws(model);
  for (int k = 0; k < 5; ++k) {
    const VecX<double> q0 = randomVector(n, rng, 1.0), v0 = randomVector(n, rng, 2.0), a0 = randomVector(n, rng, 5.0);
    auto com = [&](double t) {
      const VecX<double> q = q0 + v0 * t + 0.5 * a0 * t * t;
      forwardKinematics<double>(model, ws, q, v0 + a0 * t, a0);
      return centerOfMass(model, ws);
    };
    const double dt = 1e-4;
    const Vec2<double> acom = (com(dt) - 2 * com(0) + com(-dt)) / (dt * dt);
    const VecX<double> tau = rnea<double>(model, ws, q0, v0, a0);
    const Vec2<double> expected = model.totalMass() * (acom - model.gravity());
    CHECK(tau[0] == Approx(expected.x()).epsilon(1e-5).margin(1e-5));
    CHECK(tau[1] == Approx(expected.y()).epsilon(1e-5).margin(1e-5));
  }
}

TEST_CASE("a motion's torques and base wrench do not change with the base's position or velocity", "[rnea][invariance]") {
  // Translation and Galilean invariance: moving the whole body, or setting it moving at a constant
  // velocity, changes no acceleration of any body, so neither the base's wrench (its force and its
  // moment about the root's origin, which moves with it) nor any joint's torque.
  std::vector<Model> models{test::makeRandomTree(13, JointType::Planar)};
  const System sys = loadSystem(HEXO_TEST_MODEL);
  models.push_back(sys.human), models.push_back(sys.exo);
  std::mt19937 rng(11);
  for (const Model& model : models) {
    const int n = model.nv();
    Workspace<double> ws(model);
    for (int k = 0; k < 5; ++k) {
      const VecX<double> q = randomVector(n, rng, 1.0), v = randomVector(n, rng, 2.0), a = randomVector(n, rng, 5.0);
      const VecX<double> tau = rnea<double>(model, ws, q, v, a);
      VecX<double> q2 = q, v2 = v;
      q2[0] += 0.37, q2[1] -= 0.21;  // the base moved
      v2[0] += 1.3, v2[1] -= 0.6;    // and set moving
      for (const auto& [qq, vv] : {std::pair{q2, v}, std::pair{q, v2}, std::pair{q2, v2}}) {
        const VecX<double> moved = rnea<double>(model, ws, qq, vv, a);
        INFO("model of " << n << " coordinates, sample " << k);
        CHECK((moved - tau).cwiseAbs().maxCoeff() <= 1e-12 * (1 + tau.cwiseAbs().maxCoeff()));
      }
    }
  }
}

TEST_CASE("rnea() with gravity carried in the accelerations gives the torques of the passes that add it per body", "[rnea][gravity]") {
  // two formulations of the same recursion: rnea() moves the world with -g and forms no world
  // poses; forwardKinematics() and backwardPass() (what the pipelines call) rotate g into each body
  const std::vector<Model> models = treesAndShippedModels();
  std::mt19937 rng(8);
  for (const Model& model : models) {
    const int n = model.nv();
    Workspace<double> ws(model), wp(model);
    for (int rep = 0; rep < 20; ++rep) {
      const VecX<double> q = randomVector(n, rng, 3.0), qd = randomVector(n, rng, 5.0), qdd = randomVector(n, rng, 20.0);
      forwardKinematics<double>(model, wp, q, qd, qdd);
      clearExternalForces(wp);
      const VecX<double>& passes = backwardPass(model, wp);
      const VecX<double>& folded = rnea<double>(model, ws, q, qd, qdd);
      // round-off: the same sums in another order (torques up to about 1e3 N m here)
      CHECK((folded - passes).cwiseAbs().maxCoeff() <= 1e-12 * (1 + passes.cwiseAbs().maxCoeff()));
      // and gravity matters in the comparison: it moves these torques by far more than the bound
      const VecX<double> z = VecX<double>::Zero(n);
      forwardKinematics<double>(model, wp, q, z, z);
      clearExternalForces(wp);
      CHECK(backwardPass(model, wp).cwiseAbs().maxCoeff() > 1e-3);
    }
  }
}

TEST_CASE("external force: a point force on a leaf shows up as J^T F", "[rnea][external]") {
  const Model model = test::makeRandomTree(17, JointType::Planar);
  const int n = model.nv();
  std::mt19937 rng(8);
  Workspace<double> ws(model);
  const VecX<double> q = randomVector(n, rng, 1.0), qd = randomVector(n, rng, 2.0), qdd = randomVector(n, rng, 5.0);
  const int foot = model.find("foot_l");
  const Vec2<double> p_B(0.05, -0.03), F(30.0, 250.0);
  // Jacobian of the point by central differences of its position
  Eigen::MatrixXd J(2, n);
  for (int i = 0; i < n; ++i) {
    VecX<double> dq = VecX<double>::Zero(n);
    dq[i] = 1e-6;
    forwardKinematics<double>(model, ws, q + dq, qd, qdd);
    const Vec2<double> pp = pointPosition(ws, foot, p_B);
    forwardKinematics<double>(model, ws, q - dq, qd, qdd);
    const Vec2<double> pm = pointPosition(ws, foot, p_B);
    J.col(i) = (pp - pm) / 2e-6;
  }
  const VecX<double> tau0 = rnea<double>(model, ws, q, qd, qdd);
  forwardKinematics<double>(model, ws, q, qd, qdd);
  clearExternalForces(ws);
  addWorldForce<double>(ws, foot, F, pointPosition(ws, foot, p_B));
  const VecX<double> tau1 = backwardPass(model, ws);
  CHECK(((tau0 - tau1) - J.transpose() * F).cwiseAbs().maxCoeff() < 1e-6);
  const std::vector<Vec3<double>> f1 = ws.f;

  // the same force added after the pass (one walk to the root) gives the same torques and joint
  // forces as the pass that had it from the start
  forwardKinematics<double>(model, ws, q, qd, qdd);
  clearExternalForces(ws);
  backwardPass(model, ws);
  addWorldForceAfterPass<double>(model, ws, foot, F, pointPosition(ws, foot, p_B));
  CHECK((ws.tau - tau1).cwiseAbs().maxCoeff() < 1e-10);
  for (size_t k = 0; k < f1.size(); ++k) CHECK((ws.f[k] - f1[k]).cwiseAbs().maxCoeff() < 1e-10);
  // and with a free moment on a body in the middle of the tree, against a full pass
  const int mid = model.nb() / 2;
  addWorldForceAfterPass<double>(model, ws, mid, Vec2<double>(-12.0, 40.0), Vec2<double>(0.3, 0.9), 7.5);
  const VecX<double> tau2 = ws.tau;
  const VecX<double> tau2_full = backwardPass(model, ws);  // f_ext now holds both forces
  CHECK((tau2 - tau2_full).cwiseAbs().maxCoeff() < 1e-10);
}

TEST_CASE("autodiff d(tau)/dq matches central finite differences", "[rnea][autodiff]") {
  using AD = Eigen::AutoDiffScalar<Eigen::VectorXd>;
  const Model model = test::makeRandomTree(19, JointType::Planar);
  const int n = model.nv();
  std::mt19937 rng(9);
  const VecX<double> q = randomVector(n, rng, 1.0), qd = randomVector(n, rng, 2.0), qdd = randomVector(n, rng, 5.0);
  VecX<AD> qa(n), qda(n), qdda(n);
  for (int i = 0; i < n; ++i) {
    qa[i] = AD(q[i], n, i);
    qda[i] = AD(qd[i], Eigen::VectorXd::Zero(n));
    qdda[i] = AD(qdd[i], Eigen::VectorXd::Zero(n));
  }
  Workspace<AD> wsa(model);
  const VecX<AD> taua = rnea<AD>(model, wsa, qa, qda, qdda);
  Workspace<double> ws(model);
  const double h = 1e-6;
  for (int i = 0; i < n; ++i) {
    VecX<double> dq = VecX<double>::Zero(n);
    dq[i] = h;
    const VecX<double> tp = rnea<double>(model, ws, q + dq, qd, qdd);
    const VecX<double> tm = rnea<double>(model, ws, q - dq, qd, qdd);
    const VecX<double> fd = (tp - tm) / (2 * h);
    for (int r = 0; r < n; ++r) {
      CHECK(taua[r].value() == Approx(rnea<double>(model, ws, q, qd, qdd)[r]).epsilon(1e-12));
      // central differences are accurate to O(h^2) plus roundoff ~1e-16/h: ~1e-8 relative
      CHECK(taua[r].derivatives()[i] == Approx(fd[r]).epsilon(1e-6).margin(1e-6));
    }
  }
}

TEST_CASE("long double and double recursions agree", "[rnea][scalar]") {
  const Model model = test::makeRandomTree(23, JointType::Planar);
  const int n = model.nv();
  std::mt19937 rng(10);
  const VecX<double> q = randomVector(n, rng, 1.0), qd = randomVector(n, rng, 2.0), qdd = randomVector(n, rng, 5.0);
  Workspace<double> ws(model);
  Workspace<long double> wsl(model);
  const VecX<double> t = rnea<double>(model, ws, q, qd, qdd);
  const VecX<long double> tl = rnea<long double>(model, wsl, q.cast<long double>(), qd.cast<long double>(),
                                                  qdd.cast<long double>());
  for (int i = 0; i < n; ++i) CHECK(std::abs(static_cast<double>(tl[i]) - t[i]) < 1e-12 * (1 + std::abs(t[i])));
}

TEST_CASE("sinCos: sin and cos within a few ulp of libm's, the packs' lanes the double's", "[rnea][sincos]") {
  // the joint transforms' sines and cosines (sincos.hpp); libm's are within 1 ulp of the exact
  // values, fdlibm's kernels within 1 ulp: the two within 2.5e-16 of each other (|sin| <= 1)
  std::mt19937 rng(12);
  double worst = 0;
  for (double range : {1.0, 4.0, 40.0, 1e3, 1e5}) {
    std::uniform_real_distribution<double> u(-range, range);
    for (int k = 0; k < 20000; ++k) {
      Pack<4> x, s, c;
      for (int i = 0; i < 4; ++i) x[i] = u(rng);
      sinCos(x, s, c);
      for (int i = 0; i < 4; ++i) {
        double sd = 0, cd = 0;
        sinCos(x[i], sd, cd);
        worst = std::max({worst, std::abs(sd - std::sin(x[i])), std::abs(cd - std::cos(x[i]))});
        CHECK((s[i] == sd && c[i] == cd));  // a lane computes what the double computes
      }
    }
  }
  CHECK(worst <= 2.5e-16);
  CHECK(worst > 0);  // not libm itself
  // the quadrants' boundaries and signs, exactly where they are exact
  double s = 1, c = 1;
  sinCos(0.0, s, c);
  CHECK((s == 0 && c == 1));
  for (int n = -8; n <= 8; ++n) {
    const double x = n * std::numbers::pi / 2;
    sinCos(x, s, c);
    CHECK(std::abs(s - std::sin(x)) <= 2.5e-16);
    CHECK(std::abs(c - std::cos(x)) <= 2.5e-16);
  }
  // beyond the kernel's range, and a non-finite angle: libm's values
  for (double x : {2e5, -3.7e9, 1e300}) {
    sinCos(x, s, c);
    CHECK((s == std::sin(x) && c == std::cos(x)));
  }
  sinCos(std::nan(""), s, c);
  CHECK((std::isnan(s) && std::isnan(c)));
  Pack<4> x(0.5), ps, pc;
  x[2] = 1e7;
  sinCos(x, ps, pc);
  CHECK((ps[2] == std::sin(1e7) && pc[2] == std::cos(1e7) && ps[1] == ps[0]));
}

TEST_CASE("sinCosPacks: every count of angles, each the double's sinCos, the padding within the workspace", "[rnea][sincos]") {
  // the recursion's sines and cosines run eight lanes a pack (src/sincos_packs.cpp), the last pack
  // stored whole: each of n angles must get sinCos's bits, and nothing past the padded size changes
  constexpr int L = detail::kSinCosLanes;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-4, 4);
  for (int n = 1; n <= 3 * L + 1; ++n) {
    const int padded = (n + L - 1) / L * L;
    std::vector<double> x(static_cast<size_t>(n)), s(static_cast<size_t>(padded + 1), 7.0), c = s;
    for (double& xi : x) xi = u(rng);
    x[static_cast<size_t>(n / 2)] = 3e5;  // beyond the kernel: libm's
    detail::sinCosPacks(x.data(), n, s.data(), c.data());
    for (int i = 0; i < n; ++i) {
      double sd = 0, cd = 0;
      sinCos(x[static_cast<size_t>(i)], sd, cd);
      CHECK((s[static_cast<size_t>(i)] == sd && c[static_cast<size_t>(i)] == cd));
    }
    CHECK((s[static_cast<size_t>(padded)] == 7.0 && c[static_cast<size_t>(padded)] == 7.0));
  }
  // the workspace holds the packs from the first angle on, for every root kind and chain length
  // (the sanitizer build, tests/CMakeLists.txt, would also see a write past it in forwardKinematics)
  for (JointType root : {JointType::Planar, JointType::Revolute, JointType::Fixed})
    for (int nb = 1; nb <= 2 * L + 2; ++nb) {
      std::vector<Body> b;
      for (int i = 0; i < nb; ++i)
        b.push_back(test::makeLink("link" + std::to_string(i), i - 1, i == 0 ? root : JointType::Revolute,
                                   Transform2<double>::fromAngle(0.1 * i, {0.0, i == 0 ? 0.0 : -0.3}), 1.0, {0.0, -0.1}, 0.01, 1));
      const Model m(std::move(b), "chain");
      Workspace<double> ws(m);
      const int angles = m.nq() - m.firstAngle();
      CHECK(ws.sin_q.size() >= m.firstAngle() + (angles + L - 1) / L * L);
      CHECK(ws.sin_q.size() == ws.cos_q.size());
      const VecX<double> q = VecX<double>::Constant(m.nq(), 0.3), z = VecX<double>::Zero(m.nv());
      forwardKinematics<double>(m, ws, q, z, z);
      double s03 = 0, c03 = 0;
      sinCos(0.3, s03, c03);
      for (int i = m.firstAngle(); i < m.nq(); ++i) CHECK((ws.sin_q[i] == s03 && ws.cos_q[i] == c03));
    }
}

TEMPLATE_TEST_CASE_SIG("the batch recursion (2 or 4 samples a pass) gives each sample the single call's torques", "[rnea][batch]",
                       ((int W), W), 2, 4) {
  // random trees of each root kind and the shipped wearer's and exo's models; states of the
  // scale of walking and beyond (|q| < 3 rad, |qd| < 5 rad/s, |qdd| < 20 rad/s^2). W = 2 and 4 run
  // the pass of src/rnea_batch.cpp (its x86-64-v3 clone, AVX2 and FMA, on a CPU that has them)
  const std::vector<Model> models = treesAndShippedModels();
  std::mt19937 rng(5);
  for (const Model& model : models) {
    const int n = model.nv();
    Workspace<double> ws(model);
    RneaBatch<W> batch(model);
    Eigen::MatrixXd q(n, W), qd(n, W), qdd(n, W), tau(n, W);
    for (int rep = 0; rep < 10; ++rep) {
      for (int k = 0; k < W; ++k) q.col(k) = randomVector(n, rng, 3.0), qd.col(k) = randomVector(n, rng, 5.0), qdd.col(k) = randomVector(n, rng, 20.0);
      batch.compute(q, qd, qdd, tau);
      for (int k = 0; k < W; ++k) {
        const VecX<double> qk = q.col(k), qdk = qd.col(k), qddk = qdd.col(k);
        const VecX<double>& single = rnea<double>(model, ws, qk, qdk, qddk);
        // round-off: each lane runs the double recursion's operations in its order
        CHECK((tau.col(k) - single).cwiseAbs().maxCoeff() <= 1e-12 * (1 + single.cwiseAbs().maxCoeff()));
      }
    }
    // a cycle's tables (a sample a row, as GaitKinematics keeps them), W rows a pass, the last pass
    // part-filled: 2W + 1 rows, given as the middle rows of a taller table (an outer stride of its own)
    const int rows = 2 * W + 1;
    Eigen::MatrixXd Q(rows + 3, n), Qd(rows + 3, n), Qdd(rows + 3, n), T = Eigen::MatrixXd::Constant(rows + 3, n, -7.0);
    for (int k = 0; k < rows + 3; ++k)
      Q.row(k) = randomVector(n, rng, 3.0).transpose(), Qd.row(k) = randomVector(n, rng, 5.0).transpose(), Qdd.row(k) = randomVector(n, rng, 20.0).transpose();
    batch.computeTable(Q.middleRows(1, rows), Qd.middleRows(1, rows), Qdd.middleRows(1, rows), T.middleRows(1, rows));
    for (int k = 1; k <= rows; ++k) {
      const VecX<double> qk = Q.row(k).transpose(), qdk = Qd.row(k).transpose(), qddk = Qdd.row(k).transpose();
      const VecX<double>& single = rnea<double>(model, ws, qk, qdk, qddk);
      CHECK((T.row(k).transpose() - single).cwiseAbs().maxCoeff() <= 1e-12 * (1 + single.cwiseAbs().maxCoeff()));
    }
    // the rows outside the block are left as they were
    CHECK((T.row(0).array() == -7.0).all());
    CHECK((T.bottomRows(2).array() == -7.0).all());
  }
}
