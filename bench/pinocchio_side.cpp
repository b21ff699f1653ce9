// Pinocchio's rnea on the same URDF and states as BM_RneaHumanExo, side by side (bench/CMakeLists.txt
// builds this file only when it finds Pinocchio; scripts/setup.sh installs it with HEXO_PINOCCHIO=1).
//
// Pinocchio parses models/human_exo.urdf itself (one model, ground fixed, the two planar roots and
// twelve revolute joints: nq = 20, nv = 18). hexo's random states are carried over joint by joint
// (matched by name):
//   planar root:  q = [x, y, cos th, sin th],  v = [R^T (xd, yd); thd],  a = [R^T (xdd, ydd) + thd (u_y, -u_x); thdd]
// (Pinocchio's planar velocity is in the child frame, u = R^T (xd, yd); its acceleration is the
// time derivative of that, which is hexo's spatial a_0 of forwardKinematics), revolute joints as
// they are. Before timing, every state's torques are compared with hexo's (the root's force rotated
// into the body frame): the two engines must agree, or the comparison would not be of one problem.
#include "bench_common.hpp"

#include <hexo/rnea.hpp>

#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

namespace hexo_bench {
namespace {

struct PinStates {
  std::vector<Eigen::VectorXd> q, v, a;
  double max_diff = 0;  // N m or N: the largest difference to hexo's torques over the states
};

/// hexo's state of one model, written into Pinocchio's vectors (see the top of the file).
void carryOver(const pinocchio::Model& pm, const hexo::Model& hm, const hexo::VecX<double>& q, const hexo::VecX<double>& qd,
               const hexo::VecX<double>& qdd, Eigen::VectorXd& pq, Eigen::VectorXd& pv, Eigen::VectorXd& pa) {
  for (int i = 0; i < hm.nb(); ++i) {
    const hexo::Body& b = hm.body(i);
    if (b.joint == hexo::JointType::Fixed) continue;
    if (!pm.existJointName(b.joint_name)) throw std::runtime_error("Pinocchio's model has no joint " + b.joint_name);
    const auto id = pm.getJointId(b.joint_name);
    const int iq = pm.idx_qs[id], iv = pm.idx_vs[id], j = b.idx_v;
    if (b.joint == hexo::JointType::Planar) {
      const double c = std::cos(q[j + 2]), s = std::sin(q[j + 2]), w = qd[j + 2];
      const double ux = c * qd[j] + s * qd[j + 1], uy = -s * qd[j] + c * qd[j + 1];
      pq.segment<4>(iq) << q[j], q[j + 1], c, s;
      pv.segment<3>(iv) << ux, uy, w;
      pa.segment<3>(iv) << c * qdd[j] + s * qdd[j + 1] + w * uy, -s * qdd[j] + c * qdd[j + 1] - w * ux, qdd[j + 2];
    } else {
      if (b.axis != 1) throw std::runtime_error("joint " + b.joint_name + " turns about -z: not carried over to Pinocchio");
      pq[iq] = q[j], pv[iv] = qd[j], pa[iv] = qdd[j];  // Pinocchio's RZ: about +z, as hexo's axis +1
    }
  }
}

/// The largest difference between hexo's torques of one model and Pinocchio's of the same joints.
double compare(const pinocchio::Model& pm, const hexo::Model& hm, const hexo::VecX<double>& q, const hexo::VecX<double>& tau_h,
               const Eigen::VectorXd& tau_p) {
  double d = 0;
  for (int i = 0; i < hm.nb(); ++i) {
    const hexo::Body& b = hm.body(i);
    if (b.joint == hexo::JointType::Fixed) continue;
    const int iv = pm.idx_vs[pm.getJointId(b.joint_name)], j = b.idx_v;
    if (b.joint == hexo::JointType::Planar) {
      const double c = std::cos(q[j + 2]), s = std::sin(q[j + 2]);
      d = std::max({d, std::abs(c * tau_h[j] + s * tau_h[j + 1] - tau_p[iv]), std::abs(-s * tau_h[j] + c * tau_h[j + 1] - tau_p[iv + 1]),
                    std::abs(tau_h[j + 2] - tau_p[iv + 2])});
    } else {
      d = std::max(d, std::abs(tau_h[j] - tau_p[iv]));
    }
  }
  return d;
}

struct Side {
  pinocchio::Model model;
  PinStates states;
};

const Side& side() {
  static const Side s = [] {
    Side out;
    pinocchio::urdf::buildModel(hexo::defaultModelPath(), out.model);
    out.model.gravity.linear() << 0, -9.81, 0;  // hexo's world: y up
    const hexo::System& sys = shipped();
    if (out.model.nv != sys.human.nv() + sys.exo.nv()) throw std::runtime_error("Pinocchio's model of the URDF has another size");
    pinocchio::Data data(out.model);
    hexo::Workspace<double> wh(sys.human), we(sys.exo);
    const States h(sys.human.nv());
    const States& e = h;  // BM_RneaHumanExo gives both models the same state
    for (size_t k = 0; k < h.q.size(); ++k) {
      Eigen::VectorXd q = Eigen::VectorXd::Zero(out.model.nq), v = Eigen::VectorXd::Zero(out.model.nv), a = v;
      carryOver(out.model, sys.human, h.q[k], h.v[k], h.a[k], q, v, a);
      carryOver(out.model, sys.exo, e.q[k], e.v[k], e.a[k], q, v, a);
      const Eigen::VectorXd tau = pinocchio::rnea(out.model, data, q, v, a);
      const hexo::VecX<double> th = hexo::rnea<double>(sys.human, wh, h.q[k], h.v[k], h.a[k]);
      const hexo::VecX<double> te = hexo::rnea<double>(sys.exo, we, e.q[k], e.v[k], e.a[k]);
      out.states.max_diff = std::max({out.states.max_diff, compare(out.model, sys.human, h.q[k], th, tau), compare(out.model, sys.exo, e.q[k], te, tau)});
      out.states.q.push_back(q), out.states.v.push_back(v), out.states.a.push_back(a);
    }
    return out;
  }();
  return s;
}

// Pinocchio's rnea on the whole human_exo.urdf (both models in one call: nv = 18), the states of
// BM_RneaHumanExo.
void BM_PinocchioRneaHumanExo(benchmark::State& st) {
  const Side& s = side();
  pinocchio::Data data(s.model);
  size_t k = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(pinocchio::rnea(s.model, data, s.states.q[k], s.states.v[k], s.states.a[k]).data());
    k = (k + 1) % s.states.q.size();
  }
}
BENCHMARK(BM_PinocchioRneaHumanExo);

}  // namespace

double pinocchioMaxTorqueDiff() { return side().states.max_diff; }

}  // namespace hexo_bench
