// The absolute-coordinate DAE of dae.hpp on SUNDIALS IDA (6.4).
#include <hexo/dae.hpp>
#include <hexo/errors.hpp>

#include "ida_ops.hpp"

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

namespace hexo {

namespace {

struct Rot {
  double c = 1, s = 0;
  Vec2<double> operator*(const Vec2<double>& p) const { return {c * p.x() - s * p.y(), s * p.x() + c * p.y()}; }
};

/// Everything the residual needs, sized once before IDAInit: the residual allocates nothing.
class Dae {
 public:
  explicit Dae(const DaeModel& m, double alpha) : m_(m), alpha_(alpha) {
    const size_t nb = m.bodies.size();
    R_.resize(nb), F_.resize(nb), M_.resize(nb);
    int k = 6 * static_cast<int>(nb);
    for (const DaeJoint& j : m.joints) {
      if (j.child < 0 || j.child >= static_cast<int>(nb) || j.parent >= static_cast<int>(nb) || j.parent == j.child)
        throw InputError("DAE joint '" + j.name + "': body index out of range");
      if ((j.drive == Drive::Motion && j.reference.empty()) || (j.drive == Drive::Torque && j.torque.empty()))
        throw InputError("DAE joint '" + j.name + "': drive without its spline");
      lam_.push_back(k);
      k += 2;
      mu_.push_back(j.drive == Drive::Motion ? k++ : -1);
    }
    for (const DaeAngleDrive& d : m.angle_drives) {
      if (d.body < 0 || d.body >= static_cast<int>(nb)) throw InputError("DAE angle drive: body index out of range");
      if ((d.drive == Drive::Motion && d.reference.empty()) || (d.drive == Drive::Torque && d.moment.empty()))
        throw InputError("DAE angle drive: drive without its spline");
      amu_.push_back(d.drive == Drive::Motion ? k++ : -1);
    }
    for (const DaeSupport& s : m.supports)
      if (s.body < 0 || s.body >= static_cast<int>(nb) || (s.drive == Drive::Motion && (s.x_ref.empty() || s.y_ref.empty())) ||
          (s.drive == Drive::Torque && (s.fx.empty() || s.fy.empty())))
        throw InputError("DAE support: body index out of range or drive without its splines");
    for (const DaeSpring& s : m.springs)
      if (s.a < 0 || s.b < 0 || s.a >= static_cast<int>(nb) || s.b >= static_cast<int>(nb))
        throw InputError("DAE spring '" + s.name + "': body index out of range");
    n_ = k;
    tt_.joint_ref.assign(m.joints.size(), {0, 0, 0}), tt_.joint_torque.assign(m.joints.size(), 0);
    tt_.angle_ref.assign(m.angle_drives.size(), {0, 0, 0}), tt_.angle_moment.assign(m.angle_drives.size(), 0);
    tt_.spring_offset.assign(m.springs.size(), {Vec2<double>::Zero(), Vec2<double>::Zero()});
    tt_.support.assign(m.supports.size(), {Vec2<double>::Zero(), Vec2<double>::Zero()});
    buildColumnGroups();
  }

  /// Jacobian dF/dy + cj dF/dyp by difference quotients, several columns at a time: columns that
  /// touch disjoint sets of equations share one residual evaluation (a greedy colouring of the
  /// structural sparsity: a body's state touches its own equations, its joints' constraints and
  /// the bodies it is tied to by joints or springs).
  /// Dense (column-major, leading dimension ldJ) or, with J == nullptr, into the CSC matrix S.
  void jacobian(double t, double cj, const double* y, const double* yp, const double* r0, double* J, int ldJ, SUNMatrix S = nullptr) {
    std::copy(y, y + n_, yw_.begin());
    std::copy(yp, yp + n_, ypw_.begin());
    sunindextype* colptr = nullptr;
    sunindextype* rowval = nullptr;
    double* data = nullptr;
    if (S) {
      colptr = SUNSparseMatrix_IndexPointers(S), rowval = SUNSparseMatrix_IndexValues(S), data = SUNSparseMatrix_Data(S);
      sunindextype k = 0;
      for (int c = 0; c < n_; ++c) {
        colptr[c] = k;
        for (int row : rows_[static_cast<size_t>(c)]) rowval[k++] = row;
      }
      colptr[n_] = k;
    } else {
      for (int k = 0; k < n_ * ldJ; ++k) J[k] = 0;
    }
    for (const std::vector<int>& group : groups_) {
      for (int c : group) {
        const double d = 1.5e-8 * std::max(std::abs(y[c]), 0.01);
        delta_[static_cast<size_t>(c)] = d;
        yw_[static_cast<size_t>(c)] += d;
        ypw_[static_cast<size_t>(c)] += cj * d;
      }
      residual(t, yw_.data(), ypw_.data(), rw_.data());
      for (int c : group) {
        sunindextype k = S ? colptr[c] : 0;
        for (int row : rows_[static_cast<size_t>(c)]) {
          const double v = (rw_[static_cast<size_t>(row)] - r0[row]) / delta_[static_cast<size_t>(c)];
          if (S)
            data[k++] = v;
          else
            J[static_cast<size_t>(c) * static_cast<size_t>(ldJ) + static_cast<size_t>(row)] = v;
        }
        yw_[static_cast<size_t>(c)] = y[c];
        ypw_[static_cast<size_t>(c)] = yp[c];
      }
    }
  }
  long nonZeros() const {
    long k = 0;
    for (const auto& r : rows_) k += static_cast<long>(r.size());
    return k;
  }
  int size() const { return n_; }
  int nbodies() const { return static_cast<int>(m_.bodies.size()); }

  /// Residual r(t, y, yp); returns false if a value is not finite.
  bool residual(double t, const double* y, const double* yp, double* r) {
    timeTerms(t);  // the drives' references, given torques, offsets and supports at t (read below and in applyForces)
    const int nb = nbodies();
    for (int b = 0; b < nb; ++b) {
      const double* s = y + 6 * b;
      R_[static_cast<size_t>(b)] = Rot{std::cos(s[2]), std::sin(s[2])};
      F_[static_cast<size_t>(b)] = m_.bodies[static_cast<size_t>(b)].mass * m_.gravity;
      M_[static_cast<size_t>(b)] = 0;
    }
    applyForces(y, nullptr);
    // joints
    for (size_t ji = 0; ji < m_.joints.size(); ++ji) {
      const DaeJoint& j = m_.joints[ji];
      const Vec2<double> lam(y[lam_[ji]], y[lam_[ji] + 1]);
      // kinematics of the joint point on each side
      Vec2<double> qP = j.a_P, vP = Vec2<double>::Zero(), aP = Vec2<double>::Zero();
      double thP = 0, wP = 0, wdP = 0;
      if (j.parent >= 0) {
        const double* s = y + 6 * j.parent;
        const double* sd = yp + 6 * j.parent;
        const Vec2<double> ra = R_[static_cast<size_t>(j.parent)] * j.a_P;
        qP = Vec2<double>(s[0], s[1]) + ra;
        vP = Vec2<double>(s[3], s[4]) + wcross(s[5], ra);
        aP = Vec2<double>(sd[3], sd[4]) + wcross(sd[5], ra) - s[5] * s[5] * ra;
        thP = s[2], wP = s[5], wdP = sd[5];
        F_[static_cast<size_t>(j.parent)] += lam;
        M_[static_cast<size_t>(j.parent)] += cross2(ra, lam);
      }
      const double* s = y + 6 * j.child;
      const double* sd = yp + 6 * j.child;
      const Vec2<double> rc = R_[static_cast<size_t>(j.child)] * j.a_C;
      const Vec2<double> qC = Vec2<double>(s[0], s[1]) + rc;
      const Vec2<double> vC = Vec2<double>(s[3], s[4]) + wcross(s[5], rc);
      const Vec2<double> aC = Vec2<double>(sd[3], sd[4]) + wcross(sd[5], rc) - s[5] * s[5] * rc;
      F_[static_cast<size_t>(j.child)] -= lam;
      M_[static_cast<size_t>(j.child)] -= cross2(rc, lam);
      // g'' + 2 alpha g' + alpha^2 g = 0
      const Vec2<double> cg = (aP - aC) + 2 * alpha_ * (vP - vC) + alpha_ * alpha_ * (qP - qC);
      r[lam_[ji]] = cg.x();
      r[lam_[ji] + 1] = cg.y();
      if (j.drive == Drive::Motion) {
        const double mu = y[mu_[ji]];
        M_[static_cast<size_t>(j.child)] += mu;
        if (j.parent >= 0) M_[static_cast<size_t>(j.parent)] -= mu;
        const auto& [q, qd, qdd] = tt_.joint_ref[ji];
        const double h = s[2] - thP - j.theta0 - j.axis * q, hd = s[5] - wP - j.axis * qd, hdd = sd[5] - wdP - j.axis * qdd;
        r[mu_[ji]] = hdd + 2 * alpha_ * hd + alpha_ * alpha_ * h;
      }
    }
    for (size_t di = 0; di < m_.angle_drives.size(); ++di) {
      const DaeAngleDrive& d = m_.angle_drives[di];
      if (d.drive != Drive::Motion) continue;
      const double mu = y[amu_[di]];
      M_[static_cast<size_t>(d.body)] += mu;
      const auto& [q, qd, qdd] = tt_.angle_ref[di];
      const double* s = y + 6 * d.body;
      const double* sd = yp + 6 * d.body;
      r[amu_[di]] = (sd[5] - qdd) + 2 * alpha_ * (s[5] - qd) + alpha_ * alpha_ * (s[2] - d.theta0 - q);
    }
    // kinematics and Newton-Euler about the centre of mass
    bool finite = true;
    for (int b = 0; b < nb; ++b) {
      const double* s = y + 6 * b;
      const double* sd = yp + 6 * b;
      const DaeBody& body = m_.bodies[static_cast<size_t>(b)];
      double* rb = r + 6 * b;
      rb[0] = sd[0] - s[3];
      rb[1] = sd[1] - s[4];
      rb[2] = sd[2] - s[5];
      rb[3] = body.mass * sd[3] - F_[static_cast<size_t>(b)].x();
      rb[4] = body.mass * sd[4] - F_[static_cast<size_t>(b)].y();
      rb[5] = body.inertia * sd[5] - M_[static_cast<size_t>(b)];
      for (int i = 0; i < 6; ++i) finite = finite && std::isfinite(rb[i]);
    }
    return finite;
  }

  /// External forces (contact, drives, springs); with `frame`, also records them.
  /// The time terms (timeTerms) must hold the time of y already.
  void applyForces(const double* y, SimFrame* frame) {
    size_t ci = 0;
    for (int b = 0; b < nbodies(); ++b) {
      const double* s = y + 6 * b;
      const Vec2<double> c(s[0], s[1]), v(s[3], s[4]);
      for (const DaeContact& k : m_.bodies[static_cast<size_t>(b)].contacts) {
        const Vec2<double> rp = R_[static_cast<size_t>(b)] * k.p;
        const Vec2<double> vc = v + wcross(s[5], rp);
        const Vec2<double> bottom = c + rp - Vec2<double>(0, k.radius);
        // the material point at the sphere's bottom slips at vc.x + w r
        const Vec2<double> Fg = contactForce(m_.contact, bottom.y(), vc.y(), vc.x() + s[5] * k.radius - m_.contact.ground_speed);
        F_[static_cast<size_t>(b)] += Fg;
        M_[static_cast<size_t>(b)] += cross2(Vec2<double>(bottom - c), Fg);
        if (frame) frame->contact_force[ci] = Fg, frame->contact_point[ci] = bottom;
        ++ci;
      }
    }
    for (size_t ji = 0; ji < m_.joints.size(); ++ji) {
      const DaeJoint& j = m_.joints[ji];
      if (j.drive != Drive::Torque) continue;
      const double tau = tt_.joint_torque[ji];
      const double m = j.axis * tau;
      M_[static_cast<size_t>(j.child)] += m;
      if (j.parent >= 0) M_[static_cast<size_t>(j.parent)] -= m;
      if (frame) frame->joint_torque[ji] = tau;
    }
    for (size_t di = 0; di < m_.angle_drives.size(); ++di)
      if (m_.angle_drives[di].drive == Drive::Torque) M_[static_cast<size_t>(m_.angle_drives[di].body)] += tt_.angle_moment[di];
    for (size_t si = 0; si < m_.springs.size(); ++si) {
      const DaeSpring& sp = m_.springs[si];
      const double* sa = y + 6 * sp.a;
      const double* sb = y + 6 * sp.b;
      const Rot& Ra = R_[static_cast<size_t>(sp.a)];
      const Rot& Rb = R_[static_cast<size_t>(sp.b)];
      const Vec2<double> ra = Ra * sp.p_a, rb = Rb * sp.p_b, r0 = Ra * sp.r0_a;
      const Vec2<double> pa = Vec2<double>(sa[0], sa[1]) + ra, pb = Vec2<double>(sb[0], sb[1]) + rb;
      const Vec2<double> va = Vec2<double>(sa[3], sa[4]) + wcross(sa[5], ra), vb = Vec2<double>(sb[3], sb[4]) + wcross(sb[5], rb);
      const Vec2<double>&o = tt_.spring_offset[si][0], &od = tt_.spring_offset[si][1];
      const Vec2<double> Fb = -sp.stiffness * (pb - pa - r0 - o) - sp.damping * (vb - va - wcross(sa[5], r0) - od);
      const Vec2<double> mid = 0.5 * (pa + pb);
      F_[static_cast<size_t>(sp.b)] += Fb;
      M_[static_cast<size_t>(sp.b)] += cross2(Vec2<double>(mid - Vec2<double>(sb[0], sb[1])), Fb);
      F_[static_cast<size_t>(sp.a)] -= Fb;
      M_[static_cast<size_t>(sp.a)] -= cross2(Vec2<double>(mid - Vec2<double>(sa[0], sa[1])), Fb);
      if (frame) frame->spring_force[si] = Fb;
    }
    for (size_t k = 0; k < m_.supports.size(); ++k) {
      const DaeSupport& sp = m_.supports[k];
      if (sp.drive == Drive::Free) continue;
      const double* s = y + 6 * sp.body;
      const Vec2<double> r = R_[static_cast<size_t>(sp.body)] * sp.p;
      const Vec2<double> p = Vec2<double>(s[0], s[1]) + r;
      Vec2<double> F;
      const std::array<Vec2<double>, 2>& ref = tt_.support[k];
      if (sp.drive == Drive::Motion) {
        const Vec2<double> v = Vec2<double>(s[3], s[4]) + wcross(s[5], r);
        F = sp.stiffness * (ref[0] - p) + sp.damping * (ref[1] - v);
      } else {
        F = ref[0];
      }
      F_[static_cast<size_t>(sp.body)] += F;
      M_[static_cast<size_t>(sp.body)] += cross2(r, F);
      if (frame) frame->support_force[k] = F, frame->support_point[k] = p;
    }
  }

  void record(double t, const double* y, const double* yp, SimFrame& f) {
    timeTerms(t);
    const int nb = nbodies();
    f.t = t;
    f.bodies.resize(static_cast<size_t>(nb));
    size_t ncontacts = 0;
    for (const DaeBody& b : m_.bodies) ncontacts += b.contacts.size();
    f.contact_force.resize(ncontacts), f.contact_point.resize(ncontacts), f.spring_force.resize(m_.springs.size());
    f.support_force.assign(m_.supports.size(), Vec2<double>::Zero()), f.support_point.assign(m_.supports.size(), Vec2<double>::Zero());
    for (int b = 0; b < nb; ++b) {
      const double* s = y + 6 * b;
      const double* sd = yp + 6 * b;
      BodyState& bs = f.bodies[static_cast<size_t>(b)];
      bs.c = {s[0], s[1]}, bs.th = s[2], bs.v = {s[3], s[4]}, bs.w = s[5], bs.a = {sd[3], sd[4]}, bs.wd = sd[5];
      R_[static_cast<size_t>(b)] = Rot{std::cos(s[2]), std::sin(s[2])};
      F_[static_cast<size_t>(b)].setZero();
      M_[static_cast<size_t>(b)] = 0;
    }
    f.joint_force.resize(m_.joints.size()), f.joint_torque.assign(m_.joints.size(), 0.0);
    applyForces(y, &f);
    for (size_t ji = 0; ji < m_.joints.size(); ++ji) {
      const DaeJoint& j = m_.joints[ji];
      f.joint_force[ji] = {y[lam_[ji]], y[lam_[ji] + 1]};
      if (j.drive == Drive::Motion) f.joint_torque[ji] = j.axis * y[mu_[ji]];
    }
    f.angle_moment.resize(m_.angle_drives.size());
    for (size_t di = 0; di < m_.angle_drives.size(); ++di) {
      const DaeAngleDrive& d = m_.angle_drives[di];
      f.angle_moment[di] = d.drive == Drive::Motion ? y[amu_[di]] : (d.drive == Drive::Torque ? tt_.angle_moment[di] : 0.0);
    }
  }

  /// Given positions and velocities in y, makes the accelerations (in yp) and the multipliers (in
  /// y) consistent: the residual is affine in them, so one linear solve does it exactly.
  /// Its matrix comes column group by column group (the Jacobian's colouring): a unit step in
  /// every unknown of a group changes disjoint rows, each by its exact matrix entry.
  /// Returns the largest residual left.
  double makeConsistent(double t, double* y, double* yp) {
    const int nb = nbodies(), n = size();
    for (int b = 0; b < nb; ++b)
      for (int i = 0; i < 3; ++i) yp[6 * b + i] = y[6 * b + 3 + i];
    // unknown k is entry col_[k] of yp (an acceleration) or of y (a multiplier); its equation is row col_[k]
    auto unknown = [&](int k) { return (k < 3 * nb ? yp : y) + col_[static_cast<size_t>(k)]; };
    residual(t, y, yp, r0_.data());
    for (int k = 0; k < nu_; ++k) b_[k] = -r0_[static_cast<size_t>(col_[static_cast<size_t>(k)])];
    for (const std::vector<int>& group : u_groups_) {
      for (int k : group) *unknown(k) += 1.0;
      residual(t, y, yp, r1_.data());
      for (int k : group) {
        *unknown(k) -= 1.0;
        for (int row : rows_[static_cast<size_t>(col_[static_cast<size_t>(k)])]) {
          const int e = eq_of_row_[static_cast<size_t>(row)];
          if (e >= 0) A_(e, k) = r1_[static_cast<size_t>(row)] - r0_[static_cast<size_t>(row)];
        }
      }
    }
    lu_.compute(A_);
    x_ = lu_.solve(b_);
    for (int k = 0; k < nu_; ++k) *unknown(k) += x_[k];
    residual(t, y, yp, r0_.data());
    double worst = 0;
    for (int i = 0; i < n; ++i) worst = std::max(worst, std::abs(r0_[static_cast<size_t>(i)]));
    return std::isfinite(worst) ? worst : 1e300;
  }

  /// What depends on t alone: the motion drives' references, the given torques and moments, the
  /// springs' rest offsets, the supports' paths or forces (splines all). IDA evaluates the residual
  /// many times at one t (each Jacobian's column groups, each Newton iteration): they are evaluated
  /// once per t, the same values (and bits) as evaluated at each call.
  void timeTerms(double t) {
    if (t == tt_.t) return;
    for (size_t ji = 0; ji < m_.joints.size(); ++ji) {
      const DaeJoint& j = m_.joints[ji];
      if (j.drive == Drive::Motion) {
        auto& [q, qd, qdd] = tt_.joint_ref[ji];
        j.reference.eval3(t, q, qd, qdd);
      } else if (j.drive == Drive::Torque) {
        tt_.joint_torque[ji] = j.torque.value(t);
      }
    }
    for (size_t di = 0; di < m_.angle_drives.size(); ++di) {
      const DaeAngleDrive& d = m_.angle_drives[di];
      if (d.drive == Drive::Motion) {
        auto& [q, qd, qdd] = tt_.angle_ref[di];
        d.reference.eval3(t, q, qd, qdd);
      } else if (d.drive == Drive::Torque) {
        tt_.angle_moment[di] = d.moment.value(t);
      }
    }
    for (size_t si = 0; si < m_.springs.size(); ++si) {
      const DaeSpring& sp = m_.springs[si];
      Vec2<double>&o = tt_.spring_offset[si][0], &od = tt_.spring_offset[si][1];
      if (!sp.offset_x.empty()) {
        double dd;
        sp.offset_x.eval3(t, o.x(), od.x(), dd);
        sp.offset_y.eval3(t, o.y(), od.y(), dd);
      }
    }
    for (size_t k = 0; k < m_.supports.size(); ++k) {
      const DaeSupport& sp = m_.supports[k];
      std::array<Vec2<double>, 2>& ref = tt_.support[k];
      if (sp.drive == Drive::Motion) {
        double xdd, ydd;
        sp.x_ref.eval3(t, ref[0].x(), ref[1].x(), xdd);
        sp.y_ref.eval3(t, ref[0].y(), ref[1].y(), ydd);
      } else if (sp.drive != Drive::Free) {
        ref[0] = Vec2<double>(sp.fx.value(t), sp.fy.value(t));
      }
    }
    tt_.t = t;
  }

  /// World positions of every contact sphere's bottom (bodies in order), for the state y.
  const std::vector<Vec2<double>>& contactBottoms(const double* y) {
    bottoms_.clear();
    for (int b = 0; b < nbodies(); ++b) {
      const double* s = y + 6 * b;
      const Rot R{std::cos(s[2]), std::sin(s[2])};
      for (const DaeContact& k : m_.bodies[static_cast<size_t>(b)].contacts)
        bottoms_.push_back(Vec2<double>(s[0], s[1]) + R * k.p - Vec2<double>(0, k.radius));
    }
    return bottoms_;
  }

  std::string error;  // a message caught inside the residual
  // KLU refactors with the pivot order of its first factorization; after a convergence failure
  // the Jacobian callback asks it for a fresh, pivoted factorization (see jacobianTrampoline)
  void* ida_mem = nullptr;
  SUNLinearSolver klu = nullptr;
  long conv_fails_seen = 0;

 private:
  const DaeModel& m_;
  double alpha_;
  int n_ = 0;
  std::vector<int> lam_, mu_, amu_;
  std::vector<std::vector<int>> rows_;    // per column: the equations it can touch
  std::vector<std::vector<int>> groups_;  // columns evaluated together
  std::vector<double> yw_, ypw_, rw_, delta_;
  std::vector<Vec2<double>> bottoms_;
  struct TimeTerms {
    double t = std::numeric_limits<double>::quiet_NaN();  // the t they hold (none yet)
    std::vector<std::array<double, 3>> joint_ref, angle_ref;            // q, qd, qdd per motion drive
    std::vector<double> joint_torque, angle_moment;                      // per torque drive
    std::vector<std::array<Vec2<double>, 2>> spring_offset, support;     // value and rate; a support's path or [force, -]
  } tt_;

  void buildColumnGroups() {
    const int nb = nbodies();
    // equations of each body: its 6 rows, plus the constraint rows of its joints and angle drive
    std::vector<std::vector<int>> body_rows(static_cast<size_t>(nb));
    for (int b = 0; b < nb; ++b)
      for (int i = 0; i < 6; ++i) body_rows[static_cast<size_t>(b)].push_back(6 * b + i);
    std::vector<std::vector<int>> coupled(static_cast<size_t>(nb));  // bodies whose equations a body's state enters
    for (int b = 0; b < nb; ++b) coupled[static_cast<size_t>(b)].push_back(b);
    for (size_t ji = 0; ji < m_.joints.size(); ++ji) {
      const DaeJoint& j = m_.joints[ji];
      std::vector<int> crow{lam_[ji], lam_[ji] + 1};
      if (mu_[ji] >= 0) crow.push_back(mu_[ji]);
      for (int b : {j.parent, j.child})
        if (b >= 0) body_rows[static_cast<size_t>(b)].insert(body_rows[static_cast<size_t>(b)].end(), crow.begin(), crow.end());
    }
    for (size_t di = 0; di < m_.angle_drives.size(); ++di)
      if (amu_[di] >= 0) body_rows[static_cast<size_t>(m_.angle_drives[di].body)].push_back(amu_[di]);
    for (const DaeSpring& sp : m_.springs) {
      coupled[static_cast<size_t>(sp.a)].push_back(sp.b);
      coupled[static_cast<size_t>(sp.b)].push_back(sp.a);
    }
    rows_.assign(static_cast<size_t>(n_), {});
    for (int b = 0; b < nb; ++b) {
      std::vector<int> r;
      for (int o : coupled[static_cast<size_t>(b)]) {
        // the dynamics rows of every coupled body, and this body's constraint rows
        for (int i = 3; i < 6; ++i) r.push_back(6 * o + i);
      }
      r.insert(r.end(), body_rows[static_cast<size_t>(b)].begin(), body_rows[static_cast<size_t>(b)].end());
      std::sort(r.begin(), r.end());
      r.erase(std::unique(r.begin(), r.end()), r.end());
      for (int i = 0; i < 6; ++i) rows_[static_cast<size_t>(6 * b + i)] = r;
    }
    // a joint's multipliers act on the parent's and the child's dynamics rows
    for (size_t ji = 0; ji < m_.joints.size(); ++ji) {
      const DaeJoint& j = m_.joints[ji];
      std::vector<int> r;
      for (int b : {j.parent, j.child})
        if (b >= 0)
          for (int i = 3; i < 6; ++i) r.push_back(6 * b + i);
      std::sort(r.begin(), r.end());
      rows_[static_cast<size_t>(lam_[ji])] = r;
      rows_[static_cast<size_t>(lam_[ji] + 1)] = r;
      if (mu_[ji] >= 0) rows_[static_cast<size_t>(mu_[ji])] = r;
    }
    for (size_t di = 0; di < m_.angle_drives.size(); ++di)
      if (amu_[di] >= 0) rows_[static_cast<size_t>(amu_[di])] = {6 * m_.angle_drives[di].body + 5};
    // greedy colouring: a column joins the first group whose equations it does not share
    std::vector<std::vector<char>> used;
    for (int c = 0; c < n_; ++c) {
      size_t g = 0;
      for (; g < groups_.size(); ++g) {
        bool clash = false;
        for (int row : rows_[static_cast<size_t>(c)]) clash = clash || used[g][static_cast<size_t>(row)];
        if (!clash) break;
      }
      if (g == groups_.size()) groups_.emplace_back(), used.emplace_back(static_cast<size_t>(n_), 0);
      groups_[g].push_back(c);
      for (int row : rows_[static_cast<size_t>(c)]) used[g][static_cast<size_t>(row)] = 1;
    }
    yw_.assign(static_cast<size_t>(n_), 0), ypw_ = yw_, rw_ = yw_, delta_ = yw_;
    // makeConsistent's unknowns: each body's three accelerations (Jacobian column 6b+3+i, row
    // 6b+3+i), then the multipliers (column and row 6nb+...); the same colouring groups them
    nu_ = n_ - 3 * nb;
    eq_of_row_.assign(static_cast<size_t>(n_), -1);
    for (int k = 0; k < nu_; ++k) {
      const int c = k < 3 * nb ? 6 * (k / 3) + 3 + k % 3 : 3 * nb + k;
      col_.push_back(c);
      eq_of_row_[static_cast<size_t>(c)] = k;
    }
    for (const std::vector<int>& group : groups_) {
      std::vector<int> g;
      for (int c : group)
        if (eq_of_row_[static_cast<size_t>(c)] >= 0) g.push_back(eq_of_row_[static_cast<size_t>(c)]);
      if (!g.empty()) u_groups_.push_back(std::move(g));
    }
    A_ = Eigen::MatrixXd::Zero(nu_, nu_), b_.resize(nu_), x_.resize(nu_);
    r0_.assign(static_cast<size_t>(n_), 0), r1_ = r0_;
  }
  // makeConsistent's workspace
  int nu_ = 0;
  std::vector<int> col_, eq_of_row_;  // per unknown: its Jacobian column (= its equation's row); per row: its unknown or -1
  std::vector<std::vector<int>> u_groups_;
  Eigen::MatrixXd A_;
  Eigen::VectorXd b_, x_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  std::vector<double> r0_, r1_;
  std::vector<Rot> R_;
  std::vector<Vec2<double>> F_;
  std::vector<double> M_;
};

/// Runs a callback's body for IDA: no C++ exception may cross into it. An exception becomes IDA's
/// unrecoverable -1, its message kept for the failure report.
template <class F> int guarded(Dae* dae, const char* where, F&& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    dae->error = e.what();
  } catch (...) {
    dae->error = std::string("unknown exception in the ") + where;
  }
  return -1;
}

int residualTrampoline(sunrealtype t, N_Vector y, N_Vector yp, N_Vector r, void* user) {
  Dae* dae = static_cast<Dae*>(user);
  return guarded(dae, "residual", [&] {
    return dae->residual(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yp), N_VGetArrayPointer(r)) ? 0 : 1;
  });
}

int jacobianTrampoline(sunrealtype t, sunrealtype cj, N_Vector y, N_Vector yp, N_Vector r, SUNMatrix J, void* user, N_Vector,
                       N_Vector, N_Vector) {
  Dae* dae = static_cast<Dae*>(user);
  return guarded(dae, "Jacobian", [&] {
    // SUNDIALS' KLU keeps the pivot order of its first factorization and refactors with it; it
    // re-pivots only when the condition estimate exceeds 1/eps^(2/3). As contacts engage and
    // release the matrix changes enough for stale pivots to lose accuracy without a bad condition
    // number, and Newton then fails down to the minimum step (measured: the default replay at
    // 0.09 s, which the dense LU integrates). After each nonlinear convergence failure IDA comes
    // here for a new Jacobian; the solver is then re-initialised, so that it analyses and factors
    // afresh, with pivoting.
    if (dae->klu && dae->ida_mem) {
      long fails = 0;
      IDAGetNumNonlinSolvConvFails(dae->ida_mem, &fails);
      if (fails != dae->conv_fails_seen) {
        dae->conv_fails_seen = fails;
        SUNLinSolInitialize(dae->klu);
      }
    }
    if (SUNMatGetID(J) == SUNMATRIX_SPARSE)
      dae->jacobian(t, cj, N_VGetArrayPointer(y), N_VGetArrayPointer(yp), N_VGetArrayPointer(r), nullptr, 0, J);
    else
      dae->jacobian(t, cj, N_VGetArrayPointer(y), N_VGetArrayPointer(yp), N_VGetArrayPointer(r), SUNDenseMatrix_Data(J),
                    static_cast<int>(SUNDenseMatrix_LData(J) / SUNDenseMatrix_Columns(J)));
    return 0;
  });
}

struct IdaHandles {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr, yp = nullptr, id = nullptr, atol = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  void* mem = nullptr;
  ~IdaHandles() {
    if (mem) IDAFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    for (N_Vector v : {y, yp, id, atol})
      if (v) N_VDestroy(v);
    if (ctx) SUNContext_Free(&ctx);
  }
};

/// IDA's name of a return flag (IDAGetReturnFlagName returns a malloc'd string the caller frees).
std::string flagName(int flag) {
  char* name = IDAGetReturnFlagName(flag);
  std::string out = name ? name : "unknown IDA flag";
  std::free(name);
  return out;
}

/// IDA's error messages go into the failure message, not to stderr; its warnings (positive codes,
/// e.g. a step size below round-off that it recovers from) are dropped.
void idaErrorHandler(int error_code, const char* /*module*/, const char* function, char* msg, void* data) {
  if (error_code > 0) return;
  auto* last = static_cast<std::string*>(data);
  *last = std::string(function ? function : "IDA") + ": " + (msg ? msg : "");
}

}  // namespace

namespace {

/// simulate()'s input: one state per body, increasing output times, the contact law's parameters in
/// their domain, every drive with the time function it needs (an empty spline would be read out of
/// bounds). Throws InputError.
void checkSimInput(const DaeModel& model, const std::vector<BodyState>& initial, const std::vector<double>& t_out,
                   const SimOptions& opt) {
  if (initial.size() != model.bodies.size()) throw InputError("simulate: one initial state per body expected");
  if (t_out.size() < 2) throw InputError("simulate: at least two output times expected");
  for (size_t k = 1; k < t_out.size(); ++k)
    if (!(t_out[k] > t_out[k - 1])) throw InputError("simulate: output times must increase");
  const ContactParams& cp = model.contact;
  for (double v : {cp.stiffness, cp.exponent, cp.damping, cp.depth, cp.mu_static, cp.mu_dynamic, cp.v_stiction, cp.v_friction})
    if (!std::isfinite(v) || v < 0) throw InputError("contact parameters must be finite and >= 0");
  if (!(cp.depth > 0 && cp.v_stiction > 0 && cp.v_friction > cp.v_stiction && cp.exponent >= 1))
    throw InputError("contact: ramp depth and stiction velocity must be > 0, friction velocity > stiction velocity, exponent >= 1");
  if (!(opt.rtol > 0 && opt.rtol < 1 && opt.atol > 0)) throw InputError("simulate: tolerances out of range");
  for (const DaeJoint& j : model.joints)
    if ((j.drive == Drive::Motion && j.reference.empty()) || (j.drive == Drive::Torque && j.torque.empty()))
      throw InputError("simulate: joint '" + j.name + "' is " + (j.drive == Drive::Motion ? "motion" : "torque") + "-driven but has no " +
                       (j.drive == Drive::Motion ? "reference" : "torque") + " spline");
  for (const DaeAngleDrive& d : model.angle_drives)
    if ((d.drive == Drive::Motion && d.reference.empty()) || (d.drive == Drive::Torque && d.moment.empty()))
      throw InputError("simulate: the angle drive of body " + std::to_string(d.body) + " has no spline for its drive");
  for (const DaeSupport& sp : model.supports)
    if ((sp.drive == Drive::Motion && (sp.x_ref.empty() || sp.y_ref.empty())) || (sp.drive == Drive::Torque && (sp.fx.empty() || sp.fy.empty())))
      throw InputError("simulate: the support of body " + std::to_string(sp.body) + " has no spline for its drive");
}

/// IDA set up on the DAE from the bodies' initial positions and velocities: the state y = per body
/// [x, y, th, vx, vy, w], then the multipliers (algebraic, IDASetId); tolerances rtol with atol on
/// positions, 100 atol on velocities and a force-sized one on the multipliers (SimOptions); KLU on
/// the Jacobian's structural pattern (or dense LU). Returns IDA's first failing flag, 0 if none.
int setupIda(Dae& dae, IdaHandles& h, const std::vector<BodyState>& initial, double t0, const SimOptions& opt, std::string* ida_message) {
  const int n = dae.size(), nb = dae.nbodies();
  if (SUNContext_Create(nullptr, &h.ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  h.y = N_VNew_Serial(n, h.ctx), h.yp = N_VNew_Serial(n, h.ctx), h.id = N_VNew_Serial(n, h.ctx), h.atol = N_VNew_Serial(n, h.ctx);
  // IDA clones its vectors from y, operations table and all (src/ida_ops.hpp: why, and the same bits)
  if (opt.compiled_vector_ops)
    for (N_Vector v : {h.y, h.yp, h.id, h.atol}) ida_ops::useCompiledVectorOps(v);
  double* y = N_VGetArrayPointer(h.y);
  double* yp = N_VGetArrayPointer(h.yp);
  double* id = N_VGetArrayPointer(h.id);
  double* at = N_VGetArrayPointer(h.atol);
  for (int i = 0; i < n; ++i)
    y[i] = yp[i] = 0, id[i] = i < 6 * nb ? 1.0 : 0.0, at[i] = i < 6 * nb ? opt.atol : opt.atol * opt.multiplier_atol_scale;
  for (int b = 0; b < nb; ++b) {
    const BodyState& s = initial[static_cast<size_t>(b)];
    double* yb = y + 6 * b;
    yb[0] = s.c.x(), yb[1] = s.c.y(), yb[2] = s.th, yb[3] = s.v.x(), yb[4] = s.v.y(), yb[5] = s.w;
    double* ypb = yp + 6 * b;
    ypb[0] = s.v.x(), ypb[1] = s.v.y(), ypb[2] = s.w;
    for (int i = 3; i < 6; ++i) at[6 * b + i] = 100 * opt.atol;
  }
  h.mem = IDACreate(h.ctx);
  int flag = IDAInit(h.mem, residualTrampoline, t0, h.y, h.yp);
  flag = flag ? flag : IDASetUserData(h.mem, &dae);
  flag = flag ? flag : IDASetErrHandlerFn(h.mem, idaErrorHandler, ida_message);
  flag = flag ? flag : IDASVtolerances(h.mem, opt.rtol, h.atol);
  if (opt.sparse) {
    // the Jacobian is sparse (each body couples with few others): KLU on its structural pattern
    h.A = SUNSparseMatrix(n, n, dae.nonZeros(), CSC_MAT, h.ctx);
    if (opt.compiled_vector_ops) ida_ops::useCompiledSparseZero(h.A);
    h.LS = SUNLinSol_KLU(h.y, h.A, h.ctx);
    dae.klu = h.LS;
    dae.ida_mem = h.mem;
  } else {
    h.A = SUNDenseMatrix(n, n, h.ctx);
    h.LS = SUNLinSol_Dense(h.y, h.A, h.ctx);
  }
  flag = flag ? flag : IDASetLinearSolver(h.mem, h.LS, h.A);
  flag = flag ? flag : IDASetJacFn(h.mem, jacobianTrampoline);
  flag = flag ? flag : IDASetId(h.mem, h.id);
  flag = flag ? flag : IDASetSuppressAlg(h.mem, SUNTRUE);
  flag = flag ? flag : IDASetMaxStep(h.mem, opt.max_step);
  flag = flag ? flag : IDASetMaxNumSteps(h.mem, opt.max_steps);
  return flag;
}

/// Why the state after a step cannot go on (empty if it can): not finite, or a contact point deeper
/// than opt.max_penetration (the body fell through the floor).
std::string stateFault(Dae& dae, const double* y, const SimOptions& opt) {
  for (int i = 0; i < dae.size(); ++i)
    if (!std::isfinite(y[i])) return "the state is not finite";
  double deepest = 0;
  for (const Vec2<double>& p : dae.contactBottoms(y)) deepest = std::min(deepest, p.y());
  if (deepest < -opt.max_penetration) return "a contact point is " + std::to_string(-deepest) + " m below the ground: the body fell through the floor";
  return {};
}

/// Marks the run failed at t: what, then the DAE's own error and IDA's last message, when there are any.
bool failRun(SimResult& res, const Dae& dae, const std::string& ida_message, const std::string& what, double t) {
  res.ok = false;
  res.failed_at = t;
  res.message = what + (dae.error.empty() ? "" : ": " + dae.error) + (ida_message.empty() ? "" : " [" + ida_message + "]");
  return false;
}

/// From one output time to the next, t_next: one IDASolve to it (stepwise with record_steps, a
/// frame per internal step). The frame at an output time has its multipliers and accelerations
/// solved exactly (exact_outputs; IDA's satisfy the equations only to its Newton tolerance), IDA's
/// own state untouched. Returns false, with the failure in res, where the run cannot go on.
bool advance(Dae& dae, IdaHandles& h, double t_next, const SimOptions& opt, const std::string& ida_message, std::vector<double>& ys,
             std::vector<double>& yps, SimResult& res) {
  const int n = dae.size();
  double* y = N_VGetArrayPointer(h.y);
  double* yp = N_VGetArrayPointer(h.yp);
  auto fail = [&](const std::string& what, double t) { return failRun(res, dae, ida_message, what, t); };
  // land exactly on the output time, so that (y, yp) solve the residual there (an interpolated
  // yp would not, and the Newton-Euler check on the reference uses yp)
  IDASetStopTime(h.mem, t_next);
  long steps = 0;  // IDA's own budget (IDASetMaxNumSteps) counts per call: one step per call here
  for (;;) {
    if (opt.record_steps && ++steps > opt.max_steps) {
      double tc = 0;
      IDAGetCurrentTime(h.mem, &tc);
      return fail("IDA failed (IDA_TOO_MUCH_WORK): more than " + std::to_string(opt.max_steps) + " steps before the next output", tc);
    }
    double t = 0;
    const int flag = IDASolve(h.mem, t_next, &t, h.y, h.yp, opt.record_steps ? IDA_ONE_STEP : IDA_NORMAL);
    if (flag < 0) {
      double tc = t;
      IDAGetCurrentTime(h.mem, &tc);
      return fail("IDA failed (" + flagName(flag) + ")", tc);
    }
    if (const std::string fault = stateFault(dae, y, opt); !fault.empty()) return fail(fault, t);
    const bool at_output = flag == IDA_TSTOP_RETURN || t >= t_next;
    SimFrame fr;
    if (at_output && opt.exact_outputs) {
      std::copy(y, y + n, ys.begin());
      std::copy(yp, yp + n, yps.begin());
      dae.makeConsistent(t_next, ys.data(), yps.data());
      dae.record(t_next, ys.data(), yps.data(), fr);
    } else {
      dae.record(at_output ? t_next : t, y, yp, fr);
    }
    fr.is_output = at_output;
    res.frames.push_back(std::move(fr));
    if (at_output) return true;
  }
}

/// IDA's counts of the run (the linear solver's residual evaluations for its difference quotients
/// included in residual_evals).
SimStats idaStats(void* mem) {
  SimStats s;
  long v = 0;
  IDAGetNumSteps(mem, &v), s.steps = v;
  IDAGetNumResEvals(mem, &v), s.residual_evals = v;
  IDAGetNumJacEvals(mem, &v), s.jacobian_evals = v;
  IDAGetNumNonlinSolvIters(mem, &v), s.nonlinear_iters = v;
  IDAGetNumErrTestFails(mem, &v), s.error_test_fails = v;
  long lsres = 0;
  IDAGetNumLinResEvals(mem, &lsres);
  s.residual_evals += lsres;
  return s;
}

}  // namespace

SimResult simulate(const DaeModel& model, const std::vector<BodyState>& initial, const std::vector<double>& t_out,
                   const SimOptions& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  checkSimInput(model, initial, t_out, opt);
  Dae dae(model, opt.baumgarte);
  IdaHandles h;
  std::string ida_message;  // IDA's last error message
  if (const int flag = setupIda(dae, h, initial, t_out[0], opt, &ida_message)) throw std::runtime_error("IDA setup failed: " + flagName(flag));
  SimResult res;
  // consistent multipliers and accelerations for the given positions and velocities: solved
  // directly (the index-1 system is linear in them), then handed to IDA
  double* y = N_VGetArrayPointer(h.y);
  double* yp = N_VGetArrayPointer(h.yp);
  const double ic_residual = dae.makeConsistent(t_out[0], y, yp);
  const int flag = IDAReInit(h.mem, t_out[0], h.y, h.yp);
  if (ic_residual > 1e-6 || flag < 0) {
    failRun(res, dae, ida_message, "consistent initial conditions not found (residual " + std::to_string(ic_residual) + ")", t_out[0]);
  } else {
    SimFrame f;
    dae.record(t_out[0], y, yp, f);
    res.frames.push_back(std::move(f));
    std::vector<double> ys(static_cast<size_t>(dae.size())), yps(static_cast<size_t>(dae.size()));
    for (size_t k = 1; k < t_out.size(); ++k)
      if (!advance(dae, h, t_out[k], opt, ida_message, ys, yps, res)) break;
  }
  res.stats = idaStats(h.mem);
  res.stats.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return res;
}

}  // namespace hexo
