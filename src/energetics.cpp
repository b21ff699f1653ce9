#include <hexo/energetics.hpp>

#include <algorithm>
#include <cmath>

namespace hexo {

std::array<double, 2> intervalWork(double dt, double p0, double p1) {
  if (p0 >= 0 && p1 >= 0) return {0.5 * dt * (p0 + p1), 0.0};
  if (p0 <= 0 && p1 <= 0) return {0.0, 0.5 * dt * (p0 + p1)};
  // one sign change at s = dt |p0| / (|p0| + |p1|): two triangles, areas dt p0^2 / (2 (|p0| + |p1|)) and dt p1^2 / (...)
  const double d = std::abs(p0) + std::abs(p1);
  const double a0 = 0.5 * dt * p0 * p0 / d, a1 = 0.5 * dt * p1 * p1 / d;
  return p0 > 0 ? std::array<double, 2>{a0, -a1} : std::array<double, 2>{a1, -a0};
}

void EnergeticsAccumulator::interval(double dt, const std::array<double, 6>& p0, const std::array<double, 6>& p1) {
  for (size_t j = 0; j < 6; ++j) {
    const std::array<double, 2> w = intervalWork(dt, p0[j], p1[j]);
    j_[j].positive_work += w[0];
    j_[j].negative_work += w[1];
  }
}

void EnergeticsAccumulator::add(double t, const std::array<double, 6>& tau, const std::array<double, 6>& qd) {
  std::array<double, 6> p{};
  for (size_t j = 0; j < 6; ++j) {
    p[j] = tau[j] * qd[j];
    j_[j].peak_torque = std::max(j_[j].peak_torque, std::abs(tau[j]));
    j_[j].peak_power = std::max(j_[j].peak_power, std::abs(p[j]));
    sum_sq_[j] += tau[j] * tau[j];
  }
  if (n_ > 0) interval(t - t_prev_, p_prev_, p);
  else t_first_ = t, p_first_ = p;
  t_prev_ = t, p_prev_ = p;
  ++n_;
}

void EnergeticsAccumulator::closeCycle(double period) {
  if (n_ > 0) interval(t_first_ + period - t_prev_, p_prev_, p_first_);
}

std::array<JointEnergetics, 6> EnergeticsAccumulator::result() const {
  std::array<JointEnergetics, 6> r = j_;
  for (size_t j = 0; j < 6; ++j) r[j].rms_torque = n_ > 0 ? std::sqrt(sum_sq_[j] / static_cast<double>(n_)) : 0.0;
  return r;
}

}  // namespace hexo
