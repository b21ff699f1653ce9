// Per-joint torque, power and work over a gait cycle (docs/design_studies.md, "Per-joint outputs").
//
// For one joint with torque tau(t) (N m) and angular velocity qd(t) (rad/s), over the samples added:
//   peak torque  max |tau|;   RMS torque  sqrt(mean tau^2) over the samples;
//   power        P = tau qd (W), peak power max |P|;
//   work         W+ = integral of max(P, 0) dt,  W- = integral of min(P, 0) dt (J), trapezoidal in P, each
//                interval where P changes sign split at its linear zero crossing (exact for P linear between samples).
#pragma once

#include <array>
#include <cstddef>

namespace hexo {

struct JointEnergetics {
  double peak_torque = 0;    // N m, max |tau|
  double rms_torque = 0;     // N m
  double peak_power = 0;     // W, max |tau qd|
  double positive_work = 0;  // J, >= 0
  double negative_work = 0;  // J, <= 0
};

/// Accumulates the six joints (hip_r, knee_r, ankle_r, hip_l, knee_l, ankle_l) of one model sample by sample.
class EnergeticsAccumulator {
 public:
  /// One sample at time t (after the previous one's): torques and joint angular velocities.
  void add(double t, const std::array<double, 6>& tau, const std::array<double, 6>& qd);
  /// A periodic gait's samples leave out the one at t_0 + period: this closes the cycle with the
  /// interval from the last sample added back to the first (at t_first + period).
  void closeCycle(double period);
  std::array<JointEnergetics, 6> result() const;
  std::size_t samples() const { return n_; }

 private:
  std::array<JointEnergetics, 6> j_{};
  std::array<double, 6> sum_sq_{}, p_prev_{}, p_first_{};
  double t_prev_ = 0, t_first_ = 0;
  std::size_t n_ = 0;
  void interval(double dt, const std::array<double, 6>& p0, const std::array<double, 6>& p1);
};

/// W+ and W- of one interval of length dt over which the power goes linearly from p0 to p1.
std::array<double, 2> intervalWork(double dt, double p0, double p1);

}  // namespace hexo
