// The shipped model (models/human_exo.urdf, HEXO_TEST_MODEL from tests/CMakeLists.txt), loaded once
// per test binary.
#pragma once

#include <hexo/system.hpp>

namespace hexo::test {

inline const System& shipped() {
  static const System sys = loadSystem(HEXO_TEST_MODEL);
  return sys;
}

}  // namespace hexo::test
