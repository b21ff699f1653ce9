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

/// The default cycle (1000 samples) repeated `cycles` times as a plain recording: not periodic, no
/// base path (so the motion fit runs), each sample's contacts those of the fitted default cycle (its
/// events), as BM_IdRecordingCycles builds it. Right heel strikes at samples 0, 1000, ..., left ones
/// at 500, 1500, ...
inline Gait repeatedDefaultCycle(int cycles) {
  const Gait one = defaultGait(1000);
  const GaitKinematics kin1 = gaitKinematics(shipped(), one);
  Gait g;
  g.name = "repeated default cycle";
  const int n = 1000 * cycles;
  g.t.resize(static_cast<size_t>(n));
  g.angles.resize(n, kNumAngles);
  g.contact.resize(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    g.t[static_cast<size_t>(k)] = one.period * k / 1000.0;
    g.angles.row(k) = one.angles.row(k % 1000);
    g.contact[static_cast<size_t>(k)] = kin1.support[static_cast<size_t>(k % 1000)].contact;
  }
  return g;
}

}  // namespace hexo::test
