// Loads the installed model and runs one inverse-dynamics sample; prints the right hip torque.
#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>

#include <cmath>
#include <cstdio>

int main() {
  const hexo::System sys = hexo::loadSystem(hexo::defaultModelPath());
  const hexo::GaitKinematics kin = hexo::gaitKinematics(sys, hexo::defaultGait(100));
  const hexo::IdResult r = hexo::inverseDynamics(sys, kin);
  std::printf("samples %zu, hip_r torque at heel strike %.3f N m\n", r.samples.size(), r.samples[0].tau_h[0]);
  return r.samples.size() == 100 && std::isfinite(r.samples[0].tau_h[0]) ? 0 : 1;
}
