// The shipped model (models/human_exo.urdf, HEXO_TEST_MODEL from tests/CMakeLists.txt), loaded once
// per test binary.
#pragma once

#include <hexo/gait.hpp>
#include <hexo/system.hpp>

namespace hexo::test {

inline const System& shipped() {
  static const System sys = loadSystem(HEXO_TEST_MODEL);
  return sys;
}

/// The default gait with subject01's own pelvis tilt, as recorded (DefaultGaitSeries::pelvisTilt(),
/// every harmonic), in place of the default's half-cycle-periodic part of it: the gait the default
/// was before it was made symmetric (src/gait.cpp), whose once-a-cycle tilt makes its two sides
/// differ. The tests of the verifier's open-loop replay were calibrated on it.
inline Gait subjectTiltGait(int n) {
  Gait g = defaultGait(n);
  const Fourier6& P = DefaultGaitSeries::pelvisTilt();
  for (int k = 0; k < n; ++k) g.angles(k, 0) = (P.value(static_cast<double>(k) / n) - P.a0) * kDeg2Rad;
  return g;
}

}  // namespace hexo::test
